"""A study's results directory: one Parquet row per point, written as each point finishes.

Layout of ``OUT/``:

``study.json``
    The manifest: the study's fingerprint (a hash of the validated study file,
    its base scenario's document and the product version), its name, the
    product version and the number of points. A directory whose manifest has
    another fingerprint is refused: rows of different studies or versions are
    never mixed.
``points/<index>-<key>.parquet``
    One file of one row per finished point, written to a temporary name and
    renamed, so a crash leaves either the whole row or none.
``results.parquet``
    All rows, sorted by point index (written at the end of each run; a run
    interrupted before that leaves the rows in ``points/``, and the next run
    writes it).

A point is done when its row exists in ``points/`` or in ``results.parquet``;
a rerun computes only the others. Requires pyarrow (the ``study`` extra).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from verify.study.schema import StudyError

__all__ = ["StudyStore", "require_pyarrow", "INSTALL_HINT"]

INSTALL_HINT = "pip install 'caging-verifier[study]' (dask[distributed] and pyarrow)"


def require_pyarrow():
    """``pyarrow`` and ``pyarrow.parquet``, or a StudyError saying how to install them."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise StudyError(f"studies need pyarrow: {INSTALL_HINT}") from None
    return pa, pq


class StudyStore:
    """The results directory of one study (see the module docstring).

    Parameters
    ----------
    out : path-like
        The directory; created when missing.
    manifest : dict
        The study's manifest; ``manifest["fingerprint"]`` must match an existing one.
    schema : pyarrow.Schema
        The columns of a row.
    """

    def __init__(self, out, manifest: dict, schema):
        self.out = Path(out)
        self.manifest = manifest
        self.schema = schema
        self.pa, self.pq = require_pyarrow()
        self.points = self.out / "points"
        #: What the store found and set right (a damaged point file removed, to be computed again).
        self.notes: list[str] = []
        self._lock_fd: int | None = None
        self._open()
        self._lock()
        self._drop_damaged()

    def _lock(self) -> None:
        """Hold ``OUT/.lock`` for this run: a second run on the same ``--out`` is refused, not interleaved."""
        import fcntl

        fd = os.open(self.out / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise StudyError(
                f"--out {str(self.out)!r}: another study run is using it; wait for it to finish, or give another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._lock_fd = fd

    def close(self) -> None:
        """Release the directory's lock (the store stays readable)."""
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def __del__(self):
        self.close()

    def _drop_damaged(self) -> None:
        """Remove point files that are empty or cannot be read (a crash mid-write): their points are redone."""
        for path in sorted(self.points.glob("*.parquet")):
            try:
                ok = path.stat().st_size > 0 and self.pq.read_metadata(path).num_rows == 1
            except Exception:  # noqa: BLE001 (any reader failure is a damaged file)
                ok = False
            if not ok:
                path.unlink()
                self.notes.append(f"{path.name}: empty or damaged, removed; its point is computed again")

    def _open(self) -> None:
        if self.out.exists() and not self.out.is_dir():
            raise StudyError(f"--out {str(self.out)!r}: is a file; give a directory")
        path = self.out / "study.json"
        if path.exists():
            try:
                old = json.loads(path.read_text())
            except (OSError, ValueError) as exc:
                raise StudyError(f"{path}: not a study manifest ({exc}); use another --out") from None
            if old.get("fingerprint") != self.manifest["fingerprint"]:
                what = (
                    f"the product version changed ({old.get('version')} -> {self.manifest['version']})"
                    if old.get("version") != self.manifest["version"]
                    else "the study file or its base scenario changed"
                )
                raise StudyError(
                    f"{self.out}: holds results of another study ({old.get('name')!r}, fingerprint "
                    f"{str(old.get('fingerprint'))[:12]}): {what}; its rows are not mixed with new "
                    "ones: give another --out, or remove the directory to start again"
                )
        elif self.out.exists() and any(self.out.iterdir()):
            raise StudyError(
                f"--out {str(self.out)!r}: exists, is not empty and holds no study.json; give a new or empty directory"
            )
        parent = self.out.parent
        if not self.out.exists() and not parent.is_dir():
            raise StudyError(f"--out {str(self.out)!r}: directory {str(parent)!r} does not exist")
        try:
            self.points.mkdir(parents=True, exist_ok=True)
            if not path.exists():
                _atomic_write_text(path, json.dumps(self.manifest, indent=2) + "\n")
        except OSError as exc:
            raise StudyError(f"--out {str(self.out)!r}: cannot write ({exc.strerror})") from None

    def done(self) -> set[str]:
        """Keys of the points whose rows are saved."""
        keys = {p.stem.partition("-")[2] for p in self.points.glob("*.parquet")}
        results = self.out / "results.parquet"
        if results.exists():
            keys |= set(self.pq.read_table(results, columns=["key"]).column("key").to_pylist())
        return keys

    def write(self, row: dict) -> None:
        """Save one point's row (a dict of the schema's columns), atomically."""
        table = self.pa.Table.from_pylist([row], schema=self.schema)
        path = self.points / f"{row['index']:06d}-{row['key']}.parquet"
        tmp = path.with_suffix(".tmp")
        self.pq.write_table(table, tmp)
        os.replace(tmp, path)

    def table(self):
        """All saved rows as one pyarrow Table sorted by point index (one row per point)."""
        parts = [self.pq.read_table(p, schema=self.schema) for p in sorted(self.points.glob("*.parquet"))]
        results = self.out / "results.parquet"
        if results.exists():
            parts.append(self.pq.read_table(results, schema=self.schema))
        if not parts:
            return self.schema.empty_table()
        table = self.pa.concat_tables(parts)
        seen, keep = set(), []
        for i, key in enumerate(table.column("key").to_pylist()):
            if key not in seen:
                seen.add(key)
                keep.append(i)
        table = table.take(keep)
        return table.sort_by("index")

    def consolidate(self) -> Path:
        """Write ``results.parquet`` (all rows, by index) and drop the per-point files it holds."""
        table = self.table()
        results = self.out / "results.parquet"
        tmp = results.with_suffix(".tmp")
        self.pq.write_table(table, tmp)
        os.replace(tmp, results)
        for p in self.points.glob("*.parquet"):
            p.unlink()
        return results


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
