"""Sweeps over the hand parameter and the critical settings where verdicts change.

A sweep runs :func:`verify.check.check_setting` at each value of the swept
hand parameter (mm) and puts the closed-form verdicts beside the numeric ones.
Each change of a numeric verdict between ``proven`` and ``refuted`` is then
located by bisection to a bracket ``[lo, hi]`` whose two ends are *proven*
on either side: the true critical setting lies inside. Where the midpoint is
``unknown`` at the sweep's resolution, only the mixed cells that decide are
split, recursively (:mod:`verify.refine`: the cells on q_obj's cheapest chains
to Q_dist, or the cells of small pockets of ``C'_free``); with
``adaptive=False`` it is checked again on finer uniform grids (halving the cell
sizes, within the memory budget) instead. Rows left ``unknown`` by the sweep's
grid are settled the same way.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.clearance import clearance
from cspace.grid import BYTES_PER_CELL
from verify.check import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, _decide_free, check_setting
from verify.refine import RefineBudget, refine_cage, refine_pockets
from verify.scenario import first_given

__all__ = ["SweepRow", "Bracket", "SweepResult", "sweep_values", "scenario_sweep_values", "run_sweep",
           "NUMERIC_KEYS"]

#: Largest grid (cells) of a uniform refinement check during bisection; larger ones are skipped.
REFINEMENT_MAX_CELLS = 40_000_000

#: Limits of each adaptive refinement of a cage at a row or midpoint (cells 2^-6 of the sweep's, mm and degrees).
#: The cell count, not the clock, is what runs out, so that a sweep decides the same on a busy machine.
SWEEP_REFINE_BUDGET = RefineBudget(max_level=6, max_leaves=200_000, seconds=math.inf)
#: Limits of each refinement of Eq. 10 pockets: they are small, so they may be split further.
SWEEP_POCKET_BUDGET = RefineBudget(max_level=10, max_leaves=2_000_000, seconds=math.inf)

#: Numeric verdicts whose transitions are located.
NUMERIC_KEYS = ("q_obj_free", "rigid_caging", "soft_deformation", "grasp", "eq10_soft_ics_empty")
_CLOSED_KEYS = ("rigid_caging", "soft_deformation", "grasp")


@dataclass
class SweepRow:
    """One value of the swept parameter: closed-form booleans and numeric verdicts."""

    d: float
    closed_form: dict | None
    numeric: dict
    cell_mm: float
    cell_deg: float
    seconds: float

    def to_dict(self) -> dict:
        """JSON form of one row."""
        return {"d": self.d, "closed_form": self.closed_form, "numeric": self.numeric,
                "cell_mm": self.cell_mm, "cell_deg": self.cell_deg, "seconds": round(self.seconds, 3)}


@dataclass
class Bracket:
    """Where a numeric verdict changes: decided one way at ``lo``, the other way at ``hi`` (mm).

    For every verdict but Eq. 10 both ends are proofs. For Eq. 10 one end may be
    ``empty at this resolution``, which is not a proof (see :mod:`verify.check`).

    ``kind`` is ``"lower"`` when the statement is refuted below and proven above
    (the lower end of its range), ``"upper"`` when proven below and refuted above.
    """

    key: str
    kind: str
    lo: float
    hi: float
    finest_cell_mm: float
    finest_cell_deg: float
    checks: int
    witness: str = ""

    @property
    def name(self) -> str:
        """``rigid_caging_upper`` and the like."""
        return f"{self.key}_{self.kind}"

    @property
    def width(self) -> float:
        """``hi - lo``, mm."""
        return self.hi - self.lo

    def to_dict(self) -> dict:
        """JSON form: ``lo``, ``hi``, ``width`` and how it was reached."""
        return {"lo": self.lo, "hi": self.hi, "width": self.width, "finest_cell_mm": self.finest_cell_mm,
                "finest_cell_deg": self.finest_cell_deg, "checks": self.checks, "witness": self.witness}


@dataclass
class SweepResult:
    """A sweep, its critical brackets, and the closed-form comparison."""

    scenario: str
    parameter: str
    rows: list
    critical: dict
    closed_form_range: dict | None
    numeric_range: dict
    conservativeness_mm: dict
    conservativeness_bounds_mm: dict = field(default_factory=dict)
    findings: list = field(default_factory=list)
    seconds: float = 0.0
    closed_form_ranges: object = None  # conditions.interval.ConditionRanges, when the scenario has one

    def to_dict(self) -> dict:
        """The JSON document of ``caging-verify sweep --json``."""
        return {"scenario": self.scenario, "parameter": self.parameter, "unit": "mm",
                "rows": [r.to_dict() for r in self.rows],
                "critical": {k: b.to_dict() for k, b in self.critical.items()},
                "closed_form_range": self.closed_form_range, "numeric_range": self.numeric_range,
                "conservativeness_mm": self.conservativeness_mm,
                "conservativeness_bounds_mm": self.conservativeness_bounds_mm, "findings": self.findings,
                "seconds": round(self.seconds, 2)}


def sweep_values(start: float, stop: float, step: float) -> np.ndarray:
    """Values ``start, start + step, ..., <= stop`` (mm), validated."""
    for name, v in (("from", start), ("to", stop), ("step", step)):
        if not math.isfinite(v):
            raise ValueError(f"sweep {name} must be finite (mm), got {v!r}")
    if step <= 0:
        raise ValueError(f"sweep step must be > 0 mm, got {step!r}")
    if stop < start:
        raise ValueError(f"sweep 'to' ({stop} mm) must not be below 'from' ({start} mm)")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 10000:
        raise ValueError(f"sweep of {n} values is too long (at most 10000); use a larger step")
    return np.round(start + step * np.arange(n), 10)


def scenario_sweep_values(scenario, start: float | None = None, stop: float | None = None,
                          step: float | None = None) -> np.ndarray:
    """The swept values (mm): ``start``, ``stop`` and ``step`` as given, each one missing from the scenario's
    ``[sweep]`` table (``from``, ``to``, ``step``)."""
    sw = scenario.sweep
    start, stop, step = (first_given(v, sw.get(k)) for v, k in ((start, "from"), (stop, "to"), (step, "step")))
    if None in (start, stop, step):
        raise ValueError(f"scenario {scenario.name!r} has no [sweep] table: give --from, --to and --step (mm)")
    return sweep_values(start, stop, step)


def with_progress(values, desc: str, progress: bool | None):
    """``values``, in a tqdm progress bar on stderr when ``progress`` (default: when stderr is a terminal)."""
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return values
    from tqdm import tqdm
    return tqdm(values, desc=desc, unit="setting", file=sys.stderr)


def unique_name(critical: dict, name: str) -> str:
    """``name``, numbered when ``critical`` holds it already (a verdict may change more than once)."""
    return name if name not in critical else f"{name}_{sum(k.startswith(name) for k in critical)}"


@dataclass
class _Summary:
    """What a sweep keeps of one check (not its grids)."""

    verdict: dict
    reasons: dict
    cell_mm: float
    cell_deg: float
    cage_window: tuple | None
    seconds: float
    has_eq10: bool


class _Checker:
    """Runs checks of one scenario, caching the object, hand and closed form."""

    def __init__(self, scenario, resolution, angle_resolution, memory_budget_gb, refine_budget=None,
                 pocket_budget=None):
        self.scenario = scenario
        self.refine_budget = refine_budget  # None: no adaptive refinement
        self.pocket_budget = pocket_budget or refine_budget
        self.settled = {}  # (d, "cage" | "eq10") -> verdicts and reasons after adaptive refinement
        self._last = None  # the latest whole check on the sweep's grid, with its cell classes
        self.obj = scenario.object_model()
        self.hand = scenario.hand()
        self.resolution = resolution
        self.angle_resolution = angle_resolution
        self.memory_budget_gb = memory_budget_gb
        self.ranges = None
        if scenario.closed_form and scenario.closed_form_applicability() is None:
            self.ranges = scenario.closed_form_ranges()
        self.count = 0
        self.cache = {}  # verdicts of every check made: brackets of different verdicts share midpoints
        self.reach = {}  # escape maps of the latest whole-window checks, for sub-window checks at the same d

    def check(self, d: float, refine: int = 0, window=None, eq10: bool = True) -> _Summary:
        """The verdicts at ``d`` (mm) on the grid ``2^refine`` times finer; cached, since brackets share points.

        With ``window`` the check is labelled on that sub-window (never deciding Eq. 10) and uses the
        escape map of the whole-window check at ``d``, if kept.
        """
        key = (round(d, 9), refine, window)
        hit = self.cache.get(key)
        if hit is not None and (hit.has_eq10 or not eq10 or window is not None):
            return hit
        self.count += 1
        f = 2.0 ** refine
        budget = self.memory_budget_gb
        if refine or window is not None:  # refinement is for settling a bracket: keep each such grid small
            budget = min(budget, REFINEMENT_MAX_CELLS * BYTES_PER_CELL / 1e9)
        escape_map = self.reach.get(round(d, 9)) if window is not None else None
        result = check_setting(self.obj, self.hand, d, self.scenario.pose, resolution=self.resolution / f,
                               angle_resolution=self.angle_resolution / f, memory_budget_gb=budget,
                               window=window, eq10=eq10 and window is None, escape_map=escape_map)
        summary = _Summary(result.verdict, result.reasons, result.grid.cell_mm, result.grid.cell_deg,
                           result.q_component_window() if result.q_component_over.size else None,
                           result.seconds, eq10 and window is None)
        self.cache[key] = summary
        if refine == 0 and window is None:
            self._last = (round(d, 9), eq10, result)
        if result.q_dist_reach is not None:
            self.reach[round(d, 9)] = result.q_dist_reach
            while len(self.reach) > 4:
                self.reach.pop(next(iter(self.reach)))
        return summary

    def _base_result(self, d: float, eq10: bool):
        """The whole check at ``d`` (mm) on the sweep's grid, with its cell classes (kept or recomputed)."""
        last = self._last
        if last is not None and last[0] == round(d, 9) and (last[1] or not eq10):
            return last[2]
        self.count += 1
        result = check_setting(self.obj, self.hand, d, self.scenario.pose, resolution=self.resolution,
                               angle_resolution=self.angle_resolution, memory_budget_gb=self.memory_budget_gb,
                               eq10=eq10)
        self._last = (round(d, 9), eq10, result)
        return result

    def settle(self, d: float, key: str):
        """``(verdict, reason, cell_mm, cell_deg)`` of ``key`` at ``d`` (mm) after adaptive refinement.

        ``None`` without a refinement budget or for a key that refinement does not decide.
        """
        if self.refine_budget is None or key == "q_obj_free":
            return None
        kind = "eq10" if key == "eq10_soft_ics_empty" else "cage"
        hit = self.settled.get((round(d, 9), kind))
        if hit is None:
            result = self._base_result(d, eq10=kind == "eq10")
            if kind == "cage":
                rc = refine_cage(self.obj, self.hand, result, self.refine_budget)
                hit = (rc.verdict, rc.reasons, rc.finest_cell_mm, rc.finest_cell_deg)
            else:
                v, why = refine_pockets(self.obj, self.hand, result, self.pocket_budget, self.refine_budget)
                f = 2.0 ** self.pocket_budget.max_level
                hit = ({key: v}, {key: why}, result.grid.cell_mm / f, result.grid.cell_deg / f)
            self.settled[(round(d, 9), kind)] = hit
        verdict, reasons, cell_mm, cell_deg = hit
        return verdict[key], reasons[key], cell_mm, cell_deg

    def closed_form(self, d: float) -> dict | None:
        if self.ranges is None:
            return None
        return {"rigid_caging": self.ranges.rigid_caging.contains(d),
                "soft_deformation": self.ranges.soft_deformation.contains(d),
                "grasp": self.ranges.grasp.contains(d)}


def _transitions(rows: list, key: str):
    """Pairs of neighbouring decided rows (only ``unknown`` between) whose verdicts differ.

    For Eq. 10 "empty at this resolution" counts as decided: its brackets are
    proven on the pocket side only.
    """
    decided_values = (PROVEN, REFUTED, EMPTY_AT_RESOLUTION) if key == "eq10_soft_ics_empty" else (PROVEN, REFUTED)
    decided = [(r.d, r.numeric[key]) for r in rows if r.numeric[key] in decided_values]
    for (d0, v0), (d1, v1) in zip(decided, decided[1:]):
        if v0 != v1:
            yield d0, v0, d1, v1


def _shrink(decide, lo: float, v_lo: str, hi: float, v_hi: str, *, tolerance: float, deadline: float,
            hints=()):
    """Shrink ``[lo, hi]`` (verdict ``v_lo`` at lo, ``v_hi`` at hi) towards ``tolerance`` mm.

    ``hints`` are settings (mm) to try first, where the change is expected; where they are not
    decided either way they are left out (any decided setting is a valid end, so hints never
    affect soundness, only how many checks the bracket takes).

    ``decide(d)`` returns ``(verdict, witness)``. A midpoint that is neither
    ``v_lo`` nor ``v_hi`` joins an undecided band ``[band_lo, band_hi]``;
    bisection then goes on in the gaps between the band and each decided end,
    so the bracket closes in on the band that resolution cannot decide.

    Returns ``(lo, hi, witness, evaluations)``.
    """
    band_lo = band_hi = None
    witness = ""
    evaluations = 0
    for mid in sorted(hints):
        if not lo < mid < hi or hi - lo <= tolerance:
            continue
        v, why = decide(mid)
        evaluations += 1
        if v == v_lo:
            lo = mid
        elif v == v_hi:
            hi = mid
            witness = why
    while hi - lo > tolerance and time.perf_counter() < deadline:
        if band_lo is None:
            mid = 0.5 * (lo + hi)
        elif band_lo - lo >= hi - band_hi:
            mid = 0.5 * (lo + band_lo)
        else:
            mid = 0.5 * (band_hi + hi)
        if min(mid - lo, hi - mid) < 1e-9:
            break
        v, why = decide(mid)
        evaluations += 1
        if v == v_lo:
            lo = mid
        elif v == v_hi:
            hi = mid
            witness = why
        else:
            band_lo = mid if band_lo is None else min(band_lo, mid)
            band_hi = mid if band_hi is None else max(band_hi, mid)
        if band_lo is not None:  # keep the band inside the bracket; drop it once it is left behind
            band_lo, band_hi = max(band_lo, lo), min(band_hi, hi)
            if band_lo >= band_hi and not (lo < band_lo < hi):
                band_lo = band_hi = None
        if band_lo is not None and (band_lo - lo) <= tolerance / 4 and (hi - band_hi) <= tolerance / 4:
            break
    return lo, hi, witness, evaluations


#: Keys whose "proven" side is a cage, which a sub-window around the cage can settle (local refinement).
_CAGE_KEYS = ("rigid_caging", "soft_deformation", "grasp")


def _bisect(checker: _Checker, key: str, lo: float, v_lo: str, hi: float, v_hi: str, *,
            tolerance: float, max_refine: int, deadline: float, hints=()) -> Bracket:
    """Bracket the change of a numeric verdict, refining where the sweep's grid cannot decide.

    Each midpoint is first checked on the sweep's grid. When that is
    ``unknown``, the mixed cells that decide are split (:meth:`_Checker.settle`), or,
    without adaptive refinement: when the verdict's proven side is a cage, the check is repeated
    on finer grids over a sub-window around the cage found at the proven end
    (local refinement: a component closed inside the sub-window is closed
    everywhere). Last, the whole window is checked on grids up to ``2^max_refine``
    times finer, within the memory budget.
    """
    finest = [checker.resolution, checker.angle_resolution]
    cage = {}
    start_count = checker.count

    def note(result):
        finest[0] = min(finest[0], result.cell_mm)
        finest[1] = min(finest[1], result.cell_deg)
        if result.verdict["rigid_caging"] == PROVEN and result.cage_window is not None:
            cage["window"] = result.cage_window

    eq10 = key == "eq10_soft_ics_empty"

    def decide(d):
        result = checker.check(d, eq10=eq10)
        note(result)
        # "empty at this resolution" is no proof: refinement may still find a pocket behind mixed cells.
        if result.verdict[key] != UNKNOWN and not (eq10 and result.verdict[key] == EMPTY_AT_RESOLUTION
                                                   and checker.refine_budget is not None):
            return result.verdict[key], result.reasons[key]
        settled = checker.settle(d, key)
        if settled is not None:  # adaptive refinement replaces the uniform finer grids below
            v, why, cell_mm, cell_deg = settled
            finest[0], finest[1] = min(finest[0], cell_mm), min(finest[1], cell_deg)
            return (v, why) if v != UNKNOWN else (UNKNOWN, "")
        if key in _CAGE_KEYS and "window" in cage:
            x0, x1, y0, y1, t0, t1 = cage["window"]
            margin = 0.1 * max(x1 - x0, y1 - y0) + checker.resolution
            window = (x0 - margin, x1 + margin, y0 - margin, y1 + margin)
            if t0 is not None:  # the cage's theta arc, widened likewise
                t_margin = 0.1 * (t1 - t0) + 2 * checker.angle_resolution
                window += (t0 - t_margin, t1 + t_margin)
            for level in range(1, max_refine + 3):
                try:
                    result = checker.check(d, level, window=window)
                except (MemoryError, ValueError):
                    break
                note(result)
                if result.verdict[key] != UNKNOWN:
                    return result.verdict[key], result.reasons[key]
        for level in range(1, max_refine + 1):
            try:
                result = checker.check(d, level, eq10=eq10)
            except MemoryError:
                break
            note(result)
            if result.verdict[key] != UNKNOWN:
                return result.verdict[key], result.reasons[key]
        return UNKNOWN, ""

    for d in (lo, hi):  # the proven end's cage, for local refinement
        if key in _CAGE_KEYS and not cage:
            note(checker.check(d, eq10=eq10))
    lo, hi, witness, _ = _shrink(decide, lo, v_lo, hi, v_hi, tolerance=tolerance, deadline=deadline,
                                 hints=hints)
    kind = "upper" if v_lo in (PROVEN, EMPTY_AT_RESOLUTION) else "lower"
    return Bracket(key, kind, lo, hi, finest[0], finest[1], checker.count - start_count, witness)


def _bisect_exact_free(checker: _Checker, lo: float, v_lo: str, hi: float, v_hi: str, *,
                       tolerance: float) -> Bracket:
    """Bracket the change of ``q_obj_free``, which is decided exactly at q_obj: no grid is needed."""
    obj, hand, q = checker.obj, checker.hand, checker.scenario.pose
    err = obj.polygonization_error

    def decide(d):
        c = float(clearance(obj.rigid, hand.centres(d), hand.rigid_radii, [q])[0])
        v = _decide_free(c, err)
        return v, f"rigid clearance at q_obj {c:.6f} mm"

    lo, hi, witness, n = _shrink(decide, lo, v_lo, hi, v_hi, tolerance=tolerance, deadline=math.inf)
    kind = "upper" if v_lo == PROVEN else "lower"
    return Bracket("q_obj_free", kind, lo, hi, 0.0, 0.0, n, witness or "exact clearance at q_obj")


def run_sweep(scenario, values=None, *, resolution: float | None = None, angle_resolution: float | None = None,
              tolerance: float = 0.1, max_refine: int = 2, time_limit: float = 120.0,
              memory_budget_gb: float | None = None, progress: bool | None = None,
              adaptive: bool = True, refine_budget: RefineBudget | None = None) -> SweepResult:
    """Sweep ``scenario`` over ``values`` (mm) and bracket every transition of every numeric verdict.

    Parameters
    ----------
    scenario : Scenario
    values : array_like, optional
        Hand parameter values, mm; default from the scenario's ``[sweep]`` table.
    resolution, angle_resolution : float, optional
        Cell sizes of the sweep rows (mm, degrees); default the scenario's
        ``[sweep]`` table's, else its ``[grid]``'s.
    tolerance : float
        Bisection stops when a bracket is at most this wide, mm.
    max_refine : int
        Without adaptive refinement: how many times a bracket's midpoint may be
        re-checked on a grid with halved cell sizes when it is ``unknown``.
    time_limit : float
        Seconds after which bisection stops refining brackets (they stay sound).
    memory_budget_gb : float, optional
        Largest grid, GB.
    progress : bool, optional
        Show a progress bar on stderr; default when stderr is a terminal.
    adaptive : bool
        Settle ``unknown`` rows and midpoints by splitting only the mixed cells that
        decide (:mod:`verify.refine`); False re-checks midpoints on finer uniform grids.
    refine_budget : RefineBudget, optional
        Limits of each adaptive refinement (default ``SWEEP_REFINE_BUDGET``).
    """
    start = time.perf_counter()
    g, sw = scenario.grid, scenario.sweep
    checker = _Checker(scenario, first_given(resolution, sw.get("resolution"), g.get("resolution"), 0.5),
                       first_given(angle_resolution, sw.get("angle_resolution"), g.get("angle_resolution"), 0.5),
                       first_given(memory_budget_gb, g.get("memory_budget_gb"), 4.0),
                       (refine_budget or SWEEP_REFINE_BUDGET) if adaptive else None,
                       (refine_budget or SWEEP_POCKET_BUDGET) if adaptive else None)
    values = [float(v) for v in (scenario_sweep_values(scenario) if values is None else values)]
    if progress is None:
        progress = sys.stderr.isatty()
    rows = []
    for d in with_progress(values, f"sweep {scenario.name}", progress):
        result = checker.check(d)
        numeric = dict(result.verdict)
        t = time.perf_counter()
        _settle_row(checker, d, numeric)
        rows.append(SweepRow(d, checker.closed_form(d), numeric, result.cell_mm, result.cell_deg,
                             result.seconds + time.perf_counter() - t))

    deadline = start + time_limit
    critical = {}
    pairs = [(key, t) for key in NUMERIC_KEYS for t in _transitions(rows, key)]
    bar = None
    if progress and pairs:
        from tqdm import tqdm
        bar = tqdm(total=len(pairs), desc="critical settings", unit="bracket", file=sys.stderr)
    for key, (d0, v0, d1, v1) in pairs:
        if key == "q_obj_free":
            b = _bisect_exact_free(checker, d0, v0, d1, v1, tolerance=min(tolerance, 1e-3))
        else:
            # Where q_obj stops overlapping a finger, a cage may start: try just past that (exact) bracket.
            hints = [v for c in critical.values() if c.key == "q_obj_free" and c.kind == "lower" for v in (c.lo, c.hi)] \
                if key in _CAGE_KEYS and v0 == REFUTED else []
            b = _bisect(checker, key, d0, v0, d1, v1, tolerance=tolerance, max_refine=max_refine,
                        deadline=deadline, hints=hints)
        critical[unique_name(critical, b.name)] = b
        if bar:
            bar.update()
    if bar:
        bar.close()

    closed_range, numeric_range, bounds, findings = _compare(checker, rows, critical)
    # The headline number: how much of the true range each closed-form end is proven to give away
    # (its lower bound; negative when the bracket straddles the closed-form end).
    conservativeness = {end: v["at_least"] for end, v in bounds.items()}
    return SweepResult(scenario.name, scenario.parameter, rows, critical, closed_range, numeric_range,
                       conservativeness, bounds, findings, time.perf_counter() - start, checker.ranges)


def _settle_row(checker: _Checker, d: float, numeric: dict) -> None:
    """Replace the row's ``unknown`` verdicts (and Eq. 10's "empty at this resolution", which is no proof)
    by what adaptive refinement decides (in place)."""
    for key in ("rigid_caging", "soft_deformation", "grasp", "eq10_soft_ics_empty"):
        if numeric[key] == UNKNOWN or (key == "eq10_soft_ics_empty" and numeric[key] == EMPTY_AT_RESOLUTION):
            settled = checker.settle(d, key)
            if settled is not None:
                numeric[key] = settled[0]


def _compare(checker: _Checker, rows, critical):
    """Closed-form grasp range against the numeric one: how much each closed-form end gives away."""
    lower = critical.get("grasp_lower")
    upper = critical.get("grasp_upper")
    numeric_range = {"lower": lower.to_dict() if lower else None, "upper": upper.to_dict() if upper else None}
    if checker.ranges is None:
        return None, numeric_range, {}, []
    g = checker.ranges.grasp
    closed = {"lower": g.lower, "lower_inclusive": g.lower_inclusive, "upper": g.upper,
              "upper_inclusive": g.upper_inclusive,
              "binding": {"lower": g.lower_binding, "upper": g.upper_binding}}
    conservativeness, findings = {}, []
    # The true lower end lies in [lower.lo, lower.hi]; the closed form starts at g.lower.
    if lower and g.lower is not None:
        conservativeness["lower"] = {"at_least": g.lower - lower.hi, "at_most": g.lower - lower.lo}
        if g.lower < lower.lo or (g.lower == lower.lo and g.lower_inclusive):
            findings.append(f"closed-form lower end {g.lower:.3f} mm is not sound: the grasp is refuted at "
                            f"{lower.lo:.3f} mm ({lower.witness})")
    if upper and g.upper is not None:
        conservativeness["upper"] = {"at_least": upper.lo - g.upper, "at_most": upper.hi - g.upper}
        if g.upper > upper.hi or (g.upper == upper.hi and g.upper_inclusive):
            findings.append(f"closed-form upper end {g.upper:.3f} mm is not sound: the grasp is refuted at "
                            f"{upper.hi:.3f} mm ({upper.witness})")
    for r in rows:
        if r.closed_form and r.closed_form["grasp"] and r.numeric["grasp"] == REFUTED:
            findings.append(f"at {r.d:g} mm the closed form claims a grasp that the verifier refutes")
    return closed, numeric_range, conservativeness, findings
