"""Bodies on a string held by a parallel gripper: the model and the certified check at one tip gap (Eqs. 26-40).

Lengths are mm and angles degrees. The window model and the passage check are
in :mod:`cspace.jaws`; this module turns a scenario (``[object] shape =
"cuboids" | "cylinders" | "spheres"``, ``[hand] type = "parallel-gripper"``)
into cross-sections, checks one ``d_tip``, sweeps a range, and prints.

Verdicts at one ``d_tip`` (each ``proven``, ``refuted`` or ``unknown``):

``body_held``
    no cross-section of the body fits through the jaw window (the part of
    Eq. 37 from Eqs. 27-36): proven when every box of poses of every
    cross-section is certified blocked, refuted by an exactly checked pose
    that fits.
``string_caged`` (Eq. 26)
    the string (a disc of radius ``r_string``) cannot be placed below the
    tips, i.e. cannot pass the tip gap.
``rigid_caging`` (Eq. 37)
    ``body_held`` and ``string_caged``.
``soft_deformation`` (Eq. 38)
    the string cannot sit between the soft parts (gap ``d_soft = d_tip -
    soft_offset``) without deforming them: the same disc test on a gap of
    ``d_soft``; proven outright when ``d_soft <= 0``.
``grasp`` (Eqs. 39-40 together)
    ``rigid_caging`` and ``soft_deformation``.

Cross-sections: a cuboid's ``a x b`` face (the other faces contain a copy of
it, so they pass only if it does); a cylinder's end disc ``D`` and side
rectangle ``D x length``; a sphere's disc ``D``. Every verdict is monotone in
``d_tip`` (the window and the gaps only grow with it), so each has one
threshold: held below, not held above; :func:`run_string_sweep` brackets it by
bisection between a proven and a refuted setting.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from cspace.jaws import NEVER, PASSES, CrossSection, JawWindow, PassageResult, find_passage
from cspace.tolerances import DEFAULT_DEPTH, DEFAULT_STRING_ANGLE_RESOLUTION_DEG, DEFAULT_STRING_RESOLUTION_MM
from verify.verdicts import PROVEN, REFUTED, UNKNOWN, Verdict, conjunction

__all__ = [
    "StringBodies",
    "StringCheckResult",
    "string_bodies_model",
    "check_string_bodies",
    "passage_reason",
    "STRING_SHAPES",
    "VERDICT_KEYS",
    "DEFAULT_DEPTH",
]

STRING_SHAPES = ("cuboids", "cylinders", "spheres")
VERDICT_KEYS = ("body_held", "string_caged", "rigid_caging", "soft_deformation", "grasp")


@dataclass(frozen=True)
class StringBodies:
    """Two bodies on a string and a parallel gripper, as the numeric check needs them (mm).

    Attributes
    ----------
    body : str
        ``"cuboids"``, ``"cylinders"`` or ``"spheres"``.
    sections : tuple of CrossSection
        The body's cross-sections that may pass the window (module docstring).
    r_string, L, T, soft_offset : float
        String radius, jaw side and tip lengths, ``d_soft = d_tip - soft_offset`` (mm).
    """

    body: str
    sections: tuple
    r_string: float
    L: float
    T: float
    soft_offset: float

    @property
    def string_section(self) -> CrossSection:
        """The string's cross-section, a disc of diameter ``2 r_string``."""
        return CrossSection.disc("string", 2 * self.r_string)


def string_bodies_model(scenario) -> StringBodies:
    """The :class:`StringBodies` of a scenario with a parallel gripper (tables validated by :mod:`verify.schema`)."""
    o, h = scenario.object_spec, scenario.hand_spec
    body = o["shape"]
    if body == "cuboids":
        a, b, _c = sorted((float(o["a"]), float(o["b"]), float(o["c"])))
        sections: tuple[CrossSection, ...] = (CrossSection.rectangle("a x b face", a, b),)
    elif body == "cylinders":
        D, length = float(o["D"]), float(o["length"])
        sections = (CrossSection.disc("end disc", D), CrossSection.rectangle("side D x length", D, length))
    else:
        sections = (CrossSection.disc("disc", float(o["D"])),)
    return StringBodies(
        body, sections, float(o["r_string"]), float(h["L"]), float(h["T"]), float(h.get("soft_offset", 0.0))
    )


# ------------------------------------------------------------------------ one setting
def _held(result) -> Verdict:
    return {NEVER: PROVEN, PASSES: REFUTED}.get(result.verdict, UNKNOWN)


def _gap_check(
    section: CrossSection, model: StringBodies, gap: float, *, resolution: float, max_depth: int
) -> PassageResult | None:
    """Can the disc ``section`` sit below the tips of a gap ``gap`` mm wide? (``None`` when ``gap <= 0``)."""
    if gap <= 0:
        return None
    r = 0.5 * section.width
    # Centres at y <= -r put the disc wholly below the tips, i.e. in the gap's slot; one that fits
    # deeper climbs the slot to y = -r, so the band [-r - resolution, -r] decides.
    return find_passage(
        section,
        JawWindow(model.L, model.T, gap),
        resolution=resolution,
        angle_resolution=1.0,
        max_depth=max_depth,
        y_range=(-r - resolution, -r),
    )


@dataclass
class StringCheckResult:
    """Verdicts at one ``d_tip`` (module docstring), with the passage results behind them."""

    d: float
    verdict: dict
    reasons: dict
    sections: list
    string: PassageResult | None
    soft: PassageResult | None
    resolution: float
    angle_resolution: float
    max_depth: int
    seconds: float

    def to_dict(self) -> dict:
        """JSON form (mm, degrees)."""
        return {
            "d": self.d,
            "unit": "mm",
            "verdict": self.verdict,
            "reasons": self.reasons,
            "sections": [s.to_dict() for s in self.sections],
            "string": None if self.string is None else self.string.to_dict(),
            "soft": None if self.soft is None else self.soft.to_dict(),
            "grid": {"cell_mm": self.resolution, "cell_deg": self.angle_resolution, "max_depth": self.max_depth},
            "seconds": round(self.seconds, 4),
        }


def passage_reason(result, what: str) -> str:
    """One sentence on a passage search's verdict for ``what`` (mm, degrees)."""
    if result.verdict == PASSES:
        x, y, th = result.witness
        return (
            f"{what} fits at ({x:.3f} mm, {y:.3f} mm, {th:.2f} deg) with {result.witness_margin_mm:.4f} mm "
            f"to spare (checked exactly)"
        )
    if result.verdict == NEVER:
        return f"{what}: all {result.boxes} boxes of poses certified blocked (finest {result.finest_mm:.3g} mm)"
    return f"{what}: {result.unknown_boxes} boxes undecided at {result.finest_mm:.3g} mm"


def check_string_bodies(
    model: StringBodies,
    d: float,
    *,
    resolution: float | None = None,
    angle_resolution: float | None = None,
    max_depth: int | None = None,
) -> StringCheckResult:
    """Certified verdicts for bodies on a string at jaw tip distance ``d`` (mm).

    Parameters
    ----------
    model : StringBodies
    d : float
        ``d_tip``, mm (>= 0).
    resolution, angle_resolution : float, optional, keyword-only
        Coarse boxes of the passage search, mm and degrees (defaults 1 mm, 2 degrees).
    max_depth : int, optional, keyword-only
        Halvings of an undecided box (default 12).

    Returns
    -------
    StringCheckResult
    """
    d = float(d)
    if not math.isfinite(d) or d < 0:
        raise ValueError(f"d_tip must be finite and >= 0 mm, got {d}")
    res = DEFAULT_STRING_RESOLUTION_MM if resolution is None else resolution
    ares = DEFAULT_STRING_ANGLE_RESOLUTION_DEG if angle_resolution is None else angle_resolution
    depth = DEFAULT_DEPTH if max_depth is None else max_depth
    t0 = time.perf_counter()
    window = JawWindow(model.L, model.T, d)
    sections = [find_passage(s, window, resolution=res, angle_resolution=ares, max_depth=depth) for s in model.sections]
    string = _gap_check(model.string_section, model, d, resolution=res, max_depth=depth)
    d_soft = d - model.soft_offset
    soft = _gap_check(model.string_section, model, d_soft, resolution=res, max_depth=depth)
    verdict, reasons = {}, {}
    verdict["body_held"] = conjunction(*(_held(s) for s in sections))
    reasons["body_held"] = "; ".join(passage_reason(s, s.section.name) for s in sections)
    if string is None:
        verdict["string_caged"], reasons["string_caged"] = PROVEN, "the tips touch (d_tip = 0)"
    else:
        verdict["string_caged"] = _held(string)
        reasons["string_caged"] = passage_reason(string, "the string below the tips")
    verdict["rigid_caging"] = conjunction(verdict["body_held"], verdict["string_caged"])
    reasons["rigid_caging"] = "body_held and string_caged (Eq. 37)"
    if soft is None:
        verdict["soft_deformation"] = PROVEN
        reasons["soft_deformation"] = f"d_soft = {d_soft:.3f} mm <= 0: the soft parts touch"
    else:
        verdict["soft_deformation"] = _held(soft)
        reasons["soft_deformation"] = passage_reason(
            soft, f"the string between the soft parts (d_soft = {d_soft:.3f} mm)"
        )
    verdict["grasp"] = conjunction(verdict["rigid_caging"], verdict["soft_deformation"])
    reasons["grasp"] = "rigid_caging and soft_deformation (Eqs. 37, 38)"
    return StringCheckResult(d, verdict, reasons, sections, string, soft, res, ares, depth, time.perf_counter() - t0)
