"""Intervals of a swept hand parameter, with the equation that binds each end.

Every closed-form condition of the paper is, for the swept hand parameter
(``d_mn`` or ``d_tip``, in mm), an interval: ``lower < d < upper`` with each
end either strict or inclusive. :class:`Interval` records the ends, whether
each is inclusive, and the equation that produced it, so that a report can say
*why* a range ends where it does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Interval", "ConditionRanges", "fixed"]


def fixed(value: float, digits: int = 4) -> str:
    """``value`` with ``digits`` decimals, or in scientific notation when that would print too many digits.

    >>> fixed(66.07734), fixed(1e300), fixed(-2.5e-9)
    ('66.0773', '1e+300', '-0.0000')
    """
    return f"{value:.{digits}f}" if not math.isfinite(value) or abs(value) < 1e9 else f"{value:.{digits + 2}g}"


@dataclass(frozen=True)
class Interval:
    """An interval of the swept hand parameter, in mm.

    Parameters
    ----------
    lower, upper : float or None
        Ends of the interval in mm; ``None`` means unbounded on that side.
    lower_inclusive, upper_inclusive : bool
        Whether the end value itself belongs to the interval.
    lower_binding, upper_binding : str or None
        The paper's equation that sets this end (for example ``"Eq. 20"``).
    """

    lower: float | None = None
    lower_inclusive: bool = False
    upper: float | None = None
    upper_inclusive: bool = False
    lower_binding: str | None = None
    upper_binding: str | None = None

    @classmethod
    def below(cls, upper: float, binding: str, *, inclusive: bool = False) -> Interval:
        """Return ``d < upper`` (or ``d <= upper`` when ``inclusive``)."""
        return cls(upper=float(upper), upper_inclusive=inclusive, upper_binding=binding)

    @classmethod
    def above(cls, lower: float, binding: str, *, inclusive: bool = False) -> Interval:
        """Return ``d > lower`` (or ``d >= lower`` when ``inclusive``)."""
        return cls(lower=float(lower), lower_inclusive=inclusive, lower_binding=binding)

    @property
    def is_empty(self) -> bool:
        """True when no value of the parameter satisfies the interval."""
        if self.lower is None or self.upper is None:
            return False
        if self.lower < self.upper:
            return False
        if self.lower == self.upper:
            return not (self.lower_inclusive and self.upper_inclusive)
        return True

    def contains(self, d: float) -> bool:
        """Whether the hand parameter ``d`` (mm) satisfies the interval."""
        if self.lower is not None:
            if d < self.lower or (d == self.lower and not self.lower_inclusive):
                return False
        if self.upper is not None:
            if d > self.upper or (d == self.upper and not self.upper_inclusive):
                return False
        return True

    def intersect(self, other: Interval) -> Interval:
        """Intersection of two intervals; the tighter end (and its binding) wins.

        At equal end values the strict end wins, and the bindings of both are kept.
        """
        lower, lower_inc, lower_bind = _tighter(
            (self.lower, self.lower_inclusive, self.lower_binding),
            (other.lower, other.lower_inclusive, other.lower_binding),
            tighter_is_larger=True,
        )
        upper, upper_inc, upper_bind = _tighter(
            (self.upper, self.upper_inclusive, self.upper_binding),
            (other.upper, other.upper_inclusive, other.upper_binding),
            tighter_is_larger=False,
        )
        return Interval(lower, lower_inc, upper, upper_inc, lower_bind, upper_bind)

    def to_dict(self) -> dict:
        """The JSON form: ``lower``, ``lower_inclusive``, ``upper``, ``upper_inclusive``, ``binding``."""
        return {
            "lower": self.lower,
            "lower_inclusive": self.lower_inclusive,
            "upper": self.upper,
            "upper_inclusive": self.upper_inclusive,
            "binding": {"lower": self.lower_binding, "upper": self.upper_binding},
            "empty": self.is_empty,
        }

    def describe(self, name: str = "d", *, digits: int = 1) -> str:
        """Human-readable form such as ``42.1 <= d_mn < 66.1``."""
        if self.is_empty:
            return f"no {name} (empty)"
        parts = []
        if self.lower is not None:
            parts.append(f"{fixed(self.lower, digits)} {'<=' if self.lower_inclusive else '<'} ")
        parts.append(name)
        if self.upper is not None:
            parts.append(f" {'<=' if self.upper_inclusive else '<'} {fixed(self.upper, digits)}")
        if self.lower is None and self.upper is None:
            parts.append(" unrestricted")
        return "".join(parts)


def _within(iv: Interval, minimum: float) -> Interval:
    """``iv``, or an explicitly empty interval when no value ``>= minimum`` satisfies it.

    >>> _within(Interval.below(-10.3, "Eq. 26"), 0.0).is_empty, _within(Interval.below(4.0, "Eq. 26"), 0.0).lower
    (True, None)
    """
    if iv.upper is None or iv.is_empty:
        return iv
    if iv.upper > minimum or (iv.upper == minimum and iv.upper_inclusive):
        return iv
    return Interval(
        lower=minimum,
        lower_inclusive=True,
        upper=iv.upper,
        upper_inclusive=False,
        lower_binding=iv.lower_binding or "a distance is >= 0",
        upper_binding=iv.upper_binding,
    )


def _tighter(a, b, *, tighter_is_larger):
    (va, ia, ba), (vb, ib, bb) = a, b
    if va is None:
        return vb, ib, bb
    if vb is None:
        return va, ia, ba
    if va == vb:
        binding = ba if ba == bb or bb is None else (bb if ba is None else f"{ba}, {bb}")
        return va, ia and ib, binding
    if (va > vb) == tighter_is_larger:
        return va, ia, ba
    return vb, ib, bb


@dataclass(frozen=True)
class ConditionRanges:
    """The closed-form ranges of one scenario for its swept hand parameter.

    Parameters
    ----------
    parameter : str
        Name of the swept hand parameter (``"d_mn"`` or ``"d_tip"``), in mm.
    rigid_caging : Interval
        Values where the rigid-part caging condition holds (Eqs. 7-9).
    soft_deformation : Interval
        Values where the soft-part deformation condition holds (Eq. 10).
    notes : tuple of str
        Which case branches were selected, intermediate quantities, errata.
    """

    parameter: str
    rigid_caging: Interval
    soft_deformation: Interval
    notes: tuple[str, ...] = ()
    #: The least value the parameter takes (a distance: 0 mm): a range wholly below it is empty.
    minimum: float = 0.0

    def __post_init__(self):
        for name in ("rigid_caging", "soft_deformation"):
            object.__setattr__(self, name, _within(getattr(self, name), self.minimum))

    @property
    def grasp(self) -> Interval:
        """The caging-based grasp range: both conditions at once."""
        return self.rigid_caging.intersect(self.soft_deformation)

    def to_dict(self) -> dict:
        """The JSON form of the three ranges (unrounded values, ``None`` for no bound)."""
        return {
            "parameter": self.parameter,
            "unit": "mm",
            "rigid_caging": self.rigid_caging.to_dict(),
            "soft_deformation": self.soft_deformation.to_dict(),
            "grasp": self.grasp.to_dict(),
            "notes": list(self.notes),
        }


def check_length(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``value`` as float if it is a finite length in mm, else raise ``ValueError``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in mm, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        allowed = "finite and >= 0" if allow_zero else "finite and > 0"
        raise ValueError(f"{name} must be {allowed} (mm), got {value!r}")
    return v
