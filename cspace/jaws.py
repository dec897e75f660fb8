"""The jaw window of a parallel gripper, and whether a body's cross-section passes it (Eqs. 26-40).

Lengths are mm and angles degrees at this module's interface.

The window model
----------------
The paper (Figs. 15-17, Eqs. 26-36) holds bodies on a string with a parallel
gripper whose two F-shaped rigid jaws close around the string. In the plane
of the jaws (``x`` along the closing direction, ``y`` up towards the gripper)
they form a closed region: the jaws' sides (length ``L``) stand at
``x = +-(T + d_tip / 2)``, the upper part closes it at ``y = L``, and each jaw's
tip (length ``T``) points inwards along ``y = 0``, leaving the tip gap
``|x| < d_tip / 2``. The string runs through this region across the plane. To
escape, a body must pass the region with the string, i.e. a cross-section of
the body must fit into

    ``W(d_tip) = {|x| <= T + d_tip/2, 0 <= y <= L}  (the box)
               U {|x| <= d_tip/2, y <= 0}           (the tip gap, open downwards)``.

This is the region that Eqs. 27-36 describe: Eq. 27 (``2T + d_tip < a or
L < b``) and Eq. 28 (``2T + d_tip < b or L < a``) say the ``a x b`` rectangle
does not fit into the box upright or on its side, Eqs. 29-32 that it does not
fit tilted (its height ``a cos + b sin`` equal to ``L``, its width
``a sin + b cos`` more than ``2T + d_tip``), and Eqs. 33-36 that the tilted
rectangle, its upper corner at the upper part, does not fit with its lower
part hanging into the tip gap (Fig. 16d, f). When ``a <= L``, Eqs. 27, 28 and
32 together are exactly "the rectangle does not fit into the box": turned by
``phi`` its height is ``a cos + b sin`` and its width ``a sin + b cos``; on the
turns where the height fits, the width is concave, so its least value is at
an end (Eq. 28's ``phi = 0``, Eq. 29's ``alpha``, Eq. 27's quarter turn). When
``a > L`` the rectangle fits the box at no turn, yet Eq. 32 still bounds
``d_tip`` (Eq. 29 gives ``alpha < 0``): sound, but conservative. Of Eqs. 33-35
we reproduce the end ``theta_1 = 0`` (``d1 = a``: the rectangle stands in the
gap); ``d11`` and ``d12`` for ``theta_1 > 0`` are the paper's construction,
which the numeric check tests rather than we derive (never refuted on 150
random measure sets).

Assumptions of the model (the paper's, made explicit):

- a body passes with a face parallel to the jaw plane, so what must fit is
  that face's cross-section (cuboid ``a x b``; cylinder end disc ``D`` or side
  rectangle ``D x length``; sphere disc ``D``);
- the jaws are the boundary of ``W``, of no thickness beyond it (``L``, ``T``,
  ``d_tip`` are inner measures), and the tip gap is a slot: a cross-section
  may hang through it but not spread under the tips;
- the string is a disc of radius ``r_string`` that escapes when it fits
  through the tip gap (Eq. 26, ``d_tip < 2 r_string`` holds it), and is held
  by the soft parts when it cannot sit between them undeformed (Eq. 38,
  ``d_soft < 2 r_string``).

Under this model the verdicts here are proofs; the model itself is the
paper's reading of its Figs. 16-17, not a 3D passage analysis.

Passage as containment
----------------------
The clearance kernels of :mod:`cspace.clearance` measure disc fingers
against an object polygon; the jaws here are half-planes and quadrants, so
this module has its own small kernel (``cspace._jaw_kernels``).
A pose ``(x, y, theta)`` of the cross-section (reference point at its centre)
passes when the placed shape lies in ``W``. The margin (``cspace._jaw_kernels``)
``m = min over the shape of F``, with ``F`` a 1-Lipschitz function positive
inside ``W`` and negative outside, changes by at most ``sqrt(hx^2 + hy^2) + R
htheta`` over a box of poses with half-sizes ``hx, hy`` (mm), ``htheta`` (rad),
``R`` the shape's largest distance from its centre (a turn by ``delta`` moves a
point at distance ``rho`` by ``2 rho sin(delta/2) <= R delta``). A box is
FREE (every pose fits) when ``m`` at its centre exceeds that bound plus
:data:`cspace.tolerances.FLOAT_ALLOWANCE_MM`, BLOCKED (no pose fits) below minus it, and is
split otherwise (branch and bound). "passes" is proven by a FREE box whose
centre pose is checked again exactly (the margin in Python and, for a
polygon, shapely's containment test); "never passes" is proven when every box
is BLOCKED. The boxes cover the centres ``|x| <= T + d_tip/2``, ``-R <= y <= L``
and a whole period of ``theta``: a fitting shape contains its centre, so the
centre lies in ``W``; and a shape that fits with its centre below ``-R`` lies
in the slot, which it can climb up the strip ``|x| <= d_tip/2, y <= L`` (inside
``W``) until its centre is at ``-R``. ``W(d)`` grows with ``d``, so "passes"
is monotone in ``d_tip`` and bisection finds the threshold.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from cspace.tolerances import FLOAT_ALLOWANCE_MM

__all__ = [
    "JawWindow",
    "CrossSection",
    "PassageResult",
    "containment_margin",
    "find_passage",
    "window_polygon",
    "section_polygon",
    "PASSES",
    "NEVER",
    "UNKNOWN",
]

PASSES = "passes"
NEVER = "never passes"
UNKNOWN = "unknown"

_MAX_BOXES_HINT = 5_000_000  # coarse boxes above this are refused (the search would take minutes)


def _length(name: str, value, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number (mm), got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name} must be finite and {'>= 0' if allow_zero else '> 0'} mm, got {value!r}")
    return v


@dataclass(frozen=True)
class JawWindow:
    """The region ``W(d_tip)`` a cross-section must fit into to pass the jaws (module docstring), mm.

    Parameters
    ----------
    L : float
        Jaw side length: height of the box between tips (``y = 0``) and upper part (``y = L``), mm.
    T : float
        Jaw tip length, mm; the box is ``2T + d_tip`` wide.
    d_tip : float
        Jaw tip distance, the width of the tip gap, mm (>= 0).

    Raises
    ------
    ValueError
        When ``L`` or ``T`` is not finite and > 0, or ``d_tip`` not finite and >= 0.
    """

    L: float
    T: float
    d_tip: float

    def __post_init__(self):
        object.__setattr__(self, "L", _length("L", self.L))
        object.__setattr__(self, "T", _length("T", self.T))
        object.__setattr__(self, "d_tip", _length("d_tip", self.d_tip, allow_zero=True))

    @property
    def half_width(self) -> float:
        """Half the box width, ``T + d_tip / 2`` (mm)."""
        return self.T + 0.5 * self.d_tip

    @property
    def half_gap(self) -> float:
        """Half the tip gap, ``d_tip / 2`` (mm)."""
        return 0.5 * self.d_tip


@dataclass(frozen=True)
class CrossSection:
    """A cross-section of a body, centred on its reference point, mm.

    Parameters
    ----------
    name : str
        What it is, e.g. ``"a x b face"``.
    kind : {"rectangle", "disc"}
    width, height : float
        A rectangle's sides (mm, along its own x and y); a disc's diameter is
        ``width`` (and ``height`` must equal it).

    Raises
    ------
    ValueError
        Unknown kind, or a side not finite and > 0.
    """

    name: str
    kind: str
    width: float
    height: float

    def __post_init__(self):
        if self.kind not in ("rectangle", "disc"):
            raise ValueError(f"cross-section kind must be 'rectangle' or 'disc', got {self.kind!r}")
        object.__setattr__(self, "width", _length(f"{self.name} width", self.width))
        object.__setattr__(self, "height", _length(f"{self.name} height", self.height))
        if self.kind == "disc" and self.width != self.height:
            raise ValueError(f"a disc's width and height are its diameter, got {self.width} and {self.height} mm")

    @classmethod
    def rectangle(cls, name: str, width: float, height: float) -> CrossSection:
        """A ``width x height`` rectangle (mm)."""
        return cls(name, "rectangle", width, height)

    @classmethod
    def disc(cls, name: str, diameter: float) -> CrossSection:
        """A disc of the given diameter (mm)."""
        return cls(name, "disc", diameter, diameter)

    @property
    def radius(self) -> float:
        """Largest distance of the shape's points from its centre, ``R`` (mm)."""
        return 0.5 * math.hypot(self.width, self.height) if self.kind == "rectangle" else 0.5 * self.width

    @property
    def period_deg(self) -> float:
        """Rotational period (degrees): 180 for a rectangle; 0 for a disc (theta does not matter)."""
        return 180.0 if self.kind == "rectangle" else 0.0

    def vertices(self) -> np.ndarray:
        """Counter-clockwise corners in the body frame, shape ``(4, 2)``, mm (empty for a disc)."""
        if self.kind == "disc":
            return np.zeros((0, 2))
        p, q = 0.5 * self.width, 0.5 * self.height
        return np.array([[-p, -q], [p, -q], [p, q], [-p, q]], dtype=np.float64)


def _kernel_args(section: CrossSection, window: JawWindow):
    from cspace import _jaw_kernels  # numba: imported where a passage is searched

    kind = _jaw_kernels.DISC if section.kind == "disc" else _jaw_kernels.POLYGON
    v = section.vertices()
    return (
        kind,
        np.ascontiguousarray(v[:, 0]),
        np.ascontiguousarray(v[:, 1]),
        0.5 * section.width,
        window.L,
        window.half_width,
        window.half_gap,
    )


def containment_margin(section: CrossSection, window: JawWindow, poses) -> np.ndarray:
    """Margin of the cross-section in the window at each pose (module docstring), mm.

    Parameters
    ----------
    section : CrossSection
    window : JawWindow
    poses : array_like, shape ``(n, 3)`` or ``(3,)``
        ``(x mm, y mm, theta degrees)`` of the section's centre and turn.

    Returns
    -------
    ndarray, shape ``(n,)``
        Positive: the placed section lies inside ``W`` with that much room (a
        lower bound of its distance to the jaws); negative: part of it lies
        outside ``W``. Zero: touching.
    """
    p = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p)):
        raise ValueError(f"poses must be finite (x mm, y mm, theta deg) rows, got shape {np.shape(poses)}")
    q = p.copy()
    q[:, 2] = np.radians(q[:, 2])
    out = np.empty(len(q))
    kind, vx, vy, radius, L, wh, g = _kernel_args(section, window)
    from cspace import _jaw_kernels  # numba: imported where a passage is searched

    _jaw_kernels.margins(kind, q, vx, vy, radius, L, wh, g, out)
    return out


def window_polygon(window: JawWindow, depth: float) -> Polygon:
    """``W`` as a shapely polygon, with the tip gap cut off ``depth`` mm below the tips (mm)."""
    wh, g = window.half_width, window.half_gap
    region = box(-wh, 0.0, wh, window.L)
    if g > 0:
        region = region.union(box(-g, -depth, g, 0.0))
    return region


def section_polygon(section: CrossSection, pose, *, quad_segs: int = 64) -> Polygon:
    """The cross-section placed at ``pose = (x mm, y mm, theta degrees)`` as a shapely polygon."""
    x, y, th = (float(v) for v in pose)
    if section.kind == "disc":
        return shapely.Point(x, y).buffer(0.5 * section.width, quad_segs=quad_segs)
    c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
    v = section.vertices()
    return Polygon([(x + c * px - s * py, y + s * px + c * py) for px, py in v])


def _exact_margin(section: CrossSection, window: JawWindow, pose) -> float:
    """The margin at one pose in plain Python (an independent evaluation of the kernel's formula), mm."""
    x, y, th = (float(v) for v in pose)
    L, wh, g = window.L, window.half_width, window.half_gap
    if section.kind == "disc":
        R = 0.5 * section.width

        # distance from the centre to each closed obstacle, minus R (exact for a disc)
        def quadrant(px):  # obstacle {X >= g, Y <= 0}, the centre at (px, y)
            if px >= g and y <= 0:
                return -min(px - g, -y) - R
            if px < g and y > 0:
                return math.hypot(g - px, y) - R
            return (g - px if px < g else y) - R

        return min(L - y - R, wh - x - R, x + wh - R, quadrant(x), quadrant(-x))
    pts = [
        (
            x + math.cos(math.radians(th)) * px - math.sin(math.radians(th)) * py,
            y + math.sin(math.radians(th)) * px + math.cos(math.radians(th)) * py,
        )
        for px, py in section.vertices()
    ]
    best = min(L - max(p[1] for p in pts), wh - max(p[0] for p in pts), min(p[0] for p in pts) + wh)
    for sign in (1.0, -1.0):  # right tip, then the left tip mirrored
        q = [(sign * px, py) for px, py in pts]
        cand = list(q)
        for (x0, y0), (x1, y1) in zip(q, q[1:] + q[:1], strict=True):
            h0, h1 = g - x0 - y0, g - x1 - y1
            if (h0 > 0) != (h1 > 0):
                t = h0 / (h0 - h1)
                cand.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0)))
        best = min(best, min(max(g - px, py) for px, py in cand))
    return best


@dataclass(frozen=True)
class PassageResult:
    """Whether a cross-section passes the jaw window, with its proof.

    Attributes
    ----------
    verdict : str
        ``"passes"`` (a witness pose fits, checked exactly), ``"never passes"``
        (every box of poses is certified blocked) or ``"unknown"``.
    witness : tuple of float or None
        ``(x mm, y mm, theta degrees)`` of a pose that fits, when it passes.
    witness_margin_mm : float or None
        The exact margin at the witness (> 0).
    boxes : int
        Boxes of poses visited by the branch and bound.
    unknown_boxes : int
        Boxes still undecided at the deepest level.
    finest_mm, finest_deg : float
        Size of the smallest boxes visited (mm, degrees).
    seconds : float
    """

    section: CrossSection
    window: JawWindow
    verdict: str
    witness: tuple | None
    witness_margin_mm: float | None
    boxes: int
    unknown_boxes: int
    finest_mm: float
    finest_deg: float
    seconds: float

    def to_dict(self) -> dict:
        """The JSON form (mm, degrees)."""
        return {
            "section": self.section.name,
            "kind": self.section.kind,
            "size_mm": [self.section.width, self.section.height],
            "verdict": self.verdict,
            "witness": None
            if self.witness is None
            else {"x_mm": self.witness[0], "y_mm": self.witness[1], "theta_deg": self.witness[2]},
            "witness_margin_mm": self.witness_margin_mm,
            "boxes": self.boxes,
            "unknown_boxes": self.unknown_boxes,
            "finest_mm": self.finest_mm,
            "finest_deg": self.finest_deg,
            "seconds": self.seconds,
        }


def find_passage(
    section: CrossSection,
    window: JawWindow,
    *,
    resolution: float = 1.0,
    angle_resolution: float = 2.0,
    max_depth: int = 12,
    y_range: tuple[float, float] | None = None,
) -> PassageResult:
    """Decide whether some pose of ``section`` fits into ``W`` (module docstring).

    Parameters
    ----------
    section : CrossSection
    window : JawWindow
    resolution : float, keyword-only
        Size of the coarse boxes in x and y, mm (> 0).
    angle_resolution : float, keyword-only
        Size of the coarse boxes in theta, degrees (> 0; unused for a disc).
    max_depth : int, keyword-only
        How many times an undecided box may be halved along each axis (0-30).
    y_range : (float, float), optional, keyword-only
        Restrict the centre's height to this range (mm); default ``[-R, L]``,
        which covers every pose that matters. A narrower range answers a
        narrower question (used for the string below the tips).

    Returns
    -------
    PassageResult

    Raises
    ------
    ValueError
        A resolution not finite and > 0, ``max_depth`` outside 0-30, an empty
        ``y_range``, or more than 5 million coarse boxes.
    """
    if not isinstance(section, CrossSection) or not isinstance(window, JawWindow):
        raise ValueError("find_passage needs a CrossSection and a JawWindow")
    res = _length("resolution", resolution)
    ares = _length("angle_resolution", angle_resolution)
    if isinstance(max_depth, bool) or not isinstance(max_depth, (int, np.integer)) or not 0 <= max_depth <= 30:
        raise ValueError(f"max_depth must be an integer in 0-30, got {max_depth!r}")
    R = section.radius
    y_lo, y_hi = (-R, window.L) if y_range is None else (float(y_range[0]), float(y_range[1]))
    if not (math.isfinite(y_lo) and math.isfinite(y_hi) and y_lo <= y_hi):
        raise ValueError(f"y_range must be finite with low <= high (mm), got {y_range!r}")
    wh = window.half_width
    nx = max(1, math.ceil(2 * wh / res))
    ny = max(1, math.ceil((y_hi - y_lo) / res))
    period = section.period_deg
    nt = max(1, math.ceil(period / ares)) if period > 0 else 1
    if nx * ny * nt > _MAX_BOXES_HINT:
        raise ValueError(
            f"{nx} x {ny} x {nt} coarse boxes is more than {_MAX_BOXES_HINT}: "
            f"use a coarser resolution (mm) or angle resolution (degrees)"
        )
    half = np.array([wh / nx, 0.5 * (y_hi - y_lo) / ny, 0.5 * math.radians(period) / nt if period > 0 else 0.0])
    lo = np.array([-wh, y_lo, 0.0])
    counts = np.array([nx, ny, nt], dtype=np.int64)
    kind, vx, vy, radius, L, _, g = _kernel_args(section, window)
    witness = np.zeros(3)
    stats = np.zeros(3, dtype=np.int64)
    t0 = time.perf_counter()
    from cspace import _jaw_kernels  # numba: imported where a passage is searched

    code = _jaw_kernels.search(
        kind, vx, vy, radius, R, L, wh, g, lo, half, counts, int(max_depth), FLOAT_ALLOWANCE_MM, witness, stats
    )
    seconds = time.perf_counter() - t0
    scale = 0.5 ** int(stats[2])
    finest_mm = 2 * max(half[0], half[1]) * scale
    finest_deg = 2 * math.degrees(half[2]) * scale
    w = wm = None
    verdict = NEVER if code == 0 else UNKNOWN
    if code == 1:
        w = (float(witness[0]), float(witness[1]), math.degrees(float(witness[2])))
        wm = _exact_margin(section, window, w)
        ok = wm > 0
        if ok and section.kind == "rectangle":
            depth = 2 * R + abs(w[1]) + 1.0
            ok = window_polygon(window, depth).contains(section_polygon(section, w))
        if not ok:  # pragma: no cover - the kernel's bound makes this impossible
            raise RuntimeError(f"witness pose {w} of {section.name} failed the exact check (margin {wm} mm)")
        verdict = PASSES
    return PassageResult(section, window, verdict, w, wm, int(stats[0]), int(stats[1]), finest_mm, finest_deg, seconds)
