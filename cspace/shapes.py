"""Object geometry: the shapes of the paper as shapely geometry, in mm.

Every shape is placed with its reference point (the point whose position is
the ``(x, y)`` of a configuration, and about which ``theta`` turns it) at the
origin. Curved shapes are polygonized; :class:`ObjectModel` carries the
largest distance between a polygon and the curve it stands for, so that the
verifier can add it to its error bounds.

The paper's objects: the cross (Fig. 6), H and U (two-fingered hand), disc,
ellipse, triangle, rectangle, L and T (three-fingered hand), the four-bar loop
(Fig. 11) and the cuboid cross-section (Fig. 15).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import LineString, MultiPolygon, Polygon, box

from conditions.interval import check_length
from cspace.errors import CagingError
from cspace.tolerances import SOFT_COVER_TOLERANCE_MM

__all__ = [
    "ObjectModel",
    "GeometryError",
    "validate_polygon",
    "cross",
    "h_shape",
    "u_shape",
    "disc",
    "ellipse",
    "triangle",
    "rectangle",
    "l_shape",
    "t_shape",
    "four_bar_loop",
    "cuboid_section",
    "from_wkt",
    "SHAPES",
]


class GeometryError(CagingError, ValueError):
    """An object or soft part that cannot be used: invalid, empty, or not nested."""


def validate_polygon(geom, name: str = "polygon"):
    """Return ``geom`` if it is a valid, non-empty Polygon or MultiPolygon, else raise.

    Parameters
    ----------
    geom : shapely geometry
        Geometry in mm.
    name : str
        What the geometry is, for the error message.

    Raises
    ------
    GeometryError
        Naming the geometry and shapely's reason (for example a self-intersection).
    """
    if not isinstance(geom, (Polygon, MultiPolygon)):
        raise GeometryError(f"{name} must be a Polygon or MultiPolygon, got {geom.geom_type}")
    if geom.is_empty:
        raise GeometryError(f"{name} is empty")
    if not geom.is_valid:
        raise GeometryError(f"{name} is not a valid polygon: {shapely.is_valid_reason(geom)}")
    if geom.area <= 0:
        raise GeometryError(f"{name} has zero area")
    return geom


@dataclass(frozen=True)
class ObjectModel:
    """An object's rigid part and its soft part (rigid plus soft layer), in mm.

    Parameters
    ----------
    rigid : Polygon or MultiPolygon
        The rigid part ``A_obj`` at the reference pose, mm.
    soft : Polygon or MultiPolygon
        The whole object, rigid and soft parts, undeformed: ``A'_obj`` (mm).
        Equal to ``rigid`` when the object has no soft part.
    polygonization_error : float
        Largest distance (mm) between either polygon and the curved shape it
        approximates; 0 for shapes that are polygons.
    name : str
        Shape name, for reports.
    notes : tuple of str
        What was assumed in building it (a drawing's units, specks dropped from a mask), for reports.
    """

    rigid: Polygon | MultiPolygon
    soft: Polygon | MultiPolygon
    polygonization_error: float = 0.0
    name: str = "object"
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        validate_polygon(self.rigid, f"{self.name} rigid part")
        validate_polygon(self.soft, f"{self.name} soft part")
        if not self.soft.buffer(SOFT_COVER_TOLERANCE_MM).covers(self.rigid):
            outside = self.rigid.difference(self.soft).area
            raise GeometryError(
                f"the soft part of {self.name} must contain its rigid part; "
                f"{outside:.4g} mm^2 of the rigid part lies outside it"
            )
        if not (math.isfinite(self.polygonization_error) and self.polygonization_error >= 0):
            raise GeometryError(f"polygonization_error must be finite and >= 0 mm, got {self.polygonization_error!r}")

    @property
    def radius(self) -> float:
        """Largest distance (mm) of the rigid part from the reference point."""
        return _max_radius(self.rigid)

    @property
    def soft_radius(self) -> float:
        """Largest distance (mm) of the soft part from the reference point."""
        return _max_radius(self.soft)

    def with_soft(self, soft=None, *, offset: float | None = None, quad_segs: int = 16) -> ObjectModel:
        """Return a copy with a new soft part: a polygon, or an outward offset of the rigid part.

        Parameters
        ----------
        soft : Polygon or MultiPolygon, optional
            The soft part (rigid part included), mm.
        offset : float, optional
            Thickness (mm, >= 0) of a soft layer around the rigid part: the
            soft part is the rigid part's Minkowski sum with a disc of this radius.
        quad_segs : int
            Segments per quarter circle of the offset's rounded corners.
        """
        if (soft is None) == (offset is None):
            raise ValueError("give exactly one of soft (a polygon) or offset (a thickness in mm)")
        error = self.polygonization_error
        if isinstance(quad_segs, bool) or not isinstance(quad_segs, int) or quad_segs < 1:
            raise ValueError(
                f"quad_segs (segments per quarter circle of the offset's arcs) must be an integer "
                f">= 1, got {quad_segs!r}"
            )
        if offset is not None:
            offset = check_length("offset", offset, allow_zero=True)
            soft = self.rigid.buffer(offset, quad_segs=quad_segs) if offset > 0 else self.rigid
            error = max(error, _arc_error(offset, quad_segs))
        return ObjectModel(self.rigid, soft, error, self.name, self.notes)


def _max_radius(geom) -> float:
    coords = shapely.get_coordinates(geom)
    return float(np.max(np.hypot(coords[:, 0], coords[:, 1])))


def _arc_error(radius: float, quad_segs: int) -> float:
    """Largest gap (mm) between a circle of ``radius`` and its inscribed polygon."""
    return radius * (1 - math.cos(math.pi / (4 * quad_segs)))


def _centered(geom):
    """Translate ``geom`` so that its bounding box is centred on the origin."""
    x0, y0, x1, y1 = geom.bounds
    return shapely.affinity.translate(geom, -(x0 + x1) / 2, -(y0 + y1) / 2)


def cross(W1: float, W2: float, t1: float, t2: float) -> Polygon:
    """Cross of the paper's Fig. 6, centred on the origin (mm).

    The union of a horizontal bar (length ``W1`` along x, thickness ``t2``)
    and a vertical bar (length ``W2`` along y, thickness ``t1``). Its concave
    corners are at ``(+-t1/2, +-t2/2)``. The soft cross is ``cross(W3, W4, t3, t4)``.
    """
    W1, W2, t1, t2 = (check_length(n, v) for n, v in (("W1", W1), ("W2", W2), ("t1", t1), ("t2", t2)))
    if W1 <= t1 or W2 <= t2:
        raise GeometryError(f"a cross needs W1 > t1 and W2 > t2, got W1={W1}, t1={t1}, W2={W2}, t2={t2} mm")
    return box(-W1 / 2, -t2 / 2, W1 / 2, t2 / 2).union(box(-t1 / 2, -W2 / 2, t1 / 2, W2 / 2)).normalize()


def h_shape(width: float, height: float, thickness: float) -> Polygon:
    """H shape centred on the origin: two vertical bars joined by a horizontal bar (mm).

    ``width`` is the overall x extent, ``height`` the bars' y extent, and
    ``thickness`` the thickness of all three bars. The two notches open
    towards +y and -y.
    """
    width, height, thickness = (
        check_length(n, v) for n, v in (("width", width), ("height", height), ("thickness", thickness))
    )
    if 2 * thickness >= width or thickness >= height:
        raise GeometryError(
            f"an H needs 2*thickness < width and thickness < height, got "
            f"width={width}, height={height}, thickness={thickness} mm"
        )
    w, h, t = width / 2, height / 2, thickness
    shape = shapely.union_all([box(-w, -h, -w + t, h), box(w - t, -h, w, h), box(-w, -t / 2, w, t / 2)])
    return shape.normalize()


def u_shape(width: float, height: float, thickness: float) -> Polygon:
    """U shape, bounding box centred on the origin, opening towards +y (mm).

    ``width`` is the x extent, ``height`` the y extent, ``thickness`` that of
    the base and both arms.
    """
    width, height, thickness = (
        check_length(n, v) for n, v in (("width", width), ("height", height), ("thickness", thickness))
    )
    if 2 * thickness >= width or thickness >= height:
        raise GeometryError(
            f"a U needs 2*thickness < width and thickness < height, got "
            f"width={width}, height={height}, thickness={thickness} mm"
        )
    w, h, t = width / 2, height / 2, thickness
    shape = shapely.union_all([box(-w, -h, -w + t, h), box(w - t, -h, w, h), box(-w, -h, w, -h + t)])
    return shape.normalize()


def l_shape(width: float, height: float, thickness: float) -> Polygon:
    """L shape, bounding box centred on the origin: a vertical bar and a base to its right (mm)."""
    width, height, thickness = (
        check_length(n, v) for n, v in (("width", width), ("height", height), ("thickness", thickness))
    )
    if thickness >= width or thickness >= height:
        raise GeometryError(
            f"an L needs thickness < width and thickness < height, got "
            f"width={width}, height={height}, thickness={thickness} mm"
        )
    shape = box(0, 0, thickness, height).union(box(0, 0, width, thickness))
    return _centered(shape).normalize()


def t_shape(width: float, height: float, thickness: float) -> Polygon:
    """T shape, bounding box centred on the origin: a top bar and a stem below it (mm)."""
    width, height, thickness = (
        check_length(n, v) for n, v in (("width", width), ("height", height), ("thickness", thickness))
    )
    if thickness >= width or thickness >= height:
        raise GeometryError(
            f"a T needs thickness < width and thickness < height, got "
            f"width={width}, height={height}, thickness={thickness} mm"
        )
    shape = box(-width / 2, height - thickness, width / 2, height).union(box(-thickness / 2, 0, thickness / 2, height))
    return _centered(shape).normalize()


def rectangle(width: float, height: float, *, corner_radius: float = 0.0, quad_segs: int = 16):
    """Rectangle centred on the origin (mm), with corners rounded to ``corner_radius`` (mm).

    Returns the polygon alone for sharp corners; with ``corner_radius > 0`` the polygon, whose
    rounded corners are inscribed polygons of ``quad_segs`` segments per quarter circle, and its
    polygonization error ``r (1 - cos(pi / (4 quad_segs)))`` (mm).
    """
    width, height = check_length("width", width), check_length("height", height)
    r = check_length("corner_radius", corner_radius, allow_zero=True)
    if r == 0:
        return box(-width / 2, -height / 2, width / 2, height / 2).normalize()
    if 2 * r > min(width, height):
        raise GeometryError(
            f"corner_radius must be at most half the smaller side, got corner_radius={r}, "
            f"width={width}, height={height} mm"
        )
    core = (
        box(-width / 2 + r, -height / 2 + r, width / 2 - r, height / 2 - r)
        if 2 * r < min(width, height)
        else LineString([(-width / 2 + r, -height / 2 + r), (width / 2 - r, height / 2 - r)])
    )
    return core.buffer(r, quad_segs=quad_segs).normalize(), _arc_error(r, quad_segs)


def triangle(side: float) -> Polygon:
    """Equilateral triangle of side ``side`` (mm), centroid at the origin, one vertex up."""
    side = check_length("side", side)
    R = side / math.sqrt(3)
    angles = np.radians([90.0, 210.0, 330.0])
    return Polygon(np.column_stack([R * np.cos(angles), R * np.sin(angles)])).normalize()


def disc(radius: float, *, segments: int = 128) -> tuple[Polygon, float]:
    """Disc of ``radius`` (mm) as an inscribed regular polygon, and its polygonization error (mm)."""
    return ellipse(radius, radius, segments=segments)


def ellipse(a: float, b: float, *, segments: int = 128) -> tuple[Polygon, float]:
    """Ellipse with semi-axes ``a`` (x) and ``b`` (y), mm, as an inscribed polygon, and its error.

    The error bound is the sagitta of a circular arc of the smallest radius of
    curvature ``rho = min(a, b)^2 / max(a, b)`` over the longest edge ``L``:
    ``rho - sqrt(rho^2 - L^2 / 4)``; no arc of the ellipse between two
    neighbouring vertices strays further from its chord.
    """
    a, b = check_length("a", a), check_length("b", b)
    if segments < 8:
        raise ValueError(f"segments must be >= 8, got {segments}")
    phi = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
    pts = np.column_stack([a * np.cos(phi), b * np.sin(phi)])
    edge = float(np.max(np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T)))
    rho = min(a, b) ** 2 / max(a, b)
    if edge >= 2 * rho:
        raise ValueError(f"segments={segments} is too few for an ellipse with a={a}, b={b} mm")
    return Polygon(pts), rho - math.sqrt(rho * rho - edge * edge / 4)


def four_bar_loop(a: float, t: float, alpha_deg: float) -> Polygon:
    """Rhombic four-bar closed loop of Fig. 11 at joint angle ``alpha_deg`` (degrees), mm.

    Joint centres at ``(+-a cos(alpha), 0)`` and ``(0, +-a sin(alpha))``; each
    link is the segment between two joints thickened to ``2t`` (a capsule: the
    Minkowski sum of the segment with a disc of radius ``t``). ``alpha`` is the
    angle between the x-axis and a link. The result is a polygon with one hole.
    """
    a, t = check_length("a", a), check_length("t", t)
    alpha = math.radians(alpha_deg)
    if not 0 < alpha < math.pi / 2:
        raise ValueError(f"alpha_deg must be in (0, 90) degrees, got {alpha_deg!r}")
    c, s = a * math.cos(alpha), a * math.sin(alpha)
    ring = LineString([(c, 0), (0, s), (-c, 0), (0, -s), (c, 0)])
    return ring.buffer(t, quad_segs=16)


def cuboid_section(a: float, b: float) -> Polygon:
    """The ``a x b`` face of a cuboid (Fig. 15), centred on the origin (mm)."""
    return rectangle(a, b)


def from_wkt(text: str, name: str = "WKT polygon"):
    """Parse a Polygon or MultiPolygon from WKT (coordinates in mm) and validate it."""
    try:
        geom = shapely.from_wkt(text)
    except shapely.errors.ShapelyError as exc:
        raise GeometryError(f"{name}: cannot parse WKT: {exc}") from None
    if shapely.has_z(geom):
        raise GeometryError(f"{name}: the WKT has z coordinates (POLYGON Z): give the 2D outline in x, y (mm)")
    return validate_polygon(geom, name)


#: Shape constructors by name, as scenario files refer to them.
SHAPES: dict[str, Callable[..., Any]] = {
    "cross": cross,
    "H": h_shape,
    "U": u_shape,
    "L": l_shape,
    "T": t_shape,
    "rectangle": rectangle,
    "triangle": triangle,
    "disc": disc,
    "ellipse": ellipse,
    "cuboid_section": cuboid_section,
}
