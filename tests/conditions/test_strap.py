"""The strap's closed form against its derivation (convex hull of the inflated fingers)."""

import math

import pytest
from shapely.geometry import MultiPoint

from conditions.strap import StrapParameters, critical_opening, hull_length, strap_conditions


@pytest.mark.parametrize(
    "l, t, r_rigid, r_soft, d_rigid, d_soft",
    [
        # (300 - 2 pi 9) / 2 = 121.72566, (300 - 2 pi 12) / 2 = 112.30088
        (300.0, 2.0, 7.0, 10.0, 121.72566, 112.30088),
        # The paper's four-bar measurements as a strap of the rhombus's length 4a = 319.6 mm, t = 3.7:
        # (319.6 - 2 pi 10.7) / 2 = (319.6 - 67.23008) / 2 = 126.18496,
        # (319.6 - 2 pi 14.2) / 2 = (319.6 - 89.22123) / 2 = 115.18938
        (319.6, 3.7, 7.0, 10.5, 126.18496, 115.18938),
    ],
)
def test_critical_openings_by_hand(l, t, r_rigid, r_soft, d_rigid, d_soft):  # noqa: E741 - the paper's l
    r = strap_conditions(StrapParameters(l=l, t=t, r_rigid=r_rigid, r_soft=r_soft))
    assert r.rigid_caging.upper == pytest.approx(d_rigid, abs=1e-5) and r.rigid_caging.upper_inclusive
    assert r.soft_deformation.lower == pytest.approx(d_soft, abs=1e-5) and not r.soft_deformation.lower_inclusive
    assert r.grasp.lower == r.soft_deformation.lower and r.grasp.upper == r.rigid_caging.upper


@pytest.mark.parametrize("d, rho", [(40.0, 9.0), (120.0, 13.5)])
def test_hull_length_is_the_convex_hull_perimeter(d, rho):
    hull = MultiPoint([(-d / 2, 0), (d / 2, 0)]).buffer(rho, quad_segs=512).convex_hull
    assert hull.length == pytest.approx(hull_length(d, rho), rel=1e-5)
    # At the critical opening the band is exactly as long as that hull.
    assert hull_length(critical_opening(300.0, 2.0, rho - 2.0), rho) == pytest.approx(300.0)


def test_bad_input():
    with pytest.raises(ValueError, match="r_soft must be >= r_rigid"):
        StrapParameters(l=300, t=2, r_rigid=7, r_soft=5)
    with pytest.raises(ValueError, match="l must exceed 2 pi"):
        StrapParameters(l=50, t=2, r_rigid=7, r_soft=10)
    with pytest.raises(ValueError, match="t must be finite and > 0"):
        StrapParameters(l=300, t=-2, r_rigid=7, r_soft=10)
    assert math.isfinite(critical_opening(300, 2, 7))
