"""The four-bar loop over (x, y, theta, phi) (cspace/loops.py, cspace/loop_topology.py): clearance, bounds, classes."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

from conditions.four_bar import critical_alpha, critical_half_distance
from cspace import _loop_kernels
from cspace.clearance import BLOCKED, FREE
from cspace.loops import (
    SURE,
    FourBarLoop,
    box_bound,
    classify_loop_boxes,
    loop_values,
    loop_window,
    make_loop_grid,
    rigid_class,
    soft_class,
    surround_class,
    vertices,
)
from tests.helpers.shapes import FOUR_BAR, four_bar_hand, four_bar_loop

# The paper's loop and hand (Eq. 25): a = 79.9, t = 3.7, r_rigid = 7, r_soft = 10.5 mm.
LOOP = four_bar_loop()
HAND = four_bar_hand()
B_RIGID = critical_half_distance(FOUR_BAR["a"], FOUR_BAR["t"], FOUR_BAR["r_rigid"])  # 47.814 mm: 2 b = 95.63 mm
B_SOFT = critical_half_distance(FOUR_BAR["a"], FOUR_BAR["t"], FOUR_BAR["r_soft"])  # 40.963 mm: 2 b = 81.93 mm


def _fingers(d):
    return HAND.centres(d), HAND.rigid_radii, HAND.soft_radii


def _random_configs(rng, n, spread=30.0):
    return np.column_stack(
        [
            rng.uniform(-spread, spread, n),
            rng.uniform(-spread, spread, n),
            rng.uniform(0, 360, n),
            rng.uniform(1, 179, n),
        ]
    )


def _shapely_values(loop, centres, r_rigid, r_soft, q):
    """Reference: each link a shapely LineString, the loop's centre polygon a shapely Polygon."""
    v = vertices(loop, q)
    links = [LineString([v[k], v[(k + 1) % 4]]) for k in range(4)]
    poly = Polygon(v)
    rigid, soft, inside = np.inf, np.inf, True
    for p, rr, rs in zip(centres, r_rigid, r_soft, strict=True):
        g = min(shapely.distance(link, Point(p)) for link in links)
        rigid, soft = min(rigid, g - loop.t - rr), min(soft, g - loop.t - rs)
        inside = inside and poly.contains(Point(p))
    return rigid, soft, inside


def test_clearance_matches_shapely_reference():
    rng = np.random.default_rng(1)
    for d in (40.0, 88.8):
        centres, rr, rs = _fingers(d)
        q = _random_configs(rng, 300)
        got = loop_values(LOOP, centres, rr, rs, q)
        ref = np.array([_shapely_values(LOOP, centres, rr, rs, c) for c in q])
        np.testing.assert_allclose(got[:, :2], ref[:, :2], atol=1e-9, rtol=0)
        np.testing.assert_array_equal(got[:, 2] > 0, ref[:, 2] > 0)
        assert 0 < np.count_nonzero(ref[:, 2]) < len(q)  # both cases were drawn


def test_clearance_matches_shapely_buffered_links():
    # A link is a capsule: LineString.buffer(t). Outside every capsule, the clearance is the distance to
    # the buffered links minus r; shapely's buffer is a polygon inscribed in the round caps, so it may
    # be farther by at most t (1 - cos(pi / (4 quad_segs))); on the straight flanks it is exact.
    rng = np.random.default_rng(2)
    quad_segs = 64
    cap_error = LOOP.t * (1 - math.cos(math.pi / (4 * quad_segs)))
    centres, rr, rs = _fingers(88.8)
    q = _random_configs(rng, 200)
    got = loop_values(LOOP, centres, rr, rs, q)
    checked = 0
    for c, v in zip(q, got, strict=True):
        w = vertices(LOOP, c)
        links = shapely.union_all(
            [LineString([w[k], w[(k + 1) % 4]]).buffer(LOOP.t, quad_segs=quad_segs) for k in range(4)]
        )
        dist = min(shapely.distance(links, Point(p)) for p in centres)
        if dist > 0:
            checked += 1
            assert -1e-9 <= dist - (v[0] + rr[0]) <= cap_error + 1e-9
    assert checked > 100


def test_paper_stretched_state_touches_the_fingers():
    # Eq. 44 by hand: in the state (0, 0, 0, 2 alpha*) with fingers at +-b_rigid, each link is tangent
    # to a rigid finger, so the exact clearance is 0; the soft one is r_rigid - r_soft = -3.5 mm.
    phi = 2 * math.degrees(critical_alpha(79.9, 3.7, 7.0))
    v = loop_values(LOOP, *_fingers(2 * B_RIGID), [(0.0, 0.0, 0.0, phi)])[0]
    assert v[0] == pytest.approx(0.0, abs=1e-9)
    assert v[1] == pytest.approx(-3.5, abs=1e-9)
    assert v[2] == 1.0


def test_symmetries_of_the_rhombus():
    # Turning by 180 degrees maps the loop onto itself; so does (theta + 90, 180 - phi).
    rng = np.random.default_rng(3)
    centres, rr, rs = _fingers(70.0)
    q = _random_configs(rng, 100)
    base = loop_values(LOOP, centres, rr, rs, q)
    turned = loop_values(LOOP, centres, rr, rs, q + [0, 0, 180, 0])
    swapped = loop_values(LOOP, centres, rr, rs, q * [1, 1, 1, -1] + [0, 0, 90, 180])
    np.testing.assert_allclose(turned, base, atol=1e-9)
    np.testing.assert_allclose(swapped, base, atol=1e-9)
    # Outside [0, 180] degrees (where a local search may wander) phi gives the same vertex set as
    # -phi and 360 - phi: the values must be those of the same loop.
    np.testing.assert_allclose(loop_values(LOOP, centres, rr, rs, q * [1, 1, 1, -1]), base, atol=1e-9)
    np.testing.assert_allclose(loop_values(LOOP, centres, rr, rs, q * [1, 1, 1, -1] + [0, 0, 0, 360]), base, atol=1e-9)


def _boxes(rng, n, d):
    """Random boxes near the paper's caging states (where classes change), with their half-sizes."""
    phi0 = 2 * math.degrees(critical_alpha(79.9, 3.7, 7.0))
    centres = np.column_stack([rng.normal(0, 3, n), rng.normal(0, 3, n), rng.normal(0, 4, n), rng.normal(phi0, 6, n)])
    return centres, (0.5, 1.0, 2.0)  # mm, deg, deg


def _sample_box(rng, c, half, m):
    h = np.array([half[0], half[0], half[1], half[2]])
    return c + rng.uniform(-1, 1, (m, 4)) * h


def _worst_ratio(rng, d, half, n=150, m=40):
    """Largest sampled |g(q) - g(q0)| / (b - 1e-7) over random boxes of half-sizes ``half`` (mm, deg, deg)."""
    centres, rr, rs = _fingers(d)
    boxes, _ = _boxes(rng, n, d)
    pts = np.concatenate([_sample_box(rng, c, half, m) for c in boxes])
    worst = 0.0
    for f in range(2):
        one = (centres[f : f + 1], rr[f : f + 1], rs[f : f + 1])
        g0 = np.repeat(loop_values(LOOP, *one, boxes)[:, 0], m)
        g = loop_values(LOOP, *one, pts)[:, 0]
        b = np.repeat([box_bound(LOOP, c, *half, centres[f]) - 1e-7 for c in boxes], m)
        worst = max(worst, float(np.max(np.abs(g - g0) / b)))
    return worst


def test_bound_holds_at_random_points_inside_boxes():
    # |g(q) - g(q0)| <= b for each finger's clearance g, in boxes that extend in all four axes.
    rng = np.random.default_rng(4)
    assert _worst_ratio(rng, 90.0, (0.5, 1.0, 2.0)) <= 1.0


def test_weakened_bounds_fail_at_random_points():
    # The test above can fail: in boxes extending along one axis only, the sampled change exceeds
    # the half-side h where the bound has the half diagonal sqrt(2) h, exceeds half the rotation arm
    # term, and is not zero where the joint-angle term alone bounds it.
    rng = np.random.default_rng(6)
    assert _worst_ratio(rng, 90.0, (0.5, 0.0, 0.0)) > 1 / math.sqrt(2)
    assert _worst_ratio(rng, 90.0, (0.0, 1.0, 0.0)) > 0.5
    assert _worst_ratio(rng, 90.0, (0.0, 0.0, 2.0)) > 1e-3


def _violations(codes, boxes, half, d, rng, m=30):
    """Sampled points that contradict their box's certified classes."""
    v = loop_values(LOOP, *_fingers(d), np.concatenate([_sample_box(rng, c, half, m) for c in boxes]))
    code = np.repeat(codes, m)
    free, inside = v[:, 0] >= 0, v[:, 2] > 0
    bad = (code == 0) & free & inside  # rigid-blocked or surely outside, throughout
    bad |= (code != 0) & (rigid_class(code) == FREE) & (v[:, 0] <= 0)
    bad |= (code != 0) & (surround_class(code) == SURE) & ~inside
    bad |= (code != 0) & (soft_class(code) == FREE) & (v[:, 1] <= 0)
    bad |= (code != 0) & (soft_class(code) == BLOCKED) & (v[:, 1] >= 0)
    return int(np.count_nonzero(bad))


def test_kernel_classes_hold_at_random_points_and_a_weakened_kernel_fails():
    rng = np.random.default_rng(5)
    d, half = 85.0, (1.0, 2.0, 4.0)
    boxes, _ = _boxes(rng, 400, d)
    codes = classify_loop_boxes(LOOP, *_fingers(d), boxes, *half)
    assert len(set(codes.tolist())) >= 4  # several classes were drawn
    assert _violations(codes, boxes, half, d, rng) == 0
    # A kernel told a third of the boxes' half-sizes: some class must then fail at a sampled point.
    weak = np.empty(len(boxes), dtype=np.int8)
    b = boxes.copy()
    b[:, 2:] = np.radians(b[:, 2:])
    centres, rr, rs = _fingers(d)
    _loop_kernels.classify_boxes(
        b,
        math.sqrt(2) * half[0] / 3,
        math.radians(half[1]) / 3,
        math.radians(half[2]) / 3,
        LOOP.a,
        LOOP.t,
        centres,
        rr,
        rs,
        1e-7,
        weak,
    )
    assert _violations(weak, boxes, half, d, rng) > 0


def test_window_holds_the_caged_configurations():
    # |p - c| <= a - t - r for each finger; the lens at d = 88.8: x within +-(69.2 - 44.4), y within
    # +-sqrt(69.2^2 - 44.4^2) = +-53.08 mm.
    w = loop_window(LOOP, *_fingers(88.8)[:2])
    assert w == pytest.approx((-24.8, 24.8, -53.078, 53.078), abs=1e-3)
    assert loop_window(LOOP, *_fingers(2 * 69.2 + 0.1)[:2]) is None


def test_bad_loop_input_is_refused():
    with pytest.raises(ValueError, match="t must be"):
        FourBarLoop(79.9, -1.0)
    for a in (0.0, -5.0, math.nan):
        with pytest.raises(ValueError, match="a must be"):
            FourBarLoop(a, 3.7)
    with pytest.raises(ValueError, match="resolution"):
        make_loop_grid((-1, 1, -1, 1), cell_mm=0.0, cell_deg=1.0)
    with pytest.raises(ValueError, match="r_rigid <= r_soft"):
        loop_values(LOOP, [(0, 0)], [7.0], [5.0], [(0, 0, 0, 60)])


def test_labelling_merges_across_the_theta_seam():
    from cspace.loop_topology import label_loop_cells

    nt = 12
    # Cells at theta slices 11 and 0 (neighbours across the seam) with the same x, y, phi: one component.
    assert label_loop_cells(np.array([[0, 0, 11, 0], [0, 0, 0, 0]]), nt).count == 1
    # Diagonal neighbours across the seam (full connectivity): still one.
    assert label_loop_cells(np.array([[0, 0, 11, 0], [1, 1, 0, 1]]), nt).count == 1
    # Slices 0 and 6 are not neighbours; nor are x cells 0 and 2.
    assert label_loop_cells(np.array([[0, 0, 0, 0], [0, 0, 6, 0]]), nt).count == 2
    assert label_loop_cells(np.array([[0, 0, 3, 0], [2, 0, 3, 0]]), nt).count == 2
    # Every slice occupied: a ring through the seam, one component; with one slice missing, still one.
    ring = np.array([[0, 0, k, 0] for k in range(nt)])
    assert label_loop_cells(ring, nt).count == 1
    assert label_loop_cells(ring[ring[:, 2] != 5], nt).count == 1
    assert label_loop_cells(ring[(ring[:, 2] != 5) & (ring[:, 2] != 9)], nt).count == 2
