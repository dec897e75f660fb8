"""The cross's closed forms (Eqs. 11-22): the paper's numbers and every case branch by hand."""

import math

import pytest

from conditions.cross import (
    CrossParameters,
    _vertex_contact_offsets,
    closed_region_bound,
    closed_region_case,
    cross_conditions,
    no_interference_bound,
    soft_deformation_bound,
    soft_deformation_case,
)
from tests.helpers.shapes import CROSS_PARAMETERS

PAPER = CROSS_PARAMETERS  # r = 7, W1 = W2 = 79.2, t1 = t2 = 15.8, W3 = 99.7, W4 = 100.4, t3 = 35.6, t4 = 38.2


def test_paper_numbers_eqs_18_to_22():
    p = CrossParameters(**PAPER)
    assert closed_region_case(p) == "i" and soft_deformation_case(p) == "i"
    upper, eq, terms = closed_region_bound(p)
    assert eq == "Eq. 11"
    assert round(terms["min(W1,W2)+2r"], 1) == 93.2  # Eq. 18, first line
    assert round(terms["X_l"], 1) == 59.1 and round(terms["X_r"], 1) == 59.1  # Eq. 19
    assert round(upper, 1) == 66.1  # Eq. 18, second line
    lower, eq20 = no_interference_bound(p)
    assert eq20 == "Eq. 20" and round(lower, 1) == 42.1  # Eq. 20
    soft, eq14, _ = soft_deformation_bound(p)
    assert eq14 == "Eq. 14" and round(soft, 1) == 72.0  # Eq. 22
    ranges = cross_conditions(p)
    g = ranges.grasp
    assert (round(g.lower, 1), g.lower_inclusive, round(g.upper, 1), g.upper_inclusive) == (42.1, True, 66.1, False)
    assert g.describe("d_mn") == "42.1 <= d_mn < 66.1"  # Eq. 21
    assert g.contains(65.0) and not g.contains(66.1) and g.contains(lower) and not g.contains(42.0)


def test_closed_region_case_ii_by_hand():
    # h = (24-12)/2 = 6 < r = 7 <= k = (40-10)/2 = 15: case (ii), Eq. 12.
    # b = sqrt(49 - (7-6)^2) = sqrt(48) = 6.92820; Y = sqrt((18+7)^2 + (10+6.92820)^2)
    #   = sqrt(625 + 286.5641) = 30.19212; bound = min(24 + 14, 30.19212 + 7) = 37.19212.
    p = CrossParameters(r=7, W1=24, W2=40, t1=12, t2=10, W3=30, W4=46, t3=14, t4=12)
    assert closed_region_case(p) == "ii"
    upper, eq, terms = closed_region_bound(p)
    assert eq == "Eq. 12"
    assert terms["b"] == pytest.approx(math.sqrt(48))
    assert terms["Y"] == pytest.approx(30.19212, abs=1e-5)
    assert upper == pytest.approx(37.19212, abs=1e-5)
    # Lower end, at the pose (the finger centre on the ray through (t1/2 + r, t2/2 + r) = (13, 12)): there
    # the finger is r = 7 from the long side x = 6 (which reaches y = 20 > 12) and sqrt(1 + 49) > 7 from the
    # short arm's tip (12, 5), so it rests on the long side alone: Eq. 20 as printed is exact,
    # 2 * sqrt(13^2 + 12^2) = 2 * sqrt(313) = 35.38361 (the tip's critical state, 35.28637, is another pose's).
    lower, binding = no_interference_bound(p)
    assert binding == "Eq. 20"
    assert lower == pytest.approx(2 * math.sqrt(313), abs=1e-9)


def test_closed_region_case_iii_by_hand():
    # h = (20-10)/2 = 5, k = (22-10)/2 = 6, both < r = 7: case (iii), Eq. 13.
    # a = (5 + sqrt(4*36*49/61 - 36))/2 = (5 + 8.92591)/2 = 6.96296
    # b = (6 + sqrt(4*25*49/61 - 25))/2 = (6 + 7.43826)/2 = 6.71913
    # Z_l = sqrt((20 + sqrt(49 - b^2))^2 + (10 + b)^2) = sqrt(21.96298^2 + 16.71914^2) = sqrt(761.90112) = 27.60256
    # Z_r = sqrt((22 + sqrt(49 - a^2))^2 + (10 + a)^2) = sqrt(22.71938^2 + 16.96296^2) = sqrt(803.90114) = 28.35315
    # bound = min(20 + 14, 27.60244 + 7) = 34 (the passage term of Eq. 13 binds).
    p = CrossParameters(r=7, W1=20, W2=22, t1=10, t2=10, W3=30, W4=32, t3=12, t4=12)
    assert closed_region_case(p) == "iii"
    upper, eq, terms = closed_region_bound(p)
    assert eq == "Eq. 13"
    assert terms["a"] == pytest.approx(6.96296, abs=1e-5)
    assert terms["b"] == pytest.approx(6.71913, abs=1e-5)
    assert terms["Z_l"] == pytest.approx(27.60256, abs=1e-4)
    assert terms["Z_r"] == pytest.approx(28.35315, abs=1e-4)
    assert upper == pytest.approx(34.0)
    # The disc through both arm tips: (a - h)^2 + b^2 = r^2 and a^2 + (b - k)^2 = r^2.
    assert (terms["a"] - 5) ** 2 + terms["b"] ** 2 == pytest.approx(49)
    assert terms["a"] ** 2 + (terms["b"] - 6) ** 2 == pytest.approx(49)
    # Lower end at the pose (45 degrees): the centre (u, u) clears the sides x = 5 (y <= 11) and y = 5
    # (x <= 10) past both tips; the vertical arm's tip (5, 11) binds first: (u - 5)^2 + (u - 11)^2 = 49,
    # u = (32 + sqrt(248)) / 4 = 11.93700, where the tip (10, 5) is sqrt(1.937^2 + 6.937^2) = 7.20 > 7 away.
    lower, binding = no_interference_bound(p)
    assert binding == "Eq. 20 at the arm tips"
    assert lower == pytest.approx(2 * math.sqrt(2) * (32 + math.sqrt(248)) / 4, abs=1e-9)
    assert lower < 2 * math.sqrt(2) * 12  # Eq. 20 as printed is conservative here


@pytest.mark.parametrize("t", [8.0, 12.0, 16.0])
@pytest.mark.parametrize("h", [5.0, 6.0, 6.5])
def test_eq20_is_exact_at_the_cross_family_s_case_ii_points(t, h):
    # The design study's case-(ii) points (r = 7, t1 = t2 = t, W1 = t + 2h, W2 = 79.2): the finger at
    # 45 degrees rests on the vertical bar's long side, so the lower end is 2 sqrt(2) (7 + t/2) mm:
    # 31.1127, 36.7696, 42.4264 mm for t = 8, 12, 16 (checked with shapely's distance).
    p = CrossParameters(r=7, W1=t + 2 * h, W2=79.2, t1=t, t2=t, W3=t + 2 * h + 20, W4=99.2, t3=t + 20, t4=t + 30)
    assert closed_region_case(p) == "ii"
    lower, _ = no_interference_bound(p)
    assert lower == pytest.approx({8.0: 31.1127, 12.0: 36.7696, 16.0: 42.4264}[t], abs=1e-4)
    assert lower == pytest.approx(2 * math.sqrt(2) * (7 + t / 2), abs=1e-12)


@pytest.mark.parametrize("t, h", [(68.0, 1.0), (68.0, 3.0), (68.0, 6.5), (60.0, 2.0), (40.0, 10.0), (24.0, 5.0)])
def test_eq20_is_where_the_finger_first_touches_the_cross_on_the_pose_s_ray(t, h):
    # A property, by shapely: on the ray of the pose, the finger is free at the bound and not just below it.
    shapely = pytest.importorskip("shapely")
    from shapely.geometry import Point, box

    p = CrossParameters(r=7, W1=t + 2 * h, W2=79.2, t1=t, t2=t, W3=t + 2 * h + 20, W4=99.2, t3=t + 20, t4=t + 30)
    lower, _ = no_interference_bound(p)
    cross = shapely.union(box(-p.W1 / 2, -p.t2 / 2, p.W1 / 2, p.t2 / 2), box(-p.t1 / 2, -p.W2 / 2, p.t1 / 2, p.W2 / 2))
    phi = math.atan2(p.t2 / 2 + p.r, p.t1 / 2 + p.r)

    def clearance(d):
        return cross.distance(Point(d / 2 * math.cos(phi), d / 2 * math.sin(phi))) - p.r

    assert abs(clearance(lower)) < 1e-9 and clearance(lower - 1e-6) < 0 < clearance(lower + 1e-6)


RIGID_I = dict(W1=26, W2=26, t1=10, t2=10)  # h = k = 8 >= r = 7: closed-region case (i)


@pytest.mark.parametrize(
    "soft, case, eq, expected",
    [
        # (ii): h' = (30-20)/2 = 5 < 7 <= k' = (40-20)/2 = 10; b' = sqrt(49 - 4) = 6.70820;
        #       2*sqrt((7+10)^2 + (6.70820+10)^2) = 2*sqrt(289 + 279.16392) = 47.67239
        (dict(W3=30, W4=40, t3=20, t4=20), "ii", "Eq. 15", 47.67239),
        # (iii): the mirror image of (ii): a' = sqrt(45), same value.
        (dict(W3=40, W4=30, t3=20, t4=20), "iii", "Eq. 16", 47.67239),
        # (iv): h' = 5, k' = 6 < 7: a' = 6.96296, b' = 6.71913 (as in case iii of Eq. 13);
        #       2*sqrt((6.96296+10)^2 + (6.71913+10)^2) = 2*sqrt(287.74203 + 279.53016) = 47.63493
        (dict(W3=30, W4=32, t3=20, t4=20), "iv", "Eq. 17", 47.63493),
        # (i): h' = k' = 10 > 7: 2*sqrt((7+10)^2 + (7+10)^2) = 34*sqrt(2) = 48.08326
        (dict(W3=40, W4=40, t3=20, t4=20), "i", "Eq. 14", 48.08326),
    ],
)
def test_soft_deformation_cases_by_hand(soft, case, eq, expected):
    p = CrossParameters(r=7, **RIGID_I, **soft)
    assert soft_deformation_case(p) == case
    bound, binding, _ = soft_deformation_bound(p)
    assert binding == eq
    assert bound == pytest.approx(expected, abs=1e-4)
    assert cross_conditions(p).soft_deformation.upper == pytest.approx(expected, abs=1e-4)


def test_soft_case_boundary_is_continuous():
    # h' = r exactly is unassigned by the paper; Eqs. 14 and 15 agree there (b' = r).
    p = CrossParameters(r=5, **RIGID_I, W3=30, W4=40, t3=20, t4=20)  # h' = 5 = r
    q = CrossParameters(r=5, **RIGID_I, W3=30 - 1e-9, W4=40, t3=20, t4=20)  # h' just below r: case ii
    assert soft_deformation_case(q) == "ii"
    assert soft_deformation_bound(p)[0] == pytest.approx(soft_deformation_bound(q)[0], abs=1e-6)


def test_arms_are_swapped_to_satisfy_the_papers_ordering():
    # W1 - t1 = 30 > W2 - t2 = 12: the paper assumes the opposite "without loss of generality".
    given = CrossParameters(r=7, W1=40, W2=24, t1=10, t2=12, W3=50, W4=30, t3=14, t4=16)
    turned = CrossParameters(r=7, W1=24, W2=40, t1=12, t2=10, W3=30, W4=50, t3=16, t4=14)
    assert given.swapped and not turned.swapped
    assert given.W1 - given.t1 <= given.W2 - given.t2
    assert cross_conditions(given).grasp == cross_conditions(turned).grasp


def test_grasp_is_the_intersection():
    # Make the soft bound bind: a thin soft layer, soft bound below the rigid upper end.
    p = CrossParameters(r=7, W1=79.2, W2=79.2, t1=15.8, t2=15.8, W3=80, W4=80, t3=16, t4=16)
    r = cross_conditions(p)
    assert r.soft_deformation.upper < r.rigid_caging.upper
    assert r.grasp.upper == r.soft_deformation.upper and r.grasp.upper_binding == "Eq. 14"
    assert r.grasp.lower == r.rigid_caging.lower


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(r=-7), "r must be finite and > 0"),
        (dict(r=0), "r must be finite and > 0"),
        (dict(W1=float("nan")), "W1 must be finite"),
        (dict(t3=float("inf")), "t3 must be finite"),
        (dict(W1="long"), "W1 must be a number"),
        (dict(W3=70.0), "soft part must contain the rigid part: W3 must be >= W1"),
        (dict(t4=10.0), "soft part must contain the rigid part: t4 must be >= t2"),
        (dict(W2=15.0, W4=15.0), "W2 must be greater than t2"),
    ],
)
def test_bad_input_names_the_parameter(change, match):
    with pytest.raises(ValueError, match=match):
        CrossParameters(**{**PAPER, **change})


def test_no_real_square_root_is_an_error():
    # A finger too small to rest on both arm tips: 4 k^2 r^2 / (h^2 + k^2) - k^2 < 0.
    with pytest.raises(ValueError, match="no real value"):
        _vertex_contact_offsets(10.0, 10.0, 5.0)
