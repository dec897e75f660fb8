"""Two cuboids connected by a string, parallel gripper with soft parts (Eqs. 26-40, Appendix B).

Geometry (Figs. 15-17 of the paper, as decoded here): each
cuboid has sides ``a <= b <= c``; the string has radius ``r_string``. The jaws
have tip length ``T`` and side length ``L``; ``d_tip`` is the jaw tip distance
(the swept hand parameter) and ``d_soft`` the gap between the soft parts. The
``a x b`` cross-section must not pass the window of width ``2T + d_tip`` and
height ``L`` straight (Eq. 27), turned (Eq. 28) or tilted (Eqs. 29-32), nor dip
into the tip gap (Eqs. 33-36); the string must not pass the tip gap (Eq. 26).
All lengths are in mm, angles in radians.

Each ``*_bound`` function returns the upper bound on ``d_tip`` that the term
imposes (strict: ``d_tip < bound``), or ``math.inf`` when the term's "or"
alternative already holds. A bound may be negative (no ``d_tip`` satisfies it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from conditions.interval import ConditionRanges, Interval, check_length, fixed

__all__ = [
    "CuboidStringParameters",
    "string_bound",
    "longitudinal_bound",
    "lateral_bound",
    "diagonal_alpha",
    "diagonal_bound",
    "tip_gap_d1",
    "tip_gap_range",
    "tip_gap_minimum",
    "tip_gap_bound",
    "soft_bound",
    "cuboid_string_conditions",
]

_GRID = 4001  # grid points over the theta_1 range of Eq. 35


@dataclass(frozen=True)
class CuboidStringParameters:
    """Measurements of the cuboids, the string and the gripper (Fig. 15), mm.

    Parameters
    ----------
    a, b, c : float
        Sides of each cuboid, mm. The paper assumes ``a <= b <= c`` and notes
        the sides can be exchanged, so they are sorted here (any order is
        accepted and gives the same result).
    r_string : float
        String radius, mm.
    L : float
        Jaw side length, mm.
    T : float
        Jaw tip length, mm.
    soft_offset : float
        The gripper's relation ``d_soft = d_tip - soft_offset``, mm (4.8 mm in
        the paper's experiment); finite and >= 0.
    r_rigid : float, default 7.0
        Rigid jaw link radius, mm. Documented by the paper; not used by the
        closed forms.

    Raises
    ------
    ValueError
        Naming the parameter, when a length is not finite and > 0 (or, for
        ``soft_offset``, not finite and >= 0).
    """

    a: float
    b: float
    c: float
    r_string: float
    L: float
    T: float
    soft_offset: float
    r_rigid: float = 7.0

    def __post_init__(self):
        for name in ("a", "b", "c", "r_string", "L", "T", "r_rigid"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        object.__setattr__(self, "soft_offset", check_length("soft_offset", self.soft_offset, allow_zero=True))
        a, b, c = sorted((self.a, self.b, self.c))  # the paper's a <= b <= c
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "c", c)


def string_bound(p: CuboidStringParameters) -> float:
    """Eq. 26: the string cannot pass the tip gap, ``d_tip < 2 r_string`` (mm)."""
    return 2 * p.r_string


def longitudinal_bound(p: CuboidStringParameters) -> float:
    """Eq. 27: ``2T + d_tip < a`` or ``L < b``; returns ``a - 2T`` or inf when ``L < b`` (mm)."""
    return math.inf if p.L < p.b else p.a - 2 * p.T


def lateral_bound(p: CuboidStringParameters) -> float:
    """Eq. 28: ``2T + d_tip < b`` or ``L < a``; returns ``b - 2T`` or inf when ``L < a`` (mm)."""
    return math.inf if p.L < p.a else p.b - 2 * p.T


def _diagonal_applies(p: CuboidStringParameters) -> bool:
    # Eqs. 32 and 36 apply only when sqrt(a^2 + b^2) > L (Eq. 37's "or").
    return math.hypot(p.a, p.b) > p.L


def diagonal_alpha(p: CuboidStringParameters) -> float:
    """Tilt of the cross-section in the diagonal critical state, Eq. 29, radians.

    ``alpha = asin(L / sqrt(a^2 + b^2)) - atan(a / b)``; with it Eq. 30 gives
    ``2T + d_tip = a sin(alpha) + b cos(alpha)``.

    Raises
    ------
    ValueError
        When ``sqrt(a^2 + b^2) < L`` (no diagonal critical state).
    """
    h = math.hypot(p.a, p.b)
    if h < p.L:
        raise ValueError(f"Eq. 29 needs sqrt(a^2 + b^2) >= L, got {h} < L={p.L} mm")
    return math.asin(p.L / h) - math.atan(p.a / p.b)


def diagonal_bound(p: CuboidStringParameters) -> float:
    """Eq. 32 (Appendix B, Eq. 53): diagonal escape, mm.

    ``d_tip < (2abL + (b^2 - a^2) sqrt(a^2 + b^2 - L^2)) / (a^2 + b^2) - 2T``,
    or inf when ``sqrt(a^2 + b^2) <= L``.
    """
    if not _diagonal_applies(p):
        return math.inf
    a, b, L = p.a, p.b, p.L
    s = a * a + b * b
    return (2 * a * b * L + (b * b - a * a) * math.sqrt(s - L * L)) / s - 2 * p.T


def _ratio(num: float, den: float) -> float:
    # num/den with the limits at den == 0 (den -> 0+): +inf, 0 (0/0 limit, see
    # tip_gap_d1) or -inf.
    if den != 0.0:
        return num / den
    return math.inf if num > 0 else (-math.inf if num < 0 else 0.0)


def tip_gap_d1(theta1: float, p: CuboidStringParameters) -> float:
    """Larger projection ``d1(theta_1) = max{d11, d12}``, Eqs. 33-35, mm.

    ``d11 = min((b - L cos)/sin, a/cos)`` (Eq. 33), ``d12 = (a - L sin)/cos``
    (Eq. 34). At ``theta_1 = 0`` and ``pi/2`` the divisions are replaced by
    their limits: ``+-inf``, or 0 where the numerator vanishes too
    (``b = L`` at 0, ``a = L`` at ``pi/2``; both numerators vanish to second
    order, so the quotient tends to 0).

    Parameters
    ----------
    theta1 : float
        Tilt angle, radians, in ``[0, pi/2]``.
    p : CuboidStringParameters
    """
    if theta1 <= 0.0:
        s, c = 0.0, 1.0
    elif theta1 >= math.pi / 2:
        s, c = 1.0, 0.0
    else:
        s, c = math.sin(theta1), math.cos(theta1)
    d11 = min(_ratio(p.b - p.L * c, s), _ratio(p.a, c))
    d12 = _ratio(p.a - p.L * s, c)
    return max(d11, d12)


def tip_gap_range(p: CuboidStringParameters) -> tuple[float, float, int]:
    """The ``theta_1`` range of Eq. 35, ``(low, high, case)``, radians.

    Case 1 (``b > L, a > L``): ``[0, pi/2]``; case 2 (``b > L, a <= L``):
    ``[0, asin(a/L)]``; case 3 (``b <= L, a <= L``): ``[acos(b/L), asin(a/L)]``.
    (``b <= L < a`` cannot occur since ``a <= b``.)
    """
    if p.b > p.L and p.a > p.L:
        return 0.0, math.pi / 2, 1
    if p.b > p.L:
        return 0.0, math.asin(p.a / p.L), 2
    return math.acos(p.b / p.L), math.asin(p.a / p.L), 3


def tip_gap_minimum(p: CuboidStringParameters) -> tuple[float, float, int]:
    """Minimum of ``d1(theta_1)`` over the range of Eq. 35, for Eq. 36.

    A dense grid over the closed range (ends included), then a bounded
    ``minimize_scalar`` between the neighbours of the best grid point; the
    smaller of the two is returned.

    Returns
    -------
    d1_min : float
        mm; inf when ``sqrt(a^2 + b^2) <= L`` (Eq. 37's "or", no tip-gap state).
    theta1_min : float
        The minimising ``theta_1``, radians; NaN when ``d1_min`` is inf.
    range_case : int
        Which line of Eq. 35 selected the range: 1, 2 or 3.
    """
    lo, hi, case = tip_gap_range(p)
    if not _diagonal_applies(p):
        return math.inf, math.nan, case
    grid = [lo + (hi - lo) * i / (_GRID - 1) for i in range(_GRID - 1)] + [hi]
    values = [tip_gap_d1(th, p) for th in grid]
    i = min(range(_GRID), key=values.__getitem__)
    best_theta, best = grid[i], values[i]
    left, right = grid[max(i - 1, 0)], grid[min(i + 1, _GRID - 1)]
    if right > left:
        theta, value = _golden_minimum(lambda th: tip_gap_d1(th, p), left, right, 1e-12)
        if math.isfinite(value) and value < best:
            best_theta, best = theta, value
    return best, best_theta, case


def _golden_minimum(f, lo: float, hi: float, xtol: float) -> tuple[float, float]:
    """``(x, f(x))`` of a minimum of ``f`` on ``[lo, hi]`` by golden-section search, to ``xtol``.

    Pure Python (the closed forms load no scipy). ``f`` is unimodal on the bracket around the grid's
    best point that the caller gives, so the search converges to its minimum there.
    """
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    while b - a > xtol:
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (c, fc) if fc <= fd else (d, fd)


def tip_gap_bound(p: CuboidStringParameters) -> float:
    """Eq. 36: ``d_tip < min over theta_1 of d1(theta_1)`` (mm), or inf when ``sqrt(a^2+b^2) <= L``."""
    return tip_gap_minimum(p)[0]


def soft_bound(p: CuboidStringParameters) -> float:
    """Eq. 38 with ``d_soft = d_tip - soft_offset``: ``d_tip < 2 r_string + soft_offset`` (mm)."""
    return 2 * p.r_string + p.soft_offset


def cuboid_string_conditions(p: CuboidStringParameters) -> ConditionRanges:
    """Closed-form ranges of ``d_tip`` (mm) for two cuboids on a string, Eqs. 37-38.

    Parameters
    ----------
    p : CuboidStringParameters

    Returns
    -------
    ConditionRanges
        ``rigid_caging``: the intersection of ``d_tip < bound`` over every
        finite term of Eq. 37 (Eqs. 26, 27, 28, 32, 36), the binding naming
        the equation. ``soft_deformation``: ``d_tip < 2 r_string +
        soft_offset`` (Eq. 38).
    """
    d1_min, theta1_min, case = tip_gap_minimum(p)
    terms = (
        ("Eq. 26", string_bound(p)),
        ("Eq. 27", longitudinal_bound(p)),
        ("Eq. 28", lateral_bound(p)),
        ("Eq. 32", diagonal_bound(p)),
        ("Eq. 36", d1_min),
    )
    rigid = Interval()
    for name, value in terms:
        if math.isfinite(value):
            rigid = rigid.intersect(Interval.below(value, name))
    notes = tuple(
        f"{name}: d_tip < {fixed(value)} mm" if math.isfinite(value) else f"{name}: satisfied ('or' branch)"
        for name, value in terms
    ) + (
        f"Eq. 35 range case {case}"
        + (f", min d1 at theta_1 = {fixed(math.degrees(theta1_min), 3)} deg" if math.isfinite(theta1_min) else ""),
        f"Eq. 38: d_tip < {fixed(soft_bound(p))} mm (d_soft = d_tip - {p.soft_offset} mm)",
    )
    return ConditionRanges(
        parameter="d_tip",
        rigid_caging=rigid,
        soft_deformation=Interval.below(soft_bound(p), "Eq. 38 (d_soft = d_tip - offset)"),
        notes=notes,
    )
