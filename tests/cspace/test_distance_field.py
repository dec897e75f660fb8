"""The distance table of cspace.distance_field: exact at its nodes, and classes equal to the exact kernel's.

Lengths mm, angles degrees.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

import cspace.clearance as clearance_module
from cspace.clearance import classify, polygon_rows
from cspace.distance_field import MIN_EDGES, distance_field
from cspace.grid import GridSpec
from tests.helpers.naive import naive_clearance
from tests.helpers.shapes import random_polygon


def _many_edged(seed: int, holes: bool = False):
    """A star outline of 200-400 edges about the origin (and a hole off-centre)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(200, 400))
    phi = np.sort(rng.uniform(0, 2 * math.pi, n))
    rho = 14.0 + 4.0 * np.sin(5 * phi) + rng.uniform(-0.6, 0.6, n)
    geom = shapely.Polygon(np.column_stack([rho * np.cos(phi), rho * np.sin(phi)]))
    if holes:
        geom = geom.difference(Point(3.0, 1.0).buffer(4.0, quad_segs=24))
    return shapely.make_valid(geom) if not geom.is_valid else geom


@pytest.mark.parametrize("seed", range(3))
def test_the_table_is_the_signed_distance_at_its_nodes_saturated_at_the_band(seed):
    geom = _many_edged(seed, holes=seed == 1)
    rows = polygon_rows(geom)
    field = distance_field(rows, 0.7, 3.0)
    nx, ny = field.values.shape
    rng = np.random.default_rng(seed)
    ii, jj = rng.integers(0, nx, 400), rng.integers(0, ny, 400)
    for i, j in zip(ii, jj, strict=True):
        p = Point(field.x0 + i * field.h, field.y0 + j * field.h)
        d = float(geom.boundary.distance(p))
        sd = -d if geom.contains(p) else d
        v = field.values[i, j]
        if abs(sd) < field.band:
            assert v == pytest.approx(sd, abs=1e-9), (i, j)
        else:
            assert abs(v) == field.band and math.copysign(1, v) == math.copysign(1, sd)


def test_the_table_covers_the_box_grown_by_the_band():
    geom = _many_edged(7)
    field = distance_field(polygon_rows(geom), 0.5, 2.0)
    x0, y0, x1, y1 = geom.bounds
    assert field.x0 <= x0 - 2.0 + 1e-9 and field.y0 <= y0 - 2.0 + 1e-9
    assert field.x0 + (field.values.shape[0] - 1) * field.h >= x1 + 2.0 - 1e-9


@pytest.mark.parametrize("seed", range(4))
def test_classes_with_the_table_are_the_exact_kernels(seed, monkeypatch):
    """The table only decides what the exact clearance decides alike: the classes are the same, cell for cell."""
    geom = _many_edged(10 + seed, holes=seed % 2 == 1)
    assert polygon_rows(geom).shape[0] >= MIN_EDGES
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-22, 22, (3, 2))
    radii = rng.uniform(2.0, 6.0, 3)
    grid = GridSpec(-12.0, -12.0, 0.5, 48, 48, 3.0, 24, 72.0)
    with_table = classify(geom, centres, radii, grid)
    monkeypatch.setattr(clearance_module, "MIN_EDGES", 10**9)  # the exact kernel alone
    exact = classify(geom, centres, radii, grid)
    assert np.array_equal(with_table, exact)
    # and both are certified: sampled cell centres agree with the naive shapely clearance
    free, blocked = np.argwhere(exact == 2), np.argwhere(exact == 0)
    for cells, sign in ((free, 1), (blocked, -1)):
        for i, j, k in cells[rng.choice(len(cells), size=min(20, len(cells)), replace=False)] if len(cells) else []:
            q = (grid.xs[i], grid.ys[j], grid.thetas_deg[k])
            assert sign * naive_clearance(geom, centres, radii, *q) >= 0


def test_a_few_edged_part_gets_no_table():
    geom = random_polygon(3)
    assert polygon_rows(geom).shape[0] < MIN_EDGES
    parts = clearance_module.classifier_inputs(
        geom, [(20.0, 0.0)], [3.0], 0.0, grid=GridSpec(-5, -5, 0.5, 20, 20, 5.0, 72, 360.0)
    )
    assert parts[2][5].size == 0  # no table: every finger measured exactly
