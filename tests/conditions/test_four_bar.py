"""Four-bar closed loop (Eqs. 23-25, Appendix A)."""

import math

import pytest

from conditions.four_bar import (
    FourBarParameters,
    critical_alpha,
    critical_half_distance,
    eq24_corrected,
    eq24_printed,
    four_bar_conditions,
    half_distance,
)
from tests.helpers.shapes import FOUR_BAR

# The paper's experiment (Eq. 25): a = 79.9, t = 3.7, r_rigid = 7, r_soft = 10.5 mm.
PAPER = FourBarParameters(**FOUR_BAR)

# (a, t, r) sets over a in [20, 200] mm and r + t from 1 mm to 0.6 a.
SETS = [
    (a, (a * f) * 0.3, (a * f) * 0.7)
    for a in (20.0, 55.0, 79.9, 120.0, 200.0)
    for f in (1.0 / 200.0, 0.01, 0.05, 0.134, 0.3, 0.6)
] + [(20.0, 0.2, 0.8), (200.0, 0.5, 0.5)]  # r + t = 1 mm


def test_paper_eq25():
    ranges = four_bar_conditions(PAPER)
    assert ranges.parameter == "d_mn"
    assert round(ranges.soft_deformation.lower, 1) == 81.9
    assert round(ranges.rigid_caging.upper, 1) == 95.6
    assert ranges.grasp.describe("d_mn") == "81.9 < d_mn <= 95.6"
    # Eq. 23: strict below, inclusive above.
    assert not ranges.soft_deformation.lower_inclusive
    assert ranges.rigid_caging.upper_inclusive
    assert ranges.grasp.contains(88.8)  # the paper's grasp
    assert ranges.grasp.contains(ranges.rigid_caging.upper)
    assert not ranges.grasp.contains(ranges.soft_deformation.lower)
    assert "Eq. 23" in ranges.rigid_caging.upper_binding
    assert "Eq. 23" in ranges.soft_deformation.lower_binding
    assert any("Erratum" in n for n in ranges.notes)


def test_paper_alphas_and_half_distances():
    # Eq. 46 with (r + t)/a = 10.7/79.9 and 14.2/79.9.
    assert math.degrees(critical_alpha(79.9, 3.7, 7.0)) == pytest.approx(29.2652, abs=1e-4)
    assert math.degrees(critical_alpha(79.9, 3.7, 10.5)) == pytest.approx(32.1348, abs=1e-4)
    assert critical_half_distance(79.9, 3.7, 7.0) == pytest.approx(47.8141, abs=1e-4)
    assert critical_half_distance(79.9, 3.7, 10.5) == pytest.approx(40.9631, abs=1e-4)


@pytest.mark.parametrize("a,t,r", SETS)
def test_root_solves_eq46(a, t, r):
    alpha = critical_alpha(a, t, r)
    assert 0 < alpha < math.pi / 2
    assert math.sin(alpha) ** 3 / math.cos(alpha) == pytest.approx((r + t) / a, rel=1e-12)


@pytest.mark.parametrize("a,t,r", SETS + [(79.9, 3.7, 7.0), (79.9, 3.7, 10.5)])
def test_eq44_at_root_is_a_maximum(a, t, r):
    alpha = critical_alpha(a, t, r)
    b = half_distance(alpha, a, t, r)
    assert half_distance(alpha - 1e-3, a, t, r) < b
    assert half_distance(alpha + 1e-3, a, t, r) < b


@pytest.mark.parametrize("r", [7.0, 10.5])
def test_eq24_printed_does_not_reproduce_eq25(r):
    X, Y, b = eq24_printed(79.9, 3.7, r)
    paper_d = {7.0: 95.6, 10.5: 81.9}[r]
    assert math.isnan(b) or abs(2 * b - paper_d) > 0.5
    assert Y > 1  # cannot be cos(alpha)
    # As printed: X = 0.10586 / 0.12162, Y = 1.13342 / 1.16169, d = 48.87 / 12.97 mm.
    assert 2 * b == pytest.approx({7.0: 48.867, 10.5: 12.966}[r], abs=1e-3)


@pytest.mark.parametrize("a,t,r", SETS + [(79.9, 3.7, 7.0), (79.9, 3.7, 10.5)])
def test_eq24_corrected_equals_root_of_eq46(a, t, r):
    alpha = critical_alpha(a, t, r)
    X, Y, b = eq24_corrected(a, t, r)
    assert X == pytest.approx(math.sin(alpha), abs=1e-9)
    assert Y == pytest.approx(math.cos(alpha), abs=1e-9)
    assert b == pytest.approx(half_distance(alpha, a, t, r), abs=1e-7)


def test_eq24_corrected_paper_numbers():
    assert 2 * eq24_corrected(79.9, 3.7, 7.0)[2] == pytest.approx(95.628, abs=1e-3)
    assert 2 * eq24_corrected(79.9, 3.7, 10.5)[2] == pytest.approx(81.926, abs=1e-3)


def test_soft_radius_lowers_the_critical_distance():
    # Larger radius -> the link touches earlier: b decreases with r.
    assert critical_half_distance(79.9, 3.7, 10.5) < critical_half_distance(79.9, 3.7, 7.0)


@pytest.mark.parametrize("name", ["a", "t", "r_rigid", "r_soft"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "x"])
def test_bad_lengths(name, bad):
    kwargs = dict(a=79.9, t=3.7, r_rigid=7.0, r_soft=10.5)
    kwargs[name] = bad
    with pytest.raises(ValueError, match=name):
        FourBarParameters(**kwargs)


def test_soft_smaller_than_rigid():
    with pytest.raises(ValueError, match="r_soft must be >= r_rigid"):
        FourBarParameters(a=79.9, t=3.7, r_rigid=10.5, r_soft=7.0)


def test_equal_radii_allowed():
    ranges = four_bar_conditions(FourBarParameters(a=79.9, t=3.7, r_rigid=7.0, r_soft=7.0))
    assert ranges.grasp.is_empty  # 2b < d <= 2b has no solution


def test_loop_too_short():
    # (r + t)/a = 2.3: alpha* = 70.9 deg, b = 10 cos - 23/sin = -21.1 mm.
    with pytest.raises(ValueError, match="loop too short"):
        critical_half_distance(10.0, 3.0, 20.0)
    with pytest.raises(ValueError, match="loop too short"):
        four_bar_conditions(FourBarParameters(a=10.0, t=3.0, r_rigid=1.0, r_soft=20.0))


@pytest.mark.parametrize("func", [critical_alpha, critical_half_distance])
def test_free_functions_validate(func):
    with pytest.raises(ValueError, match="a must be"):
        func(-1.0, 3.7, 7.0)
    with pytest.raises(ValueError, match="r must be"):
        func(79.9, 3.7, math.nan)
