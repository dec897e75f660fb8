"""The most robust hand setting: certified margins over the grasp range, and the setting that maximizes one.

Beyond the paper (its open problem "the optimized d_mn, which maximizes the
margin spaces"). Every margin is a certified lower bound (definitions in
``docs/design.md``):

``d-margin`` (mm)
    Every setting within it of ``d`` grasps too (robust to hand position
    error): ``finger-margin / finger_speed`` (a change of ``d`` by ``e`` moves
    each finger centre by at most ``finger_speed * e``); for a kind without a
    finger argument but with the grasp declared monotone, the distance to the
    proven end of the grasp's bracket.
``finger-margin`` (mm)
    Every finger may grow or shrink by up to it (or the object's rigid part
    grow or wear by it), or move by up to it in any direction, and the grasp
    still holds (:meth:`verify.interface.Verifier.robust_grasp`), by bisection
    on the change: the largest proven change is the bound.
``pose-tolerance`` (mm, with degrees beside)
    The largest box of initial poses around q_obj inside q_obj's cage
    (:meth:`verify.interface.Verifier.pose_tolerance`).
``escape-energy`` (mJ)
    The certified lower bound of the escape energy under ``[gravity]``
    (:meth:`verify.interface.Verifier.escape_energy`); infinite in a cage.

The scan: the sweep (:func:`verify.sweeps.run_sweep`) locates the grasp range;
a coarse set of settings inside it (with the scenario's ``paper_setting``) is
checked once each, and each margin is computed at each. Lengths mm.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.tolerances import DEFAULT_TOLERANCE_MM
from verify.sweeps import run_sweep, scenario_sweep_values, with_progress
from verify.verdicts import PROVEN

__all__ = ["OBJECTIVES", "DesignPoint", "DesignResult", "run_design", "design_text", "plot_design"]

#: The margins ``design`` can maximize, with their units.
OBJECTIVES = {"d-margin": "mm", "pose-tolerance": "mm", "finger-margin": "mm", "escape-energy": "mJ"}
#: Most bisection steps of the finger margin (each one check, or two for loops); it stops at the tolerance.
MAX_FINGER_STEPS = 12


@dataclass
class DesignPoint:
    """The margins at one setting ``d`` (mm): value (a certified lower bound) or None, and why."""

    d: float
    grasp: str
    margins: dict = field(default_factory=dict)
    notes: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON form (an infinite margin is written as null with ``infinite``)."""
        return {
            "d": self.d,
            "grasp": self.grasp,
            "margins": {k: (None if v is None or math.isinf(v) else v) for k, v in self.margins.items()},
            "infinite": [k for k, v in self.margins.items() if v is not None and math.isinf(v)],
            "notes": dict(self.notes),
            "details": dict(self.details),
        }


@dataclass
class DesignResult:
    """A design scan: the settings, their margins, the best for the objective, and the paper's setting."""

    scenario: str
    kind: str
    parameter: str
    objective: str
    grasp_range: tuple | None
    points: list
    best: DesignPoint | None
    paper: DesignPoint | None
    unavailable: dict
    seconds: float
    #: The least meaningful setting, mm (0 for a distance): a robust range never reaches below it.
    parameter_minimum: float = -math.inf
    #: Whether ``grasp_range`` is proven at every setting in it (else only at the settings checked).
    grasp_covered: bool = False

    def to_dict(self) -> dict:
        """The JSON document of ``caging-verify design --json``."""
        return {
            "scenario": self.scenario,
            "kind": self.kind,
            "parameter": self.parameter,
            "unit": "mm",
            "objective": self.objective,
            "objective_unit": OBJECTIVES[self.objective],
            "grasp_range": None if self.grasp_range is None else list(self.grasp_range),
            "grasp_range_everywhere": self.grasp_covered,
            "points": [p.to_dict() for p in self.points],
            "best": None if self.best is None else self.best.to_dict(),
            "paper_setting": None if self.paper is None else self.paper.to_dict(),
            "unavailable": dict(self.unavailable),
            "seconds": round(self.seconds, 2),
        }


def _covered_grasp(sweep) -> list:
    """The sweep's ranges where the grasp is proven at every setting (interval proofs), widest first."""
    ivs = [iv for iv in sweep.intervals if iv.key == "grasp" and iv.value == PROVEN and iv.everywhere]
    return sorted(ivs, key=lambda iv: iv.lo - iv.hi)


def _grasp_range(sweep) -> tuple | None:
    """``(lo, hi)`` (mm): the widest range where the grasp is proven at every setting, else at the checked ones.

    The first is proven by the sweep's interval proofs (:mod:`verify.coverage`); without any, the
    widest run of settings where the grasp is proven at each one checked (its bracket's proven ends).
    """
    covered = _covered_grasp(sweep)
    if covered:
        return (covered[0].lo, covered[0].hi)
    runs = [iv for iv in sweep.intervals if iv.key == "grasp" and iv.value == PROVEN]
    if not runs:
        return None
    widest = max(runs, key=lambda iv: iv.hi - iv.lo)
    return (widest.lo, widest.hi)


def _covering_at(sweep, d: float):
    """The interval of the sweep (mm) holding ``d`` where the grasp is proven at every setting, or None."""
    return next((iv for iv in _covered_grasp(sweep) if iv.lo - 1e-9 <= d <= iv.hi + 1e-9), None)


def _finger_margin(verifier, d: float, cap: float, tolerance: float) -> tuple[float, str]:
    """The largest change (mm) proven by :meth:`robust_grasp` at ``d``: bisection in ``[0, cap]`` to ``tolerance``."""
    ok, why = verifier.robust_grasp(d, cap)
    if ok:
        return cap, why
    lo, hi, why_lo = 0.0, cap, "the grasp at d"
    for _ in range(MAX_FINGER_STEPS):
        if hi - lo <= tolerance:
            break
        mid = 0.5 * (lo + hi)
        ok, why = verifier.robust_grasp(d, mid)
        if ok:
            lo, why_lo = mid, why
        else:
            hi = mid
    return lo, why_lo


def _margins_at(verifier, d: float, sweep, objectives, unavailable: dict, tolerance: float) -> DesignPoint:
    result = verifier.check(d)
    covering = _covering_at(sweep, d)
    grasp_verdict = result.verdict["grasp"]
    if covering is not None:
        grasp_verdict = PROVEN  # the sweep's interval proof holds at every setting of its range, d among them
    point = DesignPoint(float(d), str(grasp_verdict))
    grasp = grasp_verdict == PROVEN
    if covering is not None and grasp_verdict != result.verdict["grasp"]:
        point.notes["grasp"] = (
            f"proven for every {verifier.scenario.parameter} in [{covering.lo:.4g}, {covering.hi:.4g}] mm by the "
            f"sweep's interval proofs; the check at d alone: {result.verdict['grasp']}"
        )
    caps = verifier.capabilities
    p = verifier.scenario.parameter
    if "finger-margin" in objectives or "d-margin" in objectives:
        d_margin, d_note = 0.0, f"d lies in no range where the grasp is proven at every {p}"
        if covering is not None:
            lo = -math.inf if covering.open_lo and verifier.monotone.get("grasp") == "holds below" else covering.lo
            hi = math.inf if covering.open_hi and verifier.monotone.get("grasp") == "holds above" else covering.hi
            d_margin = min(d - lo, hi - d)
            d_note = (
                f"to the ends of [{covering.lo:.4g}, {covering.hi:.4g}] mm, where the sweep proves the grasp "
                f"at every {p} (docs/method.md: intervals of settings)"
            )
        if caps.robust_grasp:
            if grasp:
                cap = 0.9 * verifier.scenario.hand().thinnest
                fm, why = _finger_margin(verifier, d, cap, tolerance * verifier.finger_speed)
            else:
                fm, why = 0.0, f"the grasp is {grasp_verdict} at d"
            point.margins["finger-margin"] = fm
            point.notes["finger-margin"] = why
            speed = verifier.finger_speed
            if speed > 0 and fm / speed > d_margin:
                d_margin = fm / speed
                d_note = f"finger-margin / {speed:g} (each finger moves {speed:g} mm per mm of {p})"
        else:
            unavailable.setdefault("finger-margin", caps.robust_grasp.reason)
        point.margins["d-margin"] = d_margin if grasp else 0.0
        point.notes["d-margin"] = d_note if grasp else f"the grasp is {grasp_verdict} at d"
    if "pose-tolerance" in objectives:
        if caps.pose_tolerance:
            tol = verifier.pose_tolerance(result)
            point.margins["pose-tolerance"] = tol["xy_mm"]
            point.details["pose_tolerance_theta_deg"] = tol["theta_deg"]
            point.notes["pose-tolerance"] = tol["reason"]
        else:
            unavailable.setdefault("pose-tolerance", caps.pose_tolerance.reason)
    if "escape-energy" in objectives:
        if not caps.escape_energy:
            unavailable.setdefault("escape-energy", caps.escape_energy.reason)
        elif verifier.scenario.gravity is None:
            unavailable.setdefault("escape-energy", "the scenario has no [gravity] table")
        else:
            e = verifier.escape_energy(d)
            point.margins["escape-energy"] = e.energy_lower_mj
            point.details["escape_energy_upper_mj"] = None if math.isinf(e.energy_upper_mj) else e.energy_upper_mj
            point.notes["escape-energy"] = e.statement()
    return point


def _key(point: DesignPoint, objective: str):
    v = point.margins.get(objective)
    return (-math.inf if v is None else v, point.margins.get("d-margin") or 0.0)


def run_design(
    verifier,
    *,
    objective: str = "d-margin",
    settings: int = 7,
    sweep=None,
    sweep_verifier=None,
    time_limit: float = 60.0,
    tolerance: float = DEFAULT_TOLERANCE_MM,
    progress: bool | None = None,
) -> DesignResult:
    """Scan the certified grasp range of ``verifier``'s scenario and pick the setting maximizing ``objective``.

    Parameters
    ----------
    verifier : Verifier
        Checks at the design settings (the scenario's ``[grid]`` cells).
    objective : str
        One of :data:`OBJECTIVES`.
    settings : int
        How many settings to scan inside the grasp range (evenly spaced, ends included), >= 2.
    sweep : SweepResult, optional
        A sweep already run; else one is run with ``sweep_verifier`` (default: the scenario's
        ``[sweep]`` cells), ``tolerance`` (mm) and ``time_limit`` (s).
    progress : bool, optional
        Progress bars on stderr for the sweep and the scan; default when stderr is a terminal.

    Returns
    -------
    DesignResult
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if isinstance(settings, bool) or not isinstance(settings, int) or settings < 2:
        raise ValueError(f"settings must be an integer >= 2, got {settings!r}")
    start = time.perf_counter()
    scenario = verifier.scenario
    if objective == "escape-energy" and scenario.gravity is None:
        raise ValueError(f"objective 'escape-energy' needs a [gravity] table; scenario {scenario.name!r} has none")
    if sweep is None:
        from verify.interface import verifier_for

        sv = sweep_verifier or verifier_for(scenario, for_sweep=True, budget=verifier.budget)
        sweep = run_sweep(
            sv,
            scenario_sweep_values(scenario),
            tolerance=tolerance,
            time_limit=time_limit,
            progress=progress,
            extend=True,  # the [sweep] table's range, extended to where the grasp fails at both ends
        )
    grasp_range = _grasp_range(sweep)
    objectives = set(OBJECTIVES)
    unavailable: dict = {}
    points = []
    if grasp_range is not None:
        values = np.unique(np.round(np.linspace(grasp_range[0], grasp_range[1], settings), 6))
        for d in with_progress(values, f"design {scenario.name}", progress):
            points.append(_margins_at(verifier, float(d), sweep, objectives, unavailable, tolerance))
    paper = None
    if scenario.paper_setting is not None:
        paper = next((p for p in points if abs(p.d - scenario.paper_setting) < 1e-9), None) or _margins_at(
            verifier, scenario.paper_setting, sweep, objectives, unavailable, tolerance
        )
    candidates = [
        p
        for p in points + ([paper] if paper is not None else [])
        if p.grasp == PROVEN and p.margins.get(objective) is not None
    ]
    best = max(candidates, key=lambda p: _key(p, objective)) if candidates else None
    if objective in unavailable:
        best = None
    return DesignResult(
        scenario.name,
        verifier.kind,
        scenario.parameter,
        objective,
        grasp_range,
        points,
        best,
        paper,
        unavailable,
        time.perf_counter() - start,
        verifier.parameter_minimum,
        bool(_covered_grasp(sweep)),
    )


def _fmt(v, unit: str) -> str:
    if v is None:
        return "n/a"
    return "infinite" if math.isinf(v) else f"{v:.3g} {unit}"


def design_text(result: DesignResult) -> str:
    """The text report of ``caging-verify design``."""
    p = result.parameter
    lines = [f"{result.scenario}: the most robust {p} by {result.objective} (certified lower bounds)"]
    if result.grasp_range is None:
        lines.append("  the sweep proved the grasp at no setting: nothing to choose from")
    else:
        lo, hi = result.grasp_range
        lines.append(
            f"  grasp proven for every {p} in [{lo:.4g}, {hi:.4g}] mm"
            if result.grasp_covered
            else f"  grasp proven at the settings checked in [{lo:.4g}, {hi:.4g}] mm (not between them)"
        )
    names = [k for k in OBJECTIVES if k not in result.unavailable]
    header = f"  {p + ' (mm)':>10}  {'grasp':>8}  " + "  ".join(f"{k:>16}" for k in names)
    lines.append(header)
    rows = list(result.points)
    if result.paper is not None and result.paper not in rows:
        rows.append(result.paper)
    for pt in sorted(rows, key=lambda q: q.d):
        mark = " <- best" if pt is result.best else ""
        mark += " (paper)" if result.paper is pt else ""
        lines.append(
            f"  {pt.d:>10.4g}  {pt.grasp:>8}  "
            + "  ".join(f"{_fmt(pt.margins.get(k), OBJECTIVES[k]):>16}" for k in names)
            + mark
        )
    if result.best is not None:
        b = result.best
        lines.append(
            f"best: {p} = {b.d:.4g} mm, {result.objective} >= "
            f"{_fmt(b.margins[result.objective], OBJECTIVES[result.objective])}"
            + (
                f" (the grasp holds for every {p} in "
                f"[{max(b.d - b.margins['d-margin'], result.parameter_minimum):.4g}, "
                f"{b.d + b.margins['d-margin']:.4g}] mm)"
                if b.margins.get("d-margin")
                else ""
            )
        )
        if "pose-tolerance" in b.margins:
            lines.append(
                f"  pose tolerance: +-{b.margins['pose-tolerance']:.3g} mm in x and y, "
                f"+-{b.details['pose_tolerance_theta_deg']:.3g} deg in theta"
            )
    else:
        lines.append(f"best: none ({result.unavailable.get(result.objective, 'no setting with a proven grasp')})")
    if result.paper is not None and result.best is not None:
        pv, bv = result.paper.margins.get(result.objective), result.best.margins.get(result.objective)
        if pv is not None and bv is not None:
            unit = OBJECTIVES[result.objective]
            lines.append(
                f"paper's setting {p} = {result.paper.d:g} mm: {result.objective} >= {_fmt(pv, unit)}"
                f" against the best's {_fmt(bv, unit)}"
            )
    for k, why in result.unavailable.items():
        lines.append(f"not available: {k}: {why}")
    lines.append(f"({result.seconds:.1f} s; definitions: docs/design.md)")
    return "\n".join(lines)


def plot_design(result: DesignResult, out: str) -> None:
    """Draw every available margin against the hand parameter into ``out`` (one panel per margin)."""
    from verify.figures import pyplot, save

    plt = pyplot()
    names = [k for k in OBJECTIVES if k not in result.unavailable]
    rows = sorted(
        result.points + ([result.paper] if result.paper and result.paper not in result.points else []),
        key=lambda q: q.d,
    )
    fig, axes = plt.subplots(len(names), 1, figsize=(6, 2.2 * len(names) + 0.5), sharex=True, squeeze=False)
    for ax, k in zip(axes[:, 0], names, strict=True):
        # Markers only: each is one certified setting; no curve is drawn between settings never computed.
        shown = [q for q in rows if q.grasp == PROVEN and q.margins.get(k) is not None and math.isfinite(q.margins[k])]
        ax.plot([q.d for q in shown], [q.margins[k] for q in shown], "o", color="tab:blue", label="grasp proven")
        for verdict, colour, marker in (("unknown", "tab:orange", "x"), ("refuted", "tab:grey", "v")):
            others = [q.d for q in rows if q.grasp == verdict]
            if others:
                ax.plot(others, [0.0] * len(others), marker, color=colour, label=f"grasp {verdict} (no margin)")
        if result.grasp_range is not None and result.grasp_covered:
            lo, hi = result.grasp_range
            ax.axvspan(lo, hi, color="tab:green", alpha=0.08, lw=0, label=f"grasp proven for every {result.parameter}")
            if k == "d-margin":  # the distance to the covered range's ends is known at every setting of it
                mid = 0.5 * (lo + hi)
                ax.plot([lo, mid, hi], [0.0, mid - lo, 0.0], ls=":", color="tab:green", lw=1, label="to its ends")
        if result.best is not None:
            ax.axvline(result.best.d, color="tab:green", lw=1, label="best")
        if result.paper is not None:
            ax.axvline(result.paper.d, color="tab:red", lw=1, ls="--", label="paper")
        ax.set_ylabel(f"{k} ({OBJECTIVES[k]})")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[0, 0].set_title(f"{result.scenario}: certified margins (lower bounds)")
    axes[-1, 0].set_xlabel(f"{result.parameter} (mm)")
    fig.tight_layout()
    save(fig, out, dpi=120, tight=False)
