"""design: certified margins at a setting, the best setting, and what is not available for a kind."""

import json
import math

import pytest

from tests.helpers.shapes import DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT
from verify.cli import main
from verify.design import design_text, run_design
from verify.interface import verifier_for
from verify.scenario import load_scenario


def test_robust_grasp_is_implied_by_shrunk_fingers():
    """disc-3f at r_d = 28: clearance 1 mm at q_obj.

    The disc (R 20) among fingers (r 7) at 28 survives no change beyond that clearance.
    """
    v = verifier_for(load_scenario("disc-3f"))
    assert v.robust_grasp(28.0, 0.0)[0]
    ok, why = v.robust_grasp(28.0, 1.2)  # beyond q_obj's clearance: not provable
    assert not ok and "clearance" in why
    assert v.finger_speed == pytest.approx(1.0)
    shrunk = v.with_finger_change(-0.5)
    assert shrunk.scenario.hand_spec["r_rigid"] == 6.5 and v.scenario.hand_spec["r_rigid"] == 7.0


def test_pose_tolerance_is_a_free_box():
    v = verifier_for(load_scenario("H"))
    r = v.check(31.0)
    tol = v.pose_tolerance(r)
    assert tol["xy_mm"] > 0 and tol["theta_deg"] > 0
    # Every configuration of the box is free (exact clearance at its corners, beyond the error).
    from cspace.clearance import clearance

    x, y, t = v.scenario.pose
    a, b = tol["xy_mm"], tol["theta_deg"]
    corners = [(x + sx * a, y + sy * a, t + st * b) for sx in (-1, 1) for sy in (-1, 1) for st in (-1, 1)]
    assert clearance(v.obj.rigid, v.hand.centres(31.0), v.hand.rigid_radii, corners).min() > 0


@pytest.mark.slow
def test_design_disc_3f_small_scan():
    s = load_scenario("disc-3f")
    v = verifier_for(s)
    result = run_design(v, settings=3, time_limit=5.0)
    assert result.grasp_range is not None and result.grasp_range[0] < 28.0 < result.grasp_range[1]
    best = result.best
    assert best is not None and best.grasp == "proven"
    assert best.margins["d-margin"] >= result.paper.margins["d-margin"]
    # d-margin is certified: the interval it claims lies inside the range where the grasp holds, by hand
    # 27 <= r_d < 29 mm (tests/helpers/shapes.py); and sharp: the middle setting of the scan is about 1 mm
    # from both ends, and the sweep's interval proofs come within its tolerance (0.25 mm) of each.
    m = best.margins["d-margin"]
    err = s.object_model().polygonization_error
    assert DISC_3F_FREE_AT - err <= best.d - m and best.d + m <= DISC_3F_SOFT_FITS_AT + err, (best.d, m)
    assert m >= 0.6, best.margins
    assert result.grasp_covered and "for every r_d" in design_text(result)
    assert "escape-energy" in result.unavailable
    doc = result.to_dict()
    assert doc["objective"] == "d-margin" and json.dumps(doc, allow_nan=False)


def test_loop_has_no_pose_tolerance():
    v = verifier_for(load_scenario("four-bar"))
    with pytest.raises(ValueError, match="no distinguished pose"):
        v.pose_tolerance(None)
    with pytest.raises(ValueError, match="not available"):
        verifier_for(load_scenario("six-bar")).robust_grasp(88.0, 0.1)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["design", "cross", "--objective", "escape-energy"], "needs a [gravity] table"),
        (["design", "cross", "--plot", "x.bmp"], "suffix"),
        (["design", "cross", "--settings", "1"], "--settings must be a number from 2 to 1000"),
    ],
)
def test_design_cli_errors(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err


def test_escape_energy_margin_is_infinite_in_a_cage():
    v = verifier_for(load_scenario("cross-vertical"))
    assert math.isinf(v.escape_energy(65.0).energy_lower_mj)


@pytest.mark.slow
def test_a_robust_range_never_reaches_below_the_least_setting(capsys):
    # Bodies on a string: the tip gap d_tip is a distance; the best setting is 0, its range starts there.
    from verify.cli import main

    assert main(["design", "cuboids"]) == 0
    best = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("best:"))
    assert "in [0, " in best and "[-" not in best


@pytest.mark.slow
def test_design_cross_margins_come_from_the_covered_range():
    # The cross's grasp holds for d_mn in [42.144, 66.07] (the sweep's brackets, by the closed form and the
    # verifier): the middle setting has almost 12 mm on each side, the paper's 65 mm about 1 mm.
    result = run_design(verifier_for(load_scenario("cross")))
    assert result.grasp_covered and result.grasp_range[0] <= 42.25 and result.grasp_range[1] >= 65.95
    assert result.best.margins["d-margin"] >= 11.8
    assert result.paper.margins["d-margin"] >= 0.9
    lo, hi = result.grasp_range
    for p in result.points:  # no setting is both inside the proven range and unknown
        assert p.grasp == "proven" or not lo <= p.d <= hi, p
        assert lo - 1e-9 <= p.d - p.margins["d-margin"] and p.d + p.margins["d-margin"] <= hi + 1e-9


def test_finger_margin_of_a_swept_radius_shrinks_the_swept_radius(tmp_path):
    # Disc R = 20 with a 2 mm soft layer among three fingers at r_d = 28, their radius r swept: q_obj is
    # free while r <= 8 and the soft layer squeezed while 22 + r > 28, r > 6. At r = 6.8 the clearance at
    # q_obj is 1.2 mm but the grasp survives shrinking by less than 0.8 mm only.
    path = tmp_path / "swept.toml"
    path.write_text(
        'name = "swept"\n[object]\nshape = "disc"\nradius = 20.0\n[soft]\noffset = 2.0\n'
        '[hand]\ntype = "three-finger"\nr_rigid = 7.0\nswept = "r_rigid"\nsetting = 28.0\n'
        "[grid]\nresolution = 0.25\nangle_resolution = 2.0\n"
    )
    v = verifier_for(load_scenario(str(path)))
    assert v.robust_grasp(6.8, 0.3)[0]
    ok, why = v.robust_grasp(6.8, 0.95)
    assert not ok, why
