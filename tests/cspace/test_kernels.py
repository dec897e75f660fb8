"""The numba clearance kernels, certified cell classes, periodic labelling, symmetry and grid window.

Everything is checked against the slow shapely / breadth-first references of
``tests/helpers/naive.py`` or against closed forms (a disc's clearance). Lengths mm,
angles degrees.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import shapely.affinity
from scipy import ndimage
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box

from cspace import shapes
from cspace.clearance import (
    BLOCKED,
    FREE,
    MIXED,
    cell_bound,
    classify,
    clearance,
    clearance_on_grid,
    polygon_edges,
)
from cspace.grid import BYTES_PER_CELL, GridSpec, GridTooLargeError, make_grid
from cspace.hands import three_finger_hand, two_finger_hand
from cspace.shapes import GeometryError, ObjectModel
from cspace.symmetry import rotational_symmetry
from cspace.topology import label_periodic
from tests.helpers.naive import naive_clearance, naive_clearance_grid, naive_components
from tests.helpers.shapes import disc_model, four_bar_polygon, paper_cross, paper_soft_cross

CROSS = paper_cross()
SOFT_CROSS = paper_soft_cross()

GEOMETRIES = {
    "cross": CROSS,
    # A polygon with a hole whose reference point lies in the hole.
    "four_bar_loop": four_bar_polygon(30.0),
    # A polygon with an off-centre hole.
    "annulus": Point(0, 0).buffer(30.0, quad_segs=8).difference(Point(6, -3).buffer(14.0, quad_segs=8)),
    "two_boxes": MultiPolygon([box(-40, -10, -12, 12), box(8, -20, 30, 5)]),
    # Non-convex, with the reference point off its centroid.
    "wkt_notch": shapes.from_wkt("POLYGON ((-25 -20, 30 -20, 30 25, 5 0, -10 28, -25 25, -25 -20))"),
}

FINGER_SETS = {
    "one": (np.array([[9.0, 4.0]]), np.array([7.0])),
    "two": (np.array([[-32.5, 0.0], [32.5, 0.0]]), np.array([7.0, 7.0])),
    "three": (three_finger_hand(5.0).centres(28.0), np.array([5.0, 7.0, 9.0])),
}

SMALL_GRID = GridSpec(
    x_lo=-52.0, y_lo=-47.0, cell_mm=10.3, nx=10, ny=9, cell_deg=360.0 / 11, ntheta=11, period_deg=360.0
)


def _geometry_params():
    for name, geom in GEOMETRIES.items():
        yield pytest.param(geom, id=name)


# ---------------------------------------------------------------------------------------------------
# The kernel against shapely
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fingers", list(FINGER_SETS), ids=list(FINGER_SETS))
@pytest.mark.parametrize("geom", list(_geometry_params()))
def test_kernel_clearance_matches_shapely(geom, fingers):
    centres, radii = FINGER_SETS[fingers]
    grid = SMALL_GRID
    got = clearance_on_grid(geom, centres, radii, grid)
    want = naive_clearance_grid(geom, centres, radii, grid)
    assert got.shape == grid.shape and got.dtype == np.float64
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    # Both signs occur, so inside-ness is exercised.
    assert np.any(want < 0) and np.any(want > 0)

    rng = np.random.default_rng(7)
    configs = np.column_stack([rng.uniform(-50, 50, 40), rng.uniform(-45, 45, 40), rng.uniform(-400, 400, 40)])
    got_pts = clearance(geom, centres, radii, configs)
    want_pts = [naive_clearance(geom, centres, radii, *q) for q in configs]
    np.testing.assert_allclose(got_pts, want_pts, rtol=0, atol=1e-9)


def test_clearance_does_not_modify_its_input_and_touching_is_zero():
    configs = np.array([[0.0, 0.0, 30.0], [10.0, -5.0, 0.0]])
    before = configs.copy()
    clearance(CROSS, [[0.0, 0.0]], [1.0], configs)
    np.testing.assert_array_equal(configs, before)
    # A finger of radius 3 whose centre is 3 mm right of the bar's tip just touches it.
    value = clearance(CROSS, [[79.2 / 2 + 3.0, 0.0]], [3.0], [(0.0, 0.0, 0.0)])[0]
    assert abs(value) < 1e-12


# ---------------------------------------------------------------------------------------------------
# Certified cell classes: sampled configurations inside cells
# ---------------------------------------------------------------------------------------------------


def _grid_around(centres, half_width, cell_mm, ntheta, period_deg=360.0):
    lo = np.asarray(centres).mean(axis=0) - half_width
    n = int(math.ceil(2 * half_width / cell_mm))
    return GridSpec(float(lo[0]), float(lo[1]), float(cell_mm), n, n, period_deg / ntheta, ntheta, period_deg)


def _samples(grid, cells, rng, per_cell=16):
    """Uniform samples inside each cell plus its 8 corners; rows ``(cell index, x, y, theta)``."""
    unit = np.vstack(
        [
            rng.uniform(-0.5, 0.5, (per_cell, 3)),
            np.array([(a, b, c) for a in (-0.5, 0.5) for b in (-0.5, 0.5) for c in (-0.5, 0.5)]),
        ]
    )
    rows = []
    for n, (i, j, k) in enumerate(cells):
        x, y, th = grid.cell_centre(i, j, k)
        q = np.array([x, y, th]) + unit * np.array([grid.cell_mm, grid.cell_mm, grid.cell_deg])
        rows.append(np.column_stack([np.full(len(q), n), q]))
    out = np.vstack(rows)
    return out[:, 0].astype(int), out[:, 1:]


def _pick_cells(cls, rng, per_class=70, centre_values=None, nearest=25):
    """Random cells of each class and, given the centre clearances, the FREE and BLOCKED cells nearest 0.

    The cells nearest the threshold are where a wrong bound or a wrongly decided block shows first.
    """
    cells = []
    for c in (FREE, MIXED, BLOCKED):
        idx = np.argwhere(cls == c)
        assert len(idx) > 0, f"class {c} does not occur: the case does not test it"
        cells.extend(idx[rng.choice(len(idx), size=min(per_class, len(idx)), replace=False)])
        if centre_values is not None and c != MIXED:
            order = np.argsort(np.abs(centre_values[tuple(idx.T)]))
            cells.extend(idx[order[:nearest]])
    return np.array(cells)


def _disc_clearance(offset, radius, centres, radii, configs):
    """True clearance of a disc of ``radius`` centred at ``offset`` in the object frame (closed form)."""
    th = np.radians(configs[:, 2])
    cx = configs[:, 0] + np.cos(th) * offset[0] - np.sin(th) * offset[1]
    cy = configs[:, 1] + np.sin(th) * offset[0] + np.cos(th) * offset[1]
    d = np.hypot(cx[:, None] - centres[None, :, 0], cy[:, None] - centres[None, :, 1])
    return np.min(d - radius - radii[None, :], axis=1)


def _polygon_case(geom, centres, radii, grid):
    def truth(configs):
        return clearance(geom, centres, radii, configs)

    return geom, centres, np.asarray(radii, dtype=float), grid, 0.0, truth, 0.0


def _disc_case():
    offset, radius = (9.0, -6.0), 22.0
    poly, err = shapes.disc(radius, segments=12)
    poly = shapely.affinity.translate(poly, *offset)
    centres = three_finger_hand(6.0).centres(30.0)
    radii = np.array([6.0, 4.0, 8.0])

    def truth(configs):
        return _disc_clearance(offset, radius, centres, radii, configs)

    return poly, centres, radii, _grid_around(centres, 75.0, 5.0, 24), err, truth, 0.0


def _ellipse_case():
    poly, err = shapes.ellipse(34.0, 14.0, segments=40)
    poly = shapely.affinity.translate(poly, 4.0, 3.0)
    fine, fine_err = shapes.ellipse(34.0, 14.0, segments=4096)
    fine = shapely.affinity.translate(fine, 4.0, 3.0)
    centres = two_finger_hand(7.0).centres(50.0)
    radii = np.array([7.0, 7.0])

    def truth(configs):
        return clearance(fine, centres, radii, configs)

    return poly, centres, radii, _grid_around(centres, 70.0, 4.0, 30), err, truth, fine_err


CLASS_CASES = {
    "cross_two_fingers": lambda: _polygon_case(
        CROSS, two_finger_hand(7.0).centres(65.0), [7.0, 7.0], _grid_around([(0, 0)], 64.0, 4.0, 24, 90.0)
    ),
    "soft_cross_two_fingers": lambda: _polygon_case(
        SOFT_CROSS, two_finger_hand(7.0).centres(65.0), [9.0, 9.0], _grid_around([(0, 0)], 75.0, 5.0, 18, 180.0)
    ),
    "four_bar_inside": lambda: _polygon_case(
        four_bar_polygon(30.0), two_finger_hand(7.0).centres(90.0), [7.0, 10.5], _grid_around([(0, 0)], 95.0, 3.0, 60)
    ),
    "triangle_three_fingers": lambda: _polygon_case(
        shapely.affinity.translate(shapes.triangle(60.0), 3, -2),
        three_finger_hand(5.0).centres(26.0),
        [5.0, 5.0, 5.0],
        _grid_around([(0, 0)], 65.0, 5.0, 20),
    ),
    "disc_closed_form": _disc_case,
    "ellipse_fine_polygon": _ellipse_case,
}


@pytest.mark.parametrize("case", list(CLASS_CASES))
def test_certified_classes_hold_throughout_each_cell(case):
    geom, centres, radii, grid, err, truth, truth_err = CLASS_CASES[case]()
    rng = np.random.default_rng(sorted(CLASS_CASES).index(case) + 100)
    cls = classify(geom, centres, radii, grid, polygonization_error=err)
    assert cls.shape == grid.shape and cls.dtype == np.int8
    assert np.mean(cls == MIXED) > 0.05, "grid too fine: too few MIXED cells to be a test"

    part_radius = float(np.max(np.hypot(*shapely.get_coordinates(geom).T)))
    bound = cell_bound(grid, part_radius, err)
    centre_values = clearance_on_grid(geom, centres, radii, grid)
    # Whatever the uniform bound (R times the half angle) decides, the classifier decides alike; its
    # per-finger bound (min(R, finger distance) times the half angle) may also decide some cells the
    # uniform one leaves MIXED, which the samples below check against the truth.
    expect = np.where(centre_values > bound, FREE, np.where(centre_values < -bound, BLOCKED, MIXED))
    decided = expect != MIXED
    np.testing.assert_array_equal(cls[decided], expect[decided])
    assert np.all((cls[~decided] == MIXED) | ((cls[~decided] == FREE) == (centre_values[~decided] > 0)))

    cells = _pick_cells(cls, rng, centre_values=centre_values)
    owner, configs = _samples(grid, cells, rng)
    values = truth(configs)
    cell_cls = cls[tuple(cells[owner].T)]
    centre = centre_values[tuple(cells[owner].T)]

    free, blocked = cell_cls == FREE, cell_cls == BLOCKED
    assert np.all(values[free] >= -truth_err), "a sample in a FREE cell overlaps a finger"
    assert np.all(values[blocked] < truth_err), "a sample in a BLOCKED cell is free"
    change = np.abs(values - centre)
    assert np.all(change <= bound + truth_err), f"clearance changed by {change.max()} > bound {bound}"
    # The bound is not vacuously loose on these coarse cells.
    assert change.max() > 0.25 * bound


def test_certified_classes_against_shapely_on_a_subset():
    """The same three properties with the clearance from shapely, not from the kernel under test."""
    centres, radii = two_finger_hand(7.0).centres(65.0), np.array([7.0, 7.0])
    grid = _grid_around([(0, 0)], 64.0, 8.0, 12, 90.0)
    cls = classify(CROSS, centres, radii, grid)
    rng = np.random.default_rng(11)
    cells = _pick_cells(cls, rng, per_class=8)
    owner, configs = _samples(grid, cells, rng, per_cell=4)
    values = np.array([naive_clearance(CROSS, centres, radii, *q) for q in configs])
    bound = cell_bound(grid, float(np.hypot(79.2 / 2, 15.8 / 2)))
    centre = np.array([naive_clearance(CROSS, centres, radii, *grid.cell_centre(*c)) for c in cells])[owner]
    cell_cls = cls[tuple(cells[owner].T)]
    assert np.all(values[cell_cls == FREE] >= 0)
    assert np.all(values[cell_cls == BLOCKED] < 0)
    assert np.all(np.abs(values - centre) <= bound)


# ---------------------------------------------------------------------------------------------------
# polygon_edges
# ---------------------------------------------------------------------------------------------------


def test_polygon_edges_counts_holes():
    square_with_hole = box(0, 0, 10, 10).difference(box(3, 3, 6, 6))
    edges = polygon_edges(square_with_hole)
    assert edges.shape == (8, 4) and edges.dtype == np.float64 and edges.flags.c_contiguous
    loop = four_bar_polygon(30.0)
    n = len(loop.exterior.coords) - 1 + sum(len(r.coords) - 1 for r in loop.interiors)
    assert polygon_edges(loop).shape == (n, 4)
    # Every edge starts where the previous one of its ring ends.
    ring = edges[:4]
    np.testing.assert_array_equal(ring[1:, :2], ring[:-1, 2:])


def test_polygon_edges_of_a_multipolygon():
    edges = polygon_edges(MultiPolygon([box(0, 0, 1, 1), box(2, 0, 3, 1)]))
    assert edges.shape == (8, 4)


@pytest.mark.parametrize(
    "bad",
    [
        Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]),  # bow tie: self-intersecting
        Polygon(),  # empty
        LineString([(0, 0), (1, 1)]),  # not a polygon
        Polygon([(0, 0), (1, 0), (2, 0)]),  # zero area
    ],
)
def test_polygon_edges_rejects_invalid_geometry(bad):
    with pytest.raises(GeometryError):
        polygon_edges(bad)


# ---------------------------------------------------------------------------------------------------
# Periodic labelling
# ---------------------------------------------------------------------------------------------------


def _assert_same_partition(labels_a, labels_b, mask):
    assert np.array_equal(labels_a > 0, mask) and np.array_equal(labels_b > 0, mask)
    pairs = np.unique(np.column_stack([labels_a[mask], labels_b[mask]]), axis=0)
    assert len(pairs) == len(np.unique(labels_a[mask])) == len(np.unique(labels_b[mask]))


def _border_of(labels, count):
    border = np.zeros(count + 1, dtype=bool)
    for face in (labels[0], labels[-1], labels[:, 0], labels[:, -1]):
        border[np.unique(face)] = True
    border[0] = False
    return border


@pytest.mark.parametrize(
    "shape,density",
    [((7, 6, 5), 0.5), ((7, 6, 5), 0.3), ((5, 5, 2), 0.4), ((4, 6, 1), 0.5), ((9, 8, 12), 0.25), ((3, 3, 3), 0.6)],
)
@pytest.mark.parametrize("full", [True, False], ids=["full", "face"])
def test_label_periodic_matches_breadth_first_search(shape, density, full):
    rng = np.random.default_rng([*shape, int(density * 100)])
    for _ in range(8):
        mask = rng.random(shape) < density
        comps = label_periodic(mask, full=full)
        labels, count = naive_components(mask, full)
        assert comps.labels.dtype == np.int32 and comps.labels.shape == shape
        assert comps.count == count
        _assert_same_partition(comps.labels, labels, mask)
        assert set(np.unique(comps.labels[mask])) == set(range(1, count + 1))
        # Sizes and border flags per component, compared through the partition's label map.
        assert comps.sizes[0] == np.count_nonzero(~mask)
        border = _border_of(labels, count)
        for n in range(1, count + 1):
            cells = comps.labels == n
            m = int(labels[cells][0])
            assert comps.sizes[n] == np.count_nonzero(labels == m)
            assert comps.touches_border[n] == border[m]
        assert not comps.touches_border[0]
        assert comps.n_enclosed == int(np.count_nonzero(~border[1:]))


def test_label_periodic_merges_across_the_theta_seam():
    mask = np.zeros((6, 6, 8), dtype=bool)
    mask[2, 2, 0:2] = True  # blob A at the start of theta
    mask[2, 2, 6:8] = True  # blob B at the end: face-adjacent to A across the seam
    for full in (True, False):
        comps = label_periodic(mask, full=full)
        assert comps.count == 1
        assert comps.sizes.tolist() == [mask.size - 4, 4]
        assert comps.touches_border.tolist() == [False, False]
        assert comps.n_enclosed == 1


def test_label_periodic_diagonal_seam_neighbours_merge_only_with_full_connectivity():
    mask = np.zeros((6, 6, 8), dtype=bool)
    mask[2, 2, 0] = True
    mask[3, 3, 7] = True  # diagonal neighbour of (2, 2, 0) across the seam
    mask[0, 4, 3:5] = True  # a third blob on the x border, far from both
    full = label_periodic(mask, full=True)
    face = label_periodic(mask, full=False)
    assert full.count == 2 and full.labels[2, 2, 0] == full.labels[3, 3, 7]
    assert face.count == 3 and face.labels[2, 2, 0] != face.labels[3, 3, 7]
    assert sorted(full.sizes[1:].tolist()) == [2, 2]
    assert sorted(face.sizes[1:].tolist()) == [1, 1, 2]
    for comps in (full, face):
        assert comps.touches_border[comps.labels[0, 4, 3]]
        assert not comps.touches_border[comps.labels[2, 2, 0]]
        assert not comps.touches_border[comps.labels[3, 3, 7]]
    # The reference agrees; without the seam (theta not periodic) the two would be apart.
    assert naive_components(mask, full=True)[1] == 2 and naive_components(mask, full=False)[1] == 3
    assert ndimage.label(mask, structure=np.ones((3, 3, 3)))[1] == 3


@pytest.mark.parametrize("full", [True, False], ids=["full", "face"])
def test_label_periodic_without_seam_numbers_components_as_scipy_does(full):
    """Theta not periodic: the very labels of scipy.ndimage.label, and the first and last slices are border."""
    rng = np.random.default_rng(7)
    structure = np.ones((3, 3, 3)) if full else ndimage.generate_binary_structure(3, 1)
    for shape in ((9, 7, 11), (5, 8, 3), (6, 6, 1)):
        mask = rng.random(shape) < 0.4
        comps = label_periodic(mask, full=full, periodic=False)
        ref, count = ndimage.label(mask, structure=structure)
        assert comps.count == count
        np.testing.assert_array_equal(comps.labels, ref)
        border = np.zeros(count + 1, dtype=bool)
        for face in (ref[0], ref[-1], ref[:, 0], ref[:, -1], ref[:, :, 0], ref[:, :, -1]):
            border[np.unique(face)] = True
        border[0] = False
        np.testing.assert_array_equal(comps.touches_border, border)
        np.testing.assert_array_equal(comps.sizes, np.bincount(ref.ravel(), minlength=count + 1))


def test_label_classes_counts_and_lists_cells_of_chosen_components_without_a_mask():
    from cspace.clearance import BLOCKED, FREE, MIXED
    from cspace.topology import label_classes

    rng = np.random.default_rng(3)
    cls = rng.choice(np.array([FREE, MIXED, BLOCKED], dtype=np.int8), size=(8, 9, 10), p=[0.3, 0.2, 0.5])
    possible = np.zeros(256, dtype=np.uint8)
    possible[[FREE, MIXED]] = 1
    free = np.zeros(256, dtype=np.uint8)
    free[FREE] = 1
    comps = label_classes(cls, possible, full=True)
    ref = label_periodic(cls != BLOCKED, full=True)
    np.testing.assert_array_equal(comps.labels, ref.labels)
    totals = []
    # The enclosed components (here none holds a FREE cell), and those touching the border (which do).
    for keep in (~comps.touches_border, comps.touches_border.copy()):
        keep[0] = False
        counts = comps.count_where(keep, cls, free)
        for n in range(1, comps.count + 1):
            expected = np.count_nonzero((comps.labels == n) & (cls == FREE)) if keep[n] else 0
            assert counts[n] == expected
        rows, total = comps.cells_where(keep, cls, free, limit=5)
        assert total == counts.sum() and rows.shape == (min(5, total), 3)
        for i, j, k in rows:
            assert cls[i, j, k] == FREE and keep[comps.labels[i, j, k]]
        totals.append(total)
    assert totals[1] > 0, totals  # cells were counted and listed
    with pytest.raises(ValueError, match="grid's shape"):
        comps.count_where(keep, cls[:, :, :5], free)


# ---------------------------------------------------------------------------------------------------
# Rotational symmetry
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "geoms,order",
    [
        ((CROSS,), 4),
        ((shapes.rectangle(30.0, 20.0),), 2),
        ((shapes.triangle(40.0),), 3),
        ((shapes.l_shape(40.0, 60.0, 10.0),), 1),
        ((CROSS, SOFT_CROSS), 2),
        ((shapes.disc(30.0, segments=64)[0],), 64),
        ((shapely.affinity.translate(shapes.rectangle(30.0, 20.0), 5.0, 0.0),), 1),  # off its centre
        ((four_bar_polygon(30.0),), 2),
    ],
    ids=["cross", "rectangle", "triangle", "L", "rigid+soft cross", "disc64", "off-centre", "four-bar"],
)
def test_rotational_symmetry(geoms, order):
    assert rotational_symmetry(*geoms) == order


def test_rotational_symmetry_of_a_multipolygon():
    two = MultiPolygon([box(-30, -5, -10, 5), box(10, -5, 30, 5)])
    assert rotational_symmetry(two) == 2


# ---------------------------------------------------------------------------------------------------
# The grid window
# ---------------------------------------------------------------------------------------------------


def _border_classes(cls):
    return np.concatenate([cls[0].ravel(), cls[-1].ravel(), cls[:, 0].ravel(), cls[:, -1].ravel()])


GRID_SETUPS = {
    "paper_cross": (
        lambda: ObjectModel(CROSS, SOFT_CROSS, name="cross"),
        two_finger_hand(7.0),
        65.0,
        (0.0, 0.0),
        2.0,
        6.0,
    ),
    "four_bar": (
        lambda: ObjectModel(four_bar_polygon(30.0), four_bar_polygon(30.0), name="loop"),
        two_finger_hand(7.0, 10.5),
        90.0,
        (0.0, 0.0),
        3.0,
        10.0,
    ),
    "disc_three_fingers_off_pose": (
        lambda: disc_model(25.0, 64, soft_offset=4.0),
        three_finger_hand(5.0, 8.0),
        40.0,
        (30.0, 12.0),
        2.5,
        12.0,
    ),
}


@pytest.mark.parametrize("setup", list(GRID_SETUPS))
def test_make_grid_border_cells_are_free(setup):
    make_obj, hand, d, pose, cell_mm, cell_deg = GRID_SETUPS[setup]
    obj = make_obj()
    centres = hand.centres(d)
    period = 360.0 / rotational_symmetry(obj.rigid, obj.soft)
    grid = make_grid(
        centres, hand.soft_radii, obj.soft_radius, pose, cell_mm=cell_mm, cell_deg=cell_deg, period_deg=period
    )
    assert grid.cell_of(pose[0], pose[1], 0.0)  # the pose lies in the window
    for geom, radii in ((obj.rigid, hand.rigid_radii), (obj.soft, hand.soft_radii)):
        cls = classify(geom, centres, radii, grid, polygonization_error=obj.polygonization_error)
        assert np.all(_border_classes(cls) == FREE)
        assert np.any(cls != FREE)  # the fingers are inside the window


def test_make_grid_border_cells_are_free_for_a_coarse_polygon():
    poly, err = shapes.disc(50.0, segments=8)  # err = 3.8 mm
    centres, radii = two_finger_hand(7.0).centres(65.0), np.array([7.0, 7.0])
    grid = make_grid(centres, radii, 50.0, (0.0, 0.0), cell_mm=1.0, cell_deg=10.0, extra_bound=err)
    cls = classify(poly, centres, radii, grid, polygonization_error=err)
    assert np.all(_border_classes(cls) == FREE)


def test_make_grid_refuses_a_grid_over_the_budget():
    centres, radii = two_finger_hand(7.0).centres(65.0), np.array([7.0, 7.0])
    kwargs = dict(cell_mm=2.0, cell_deg=10.0)
    grid = make_grid(centres, radii, 60.0, (0.0, 0.0), **kwargs)
    with pytest.raises(GridTooLargeError) as info:
        make_grid(centres, radii, 60.0, (0.0, 0.0), memory_budget_gb=1e-6, **kwargs)
    msg = str(info.value)
    assert isinstance(info.value, MemoryError) and isinstance(info.value, ValueError)
    assert f"({grid.nx}, {grid.ny}, {grid.ntheta})" in msg
    assert f"{grid.n_cells:,} cells" in msg
    assert f"{grid.n_cells * BYTES_PER_CELL:,} bytes" in msg
    assert "GB" in msg and "1e-06 GB" in msg


def test_make_grid_error_states_a_size_over_the_budget_for_a_small_grid():
    centres, radii = two_finger_hand(7.0).centres(65.0), np.array([7.0, 7.0])
    with pytest.raises(GridTooLargeError) as info:
        make_grid(centres, radii, 60.0, (0.0, 0.0), cell_mm=20.0, cell_deg=90.0, memory_budget_gb=1e-6)
    stated = float(re.search(r"\(([0-9.eE+-]+) GB\)", str(info.value)).group(1))
    assert stated > 1e-6


def test_make_grid_never_coarsens_the_angle_resolution():
    centres, radii = two_finger_hand(7.0).centres(65.0), np.array([7.0, 7.0])
    grid = make_grid(centres, radii, 60.0, (0.0, 0.0), cell_mm=2.0, cell_deg=0.7)
    assert grid.cell_deg <= 0.7


def test_a_thin_feature_of_no_area_breaks_the_symmetry():
    """Regression: symmetry was once judged by area, so a needle of no area passed for 4-fold."""
    needle = shapes.from_wkt("POLYGON((-20 -20,20 -20,20 -5e-9,60 -5e-9,60 5e-9,20 5e-9,20 20,-20 20,-20 -20))")
    assert rotational_symmetry(needle) == 1
    assert rotational_symmetry(box(-20, -20, 20, 20)) == 4


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (1.234, -0.77, 33.3), (-5.01, 2.6, -91.25), (0.3, 0.1, 359.9)])
def test_a_cell_centre_lies_on_q_obj(pose):
    # A slot or passage centred on q_obj is sampled on its centre line (the C-ring's rod missed it by 0.165 mm).
    centres, radii = np.array([[-20.0, 0.0], [20.0, 0.0]]), np.array([7.0, 7.0])
    grid = make_grid(centres, radii, 30.0, pose[:2], cell_mm=0.5, cell_deg=1.0, pose_theta_deg=pose[2])
    centre = grid.cell_centre(*grid.cell_of(*pose))
    assert np.allclose(centre[:2], pose[:2], atol=1e-9)
    assert abs((centre[2] - pose[2] + 180.0) % 360.0 - 180.0) < 1e-9
    assert 0.0 <= grid.theta_lo_deg < grid.cell_deg


def test_a_hexagon_written_with_four_decimals_keeps_its_six_folds():
    # A nut's outline as a user types it: the corners of a 10 mm hexagon rounded to 0.1 um.
    corners = [
        (round(10 * math.cos(math.radians(60 * k)), 4), round(10 * math.sin(math.radians(60 * k)), 4)) for k in range(6)
    ]
    assert rotational_symmetry(Polygon(corners)) == 6
    # A real asymmetry of a micrometre is not smoothed over.
    corners[0] = (corners[0][0] + 0.002, corners[0][1])
    assert rotational_symmetry(Polygon(corners)) == 1
