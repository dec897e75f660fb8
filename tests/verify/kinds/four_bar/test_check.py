"""The four-bar loop's check over (x, y, theta, phi) (verify/kinds/four_bar/): verdicts, closed-form ends, CLI, plot."""

import json
import math

import pytest

from conditions.four_bar import critical_half_distance
from cspace.grid import GridTooLargeError
from cspace.loops import (
    FourBarLoop,
    loop_values,
)
from tests.helpers.shapes import FOUR_BAR, four_bar_hand, four_bar_loop
from verify.cli import main
from verify.kinds.four_bar.check import check_loop, check_loop_scenario
from verify.kinds.polygon.check import PROVEN, REFUTED
from verify.scenario import ScenarioError, load_scenario
from verify.sweeps import run_sweep

# The paper's loop and hand (Eq. 25): a = 79.9, t = 3.7, r_rigid = 7, r_soft = 10.5 mm.
LOOP = four_bar_loop()
HAND = four_bar_hand()
B_RIGID = critical_half_distance(FOUR_BAR["a"], FOUR_BAR["t"], FOUR_BAR["r_rigid"])  # 47.814 mm: 2 b = 95.63 mm
B_SOFT = critical_half_distance(FOUR_BAR["a"], FOUR_BAR["t"], FOUR_BAR["r_soft"])  # 40.963 mm: 2 b = 81.93 mm


def _fingers(d):
    return HAND.centres(d), HAND.rigid_radii, HAND.soft_radii


def test_paper_setting_is_a_grasp_with_a_witness():
    r = check_loop(LOOP, HAND, 88.8)
    assert r.verdict == {"rigid_caging": PROVEN, "soft_deformation": PROVEN, "grasp": PROVEN}
    w = r.witnesses["rigid_caging"]
    v = loop_values(LOOP, *_fingers(88.8), [(w["x_mm"], w["y_mm"], w["theta_deg"], w["phi_deg"])])[0]
    assert v[0] > 0 and v[2] == 1.0 and v[0] == pytest.approx(w["rigid_clearance_mm"])
    # Near the critical state the caged set lies around phi = 2 alpha* and its image (theta + 90,
    # 180 - phi); a square rhombus (phi = 90) cannot hold d = 88.8 mm (its inner square's diagonal is
    # sqrt(2) (a - 2 (r + t)) = 82.7 mm), so the two are separate components.
    assert r.components["count"] == 2


@pytest.mark.parametrize(
    "end,values,closed",
    [("rigid_caging_upper", [94.0, 97.0], 2 * B_RIGID), ("soft_deformation_lower", [80.0, 84.0], 2 * B_SOFT)],
)
@pytest.mark.slow
def test_closed_form_ends_lie_inside_the_numeric_brackets(end, values, closed):
    s = load_scenario("four-bar")
    res = run_sweep(s, values, resolution=2.0, angle_resolution=2.0, tolerance=0.2, progress=False)
    b = res.critical[end]
    assert b.lo <= closed <= b.hi and b.width <= 0.2, b
    assert not res.findings
    # Both ends are decided: proven on one side, refuted on the other.
    key = end.rsplit("_", 1)[0]
    lo = check_loop(LOOP, HAND, b.lo, resolution=2.0, angle_resolution=2.0, refine=8)
    hi = check_loop(LOOP, HAND, b.hi, resolution=2.0, angle_resolution=2.0, refine=8)
    assert {lo.verdict[key], hi.verdict[key]} == {PROVEN, REFUTED}


@pytest.mark.parametrize("d", [0.0, 5.0, 10.0, 20.0, 40.0])
def test_too_short_loop_is_refuted_everywhere(d):
    # a = 20: the rhombus's inradius a sin(phi) / 2 <= 10 mm is below t + r = 10.7 mm, so no
    # surrounding configuration keeps the links off a rigid finger, at any d.
    r = check_loop(FourBarLoop(20.0, 3.7), HAND, d)
    assert r.verdict["rigid_caging"] == REFUTED and r.verdict["grasp"] == REFUTED
    assert r.witnesses["rigid_caging"] is None


def test_bad_check_input_is_refused():
    with pytest.raises(GridTooLargeError, match="memory budget"):
        check_loop(LOOP, HAND, 88.8, memory_budget_gb=0.01)
    with pytest.raises(ValueError, match="d must be finite"):
        check_loop(LOOP, HAND, math.inf)
    # a zero cell size is an error, not "use the scenario's" (0 is falsy)
    for option in ("--resolution", "--angle-resolution", "--memory-budget"):
        assert main(["check", "four-bar", "--d", "88.8", option, "0"]) == 2


def test_bad_scenario_object_is_refused(tmp_path):
    from pathlib import Path

    text = Path(load_scenario("four-bar").source).read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("t = 3.7", "t = -3.7"))
    with pytest.raises(ScenarioError, match=r"\[object\]: t: must be"):
        check_loop_scenario(load_scenario(bad), 88.8)
    bad.write_text(text.replace("t = 3.7", "t = 3.7\nb = 2.0"))
    with pytest.raises(ScenarioError, match="unknown key"):
        check_loop_scenario(load_scenario(bad), 88.8)


def test_cli_check_and_sweep(capsys):
    assert main(["check", "four-bar", "--d", "88.8", "--resolution", "2", "--angle-resolution", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["verdict"]["grasp"] == PROVEN and doc["closed_form"]["applies"] and doc["closed_form"]["grasp"]
    w = doc["witnesses"]["rigid_caging"]
    assert w["axes"] == ["x_mm", "y_mm", "theta_deg", "phi_deg"] and w["clearance_mm"] > 0
    assert doc["four_bar"]["witnesses"]["rigid_caging"]["rigid_clearance_mm"] == w["clearance_mm"]
    assert main(["check", "four-bar", "--d", "100"]) == 0
    assert "refuted" in capsys.readouterr().out
    assert (
        main(
            [
                "sweep",
                "four-bar",
                "--from",
                "94",
                "--to",
                "97",
                "--step",
                "3",
                "--resolution",
                "2",
                "--angle-resolution",
                "2",
                "--tolerance",
                "0.5",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "rigid_caging_upper" in out and "closed-form grasp range: 81.926 < d_mn <= 95.628 mm" in out
    assert main(["check", "four-bar", "--d", "88.8", "--memory-budget", "0.001"]) == 2
    assert "memory budget" in capsys.readouterr().err


def test_fingers_too_far_apart_for_any_window():
    # Each finger centre must lie within a - t - r_rigid = 69.2 mm of the loop's centre: at d = 140 mm
    # the two discs of that radius do not meet, so nothing is caged and no grid is needed.
    r = check_loop(LOOP, HAND, 140.0)
    assert r.grid is None and r.verdict["rigid_caging"] == REFUTED and r.verdict["grasp"] == REFUTED
    assert "do not meet" in r.reasons["rigid_caging"]


def test_plot_loop_witnesses(tmp_path, capsys):
    # The figure of witnesses: one panel per check; the CLI draws the check at D.
    from verify.kinds.four_bar.plots import plot_loop_checks

    scenario = load_scenario("four-bar")
    result = check_loop_scenario(scenario, 88.8, resolution=2.0, angle_resolution=2.0)
    out = plot_loop_checks([result], LOOP, HAND, tmp_path / "w.png")
    assert out.exists() and out.stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"must end in .png, .svg or .pdf"):
        plot_loop_checks([result], LOOP, HAND, tmp_path / "w.jpg")
    with pytest.raises(ValueError, match="at least one"):
        plot_loop_checks([], LOOP, HAND, tmp_path / "w.png")
    assert main(["plot", "four-bar", "--d", "97", "--out", str(tmp_path / "c.svg"), "--resolution", "2"]) == 0
    assert "witness configuration written" in capsys.readouterr().out
    assert (tmp_path / "c.svg").exists()
