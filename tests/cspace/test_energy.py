"""Escape energy's kernels (cspace/energy.py): minimax paths against a naive reference, exact cell height bounds."""

import math

import numpy as np
import pytest
from shapely.geometry import box

from cspace.energy import com_height, energy_mj, height_bounds, minimax_path
from cspace.grid import GridSpec
from tests.helpers.naive import naive_minimax


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("full", [True, False])
def test_minimax_matches_naive(seed, full):
    rng = np.random.default_rng(seed)
    shape = (7, 6, 5)
    allowed = rng.random(shape) < 0.7
    costs = (
        rng.integers(0, 5, shape[0]).astype(float),
        rng.integers(0, 5, shape[1]).astype(float),
        rng.integers(0, 3, shape[2]).astype(float),
    )
    start = (3, 3, int(rng.integers(0, 5)))
    allowed[start] = True
    total = costs[0][:, None, None] + costs[1][None, :, None] + costs[2][None, None, :]
    value, chain = minimax_path(allowed, costs, [start], full=full, want_path=True)
    assert value == naive_minimax(allowed, total, start, full)
    if math.isfinite(value):  # the chain attains the value, uses allowed cells, steps to neighbours
        assert tuple(chain[0]) == start and (chain[-1][0] in (0, 6) or chain[-1][1] in (0, 5))
        assert max(total[tuple(c)] for c in chain) == value and all(allowed[tuple(c)] for c in chain)
        steps = np.abs(np.diff(chain, axis=0))
        steps[:, 2] = np.minimum(steps[:, 2], shape[2] - steps[:, 2])
        assert steps.max() <= 1 and (full or steps.sum(axis=1).max() == 1)
    else:
        assert chain is None


def test_minimax_rejects_bad_input():
    with pytest.raises(ValueError, match="seed cells must lie inside"):
        minimax_path(np.ones((3, 3, 1), bool), (np.zeros(3), np.zeros(3), np.zeros(1)), [(3, 0, 0)], full=True)
    with pytest.raises(ValueError, match="costs must have shapes"):
        minimax_path(np.ones((3, 3, 1), bool), (np.zeros(2), np.zeros(3), np.zeros(1)), [(1, 1, 0)], full=True)


@pytest.mark.parametrize("seed, period", [(0, 360.0), (1, 90.0), (2, 120.0), (3, 360.0)])
def test_height_bounds_enclose_samples_and_are_tight(seed, period):
    rng = np.random.default_rng(seed)
    nt = 12
    grid = GridSpec(-3.0, 2.0, 0.7, 4, 3, period / nt, nt, period)
    angle = rng.uniform(0, 2 * math.pi)
    down, com = (math.cos(angle), math.sin(angle)), tuple(rng.uniform(-5, 5, 2))
    lo, hi = height_bounds(grid, down, com)
    order = round(360 / period)
    for _ in range(20):
        i, j, k = rng.integers(0, grid.nx), rng.integers(0, grid.ny), rng.integers(0, nt)
        # Random points inside the cell, and its x-y corners (where the linear term's extremes are) at
        # dense angles of every image of its theta interval.
        inside = np.column_stack(
            [
                grid.x_lo + (i + rng.random(400)) * grid.cell_mm,
                grid.y_lo + (j + rng.random(400)) * grid.cell_mm,
                grid.thetas_deg[k] + (rng.random(400) - 0.5) * grid.cell_deg,
            ]
        )
        ts = (grid.thetas_deg[k] + np.linspace(-0.5, 0.5, 201) * grid.cell_deg)[None, :] + period * np.arange(order)[
            :, None
        ]
        corners = np.array(
            [
                (grid.x_lo + (i + a) * grid.cell_mm, grid.y_lo + (j + b) * grid.cell_mm, t)
                for a in (0, 1)
                for b in (0, 1)
                for t in ts.ravel()
            ]
        )
        h = com_height(np.vstack([inside, corners]), down, com)
        cell_lo, cell_hi = lo[0][i] + lo[1][j] + lo[2][k], hi[0][i] + hi[1][j] + hi[2][k]
        assert cell_lo <= h.min() and h.max() <= cell_hi
        # Tight: the bounds are attained at corners or at the cosine's extremes (sampled densely enough).
        assert h.min() - cell_lo < 1e-3 and cell_hi - h.max() < 1e-3


def test_energy_units():
    assert energy_mj(1000.0, 1000.0) == pytest.approx(9.80665 * 1000)  # 1 kg up 1 m: 9.80665 J
    assert math.isinf(energy_mj(50.0, math.inf))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_leaf_search_on_the_unsplit_grid_is_the_grids_minimax(seed):
    """Before any split, the refinement's lower bound is the grid's minimax (full connectivity, theta periodic)."""
    from cspace.energy import EnergyLimits, refine_height_bounds

    rng = np.random.default_rng(seed)
    grid = GridSpec(-3.0, -3.0, 1.0, 7, 6, 30.0, 12, 360.0)
    classes = rng.choice(np.array([0, 1, 2], dtype=np.int8), size=grid.shape, p=[0.3, 0.3, 0.4])
    q = (0.5, 0.5, 0.0)
    classes[grid.cell_of(*q)] = 2
    down, com = (0.0, -1.0), (float(rng.uniform(-1, 1)), 0.5)
    lo, _ = height_bounds(grid, down, com)
    expected, _ = minimax_path(classes != 0, lo, [grid.cell_of(*q)], full=True)
    from cspace.clearance import classifier_inputs

    part = classifier_inputs(box(-1.0, -0.5, 1.0, 0.5), [(100.0, 100.0)], [1.0], 0.0)
    r = refine_height_bounds(classes, grid, part, down, com, q, EnergyLimits(max_cells=1))
    h_q = float(com_height([q], down, com)[0])
    assert r.lower == pytest.approx(max(expected, h_q)) or (math.isinf(expected) and math.isinf(r.lower))
    assert r.split_cells == 0 and (r.limited_by == "cell budget" or r.reached_tolerance)


@pytest.mark.parametrize("shape", ["disc", "offset-disc", "cross", "rectangle"])
def test_leaf_classes_are_certified(shape):
    """The leaf classifier (both enclosures): FREE boxes are free and BLOCKED ones blocked at sampled points."""
    from shapely import affinity

    from cspace._energy_kernels import _classify_leaf
    from cspace._kernels import _signed_distance
    from cspace.clearance import BLOCKED, FREE, classifier_inputs, clearance
    from cspace.shapes import cross, disc, rectangle

    geom = {
        "disc": lambda: disc(10.0)[0],
        "offset-disc": lambda: affinity.translate(disc(12.0, segments=64)[0], 3.0, -2.0),
        "cross": lambda: cross(60, 60, 12, 12),
        "rectangle": lambda: rectangle(30, 20),
    }[shape]()
    rng = np.random.default_rng(7)
    fingers, radii = np.array([[-22.0, 0.0], [22.0, 0.0], [0.0, 26.0]]), np.array([7.0, 5.0, 6.0])
    centres, radii, polys, edges, part_radius, extra = classifier_inputs(geom, fingers, radii, 0.0)
    inner = -float(_signed_distance(0.0, 0.0, edges))
    seen = {FREE: 0, BLOCKED: 0}
    for _ in range(400):
        x, y, th = rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(-math.pi, math.pi)
        hx, ht = 10 ** rng.uniform(-2, 0.3), 10 ** rng.uniform(-3, -0.5)  # half side (mm), half angle (rad)
        c = _classify_leaf(x, y, th, edges, part_radius, centres, radii, polys, math.sqrt(2) * hx, ht, extra, inner)
        if c not in seen:
            continue
        seen[c] += 1
        u = rng.uniform(-1, 1, (300, 3))
        u[:8, :2] = [[a, b] for a in (-1, 1) for b in (-1, 1)] * 2
        configs = np.column_stack([x + hx * u[:, 0], y + hx * u[:, 1], np.degrees(th + ht * u[:, 2])])
        v = clearance(geom, fingers, radii, configs)
        assert (v > 0).all() if c == FREE else (v < 0).all(), (shape, c, v.min(), v.max())
    assert seen[FREE] and seen[BLOCKED]
