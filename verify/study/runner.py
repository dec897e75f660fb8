"""Design studies: a scenario over a grid of object and hand variants, on dask.distributed, resumable.

A study file (:mod:`verify.study.schema`; format in ``docs/studies.md``) names a
base scenario and parameter axes; every combination of the axes' values is a
*point*, a scenario with some keys set (lengths mm, angles degrees), validated
by :mod:`verify.schema` before anything is computed. Each point computes
either a sweep (:func:`verify.sweeps.run_sweep`: the critical brackets, the
closed form's ends and how much they give away) or one check.

:func:`run_study` runs the points not yet saved on a dask.distributed cluster
(a local one over all cores by default, or an existing scheduler), retries a
point whose worker dies, warms the numba caches once per worker, and saves one
row per point as it finishes (:class:`verify.study.store.StudyStore`), so an
interrupted study resumes where it stopped. A row depends only on its point,
never on the number of workers or the order of completion (the columns
``seconds``, ``worker`` and ``peak_rss_mb`` excepted), as long as no bracket
is stopped by the sweep's time limit (``*_limited_by``).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from cspace.errors import CagingError
from cspace.tolerances import DEFAULT_MEMORY_BUDGET_GB
from verify.scenario import ScenarioError, _read_scenario_text, read_scenario_data, scenario_folder, scenario_from_data
from verify.study.schema import StudyError, StudyModel, evaluate, validate_study
from verify.study.store import INSTALL_HINT, StudyStore, require_pyarrow

__all__ = [
    "Study",
    "Point",
    "StudyInterrupted",
    "StudyReport",
    "load_study",
    "study_points",
    "compute_point",
    "run_study",
    "row_schema",
    "study_brackets",
    "VOLATILE_COLUMNS",
    "product_version",
]

#: Columns that depend on the machine and the run, not only on the point.
VOLATILE_COLUMNS = ("seconds", "worker", "peak_rss_mb")
_VERDICTS = ("rigid_caging", "soft_deformation", "grasp")
#: Version of what a point computes and how its row is laid out; part of the fingerprint, so that rows
#: of an older layout are never mixed with new ones. 2: a row at the middle of the closed-form range.
ROW_FORMAT = 2


def product_version() -> str:
    """The installed caging-verifier version (``"unknown"`` when it is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("caging-verifier")
    except PackageNotFoundError:  # pragma: no cover
        return "unknown"


@dataclass(frozen=True)
class Study:
    """A validated study file and its base scenario's document.

    Attributes
    ----------
    model : StudyModel
    source : str
        The study file.
    base : dict
        The base scenario's TOML document.
    base_source, base_name : str
    fingerprint : str
        sha256 of the study, the base document, the content of every file it names (outlines) and the
        product version: a changed outline file is a new study.
    version : str
    base_folder : str
        The folder file names in the base document are relative to (the base scenario's).
    """

    model: StudyModel
    source: str
    base: dict
    base_source: str
    base_name: str
    fingerprint: str
    version: str
    base_folder: str = "."

    @property
    def name(self) -> str:
        """The study's name."""
        return self.model.name

    def manifest(self, n_points: int) -> dict:
        """The results directory's ``study.json``."""
        return {
            "name": self.name,
            "source": self.source,
            "scenario": self.base_source,
            "fingerprint": self.fingerprint,
            "version": self.version,
            "points": n_points,
            "compute": self.model.compute,
            "axes": self.model.axis_values(),
        }


@dataclass(frozen=True)
class Point:
    """One point of a study: its axis values, the scenario keys it sets, its document (mm, degrees)."""

    index: int
    key: str
    values: dict
    settings: dict
    document: dict
    source: str
    error: str | None = None
    scenario: object = field(default=None, compare=False, repr=False)


class StudyInterrupted(CagingError, KeyboardInterrupt):
    """Ctrl-C during a study: ``saved`` of ``total`` points are in ``out``."""

    def __init__(self, saved: int, total: int, out: str):
        super().__init__(f"{saved} of {total} points saved in {out}")
        self.saved, self.total, self.out = saved, total, out


@dataclass
class StudyReport:
    """What a run did: points in the study, saved before, computed now, by status; the results file."""

    name: str
    out: str
    results: str
    points: int
    already_saved: int
    computed: int
    by_status: dict
    seconds: float
    workers: int
    scheduler: str
    #: What the run found and set right (damaged point files recomputed), one sentence each.
    notes: list = field(default_factory=list)

    @property
    def points_per_minute(self) -> float:
        """Points computed per minute of wall time in this run."""
        return 60.0 * self.computed / self.seconds if self.seconds > 0 and self.computed else 0.0

    def to_dict(self) -> dict:
        """The JSON document of ``caging-verify study --json``."""
        return {
            "study": self.name,
            "out": self.out,
            "results": self.results,
            "points": self.points,
            "already_saved": self.already_saved,
            "computed": self.computed,
            "by_status": self.by_status,
            "seconds": round(self.seconds, 2),
            "workers": self.workers,
            "scheduler": self.scheduler,
            "points_per_minute": round(self.points_per_minute, 3),
            "notes": list(self.notes),
        }


# ------------------------------------------------------------------------------------ loading
def results_lines(study: Study, results: str, *, limit: int = 12) -> list[str]:
    """The first ``limit`` points of a study's results as a text table: the axes, the status, the grasp (mm).

    A sweep study shows each point's grasp brackets (``lower`` / ``upper``, the true end inside); a
    check study its verdicts. The whole table is the Parquet file ``results`` (pyarrow, pandas).
    """
    require_pyarrow()
    import pyarrow.parquet as pq

    table = pq.read_table(results)
    names = table.column_names
    axes = [a for a in study.model.axes if a in names]
    wanted = [c for c in ("grasp_lower_lo", "grasp_lower_hi", "grasp_upper_lo", "grasp_upper_hi") if c in names]
    if not wanted:
        wanted = [c for c in names if c.startswith("verdict_") or c in ("grasp", "grasp_proven")][:4]
    rows = table.select(["status", *axes, *wanted]).slice(0, limit).to_pylist()

    def cell(v) -> str:
        return "-" if v is None else f"{v:.3f}" if isinstance(v, float) else str(v)

    header = [*axes, "status", *wanted]
    body = [[cell(r[c]) for c in header] for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(header)]
    lines = ["  " + "  ".join(h.rjust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  " + "  ".join(v.rjust(w) for v, w in zip(b, widths, strict=True)) for b in body]
    if table.num_rows > limit:
        lines.append(f"  ... {table.num_rows - limit} more points in {results}")
    return lines


def load_study(path) -> Study:
    """Read and validate a study file and its base scenario (relative to the study file's directory).

    Raises
    ------
    StudyError or ScenarioError
        One line naming the file, the table and the key.
    """
    source = os.fspath(path)
    try:
        data = tomllib.loads(_read_scenario_text(source))
    except StudyError:
        raise
    except ScenarioError as exc:  # the same checks of the file as for a scenario, named as a study file
        raise StudyError(str(exc).replace("scenario file", "study file")) from None
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{source}: not valid TOML: {' '.join(str(exc).split())}") from None
    model = validate_study(data, source)
    base_path = Path(source).parent / model.scenario
    name = str(base_path) if (os.sep in model.scenario or base_path.is_file()) else model.scenario
    base, base_source, base_name = read_scenario_data(name)
    folder = str(scenario_folder(base_source))
    version = product_version()
    identity = {
        "study": model.model_dump(mode="json", by_alias=True),
        "scenario": base,
        "version": version,
        "row_format": ROW_FORMAT,
    }
    files = _named_files(base, folder, base_source)
    if files:  # the content of the outlines it names (a study of built-in shapes keeps its fingerprint)
        identity["files"] = files
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True, default=str).encode()).hexdigest()
    return Study(model, source, base, base_source, base_name, digest, version, folder)


def _named_files(doc: dict, folder: str, source: str) -> dict:
    """``table.file`` -> sha256 of the content of each file the scenario document names (its outlines).

    Resolved as the scenario resolves them (relative to ``folder``, the base scenario's); a file that
    cannot be read is a :class:`StudyError` before anything is computed.
    """
    from cspace.outlines import resolve

    out = {}
    for table in ("object", "soft"):
        spec = doc.get(table)
        name = spec.get("file") if isinstance(spec, dict) else None
        if not isinstance(name, str):
            continue
        path = resolve(name, folder)
        try:
            out[f"{table}.file"] = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError as exc:
            raise StudyError(
                f"{source} [{table}]: file {name!r} ({path}) cannot be read: {exc.strerror or exc}"
            ) from None
    return out


def study_points(study: Study) -> list[Point]:
    """Every point of the study, each scenario validated (a bad one carries its one-line ``error``)."""
    axes = study.model.axis_values()
    points = []
    for index, combo in enumerate(itertools.product(*axes.values())):
        values = dict(zip(axes, combo, strict=True))
        names = {k: v for k, v in values.items() if "." not in k}
        settings = {k: v for k, v in values.items() if "." in k}
        label = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        key = hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:16]
        source = f"{study.source} point {index} ({label})"
        error, scenario, doc = None, None, copy.deepcopy(study.base)
        try:
            for k, e in study.model.set.items():
                settings[k] = round(evaluate(e, names, where=f"[set] {k}"), 10)
            for k, v in settings.items():
                table, _, name = k.partition(".")
                doc.setdefault(table, {})[name] = v
            scenario = scenario_from_data(doc, source, study.base_name, folder=study.base_folder)
            if scenario.closed_form and scenario.closed_form_applicability() is None:
                scenario.closed_form_ranges()  # bad dimensions for the closed form: an error now
            _sweep_values(study.model, scenario)
        except (ScenarioError, ValueError) as exc:
            msg = str(exc)
            error = msg if msg.startswith(source) else f"{source}: {msg}"
        points.append(Point(index, key, values, settings, doc, source, error, scenario))
    return points


# ------------------------------------------------------------------------------------ one point
def _sweep_values(model: StudyModel, scenario) -> list[float]:
    """The rows of a point's sweep (mm): ``from``..``to``, or windows around the closed form's ends.

    With windows, a row at the middle of a non-empty closed-form grasp range is added: a range
    narrower than the step would otherwise have no row inside, and no bracket could test it.
    """
    from verify.sweeps import sweep_values

    if model.compute != "sweep":
        return []
    spec = model.sweep_spec
    if spec.start is not None:
        assert spec.stop is not None  # the schema gives from and to together
        return [float(v) for v in sweep_values(spec.start, spec.stop, spec.step)]
    note = scenario.closed_form_applicability() if scenario.closed_form else "the scenario names no closed form"
    if note is not None:
        raise ValueError(
            f"[sweep] windows around the closed form need one that applies ({note}); give [sweep] from and to (mm)"
        )
    ranges = scenario.closed_form_ranges()
    ends = []
    if spec.upper is not None:
        ends += [(e, spec.upper) for e in (ranges.rigid_caging.upper, ranges.grasp.upper)]
    if spec.lower is not None:
        ends.append((ranges.grasp.lower, spec.lower))
    values = set()
    g = ranges.grasp
    if not g.is_empty and g.lower is not None and g.upper is not None and math.isfinite(g.upper):
        values.add(round(0.5 * (g.lower + g.upper), 9))  # a row inside a range narrower than the step
    for end, (below, above) in ends:
        if end is not None and math.isfinite(end):
            start = max(end + below, 0.0)
            values.update(float(v) for v in sweep_values(start, max(end + above, start), spec.step))
    if not values:
        raise ValueError("the closed form has no finite end to put the [sweep] windows around; give from and to")
    return sorted(round(v, 9) for v in values)


def _payload(study: Study, point: Point) -> dict:
    return {
        "index": point.index,
        "key": point.key,
        "values": point.values,
        "settings": point.settings,
        "document": point.document,
        "source": point.source,
        "name": study.base_name,
        "folder": study.base_folder,
        "model": study.model.model_dump(mode="json", by_alias=True),
    }


def _verifier(model: StudyModel, scenario):
    from verify.interface import verifier_for
    from verify.verdicts import Budget

    spec = model.sweep_spec if model.compute == "sweep" else model.check_spec
    levels = 6 + (model.sweep_spec.max_refine if model.compute == "sweep" else 2) - 2
    budget = Budget(memory_gb=scenario.grid.get("memory_budget_gb", DEFAULT_MEMORY_BUDGET_GB), levels=levels)
    return verifier_for(
        scenario,
        for_sweep=model.compute == "sweep",
        resolution=spec.resolution,
        angle_resolution=spec.angle_resolution,
        budget=budget,
    )


def compute_point(payload: dict) -> dict:
    """Compute one point (on a worker) and return its row (a dict of :func:`row_schema`'s columns).

    An error of the point (bad dimensions the schema could not see, a grid too
    large) is a row with ``status = "failed"`` and its message, not an exception.
    """
    import resource

    start = time.perf_counter()
    model = StudyModel.model_validate(payload["model"])
    row = {"index": payload["index"], "key": payload["key"], "status": "ok", "message": None}
    row.update(payload["values"])
    row.update(payload["settings"])
    try:
        scenario = scenario_from_data(
            payload["document"], payload["source"], payload["name"], folder=payload.get("folder")
        )
        verifier = _verifier(model, scenario)
        if model.compute == "sweep":
            row.update(_sweep_row(model, verifier, scenario))
        else:
            row.update(_check_row(model, verifier, payload["values"]))
    except (ValueError, MemoryError) as exc:
        row.update(status="failed", message=" ".join(str(exc).split()))
    row["seconds"] = round(time.perf_counter() - start, 3)
    row["worker"] = _worker_name()
    row["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)
    return row


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def _closed_form_columns(verifier, scenario) -> dict:
    row = {"cf_applies": False, "cf_note": verifier.closed_form_note()}
    ranges = verifier.closed_form()
    if ranges is None:
        return row
    row["cf_applies"] = True
    for k in _VERDICTS:
        iv = getattr(ranges, k)
        row.update(
            {
                f"cf_{k}_lower": iv.lower,
                f"cf_{k}_upper": iv.upper,
                f"cf_{k}_lower_binding": iv.lower_binding,
                f"cf_{k}_upper_binding": iv.upper_binding,
                f"cf_{k}_empty": bool(iv.is_empty),
            }
        )
    row.update(scenario.closed_form_study_columns())
    return row


def _classify(cf_end, inclusive: bool, bracket, side: str) -> str:
    """Where a closed-form end lies against the certified bracket of the true end (mm)."""
    if cf_end is None or not math.isfinite(cf_end):
        return "no closed form"
    if bracket is None:
        return "no bracket"
    lo, hi = bracket.lo, bracket.hi
    if side == "upper":
        if cf_end > hi or (cf_end == hi and inclusive):
            return "not sound"
        return "conservative" if cf_end < lo else "exact"
    if cf_end < lo or (cf_end == lo and inclusive):
        return "not sound"
    return "conservative" if cf_end > hi else "exact"


def _sweep_row(model: StudyModel, verifier, scenario) -> dict:
    from verify.sweeps import run_sweep
    from verify.verdicts import PROVEN

    spec = model.sweep_spec
    values = _sweep_values(model, scenario)
    result = run_sweep(
        verifier,
        values,
        tolerance=spec.tolerance,
        time_limit=spec.time_limit,
        progress=False,
        brackets=spec.brackets,
        cover=False,  # a study reads the brackets; covering every range would double each point's cost
    )
    row = {
        "n_rows": len(result.rows),
        "n_checks": sum(b.checks for b in result.critical.values()),
        "critical": json.dumps({k: b.to_dict() for k, b in result.critical.items()}, default=str),
        "findings": json.dumps(result.findings),
        "n_findings": len(result.findings),
    }
    for name in verifier.study_brackets:
        b = result.critical.get(name)
        row.update(
            {
                f"{name}_lo": None if b is None else b.lo,
                f"{name}_hi": None if b is None else b.hi,
                f"{name}_limited_by": None if b is None else b.limited_by,
            }
        )
    row.update(_closed_form_columns(verifier, scenario))
    ranges = verifier.closed_form()
    grasp_proven = any(r.numeric.get("grasp") == PROVEN for r in result.rows)
    row["grasp_proven"] = grasp_proven
    for k in ("rigid_caging", "grasp"):
        bounds = result.conservativeness_by_verdict_mm.get(k, {})
        for end in ("lower", "upper"):
            b = bounds.get(end, {})
            row[f"cons_{k}_{end}_at_least"] = b.get("at_least")
            row[f"cons_{k}_{end}_at_most"] = b.get("at_most")
        for end in ("lower", "upper"):
            iv = None if ranges is None else getattr(ranges, k)
            if iv is None:
                cls = "no closed form"
            elif iv.is_empty:
                cls = "empty closed form, grasp proven" if grasp_proven else "empty closed form"
            else:
                cf = iv.upper if end == "upper" else iv.lower
                inc = iv.upper_inclusive if end == "upper" else iv.lower_inclusive
                cls = _classify(cf, inc, result.critical.get(f"{k}_{end}"), end)
            row[f"class_{k}_{end}"] = cls
    return row


def _check_row(model: StudyModel, verifier, values: dict) -> dict:
    d = evaluate(model.check_spec.d, {k: v for k, v in values.items() if "." not in k})
    result = verifier.check(d)
    row = {"d": d, "verdicts": json.dumps({k: str(v) for k, v in result.verdict.items()})}
    row.update({f"verdict_{k}": str(result.verdict[k]) for k in _VERDICTS})
    cf = verifier.closed_form_at(d)
    row["cf_applies"] = bool(cf and cf.get("applies"))
    row["cf_note"] = None if not cf or cf.get("applies") else cf.get("reason")
    for k in _VERDICTS:
        row[f"cf_{k}"] = bool(cf[k]) if cf and cf.get("applies") else None
    return row


def study_brackets(study: Study) -> tuple[str, ...]:
    """The brackets a study's rows hold, in columns ``<name>_lo``, ``_hi``, ``_limited_by``: its kind's."""
    from verify.kinds import kind_of, verifier_class

    hand, obj = study.base.get("hand") or {}, study.base.get("object") or {}
    return verifier_class(kind_of(hand.get("type"), obj.get("shape"))).study_brackets


def _parameter_names(study: Study) -> list[str]:
    """The columns of a point's parameters: its axes, then the ``[set]`` keys that are not axes."""
    return list(study.model.axis_values()) + [k for k in study.model.set if k not in study.model.axes]


def row_schema(study: Study):
    """The pyarrow schema of the study's rows: point, parameters, results, run (lengths mm)."""
    pa, _ = require_pyarrow()
    return pa.schema(_columns(study, pa.float64(), pa.string(), pa.bool_(), pa.int64()))


def _columns(study: Study, f64, s, b, i64) -> list[tuple[str, object]]:
    """The columns of a row, ``(name, type)`` with the given types (pyarrow's, or names for checking)."""
    cols = [("index", i64), ("key", s), ("status", s), ("message", s)]
    cols += [(n, f64) for n in _parameter_names(study)]
    if study.model.compute == "sweep":
        cols += [
            ("n_rows", i64),
            ("n_checks", i64),
            ("critical", s),
            ("findings", s),
            ("n_findings", i64),
            ("grasp_proven", b),
        ]
        for name in study_brackets(study):
            cols += [(f"{name}_lo", f64), (f"{name}_hi", f64), (f"{name}_limited_by", s)]
        cols += [("cf_applies", b), ("cf_note", s)]
        for k in _VERDICTS:
            cols += [
                (f"cf_{k}_lower", f64),
                (f"cf_{k}_upper", f64),
                (f"cf_{k}_lower_binding", s),
                (f"cf_{k}_upper_binding", s),
                (f"cf_{k}_empty", b),
            ]
        cols += [("cf_closed_region_case", s), ("cf_soft_case", s), ("cf_terms", s)]
        for k in ("rigid_caging", "grasp"):
            for end in ("lower", "upper"):
                cols += [(f"cons_{k}_{end}_at_least", f64), (f"cons_{k}_{end}_at_most", f64), (f"class_{k}_{end}", s)]
    else:
        cols += [("d", f64), ("verdicts", s)] + [(f"verdict_{k}", s) for k in _VERDICTS]
        cols += [("cf_applies", b), ("cf_note", s)] + [(f"cf_{k}", b) for k in _VERDICTS]
    cols += [("seconds", f64), ("worker", s), ("peak_rss_mb", f64)]
    return cols


def _check_study_wide(study: Study, points: list[Point]) -> None:
    """Refuse, before any computing, the mistakes that are the study's, not a point's (:class:`StudyError`).

    Axis and ``[set]`` names that are result columns; ``brackets`` that name no verdict of the base
    scenario's kind; and a study none of whose points is valid (a typo in ``[set]``, a ``[sweep]`` too
    long): the first point's error is quoted.
    """
    from collections import Counter

    names = _parameter_names(study)
    columns = Counter(c for c, _ in _columns(study, "f", "s", "b", "i"))
    result_columns = {c for c in columns if c not in names}
    clash = [n for n in names if columns[n] > 1]  # a parameter's column is also a result's
    if clash:
        raise StudyError(
            f"{study.source}: {', '.join(map(repr, clash))}: the name of a result column; rename the "
            f"axis or [set] key (result columns include {', '.join(sorted(result_columns)[:8])}, ...)"
        )
    valid = [p for p in points if p.error is None]
    if points and not valid:
        raise StudyError(f"{study.source}: no point of the study is valid; the first: {points[0].error}")
    if study.model.compute == "sweep" and study.model.sweep_spec.brackets and valid:
        from verify.interface import verifier_for

        labels = verifier_for(valid[0].scenario).labels
        unknown = [k for k in study.model.sweep_spec.brackets if k not in labels]
        if unknown:
            raise StudyError(
                f"{study.source} [sweep]: brackets: {', '.join(map(repr, unknown))} is no verdict of "
                f"this scenario; one of {', '.join(labels)}"
            )


def _invalid_row(point: Point) -> dict:
    row = {"index": point.index, "key": point.key, "status": "invalid", "message": point.error, "seconds": 0.0}
    row.update(point.values)
    row.update(point.settings)
    return row


# ------------------------------------------------------------------------------------ the run
def _warm(payload: dict) -> None:
    """Compile or load the numba kernels of a point's kind: one coarse check (run once per worker)."""
    model = StudyModel.model_validate(payload["model"])
    scenario = scenario_from_data(payload["document"], payload["source"], payload["name"], folder=payload.get("folder"))
    spec = model.sweep_spec if model.compute == "sweep" else model.check_spec
    res = 4 * (spec.resolution or scenario.sweep.get("resolution") or scenario.grid.get("resolution") or 1.0)
    ares = 4 * (
        spec.angle_resolution or scenario.sweep.get("angle_resolution") or scenario.grid.get("angle_resolution") or 1.0
    )
    from verify.interface import verifier_for

    d = (
        _sweep_values(model, scenario)[0]
        if model.compute == "sweep"
        else evaluate(model.check_spec.d, {k: v for k, v in payload["values"].items() if "." not in k})
    )
    try:
        verifier_for(scenario, resolution=res, angle_resolution=ares).check(d)
    except (ValueError, MemoryError):
        pass


def _client(scheduler: str | None, workers: int | None):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise StudyError(f"studies run on dask.distributed: {INSTALL_HINT}") from None
    if scheduler is not None:
        probe_scheduler(scheduler)
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise StudyError(f"--scheduler {scheduler!r}: cannot connect ({exc})") from None
        return client, None
    import logging

    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        scheduler_port=0,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster


#: Seconds a scheduler's address has to accept a connection and to speak first.
PROBE_SECONDS = 5.0


def probe_scheduler(address: str, timeout: float = PROBE_SECONDS) -> None:
    """A :class:`StudyError` within ``timeout`` s unless ``address`` (``tcp://host:port``) looks like a Dask scheduler.

    A Dask scheduler sends its handshake as soon as a connection is accepted; a server of another
    protocol (HTTP waits for a request) sends nothing, and dask's own client would then hang or
    misread the first bytes. Addresses of other schemes (``tls://``, ``inproc://``) are left to dask.
    """
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp":
        return
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or not port:
        raise StudyError(f"--scheduler {address!r}: give tcp://HOST:PORT")
    try:
        with socket.create_connection((host, port), timeout=timeout) as sock:
            sock.settimeout(timeout)
            first = sock.recv(8)
    except TimeoutError:
        raise StudyError(
            f"--scheduler {address!r}: the server said nothing within {timeout:g} s: not a Dask "
            "scheduler (a web server?); give the scheduler's address (e.g. tcp://host:8786)"
        ) from None
    except OSError as exc:
        raise StudyError(f"--scheduler {address!r}: cannot connect ({exc.strerror or exc})") from None
    if not first:
        raise StudyError(f"--scheduler {address!r}: the server closed the connection: not a Dask scheduler")


def _register_warmup(client, payload: dict) -> None:
    from distributed import WorkerPlugin

    class WarmNumba(WorkerPlugin):
        """Warm the numba caches once per worker (also on a worker that replaces a dead one)."""

        name = "caging-verify-warm-numba"

        def __init__(self, payload):
            self.payload = payload

        def setup(self, worker):
            _warm(self.payload)

    client.register_plugin(WarmNumba(payload))


def run_study(
    study: Study,
    out,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool | None = None,
    retries: int = 2,
) -> StudyReport:
    """Compute the study's points not yet saved in ``out`` on dask.distributed; save each row as it finishes.

    Parameters
    ----------
    study : Study
    out : path-like
        The results directory (:mod:`verify.study.store`).
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://host:8786``); default a local cluster.
    workers : int, optional
        Workers of the local cluster (one thread each); default all cores.
    progress : bool, optional
        A progress bar on stderr; default when stderr is a terminal.
    retries : int
        Extra attempts of a point whose task fails (a worker that dies is handled by
        the scheduler, which reschedules its points).

    Returns
    -------
    StudyReport

    Raises
    ------
    StudyInterrupted
        On Ctrl-C, after the cluster is closed; the saved rows stay.
    """
    start = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise StudyError(f"--workers must be an integer >= 1, got {workers!r}")
    points = study_points(study)
    _check_study_wide(study, points)
    store = StudyStore(out, study.manifest(len(points)), row_schema(study))
    done = store.done()
    already = sum(p.key in done for p in points)
    for p in points:
        if p.error is not None and p.key not in done:
            store.write(_invalid_row(p))
            done.add(p.key)
    todo = sorted((p for p in points if p.key not in done), key=lambda p: _spread(p.index, len(points)))
    n_workers, where = 0, scheduler or "local"
    if todo:
        client, cluster = _client(scheduler, workers)
        try:
            n_workers = len(client.scheduler_info().get("workers", {})) or (workers or os.cpu_count() or 1)
            _register_warmup(client, _payload(study, todo[0]))
            _compute(client, study, todo, store, progress, retries)
        except KeyboardInterrupt:
            saved = len(store.done() & {p.key for p in points})
            _close(client, cluster)
            raise StudyInterrupted(saved, len(points), str(out)) from None
        _close(client, cluster)
    results = store.consolidate()
    table = store.table()
    store.close()
    statuses = table.column("status").to_pylist()
    by_status = {s: statuses.count(s) for s in sorted(set(statuses))}
    return StudyReport(
        study.name,
        str(out),
        str(results),
        len(points),
        already,
        len(todo),
        by_status,
        time.perf_counter() - start,
        n_workers,
        where,
        store.notes,
    )


def _spread(index: int, n: int) -> int:
    """The bit-reversed ``index`` of ``n`` points, the order in which points are submitted.

    The first points done are then spread over the whole grid, so that an interrupted
    study already covers it coarsely.
    """
    bits = max(1, (n - 1).bit_length())
    return int(format(index, f"0{bits}b")[::-1], 2)


def _compute(client, study: Study, todo: list, store: StudyStore, progress, retries: int) -> None:
    from distributed import as_completed

    futures = {
        client.submit(
            compute_point, _payload(study, p), key=f"caging-point-{p.index}-{p.key}", pure=False, retries=retries
        ): p
        for p in todo
    }
    bar = None
    if progress is None:
        progress = sys.stderr.isatty()
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc=f"study {study.name}", unit="point", file=sys.stderr)
    try:
        for fut in as_completed(futures):
            p = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # a point whose worker died too often (KilledWorker), or a bug
                row = _invalid_row(p)
                row.update(
                    status="failed", message=f"{p.source}: {type(exc).__name__}: {' '.join(str(exc).split())}"[:2000]
                )
            store.write(row)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()


def _close(client, cluster) -> None:
    try:
        client.close(timeout=10)
        if cluster is not None:
            cluster.close(timeout=10)
    except Exception:  # noqa: BLE001 - closing after Ctrl-C: nothing left to save
        pass
