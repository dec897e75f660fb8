"""Bodies on a string held by a parallel gripper: certified numeric verdicts and sweeps (Eqs. 26-40).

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
from dataclasses import dataclass, field

import numpy as np

from conditions.round_bodies import closed_form_body_bound, round_body_conditions, round_body_parameters
from cspace.jaws import NEVER, PASSES, CrossSection, JawWindow, find_passage
from verify.check import PROVEN, REFUTED, UNKNOWN, conjunction

__all__ = ["StringBodies", "StringCheckResult", "StringSweepResult", "string_bodies_model", "check_string_bodies",
           "run_string_sweep", "run_check_command", "run_sweep_command", "round_body_parameters",
           "round_body_conditions", "closed_form_body_bound", "STRING_SHAPES", "VERDICT_KEYS"]
# round_body_parameters, round_body_conditions and closed_form_body_bound live in conditions.round_bodies
# (scenario parsing imports no verifier); they are re-exported here for existing callers.

STRING_SHAPES = ("cuboids", "cylinders", "spheres")
VERDICT_KEYS = ("body_held", "string_caged", "rigid_caging", "soft_deformation", "grasp")
_OBJECT_KEYS = {"cuboids": {"shape", "a", "b", "c", "r_string", "l"},
                "cylinders": {"shape", "D", "length", "r_string", "l"},
                "spheres": {"shape", "D", "r_string", "l"}}
_HAND_KEYS = {"type", "L", "T", "r_rigid", "soft_offset"}
_DEFAULT_RES, _DEFAULT_ARES, _DEFAULT_DEPTH = 1.0, 2.0, 12


def _error(where: str, message: str):
    from verify.scenario import ScenarioError
    return ScenarioError(f"{where}: {message}")


def _number(spec: dict, key: str, where: str, *, required: bool = True, default=None, allow_zero=False) -> float:
    if key not in spec:
        if required:
            raise _error(where, f"missing key {key!r} (mm)")
        return default
    v = spec[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0 \
            or (v == 0 and not allow_zero):
        raise _error(where, f"{key} must be a finite number {'>= 0' if allow_zero else '> 0'} (mm), got {v!r}")
    return float(v)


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
    """The :class:`StringBodies` of a scenario with a parallel gripper.

    Raises
    ------
    ScenarioError
        Unknown shape or key, a missing or non-positive measure (naming the file and key).
    """
    o, h = scenario.object_spec, scenario.hand_spec
    wo, wh = f"{scenario.source} [object]", f"{scenario.source} [hand]"
    if h.get("type") != "parallel-gripper":
        raise _error(wh, f"bodies on a string need type = \"parallel-gripper\", got {h.get('type')!r}")
    body = o.get("shape")
    if body not in _OBJECT_KEYS:
        raise _error(wo, f"a parallel gripper holds bodies on a string: shape must be one of "
                         f"{', '.join(STRING_SHAPES)}, got {body!r}")
    unknown = set(o) - _OBJECT_KEYS[body]
    if unknown:
        raise _error(wo, f"unknown key(s) {sorted(unknown)}; allowed: {sorted(_OBJECT_KEYS[body])}")
    unknown = set(h) - _HAND_KEYS
    if unknown:
        raise _error(wh, f"unknown key(s) {sorted(unknown)}; allowed: {sorted(_HAND_KEYS)}")
    r = _number(o, "r_string", wo)
    _number(o, "l", wo, required=False)
    L, T = _number(h, "L", wh), _number(h, "T", wh)
    soft = _number(h, "soft_offset", wh, required=False, default=0.0, allow_zero=True)
    _number(h, "r_rigid", wh, required=False)
    if body == "cuboids":
        a, b, _c = sorted((_number(o, "a", wo), _number(o, "b", wo), _number(o, "c", wo)))
        sections = (CrossSection.rectangle("a x b face", a, b),)
    elif body == "cylinders":
        D, length = _number(o, "D", wo), _number(o, "length", wo)
        sections = (CrossSection.disc("end disc", D), CrossSection.rectangle("side D x length", D, length))
    else:
        sections = (CrossSection.disc("disc", _number(o, "D", wo)),)
    return StringBodies(body, sections, r, L, T, soft)


# ------------------------------------------------------------------------ one setting
def _held(result) -> str:
    return {NEVER: PROVEN, PASSES: REFUTED}.get(result.verdict, UNKNOWN)


def _gap_check(section: CrossSection, model: StringBodies, gap: float, *, resolution: float, max_depth: int):
    """Can the disc ``section`` sit below the tips of a gap ``gap`` mm wide? (``None`` when ``gap <= 0``)."""
    if gap <= 0:
        return None
    r = 0.5 * section.width
    # Centres at y <= -r put the disc wholly below the tips, i.e. in the gap's slot; one that fits
    # deeper climbs the slot to y = -r, so the band [-r - resolution, -r] decides.
    return find_passage(section, JawWindow(model.L, model.T, gap), resolution=resolution, angle_resolution=1.0,
                        max_depth=max_depth, y_range=(-r - resolution, -r))


@dataclass
class StringCheckResult:
    """Verdicts at one ``d_tip`` (module docstring), with the passage results behind them."""

    d: float
    verdict: dict
    reasons: dict
    sections: list
    string: object
    soft: object
    resolution: float
    angle_resolution: float
    max_depth: int
    seconds: float

    def to_dict(self) -> dict:
        """JSON form (mm, degrees)."""
        return {"d": self.d, "unit": "mm", "verdict": self.verdict, "reasons": self.reasons,
                "sections": [s.to_dict() for s in self.sections],
                "string": None if self.string is None else self.string.to_dict(),
                "soft": None if self.soft is None else self.soft.to_dict(),
                "grid": {"cell_mm": self.resolution, "cell_deg": self.angle_resolution, "max_depth": self.max_depth},
                "seconds": round(self.seconds, 4)}


def _reason(result, what: str) -> str:
    if result.verdict == PASSES:
        x, y, th = result.witness
        return (f"{what} fits at ({x:.3f} mm, {y:.3f} mm, {th:.2f} deg) with {result.witness_margin_mm:.4f} mm "
                f"to spare (checked exactly)")
    if result.verdict == NEVER:
        return f"{what}: all {result.boxes} boxes of poses certified blocked (finest {result.finest_mm:.3g} mm)"
    return f"{what}: {result.unknown_boxes} boxes undecided at {result.finest_mm:.3g} mm"


def check_string_bodies(model: StringBodies, d: float, *, resolution: float | None = None,
                        angle_resolution: float | None = None, max_depth: int | None = None) -> StringCheckResult:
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
    res = _DEFAULT_RES if resolution is None else resolution
    ares = _DEFAULT_ARES if angle_resolution is None else angle_resolution
    depth = _DEFAULT_DEPTH if max_depth is None else max_depth
    t0 = time.perf_counter()
    window = JawWindow(model.L, model.T, d)
    sections = [find_passage(s, window, resolution=res, angle_resolution=ares, max_depth=depth)
                for s in model.sections]
    string = _gap_check(model.string_section, model, d, resolution=res, max_depth=depth)
    d_soft = d - model.soft_offset
    soft = _gap_check(model.string_section, model, d_soft, resolution=res, max_depth=depth)
    verdict, reasons = {}, {}
    verdict["body_held"] = conjunction(*(_held(s) for s in sections))
    reasons["body_held"] = "; ".join(_reason(s, s.section.name) for s in sections)
    if string is None:
        verdict["string_caged"], reasons["string_caged"] = PROVEN, "the tips touch (d_tip = 0)"
    else:
        verdict["string_caged"] = _held(string)
        reasons["string_caged"] = _reason(string, "the string below the tips")
    verdict["rigid_caging"] = conjunction(verdict["body_held"], verdict["string_caged"])
    reasons["rigid_caging"] = "body_held and string_caged (Eq. 37)"
    if soft is None:
        verdict["soft_deformation"] = PROVEN
        reasons["soft_deformation"] = f"d_soft = {d_soft:.3f} mm <= 0: the soft parts touch"
    else:
        verdict["soft_deformation"] = _held(soft)
        reasons["soft_deformation"] = _reason(soft, f"the string between the soft parts (d_soft = {d_soft:.3f} mm)")
    verdict["grasp"] = conjunction(verdict["rigid_caging"], verdict["soft_deformation"])
    reasons["grasp"] = "rigid_caging and soft_deformation (Eqs. 37, 38)"
    return StringCheckResult(d, verdict, reasons, sections, string, soft, res, ares, depth,
                             time.perf_counter() - t0)


# ------------------------------------------------------------------------ sweeps
@dataclass
class Threshold:
    """Where a verdict changes: proven for ``d_tip <= lo``, refuted for ``d_tip >= hi`` (mm).

    ``lo`` is ``None`` when the verdict is refuted already at ``d_tip = 0``.
    """

    key: str
    lo: float | None
    hi: float
    checks: int
    note: str = ""

    @property
    def width(self) -> float | None:
        """``hi - lo`` (mm)."""
        return None if self.lo is None else self.hi - self.lo

    def to_dict(self) -> dict:
        """JSON form (mm)."""
        return {"lo": self.lo, "hi": self.hi, "width": self.width, "checks": self.checks, "note": self.note}


def _bisect(decide, start_hi: float, *, tolerance: float, deadline: float, key: str) -> Threshold:
    """Bracket the threshold of a monotone verdict (proven below, refuted above) by bisection."""
    checks = 1
    at_zero = decide(0.0)
    if at_zero == REFUTED:
        return Threshold(key, None, 0.0, checks, "refuted at d_tip = 0")
    lo, hi = (0.0 if at_zero == PROVEN else None), start_hi  # lo only where proven
    while True:
        checks += 1
        v = decide(hi)
        if v == REFUTED:
            break
        lo, hi = (hi, 2 * hi + 1.0) if v == PROVEN else (lo, 2 * hi + 1.0)
        if hi > 1e6:  # pragma: no cover - every body falls through a wide enough gap
            raise RuntimeError(f"{key}: no refuted setting below 1e6 mm")
    note = "" if lo is not None else "not proven at d_tip = 0"
    while hi - (lo or 0.0) > tolerance:
        if time.perf_counter() > deadline:
            note = "time limit reached"
            break
        mid = 0.5 * ((lo or 0.0) + hi)
        checks += 1
        v = decide(mid)
        if v == PROVEN:
            lo = mid
        elif v == REFUTED:
            hi = mid
        else:
            note = f"unknown at {mid:.4f} mm at the finest boxes"
            break
    return Threshold(key, lo, hi, checks, note)


def _combine(key: str, parts: list) -> Threshold:
    """Threshold of the conjunction of monotone verdicts: ``[min lo, min hi]`` (proven at min lo by monotonicity)."""
    los = [p.lo for p in parts]
    lo = None if any(v is None for v in los) else min(los)
    return Threshold(key, lo, min(p.hi for p in parts), sum(p.checks for p in parts),
                     "; ".join(p.note for p in parts if p.note))


@dataclass
class StringSweepResult:
    """Rows of a sweep of ``d_tip`` and the bracketed thresholds (mm)."""

    scenario: str
    rows: list
    thresholds: dict
    closed_form: dict | None
    conservativeness_mm: dict
    findings: list
    seconds: float

    def to_dict(self) -> dict:
        """JSON form (mm)."""
        return {"scenario": self.scenario, "parameter": "d_tip", "unit": "mm", "rows": self.rows,
                "thresholds": {k: t.to_dict() for k, t in self.thresholds.items()},
                "closed_form": self.closed_form, "conservativeness_mm": self.conservativeness_mm,
                "findings": self.findings, "seconds": round(self.seconds, 3)}


def run_string_sweep(scenario, values=None, *, resolution: float | None = None,
                     angle_resolution: float | None = None, tolerance: float = 0.01,
                     time_limit: float = 120.0, max_depth: int | None = None) -> StringSweepResult:
    """Check every ``d_tip`` of ``values`` (default: the scenario's ``[sweep]``) and bracket each threshold.

    Each threshold (``body_held`` per cross-section, ``string_caged``,
    ``soft_deformation``) is bisected to ``tolerance`` mm between a proven
    and a refuted setting; ``rigid_caging`` and ``grasp`` combine them. The
    closed-form upper ends (Eq. 37 or ours, Eq. 38, the grasp) are compared
    with the brackets: how many mm each gives away, or a finding when the
    verifier refutes a setting the closed form accepts.
    """
    from verify.sweep import scenario_sweep_values
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    model = string_bodies_model(scenario)
    res = _DEFAULT_RES if resolution is None else resolution
    ares = _DEFAULT_ARES if angle_resolution is None else angle_resolution
    depth = _DEFAULT_DEPTH if max_depth is None else max_depth
    if values is None:
        values = scenario_sweep_values(scenario)
    try:
        ranges = (scenario.closed_form_ranges()
                  if scenario.closed_form and scenario.closed_form_applicability() is None else None)
    except ValueError:
        ranges = None
    rows, findings = [], []
    for d in values:
        r = check_string_bodies(model, float(d), resolution=res, angle_resolution=ares, max_depth=depth)
        cf = None
        if ranges is not None:
            cf = {"rigid_caging": ranges.rigid_caging.contains(r.d), "soft_deformation":
                  ranges.soft_deformation.contains(r.d), "grasp": ranges.grasp.contains(r.d)}
            for k in ("rigid_caging", "soft_deformation", "grasp"):
                if cf[k] and r.verdict[k] == REFUTED:
                    findings.append(f"closed form accepts {k} at d_tip = {r.d:g} mm, the verifier refutes it: "
                                    f"{r.reasons[k] if k != 'grasp' else r.reasons['rigid_caging']}")
        rows.append({"d": r.d, "closed_form": cf, "numeric": dict(r.verdict), "seconds": round(r.seconds, 4)})

    def passage(section):
        def decide(d):
            return _held(find_passage(section, JawWindow(model.L, model.T, d), resolution=res,
                                      angle_resolution=ares, max_depth=depth))
        return decide

    def gap(offset):
        def decide(d):
            g = _gap_check(model.string_section, model, d - offset, resolution=res, max_depth=depth)
            return PROVEN if g is None else _held(g)
        return decide

    thresholds = {}
    parts = []
    for s in model.sections:
        t = _bisect(passage(s), max(s.width, s.height) + 1.0, tolerance=tolerance, deadline=deadline,
                    key=f"body_held[{s.name}]")
        thresholds[t.key] = t
        parts.append(t)
    thresholds["body_held"] = _combine("body_held", parts)
    thresholds["string_caged"] = _bisect(gap(0.0), 2 * model.r_string + 1.0, tolerance=tolerance,
                                         deadline=deadline, key="string_caged")
    thresholds["soft_deformation"] = _bisect(gap(model.soft_offset), 2 * model.r_string + model.soft_offset + 1.0,
                                             tolerance=tolerance, deadline=deadline, key="soft_deformation")
    thresholds["rigid_caging"] = _combine("rigid_caging", [thresholds["body_held"], thresholds["string_caged"]])
    thresholds["grasp"] = _combine("grasp", [thresholds["rigid_caging"], thresholds["soft_deformation"]])
    closed, conservative = None, {}
    if ranges is not None:
        closed = {}
        body, body_binding = closed_form_body_bound(scenario.closed_form_parameters())
        t = thresholds["body_held"]
        closed["body_held"] = {"upper": body if math.isfinite(body) else None, "binding": body_binding or None,
                               "empty": body <= 0}
        if math.isfinite(body) and body > 0:
            conservative["body_held"] = {"at_least": None if t.lo is None else t.lo - body, "at_most": t.hi - body}
            if body > t.hi:
                findings.append(f"closed-form body bound (d_tip < {body:.4f} mm, {body_binding}) accepts "
                                f"[{t.hi:.4f}, {body:.4f}) mm where the verifier refutes body_held")
        for key, interval in (("rigid_caging", ranges.rigid_caging), ("soft_deformation", ranges.soft_deformation),
                              ("grasp", ranges.grasp)):
            closed[key] = {"upper": interval.upper, "binding": interval.upper_binding, "empty": interval.is_empty}
            t = thresholds[key]
            U = interval.upper
            if U is None or interval.is_empty:
                continue
            conservative[key] = {"at_least": None if t.lo is None else t.lo - U, "at_most": t.hi - U}
            if U > t.hi:
                findings.append(f"closed-form {key} (d_tip < {U:.4f} mm, {interval.upper_binding}) accepts "
                                f"[{t.hi:.4f}, {U:.4f}) mm where the verifier refutes it")
    return StringSweepResult(scenario.name, rows, thresholds, closed, conservative, findings,
                             time.perf_counter() - t0)


# ------------------------------------------------------------------------ CLI
_SHORT = {PROVEN: "yes", REFUTED: "no", UNKNOWN: "?"}
_LABELS = {"body_held": "body held (Eqs. 27-36)", "string_caged": "string caged (Eq. 26)",
           "rigid_caging": "rigid-part caging (Eq. 37)", "soft_deformation": "soft-part deformation (Eq. 38)",
           "grasp": "caging-based grasp"}


def run_check_command(scenario, args) -> int:
    """``caging-verify check`` for bodies on a string (prints, returns the exit code)."""
    import json
    model = string_bodies_model(scenario)
    result = check_string_bodies(model, args.d, resolution=args.resolution, angle_resolution=args.angle_resolution)
    if args.json:
        doc = {"scenario": scenario.name, "parameter": "d_tip"}
        doc.update(result.to_dict())
        print(json.dumps(doc, indent=2))
        return 0
    print(f"scenario {scenario.name}: d_tip = {args.d:g} mm, {model.body}; jaw window L = {model.L:g} mm, "
          f"T = {model.T:g} mm (box {2 * model.T + args.d:g} x {model.L:g} mm, tip gap {args.d:g} mm)")
    print(f"passage search: boxes of {result.resolution:g} mm x {result.angle_resolution:g} deg halved up to "
          f"{result.max_depth} times, {result.seconds:.2f} s")
    for key, label in _LABELS.items():
        print(f"  {label:<32} {result.verdict[key]:<9} {result.reasons[key]}")
    if scenario.closed_form and scenario.closed_form_applicability() is None:
        ranges = scenario.closed_form_ranges()
        cf = "holds" if ranges.grasp.contains(args.d) else "does not hold"
        print(f"  closed form ({ranges.grasp.describe('d_tip')}): {cf} at {args.d:g} mm")
    return 0


def run_sweep_command(scenario, args) -> int:
    """``caging-verify sweep`` for bodies on a string (prints, returns the exit code)."""
    import json

    from verify.sweep import scenario_sweep_values
    values = scenario_sweep_values(scenario, args.start, args.stop, args.step)
    if not args.tolerance > 0:
        raise ValueError(f"--tolerance must be > 0 mm, got {args.tolerance}")
    result = run_string_sweep(scenario, values, resolution=args.resolution, angle_resolution=args.angle_resolution,
                              tolerance=args.tolerance, time_limit=args.time_limit,
                              max_depth=_DEFAULT_DEPTH + 2 * max(int(args.max_refine), 0) - 4)
    if args.plot:
        from verify.string_plots import plot_string_sweep
        plot_string_sweep(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    print(f"scenario {result.scenario}: sweep of d_tip (mm), {len(result.rows)} settings, {result.seconds:.1f} s")
    print(f"  {'d_tip':>8}  {'closed form: cage soft grasp':<30}  numeric: body string cage soft grasp")
    for r in result.rows:
        cf = r["closed_form"]
        cf_text = " ".join("yes" if cf[k] else "no" for k in ("rigid_caging", "soft_deformation", "grasp")) \
            if cf else "-"
        num = " ".join(f"{_SHORT[r['numeric'][k]]:>4}" for k in VERDICT_KEYS)
        print(f"  {r['d']:>8.3f}  {cf_text:<30}  {num}")
    print("thresholds (held for d_tip <= lo, not held for d_tip >= hi; mm):")
    for t in result.thresholds.values():
        lo = "none" if t.lo is None else f"{t.lo:.4f}"
        width = "" if t.width is None else f"  width {t.width:.4f} mm"
        print(f"  {t.key:<34} [{lo}, {t.hi:.4f}]{width}  ({t.checks} checks){'  ' + t.note if t.note else ''}")
    if result.closed_form:
        for key, c in result.closed_form.items():
            cons = result.conservativeness_mm.get(key)
            upper = "none" if c["upper"] is None else f"d_tip < {c['upper']:.4f} mm"
            extra = ""
            if cons:
                least = "?" if cons["at_least"] is None else f"{cons['at_least']:.4f}"
                extra = f": gives away {least} .. {cons['at_most']:.4f} mm of the true range"
            print(f"  closed form {key:<17} {upper} [{c['binding']}]{extra}")
    for f in result.findings:
        print(f"  FINDING: {f}")
    if args.plot:
        print(f"band chart written to {args.plot}")
    return 0
