"""Signed clearance between an object part and disc fingers, and certified cell classes.

The clearance of a configuration ``q = (x, y, theta)`` is

    ``c(q) = min_i [ sd(q_i', P) - r_i ]``

with ``P`` the part's polygon, ``q_i'`` finger ``i``'s centre taken into the
object's frame, ``sd`` the signed distance to ``P``'s boundary (negative
inside) and ``r_i`` the finger radius: ``c(q) < 0`` exactly when the part
overlaps a finger, i.e. ``q`` lies in a finger's Minkowski C-obstacle. The
rigid part against the rigid discs gives ``C_free`` (Eq. 1); the soft part
against the soft discs gives ``C'_free`` (Eq. 2). Touching (``c = 0``) is free.

Certified classes
-----------------
Over a cell with half-sizes ``hx = hy = cell_mm / 2`` and ``htheta =
cell_deg / 2`` (in radians), every point of the placed part moves at most
``sqrt(hx^2 + hy^2) + R * htheta`` from where it is at the cell's centre
(``R`` the part's largest distance from its reference point; a point at
distance ``rho <= R`` turned by ``delta`` moves ``2 rho sin(delta/2) <= R delta``).
The signed distance from a fixed point to a set whose points all move at most
``m`` changes by at most ``m``, so over the whole cell

    ``|c(q) - c(q_centre)| <= sqrt(hx^2 + hy^2) + R * htheta + e``

where ``e`` is the polygonization error of a curved shape (the polygon and the
true shape differ by at most ``e``) plus a floating-point allowance
(:func:`cell_bound`). Per finger the turn's share can be smaller: seen from the
part, finger ``i`` at distance ``u_i`` from the reference point turns on a
circle of radius ``u_i``, so its clearance changes by at most
``b_i = sqrt(hx^2 + hy^2) + min(R, u_i) * htheta + e``. A cell is FREE when every
finger's centre clearance exceeds its ``b_i``, BLOCKED when one finger's is
below ``-b_i``, and MIXED otherwise (``cspace._kernels._classify_box``).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from cspace import _kernels, _polygon_kernels
from cspace.grid import GridSpec
from cspace.hands import finger_arrays
from cspace.shapes import validate_polygon
from cspace.tolerances import FLOAT_ALLOWANCE_MM

__all__ = [
    "FREE",
    "MIXED",
    "BLOCKED",
    "polygon_edges",
    "classifier_inputs",
    "cell_bound",
    "clearance",
    "clearance_function",
    "clearance_on_grid",
    "classify",
    "polygon_rows",
    "finger_polygon_arrays",
    "polygon_clearance",
    "classify_polygon_fingers",
]

FREE, MIXED, BLOCKED = int(_kernels.FREE), int(_kernels.MIXED), int(_kernels.BLOCKED)

#: Cells per axis of the blocks that the classifier tries to decide whole before visiting cells.
_BLOCK = 4


def polygon_edges(geom) -> np.ndarray:
    """All boundary edges of a valid Polygon or MultiPolygon, shape ``(n_edges, 4)``, mm.

    Each row is ``(x0, y0, x1, y1)``. Exterior rings and holes of every part are
    included; the kernels decide inside-ness by the even-odd rule over them.
    """
    validate_polygon(geom)
    rows = []
    for ring in shapely.get_rings(shapely.get_parts(geom)):
        xy = shapely.get_coordinates(ring)
        rows.append(np.column_stack([xy[:-1], xy[1:]]))
    return np.ascontiguousarray(np.vstack(rows), dtype=np.float64)


def cell_bound(grid: GridSpec, part_radius: float, polygonization_error: float = 0.0) -> float:
    """Most the clearance can change over one cell of ``grid`` (mm); see the module docstring."""
    half_diag = math.hypot(grid.cell_mm, grid.cell_mm) / 2
    return half_diag + part_radius * math.radians(grid.cell_deg) / 2 + polygonization_error + FLOAT_ALLOWANCE_MM


def clearance(geom, centres, radii, configs) -> np.ndarray:
    """Exact clearance (mm) at configurations ``configs``, shape ``(n, 3)``: x mm, y mm, theta degrees."""
    centres, radii = finger_arrays(centres, radii)
    q = np.array(configs, dtype=np.float64).reshape(-1, 3)
    q[:, 2] = np.radians(q[:, 2])
    out = np.empty(q.shape[0])
    _kernels.clearance_points(q, polygon_edges(geom), centres, radii, out)
    return out


def clearance_function(geom, centres, radii):
    """A fast exact clearance (mm) of ``geom`` against fixed fingers, for many small queries.

    The polygon is validated and its edges built once; the returned function takes
    ``configs`` of shape ``(n, 3)`` (x mm, y mm, theta degrees) like :func:`clearance`.
    """
    centres, radii = finger_arrays(centres, radii)
    edges = polygon_edges(geom)

    def measure(configs) -> np.ndarray:
        q = np.array(configs, dtype=np.float64).reshape(-1, 3)
        q[:, 2] = np.radians(q[:, 2])
        out = np.empty(q.shape[0])
        _kernels.clearance_points_serial(q, edges, centres, radii, out)
        return out

    return measure


def _trig(grid: GridSpec):
    th = np.radians(grid.thetas_deg)
    return np.ascontiguousarray(np.cos(th)), np.ascontiguousarray(np.sin(th))


def clearance_on_grid(geom, centres, radii, grid: GridSpec) -> np.ndarray:
    """Exact clearance (mm) at every cell centre of ``grid``, shape ``(nx, ny, ntheta)``, float64."""
    centres, radii = finger_arrays(centres, radii)
    out = np.empty(grid.shape)
    c, s = _trig(grid)
    _kernels.clearance_grid(grid.xs, grid.ys, c, s, polygon_edges(geom), centres, radii, out)
    return out


def classifier_inputs(geom, centres, radii, polygonization_error: float):
    """What the certified classifier needs of a part and its fingers (validated).

    Returns ``(centres, radii, edges, part_radius, extra)``: finger centres and radii (mm), the part's
    edge array, its largest distance from its reference point (mm), and the bound added to each cell's
    (the polygonization error and the floating-point allowance, mm).
    """
    if not (math.isfinite(polygonization_error) and polygonization_error >= 0):
        raise ValueError(f"polygonization_error must be finite and >= 0 mm, got {polygonization_error!r}")
    centres, radii = finger_arrays(centres, radii)
    coords = shapely.get_coordinates(geom)
    part_radius = float(np.max(np.hypot(coords[:, 0], coords[:, 1])))
    return centres, radii, polygon_edges(geom), part_radius, polygonization_error + FLOAT_ALLOWANCE_MM


def classify(geom, centres, radii, grid: GridSpec, *, polygonization_error: float = 0.0) -> np.ndarray:
    """Certified class of every cell: ``FREE``, ``MIXED`` or ``BLOCKED``, shape ``(nx, ny, ntheta)``, int8.

    Parameters
    ----------
    geom : Polygon or MultiPolygon
        The object part in its own frame, mm (reference point at the origin).
    centres : array_like, shape (n, 2)
        Finger centres, mm.
    radii : array_like, shape (n,)
        Finger radii, mm.
    grid : GridSpec
    polygonization_error : float
        Largest distance (mm) between ``geom`` and the curved shape it stands for.
    """
    centres, radii, edges, part_radius, extra = classifier_inputs(geom, centres, radii, polygonization_error)
    out = np.empty(grid.shape, dtype=np.int8)
    _kernels.classify_grid(
        grid.xs,
        grid.ys,
        np.radians(grid.thetas_deg),
        edges,
        part_radius,
        centres,
        radii,
        grid.cell_mm,
        math.radians(grid.cell_deg),
        extra,
        _BLOCK,
        out,
    )
    return out


# ------------------------------------------------------------------------------ polygon fingers
def polygon_rows(geom) -> np.ndarray:
    """The edge rows of a valid Polygon or MultiPolygon as the polygon-finger kernels take them, mm.

    Shape ``(n_edges, 7)``: ``(x0, y0, x1, y1, mx, my, h)``, each edge of :func:`polygon_edges` (all rings,
    holes included) with its midpoint and half length.
    """
    e = polygon_edges(geom)
    mid = 0.5 * (e[:, :2] + e[:, 2:])
    half = 0.5 * np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1])
    return np.ascontiguousarray(np.column_stack([e, mid, half]), dtype=np.float64)


def finger_polygon_arrays(polygons, polygonization_error=0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polygon fingers (world frame, mm) as the kernels take them: ``(rows, offsets, circles)``.

    Parameters
    ----------
    polygons : sequence of Polygon or MultiPolygon
        The fingers in the world frame, mm; holes and several parts are allowed (a fixed wall with a
        window, a pair of pads that move together).
    polygonization_error : float or sequence of float
        For each finger (or one for all), how far (mm) the polygon may be from the finger it stands for:
        the true finger contains the polygon eroded by it and lies inside the polygon dilated by it.

    Returns
    -------
    rows : ndarray, shape (n_rows, 7)
        Every finger's :func:`polygon_rows`, one finger after another.
    offsets : ndarray, shape (n_fingers + 1,), int64
        Finger ``f`` is ``rows[offsets[f]:offsets[f + 1]]``.
    circles : ndarray, shape (n_fingers, 4)
        ``(cx, cy, r, err)``: a circle holding the finger (the centre of its bounding box and its
        farthest vertex from there, mm) and its polygonization error (mm).
    """
    polygons = list(polygons)
    errors = np.broadcast_to(np.asarray(polygonization_error, dtype=np.float64), (len(polygons),))
    if not np.all(np.isfinite(errors) & (errors >= 0)):
        raise ValueError(f"finger polygonization errors must be finite and >= 0 mm, got {errors.tolist()}")
    blocks = [polygon_rows(validate_polygon(g, "finger polygon")) for g in polygons]
    offsets = np.zeros(len(blocks) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([b.shape[0] for b in blocks])
    circles = np.empty((len(blocks), 4))
    for f, b in enumerate(blocks):
        lo, hi = b[:, :2].min(axis=0), b[:, :2].max(axis=0)
        c = 0.5 * (lo + hi)
        circles[f] = (c[0], c[1], float(np.max(np.hypot(b[:, 0] - c[0], b[:, 1] - c[1]))), errors[f])
    rows = np.ascontiguousarray(np.vstack(blocks)) if blocks else np.empty((0, 7))
    return rows, offsets, circles


def _mixed_inputs(geom, polygons, centres, radii, finger_polygonization_error):
    if centres is None and radii is None:
        disc_c, disc_r = np.empty((0, 2)), np.empty(0)
    else:
        disc_c, disc_r = finger_arrays(centres, radii)
    rows, offsets, circles = finger_polygon_arrays(polygons, finger_polygonization_error)
    if disc_c.shape[0] + circles.shape[0] == 0:
        raise ValueError("a hand needs at least one finger (disc or polygon)")
    a_rows = polygon_rows(geom)
    part_radius = float(np.max(np.hypot(a_rows[:, 0], a_rows[:, 1])))
    buf_rows = int(np.max(np.diff(offsets))) if circles.shape[0] else 0
    return a_rows, part_radius, disc_c, disc_r, rows, offsets, circles, buf_rows


def polygon_clearance(geom, polygons, configs, *, centres=None, radii=None) -> np.ndarray:
    """Signed clearance (mm) of ``geom`` placed at ``configs`` against polygon fingers (and disc fingers).

    At each configuration the least over the fingers of: for a disc finger, the clearance of
    :func:`clearance` (distance from its centre to the part's boundary, negative inside, minus its
    radius); for a polygon finger, the value ``v`` of :mod:`cspace._polygon_kernels`: the distance
    between the placed part and the finger when they are disjoint (``v > 0`` only then), ``0`` when they
    touch, and when their interiors overlap a negative number whose magnitude is a lower bound on the
    least translation that separates them (the largest depth of a vertex, or of a point of an edge
    between two crossings, of one polygon inside the other). ``v < 0`` only when they overlap.

    Parameters
    ----------
    geom : Polygon or MultiPolygon
        The object part in its own frame, mm (reference point at the origin).
    polygons : sequence of Polygon or MultiPolygon
        Polygon fingers in the world frame, mm (may be empty when there are disc fingers).
    configs : array_like, shape (n, 3)
        Configurations: x mm, y mm, theta degrees.
    centres : array_like, shape (k, 2), optional
        Disc finger centres, mm.
    radii : array_like, shape (k,), optional
        Disc finger radii, mm.

    Returns
    -------
    ndarray, shape (n,)
        The clearance at each configuration, mm.
    """
    a_rows, part_radius, disc_c, disc_r, rows, offsets, circles, buf_rows = _mixed_inputs(
        geom, polygons, centres, radii, 0.0
    )
    q = np.array(configs, dtype=np.float64).reshape(-1, 3)
    q[:, 2] = np.radians(q[:, 2])
    out = np.empty(q.shape[0])
    _polygon_kernels.clearance_points(q, a_rows, part_radius, disc_c, disc_r, rows, offsets, circles, buf_rows, out)
    return out


def classify_polygon_fingers(
    geom,
    polygons,
    grid: GridSpec,
    *,
    centres=None,
    radii=None,
    polygonization_error: float = 0.0,
    finger_polygonization_error=0.0,
) -> np.ndarray:
    """Certified class of every cell against polygon fingers (and disc fingers): shape ``(nx, ny, ntheta)``, int8.

    ``FREE`` cells are free of every finger at each of their configurations, ``BLOCKED`` cells overlap
    some finger at each of theirs, ``MIXED`` cells are undecided. A polygon finger whose bounding circle
    (centre at distance ``u`` from the cell's centre, radius ``r``) moves, over a cell, by at most
    ``b = sqrt(hx^2 + hy^2) + min(R, u + r) * htheta + e`` relative to the part (``R`` the part's
    radius, ``e`` the polygonization errors and a floating-point allowance): the cell is FREE of it
    when the clearance of :func:`polygon_clearance` at the centre exceeds ``b``, BLOCKED by it when
    that is below ``-b`` (the proof is in :mod:`cspace._polygon_kernels`). A finger farther than
    ``R + r + b`` is not measured at all. Disc fingers are classified as by :func:`classify`.

    Parameters
    ----------
    geom : Polygon or MultiPolygon
        The object part in its own frame, mm (reference point at the origin).
    polygons : sequence of Polygon or MultiPolygon
        Polygon fingers in the world frame, mm (may be empty when there are disc fingers).
    grid : GridSpec
    centres : array_like, shape (k, 2), optional
        Disc finger centres, mm.
    radii : array_like, shape (k,), optional
        Disc finger radii, mm.
    polygonization_error : float
        Largest distance (mm) between ``geom`` and the curved shape it stands for.
    finger_polygonization_error : float or sequence of float
        The same for each polygon finger (or one for all), mm: the true finger contains the polygon
        eroded by it and lies inside the polygon dilated by it.
    """
    if not (math.isfinite(polygonization_error) and polygonization_error >= 0):
        raise ValueError(f"polygonization_error must be finite and >= 0 mm, got {polygonization_error!r}")
    a_rows, part_radius, disc_c, disc_r, rows, offsets, circles, buf_rows = _mixed_inputs(
        geom, polygons, centres, radii, finger_polygonization_error
    )
    out = np.empty(grid.shape, dtype=np.int8)
    _polygon_kernels.classify_grid(
        grid.xs,
        grid.ys,
        np.radians(grid.thetas_deg),
        a_rows,
        part_radius,
        disc_c,
        disc_r,
        rows,
        offsets,
        circles,
        buf_rows,
        grid.cell_mm,
        math.radians(grid.cell_deg),
        polygonization_error + FLOAT_ALLOWANCE_MM,
        _BLOCK,
        out,
    )
    return out
