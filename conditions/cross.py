"""Cross-shaped object covered with a soft part, two-fingered rigid hand (Eqs. 11-22).

Geometry (Fig. 6 of the paper, as decoded here): the rigid
cross is the union of a horizontal bar of length ``W1`` and y-thickness ``t2``
and a vertical bar of length ``W2`` and x-thickness ``t1``, both centred at the
object's origin; the soft cross is the same with ``W3``/``t4`` (horizontal) and
``W4``/``t3`` (vertical). The hand has two disc fingers of radius ``r`` at
``(+-d_mn/2, 0)``. All lengths are in mm.

The paper assumes ``W1 - t1 <= W2 - t2`` "without loss of generality";
:class:`CrossParameters` enforces it by turning the object a quarter turn
(swapping the arms, rigid and soft together) when it does not hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from conditions.interval import ConditionRanges, Interval, check_length, fixed

__all__ = [
    "CrossParameters",
    "closed_region_case",
    "closed_region_bound",
    "no_interference_bound",
    "soft_deformation_case",
    "soft_deformation_bound",
    "cross_conditions",
]


@dataclass(frozen=True)
class CrossParameters:
    """Measurements of the cross-shaped object and the finger radius (Fig. 6), mm.

    Parameters
    ----------
    r : float
        Finger radius (both fingers), mm.
    W1, W2 : float
        Lengths of the rigid horizontal and vertical bars, mm.
    t1, t2 : float
        x-thickness of the rigid vertical bar and y-thickness of the rigid
        horizontal bar, mm (the rigid concave corner is at ``(t1/2, t2/2)``).
    W3, W4 : float
        Lengths of the soft horizontal and vertical bars, mm.
    t3, t4 : float
        x-thickness of the soft vertical bar and y-thickness of the soft
        horizontal bar, mm.

    Notes
    -----
    If ``W1 - t1 > W2 - t2`` the arms are swapped (``W1<->W2``, ``t1<->t2``,
    ``W3<->W4``, ``t3<->t4``), which is the same object turned by 90 degrees;
    ``swapped`` records it. A ``ValueError`` names the parameter when a length
    is not finite and positive, a bar is not longer than the other bar is thick
    (no arm), or the soft part does not contain the rigid part.
    """

    r: float
    W1: float
    W2: float
    t1: float
    t2: float
    W3: float
    W4: float
    t3: float
    t4: float
    swapped: bool = False

    def __post_init__(self):
        for name in ("r", "W1", "W2", "t1", "t2", "W3", "W4", "t3", "t4"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        for length, thickness in (("W1", "t1"), ("W2", "t2"), ("W3", "t3"), ("W4", "t4")):
            if getattr(self, length) <= getattr(self, thickness):
                raise ValueError(
                    f"{length} must be greater than {thickness} (the bar must stick out of the "
                    f"crossing bar), got {length}={getattr(self, length)}, "
                    f"{thickness}={getattr(self, thickness)} mm"
                )
        for soft, rigid in (("W3", "W1"), ("W4", "W2"), ("t3", "t1"), ("t4", "t2")):
            if getattr(self, soft) < getattr(self, rigid):
                raise ValueError(
                    f"the soft part must contain the rigid part: {soft} must be >= {rigid}, "
                    f"got {soft}={getattr(self, soft)}, {rigid}={getattr(self, rigid)} mm"
                )
        if self.W1 - self.t1 > self.W2 - self.t2:
            # The paper's "without loss of generality" (W1 - t1 <= W2 - t2): a quarter turn.
            swap = {
                "W1": self.W2,
                "W2": self.W1,
                "t1": self.t2,
                "t2": self.t1,
                "W3": self.W4,
                "W4": self.W3,
                "t3": self.t4,
                "t4": self.t3,
            }
            for name, value in swap.items():
                object.__setattr__(self, name, value)
            object.__setattr__(self, "swapped", not self.swapped)

    @property
    def h(self) -> float:
        """Overhang of the rigid horizontal arm past the vertical bar, ``(W1 - t1)/2``, mm."""
        return (self.W1 - self.t1) / 2

    @property
    def k(self) -> float:
        """Overhang of the rigid vertical arm past the horizontal bar, ``(W2 - t2)/2``, mm."""
        return (self.W2 - self.t2) / 2

    @property
    def h_soft(self) -> float:
        """Overhang of the soft horizontal arm, ``(W3 - t3)/2``, mm."""
        return (self.W3 - self.t3) / 2

    @property
    def k_soft(self) -> float:
        """Overhang of the soft vertical arm, ``(W4 - t4)/2``, mm."""
        return (self.W4 - self.t4) / 2


def _vertex_contact_offsets(h: float, k: float, r: float) -> tuple[float, float]:
    """Finger centre resting on both arm-tip vertices of a concave corner (Eqs. 13, 17).

    With the concave corner at the origin and the arm-tip vertices at ``(h, 0)``
    and ``(0, k)``, the disc of radius ``r`` through both vertices has its centre
    at ``(a, b)``, the paper's::

        a = (h + sqrt(4 k^2 r^2 / (h^2 + k^2) - k^2)) / 2
        b = (k + sqrt(4 h^2 r^2 / (h^2 + k^2) - h^2)) / 2
    """
    s = h * h + k * k
    ra = 4 * k * k * r * r / s - k * k
    rb = 4 * h * h * r * r / s - h * h
    if ra < 0 or rb < 0:
        raise ValueError(
            f"the finger radius r={r} mm is too small to rest on both arm tips "
            f"(h={h}, k={k} mm): the square roots of Eq. 13/17 have no real value"
        )
    return (h + math.sqrt(ra)) / 2, (k + math.sqrt(rb)) / 2


def closed_region_case(p: CrossParameters) -> str:
    """Which closed-region-formation case of the paper applies: ``"i"``, ``"ii"`` or ``"iii"``.

    (i) ``(W1-t1)/2 >= r`` and ``(W2-t2)/2 >= r`` (Eq. 11); (ii) ``(W1-t1)/2 < r``
    and ``(W2-t2)/2 >= r`` (Eq. 12); (iii) both ``< r`` (Eq. 13). The remaining
    combination cannot occur because ``W1 - t1 <= W2 - t2``.
    """
    if p.h >= p.r:
        return "i"
    return "ii" if p.k >= p.r else "iii"


def closed_region_bound(p: CrossParameters) -> tuple[float, str, dict]:
    """Upper bound on ``d_mn`` (mm, strict) from closed-region formation, Eqs. 11-13.

    Each case is ``d_mn - 2r < min(W1, W2)`` together with ``d_mn - r < X``
    where ``X`` is ``min(X_l, X_r)`` (Eq. 11), ``Y`` (Eq. 12) or
    ``min(Z_l, Z_r)`` (Eq. 13): the distance from a finger in one concave part
    to the far vertex the other finger touches in the critical state (Fig. 7).

    Returns
    -------
    bound : float
        ``min(min(W1, W2) + 2r, X + r)``, mm.
    binding : str
        ``"Eq. 11"``, ``"Eq. 12"`` or ``"Eq. 13"``.
    terms : dict
        The intermediate quantities of the selected case, mm.
    """
    r, W1, W2, t1, t2 = p.r, p.W1, p.W2, p.t1, p.t2
    case = closed_region_case(p)
    if case == "i":
        X_l = math.hypot((W1 + t1) / 2 + r, t2 + r)
        X_r = math.hypot((W2 + t2) / 2 + r, t1 + r)
        terms, reach, eq = {"X_l": X_l, "X_r": X_r}, min(X_l, X_r), "Eq. 11"
    elif case == "ii":
        b = math.sqrt(r * r - (r - p.h) ** 2)
        Y = math.hypot((W1 + t1) / 2 + r, t2 + b)
        terms, reach, eq = {"b": b, "Y": Y}, Y, "Eq. 12"
    else:
        a, b = _vertex_contact_offsets(p.h, p.k, r)
        if b > r or a > r:
            raise ValueError(
                f"Eq. 13 has no real value for r={r} mm, (W1-t1)/2={p.h}, (W2-t2)/2={p.k} mm: "
                f"sqrt(r^2 - b^2) needs b <= r (b={b:.6g}, a={a:.6g})"
            )
        Z_l = math.hypot(W1 + math.sqrt(r * r - b * b), t2 + b)
        Z_r = math.hypot(W2 + math.sqrt(r * r - a * a), t1 + a)
        terms, reach, eq = {"a": a, "b": b, "Z_l": Z_l, "Z_r": Z_r}, min(Z_l, Z_r), "Eq. 13"
    passage = min(W1, W2) + 2 * r
    terms["min(W1,W2)+2r"] = passage
    terms["X+r"] = reach + r
    return min(passage, reach + r), eq, terms


def _distance_to_segment(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance (mm) from the point ``(x, y)`` to the segment from ``(ax, ay)`` to ``(bx, by)``."""
    dx, dy = bx - ax, by - ay
    t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
    return math.hypot(x - ax - t * dx, y - ay - t * dy)


def no_interference_bound(p: CrossParameters) -> tuple[float, str]:
    """Smallest ``d_mn`` (mm, inclusive) at which both fingers are free in opposite concave corners, Eq. 20.

    The pose the closed form was derived for puts each finger centre on the ray from the object's
    origin through ``(t1/2 + r, t2/2 + r)`` (45 degrees when ``t1 = t2``), at distance ``d_mn / 2``.
    On that ray a finger is free exactly when it clears both sides of the concave corner: the side
    of the vertical bar, ``x = t1/2`` for ``t2/2 <= y <= W2/2``, and that of the horizontal bar,
    ``y = t2/2`` for ``t1/2 <= x <= W1/2`` (the rest of the cross is farther). The distance to each
    grows along the ray, so the bound is where the nearer one equals ``r``:

    - where both sides reach the tangent points (case (i), and case (ii): the short side's tangent
      point lies past its tip, and the finger rests on the long side alone) this is the paper's
      Eq. 20 as printed, ``2 sqrt((r + t1/2)^2 + (r + t2/2)^2)``, exactly;
    - in case (iii), both tangent points past the tips, the finger comes closer before it touches a
      tip: the bound is where it does, found by bisection to machine precision (Eq. 20 as printed
      would be conservative there).

    Returns
    -------
    bound : float
        Twice the distance of the finger centre from the object's origin, mm.
    binding : str
        ``"Eq. 20"``, or ``"Eq. 20 at the arm tips"`` in case (iii).
    """
    r, t1, t2, W1, W2 = p.r, p.t1, p.t2, p.W1, p.W2
    printed = 2 * math.hypot(r + t1 / 2, r + t2 / 2)
    if closed_region_case(p) in ("i", "ii"):
        return printed, "Eq. 20"
    n = math.hypot(r + t1 / 2, r + t2 / 2)
    ux, uy = (r + t1 / 2) / n, (r + t2 / 2) / n

    def clearance(s: float) -> float:
        x, y = s * ux, s * uy
        return (
            min(
                _distance_to_segment(x, y, t1 / 2, t2 / 2, t1 / 2, W2 / 2),
                _distance_to_segment(x, y, t1 / 2, t2 / 2, W1 / 2, t2 / 2),
            )
            - r
        )

    lo = max(t1 / 2 / ux, t2 / 2 / uy)  # where the ray enters the concave corner: touching a side
    hi = n  # the printed Eq. 20's centre: clear of both sides' segments by at least r
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (lo, mid) if clearance(mid) >= 0 else (mid, hi)
    return 2 * hi, "Eq. 20 at the arm tips"


def soft_deformation_case(p: CrossParameters) -> str:
    """Which soft-part deformation case applies: ``"i"``, ``"ii"``, ``"iii"`` or ``"iv"``.

    With ``h' = (W3-t3)/2`` and ``k' = (W4-t4)/2``: (i) both ``> r`` (Eq. 14);
    (ii) ``h' < r <= k'`` (Eq. 15); (iii) ``k' < r <= h'`` (Eq. 16); (iv) both
    ``< r`` (Eq. 17). The paper leaves ``h' = r`` or ``k' = r`` (with the other
    ``>= r``) unassigned; there Eqs. 14-16 coincide, and case (i) is returned.
    """
    hs, ks, r = p.h_soft, p.k_soft, p.r
    if hs >= r and ks >= r:
        return "i"
    if hs < r and ks >= r:
        return "ii"
    if hs >= r:
        return "iii"
    return "iv"


def soft_deformation_bound(p: CrossParameters) -> tuple[float, str, dict]:
    """Upper bound on ``d_mn`` (mm, strict) from the soft-part deformation condition, Eqs. 14-17.

    The critical state is a finger touching the soft part's concave corner
    without deforming it (Fig. 8): ``d_mn < 2 sqrt((a' + t3/2)^2 + (b' + t4/2)^2)``
    with ``a' = b' = r`` in case (i) (Eq. 14), ``a' = r`` and
    ``b' = sqrt(r^2 - (r - h')^2)`` in case (ii) (Eq. 15), ``b' = r`` and
    ``a' = sqrt(r^2 - (r - k')^2)`` in case (iii) (Eq. 16), and ``a', b'`` of the
    disc through both soft arm tips in case (iv) (Eq. 17).

    Returns
    -------
    bound : float
        mm.
    binding : str
        ``"Eq. 14"`` ... ``"Eq. 17"``.
    terms : dict
        ``a'`` and ``b'``, mm.
    """
    r, hs, ks = p.r, p.h_soft, p.k_soft
    case = soft_deformation_case(p)
    if case == "i":
        a_, b_, eq = r, r, "Eq. 14"
    elif case == "ii":
        a_, b_, eq = r, math.sqrt(r * r - (r - hs) ** 2), "Eq. 15"
    elif case == "iii":
        a_, b_, eq = math.sqrt(r * r - (r - ks) ** 2), r, "Eq. 16"
    else:
        a_, b_ = _vertex_contact_offsets(hs, ks, r)
        eq = "Eq. 17"
    bound = 2 * math.hypot(a_ + p.t3 / 2, b_ + p.t4 / 2)
    return bound, eq, {"a'": a_, "b'": b_}


def cross_conditions(p: CrossParameters) -> ConditionRanges:
    """The closed-form ranges of ``d_mn`` (mm) for the cross-shaped object.

    Rigid-part caging: ``no_interference_bound <= d_mn < closed_region_bound``
    (Eqs. 11-13 and 20; Eq. 21 for the paper's object). Soft-part deformation:
    ``d_mn < soft_deformation_bound`` (Eqs. 14-17; Eq. 22). The grasp range is
    their intersection.

    Examples
    --------
    The paper's experiment (Eqs. 18-22):

    >>> p = CrossParameters(r=7, W1=79.2, W2=79.2, t1=15.8, t2=15.8,
    ...                     W3=99.7, W4=100.4, t3=35.6, t4=38.2)
    >>> cross_conditions(p).grasp.describe("d_mn")
    '42.1 <= d_mn < 66.1'
    """
    upper, upper_eq, upper_terms = closed_region_bound(p)
    lower, lower_eq = no_interference_bound(p)
    soft, soft_eq, soft_terms = soft_deformation_bound(p)
    rigid = Interval(
        lower=lower,
        lower_inclusive=True,
        upper=upper,
        upper_inclusive=False,
        lower_binding=lower_eq,
        upper_binding=upper_eq,
    )
    notes = (
        f"closed-region formation case ({closed_region_case(p)}), {upper_eq}: "
        + ", ".join(f"{k} = {fixed(v)} mm" for k, v in upper_terms.items()),
        f"soft-part deformation case ({soft_deformation_case(p)}), {soft_eq}: "
        + ", ".join(f"{k} = {fixed(v)} mm" for k, v in soft_terms.items()),
    ) + (("arms swapped so that W1 - t1 <= W2 - t2 (object turned 90 degrees)",) if p.swapped else ())
    return ConditionRanges(
        parameter="d_mn",
        rigid_caging=rigid,
        soft_deformation=Interval.below(soft, soft_eq),
        notes=notes,
    )
