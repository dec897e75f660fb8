"""Certified verdicts against answers known without this code."""

import math

import numpy as np
import pytest

from conditions.cross import no_interference_bound
from cspace import shapes
from cspace.grid import GridTooLargeError
from cspace.hands import two_finger_hand
from cspace.shapes import ObjectModel
from tests.helpers.shapes import c_ring_model, disc_model, one_finger
from verify.kinds.polygon.check import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, check_scenario, check_setting
from verify.scenario import load_scenario

VERDICTS = {PROVEN, REFUTED, UNKNOWN}


@pytest.mark.parametrize(
    "r, expected",
    [
        (6.0, PROVEN),  # 2r = 12 > g = 10: the finger cannot pass the slot (4 cells of 0.5 mm above)
        (4.0, REFUTED),  # 2r = 8 < g = 10: it slides out through the slot (4 cells below)
    ],
)
def test_c_ring_is_caged_iff_the_finger_is_wider_than_the_slot(r, expected):
    # The polygonized circles are inscribed: the true ring's arcs lie within the model's error of the polygon.
    obj = c_ring_model(10.0)
    result = check_setting(obj, one_finger(r), 0.0, (0, 0, 0), resolution=0.5, angle_resolution=2.0)
    assert result.verdict["q_obj_free"] == PROVEN
    assert result.verdict["rigid_caging"] == expected
    if expected == PROVEN:
        assert result.volumes["q_component"]["upper"] is not None
        assert result.volumes["q_component"]["lower"] <= result.volumes["q_component"]["upper"]
    else:
        assert result.volumes["q_component"]["reaches_q_dist"] is True


def test_disc_between_two_fingers_is_never_caged():
    obj = disc_model(10.0)
    for d in (34.0, 40.0, 60.0):  # (at d = 30 they touch it, and q_obj_free is honestly unknown)
        result = check_setting(obj, two_finger_hand(5.0), d, (0, 0, 0), resolution=0.5, angle_resolution=5.0)
        assert result.verdict["q_obj_free"] == PROVEN
        assert result.verdict["rigid_caging"] == REFUTED
        assert result.verdict["grasp"] == REFUTED


def test_object_far_from_the_hand_is_free_and_escapes():
    obj = ObjectModel(shapes.rectangle(20, 10), shapes.rectangle(20, 10), name="box")
    result = check_setting(obj, two_finger_hand(5.0), 40.0, (100.0, 80.0, 30.0), resolution=1.0, angle_resolution=5.0)
    assert result.verdict["q_obj_free"] == PROVEN
    assert result.verdict["rigid_caging"] == REFUTED
    assert result.verdict["soft_deformation"] == REFUTED  # it can sit anywhere out there undeformed


def test_pose_overlapping_a_finger_is_not_free():
    obj = ObjectModel(shapes.rectangle(20, 10), shapes.rectangle(20, 10), name="box")
    result = check_setting(obj, two_finger_hand(5.0), 40.0, (20.0, 0.0, 0.0), resolution=1.0, angle_resolution=5.0)
    assert result.q_clearance["rigid"] < 0
    assert result.verdict["q_obj_free"] == REFUTED
    assert result.verdict["rigid_caging"] == REFUTED and result.verdict["grasp"] == REFUTED


def test_paper_cross_is_grasped_at_65mm():
    """The paper grasped at d_mn = 65.0 mm (Fig. 10); the default 0.5 mm / 0.5 degree grid proves it."""
    result = check_scenario(load_scenario("cross"), 65.0)
    assert result.grid.cell_mm == 0.5 and result.grid.cell_deg == 0.5
    assert result.grid.period_deg == 180.0  # the soft cross (W3 != W4) is only 2-fold symmetric
    assert result.verdict == {
        "q_obj_free": PROVEN,
        "rigid_caging": PROVEN,
        "soft_deformation": PROVEN,
        "eq10_soft_ics_empty": EMPTY_AT_RESOLUTION,
        "grasp": PROVEN,
    }
    q = result.volumes["q_component"]
    assert 0 < q["lower"] <= q["upper"]


def test_paper_cross_below_the_no_interference_bound_is_not_free():
    sc = load_scenario("cross")
    eq20, _ = no_interference_bound(sc.closed_form_parameters())  # 42.14 mm
    result = check_scenario(sc, eq20 - 1.0, resolution=1.0, angle_resolution=2.0)
    assert result.verdict["q_obj_free"] == REFUTED
    result = check_scenario(sc, eq20 + 0.05, resolution=1.0, angle_resolution=2.0)
    assert result.verdict["q_obj_free"] == PROVEN  # fingers just clear of the concave corners


def test_closed_form_is_sufficient_for_the_cross():
    """Where Eq. 21 says the rigid part is caged, it is: the verifier proves the cage or leaves it unknown.

    (Eq. 21 is sufficient, so the truth there is "caged"; 1 mm cells may leave a setting near its ends undecided.)
    """
    sc = load_scenario("cross")
    rigid = sc.closed_form_ranges().rigid_caging
    decided = 0
    for d in np.linspace(rigid.lower + 0.1, rigid.upper - 0.1, 5):
        result = check_scenario(sc, float(d), resolution=1.0, angle_resolution=1.0)
        assert result.verdict["q_obj_free"] == PROVEN
        assert result.verdict["rigid_caging"] in (PROVEN, UNKNOWN), d
        decided += result.verdict["rigid_caging"] == PROVEN
    assert decided > 0, "no setting decided: nothing was checked"


def test_memory_budget_is_enforced():
    with pytest.raises(GridTooLargeError, match=r"grid of shape \(\d+, \d+, \d+\).*GB"):
        check_scenario(load_scenario("cross"), 65.0, resolution=0.05, angle_resolution=0.05)


def test_bad_arguments():
    sc = load_scenario("cross")
    with pytest.raises(ValueError, match="resolution must be finite and > 0 mm"):
        check_scenario(sc, 65.0, resolution=-1.0)
    with pytest.raises(ValueError, match="hand parameter d must be finite"):
        check_scenario(sc, float("nan"))


def test_sub_window_never_proves_what_needs_the_whole_component():
    """On a sub-window, a component cut by the window border is not whole.

    No cage, and no proof that the object cannot sit undeformed in it (a regression: soft_deformation
    was once 'proven' there).
    """
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    caged = check_setting(obj, hand, 64.0, sc.pose, resolution=1.0, angle_resolution=1.0)
    assert caged.verdict["rigid_caging"] == PROVEN
    x0, x1, y0, y1 = caged.q_component_window()[:4]
    window = (x0 - 3, x1 + 3, y0 - 3, y1 + 3)
    whole = check_setting(obj, hand, 70.0, sc.pose, resolution=0.5, angle_resolution=0.5)
    assert whole.verdict["soft_deformation"] == REFUTED
    part = check_setting(obj, hand, 70.0, sc.pose, resolution=0.5, angle_resolution=0.5, window=window)
    assert part.verdict["rigid_caging"] != PROVEN
    assert part.verdict["soft_deformation"] != PROVEN
    assert part.verdict["eq10_soft_ics_empty"] == UNKNOWN
    # Inside the cage the sub-window proves what the whole window proves.
    inner = check_setting(obj, hand, 64.0, sc.pose, resolution=0.5, angle_resolution=0.5, window=window)
    assert inner.verdict["rigid_caging"] == PROVEN and inner.verdict["soft_deformation"] == PROVEN


def test_touching_exactly_is_not_refuted():
    """At Eq. 20 the fingers touch the concave corners: rounding must not turn contact into overlap."""
    sc = load_scenario("cross")
    eq20, _ = no_interference_bound(sc.closed_form_parameters())
    result = check_scenario(sc, eq20, resolution=2.0, angle_resolution=5.0)
    assert abs(result.q_clearance["rigid"]) < 1e-9
    assert result.verdict["q_obj_free"] != REFUTED


def test_thick_soft_layer_with_an_open_cage_is_not_proven_soft():
    """Regression: the rigid part's labelling window cuts an open component.

    Soft deformation was once 'proven' on the cut part while the object escaped and sat undeformed far away.
    """
    rigid = shapes.rectangle(10, 10)
    obj = ObjectModel(rigid, rigid, name="box").with_soft(offset=40.0)
    result = check_setting(obj, one_finger(5.0), 0.0, (14.0, 0.0, 0.0), resolution=0.5, angle_resolution=2.0)
    assert result.verdict["rigid_caging"] == REFUTED
    # Escaped, the object sits undeformed far from the one finger: soft deformation is false, and decided.
    assert result.verdict["soft_deformation"] == REFUTED


def test_theta_sub_window_is_sound():
    """A sub-window may also cut theta (not periodic then: its first and last slices are border)."""
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    caged = check_setting(obj, hand, 64.0, sc.pose, resolution=1.0, angle_resolution=1.0)
    x0, x1, y0, y1, t0, t1 = caged.q_component_window()
    assert t0 < 45.0 < t1 and t1 - t0 < 180.0  # the cage turns through part of the period only
    window = (x0 - 2, x1 + 2, y0 - 2, y1 + 2, t0 - 3, t1 + 3)
    inner = check_setting(obj, hand, 64.0, sc.pose, resolution=0.5, angle_resolution=0.5, window=window)
    assert not inner.grid.periodic and inner.grid.ntheta < 360
    assert inner.verdict["rigid_caging"] == PROVEN and inner.verdict["soft_deformation"] == PROVEN
    narrow = (x0 - 2, x1 + 2, y0 - 2, y1 + 2, 40.0, 50.0)  # cuts the cage in theta: nothing is proven
    cut = check_setting(obj, hand, 64.0, sc.pose, resolution=0.5, angle_resolution=0.5, window=narrow)
    assert cut.verdict["rigid_caging"] == UNKNOWN and cut.verdict["soft_deformation"] != PROVEN


def test_results_without_eq10_place_the_cage_where_the_whole_check_does():
    """Regression: without Eq. 10 the rigid arrays were not placed into the result's grid.

    So the cage's window (used to aim local refinement) came out shifted.
    """
    sc = load_scenario("H")
    obj, hand = sc.object_model(), sc.hand()
    full = check_setting(obj, hand, 31.0, sc.pose, resolution=1.0, angle_resolution=1.0)
    lean = check_setting(obj, hand, 31.0, sc.pose, resolution=1.0, angle_resolution=1.0, eq10=False)
    assert full.verdict["rigid_caging"] == lean.verdict["rigid_caging"] == PROVEN
    assert lean.q_component_window() == full.q_component_window()


def test_theta_window_edge_on_the_pose_angle():
    """Regression: a theta range ending exactly at q_obj's angle once lost q_obj's cell."""
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    for window in [(-30, 30, -30, 30, 10, 44), (-30, 30, -30, 30, 46, 80), (-30, 30, -30, 30, 45, 80)]:
        r = check_setting(obj, hand, 60.0, sc.pose, resolution=1.0, angle_resolution=2.0, window=window)
        assert not r.grid.periodic and r.grid.ntheta < 30
        assert r.verdict["q_obj_free"] == PROVEN


@pytest.mark.parametrize("r_d", [27.5, 28.0])
def test_a_point_witness_refutes_soft_deformation(r_d):
    """triangle-3f: the fingers touch the soft layer's edges at r_d = a / (2 sqrt 3) + s + r = 27.32 mm.

    Just above it no whole cell of 1 mm x 2 deg is soft-free, but q_obj itself is, by its exact soft
    clearance r_d - 27.32 mm: a real configuration of C'_free inside the cage, so the grasp is refuted.
    """
    s = load_scenario("triangle-3f")
    side, soft, r = 60.0, 3.0, 7.0
    limit = side / (2 * math.sqrt(3)) + soft + r
    result = check_setting(s.object_model(), s.hand(), r_d, s.pose, resolution=1.0, angle_resolution=2.0, eq10=False)
    assert result.q_clearance["soft"] == pytest.approx(r_d - limit, abs=1e-9)
    assert result.verdict["soft_deformation"] == REFUTED and "q_obj itself" in result.reasons["soft_deformation"]


def test_a_check_without_eq10_returns_the_escape_start_it_found():
    """The cross at 80 mm escapes. Every check that refutes its cage names the escape's start cell.

    Eq. 10 concerns the soft part only: leaving it out changes no rigid verdict, nor the escape found.
    """
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    starts = {}
    for eq10 in (True, False):
        for on_demand in (False, True):
            r = check_setting(
                obj, hand, 80.0, sc.pose, resolution=1.0, angle_resolution=2.0, eq10=eq10, on_demand=on_demand
            )
            assert r.verdict["rigid_caging"] == REFUTED
            starts[eq10, on_demand] = r.escape_start
    assert starts[True, True] is not None and starts[False, True] == starts[True, True]  # on demand
    assert starts[True, False] is not None and starts[False, False] == starts[True, False]  # the whole grid
