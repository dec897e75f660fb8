"""A strap (the paper's infinite-bar closed loop) around a two-fingered hand with soft layers.

The paper names the strap without conditions; these are ours, derived as the
limit of the four-bar loop (Eqs. 23-25) with ever more links. A strap is an
inextensible closed band whose centre line has length ``l`` and whose
thickness is ``2t`` (mm), around two disc fingers of rigid radius ``r_rigid``
and soft radius ``r_soft`` at centre distance ``d_mn`` (mm).

Derivation
----------
The band keeps its inner face outside a finger of radius ``r`` exactly when
its centre line stays outside the finger inflated by ``t``, a disc of radius
``r + t``. The shortest closed curve around two discs of radius ``rho`` whose
centres are ``d`` apart is the boundary of their convex hull, of length
``2 d + 2 pi rho``; a flexible band of length ``l`` can take any shape of that
length, so it can surround both discs without touching them iff
``l >= 2 d + 2 pi rho``. Hence:

- rigid-part caging (the band around both rigid fingers, which it cannot leave
  by topology, as for the four-bar loop):
  ``d_mn <= (l - 2 pi (r_rigid + t)) / 2``;
- soft-part deformation (the band cannot avoid the soft layers):
  ``d_mn > (l - 2 pi (r_soft + t)) / 2``.

Both are exact for this model (not only sufficient): at the critical openings
the band is taut along the convex hull.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from conditions.interval import ConditionRanges, Interval, check_length, fixed

__all__ = ["StrapParameters", "hull_length", "critical_opening", "strap_conditions"]


@dataclass(frozen=True)
class StrapParameters:
    """A strap and the fingers it goes around, mm.

    Parameters
    ----------
    l : float
        Length of the band's centre line, mm.
    t : float
        Half the band's thickness, mm.
    r_rigid, r_soft : float
        Finger radii, rigid and with the soft layer, mm (``r_soft >= r_rigid``).
    """

    l: float  # noqa: E741 - the paper's name
    t: float
    r_rigid: float
    r_soft: float

    def __post_init__(self):
        for name in ("l", "t", "r_rigid", "r_soft"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        if self.r_soft < self.r_rigid:
            raise ValueError(f"r_soft must be >= r_rigid, got r_soft={self.r_soft}, r_rigid={self.r_rigid} mm")
        if self.l <= 2 * math.pi * (self.r_soft + self.t):
            raise ValueError(
                f"l must exceed 2 pi (r_soft + t) = {fixed(2 * math.pi * (self.r_soft + self.t))} mm for the strap "
                f"to go around even one soft finger, got l={self.l} mm"
            )


def hull_length(d: float, rho: float) -> float:
    """Perimeter (mm) of the convex hull of two discs of radius ``rho`` with centres ``d`` apart (mm)."""
    return 2 * d + 2 * math.pi * rho


def critical_opening(l: float, t: float, r: float) -> float:  # noqa: E741 - the paper's l
    """Largest ``d_mn`` (mm) at which a band of centre-line length ``l`` clears fingers of radius ``r``."""
    return (l - 2 * math.pi * (r + t)) / 2


def strap_conditions(p: StrapParameters) -> ConditionRanges:
    """Ranges of ``d_mn`` (mm): rigid caging ``d_mn <= d_rigid``, soft deformation ``d_mn > d_soft``.

    Examples
    --------
    >>> r = strap_conditions(StrapParameters(l=300, t=2, r_rigid=7, r_soft=10))
    >>> r.grasp.describe("d_mn")
    '112.3 < d_mn <= 121.7'
    """
    d_rigid = critical_opening(p.l, p.t, p.r_rigid)
    d_soft = critical_opening(p.l, p.t, p.r_soft)
    return ConditionRanges(
        parameter="d_mn",
        rigid_caging=Interval.below(d_rigid, "strap: l = 2 d + 2 pi (r_rigid + t)", inclusive=True),
        soft_deformation=Interval.above(d_soft, "strap: l = 2 d + 2 pi (r_soft + t)"),
        notes=(
            f"rigid critical opening {fixed(d_rigid)} mm, soft critical opening {fixed(d_soft)} mm "
            "(convex hull of the fingers inflated by t; our derivation, the paper gives no condition)",
        ),
    )
