"""Hands of disc fingers whose centres move with one swept parameter, in mm.

A finger is a rigid disc (radius ``r_rigid``) with an optional soft layer
around it (outer radius ``r_soft >= r_rigid``). Each finger centre is an
affine function of the swept hand parameter ``d`` (mm)::

    centre(d) = origin + d * direction

which covers the paper's two-fingered hand (fingers at ``(+-d_mn/2, 0)``),
a three-fingered hand with fingers at radius ``r_d`` 120 degrees apart, and
any other hand whose fingers open along straight lines.

A hand may instead sweep a finger radius (``swept = "r_rigid"`` or ``"r_soft"``):
the centres stay where they are at the fixed setting ``setting`` (mm) and the
swept parameter ``d`` is the radius of every finger (mm). A hand whose centres
do not move and which sweeps nothing is *fixed* (:attr:`Hand.fixed`): its
verdicts do not depend on ``d``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Point

from conditions.interval import check_length

__all__ = [
    "Finger",
    "Hand",
    "PolygonFinger",
    "two_finger_hand",
    "three_finger_hand",
    "finger_arrays",
    "SWEPT_RADII",
]

#: Finger radii a hand may sweep.
SWEPT_RADII = ("r_rigid", "r_soft")


@dataclass(frozen=True)
class Finger:
    """One disc finger.

    Parameters
    ----------
    origin : tuple of float
        Centre (mm) when the swept parameter is 0.
    direction : tuple of float
        Centre displacement per mm of the swept parameter (dimensionless).
    r_rigid : float
        Radius of the rigid disc, mm (> 0).
    r_soft : float, optional
        Outer radius of the soft layer, mm; ``None`` (no soft layer) means ``r_rigid``.
    """

    origin: tuple[float, float]
    direction: tuple[float, float]
    r_rigid: float
    r_soft: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "r_rigid", check_length("r_rigid", self.r_rigid))
        r_soft = self.r_rigid if self.r_soft is None else check_length("r_soft", self.r_soft)
        if r_soft < self.r_rigid:
            raise ValueError(
                f"r_soft must be >= r_rigid (the soft layer surrounds the rigid disc), "
                f"got r_soft={r_soft}, r_rigid={self.r_rigid} mm"
            )
        object.__setattr__(self, "r_soft", r_soft)
        for name in ("origin", "direction"):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 2 or not all(math.isfinite(v) for v in value):
                raise ValueError(f"finger {name} must be two finite numbers, got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)

    def centre(self, d: float) -> tuple[float, float]:
        """Finger centre (mm) at the hand parameter ``d`` (mm)."""
        return (self.origin[0] + d * self.direction[0], self.origin[1] + d * self.direction[1])


@dataclass(frozen=True)
class Hand:
    """A hand: disc fingers moving with one parameter.

    Parameters
    ----------
    fingers : tuple of Finger
    parameter : str
        Name of the swept parameter (``"d_mn"``, ``"r_d"``, ...), mm.
    swept : {None, "r_rigid", "r_soft"}
        None: ``d`` moves the centres. ``"r_rigid"``: ``d`` is every finger's rigid radius (mm; a
        finger's soft layer keeps its thickness ``r_soft - r_rigid``); ``"r_soft"``: ``d`` is every
        finger's soft radius (mm, at least the largest rigid radius).
    setting : float
        With ``swept``: the hand setting at which the centres stay, mm.
    """

    fingers: tuple[Finger, ...]
    parameter: str = "d"
    swept: str | None = None
    setting: float = 0.0

    def __post_init__(self):
        if len(self.fingers) == 0:
            raise ValueError("a hand needs at least one finger")
        object.__setattr__(self, "fingers", tuple(self.fingers))
        if self.swept not in (None,) + SWEPT_RADII:
            raise ValueError(f"swept must be one of {', '.join(SWEPT_RADII)} (or None), got {self.swept!r}")
        if not math.isfinite(self.setting):
            raise ValueError(f"setting must be a finite number (mm), got {self.setting!r}")

    @property
    def fixed(self) -> bool:
        """Whether nothing moves with ``d``: no radius is swept and every direction is zero."""
        return self.swept is None and all(f.direction == (0.0, 0.0) for f in self.fingers)

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful ``d`` of a radius sweep, mm.

        0 for ``r_rigid`` (a radius must be > 0), the largest rigid radius for ``r_soft``;
        ``-inf`` when ``d`` moves the centres (the kind decides).
        """
        if self.swept == "r_soft":
            return float(max(f.r_rigid for f in self.fingers))
        return 0.0 if self.swept == "r_rigid" else -math.inf

    def at(self, d: float) -> Hand:
        """The hand with its swept radius set to ``d`` (mm): fixed centres, concrete radii; itself otherwise."""
        if self.swept is None:
            return self
        fingers = []
        for f in self.fingers:
            centre = f.centre(self.setting)
            if self.swept == "r_rigid":
                radii = (d, d + ((f.r_soft or f.r_rigid) - f.r_rigid))  # r_soft is r_rigid when not given
            else:
                if d < f.r_rigid:
                    raise ValueError(f"the soft radius {d:g} mm is below a finger's rigid radius {f.r_rigid:g} mm")
                radii = (f.r_rigid, d)
            fingers.append(Finger(centre, (0.0, 0.0), *radii))
        return Hand(tuple(fingers), parameter=self.parameter)

    def bounding(self, lo: float, hi: float) -> tuple[Hand | None, Hand]:
        """Two fixed hands between which the hand stays at every setting ``d`` in ``[lo, hi]`` (mm).

        ``(inner, outer)``: at every ``d`` in the interval, each finger's rigid disc (and soft
        disc) contains the inner hand's and lies inside the outer hand's. A finger whose centre
        moves ``|direction|`` mm per mm of ``d`` stays within ``e = |direction| (hi - lo) / 2`` of
        its centre at the midpoint, so its discs there shrunk by ``e`` lie inside it and grown by
        ``e`` hold it. A swept radius grows with ``d``: the hands at ``lo`` and at ``hi``. ``inner``
        is None when a finger would shrink to nothing.
        """
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"the interval must be finite numbers lo <= hi (mm), got [{lo!r}, {hi!r}]")
        if self.swept is not None:
            try:
                inner = self.at(lo)
            except ValueError:
                inner = None
            return inner, self.at(hi)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        inner_fingers: list[Finger] = []
        outer_fingers: list[Finger] = []
        vanishes = False
        for f in self.fingers:
            e = math.hypot(*f.direction) * half
            c = f.centre(mid)
            r_soft = f.r_rigid if f.r_soft is None else f.r_soft
            outer_fingers.append(Finger(c, (0.0, 0.0), f.r_rigid + e, r_soft + e))
            if f.r_rigid - e > 0:
                inner_fingers.append(Finger(c, (0.0, 0.0), f.r_rigid - e, r_soft - e))
            else:
                vanishes = True
        inner = None if vanishes else Hand(tuple(inner_fingers), parameter=self.parameter)
        return inner, Hand(tuple(outer_fingers), parameter=self.parameter)

    def centres(self, d: float) -> np.ndarray:
        """Finger centres at parameter ``d`` (mm), shape ``(n_fingers, 2)``, mm."""
        return np.array([f.centre(d) for f in self.fingers], dtype=float)

    @property
    def rigid_radii(self) -> np.ndarray:
        """Rigid radii (mm), shape ``(n_fingers,)``."""
        return np.array([f.r_rigid for f in self.fingers], dtype=float)

    @property
    def soft_radii(self) -> np.ndarray:
        """Soft outer radii (mm), shape ``(n_fingers,)``."""
        return np.array([f.r_soft for f in self.fingers], dtype=float)

    @property
    def has_soft(self) -> bool:
        """Whether any finger has a soft layer."""
        return bool(np.any(self.soft_radii > self.rigid_radii))

    def rigid_geometry(self, d: float, *, quad_segs: int = 32):
        """The rigid fingers ``A_1 ... A_n`` at ``d`` as shapely discs (mm), for drawing and checks."""
        return [
            Point(c).buffer(f.r_rigid, quad_segs=quad_segs) for c, f in zip(self.centres(d), self.fingers, strict=True)
        ]

    def soft_geometry(self, d: float, *, quad_segs: int = 32):
        """The fingers with their soft layers ``A'_1 ... A'_n`` at ``d`` as shapely discs (mm)."""
        return [
            Point(c).buffer(f.r_soft, quad_segs=quad_segs) for c, f in zip(self.centres(d), self.fingers, strict=True)
        ]


def finger_arrays(centres, *radii) -> tuple[np.ndarray, ...]:
    """Finger centres and radii as the kernels take them: contiguous float64 arrays, checked.

    Parameters
    ----------
    centres : array_like, shape (n, 2)
        Finger centres, mm.
    *radii : array_like, shape (n,)
        One or more sets of finger radii, mm (e.g. the rigid radii, or the rigid and the soft radii).
        With two sets, each finger's first radius must not exceed its second (``r_rigid <= r_soft``).

    Returns
    -------
    tuple of ndarray
        ``(centres, *radii)``: centres of shape ``(n, 2)`` and each set of radii of shape ``(n,)``,
        C-contiguous float64, mm.

    Raises
    ------
    ValueError
        When there is no finger, a set of radii does not have one radius per centre, a value is not
        finite, a radius is negative, or (two sets) a first radius exceeds its second.
    """
    c = np.ascontiguousarray(np.asarray(centres, dtype=np.float64).reshape(-1, 2))
    rs = tuple(np.ascontiguousarray(np.asarray(r, dtype=np.float64).reshape(-1)) for r in radii)
    if c.shape[0] == 0 or any(r.shape[0] != c.shape[0] for r in rs):
        raise ValueError(
            f"need one radius per finger centre in each set of radii, got {c.shape[0]} centres and "
            f"{' and '.join(str(r.shape[0]) for r in rs)} radii"
        )
    if not (np.all(np.isfinite(c)) and all(np.all(np.isfinite(r)) for r in rs)):
        raise ValueError("finger centres and radii (mm) must be finite")
    if any(np.any(r < 0) for r in rs):
        raise ValueError(f"finger radii (mm) must be >= 0, got {[r.tolist() for r in rs]}")
    if len(rs) == 2 and np.any(rs[1] < rs[0]):
        raise ValueError(
            f"finger radii (mm) must satisfy 0 <= r_rigid <= r_soft, got r_rigid={rs[0].tolist()}, "
            f"r_soft={rs[1].tolist()}"
        )
    return (c, *rs)


def two_finger_hand(r_rigid: float, r_soft: float | None = None) -> Hand:
    """The paper's two-fingered hand: fingers at ``(+-d_mn/2, 0)`` (Figs. 6a, 11a), mm."""
    return Hand(
        (Finger((0.0, 0.0), (-0.5, 0.0), r_rigid, r_soft), Finger((0.0, 0.0), (0.5, 0.0), r_rigid, r_soft)),
        parameter="d_mn",
    )


def three_finger_hand(r_rigid: float, r_soft: float | None = None, *, first_angle_deg: float = 90.0) -> Hand:
    """Three fingers at distance ``r_d`` from the hand centre, 120 degrees apart (mm, degrees).

    The first finger is at ``first_angle_deg`` from the x-axis.
    """
    fingers = []
    for k in range(3):
        phi = math.radians(first_angle_deg + 120.0 * k)
        fingers.append(Finger((0.0, 0.0), (math.cos(phi), math.sin(phi)), r_rigid, r_soft))
    return Hand(tuple(fingers), parameter="r_d")


@dataclass(frozen=True)
class PolygonFinger:
    """A rigid polygon finger (a V-groove jaw, a flat pad, a fixed table) moving with the hand parameter ``d``.

    The finger's polygon is given in its own frame; at the setting ``d`` (mm) its point ``p`` is at

        ``origin + d * direction + pivot + R(turn * d) (p - pivot)``

    (world frame, mm): the frame slides ``direction`` mm per mm of ``d`` and turns ``turn`` degrees per
    mm of ``d`` (counter-clockwise) about ``pivot``, a point of its own frame. At ``d = 0`` the polygon
    is where ``origin`` puts it. A finger with zero ``direction`` and ``turn`` is fixed.

    Parameters
    ----------
    polygon : Polygon or MultiPolygon
        The finger in its own frame, mm (holes and several parts allowed).
    origin : tuple of float
        Where its frame's origin is at ``d = 0``, mm.
    direction : tuple of float
        Displacement of the frame per mm of ``d`` (dimensionless).
    pivot : tuple of float
        The point of its own frame it turns about, mm.
    turn : float
        Degrees of turn per mm of ``d``.
    """

    polygon: object
    origin: tuple[float, float] = (0.0, 0.0)
    direction: tuple[float, float] = (0.0, 0.0)
    pivot: tuple[float, float] = (0.0, 0.0)
    turn: float = 0.0

    def __post_init__(self):
        from cspace.shapes import validate_polygon

        validate_polygon(self.polygon, "finger polygon")
        for name in ("origin", "direction", "pivot"):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 2 or not all(math.isfinite(v) for v in value):
                raise ValueError(f"finger {name} must be two finite numbers, got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        if not math.isfinite(self.turn):
            raise ValueError(f"finger turn must be a finite number (degrees per mm), got {self.turn!r}")
        object.__setattr__(self, "turn", float(self.turn))

    @property
    def fixed(self) -> bool:
        """Whether the finger does not move with ``d``."""
        return self.direction == (0.0, 0.0) and self.turn == 0.0

    def polygon_at(self, d: float):
        """The finger in the world frame at the setting ``d`` (mm), a shapely polygon (mm)."""
        import shapely.affinity

        turned = shapely.affinity.rotate(self.polygon, self.turn * d, origin=self.pivot)
        return shapely.affinity.translate(
            turned, self.origin[0] + d * self.direction[0], self.origin[1] + d * self.direction[1]
        )

    def max_displacement(self, lo: float, hi: float) -> float:
        """The most any point of the finger moves from where it is at ``(lo + hi) / 2`` for ``d`` in ``[lo, hi]``, mm.

        ``e = |direction| * (hi - lo) / 2 + rho * |turn| * (hi - lo) / 2`` with ``rho`` the farthest
        vertex of the polygon from the pivot (mm) and the turn in radians per mm: the slide moves every
        point by ``|direction| |d - mid|`` and the turn by an arc ``2 rho' sin(|turn| |d - mid| / 2) <=
        rho' |turn| |d - mid|`` (``rho' <= rho`` the point's distance from the pivot; the farthest point of
        a polygon from a point is a vertex).
        """
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"the interval must be finite numbers lo <= hi (mm), got [{lo!r}, {hi!r}]")
        import shapely

        half = 0.5 * (hi - lo)
        xy = shapely.get_coordinates(self.polygon)
        rho = float(np.max(np.hypot(xy[:, 0] - self.pivot[0], xy[:, 1] - self.pivot[1])))
        return math.hypot(*self.direction) * half + rho * math.radians(abs(self.turn)) * half

    def bounding(self, lo: float, hi: float, *, sides: int = 16):
        """Two fixed polygons between which the finger stays at every setting ``d`` in ``[lo, hi]`` (mm).

        ``(inner, outer)``, world frame, mm: at every ``d`` in the interval the finger contains
        ``inner`` and lies inside ``outer``. With ``P`` the finger at the midpoint and ``e`` its
        :meth:`max_displacement`, let ``band`` be the union over ``P``'s edges of each edge swept by a
        regular polygon of ``sides`` sides whose inscribed circle has radius ``e`` (the convex hull of
        the edge's ends plus its vertices): it holds every point within ``e`` of ``P``'s boundary, exactly
        (a Minkowski sum of convex sets, no curve approximated). Then ``outer = P | band`` and ``inner =
        P - band``: every point of the finger at ``d`` is within ``e`` of a point of ``P`` (its position
        at the midpoint), so in ``outer``; a point of ``inner`` is farther than ``e`` from ``P``'s
        boundary, which moves at most ``e`` on the way from the midpoint to ``d``, so it never crosses it
        and stays inside. ``inner`` is None when nothing of ``P`` is that far from its boundary. For a
        fixed finger both are the polygon itself.
        """
        import shapely
        from shapely.geometry import MultiPoint

        e = self.max_displacement(lo, hi)
        p = self.polygon_at(0.5 * (lo + hi))
        if e == 0.0:
            return p, p
        if sides < 3:
            raise ValueError(f"sides must be >= 3, got {sides}")
        phi = np.arange(sides) * (2 * math.pi / sides)
        ring = (e / math.cos(math.pi / sides)) * np.column_stack([np.cos(phi), np.sin(phi)])
        hulls = []
        for r in shapely.get_rings(shapely.get_parts(p)):
            xy = shapely.get_coordinates(r)
            for a, b in zip(xy[:-1], xy[1:], strict=True):
                hulls.append(MultiPoint(np.vstack([a + ring, b + ring])).convex_hull)
        band = shapely.unary_union(hulls)
        outer = shapely.union(p, band)
        inner = shapely.difference(p, band)
        inner = None if inner.is_empty or inner.area <= 0 else inner
        return inner, outer
