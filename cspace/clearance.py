"""Signed clearance between an object part and a hand's fingers (discs and polygons), and certified cell classes.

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

Polygon fingers
---------------
A finger may instead be a polygon (a jaw, a pad, a wall), optionally grown by a
pad radius (a soft layer of that thickness): :class:`PolygonFingers` holds the
polygon fingers of a hand at one setting, and every function here takes them as
``polygons=`` beside the disc fingers. Their clearance is the signed distance
between the placed part and the finger (a proven penetration depth where they
overlap), with the same cell bound, the turn's share measured to the far side of
the finger's bounding circle; the proof is in :mod:`cspace._polygon_kernels`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from cspace import _kernels
from cspace.distance_field import MIN_EDGES, distance_field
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
    "PolygonFingers",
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


def polygon_rows(geom) -> np.ndarray:
    """The edge rows of a valid Polygon or MultiPolygon as the kernels take them, mm.

    Shape ``(n_edges, 7)``: ``(x0, y0, x1, y1, mx, my, h)``, each edge of :func:`polygon_edges` (all rings,
    holes included) with its midpoint and half length.
    """
    e = polygon_edges(geom)
    mid = 0.5 * (e[:, :2] + e[:, 2:])
    half = 0.5 * np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1])
    return np.ascontiguousarray(np.column_stack([e, mid, half]), dtype=np.float64)


def _inscribed_circle(geom) -> tuple[float, float, float]:
    """A circle inside ``geom`` (mm): the largest part's maximum inscribed circle, its radius rounded down."""
    part = max(shapely.get_parts(geom), key=lambda g: g.area)
    line = shapely.maximum_inscribed_circle(part, 1e-3 * max(1.0, math.sqrt(part.area)))
    (cx, cy), edge = shapely.get_coordinates(line)
    centre = shapely.Point(cx, cy)
    radius = float(part.exterior.distance(centre)) if part.contains(centre) else 0.0
    for hole in part.interiors:
        radius = min(radius, float(hole.distance(centre)))
    return float(cx), float(cy), max(0.0, radius * (1.0 - 1e-9) - 1e-9)


def _per_finger(name: str, value, n: int) -> np.ndarray:
    out = np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()
    if not np.all(np.isfinite(out) & (out >= 0)):
        raise ValueError(f"finger {name} must be finite and >= 0 mm, got {out.tolist()}")
    return out


@dataclass(frozen=True, eq=False)
class PolygonFingers:
    """The polygon fingers of a hand at one setting, world frame, as the kernels take them (mm).

    Build with :meth:`of`. Finger ``f`` is ``rows[offsets[f]:offsets[f + 1]]`` (its edge rows, see
    :func:`polygon_rows`) grown by ``circles[f, 4]`` (its pad, mm), inside the bounding circle
    ``circles[f, :3] = (cx, cy, r)`` of its polygon (mm), with the polygonization error ``circles[f, 3]``
    (mm: the true finger contains the polygon eroded by it and lies inside the polygon dilated by it)
    and holding the circle ``circles[f, 5:8] = (ix, iy, ri)`` (mm, its radius measured exactly).
    """

    rows: np.ndarray
    offsets: np.ndarray
    circles: np.ndarray

    @classmethod
    def of(cls, polygons, pads=0.0, errors=0.0) -> PolygonFingers:
        """Polygon fingers from shapely polygons in the world frame (mm).

        Parameters
        ----------
        polygons : sequence of Polygon or MultiPolygon
            The fingers, world frame, mm; holes and several parts are allowed (a wall with a window,
            two pads that move together).
        pads : float or sequence of float
            For each finger (or one for all), how far it reaches beyond its polygon, mm (>= 0): the
            finger is the polygon grown by a disc of that radius (a soft layer, a rounded jaw).
        errors : float or sequence of float
            For each finger (or one for all), its polygonization error, mm (>= 0).
        """
        polygons = list(polygons)
        n = len(polygons)
        pads = _per_finger("pad", pads, n)
        errors = _per_finger("polygonization error", errors, n)
        blocks = [polygon_rows(validate_polygon(g, "finger polygon")) for g in polygons]
        offsets = np.zeros(n + 1, dtype=np.int64)
        offsets[1:] = np.cumsum([b.shape[0] for b in blocks])
        circles = np.empty((n, 8))
        for f, b in enumerate(blocks):
            lo, hi = b[:, :2].min(axis=0), b[:, :2].max(axis=0)
            c = 0.5 * (lo + hi)
            r = float(np.max(np.hypot(b[:, 0] - c[0], b[:, 1] - c[1])))
            ix, iy, ri = _inscribed_circle(polygons[f])
            circles[f] = (c[0], c[1], r, errors[f], pads[f], ix, iy, ri)
        rows = np.ascontiguousarray(np.vstack(blocks)) if blocks else np.empty((0, 7))
        return cls(rows, offsets, np.ascontiguousarray(circles.reshape(n, 8)))

    @classmethod
    def none(cls) -> PolygonFingers:
        """No polygon finger."""
        return cls.of([])

    def __len__(self) -> int:
        return int(self.circles.shape[0])

    def kernel_tuple(self, object_rows: int, field=None) -> tuple:
        """``(rows, offsets, circles, buf, tbuf, field values, field meta)`` for the kernels.

        The buffers are sized for ``object_rows`` object edges; ``field`` is the part's
        :class:`cspace.distance_field.DistanceField` for its disc fingers (None: measured exactly).
        """
        from cspace.distance_field import DistanceField

        most = int(np.max(np.diff(self.offsets))) if len(self) else 0
        values, meta = DistanceField.none() if field is None else field.kernel_args()
        return (
            self.rows,
            self.offsets,
            self.circles,
            np.empty((most, 7)),
            np.empty(max(most, object_rows) + 1),
            values,
            meta,
        )


def _hand_arrays(centres, radii, polygons: PolygonFingers | None):
    """Disc fingers (possibly none when there are polygon fingers) and the polygon fingers, checked."""
    polygons = PolygonFingers.none() if polygons is None else polygons
    if not isinstance(polygons, PolygonFingers):
        raise TypeError(f"polygons must be a cspace.clearance.PolygonFingers, got {type(polygons).__name__}")
    c = np.asarray(centres if centres is not None else np.empty((0, 2)), dtype=np.float64).reshape(-1, 2)
    if c.shape[0] == 0:
        if not len(polygons):
            raise ValueError("a hand needs at least one finger (disc or polygon)")
        return np.empty((0, 2)), np.empty(0), polygons
    centres, radii = finger_arrays(c, radii)
    return centres, radii, polygons


def clearance(geom, centres, radii, configs, *, polygons: PolygonFingers | None = None) -> np.ndarray:
    """Exact clearance (mm) at configurations ``configs``, shape ``(n, 3)``: x mm, y mm, theta degrees.

    ``centres`` (mm, ``(k, 2)``) and ``radii`` (mm) are the disc fingers, ``polygons`` the polygon
    fingers (:class:`PolygonFingers`); a negative value at a polygon finger is a proven penetration depth.
    """
    centres, radii, polygons = _hand_arrays(centres, radii, polygons)
    q = np.array(configs, dtype=np.float64).reshape(-1, 3)
    q[:, 2] = np.radians(q[:, 2])
    out = np.empty(q.shape[0])
    rows = polygon_rows(geom)
    _kernels.clearance_points(q, rows, centres, radii, polygons.kernel_tuple(rows.shape[0]), out)
    return out


def clearance_function(geom, centres, radii, *, polygons: PolygonFingers | None = None):
    """A fast exact clearance (mm) of ``geom`` against fixed fingers, for many small queries.

    The polygon is validated and its edges built once; the returned function takes
    ``configs`` of shape ``(n, 3)`` (x mm, y mm, theta degrees) like :func:`clearance`.
    """
    centres, radii, polygons = _hand_arrays(centres, radii, polygons)
    rows = polygon_rows(geom)
    polys = polygons.kernel_tuple(rows.shape[0])

    def measure(configs) -> np.ndarray:
        q = np.array(configs, dtype=np.float64).reshape(-1, 3)
        q[:, 2] = np.radians(q[:, 2])
        out = np.empty(q.shape[0])
        _kernels.clearance_points_serial(q, rows, centres, radii, polys, out)
        return out

    return measure


def _trig(grid: GridSpec):
    th = np.radians(grid.thetas_deg)
    return np.ascontiguousarray(np.cos(th)), np.ascontiguousarray(np.sin(th))


def clearance_on_grid(geom, centres, radii, grid: GridSpec, *, polygons: PolygonFingers | None = None) -> np.ndarray:
    """Exact clearance (mm) at every cell centre of ``grid``, shape ``(nx, ny, ntheta)``, float64."""
    centres, radii, polygons = _hand_arrays(centres, radii, polygons)
    out = np.empty(grid.shape)
    c, s = _trig(grid)
    rows = polygon_rows(geom)
    _kernels.clearance_grid(grid.xs, grid.ys, c, s, rows, centres, radii, polygons.kernel_tuple(rows.shape[0]), out)
    return out


def classifier_inputs(
    geom,
    centres,
    radii,
    polygonization_error: float,
    *,
    polygons: PolygonFingers | None = None,
    grid: GridSpec | None = None,
):
    """What the certified classifier needs of a part and its fingers (validated).

    Returns ``(centres, radii, polys, edges, part_radius, extra)``: disc finger centres and radii (mm), the
    polygon fingers as the kernels take them (:meth:`PolygonFingers.kernel_tuple`), the part's edge rows
    (:func:`polygon_rows`), its largest distance from its reference point (mm), and the bound added to each
    cell's (the polygonization error and the floating-point allowance, mm). With the ``grid`` the cells
    are classified on, an outline of :data:`cspace.distance_field.MIN_EDGES` edges or more gets its
    distance table (:mod:`cspace.distance_field`, nodes a quarter of a cell apart) for the disc fingers.
    """
    if not (math.isfinite(polygonization_error) and polygonization_error >= 0):
        raise ValueError(f"polygonization_error must be finite and >= 0 mm, got {polygonization_error!r}")
    centres, radii, polygons = _hand_arrays(centres, radii, polygons)
    coords = shapely.get_coordinates(geom)
    part_radius = float(np.max(np.hypot(coords[:, 0], coords[:, 1])))
    rows = polygon_rows(geom)
    field = None
    if grid is not None and len(radii) and rows.shape[0] >= MIN_EDGES:
        # Saturation beyond the largest finger plus three block bounds (4 x 4 x 4 cells): nearer than
        # that the table decides; farther, the clearance exceeds any bound the blocks and cells ask about.
        block = 2 * math.sqrt(2) * grid.cell_mm + part_radius * 2 * math.radians(grid.cell_deg)
        # rounded up to whole 2 mm, so that hands of nearly the same fingers (an interval's bounding
        # hands, the rows of a sweep) share one table
        band = 2.0 * math.ceil((float(np.max(radii)) + 3 * block) / 2.0)
        field = distance_field(rows, grid.cell_mm / 8, band)
    polys = polygons.kernel_tuple(rows.shape[0], field)
    return centres, radii, polys, rows, part_radius, polygonization_error + FLOAT_ALLOWANCE_MM


def classify(
    geom, centres, radii, grid: GridSpec, *, polygonization_error: float = 0.0, polygons: PolygonFingers | None = None
) -> np.ndarray:
    """Certified class of every cell: ``FREE``, ``MIXED`` or ``BLOCKED``, shape ``(nx, ny, ntheta)``, int8.

    Parameters
    ----------
    geom : Polygon or MultiPolygon
        The object part in its own frame, mm (reference point at the origin).
    centres : array_like, shape (n, 2)
        Disc finger centres, mm (may be empty when there are polygon fingers).
    radii : array_like, shape (n,)
        Disc finger radii, mm.
    grid : GridSpec
    polygonization_error : float
        Largest distance (mm) between ``geom`` and the curved shape it stands for.
    polygons : PolygonFingers, optional
        The hand's polygon fingers at this setting (world frame, mm).
    """
    centres, radii, polys, edges, part_radius, extra = classifier_inputs(
        geom, centres, radii, polygonization_error, polygons=polygons, grid=grid
    )
    out = np.empty(grid.shape, dtype=np.int8)
    _kernels.classify_grid(
        grid.xs,
        grid.ys,
        np.radians(grid.thetas_deg),
        edges,
        part_radius,
        centres,
        radii,
        polys,
        grid.cell_mm,
        math.radians(grid.cell_deg),
        extra,
        _BLOCK,
        out,
    )
    return out
