"""Hands of disc and polygon fingers that move with one swept parameter, in mm and degrees.

A disc finger (:class:`Finger`) is a rigid disc (radius ``r_rigid``) with an optional soft layer
around it (outer radius ``r_soft >= r_rigid``). Each finger centre is an
affine function of the swept hand parameter ``d`` (mm)::

    centre(d) = origin + d * direction

which covers the paper's two-fingered hand (fingers at ``(+-d_mn/2, 0)``),
a three-fingered hand with fingers at radius ``r_d`` 120 degrees apart, and
any other hand whose fingers open along straight lines.

A hand may instead sweep a finger radius (``swept = "r_rigid"`` or ``"r_soft"``):
the centres stay where they are at the fixed setting ``setting`` (mm) and the
swept parameter ``d`` is the radius of every disc finger (mm). A hand whose centres
do not move and which sweeps nothing is *fixed* (:attr:`Hand.fixed`): its
verdicts do not depend on ``d``.

A polygon finger (:class:`PolygonFinger`: a jaw, a V-groove, a pad, or a fixed table or wall) is a
polygon in its own frame that slides and turns with ``d``, optionally grown by a pad radius and with a
soft pad around it. A hand may hold both kinds; the kernels take the disc fingers as centres and radii
and the polygon fingers as :class:`cspace.clearance.PolygonFingers`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import MultiPoint, Point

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
    """A hand: disc and polygon fingers moving with one parameter.

    Parameters
    ----------
    fingers : tuple of Finger or PolygonFinger
    parameter : str
        Name of the swept parameter (``"d_mn"``, ``"r_d"``, ...), mm.
    swept : {None, "r_rigid", "r_soft"}
        None: ``d`` moves the fingers. ``"r_rigid"``: ``d`` is every disc finger's rigid radius (mm; a
        finger's soft layer keeps its thickness ``r_soft - r_rigid``); ``"r_soft"``: ``d`` is every
        disc finger's soft radius (mm, at least the largest rigid radius). Polygon fingers stay where
        they are at ``setting``.
    setting : float
        With ``swept``: the hand setting at which the fingers stay, mm.
    """

    fingers: tuple[Finger | PolygonFinger, ...]
    parameter: str = "d"
    swept: str | None = None
    setting: float = 0.0

    def __post_init__(self):
        if len(self.fingers) == 0:
            raise ValueError("a hand needs at least one finger")
        object.__setattr__(self, "fingers", tuple(self.fingers))
        for f in self.fingers:
            if not isinstance(f, (Finger, PolygonFinger)):
                raise TypeError(f"a finger must be a cspace.hands.Finger or PolygonFinger, got {type(f).__name__}")
        if self.swept not in (None,) + SWEPT_RADII:
            raise ValueError(f"swept must be one of {', '.join(SWEPT_RADII)} (or None), got {self.swept!r}")
        if self.swept is not None and not self.discs:
            raise ValueError(f"swept = {self.swept!r} sweeps the radius of disc fingers, and this hand has none")
        if not math.isfinite(self.setting):
            raise ValueError(f"setting must be a finite number (mm), got {self.setting!r}")

    @property
    def discs(self) -> tuple[Finger, ...]:
        """The disc fingers, in order."""
        return tuple(f for f in self.fingers if isinstance(f, Finger))

    @property
    def polygon_fingers(self) -> tuple[PolygonFinger, ...]:
        """The polygon fingers, in order."""
        return tuple(f for f in self.fingers if isinstance(f, PolygonFinger))

    @property
    def has_polygons(self) -> bool:
        """Whether any finger is a polygon (the paper's closed forms are for disc fingers only)."""
        return bool(self.polygon_fingers)

    @property
    def fixed(self) -> bool:
        """Whether nothing moves with ``d``: no radius is swept and every finger stands still."""
        return self.swept is None and all(
            f.direction == (0.0, 0.0) if isinstance(f, Finger) else f.fixed for f in self.fingers
        )

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful ``d`` of a radius sweep, mm.

        0 for ``r_rigid`` (a radius must be > 0), the largest rigid radius for ``r_soft``;
        ``-inf`` when ``d`` moves the fingers (the kind decides).
        """
        if self.swept == "r_soft":
            return float(max(f.r_rigid for f in self.discs))
        return 0.0 if self.swept == "r_rigid" else -math.inf

    @property
    def speed(self) -> float:
        """The most a point of a finger moves per mm of ``d`` (dimensionless): its slide and its turn's arc."""
        return max(
            math.hypot(*f.direction) if isinstance(f, Finger) else 2.0 * f.max_displacement(0.0, 1.0)
            for f in self.fingers
        )

    @property
    def thinnest(self) -> float:
        """The least half-thickness of a finger, mm: a disc's radius, a polygon's inscribed radius (plus its pad)."""
        sizes = [f.r_rigid for f in self.discs]
        for f in self.polygon_fingers:
            radius = float(shapely.maximum_inscribed_circle(f.polygon, 1e-3).length)
            sizes.append(radius + f.pad)
        return min(sizes)

    def at(self, d: float) -> Hand:
        """The hand with its swept radius set to ``d`` (mm): fixed fingers, concrete radii; itself otherwise."""
        if self.swept is None:
            return self
        fingers: list[Finger | PolygonFinger] = []
        for f in self.fingers:
            if isinstance(f, PolygonFinger):
                fingers.append(f.placed(self.setting))
                continue
            centre = f.centre(self.setting)
            if self.swept == "r_rigid":
                radii = (d, d + ((f.r_soft or f.r_rigid) - f.r_rigid))  # r_soft is r_rigid when not given
            else:
                if d < f.r_rigid:
                    raise ValueError(f"the soft radius {d:g} mm is below a finger's rigid radius {f.r_rigid:g} mm")
                radii = (f.r_rigid, d)
            fingers.append(Finger(centre, (0.0, 0.0), *radii))
        return Hand(tuple(fingers), parameter=self.parameter)

    def placed(self, d: float) -> Hand:
        """The hand at the setting ``d`` (mm) as a fixed hand: every finger where it is at ``d``."""
        hand = self.at(d)
        fingers = [
            Finger(f.centre(d), (0.0, 0.0), f.r_rigid, f.r_soft) if isinstance(f, Finger) else f.placed(d)
            for f in hand.fingers
        ]
        return Hand(tuple(fingers), parameter=self.parameter)

    def grown(self, delta: float) -> Hand:
        """The fixed hand with every finger grown by ``delta`` mm (shrunk when negative), rigid and soft alike.

        Disc radii change by ``delta``; a polygon finger by :meth:`PolygonFinger.grown`. Only for a
        fixed hand (:meth:`placed`). Raises ValueError when a disc finger would shrink to nothing.
        """
        if not self.fixed:
            raise ValueError("grown() is for a fixed hand: take hand.placed(d) first")
        fingers: list[Finger | PolygonFinger] = []
        for f in self.fingers:
            if isinstance(f, PolygonFinger):
                fingers.append(f.grown(delta))
                continue
            if f.r_rigid + delta <= 0:
                raise ValueError(f"a finger of rigid radius {f.r_rigid:g} mm cannot shrink by {-delta:.4g} mm")
            fingers.append(Finger(f.origin, (0.0, 0.0), f.r_rigid + delta, (f.r_soft or f.r_rigid) + delta))
        return Hand(tuple(fingers), parameter=self.parameter)

    def bounding(self, lo: float, hi: float) -> tuple[Hand | None, Hand]:
        """Two fixed hands between which the hand stays at every setting ``d`` in ``[lo, hi]`` (mm).

        ``(inner, outer)``: at every ``d`` in the interval, each finger's rigid part (and soft part)
        contains the inner hand's and lies inside the outer hand's. A disc finger whose centre moves
        ``|direction|`` mm per mm of ``d`` stays within ``e = |direction| (hi - lo) / 2`` of its centre
        at the midpoint, so its discs there shrunk by ``e`` lie inside it and grown by ``e`` hold it; a
        polygon finger is bounded by :meth:`PolygonFinger.bounding_fingers`. A swept radius grows with
        ``d``: the hands at ``lo`` and at ``hi``. ``inner`` is None when a finger would shrink to nothing.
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
        inner_fingers: list[Finger | PolygonFinger] = []
        outer_fingers: list[Finger | PolygonFinger] = []
        vanishes = False
        for f in self.fingers:
            if isinstance(f, PolygonFinger):
                pin, pout = f.bounding_fingers(lo, hi)
                outer_fingers.append(pout)
                if pin is None:
                    vanishes = True
                else:
                    inner_fingers.append(pin)
                continue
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
        """Disc finger centres at parameter ``d`` (mm), shape ``(n_discs, 2)``, mm."""
        return np.array([f.centre(d) for f in self.discs], dtype=float).reshape(-1, 2)

    @property
    def rigid_radii(self) -> np.ndarray:
        """Disc fingers' rigid radii (mm), shape ``(n_discs,)``."""
        return np.array([f.r_rigid for f in self.discs], dtype=float)

    @property
    def soft_radii(self) -> np.ndarray:
        """Disc fingers' soft outer radii (mm), shape ``(n_discs,)``."""
        return np.array([f.r_soft for f in self.discs], dtype=float)

    def rigid_polygons(self, d: float):
        """The polygon fingers' rigid parts at ``d`` (mm) as :class:`cspace.clearance.PolygonFingers`."""
        from cspace.clearance import PolygonFingers

        fs = self.polygon_fingers
        return PolygonFingers.of([f.polygon_at(d) for f in fs], [f.pad for f in fs], [f.error for f in fs])

    def soft_polygons(self, d: float):
        """The polygon fingers with their soft pads at ``d`` (mm) as :class:`cspace.clearance.PolygonFingers`."""
        from cspace.clearance import PolygonFingers

        fs = self.polygon_fingers
        return PolygonFingers.of([f.soft_polygon_at(d) for f in fs], [f.soft_pad_mm for f in fs], [f.error for f in fs])

    def clearance(self, geom, d: float, configs, *, soft: bool = False) -> np.ndarray:
        """Exact clearance (mm) of the part ``geom`` against the rigid (or soft) fingers at ``d`` (mm).

        ``configs`` of shape ``(n, 3)``: x mm, y mm, theta degrees; see :func:`cspace.clearance.clearance`.
        """
        from cspace.clearance import clearance

        if soft:
            return clearance(geom, self.centres(d), self.soft_radii, configs, polygons=self.soft_polygons(d))
        return clearance(geom, self.centres(d), self.rigid_radii, configs, polygons=self.rigid_polygons(d))

    def boxes(self, d: float, *, soft: bool = False) -> np.ndarray:
        """Bounding boxes ``(x_min, y_min, x_max, y_max)`` of the polygon fingers at ``d`` (mm), pads included.

        Shape ``(n_polygon_fingers, 4)``, mm: what a configuration window must keep clear of its border.
        """
        out = np.empty((len(self.polygon_fingers), 4))
        for n, f in enumerate(self.polygon_fingers):
            geom, pad = (f.soft_polygon_at(d), f.soft_pad_mm) if soft else (f.polygon_at(d), f.pad)
            grow = pad + f.error
            out[n] = np.asarray(geom.bounds) + (-grow, -grow, grow, grow)
        return out

    @property
    def has_soft(self) -> bool:
        """Whether any finger has a soft layer."""
        return bool(np.any(self.soft_radii > self.rigid_radii)) or any(f.has_soft for f in self.polygon_fingers)

    def rigid_geometry(self, d: float, *, quad_segs: int = 32):
        """The rigid fingers ``A_1 ... A_n`` at ``d`` as shapely polygons (mm), for drawing and checks."""
        return [
            Point(f.centre(d)).buffer(f.r_rigid, quad_segs=quad_segs)
            if isinstance(f, Finger)
            else _grown(f.polygon_at(d), f.pad, quad_segs)
            for f in self.fingers
        ]

    def soft_geometry(self, d: float, *, quad_segs: int = 32):
        """The fingers with their soft layers ``A'_1 ... A'_n`` at ``d`` as shapely polygons (mm)."""
        return [
            Point(f.centre(d)).buffer(f.r_soft, quad_segs=quad_segs)
            if isinstance(f, Finger)
            else _grown(f.soft_polygon_at(d), f.soft_pad_mm, quad_segs)
            for f in self.fingers
        ]


def _grown(geom, pad: float, quad_segs: int):
    return geom.buffer(pad, quad_segs=quad_segs) if pad > 0 else geom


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
    """A polygon finger (a V-groove jaw, a flat pad, a fixed table) moving with the hand parameter ``d``.

    The finger's polygon is given in its own frame; at the setting ``d`` (mm) its point ``p`` is at

        ``origin + d * direction + pivot + R(turn * d) (p - pivot)``

    (world frame, mm): the frame slides ``direction`` mm per mm of ``d`` and turns ``turn`` degrees per
    mm of ``d`` (counter-clockwise) about ``pivot``, a point of its own frame. At ``d = 0`` the polygon
    is where ``origin`` puts it. A finger with zero ``direction`` and ``turn`` is fixed (an obstacle).

    Parameters
    ----------
    polygon : Polygon or MultiPolygon
        The rigid finger in its own frame, mm (holes and several parts allowed).
    origin : tuple of float
        Where its frame's origin is at ``d = 0``, mm.
    direction : tuple of float
        Displacement of the frame per mm of ``d`` (dimensionless).
    pivot : tuple of float
        The point of its own frame it turns about, mm.
    turn : float
        Degrees of turn per mm of ``d``.
    pad : float
        The rigid finger is the polygon grown by this radius, mm (>= 0; a rounded jaw).
    soft_pad : float, optional
        The soft pad: the soft polygon grown by this radius, mm (>= ``pad``); None: ``pad`` (no soft pad
        unless ``soft_polygon`` is given).
    soft_polygon : Polygon or MultiPolygon, optional
        The finger with its soft pad, its own frame, mm (must contain ``polygon``); None: ``polygon``.
    error : float
        Polygonization error of the polygons, mm (>= 0): the true finger contains the polygon eroded by
        it and lies inside the polygon dilated by it (a traced or arc-approximated outline).
    """

    polygon: object
    origin: tuple[float, float] = (0.0, 0.0)
    direction: tuple[float, float] = (0.0, 0.0)
    pivot: tuple[float, float] = (0.0, 0.0)
    turn: float = 0.0
    pad: float = 0.0
    soft_pad: float | None = None
    soft_polygon: object = None
    error: float = 0.0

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
        for name in ("pad", "error"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"finger {name} must be a finite number >= 0 (mm), got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        soft_pad = self.pad if self.soft_pad is None else float(self.soft_pad)
        if not (math.isfinite(soft_pad) and soft_pad >= self.pad):
            raise ValueError(
                f"a finger's soft pad must be a finite number >= its rigid pad {self.pad:g} mm (the soft pad "
                f"surrounds the rigid finger), got {self.soft_pad!r}"
            )
        object.__setattr__(self, "soft_pad", soft_pad)
        if self.soft_polygon is not None:
            validate_polygon(self.soft_polygon, "finger soft polygon")
            outside = shapely.difference(self.polygon, self.soft_polygon.buffer(1e-6 * (1 + self.radius))).area
            if outside > 1e-9 * max(self.polygon.area, 1e-12):
                raise ValueError(
                    f"a finger's soft polygon must contain its rigid polygon (the soft pad surrounds the rigid "
                    f"finger); {outside:.4g} mm^2 of the rigid polygon is outside it"
                )

    @property
    def radius(self) -> float:
        """The farthest vertex of the finger's polygons from its pivot, mm."""
        xy = shapely.get_coordinates(self.polygon if self.soft_polygon is None else self.soft_polygon)
        xy = np.vstack([xy, shapely.get_coordinates(self.polygon)])
        return float(np.max(np.hypot(xy[:, 0] - self.pivot[0], xy[:, 1] - self.pivot[1])))

    @property
    def fixed(self) -> bool:
        """Whether the finger does not move with ``d``."""
        return self.direction == (0.0, 0.0) and self.turn == 0.0

    @property
    def has_soft(self) -> bool:
        """Whether the finger has a soft pad beyond its rigid part."""
        return self.soft_pad_mm > self.pad or self.soft_polygon is not None

    @property
    def soft_pad_mm(self) -> float:
        """The soft pad's radius, mm (``soft_pad`` as set by ``__post_init__``: never None)."""
        return float(self.pad if self.soft_pad is None else self.soft_pad)

    def _moved(self, geom, d: float):
        turned = shapely.affinity.rotate(geom, self.turn * d, origin=self.pivot)
        return shapely.affinity.translate(
            turned, self.origin[0] + d * self.direction[0], self.origin[1] + d * self.direction[1]
        )

    def polygon_at(self, d: float):
        """The rigid polygon in the world frame at the setting ``d`` (mm), a shapely polygon (mm), without its pad."""
        return self._moved(self.polygon, d)

    def soft_polygon_at(self, d: float):
        """The soft polygon in the world frame at ``d`` (mm), without its soft pad."""
        return self._moved(self.polygon if self.soft_polygon is None else self.soft_polygon, d)

    def placed(self, d: float) -> PolygonFinger:
        """The finger where it is at ``d`` (mm), as a fixed finger."""
        soft = None if self.soft_polygon is None else self.soft_polygon_at(d)
        return PolygonFinger(
            self.polygon_at(d), pad=self.pad, soft_pad=self.soft_pad, soft_polygon=soft, error=self.error
        )

    def grown(self, delta: float, *, quad_segs: int = 16) -> PolygonFinger:
        """The fixed finger grown by ``delta`` mm (shrunk when negative), its rigid part and soft pad alike.

        Growing adds to the pads (exact). Shrinking takes from the pads first; beyond them the polygon is
        eroded (``shapely`` buffer with ``quad_segs`` segments a quarter circle), whose arcs at concave
        corners are chords: the error ``delta (1 - cos(pi / (4 quad_segs)))`` is added to :attr:`error`.
        Raises ValueError when the finger would vanish.
        """
        if not self.fixed:
            raise ValueError("grown() is for a fixed finger: take finger.placed(d) first")
        if not math.isfinite(delta):
            raise ValueError(f"delta must be finite (mm), got {delta!r}")

        def change(geom, pad):
            if pad + delta >= 0:
                return geom, pad + delta, 0.0
            cut = -(pad + delta)
            eroded = geom.buffer(-cut, quad_segs=quad_segs)
            if eroded.is_empty or eroded.area <= 0:
                raise ValueError(f"a polygon finger cannot shrink by {-delta:.4g} mm: nothing of it is left")
            eroded = shapely.make_valid(eroded) if not eroded.is_valid else eroded
            return eroded, 0.0, cut * (1 - math.cos(math.pi / (4 * quad_segs)))

        rigid, pad, e1 = change(self.polygon, self.pad)
        if self.soft_polygon is None:
            soft, soft_pad, e2 = None, self.soft_pad_mm + delta, 0.0
            if soft_pad < 0:
                soft, soft_pad, e2 = change(self.polygon, self.soft_pad_mm)
        else:
            soft, soft_pad, e2 = change(self.soft_polygon, self.soft_pad_mm)
        if soft is not None and soft_pad < pad:
            soft_pad = pad
        if soft is not None:
            soft = shapely.union(soft, rigid)  # an erosion keeps the containment up to its chords
        return PolygonFinger(rigid, pad=pad, soft_pad=soft_pad, soft_polygon=soft, error=self.error + max(e1, e2))

    def max_displacement(self, lo: float, hi: float) -> float:
        """The most any point of the finger moves from where it is at ``(lo + hi) / 2`` for ``d`` in ``[lo, hi]``, mm.

        ``e = |direction| * (hi - lo) / 2 + rho * |turn| * (hi - lo) / 2`` with ``rho`` the farthest
        vertex of the polygons from the pivot (mm) and the turn in radians per mm: the slide moves every
        point by ``|direction| |d - mid|`` and the turn by an arc ``2 rho' sin(|turn| |d - mid| / 2) <=
        rho' |turn| |d - mid|`` (``rho' <= rho`` the point's distance from the pivot; the farthest point of
        a polygon from a point is a vertex). The pads move with the polygon.
        """
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"the interval must be finite numbers lo <= hi (mm), got [{lo!r}, {hi!r}]")
        half = 0.5 * (hi - lo)
        return math.hypot(*self.direction) * half + self.radius * math.radians(abs(self.turn)) * half

    def bounding(self, lo: float, hi: float, *, sides: int = 16, soft: bool = False):
        """Two fixed polygons between which the finger's polygon stays for every ``d`` in ``[lo, hi]`` (mm).

        ``(inner, outer)``, world frame, mm (the rigid polygon, or with ``soft`` the soft one, without
        pads): at every ``d`` in the interval the polygon contains ``inner`` and lies inside ``outer``.
        With ``P`` the polygon at the midpoint and ``e`` the :meth:`max_displacement`, let ``band`` be
        the union over ``P``'s edges of each edge swept by a regular polygon of ``sides`` sides whose
        inscribed circle has radius ``e`` (the convex hull of the edge's ends plus its vertices): it holds
        every point within ``e`` of ``P``'s boundary, exactly (a Minkowski sum of convex sets, no curve
        approximated). Then ``outer = P | band`` and ``inner = P - band``: every point of the polygon at
        ``d`` is within ``e`` of a point of ``P`` (its position at the midpoint), so in ``outer``; a point
        of ``inner`` is farther than ``e`` from ``P``'s boundary, which moves at most ``e`` on the way
        from the midpoint to ``d``, so it never crosses it and stays inside. ``inner`` is None when
        nothing of ``P`` is that far from its boundary. For a fixed finger both are the polygon itself.
        """
        e = self.max_displacement(lo, hi)
        mid = 0.5 * (lo + hi)
        p = self.soft_polygon_at(mid) if soft else self.polygon_at(mid)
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

    def bounding_fingers(self, lo: float, hi: float) -> tuple[PolygonFinger | None, PolygonFinger]:
        """Two fixed fingers between which this one stays for every ``d`` in ``[lo, hi]`` (mm), pads included.

        The rigid and the soft polygons are bounded by :meth:`bounding`, each keeping its pad (a pad moves
        with its polygon). The inner soft polygon is the union of both inner polygons and the outer soft one
        the union of both outer ones (each still inside, resp. around, the soft finger at every ``d``, since
        the rigid finger lies in the soft one), so that the soft pad contains the rigid finger. The inner
        finger is None when the rigid polygon has no inner polygon.
        """
        r_in, r_out = self.bounding(lo, hi)
        if self.soft_polygon is None:
            s_in, s_out = None, None
        else:
            s_in, s_out = self.bounding(lo, hi, soft=True)
            s_out = shapely.union(s_out, r_out)
            s_in = (
                None if s_in is None and r_in is None else shapely.union_all([g for g in (s_in, r_in) if g is not None])
            )
        outer = PolygonFinger(r_out, pad=self.pad, soft_pad=self.soft_pad, soft_polygon=s_out, error=self.error)
        if r_in is None:
            return None, outer
        return PolygonFinger(r_in, pad=self.pad, soft_pad=self.soft_pad, soft_polygon=s_in, error=self.error), outer
