"""Design studies on dask.distributed: a tiny study of the disc, resume, a changed study, 1 vs 2 workers.

The points are the three-fingered disc (``disc-3f``) at 2 mm x 10 degree cells over a few mm of r_d:
well under a second each, so that the cost is the cluster's start (a few seconds per run).
"""

import json
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from tests.helpers import REPO  # noqa: E402
from verify.cli import main  # noqa: E402
from verify.study import VOLATILE_COLUMNS, load_study, run_study, study_points  # noqa: E402
from verify.study.schema import StudyError  # noqa: E402

TINY = """\
name = "tiny"
scenario = "disc-3f"
compute = "sweep"
[axes]
"object.radius" = [19.0, 20.0]
r = [6.0, 7.0]
[set]
"hand.r_rigid" = "r"
[sweep]
from = 26.0
to = 32.0
step = 2.0
resolution = 2.0
angle_resolution = 10.0
tolerance = 0.5
"""


def _study(tmp_path: Path, text: str = TINY) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(text)
    return path


def _rows(results) -> list[dict]:
    table = pq.read_table(results)
    return [{k: v for k, v in row.items() if k not in VOLATILE_COLUMNS} for row in table.to_pylist()]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny study computed once with 2 workers: (study file, results directory, rows)."""
    tmp = tmp_path_factory.mktemp("study")
    path = _study(tmp)
    out = tmp / "out2"
    report = run_study(load_study(path), out, workers=2, progress=False)
    assert report.computed == 4 and report.by_status == {"ok": 4}
    return path, out, _rows(report.results)


def test_points_validated_before_computing(tmp_path):
    bad = TINY.replace('[set]\n"hand.r_rigid" = "r"', '[set]\n"hand.r_rigid" = "r - 6.5"')
    points = study_points(load_study(_study(tmp_path, bad)))
    assert [p.error is None for p in points] == [False, True, False, True]
    assert "point 0 (object.radius = 19, r = 6)" in points[0].error and "r_rigid" in points[0].error


@pytest.mark.slow
def test_rows_one_per_point_with_brackets(reference):
    _, out, rows = reference
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    assert all(r["status"] == "ok" and r["rigid_caging_upper_lo"] < r["rigid_caging_upper_hi"] for r in rows)
    # r_d of the escape grows with the disc and the fingers: 2 (R + r) / sqrt(3) (see disc-3f.toml)
    for r in rows:
        true = 2 * (r["object.radius"] + r["r"]) / 3**0.5
        assert r["rigid_caging_upper_lo"] - 1e-9 <= true <= r["rigid_caging_upper_hi"] + 1e-9
    assert json.loads((out / "study.json").read_text())["points"] == 4


@pytest.mark.slow
def test_one_worker_gives_the_same_rows(reference, tmp_path):
    path, _, rows = reference
    report = run_study(load_study(path), tmp_path / "out1", workers=1, progress=False)
    assert _rows(report.results) == rows


def test_resume_computes_only_missing_points(reference, tmp_path):
    path, out, rows = reference
    # A run interrupted after two points: their rows only (as the store leaves them), no results file.
    partial = tmp_path / "partial"
    partial.mkdir()
    (partial / "points").mkdir()
    (partial / "study.json").write_text((out / "study.json").read_text())
    table = pq.read_table(out / "results.parquet")
    for i in (0, 2):
        row = table.slice(i, 1)
        pq.write_table(row, partial / "points" / f"{i:06d}-{row.column('key')[0].as_py()}.parquet")
    report = run_study(load_study(path), partial, workers=1, progress=False)
    assert (report.already_saved, report.computed) == (2, 2)
    assert _rows(report.results) == rows
    again = run_study(load_study(path), partial, workers=1, progress=False)
    assert again.computed == 0 and _rows(again.results) == rows


def test_changed_study_is_refused(reference, tmp_path):
    path, out, _ = reference
    changed = _study(tmp_path, TINY.replace("tolerance = 0.5", "tolerance = 0.25"))
    with pytest.raises(StudyError, match="holds results of another study.*study file or its base scenario changed"):
        run_study(load_study(changed), out, workers=1, progress=False)


def test_cli_study_json_and_errors(reference, tmp_path, capsys):
    path, out, _ = reference
    assert main(["study", str(path), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"] == 4 and doc["computed"] == 0 and doc["by_status"] == {"ok": 4}
    bad = _study(tmp_path, TINY.replace("tolerance", "tolerence"))
    assert main(["study", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"caging-verify: error: {bad} [sweep]: unknown key 'tolerence'; did you mean 'tolerance'?"


@pytest.mark.slow
def test_ctrl_c_saves_rows_and_says_how_to_resume(tmp_path):
    """Ctrl-C (SIGINT) mid-study: exit 130, the saved rows counted; the rerun computes only the rest."""
    import os
    import signal
    import subprocess
    import sys
    import time

    path = _study(tmp_path, TINY.replace("[19.0, 20.0]", "[18.0, 19.0, 20.0, 21.0]"))
    out = tmp_path / "out"
    # A shell may start this process with SIGINT ignored (a background job): restore Python's handler.
    code = (
        "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "from verify.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "study", str(path), "--out", str(out), "--workers", "1"],
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 240
    while not list((out / "points").glob("*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    saved = len(list((out / "points").glob("*.parquet")))
    assert proc.returncode == 130, err
    assert f"interrupted: {saved} of 8 points saved in {out}; run the same command again" in err
    assert 1 <= saved < 8
    report = run_study(load_study(path), out, workers=1, progress=False)
    assert (report.already_saved, report.computed) == (saved, 8 - saved)
    assert len(_rows(report.results)) == 8


def test_the_study_command_prints_its_results():
    from verify.study import load_study, results_lines

    study = load_study(str(REPO / "benchmarks" / "studies" / "cross_family.toml"))
    lines = results_lines(study, str(REPO / "benchmarks" / "results" / "cross_family" / "results.parquet"), limit=3)
    assert lines[0].split() == [
        "t",
        "h",
        "status",
        "grasp_lower_lo",
        "grasp_lower_hi",
        "grasp_upper_lo",
        "grasp_upper_hi",
    ]
    assert len(lines) == 5 and lines[-1].startswith("  ... 205 more points")
