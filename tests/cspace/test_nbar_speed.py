"""The faster n-bar decisions give the same answers (mm).

The orientation reduction and the first-order hull bound never remove a box around a valid loop; two
workers, resumed searches, seeded and optimized witnesses and the memory of a verifier give the
verdicts of the plain search; bracket hints only choose where the sweep looks.
"""

import math

import numpy as np
import pytest

from cspace._nbar_kernels import _eval_box
from cspace.nbar import (
    N_HULL_DIRECTIONS,
    LoopParameters,
    finger_centres,
    is_simple,
    link_distances,
    loop_vertices,
    weights,
    winding_number,
)
from cspace.nbar_search import N_RAYS, search
from cspace.nbar_witness import closed_vertices, optimize_clearance, seed_parameters
from verify.kinds.n_bar.setting import decide, exact_witness_clearance, loop_setting
from verify.scenario import load_scenario


def _canonical(v, d):
    """The representative of the symmetry reductions (cspace.nbar): centroid (mm) and n - 1 directions."""
    v = np.array(v, dtype=float)
    c = v.mean(axis=0)
    if c[0] < 0:
        v[:, 0] *= -1
    if c[1] < 0:
        v[:, 1] *= -1
    if winding_number(v, (d / 2, 0.0)) < 0:  # reverse the links (after the reflections)
        v = v[::-1]
    dirs = np.arctan2(*(np.roll(v, -1, axis=0) - v)[:, ::-1].T) % (2 * math.pi)
    k = int(np.argmin(dirs))
    return np.roll(v, -k, axis=0).mean(axis=0), np.roll(dirs, -k)[:-1]


def _random_valid_loop(p, rng):
    """A random simple closed loop, rotated and moved so that two points inside it are the fingers.

    Returns (joints, d, rho): both finger centres inside with clearance rho > 0.
    """
    while True:
        phis = rng.uniform(0, 2 * math.pi, p.n - 1)
        s = np.array([np.cos(phis[:-1]).sum(), np.sin(phis[:-1]).sum()])
        if not 1e-3 < np.hypot(*s) < 2:
            continue
        phis[-1] = math.atan2(s[1], s[0]) + rng.choice([-1, 1]) * math.acos(-np.hypot(*s) / 2)
        v = loop_vertices(p, (0.0, 0.0), phis)
        if not is_simple(v):
            continue
        lo, hi = v.min(axis=0), v.max(axis=0)
        pts = rng.uniform(lo, hi, (2, 2))
        if any(winding_number(v, q) == 0 for q in pts):
            continue
        d = float(np.hypot(*(pts[1] - pts[0])))
        if d < 1.0:
            continue
        # move pts[0] -> (-d/2, 0), pts[1] -> (d/2, 0)
        ang = math.atan2(*(pts[1] - pts[0])[::-1])
        rot = np.array([[math.cos(-ang), -math.sin(-ang)], [math.sin(-ang), math.cos(-ang)]])
        w = (v - (pts[0] + pts[1]) / 2) @ rot.T
        rho = float(link_distances(w, finger_centres(d)).min()) * rng.uniform(0.3, 0.999)
        if rho > 0.5:
            return w, d, rho


@pytest.mark.parametrize("n", [4, 5, 6])
def test_no_rule_removes_a_box_around_a_valid_loop(n):
    # Every pruning rule (closure, discs, hull in fixed and adaptive directions with the first-order
    # bound, rays with the orientation reduction, link order) keeps every box that holds the
    # representative of a valid loop, at every size.
    rng = np.random.default_rng(100 + n)
    p = LoopParameters(n, 40.0, 1.0)
    W = weights(n)
    ang = np.arange(N_HULL_DIRECTIONS) * (2 * math.pi / N_HULL_DIRECTIONS)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    rang = np.arange(N_RAYS) * (2 * math.pi / N_RAYS)
    rays = np.stack([np.cos(rang), np.sin(rang)], axis=1)
    checked = 0
    for _ in range(60):
        v, d, rho = _random_valid_loop(p, rng)
        c, phis = _canonical(v, d)
        assert winding_number(loop_vertices(p, c, phis), (d / 2, 0.0)) > 0
        x = np.concatenate([c, phis])
        for h in (1e-6, 1e-3, 0.05, 0.5, 3.0, 20.0):
            hw = np.concatenate([[h, h], np.full(n - 1, h / 40)])
            lo, hi = x - hw * rng.uniform(0, 1, n + 1), x + hw * rng.uniform(0, 1, n + 1)
            alive, _ = _eval_box(
                lo,
                hi,
                n,
                p.a,
                W,
                np.abs(W),
                finger_centres(d),
                rho,
                dirs,
                rays,
                p.perimeter / 2 + 1,
                np.empty((9, 2 * n + 2)),
                True,
            )
            assert alive, (n, d, rho, h)
            checked += 1
    assert checked == 360


FIVE = loop_setting(load_scenario("five-bar"))


@pytest.mark.parametrize(
    "d, which, status",
    [(92.0, "rigid", "witness"), (93.5, "rigid", "empty"), (81.0, "soft", "witness"), (83.0, "soft", "empty")],
)
def test_one_and_two_workers_agree_on_both_sides_of_the_five_bar_transitions(d, which, status):
    # five-bar: cage lost in [92.617, 92.650] mm, soft deformation from [81.885, 81.918] mm (the earlier and
    # the present sweeps' brackets overlap there, docs/kinds.md)
    rho = FIVE.rho_rigid if which == "rigid" else FIVE.rho_soft
    one = search(FIVE.loop, d, rho, workers=1, time_limit=60)
    two = search(FIVE.loop, d, rho, workers=2, time_limit=60)
    assert one.status == two.status == status
    if status == "empty":
        assert one.boxes == two.boxes  # every box is examined either way
    else:
        assert exact_witness_clearance(FIVE.loop, two.witness, d, rho) == pytest.approx(two.witness_clearance)
    # deterministic: the same workers, the same boxes
    assert search(FIVE.loop, d, rho, workers=2, time_limit=60).boxes == two.boxes
    # the seeded decision (stadium, optimized witnesses) gives the same answer
    assert decide(FIVE, d, rho, time_limit=60).status == status


def test_a_resumed_search_ends_as_a_fresh_one():
    rho = FIVE.rho_rigid
    fresh = search(FIVE.loop, 93.5, rho, workers=1, time_limit=60)
    part = search(FIVE.loop, 93.5, rho, workers=1, max_boxes=30_000, time_limit=60)
    assert part.status == "budget" and part.state is not None and part.state.boxes == part.boxes
    rest = search(FIVE.loop, 93.5, rho, workers=2, resume=part.state, time_limit=60)
    assert fresh.status == rest.status == "empty"
    assert rest.boxes == fresh.boxes  # the same boxes, split differently


def test_optimized_witnesses_are_rechecked_exactly():
    six = loop_setting(load_scenario("six-bar"))
    p, rho = six.loop, six.rho_rigid
    w = search(p, 100.0, rho).witness  # the branch-and-bound's first witness, of small clearance
    assert 0 < exact_witness_clearance(p, w, 100.0, rho) < 0.1
    x, sign = seed_parameters(w)
    np.testing.assert_allclose(closed_vertices(p, x, sign), w, atol=1e-6)
    # moved to 103 mm the 100 mm witness overlaps a disc; optimized it clears (the change is near 103.3 mm)
    assert exact_witness_clearance(p, w, 103.0, rho) is None
    v = optimize_clearance(p, w, 103.0, rho)
    assert exact_witness_clearance(p, v, 103.0, rho) > 0.01
    # an optimized loop is no witness where none exists (105 mm: refuted by the search)
    assert exact_witness_clearance(p, optimize_clearance(p, w, 105.0, rho), 105.0, rho) is None
    res = decide(six, 103.0, rho, seeds=[("from 100 mm", w)], time_limit=5)
    assert res.status == "witness" and res.boxes == 0
    assert exact_witness_clearance(p, res.witness, 103.0, rho) == pytest.approx(res.witness_clearance)
    # a seed one link of which is too long is not taken as it is
    bad = w.copy()
    bad[0] += 1e-3
    assert exact_witness_clearance(p, bad, 100.0, rho) is None
    res = decide(six, 100.0, rho, seeds=[("bad", bad)], time_limit=5)
    assert res.status == "witness" and "the witness loop bad" not in res.reason
    assert exact_witness_clearance(p, res.witness, 100.0, rho) is not None
