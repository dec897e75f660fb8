"""Bad input at the command line: one line on stderr naming the problem, before any computing."""

import pytest

from verify.cli import main
from verify.kinds.polygon import PolygonVerifier


@pytest.fixture
def no_computing(monkeypatch):
    """Fail the test if a polygon check runs at all."""

    def refuse(*args, **kwargs):
        raise AssertionError("a check ran before the bad input was refused")

    monkeypatch.setattr(PolygonVerifier, "_check", refuse)


def _one_line_error(capsys, *needles):
    err = capsys.readouterr().err
    assert err.startswith("caging-verify: error: ") and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["check", "disc-3f", "--d", "-28"], ["r_d is a distance", ">= 0 mm"]),
        (["check", "cross", "--d", "nan"], ["--d must be a number from -1e+06 to 1e+06 mm, got nan"]),
        (
            ["check", "cross", "--d", "65", "--resolution", "inf"],
            ["--resolution must be a number from 0.001 to 1000 mm"],
        ),
        (
            ["check", "cross", "--d", "65", "--angle-resolution", "1e-320"],
            ["--angle-resolution", "0.001 to 90 degrees"],
        ),
        (["sweep", "cross", "--plot", "no/such/dir/band.png"], ["--plot", "does not exist"]),
        (["sweep", "cross", "--plot", "band.bmp"], ["--plot", "suffix"]),
        (["sweep", "cross", "--tolerance", "0"], ["--tolerance must be a number from 1e-06 to 1000 mm"]),
        (["sweep", "cross", "--max-refine", "-1"], ["--max-refine must be a number from 0 to 8, got -1"]),
        (["sweep", "cross", "--max-refine", "100"], ["--max-refine must be a number from 0 to 8, got 100"]),
        (["design", "cross", "--settings", "100000000"], ["--settings must be a number from 2 to 1000"]),
        (
            ["escape", "cross", "--d", "80", "--time-limit", "1e9"],
            ["--time-limit must be a number from 0.001 to 86400 s"],
        ),
        (["escape", "cross", "--d", "80", "--seed", "-1"], ["--seed must be a number from 0 to"]),
        (["study", "benchmarks/studies/cross_family.toml", "--workers", "100000000"], ["--workers must be from 1"]),
        (["plot", "cross", "--d", "65", "--out", "."], ["--out", "suffix"]),
        (["plot", "cross", "--d", "65", "--out", "benchmarks"], ["--out", "suffix"]),
        (
            ["plot", "cross", "--d", "65", "--kind", "escape", "--out", "x.png", "--gif", "no/such/dir/x.gif"],
            ["--gif", "does not exist"],
        ),
    ],
)
def test_bad_options_are_refused_before_computing(capsys, no_computing, argv, needles):
    assert main(argv) == 2
    _one_line_error(capsys, *needles)


def test_ctrl_c_ends_with_exit_130_and_one_line(capsys, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(PolygonVerifier, "_check", interrupted)
    assert main(["check", "cross", "--d", "65"]) == 130
    assert capsys.readouterr().err == "caging-verify: interrupted\n"


def test_a_negative_setting_is_allowed_where_fingers_move_along_a_direction(capsys):
    # c-ring: the rod's centre at x_f = -1 mm, inside the ring: caged.
    assert main(["check", "c-ring", "--d", "-1", "--resolution", "1", "--angle-resolution", "2", "--json"]) == 0
    assert '"rigid_caging": "proven"' in capsys.readouterr().out


def test_an_output_path_that_is_a_directory_is_refused(capsys, no_computing, tmp_path):
    target = tmp_path / "figure.png"
    target.mkdir()
    assert main(["plot", "cross", "--d", "65", "--out", str(target)]) == 2
    _one_line_error(capsys, "--out", "is a directory")


def test_a_cold_numba_cache_is_announced_once_and_quiet_silences_it(tmp_path, monkeypatch, capsys):
    from cspace import config

    empty = tmp_path / "cspace"
    (empty / "__pycache__").mkdir(parents=True)
    assert not config.kernels_cached(str(empty), environ={})
    (empty / "__pycache__" / "_kernels.classify_grid-223.py311.nbi").write_bytes(b"")
    assert config.kernels_cached(str(empty), environ={})
    monkeypatch.setattr(config, "kernels_cached", lambda *a, **k: False)
    assert main(["conditions", "cross"]) == 0  # no kernel runs: no notice
    assert "compiling" not in capsys.readouterr().err
    main(["check", "cross", "--d", "30", "--quiet"])
    assert "compiling" not in capsys.readouterr().err
    main(["check", "cross", "--d", "30"])  # fingers inside the cross: answered at once, after the notice
    assert "compiling the numba kernels on first use" in capsys.readouterr().err
