"""Polygon fingers: the signed clearance kernel against shapely, the certified classifier, hand truths.

The clearance is checked against a plain shapely reference (``shapely.distance`` when disjoint, the
area of the intersection for an overlap) over seeded random star-shaped polygons, slivers, concave
shapes, holes and touching pairs; the classifier's FREE and BLOCKED cells at sampled points inside
each cell; and two hands whose free space is known in closed form (a disc in a box of four walls, a
square in a slot). Lengths mm, angles degrees.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import shapely.affinity
from shapely.geometry import MultiPolygon, Point, Polygon, box

from cspace import shapes
from cspace.clearance import BLOCKED, FREE, PolygonFingers, classify, clearance, polygon_rows
from cspace.grid import GridSpec
from cspace.hands import PolygonFinger
from cspace.shapes import GeometryError
from tests.helpers.naive import naive_clearance, place
from tests.helpers.shapes import random_polygon

#: mm. Rounding slack of the comparisons with shapely.
TOL = 1e-9


def polygon_clearance(geom, polygons, configs, *, centres=None, radii=None, pads=0.0):
    """The clearance against polygon fingers (and disc fingers), mm."""
    return clearance(geom, centres, radii, configs, polygons=PolygonFingers.of(polygons, pads))


def classify_polygon_fingers(
    geom, polygons, grid, *, centres=None, radii=None, polygonization_error=0.0, finger_polygonization_error=0.0
):
    """The certified classes against polygon fingers (and disc fingers)."""
    fingers = PolygonFingers.of(polygons, errors=finger_polygonization_error)
    return classify(geom, centres, radii, grid, polygonization_error=polygonization_error, polygons=fingers)


def _overlap_area(a, b) -> float:
    return float(shapely.intersection(a, b).area)


def _check_against_shapely(geom, finger, configs):
    """The kernel's value at ``configs`` against shapely; returns the values."""
    values = polygon_clearance(geom, [finger], configs)
    for (x, y, th), v in zip(configs, values, strict=True):
        placed = place(geom, x, y, th)
        dist = float(shapely.distance(placed, finger))
        area = _overlap_area(placed, finger)
        if dist > TOL:  # disjoint: v is the distance
            assert v == pytest.approx(dist, abs=1e-8), (x, y, th)
        if v > TOL:  # positive only when disjoint
            assert area == 0.0 and dist > 0.0, (x, y, th, v)
        if v < -TOL:  # negative only when they overlap
            assert area > 0.0, (x, y, th, v)
        if area > 1e-6:  # an overlap is always seen
            assert v < 0.0, (x, y, th, area)
        if v < -1e-6:  # -v is a lower bound on the separating translation: any shorter one still overlaps
            for phi in np.linspace(0.0, 2 * math.pi, 12, endpoint=False):
                moved = shapely.affinity.translate(placed, 0.999 * -v * math.cos(phi), 0.999 * -v * math.sin(phi))
                assert _overlap_area(moved, finger) > 0.0, (x, y, th, v, phi)
    return values


def _random_configs(rng, n, spread=25.0):
    xy = rng.uniform(-spread, spread, (n, 2))
    return np.column_stack([xy, rng.uniform(-180, 180, n)])


# ------------------------------------------------------------------------------ the kernel
@pytest.mark.parametrize("seed", range(12))
def test_random_polygons_against_shapely(seed):
    rng = np.random.default_rng(seed)
    geom = random_polygon(rng)
    finger = shapely.affinity.translate(random_polygon(rng, radius=(3.0, 12.0)), *rng.uniform(-10, 10, 2))
    values = _check_against_shapely(geom, finger, _random_configs(rng, 60))
    assert np.any(values > 0) and np.any(values < 0)  # both kinds of configuration were met


@pytest.mark.parametrize("seed", range(6))
def test_slivers_and_concave_shapes(seed):
    rng = np.random.default_rng(100 + seed)
    sliver = shapely.affinity.rotate(box(-15.0, -0.02, 15.0, 0.02), float(rng.uniform(0, 180)), origin=(0, 0))
    comb = Polygon([(-12, -6), (12, -6), (12, 6), (8, 6), (8, -2), (4, -2), (4, 6), (-4, 6), (-4, -2), (-12, -2)])
    v_groove = Polygon([(-10, 0), (10, 0), (10, 12), (0.5, 2), (-10, 12)])
    for geom, finger in [(sliver, comb), (comb, sliver), (random_polygon(rng), v_groove), (comb, v_groove)]:
        _check_against_shapely(geom, finger, _random_configs(rng, 40, spread=15.0))


def test_crossing_without_any_vertex_inside():
    # A plus sign: a long thin bar across a thin wall; no vertex of either lies inside the other.
    bar = box(-20.0, -1.0, 20.0, 1.0)
    wall = box(-1.5, -30.0, 1.5, 30.0)
    (v,) = _check_against_shapely(bar, wall, [(0.0, 0.0, 0.0)])
    assert v <= -1.0  # the bar's edges inside the wall are 1.5 mm deep, the wall's inside the bar 1 mm


def test_holes_and_several_parts():
    frame = Point(0, 0).buffer(30.0, quad_segs=16).difference(Point(0, 0).buffer(20.0, quad_segs=16))
    pads = MultiPolygon([box(-40, -3, -32, 3), box(32, -3, 40, 3)])
    rng = np.random.default_rng(7)
    geom = random_polygon(rng, radius=(4.0, 9.0))
    for finger in (frame, pads):
        _check_against_shapely(geom, finger, _random_configs(rng, 60, spread=32.0))
    # Inside the frame's window, with no boundary crossing: disjoint, at the distance to the hole's ring.
    (v,) = polygon_clearance(box(-2, -2, 2, 2), [frame], [(0.0, 0.0, 0.0)])
    assert v == pytest.approx(shapely.distance(box(-2, -2, 2, 2), frame))
    # The frame wholly inside a large object: overlapping although no boundaries meet.
    (v,) = _check_against_shapely(box(-50, -50, 50, 50), frame, [(0.0, 0.0, 0.0)])
    assert v <= -19.0


def test_touching_is_zero_and_free():
    geom = random_polygon(3)
    placed = place(geom, 1.0, 2.0, 30.0)
    x_max = float(shapely.bounds(placed)[2])
    wall = box(x_max, -40.0, x_max + 5.0, 40.0)  # touches the placed polygon's rightmost vertex
    (v,) = polygon_clearance(geom, [wall], [(1.0, 2.0, 30.0)])
    assert abs(v) < 1e-9
    # Edge on edge: a square standing on a table.
    (v,) = polygon_clearance(box(-5, -5, 5, 5), [box(-50, -20, 50, -5)], [(0.0, 0.0, 0.0)])
    assert abs(v) < 1e-12
    # Vertex on vertex.
    (v,) = polygon_clearance(box(0, 0, 4, 4), [box(4, 4, 8, 8)], [(0.0, 0.0, 0.0)])
    assert abs(v) < 1e-12
    # Just apart and just into it.
    v_apart, v_in = polygon_clearance(box(-5, -5, 5, 5), [box(-50, -20, 50, -5)], [(0, 1e-6, 0), (0, -1e-3, 0)])
    assert v_apart == pytest.approx(1e-6, abs=1e-12) and v_in == pytest.approx(-1e-3, abs=1e-12)


def test_disc_finger_as_a_fine_polygon_agrees_with_the_disc_kernel():
    rng = np.random.default_rng(11)
    r, centre = 6.0, (4.0, -3.0)
    poly, err = shapes.disc(r, segments=256)
    finger = shapely.affinity.translate(poly, *centre)
    for seed in range(4):
        geom = random_polygon(rng)
        configs = _random_configs(rng, 80, spread=20.0)
        v_poly = polygon_clearance(geom, [finger], configs)
        v_disc = clearance(geom, [centre], [r], configs)
        apart = v_disc > err
        # Disjoint: the same distance within the polygonization error (the polygon is inscribed).
        assert np.all(np.abs(v_poly[apart] - v_disc[apart]) <= err + 1e-9), seed
        # Overlapping: negative, and no deeper than the disc's (the disc kernel gives minus the true
        # penetration depth, of which -v_poly is a lower bound).
        deep = v_disc < -err
        assert np.all(v_poly[deep] < 0) and np.all(v_poly[deep] >= v_disc[deep] - err - 1e-9), seed
    # Against a flat edge the two depths are the same (the disc's deepest point is one of its vertices).
    v_poly, v_disc = (
        polygon_clearance(box(-20, -5, 20, 5), [poly], [(0.0, 9.0, 0.0)])[0],
        clearance(box(-20, -5, 20, 5), [(0.0, 0.0)], [r], [(0.0, 9.0, 0.0)])[0],
    )
    assert v_disc == pytest.approx(-2.0) and v_poly == pytest.approx(v_disc, abs=err + 1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_padded_fingers_against_shapely(seed):
    """A finger grown by ``pad``: its clearance is the distance to the grown finger, negative only when they overlap."""
    rng = np.random.default_rng(100 + seed)
    geom = random_polygon(seed)
    finger = shapely.affinity.translate(random_polygon(seed + 50, radius=(2.0, 4.0)), 12.0, 0.0)
    pad = float(rng.uniform(0.3, 2.0))
    configs = _random_configs(rng, 300)
    values = polygon_clearance(geom, [finger], configs, pads=pad)
    plain = polygon_clearance(geom, [finger], configs)
    assert np.allclose(values, plain - pad)
    for (x, y, th), v in zip(configs, values, strict=True):
        placed = place(geom, x, y, th)
        dist = float(shapely.distance(placed, finger))
        if dist > 1e-9:
            assert v == pytest.approx(dist - pad, abs=1e-8)
        if v < -1e-6:  # negative only when the part reaches into the grown finger
            assert dist < pad


@pytest.mark.parametrize("seed", range(8))
def test_the_inscribed_and_bounding_circles_hold(seed):
    """The disc tests' circles: the polygon holds the inscribed circle and lies in the bounding circle."""
    geom = random_polygon(seed)
    if seed % 2:
        geom = geom.difference(Point(geom.centroid).buffer(1.5))  # a hole, maybe where the circle would be
    (cx, cy, r, _, _, ix, iy, ri) = PolygonFingers.of([geom]).circles[0]
    xy = shapely.get_coordinates(geom)
    assert np.max(np.hypot(xy[:, 0] - cx, xy[:, 1] - cy)) <= r + 1e-9
    assert geom.covers(Point(ix, iy).buffer(ri, quad_segs=8)) and ri > 0


def test_disc_fingers_alone_match_clearance():
    geom = random_polygon(5)
    centres, radii = [(10.0, 0.0), (-8.0, 4.0)], [3.0, 5.0]
    configs = _random_configs(np.random.default_rng(5), 50)
    got = polygon_clearance(geom, [], configs, centres=centres, radii=radii)
    assert np.array_equal(got, clearance(geom, centres, radii, configs))
    # Mixed: the least over both kinds.
    pad = box(-3, 12, 3, 18)
    both = polygon_clearance(geom, [pad], configs, centres=centres, radii=radii)
    assert np.array_equal(both, np.minimum(got, polygon_clearance(geom, [pad], configs)))


def test_inputs_are_checked():
    with pytest.raises(ValueError, match="at least one finger"):
        polygon_clearance(box(0, 0, 1, 1), [], [(0, 0, 0)])
    with pytest.raises(GeometryError):
        polygon_clearance(box(0, 0, 1, 1), [Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])], [(0, 0, 0)])
    with pytest.raises(ValueError, match="polygonization error"):
        PolygonFingers.of([box(0, 0, 1, 1)], errors=-1.0)
    with pytest.raises(ValueError, match="pad"):
        PolygonFingers.of([box(0, 0, 1, 1)], pads=[-0.5])
    fingers = PolygonFingers.of([box(0, 0, 2, 2), box(5, 5, 6, 7)], pads=[0.0, 0.5], errors=[0.1, 0.2])
    assert fingers.rows.shape == (8, 7) and fingers.offsets.tolist() == [0, 4, 8]
    assert fingers.circles[0, :5].tolist() == pytest.approx([1.0, 1.0, math.sqrt(2), 0.1, 0.0])
    assert fingers.circles[0, 5:].tolist() == pytest.approx([1.0, 1.0, 1.0], abs=1e-2)  # the inscribed circle
    reach = fingers.circles[:, 2] + fingers.circles[:, 3] + fingers.circles[:, 4]  # bounding radius, error, pad
    assert reach.tolist() == pytest.approx([math.sqrt(2) + 0.1, math.hypot(0.5, 1.0) + 0.2 + 0.5])
    assert np.allclose(polygon_rows(box(0, 0, 2, 2))[:, 6], 1.0)


# ------------------------------------------------------------------------------ the classifier
def _grid(x_lo, y_lo, cell_mm, nx, ny, ntheta, theta_lo_deg=0.0):
    return GridSpec(x_lo, y_lo, cell_mm, nx, ny, 360.0 / ntheta, ntheta, 360.0, theta_lo_deg)


def _sample_in_cell(grid, rng, i, j, k, n):
    x, y, th = grid.cell_centre(i, j, k)
    h, ht = grid.cell_mm / 2, grid.cell_deg / 2
    return np.column_stack(
        [x + rng.uniform(-h, h, n), y + rng.uniform(-h, h, n), th + rng.uniform(-ht, ht, n)]
    ).tolist() + [[x + h, y + h, th + ht], [x - h, y - h, th - ht]]


def _check_cells(geom, polygons, grid, classes, rng, *, centres=(), radii=(), per_cell=3, max_cells=250):
    """Sampled exact checks (shapely) that FREE cells are free and BLOCKED cells blocked; counts checked."""
    checked = {FREE: 0, BLOCKED: 0}
    for cls in (FREE, BLOCKED):
        cells = np.argwhere(classes == cls)
        for i, j, k in cells[rng.permutation(len(cells))[:max_cells]]:
            for x, y, th in _sample_in_cell(grid, rng, i, j, k, per_cell):
                placed = place(geom, x, y, th)
                overlap = any(_overlap_area(placed, f) > 0 for f in polygons)
                if len(centres):
                    overlap = overlap or naive_clearance(geom, centres, radii, x, y, th) < 0
                if cls == FREE:
                    assert not overlap and all(shapely.distance(placed, f) > 0 for f in polygons), (i, j, k)
                else:
                    assert overlap, (i, j, k, x, y, th)
            checked[cls] += 1
    return checked


@pytest.mark.parametrize("seed", range(3))
def test_classifier_free_and_blocked_cells_hold_at_sampled_points(seed):
    rng = np.random.default_rng(200 + seed)
    geom = random_polygon(rng, radius=(5.0, 12.0))
    polygons = [
        shapely.affinity.translate(random_polygon(rng, radius=(2.0, 6.0)), 14.0, 0.0),
        box(-30.0, -24.0, 30.0, -18.0),  # a table
        Polygon([(-22, 10), (-10, 10), (-16, 4)]),  # a V jaw's tip
    ]
    centres, radii = [(0.0, 16.0)], [3.0]
    grid = _grid(-20.0, -16.0, 1.0, 40, 32, 24)
    classes = classify_polygon_fingers(geom, polygons, grid, centres=centres, radii=radii)
    assert classes.shape == grid.shape and classes.dtype == np.int8
    checked = _check_cells(geom, polygons, grid, classes, rng, centres=centres, radii=radii)
    assert checked[FREE] > 50 and checked[BLOCKED] > 50


def test_classifier_with_disc_fingers_only_matches_classify():
    geom = random_polygon(9)
    centres, radii = [(10.0, 0.0), (-8.0, 4.0)], [3.0, 5.0]
    grid = _grid(-15.0, -15.0, 1.0, 30, 30, 12)
    assert np.array_equal(
        classify_polygon_fingers(geom, [], grid, centres=centres, radii=radii), classify(geom, centres, radii, grid)
    )


def test_far_fingers_change_nothing():
    geom = random_polygon(4)
    grid = _grid(-10.0, -10.0, 1.0, 20, 20, 12)
    near = [box(12, -3, 18, 3)]
    far = near + [box(500, 500, 510, 510), Point(-400, 0).buffer(10.0)]
    assert np.array_equal(classify_polygon_fingers(geom, near, grid), classify_polygon_fingers(geom, far, grid))


def _box_of_walls(half_inside, thickness):
    a, t = half_inside, thickness
    return [box(-a - t, a, a + t, a + t), box(-a - t, -a - t, a + t, -a), box(a, -a, a + t, a), box(-a - t, -a, -a, a)]


def test_disc_in_a_box_of_walls():
    # A disc of radius R in a box whose walls' inner faces are at +-A: free exactly when max(|x|, |y|) <= A - R.
    R, A, T = 10.0, 25.0, 10.0
    geom, err = shapes.disc(R, segments=64)
    walls = _box_of_walls(A, T)
    grid = _grid(-30.0, -30.0, 0.5, 120, 120, 36)
    classes = classify_polygon_fingers(geom, walls, grid, polygonization_error=err)
    h = grid.cell_mm / 2
    x, y = np.meshgrid(grid.xs, grid.ys, indexing="ij")
    far_corner = np.maximum(np.abs(x) + h, np.abs(y) + h)  # the largest max(|x|, |y|) over the cell
    near_corner = np.maximum(np.abs(x), np.abs(y)) - h  # at most the least over the cell
    free_limit = A - R
    for k in range(grid.ntheta):
        assert np.all(far_corner[classes[:, :, k] == FREE] <= free_limit)
        assert np.all(near_corner[classes[:, :, k] == BLOCKED] > free_limit)
    # Decided wherever the centre is clear of the free square's edge by twice the cell's bound.
    b = math.hypot(h, h) + R * math.radians(grid.cell_deg / 2) + err
    centre = np.maximum(np.abs(x), np.abs(y))
    for k in range(grid.ntheta):
        assert np.all(classes[:, :, k][centre < free_limit - 2 * b] == FREE)
        assert np.all(classes[:, :, k][centre > free_limit + 2 * b] == BLOCKED)


def test_square_in_a_slot():
    # A square of side S between two walls |y| >= W/2: free iff |y| + (S/2)(|cos th| + |sin th|) <= W/2.
    S, W = 20.0, 24.0
    geom = box(-S / 2, -S / 2, S / 2, S / 2)
    walls = [box(-60.0, W / 2, 60.0, W / 2 + 8.0), box(-60.0, -W / 2 - 8.0, 60.0, -W / 2)]
    grid = _grid(-10.0, -8.0, 0.5, 40, 32, 72, theta_lo_deg=0.0)
    classes = classify_polygon_fingers(geom, walls, grid)

    def free(y, th):
        t = np.radians(th)
        return np.abs(y) + S / 2 * (np.abs(np.cos(t)) + np.abs(np.sin(t))) <= W / 2

    rng = np.random.default_rng(3)
    for cls, want in ((FREE, True), (BLOCKED, False)):
        for i, j, k in np.argwhere(classes == cls)[rng.permutation(int(np.sum(classes == cls)))[:2000]]:
            pts = np.array(_sample_in_cell(grid, rng, i, j, k, 6))
            assert np.all(free(pts[:, 1], pts[:, 2]) == want), (cls, i, j, k)
    # In the first theta cell (about theta = 0) the centre's clearance is 2 - |y| mm, so a cell is decided
    # once that clears the cell's bound b (the square's radius S / sqrt(2) for the turn).
    b = math.hypot(0.25, 0.25) + math.hypot(S / 2, S / 2) * math.radians(grid.cell_deg / 2) + 1e-6
    ys = grid.ys
    assert np.all(classes[:, np.abs(ys) < 2.0 - b, 0] == FREE)
    assert np.all(classes[:, np.abs(ys) > 2.0 + b, 0] == BLOCKED)
    # Turned by 45 degrees it fits nowhere (S sqrt(2) > W).
    k45 = int(round(45.0 / grid.cell_deg))
    assert np.all(classes[:, :, k45] == BLOCKED)


# ------------------------------------------------------------------------------ moving polygon fingers
def test_polygon_finger_at_a_setting():
    jaw = Polygon([(0, -5), (10, -5), (10, 5), (0, 5), (6, 0)])  # a V groove opening towards -x
    f = PolygonFinger(jaw, origin=(20.0, 1.0), direction=(0.5, 0.0), pivot=(10.0, 0.0), turn=2.0)
    assert f.polygon_at(0.0).equals(shapely.affinity.translate(jaw, 20.0, 1.0))
    # At d = 10: the frame slid by (5, 0) and turned 20 degrees about its pivot (10, 0).
    got = np.asarray(f.polygon_at(10.0).exterior.coords)[:-1]
    t = math.radians(20.0)
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    want = (np.asarray(jaw.exterior.coords)[:-1] - (10.0, 0.0)) @ rot.T + (10.0, 0.0) + (25.0, 1.0)
    assert np.allclose(got, want)
    assert not f.fixed and PolygonFinger(jaw).fixed
    with pytest.raises(ValueError, match="direction"):
        PolygonFinger(jaw, direction=(1.0, math.nan))
    with pytest.raises(GeometryError):
        PolygonFinger(Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]))


@pytest.mark.parametrize("seed", range(5))
def test_polygon_finger_bounds_hold_over_the_interval(seed):
    rng = np.random.default_rng(300 + seed)
    f = PolygonFinger(
        random_polygon(rng, radius=(4.0, 10.0)),
        origin=tuple(rng.uniform(-20, 20, 2)),
        direction=tuple(rng.uniform(-1, 1, 2)),
        pivot=tuple(rng.uniform(-5, 5, 2)),
        turn=float(rng.uniform(-3, 3)),
    )
    lo, hi = sorted(rng.uniform(-5, 5, 2))
    e = f.max_displacement(lo, hi)
    mid = np.asarray(f.polygon_at(0.5 * (lo + hi)).exterior.coords)
    inner, outer = f.bounding(lo, hi)
    for d in np.linspace(lo, hi, 25):
        at = f.polygon_at(d)
        assert np.max(np.hypot(*(np.asarray(at.exterior.coords) - mid).T)) <= e + 1e-12
        assert outer.covers(at)
        assert inner is None or at.covers(inner)
    # Not much more than needed: outer within the dilation by e / cos(pi / 16), inner keeps the eroded core.
    p = f.polygon_at(0.5 * (lo + hi))
    assert outer.area <= p.buffer(e / math.cos(math.pi / 16) + 1e-9, quad_segs=64).area + 1e-6
    core = p.buffer(-1.1 * e, quad_segs=64)
    assert core.is_empty or (inner is not None and inner.covers(core))


def test_polygon_finger_bounds_fixed_and_vanishing():
    pad = box(-1.0, -4.0, 1.0, 4.0)
    fixed = PolygonFinger(pad, origin=(3.0, 0.0))
    inner, outer = fixed.bounding(0.0, 10.0)
    assert inner.equals(outer) and outer.equals(fixed.polygon_at(0.0))
    # A 2 mm thin pad sliding 3 mm either way keeps no core.
    inner, outer = PolygonFinger(pad, direction=(1.0, 0.0)).bounding(-3.0, 3.0)
    assert inner is None and outer.covers(box(-4.0, -4.0, 4.0, 4.0))
    with pytest.raises(ValueError, match="interval"):
        fixed.bounding(2.0, 1.0)
