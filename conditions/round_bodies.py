"""Spheres and cylinders on a string, parallel gripper: our closed forms (not the paper's), mm.

The paper names spheres and cylinders on a string (Sect. "Two rigid bodies
connected with a string") but gives conditions only for cuboids. We derive
them from the same jaw window (``cspace.jaws``: the box ``|x| <= T + d/2,
0 <= y <= L`` with the tip gap ``|x| <= d/2`` open below it, ``d = d_tip``) and
the paper's string conditions, Eq. 26 (``d_tip < 2 r_string``) and Eq. 38
(``d_soft = d_tip - soft_offset < 2 r_string``).

Disc of diameter ``D`` (a sphere's cross-section, a cylinder's end). It fits
into ``W`` exactly when (derivation; by symmetry the best centre is ``x = 0``):

- it fits into the gap, ``D <= d``; or
- its centre ``y_c`` is in ``[0, L - D/2]`` (then its widest row lies in the
  box, so ``D <= 2T + d``) and the chord where it crosses the tips,
  ``2 sqrt(R^2 - y_c^2)`` for ``y_c < R = D/2``, is at most ``d`` (the part
  below ``y = 0`` is a cap no wider than that chord). The chord is least for
  the highest centre ``y_c = L - R``, which exists when ``D <= 2L``; it
  vanishes when ``D <= L`` (the disc fits into the box), and otherwise
  ``R^2 - (L - R)^2 <= d^2/4`` reads ``d >= 2 sqrt(L (D - L))``.

So the disc is held (cannot pass) exactly when ``d_tip`` is below

    ``D - 2T``                                   if ``D <= L``,
    ``min(D, max(D - 2T, 2 sqrt(L (D - L))))``   if ``L < D <= 2L``,
    ``D``                                        if ``D > 2L``.

This is exact under the window model (the numeric verifier's tests check it).
A sphere of diameter ``D`` passes exactly when its disc does (every slice is a
smaller concentric disc). A cylinder of diameter ``D`` and length ``l`` passes
when its end disc or its side rectangle ``D x l`` does; for the rectangle we
use the paper's cuboid terms (Eqs. 27, 28, 32, 36 with ``a, b`` the sorted
``D, l``), which are sufficient, not exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from conditions.interval import ConditionRanges, Interval, check_length, fixed
from conditions.string_bodies import (
    CuboidStringParameters,
    diagonal_bound,
    lateral_bound,
    longitudinal_bound,
    tip_gap_bound,
)

__all__ = [
    "SphereStringParameters",
    "CylinderStringParameters",
    "disc_bound",
    "disc_bound_case",
    "sphere_string_conditions",
    "cylinder_string_conditions",
    "round_body_conditions",
    "closed_form_body_bound",
]


@dataclass(frozen=True)
class SphereStringParameters:
    """Two spheres on a string, parallel gripper (mm).

    Parameters
    ----------
    D : float
        Sphere diameter, mm.
    r_string, L, T : float
        String radius, jaw side length, jaw tip length (mm), as for the cuboids (Fig. 15).
    soft_offset : float
        ``d_soft = d_tip - soft_offset`` (mm, >= 0).
    r_rigid : float, default 7.0
        Rigid jaw link radius, mm (documented, not used).

    Raises
    ------
    ValueError
        Naming the parameter, when a length is not finite and > 0 (``soft_offset``: >= 0).
    """

    D: float
    r_string: float
    L: float
    T: float
    soft_offset: float = 0.0
    r_rigid: float = 7.0

    def __post_init__(self):
        for name in ("D", "r_string", "L", "T", "r_rigid"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        object.__setattr__(self, "soft_offset", check_length("soft_offset", self.soft_offset, allow_zero=True))


@dataclass(frozen=True)
class CylinderStringParameters:
    """Two cylinders on a string, parallel gripper (mm).

    Parameters
    ----------
    D : float
        Cylinder diameter, mm.
    length : float
        Cylinder length, mm.
    r_string, L, T, soft_offset, r_rigid : float
        As for :class:`SphereStringParameters`.

    Raises
    ------
    ValueError
        Naming the parameter, when a length is not finite and > 0 (``soft_offset``: >= 0).
    """

    D: float
    length: float
    r_string: float
    L: float
    T: float
    soft_offset: float = 0.0
    r_rigid: float = 7.0

    def __post_init__(self):
        for name in ("D", "length", "r_string", "L", "T", "r_rigid"):
            object.__setattr__(self, name, check_length(name, getattr(self, name)))
        object.__setattr__(self, "soft_offset", check_length("soft_offset", self.soft_offset, allow_zero=True))

    def side(self) -> CuboidStringParameters:
        """The side rectangle ``D x length`` as the paper's cuboid parameters (``c`` = the larger side)."""
        return CuboidStringParameters(
            a=self.D,
            b=self.length,
            c=max(self.D, self.length),
            r_string=self.r_string,
            L=self.L,
            T=self.T,
            soft_offset=self.soft_offset,
            r_rigid=self.r_rigid,
        )


def disc_bound_case(D: float, L: float, T: float) -> tuple[float, str]:
    """Exact threshold of a disc of diameter ``D`` in the jaw window, and which state binds (mm).

    Returns ``(bound, state)``: the disc is held exactly when ``d_tip < bound``;
    ``state`` is ``"box"`` (it slips through the box, ``D - 2T``), ``"tip gap
    dip"`` (its lower cap hangs through the gap, ``2 sqrt(L (D - L))``) or
    ``"tip gap"`` (it falls through the gap, ``D``). Module docstring for the derivation.

    Examples
    --------
    >>> disc_bound_case(30.0, 30.7, 12.0)
    (6.0, 'box')
    >>> round(disc_bound_case(36.0, 30.7, 20.0)[0], 4), disc_bound_case(36.0, 30.7, 20.0)[1]
    (25.5116, 'tip gap dip')
    >>> disc_bound_case(70.0, 30.7, 20.0)
    (70.0, 'tip gap')
    """
    D, L, T = check_length("D", D), check_length("L", L), check_length("T", T)
    if D <= L:
        return D - 2 * T, "box"
    if D <= 2 * L:
        dip = 2 * math.sqrt(L * (D - L))
        need = max(D - 2 * T, dip)
        if need >= D:
            return D, "tip gap"
        return need, ("tip gap dip" if dip >= D - 2 * T else "box")
    return D, "tip gap"


def disc_bound(D: float, L: float, T: float) -> float:
    """The disc's threshold of :func:`disc_bound_case` (mm)."""
    return disc_bound_case(D, L, T)[0]


def _ranges(body_terms, r_string, soft_offset, notes) -> ConditionRanges:
    rigid = Interval.below(2 * r_string, "Eq. 26")
    for name, value in body_terms:
        if math.isfinite(value):
            rigid = rigid.intersect(Interval.below(value, name))
    soft_upper = 2 * r_string + soft_offset
    notes = tuple(notes) + (
        f"Eq. 26: d_tip < {fixed(2 * r_string)} mm",
        f"Eq. 38: d_tip < {fixed(soft_upper)} mm (d_soft = d_tip - {soft_offset} mm)",
    )
    return ConditionRanges(
        parameter="d_tip",
        rigid_caging=rigid,
        soft_deformation=Interval.below(soft_upper, "Eq. 38 (d_soft = d_tip - offset)"),
        notes=notes,
    )


def sphere_string_conditions(p: SphereStringParameters) -> ConditionRanges:
    """Closed-form ranges of ``d_tip`` (mm) for two spheres on a string.

    ``rigid_caging``: the disc bound (exact under the window model) and Eq. 26;
    ``soft_deformation``: Eq. 38.
    """
    bound, state = disc_bound_case(p.D, p.L, p.T)
    return _ranges(
        [(f"disc ({state})", bound)],
        p.r_string,
        p.soft_offset,
        [f"sphere disc D = {p.D} mm: held iff d_tip < {fixed(bound)} mm ({state}; exact in the window model)"],
    )


def cylinder_string_conditions(p: CylinderStringParameters) -> ConditionRanges:
    """Closed-form ranges of ``d_tip`` (mm) for two cylinders on a string.

    ``rigid_caging``: the end disc's bound (exact), the side rectangle's
    paper terms (Eqs. 27, 28, 32, 36 for the ``D x length`` rectangle;
    sufficient) and Eq. 26; ``soft_deformation``: Eq. 38.
    """
    bound, state = disc_bound_case(p.D, p.L, p.T)
    side = p.side()
    terms = [
        (f"end disc ({state})", bound),
        ("side Eq. 27", longitudinal_bound(side)),
        ("side Eq. 28", lateral_bound(side)),
        ("side Eq. 32", diagonal_bound(side)),
        ("side Eq. 36", tip_gap_bound(side)),
    ]
    notes = [f"end disc D = {p.D} mm: held iff d_tip < {fixed(bound)} mm ({state}; exact in the window model)"]
    notes += [
        f"{name}: d_tip < {fixed(v)} mm" if math.isfinite(v) else f"{name}: satisfied ('or' branch)"
        for name, v in terms[1:]
    ]
    return _ranges(terms, p.r_string, p.soft_offset, notes)


def round_body_conditions(params: SphereStringParameters | CylinderStringParameters) -> ConditionRanges:
    """Closed-form ranges of d_tip (mm) of a :class:`SphereStringParameters` or :class:`CylinderStringParameters`."""
    if isinstance(params, CylinderStringParameters):
        return cylinder_string_conditions(params)
    return sphere_string_conditions(params)


def closed_form_body_bound(params) -> tuple[float, str]:
    """The closed form's bound for the body alone (Eq. 37 without Eq. 26): ``(bound mm, binding term)``.

    Cuboids: the least of Eqs. 27, 28, 32, 36; spheres: our disc bound;
    cylinders: the least of the end disc's bound and the side rectangle's Eqs. 27, 28, 32, 36.
    ``(inf, "")`` when no term binds.

    Parameters
    ----------
    params : CuboidStringParameters, SphereStringParameters or CylinderStringParameters
        The body and the gripper, mm.
    """

    def cuboid_terms(p, prefix=""):
        return [
            (f"{prefix}Eq. 27", longitudinal_bound(p)),
            (f"{prefix}Eq. 28", lateral_bound(p)),
            (f"{prefix}Eq. 32", diagonal_bound(p)),
            (f"{prefix}Eq. 36", tip_gap_bound(p)),
        ]

    if isinstance(params, CuboidStringParameters):
        terms = cuboid_terms(params)
    elif isinstance(params, SphereStringParameters):
        bound, state = disc_bound_case(params.D, params.L, params.T)
        terms = [(f"disc ({state})", bound)]
    elif isinstance(params, CylinderStringParameters):
        bound, state = disc_bound_case(params.D, params.L, params.T)
        terms = [(f"end disc ({state})", bound)] + cuboid_terms(params.side(), "side ")
    else:
        raise ValueError(f"not a bodies-on-a-string parameter set: {type(params).__name__}")
    best = min(terms, key=lambda t: t[1])
    return (best[1], best[0]) if math.isfinite(best[1]) else (math.inf, "")
