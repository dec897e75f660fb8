"""Two cuboids connected by a string, parallel gripper (Eqs. 26-40, Appendix B)."""

import math

import numpy as np
import pytest

from conditions.string_bodies import (
    CuboidStringParameters,
    cuboid_string_conditions,
    diagonal_alpha,
    diagonal_bound,
    lateral_bound,
    longitudinal_bound,
    soft_bound,
    string_bound,
    tip_gap_bound,
    tip_gap_d1,
    tip_gap_minimum,
    tip_gap_range,
)
from tests.helpers.shapes import CUBOIDS

PAPER_KW = CUBOIDS  # a = 25.1, b = 45.1, c = 55.2, r_string = 2.5, L = 30.7, T = 20.0, soft_offset = 4.8
PAPER = CuboidStringParameters(**PAPER_KW)


def make(a, b, L, T=5.0, c=100.0, r_string=1.0, soft_offset=0.0):
    return CuboidStringParameters(a=a, b=b, c=c, r_string=r_string, L=L, T=T, soft_offset=soft_offset)


# --- the paper's experiment (Eqs. 39, 40) ------------------------------------------------


def test_paper_eq39_eq40():
    ranges = cuboid_string_conditions(PAPER)
    assert ranges.parameter == "d_tip"
    assert round(ranges.rigid_caging.upper, 1) == 5.0
    assert ranges.rigid_caging.upper_binding == "Eq. 26"
    assert not ranges.rigid_caging.upper_inclusive
    assert ranges.rigid_caging.lower is None
    assert round(ranges.soft_deformation.upper, 1) == 9.8
    assert ranges.soft_deformation.upper_binding.startswith("Eq. 38")
    assert ranges.grasp.upper == pytest.approx(5.0) and ranges.grasp.upper_binding == "Eq. 26"
    assert ranges.grasp.contains(4.0)  # the paper's grasp


def test_paper_terms():
    assert string_bound(PAPER) == pytest.approx(5.0)  # Eq. 26: 2 * 2.5
    assert longitudinal_bound(PAPER) == math.inf  # Eq. 27: L = 30.7 < b = 45.1
    assert round(lateral_bound(PAPER), 1) == 5.1  # Eq. 28: L >= a, so b - 2T = 45.1 - 40
    assert round(diagonal_bound(PAPER), 2) == 7.96  # Eq. 32
    assert round(tip_gap_bound(PAPER), 1) == 25.1  # Eq. 36
    assert soft_bound(PAPER) == pytest.approx(9.8)  # Eq. 38: 5.0 + 4.8


@pytest.mark.parametrize(
    "a,b,L,T",
    [
        (25.1, 45.1, 30.7, 20.0),
        (10.0, 20.0, 15.0, 2.0),
        (30.0, 30.0, 40.0, 1.0),
        (5.0, 50.0, 12.0, 3.0),
        (20.0, 21.0, 28.0, 0.5),
        (40.0, 45.0, 30.0, 4.0),
    ],
)
def test_eq30_equals_eq32(a, b, L, T):
    # Appendix B: a sin(alpha) + b cos(alpha) - 2T with alpha of Eq. 29 is Eq. 32.
    p = make(a, b, L, T=T)
    alpha = diagonal_alpha(p)
    assert a * math.sin(alpha) + b * math.cos(alpha) - 2 * T == pytest.approx(diagonal_bound(p), abs=1e-9)


def test_paper_diagonal_alpha():
    assert math.degrees(diagonal_alpha(PAPER)) == pytest.approx(7.4005, abs=1e-4)


# --- Eq. 27 / 28 "or" branches ---------------------------------------------------------------


def test_eq27_or_branch():
    assert longitudinal_bound(make(10.0, 20.0, 15.0, T=2.0)) == math.inf  # L < b
    assert longitudinal_bound(make(10.0, 20.0, 20.0, T=2.0)) == pytest.approx(6.0)  # L >= b: a - 2T


def test_eq28_or_branch():
    assert lateral_bound(make(10.0, 20.0, 15.0, T=2.0)) == pytest.approx(16.0)  # L >= a: b - 2T
    assert lateral_bound(make(10.0, 20.0, 10.0, T=2.0)) == pytest.approx(16.0)  # L = a still binds
    assert lateral_bound(make(10.0, 20.0, 9.0, T=2.0)) == math.inf  # L < a


def test_short_diagonal_makes_eqs_32_36_trivial():
    # sqrt(a^2 + b^2) = 5 <= L = 5: the cross-section fits upright in the window.
    p = make(3.0, 4.0, 5.0, T=0.5, r_string=2.0)
    assert diagonal_bound(p) == math.inf
    d1, theta, case = tip_gap_minimum(p)
    assert d1 == math.inf and math.isnan(theta) and case == 3
    ranges = cuboid_string_conditions(p)
    # Eq. 26: 4; Eq. 27: a - 2T = 2; Eq. 28: b - 2T = 3.
    assert ranges.rigid_caging.upper == pytest.approx(2.0)
    assert ranges.rigid_caging.upper_binding == "Eq. 27"


# --- Eq. 35 ranges and Eq. 36 minima -------------------------------------------------------


def test_range_case_1():
    # a = 45, b = 50 > L = 30: theta_1 in [0, pi/2].
    # f(theta) = (b - L cos)/sin has f' = (L - b cos)/sin^2, so its minimum is at
    # cos = L/b = 0.6, value (b - L^2/b)/sqrt(1 - L^2/b^2) = sqrt(b^2 - L^2) = 40.
    # d11 = min(f, a/cos) >= min(40, a) = 40 everywhere, and at cos = 0.6:
    # a/cos = 75 so d11 = 40, d12 = (45 - 30 * 0.8)/0.6 = 35 < 40, d1 = 40. Min d1 = 40.
    p = make(45.0, 50.0, 30.0)
    assert tip_gap_range(p) == (0.0, math.pi / 2, 1)
    d1, theta, case = tip_gap_minimum(p)
    assert case == 1
    assert d1 == pytest.approx(40.0, abs=1e-9)
    assert math.cos(theta) == pytest.approx(0.6, abs=1e-4)  # flat minimum: theta to ~sqrt(eps)
    assert tip_gap_d1(math.acos(0.6), p) == pytest.approx(40.0, abs=1e-12)


def test_range_case_2_paper():
    # a = 25.1 <= L = 30.7 < b = 45.1: theta_1 in [0, asin(a/L)].
    # At theta = 0: d11 = min(+inf, a/1) = a, d12 = a, so d1 = a = 25.1. Elsewhere
    # d11 >= min(sqrt(b^2 - L^2) = 33.04, a/cos > a) > a. Min d1 = a at theta = 0.
    lo, hi, case = tip_gap_range(PAPER)
    assert (lo, case) == (0.0, 2) and hi == pytest.approx(math.asin(25.1 / 30.7))
    d1, theta, case = tip_gap_minimum(PAPER)
    assert case == 2
    assert d1 == pytest.approx(25.1, abs=1e-12)
    assert theta == 0.0


def test_range_case_3_square():
    # a = b = 30 <= L = 40: theta_1 in [acos(3/4), asin(3/4)] = [41.41, 48.59] deg.
    # There f = (b - L cos)/sin increases (L - b cos > 0), d12 = (a - L sin)/cos
    # decreases (a sin - L < 0), a/cos >= 40 > f, so d1 = max(f, d12) is least where
    # they cross; a = b makes them mirror images about 45 deg, where both equal
    # (30 - 40/sqrt2) * sqrt2 = sqrt(2) * 30 - 40 = 2.4264 mm.
    p = make(30.0, 30.0, 40.0)
    lo, hi, case = tip_gap_range(p)
    assert case == 3
    assert lo == pytest.approx(math.acos(0.75)) and hi == pytest.approx(math.asin(0.75))
    d1, theta, case = tip_gap_minimum(p)
    assert d1 == pytest.approx(math.sqrt(2) * 30 - 40, abs=1e-9)
    assert round(d1, 3) == 2.426
    assert math.degrees(theta) == pytest.approx(45.0, abs=1e-4)


@pytest.mark.parametrize(
    "a,b,L",
    [
        (45.0, 50.0, 30.0),
        (25.1, 45.1, 30.7),
        (30.0, 30.0, 40.0),
        (20.0, 35.0, 25.0),
        (12.0, 16.0, 18.0),
        (30.0, 31.0, 30.5),
        (40.0, 90.0, 39.0),
        (10.0, 10.0, 10.0),
    ],
)
def test_minimum_matches_brute_force(a, b, L):
    p = make(a, b, L)
    lo, hi, _ = tip_gap_range(p)
    thetas = np.linspace(lo, hi, 200001)
    brute = min(tip_gap_d1(float(th), p) for th in thetas)
    d1, theta, _ = tip_gap_minimum(p)
    assert d1 <= brute + 1e-9
    assert d1 == pytest.approx(brute, abs=1e-3)
    assert lo <= theta <= hi
    assert tip_gap_d1(theta, p) == pytest.approx(d1, abs=1e-12)


def test_d1_end_limits():
    p = make(45.0, 50.0, 30.0)  # a, b > L
    assert tip_gap_d1(0.0, p) == pytest.approx(45.0)  # d11 = min(inf, a), d12 = a
    assert tip_gap_d1(math.pi / 2, p) == math.inf  # d12 = (a - L)/0 -> +inf
    q = make(20.0, 30.0, 30.0)  # b = L: (b - L cos)/sin -> 0 at theta = 0
    assert tip_gap_d1(0.0, q) == pytest.approx(20.0)  # max(0, a)
    s = make(30.0, 40.0, 30.0)  # a = L: (a - L sin)/cos -> 0 at pi/2
    assert tip_gap_d1(math.pi / 2, s) == pytest.approx(40.0)  # max(min(b, inf), 0)
    assert tip_gap_minimum(s)[2] == 2 and tip_gap_range(s)[1] == math.pi / 2


# --- input handling ------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["a", "b", "c", "r_string", "L", "T", "r_rigid"])
@pytest.mark.parametrize("bad", [0.0, -2.0, math.nan, math.inf, -math.inf])
def test_bad_lengths(name, bad):
    kwargs = dict(PAPER_KW)
    kwargs[name] = bad
    with pytest.raises(ValueError, match=name):
        CuboidStringParameters(**kwargs)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_soft_offset(bad):
    with pytest.raises(ValueError, match="soft_offset"):
        CuboidStringParameters(**{**PAPER_KW, "soft_offset": bad})


def test_zero_soft_offset_allowed():
    p = CuboidStringParameters(**{**PAPER_KW, "soft_offset": 0.0})
    assert cuboid_string_conditions(p).soft_deformation.upper == pytest.approx(5.0)


@pytest.mark.parametrize("order", [(55.2, 25.1, 45.1), (45.1, 55.2, 25.1), (55.2, 45.1, 25.1)])
def test_unsorted_sides_are_sorted(order):
    p = CuboidStringParameters(**{**PAPER_KW, "a": order[0], "b": order[1], "c": order[2]})
    assert (p.a, p.b, p.c) == (25.1, 45.1, 55.2)
    assert p == PAPER
    assert cuboid_string_conditions(p) == cuboid_string_conditions(PAPER)
