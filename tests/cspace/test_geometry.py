"""Geometry models: areas, containment and concave-corner positions against the paper's formulas."""

import math

import numpy as np
import pytest
from shapely.geometry import Point

from conditions.cross import CrossParameters, no_interference_bound
from cspace import shapes
from cspace.hands import Finger, Hand, three_finger_hand, two_finger_hand
from cspace.shapes import GeometryError, ObjectModel
from tests.helpers.shapes import CROSS_RIGID, CROSS_SOFT, FOUR_BAR

W1, W2, t1, t2 = CROSS_RIGID.values()
W3, W4, t3, t4 = CROSS_SOFT.values()


def test_cross_area_and_soft_containment():
    rigid = shapes.cross(W1, W2, t1, t2)
    soft = shapes.cross(W3, W4, t3, t4)
    assert rigid.area == pytest.approx(W1 * t2 + W2 * t1 - t1 * t2)
    assert soft.area == pytest.approx(W3 * t4 + W4 * t3 - t3 * t4)
    assert soft.contains(rigid)
    model = ObjectModel(rigid, soft, name="cross")
    assert model.radius == pytest.approx(math.hypot(W1 / 2, t2 / 2))


@pytest.mark.parametrize("dims", [(79.2, 79.2, 15.8, 15.8), (60.0, 90.0, 10.0, 20.0)])
def test_concave_corner_of_the_c_obstacle_matches_eq_20(dims):
    """The finger centre tangent to both sides of a concave corner is a vertex of cross + disc.

    Its distance from the origin is half Eq. 20's bound, and no point outside the
    Minkowski sum cross + disc lies closer to the origin.
    """
    a1, a2, b1, b2 = dims
    r = 7.0
    rigid = shapes.cross(a1, a2, b1, b2)
    grown = rigid.buffer(r, quad_segs=64)
    corner = (b1 / 2 + r, b2 / 2 + r)
    assert rigid.distance(Point(corner)) == pytest.approx(r)
    assert min(np.hypot(*(np.array(grown.exterior.coords) - corner).T)) < 1e-9
    p = CrossParameters(r=r, W1=a1, W2=a2, t1=b1, t2=b2, W3=a1 + 1, W4=a2 + 1, t3=b1 + 1, t4=b2 + 1)
    eq20, _ = no_interference_bound(p)
    assert 2 * math.hypot(*corner) == pytest.approx(eq20)
    assert 2 * grown.exterior.distance(Point(0, 0)) == pytest.approx(eq20, abs=1e-9)


def test_four_bar_loop_inner_boundary_and_joints():
    a, t, alpha = FOUR_BAR["a"], FOUR_BAR["t"], 30.0
    loop = shapes.four_bar_loop(a, t, alpha)
    assert len(loop.interiors) == 1 and loop.is_valid
    s, c = math.sin(math.radians(alpha)), math.cos(math.radians(alpha))
    # Link line y = -tan(alpha) x + a sin(alpha) (Eq. 41) is a*sin*cos from the origin; the hole's
    # boundary is the link's inner face, t closer.
    hole = loop.interiors[0]
    assert hole.distance(Point(0, 0)) == pytest.approx(a * s * c - t, abs=1e-9)
    for joint in [(a * c, 0), (0, a * s), (-a * c, 0), (0, -a * s)]:
        assert loop.contains(Point(joint))
    # Four capsules of length a and radius t, overlapping at the joints: area below 4 * (2 t a + pi t^2).
    assert 4 * 2 * t * a * 0.95 < loop.area < 4 * (2 * t * a + math.pi * t * t)


@pytest.mark.parametrize(
    "builder, args, area",
    [
        (shapes.h_shape, (60, 50, 10), 2 * 50 * 10 + 40 * 10),
        (shapes.u_shape, (60, 50, 10), 2 * 50 * 10 + 40 * 10),
        (shapes.l_shape, (40, 50, 10), 50 * 10 + 30 * 10),
        (shapes.t_shape, (60, 50, 10), 60 * 10 + 40 * 10),
        (shapes.rectangle, (30, 20), 600),
        (shapes.triangle, (60,), math.sqrt(3) / 4 * 3600),
    ],
)
def test_shape_library_areas_and_centering(builder, args, area):
    g = builder(*args)
    assert g.is_valid and g.area == pytest.approx(area)
    x0, y0, x1, y1 = g.bounds
    if builder is not shapes.triangle:
        assert (x0 + x1, y0 + y1) == pytest.approx((0, 0), abs=1e-12)
    else:
        assert (g.centroid.x, g.centroid.y) == pytest.approx((0, 0), abs=1e-12)


def test_disc_polygonization_error_bounds_the_true_gap():
    poly, err = shapes.disc(10.0, segments=32)
    true_gap = 10.0 * (1 - math.cos(math.pi / 32))
    assert err == pytest.approx(true_gap)
    poly, err = shapes.ellipse(20.0, 10.0, segments=64)
    # Sample the true ellipse densely: every point is within err of the polygon's boundary.
    phi = np.linspace(0, 2 * np.pi, 4001)
    gaps = [poly.exterior.distance(Point(20 * np.cos(f), 10 * np.sin(f))) for f in phi]
    assert max(gaps) <= err


def test_soft_offset_and_bad_geometry():
    rigid = shapes.rectangle(30, 20)
    model = ObjectModel(rigid, rigid, name="box").with_soft(offset=5.0)
    assert model.soft.contains(rigid)
    assert model.soft.area == pytest.approx(600 + 2 * 5 * 50 + math.pi * 25, rel=1e-3)
    assert model.polygonization_error > 0
    with pytest.raises(GeometryError, match="must contain its rigid part"):
        ObjectModel(rigid, shapes.rectangle(10, 10), name="box")
    with pytest.raises(GeometryError, match="not a valid polygon: Self-intersection"):
        shapes.from_wkt("POLYGON ((0 0, 10 10, 10 0, 0 10, 0 0))")
    with pytest.raises(GeometryError, match="cannot parse WKT"):
        shapes.from_wkt("POLYGON ((0 0, 1")
    with pytest.raises(ValueError, match="offset must be finite and >= 0"):
        model.with_soft(offset=-1.0)
    with pytest.raises(GeometryError, match="a cross needs W1 > t1"):
        shapes.cross(10, 50, 12, 5)


def test_hands():
    h = two_finger_hand(7.0)
    assert h.centres(65.0) == pytest.approx(np.array([[-32.5, 0], [32.5, 0]]))
    assert not h.has_soft and h.parameter == "d_mn"
    h3 = three_finger_hand(5.0, 8.0)
    c = h3.centres(40.0)
    assert np.hypot(c[:, 0], c[:, 1]) == pytest.approx([40.0] * 3)
    angles = np.degrees(np.arctan2(c[:, 1], c[:, 0])) % 360
    assert sorted(angles) == pytest.approx([90.0, 210.0, 330.0])
    assert h3.has_soft and h3.soft_radii == pytest.approx([8.0] * 3)
    with pytest.raises(ValueError, match="r_soft must be >= r_rigid"):
        Finger((0, 0), (1, 0), 5.0, 4.0)
    with pytest.raises(ValueError, match="r_rigid must be finite and > 0"):
        Finger((0, 0), (1, 0), -1.0)
    with pytest.raises(ValueError, match="at least one finger"):
        Hand(())


def test_rounded_rectangle():
    geom, err = shapes.rectangle(30, 20, corner_radius=5, quad_segs=16)
    assert err == pytest.approx(5 * (1 - math.cos(math.pi / 64)))
    assert 600 - (4 - math.pi) * 25 - 0.5 < geom.area < 600 - (4 - math.pi) * 25
    with pytest.raises(ValueError, match="half the smaller side"):
        shapes.rectangle(30, 20, corner_radius=11)
