"""A study's own mistakes are found before any point is computed, with one line naming them (exit 2)."""

import http.server
import socket
import threading
import time

import pytest

from verify.cli import main
from verify.study import load_study, run_study
from verify.study.runner import probe_scheduler
from verify.study.schema import StudyError, evaluate

pytest.importorskip("pyarrow")

BASE = """\
name = "tiny"
scenario = "disc-3f"
compute = "sweep"
[axes]
r = [6.0, 7.0]
[set]
"hand.r_rigid" = "{expr}"
[sweep]
from = 26.0
to = 32.0
step = 2.0
resolution = 2.0
angle_resolution = 10.0
tolerance = 0.5
{extra}
"""


def _study(tmp_path, expr="r", extra="", axes=None):
    text = BASE.format(expr=expr, extra=extra)
    if axes is not None:
        text = text.replace("r = [6.0, 7.0]", axes)
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


@pytest.fixture
def no_cluster(monkeypatch):
    """Fail the test if a cluster is started (the study should stop before)."""
    from verify.study import runner

    def refuse(*args, **kwargs):
        raise AssertionError("a cluster was started before the study's mistake was found")

    monkeypatch.setattr(runner, "_client", refuse)


@pytest.mark.parametrize(
    "expr, extra, axes, needle",
    [
        ("r", "", "r = [6.0, 7.0]\nstatus = [1.0]", "'status': the name of a result column"),
        ("r", 'brackets = ["grsap"]', None, "brackets: 'grsap' is no verdict of this scenario"),
        ("r / (r - r)", "", None, "no point of the study is valid; the first: .* division by zero"),
        ("r", "", 'r = [6.0, 7.0]\n"object.radiuss" = [20.0]', "no point of the study is valid"),
    ],
)
def test_study_wide_mistakes_stop_before_computing(tmp_path, no_cluster, expr, extra, axes, needle, capsys):
    path = _study(tmp_path, expr, extra, axes)
    with pytest.raises(StudyError, match=needle):
        run_study(load_study(path), tmp_path / "out", workers=1, progress=False)
    assert main(["study", str(path), "--out", str(tmp_path / "out2"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("caging-verify: error: ") and err.count("\n") == 1


@pytest.mark.parametrize(
    "text, needle",
    [
        ("1 / (t - 10)", "division by zero"),
        ("sqrt(t - 20)", "math domain"),
        ("t ** 1000", "range|overflow"),
        ("(-t) ** 0.5", "not a real number"),
    ],
)
def test_an_expression_that_fails_names_itself_and_the_point(text, needle):
    with pytest.raises(ValueError, match=rf"\[set\] object.W1 = '.*' at t = 10: .*({needle})"):
        evaluate(text, {"t": 10.0}, where="[set] object.W1")


def test_out_is_locked_while_a_study_runs(tmp_path):
    from verify.study.runner import row_schema
    from verify.study.store import StudyStore

    study = load_study(_study(tmp_path))
    first = StudyStore(tmp_path / "out", study.manifest(2), row_schema(study))
    with pytest.raises(StudyError, match="another study run is using it"):
        StudyStore(tmp_path / "out", study.manifest(2), row_schema(study))
    first.close()
    StudyStore(tmp_path / "out", study.manifest(2), row_schema(study)).close()


def test_a_damaged_point_file_is_removed_and_said(tmp_path):
    from verify.study.runner import row_schema
    from verify.study.store import StudyStore

    study = load_study(_study(tmp_path))
    StudyStore(tmp_path / "out", study.manifest(2), row_schema(study)).close()
    (tmp_path / "out" / "points" / "000000-abc.parquet").write_bytes(b"")
    (tmp_path / "out" / "points" / "000001-def.parquet").write_bytes(b"PAR1 truncated")
    store = StudyStore(tmp_path / "out", study.manifest(2), row_schema(study))
    assert len(store.notes) == 2 and store.done() == set()
    store.close()


def test_a_scheduler_address_that_does_not_speak_dask_fails_fast():
    server = http.server.HTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        start = time.perf_counter()
        with pytest.raises(StudyError, match="said nothing within 1 s: not a Dask scheduler"):
            probe_scheduler(f"tcp://127.0.0.1:{server.server_port}", timeout=1.0)
        assert time.perf_counter() - start < 5
    finally:
        server.shutdown()
        server.server_close()
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(StudyError, match="cannot connect"):
        probe_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)
    with pytest.raises(StudyError, match="give tcp://HOST:PORT"):
        probe_scheduler("tcp://nohost")
