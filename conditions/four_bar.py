"""Four-bar closed loop, two disc fingers with soft layers (Eqs. 23-25, Appendix A).

Geometry (Fig. 11 of the paper, as decoded here): a rhombus
of four rigid links, length ``a`` between joint centres and thickness ``2t``,
surrounds two disc fingers at ``(+-b, 0)``; ``d_mn = 2b``. Each finger has a
rigid core of radius ``r_rigid`` inside a soft layer of radius ``r_soft``.
All lengths are in mm, angles in radians unless a name or note says degrees.

The loop surrounds the fingers, so closed-region formation holds by topology.
Stretched by the fingers, the loop opens until a link is tangent to a finger
disc of radius ``r``; the largest half distance reachable is Eq. 44,
``b(alpha) = a cos(alpha) - (r + t)/sin(alpha)``, maximised at the root of
Eq. 46, ``sin^3(alpha)/cos(alpha) = (r + t)/a``.

Erratum: the closed form printed as Eqs. 24/49 (``b = aY - r/X`` with the X, Y,
L, M expressions) does not reproduce the paper's own numbers (Eq. 25); see
:func:`eq24_printed`. :func:`eq24_corrected` is our correction of it, checked
against the root of Eq. 46.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from conditions.interval import ConditionRanges, Interval, check_length, fixed

__all__ = [
    "FourBarParameters",
    "half_distance",
    "critical_alpha",
    "critical_half_distance",
    "eq24_printed",
    "eq24_corrected",
    "four_bar_conditions",
]

ERRATUM = (
    "Erratum: Eqs. 24/49 as printed (b = aY - r/X) do not reproduce Eq. 25; we use the root "
    "of Eq. 46 in Eq. 44, b = a cos(alpha*) - (r+t)/sin(alpha*). The printed X, Y match "
    "sin(alpha*), cos(alpha*) with -M instead of +M under Y's root and X multiplied by 6."
)


@dataclass(frozen=True)
class FourBarParameters:
    """Measurements of the four-bar loop and the fingers (Fig. 11), mm.

    Parameters
    ----------
    a : float
        Link length between joint centres, mm.
    t : float
        Half the link thickness (the links are ``2t`` thick), mm.
    r_rigid : float
        Radius of the rigid part of each finger, mm.
    r_soft : float
        Radius of the soft part of each finger, mm; must be ``>= r_rigid``.

    Raises
    ------
    ValueError
        Naming the parameter, when a length is not finite and > 0, or when
        ``r_soft < r_rigid``.
    """

    a: float
    t: float
    r_rigid: float
    r_soft: float

    def __post_init__(self):
        for name in ("a", "t", "r_rigid", "r_soft"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        if self.r_soft < self.r_rigid:
            raise ValueError(
                f"r_soft must be >= r_rigid (the soft layer surrounds the rigid part), "
                f"got r_soft={self.r_soft}, r_rigid={self.r_rigid} mm"
            )


def _check(a: float, t: float, r: float) -> tuple[float, float, float]:
    # t may be 0 (a link of no thickness) in the free functions.
    return check_length("a", a), check_length("t", t, allow_zero=True), check_length("r", r)


def half_distance(alpha: float, a: float, t: float, r: float) -> float:
    """Finger half distance ``b`` at which the link touches the finger, Eq. 44.

    Parameters
    ----------
    alpha : float
        Angle between the x-axis and the link, radians, in ``(0, pi/2)``.
    a, t, r : float
        Link length, half link thickness and finger radius, mm.

    Returns
    -------
    float
        ``b = a cos(alpha) - (r + t)/sin(alpha)``, mm.
    """
    return a * math.cos(alpha) - (r + t) / math.sin(alpha)


def critical_alpha(a: float, t: float, r: float) -> float:
    """Link angle of the critical state, the root of Eq. 46, radians.

    Solves ``sin^3(alpha)/cos(alpha) = (r + t)/a`` on ``(0, pi/2)``, where the
    left side increases from 0 to infinity, so the root is unique. It is the
    stationary point (a maximum) of Eq. 44 (Eq. 45 set to zero).

    Parameters
    ----------
    a : float
        Link length between joint centres, mm (> 0).
    t : float
        Half the link thickness, mm (>= 0).
    r : float
        Finger radius (rigid or soft part), mm (> 0).

    Returns
    -------
    float
        ``alpha*`` in radians, ``0 < alpha* < pi/2``.
    """
    a, t, r = _check(a, t, r)
    k = (r + t) / a
    # Eq. 46 multiplied by cos(alpha): continuous and increasing on [0, pi/2], -k at 0 and 1 at pi/2, so
    # bisection brackets its one root without a pole (to the last bit: no scipy needed at start-up).
    lo, hi = 0.0, math.pi / 2
    while True:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            return mid
        if math.sin(mid) ** 3 - k * math.cos(mid) < 0:
            lo = mid
        else:
            hi = mid


def critical_half_distance(a: float, t: float, r: float) -> float:
    """Largest finger half distance before the link touches the finger, mm.

    Eq. 44 evaluated at the root of Eq. 46: ``b = a cos(alpha*) - (r+t)/sin(alpha*)``.
    With ``r = r_rigid`` it is ``b_rigid_critical``, with ``r = r_soft``
    ``b_soft_critical`` (Eq. 24, corrected; see the module erratum).

    Parameters
    ----------
    a, t, r : float
        Link length, half link thickness and finger radius, mm.

    Returns
    -------
    float
        ``b`` in mm, > 0.

    Raises
    ------
    ValueError
        When ``b <= 0``: the loop is too short to surround a finger of radius
        ``r`` even at the hand centre.
    """
    a, t, r = _check(a, t, r)
    b = half_distance(critical_alpha(a, t, r), a, t, r)
    if b <= 0:
        raise ValueError(
            f"loop too short: a={a}, t={t} mm cannot surround a finger of radius r={r} mm "
            f"(critical half distance b={b:.6g} mm <= 0; need a larger a or a smaller r + t)"
        )
    return b


def _eq24_LM(a: float, t: float, r: float) -> tuple[float, float]:
    L = (r + t) ** 2 * (math.sqrt(3) * math.sqrt(27 * a**2 + 4 * r**2 + 8 * r * t + 4 * t**2) - 9 * a)
    M = 12 ** (2 / 3) * (r + t) ** 2
    return L, M


def _eq24_XY(a: float, L: float, M: float, sign_m: float, x_factor: float) -> tuple[float, float]:
    den_y = 6 * a * L ** (1 / 3)
    num_y = sign_m * M + 12 ** (1 / 3) * L ** (2 / 3) + 6 * a * L ** (1 / 3)
    Y = math.sqrt(num_y / den_y) if den_y > 0 and num_y / den_y >= 0 else math.nan
    den_x = 12 ** (1 / 3) * M - 12 ** (2 / 3) * L ** (2 / 3)
    X = x_factor * M**0.5 * L ** (1 / 3) / den_x * Y if den_x != 0 else math.nan
    return X, Y


def eq24_printed(a: float, t: float, r: float) -> tuple[float, float, float]:
    """The closed form of Eqs. 24/49 exactly as printed, ``(X, Y, b)``.

    ``L = (r+t)^2 (sqrt(3) sqrt(27a^2 + 4r^2 + 8rt + 4t^2) - 9a)``,
    ``M = 12^(2/3) (r+t)^2``,
    ``Y = sqrt((M + 12^(1/3) L^(2/3) + 6a L^(1/3)) / (6a L^(1/3)))``,
    ``X = M^(1/2) L^(1/3) / (12^(1/3) M - 12^(2/3) L^(2/3)) * Y``,
    ``b = aY - r/X``.

    This is an erratum kept for the record: it does NOT reproduce the paper's
    own Eq. 25 (81.9 < d_mn <= 95.6 mm for a = 79.9, t = 3.7, r = 10.5 / 7 mm);
    as printed ``Y > 1``, so it cannot be ``cos(alpha)``, and ``r/X`` should
    read ``(r+t)/X`` as in Eq. 44. Use :func:`critical_half_distance`.

    Parameters
    ----------
    a, t, r : float
        Link length, half link thickness and finger radius, mm.

    Returns
    -------
    X, Y : float
        Dimensionless; NaN where the printed formula has no real value.
    b : float
        mm; NaN where X or Y is NaN.
    """
    a, t, r = _check(a, t, r)
    L, M = _eq24_LM(a, t, r)
    X, Y = _eq24_XY(a, L, M, +1.0, 1.0)
    b = a * Y - r / X if math.isfinite(X) and math.isfinite(Y) and X != 0 else math.nan
    return float(X), float(Y), float(b)


def eq24_corrected(a: float, t: float, r: float) -> tuple[float, float, float]:
    """Our correction of Eqs. 24/49, ``(X, Y, b)`` with ``X = sin(alpha*)``, ``Y = cos(alpha*)``.

    The printed form (:func:`eq24_printed`) with two changes: ``-M`` instead
    of ``+M`` under Y's square root, and X multiplied by 6:

    ``Y = sqrt((-M + 12^(1/3) L^(2/3) + 6a L^(1/3)) / (6a L^(1/3)))``,
    ``X = 6 M^(1/2) L^(1/3) / (12^(1/3) M - 12^(2/3) L^(2/3)) * Y``,
    ``b = aY - (r+t)/X`` (Eq. 44).

    This is our correction, not the paper's text. Checked numerically against
    the root of Eq. 46 (:func:`critical_alpha`) for a in [20, 200] mm and
    r + t in [1, 0.6 a] mm: X, Y agree with sin, cos of the root to ~1e-11
    and b to ~1e-9 mm. For extreme ratios ((r+t)/a below ~1e-4 or above ~1e2)
    the formula loses digits to cancellation; prefer
    :func:`critical_half_distance`.

    Parameters
    ----------
    a, t, r : float
        Link length, half link thickness and finger radius, mm.

    Returns
    -------
    X, Y : float
        ``sin(alpha*)`` and ``cos(alpha*)`` (dimensionless).
    b : float
        Critical half distance, mm (may be <= 0: no check here).
    """
    a, t, r = _check(a, t, r)
    L, M = _eq24_LM(a, t, r)
    X, Y = _eq24_XY(a, L, M, -1.0, 6.0)
    b = a * Y - (r + t) / X if math.isfinite(X) and math.isfinite(Y) and X != 0 else math.nan
    return float(X), float(Y), float(b)


def four_bar_conditions(params: FourBarParameters) -> ConditionRanges:
    """Closed-form ranges of ``d_mn`` (mm) for the four-bar loop, Eq. 23.

    ``2 b_soft_critical < d_mn <= 2 b_rigid_critical`` with each ``b`` from
    Eqs. 44-46 (:func:`critical_half_distance`).

    Parameters
    ----------
    params : FourBarParameters
        Loop and finger measurements, mm.

    Returns
    -------
    ConditionRanges
        ``rigid_caging``: ``d_mn <= 2 b_rigid_critical``. Closed-region
        formation holds by topology (the loop surrounds the fingers); the upper
        end is where the rigid fingers still fit inside the loop without
        interference. ``soft_deformation``: ``d_mn > 2 b_soft_critical``.

    Raises
    ------
    ValueError
        When the loop is too short for the soft (or rigid) finger radius.
    """
    p = params
    alpha_rigid = critical_alpha(p.a, p.t, p.r_rigid)
    alpha_soft = critical_alpha(p.a, p.t, p.r_soft)
    b_rigid = critical_half_distance(p.a, p.t, p.r_rigid)
    b_soft = critical_half_distance(p.a, p.t, p.r_soft)
    notes = (
        f"alpha*_rigid = {fixed(math.degrees(alpha_rigid))} deg (root of Eq. 46, r = r_rigid)",
        f"alpha*_soft = {fixed(math.degrees(alpha_soft))} deg (root of Eq. 46, r = r_soft)",
        f"b_rigid_critical = {fixed(b_rigid)} mm (Eq. 44)",
        f"b_soft_critical = {fixed(b_soft)} mm (Eq. 44)",
        ERRATUM,
    )
    return ConditionRanges(
        parameter="d_mn",
        rigid_caging=Interval.below(2 * b_rigid, "Eq. 23 (b_rigid_critical, Eqs. 44-46)", inclusive=True),
        soft_deformation=Interval.above(2 * b_soft, "Eq. 23 (b_soft_critical, Eqs. 44-46)", inclusive=False),
        notes=notes,
    )
