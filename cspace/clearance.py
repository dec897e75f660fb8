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

from cspace import _kernels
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
