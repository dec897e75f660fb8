"""The escape energy under gravity, certified both ways: one result type for every kind that has it.

The escape energy at a hand setting is the least, over all paths in ``C_free``
from q_obj to ``Q_dist``, of the highest potential energy on the path minus
that at q_obj (energy-bounded caging, Mahler et al., RA-L 2016, here with a soft
part and with proofs on both sides). A kind computes a lower bound ``E_lo`` (the
grasp holds against every disturbance that brings less energy: a proof) and an
upper bound ``E_hi`` with an escape path as witness (a disturbance of ``E_hi``
may suffice). Both are reported as energies (mJ) and as the height (mm) the
centre of mass must climb; a cage (Eqs. 7-9) has ``E_lo = E_hi = inf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from verify.verdicts import Witness

__all__ = ["EscapeEnergy"]


def _finite_or_none(v: float) -> float | None:
    return None if math.isinf(v) else float(v)


@dataclass
class EscapeEnergy:
    """Certified bounds on the escape energy at one hand setting (mm, degrees, g, mJ).

    Attributes
    ----------
    scenario : str
    d : float
        The hand parameter, mm.
    height_lower_mm, height_upper_mm : float
        Bounds on the height the centre of mass must climb above its height at q_obj, mm
        (``inf``: no escape, i.e. a cage, or none found among surely free cells).
    mass_g : float
    down : tuple of float
        The gravity direction (unit vector, where things fall).
    com : tuple of float
        The centre of mass in the object's frame, mm.
    q_obj_height_mm : float
        The centre of mass's height at q_obj, mm (``-down . position``).
    resolution : dict
        ``cell_mm``, ``cell_deg`` of the grid behind the bounds.
    reasons : dict
        ``lower``, ``upper``: what decided each bound.
    witness : Witness or None
        The escape path behind the upper bound (configurations ``x_mm, y_mm, theta_deg``).
    seconds : float
    target_mm : float
        The width (mm of climb) the refinement aimed at (``nan``: not refined).
    limited_by : str
        What stopped the refinement short of ``target_mm``: ``""`` (it was reached, or no refinement),
        ``"cell budget"``, ``"time limit"`` or ``"resolution"`` (the deciding cells are at the finest level).
    refinement : dict
        ``rounds``, ``split_cells``, ``finest_cell_mm``, ``finest_cell_deg``, ``seconds`` of the
        refinement, and ``whole_turn`` (the symmetric grid's classes repeated over 360 degrees); empty
        when not refined.
    """

    scenario: str
    d: float
    height_lower_mm: float
    height_upper_mm: float
    mass_g: float
    down: tuple
    com: tuple
    q_obj_height_mm: float
    resolution: dict
    reasons: dict
    witness: Witness | None = None
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)
    target_mm: float = math.nan
    limited_by: str = ""
    refinement: dict = field(default_factory=dict)

    @property
    def width_mm(self) -> float:
        """Upper minus lower bound on the climb, mm (``inf`` without an upper bound; 0 in a cage)."""
        if self.caged:
            return 0.0
        return self.height_upper_mm - self.height_lower_mm

    @property
    def energy_lower_mj(self) -> float:
        """The lower bound, mJ (``m g0 h``)."""
        from cspace.energy import energy_mj

        return energy_mj(self.mass_g, self.height_lower_mm)

    @property
    def energy_upper_mj(self) -> float:
        """The upper bound, mJ."""
        from cspace.energy import energy_mj

        return energy_mj(self.mass_g, self.height_upper_mm)

    @property
    def caged(self) -> bool:
        """Whether no escape exists at all (the lower bound is infinite: a cage)."""
        return math.isinf(self.height_lower_mm)

    def statement(self) -> str:
        """The proven sentence: the grasp holds against disturbances below the lower bound."""
        if self.caged:
            return "caged: no escape at any energy (escape energy infinite)"
        return (
            f"holds against disturbances below {self.energy_lower_mj:.4g} mJ "
            f"(the centre of mass must climb at least {self.height_lower_mm:.4g} mm)"
        )

    def to_dict(self) -> dict:
        """JSON form: bounds as heights (mm) and energies (mJ); ``null`` with ``*_infinite`` for inf."""
        doc = {
            "scenario": self.scenario,
            "d": self.d,
            "unit": "mm",
            "energy_unit": "mJ",
            "mass_g": self.mass_g,
            "down": list(self.down),
            "com_mm": list(self.com),
            "q_obj_height_mm": self.q_obj_height_mm,
            "height_mm": {
                "lower": _finite_or_none(self.height_lower_mm),
                "upper": _finite_or_none(self.height_upper_mm),
            },
            "energy_mj": {
                "lower": _finite_or_none(self.energy_lower_mj),
                "upper": _finite_or_none(self.energy_upper_mj),
            },
            "lower_infinite": math.isinf(self.height_lower_mm),
            "upper_infinite": math.isinf(self.height_upper_mm),
            "caged": self.caged,
            "statement": self.statement(),
            "reasons": dict(self.reasons),
            "resolution": dict(self.resolution),
            "seconds": round(self.seconds, 4),
            "witness": None if self.witness is None else self.witness.to_dict(),
            "tolerance_mm": None if math.isnan(self.target_mm) else self.target_mm,
            "limited_by": self.limited_by,
            "refinement": dict(self.refinement),
        }
        doc.update(self.extra)
        return doc

    def text(self) -> str:
        """A few lines for the terminal."""

        def fmt(h, e):
            return "infinite" if math.isinf(h) else f"{e:.4g} mJ ({h:.4g} mm of climb)"

        lines = [
            f"escape energy at d = {self.d:g} mm (mass {self.mass_g:g} g, gravity along "
            f"({self.down[0]:.4g}, {self.down[1]:.4g}), centre of mass ({self.com[0]:g}, {self.com[1]:g}) mm)",
            f"  lower bound (proof): {fmt(self.height_lower_mm, self.energy_lower_mj)}: {self.reasons['lower']}",
            f"  upper bound (witness path): {fmt(self.height_upper_mm, self.energy_upper_mj)}: {self.reasons['upper']}",
            f"  {self.statement()}",
            f"  cells {self.resolution.get('cell_mm'):g} mm x {self.resolution.get('cell_deg'):g} deg, "
            f"{self.seconds:.2f} s",
        ]
        if self.refinement:
            f = self.refinement
            width = "no upper bound" if math.isinf(self.width_mm) else f"width {self.width_mm:.4g} mm"
            stop = f"; limited by the {self.limited_by}" if self.limited_by else ""
            within = "within" if not self.limited_by else "not within"
            lines.append(
                f"  refined: {width}, {within} the tolerance {self.target_mm:.4g} mm{stop} "
                f"({f['split_cells']} split cells, down to {f['finest_cell_mm']:.4g} mm x "
                f"{f['finest_cell_deg']:.4g} deg, {f['rounds']} rounds)"
            )
        return "\n".join(lines)
