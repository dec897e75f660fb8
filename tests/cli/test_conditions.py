"""`caging-verify conditions` and scenario files: the JSON contract and clear errors."""

import json
import re
import subprocess
import sys

import pytest

from verify.cli import main
from verify.scenario import ScenarioError, builtin_scenarios, load_scenario


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_builtin_scenarios_exist():
    assert {"cross", "four-bar", "cuboids"} <= set(builtin_scenarios())


def test_conditions_cross_json_contract(capsys):
    doc = run_json(capsys, "conditions", "cross", "--json")
    assert (doc["scenario"], doc["parameter"], doc["unit"]) == ("cross", "d_mn", "mm")
    rc = doc["rigid_caging"]
    assert rc["lower"] == pytest.approx(42.1436, abs=1e-4) and rc["lower_inclusive"] is True
    assert rc["upper"] == pytest.approx(66.0770, abs=1e-4) and rc["upper_inclusive"] is False
    assert rc["binding"] == {"lower": "Eq. 20", "upper": "Eq. 11"}
    sd = doc["soft_deformation"]
    assert sd["lower"] is None and sd["upper"] == pytest.approx(72.0069, abs=1e-4)
    assert doc["grasp"]["upper"] == rc["upper"] and doc["grasp"]["lower"] == rc["lower"]
    assert doc["paper_setting"] == 65.0 and doc["paper_setting_in_grasp_range"] is True


def test_conditions_four_bar_and_cuboids(capsys):
    doc = run_json(capsys, "conditions", "four-bar", "--json")
    g = doc["grasp"]
    assert (round(g["lower"], 1), g["lower_inclusive"], round(g["upper"], 1), g["upper_inclusive"]) == (
        81.9,
        False,
        95.6,
        True,
    )  # Eq. 25
    assert doc["paper_setting"] == 88.8
    doc = run_json(capsys, "conditions", "cuboids", "--json")
    assert doc["parameter"] == "d_tip"
    assert round(doc["rigid_caging"]["upper"], 1) == 5.0  # Eq. 39
    assert doc["rigid_caging"]["binding"]["upper"] == "Eq. 26"
    assert round(doc["soft_deformation"]["upper"], 1) == 9.8  # Eq. 40
    assert doc["paper_setting"] == 4.0


def test_conditions_human_readable(capsys):
    assert main(["conditions", "cross"]) == 0
    out = capsys.readouterr().out
    assert "42.1 <= d_mn < 66.1" in out and "Eq. 20" in out and "Eq. 11" in out
    assert "d_mn = 65.0 (inside the grasp range)" in out


def test_user_scenario_file_and_errors(tmp_path, capsys):
    from pathlib import Path

    text = Path(load_scenario("cross").source).read_text()
    f = tmp_path / "mine.toml"
    f.write_text(text.replace("W3 = 99.7", "W3 = 70.0"))
    assert main(["conditions", str(f)]) == 2
    assert "soft part must contain the rigid part: W3 must be >= W1" in capsys.readouterr().err
    f.write_text(text + "\ncolour = 'red'\n")
    with pytest.raises(ScenarioError, match="unknown key"):
        load_scenario(f)
    assert main(["conditions", "no-such-scenario"]) == 2
    assert "no scenario 'no-such-scenario'" in capsys.readouterr().err
    f.write_text("name = [")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(f)


def test_help_mentions_units_and_equations():
    out = subprocess.run(
        [sys.executable, "-m", "verify", "conditions", "--help"], capture_output=True, text=True, check=True
    ).stdout
    assert "mm" in out and "Eqs. 11-13" in out and "Eq. 38" in out
    out = subprocess.run([sys.executable, "-m", "verify", "--help"], capture_output=True, text=True, check=True).stdout
    assert "millimetres" in out and "degrees" in out


def test_check_json_contract(capsys):
    doc = run_json(capsys, "check", "cross", "--d", "60", "--resolution", "1.0", "--angle-resolution", "1.0", "--json")
    assert (doc["scenario"], doc["parameter"], doc["d"], doc["unit"]) == ("cross", "d_mn", 60.0, "mm")
    assert doc["grid"]["cell_mm"] == 1.0 and doc["grid"]["cell_deg"] == 1.0
    assert doc["grid"]["theta_period_deg"] == 180.0 and len(doc["grid"]["shape"]) == 3
    assert set(doc["verdict"]) == {"q_obj_free", "rigid_caging", "soft_deformation", "grasp", "eq10_soft_ics_empty"}
    assert doc["verdict"]["q_obj_free"] == "proven" and doc["verdict"]["rigid_caging"] == "proven"
    assert {"q_component", "soft_ics"} <= set(doc["volumes"])
    # The cage's volume is bounded both ways; the soft part's components count the whole grid's
    # (it is classified and labelled everywhere for Eq. 10), the rigid part is filled from q_obj only.
    q_vol = doc["volumes"]["q_component"]
    assert 0 < q_vol["lower"] <= q_vol["upper"] and q_vol["reaches_q_dist"] is False
    assert doc["components"]["soft_possibly_free"] >= 1 and "rigid_possibly_free" not in doc["components"]
    assert doc["seconds"] > 0


def test_check_human_readable_and_errors(capsys):
    assert main(["check", "cross", "--d", "80", "--resolution", "1", "--angle-resolution", "2"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"rigid-part caging \(Eqs. 7-9\) +refuted", out) and "escape path" in out
    assert main(["check", "cross", "--d", "65", "--resolution", "0.01"]) == 2
    assert "memory budget" in capsys.readouterr().err
    # the jaw-window passage check (verify.kinds.string_bodies.check)
    assert main(["check", "cuboids", "--d", "4"]) == 0
    assert re.search(r"caging-based grasp +proven", capsys.readouterr().out)
    assert main(["plot", "five-bar", "--d", "88", "--out", "unused.png"]) == 2  # loops change shape
    assert "a loop changes shape" in capsys.readouterr().err


def test_conditions_loads_neither_numba_nor_scipy():
    """Start-up: the closed forms are pure Python; the cross's reads the scenario file alone (no numpy).

    The n-bar kind (strap) still loads numba: its loop geometry (cspace/nbar.py) is compiled code.
    """
    import os
    import subprocess
    import sys

    from tests.helpers import REPO as root

    code = (
        "import contextlib, io, sys\nfrom verify.cli import main\n"
        "seen = {}\n"
        "for name in ('cross', 'four-bar', 'cuboids', 'cylinders'):\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        assert main(['conditions', name]) == 0\n"
        "    seen[name] = sorted(m for m in ('numba', 'scipy', 'numpy', 'shapely') if m in sys.modules)\n"
        "print(seen)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(root))
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True, check=True
    ).stdout
    seen = eval(out)  # noqa: S307 (our own output)
    assert seen["cross"] == []
    assert all("numba" not in mods and "scipy" not in mods for mods in seen.values()), seen


def test_conditions_on_a_file_names_the_file_to_sweep(tmp_path, capsys):
    path = tmp_path / "my disc.toml"
    path.write_text(
        'name = "mine"\n[object]\nshape = "disc"\nradius = 20.0\n[hand]\ntype = "three-finger"\nr_rigid = 7.0\n'
    )
    main(["conditions", str(path)])
    err = capsys.readouterr().err
    assert f"caging-verify sweep '{path}'" in err, err  # the command it suggests runs as printed
    main(["conditions", "disc-3f"])
    assert "caging-verify sweep disc-3f)" in capsys.readouterr().err
