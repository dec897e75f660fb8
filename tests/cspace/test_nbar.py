"""Loops of n equal links and the strap: geometry, certified bounds, branch-and-bound verdicts (mm)."""

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from conditions.four_bar import FourBarParameters
from cspace.nbar import (
    LoopParameters,
    box_bounds,
    box_bounds_affine,
    finger_centres,
    is_simple,
    link_distances,
    loop_clearance,
    loop_vertices,
    stadium_loop,
    winding_number,
)
from cspace.nbar_search import search
from tests.helpers.shapes import FOUR_BAR
from verify.kinds.n_bar.setting import LoopSetting, check_loop, exact_witness_clearance

FOUR = FourBarParameters(**FOUR_BAR)


def _closed(p, rng):
    """A random closed configuration: n - 2 random directions, the last free one by circle intersection."""
    while True:
        phis = rng.uniform(0, 2 * math.pi, p.n - 1)
        s = np.array([np.cos(phis[:-1]).sum(), np.sin(phis[:-1]).sum()])
        if 1e-3 < np.hypot(*s) < 2:
            break
    gamma, beta = math.atan2(s[1], s[0]), math.acos(-np.hypot(*s) / 2)
    phis[-1] = gamma + beta
    return loop_vertices(p, rng.uniform(-20, 20, 2), phis)


@pytest.mark.parametrize("n", [4, 5, 6])
def test_clearance_against_shapely(n):
    rng = np.random.default_rng(n)
    p = LoopParameters(n, 60.0, 3.0)
    r = 7.0
    checked = 0
    for _ in range(40):
        v = _closed(p, rng)
        # closed: every link, the last included, has length a
        assert np.allclose(np.hypot(*(np.roll(v, -1, axis=0) - v).T), p.a, atol=1e-9)
        cen = finger_centres(rng.uniform(20, 100))
        ours = loop_clearance(v, cen, r + p.t)
        ref = min(
            LineString([v[i], v[(i + 1) % n]]).buffer(p.t, quad_segs=256).distance(Point(c).buffer(r, quad_segs=256))
            for i in range(n)
            for c in cen
        )
        if ours > 0:
            assert ref == pytest.approx(ours, abs=2e-4)  # polygonized circles: error < 3e-5 mm each
            checked += 1
        else:
            assert ref < 2e-4
    assert checked > 5


@pytest.mark.parametrize("n", [4, 6])
def test_box_bounds_hold_at_random_points(n):
    rng = np.random.default_rng(10 + n)
    small_rng = np.random.default_rng(20 + n)  # samples in the small boxes (rng draws the boxes as before)
    p = LoopParameters(n, 50.0, 3.0)
    cen = finger_centres(70.0)
    small = 0
    for _ in range(30):
        mid = np.concatenate([rng.uniform(-30, 30, 2), rng.uniform(0, 2 * math.pi, n - 1)])
        half = np.concatenate([rng.uniform(0, 5, 2), rng.uniform(0, 0.3, n - 1)])
        # The drawn box, and the same box shrunk to half-sizes below 1 (rarely drawn: half.max() < 1).
        for box_half, box_rng in ((half, rng), (half * min(1.0, 0.9 / half.max()), small_rng)):
            lo, hi = mid - box_half, mid + box_half
            d_lo, d_hi, s_lo, s_hi = box_bounds(p, lo, hi, cen)
            a_hi, as_lo, as_hi = box_bounds_affine(p, lo, hi, cen)
            for _ in range(50):
                q = box_rng.uniform(lo, hi)
                dist = link_distances(loop_vertices(p, q[:2], q[2:]), cen)
                assert np.all(d_lo <= dist + 1e-9) and np.all(dist <= d_hi + 1e-9) and np.all(dist <= a_hi + 1e-9)
                s = math.hypot(np.cos(q[2:]).sum(), np.sin(q[2:]).sum())
                assert s_lo - 1e-12 <= s <= s_hi + 1e-12 and as_lo - 1e-12 <= s <= as_hi + 1e-12
            # the affine bound is the tighter one on small boxes (first order with the normal's share)
            if box_half.max() < 1.0:
                small += 1
                assert np.mean(a_hi <= d_hi + 1e-9) > 0.5
            # the bound is not vacuous: at the centre it is attained within the box's reach
            assert np.all(d_hi - d_lo <= 2 * (math.hypot(*box_half[:2]) + p.a * box_half[2:].sum()) + 1e-9)
    assert small >= 30  # every shrunk box at least


def test_square_by_hand():
    # A square of side 10 centred at 0 around centres (+-2, 0): nearest edge x = 5 is 3 away.
    p = LoopParameters(4, 10.0, 1.0)
    v = loop_vertices(p, (0.0, 0.0), np.radians([0.0, 90.0, 180.0]))
    assert loop_clearance(v, finger_centres(4.0), 2.0) == pytest.approx(1.0)
    assert winding_number(v, (2.0, 0.0)) == 1 and winding_number(v, (7.0, 0.0)) == 0
    assert is_simple(v)
    bow_tie = np.array([[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]])
    assert not is_simple(bow_tie)


@pytest.mark.slow
def test_witness_is_a_real_loop():
    p = LoopParameters(4, FOUR.a, FOUR.t)
    res = search(p, 94.0, FOUR.r_rigid + FOUR.t, time_limit=20)
    assert res.status == "witness"
    v, cen = res.witness, finger_centres(94.0)
    assert np.allclose(np.hypot(*(np.roll(v, -1, axis=0) - v).T), p.a, atol=1e-9)
    assert all(winding_number(v, c) != 0 for c in cen) and is_simple(v)
    # the same clearance, independently by shapely (exact segment-point distance)
    ref = min(LineString([v[i], v[(i + 1) % 4]]).distance(Point(c)) for i in range(4) for c in cen)
    assert ref - (FOUR.r_rigid + FOUR.t) == pytest.approx(res.witness_clearance, abs=1e-9) and ref > 10.7


def test_too_short_loop_is_refuted_by_the_boxes():
    # Perimeter 5 x 20 = 100 mm < 2 d_mn = 120 mm: no closed curve surrounds both centres.
    p = LoopParameters(5, 20.0, 2.0)
    assert search(p, 60.0, 9.0, use_perimeter_bound=False).status == "empty"
    # Perimeter 120 mm > 2 d = 100 mm but < 2 d + 2 pi rho = 156.5 mm: the boxes must prove it.
    p = LoopParameters(6, 20.0, 2.0)
    res = search(p, 50.0, 9.0, use_perimeter_bound=False, time_limit=20)
    assert res.status == "empty" and res.boxes > 1
    res = check_loop(LoopSetting("n_bar", p, 7.0, 9.0), 50.0)
    assert res.verdict == {"rigid_caging": "refuted", "soft_deformation": "proven", "grasp": "refuted"}


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(n=3, a=10.0, t=1.0), "n .* integer >= 4"),
        (dict(n=5.0, a=10.0, t=1.0), "n .* integer >= 4"),
        (dict(n=5, a=0.0, t=1.0), "a must be finite and > 0"),
        (dict(n=5, a=-1.0, t=1.0), "a must be finite and > 0"),
        (dict(n=5, a=10.0, t=-1.0), "t must be finite and > 0"),
    ],
)
def test_bad_parameters(kw, match):
    with pytest.raises(ValueError, match=match):
        LoopParameters(**kw)


def test_bad_search_input():
    p = LoopParameters(5, 60.0, 3.0)
    with pytest.raises(ValueError, match="d_mn must be finite"):
        search(p, -1.0, 10.0)
    with pytest.raises(ValueError, match="rho"):
        search(p, 50.0, 0.0)
    assert stadium_loop(LoopParameters(4, 10.0, 1.0), 100.0, 5.0) is None  # far too short


@pytest.mark.parametrize(
    "n, a, d, rho", [(4, 79.9, 95.3, 10.7), (4, 79.9, 96.0, 10.7), (5, 63.92, 60.0, 14.2), (5, 63.92, 110.0, 14.2)]
)
def test_symmetry_reductions_do_not_change_the_answer(n, a, d, rho):
    # The reflections and the cyclic relabelling only pick a representative (cspace.nbar):
    # the search over the whole domain gives the same outcome (four-bar: 95.3 caged, 96.0 not).
    p = LoopParameters(n, a, 3.7)
    reduced = search(p, d, rho, time_limit=20)
    full = search(p, d, rho, time_limit=20, symmetry=False)
    assert reduced.status == full.status != "budget"
    if full.status == "empty":
        assert full.boxes > reduced.boxes


def test_a_witness_failing_the_exact_recheck_is_not_claimed():
    # A configuration one link of which is 1e-3 mm too long is no loop of the scenario: the exact re-check
    # of the search's candidate must answer "nothing claimed" (not a witness, not a crash).
    from cspace.nbar_search import _checked_witness

    p = LoopParameters(4, FOUR.a, FOUR.t)
    res = search(p, 94.0, FOUR.r_rigid + FOUR.t, time_limit=20)
    bad = res.witness.copy()
    bad[0] += (bad[0] - bad[1]) / np.hypot(*(bad[0] - bad[1])) * 1e-3
    out = _checked_witness(p, bad, finger_centres(94.0), FOUR.r_rigid + FOUR.t, 1, 0.0)
    assert out.status == "budget" and "exact re-check" in out.reason
    assert exact_witness_clearance(p, bad, 94.0, FOUR.r_rigid + FOUR.t) is None
    assert exact_witness_clearance(p, res.witness, 94.0, FOUR.r_rigid + FOUR.t) > 0
