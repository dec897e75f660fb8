"""Sweeps of the four-bar loop over ``d_mn`` (mm) and the brackets of its critical settings.

The rows are :func:`verify.loop_check.check_loop` at each value; every change of
a verdict between ``proven`` and ``refuted`` is bisected (the bisection of
:mod:`verify.sweep`) to a bracket ``[lo, hi]`` decided on both sides. A midpoint
that is ``unknown`` is checked again with more levels of refinement of the
undecided cells. The numeric grasp range is then put beside Eq. 25: how many mm
each closed-form end gives away (an interval, since the true end lies in its
bracket), and a finding, with the witness configuration (x mm, y mm, theta deg,
phi deg), wherever they differ beyond the brackets.
"""

from __future__ import annotations

import json
import time

from verify.check import PROVEN, REFUTED, UNKNOWN
from verify.loop_check import DEFAULT_REFINE_LEVELS, check_loop, loop_from_scenario
from verify.scenario import first_given
from verify.sweep import (Bracket, SweepResult, SweepRow, _compare, _shrink, scenario_sweep_values, unique_name,
                          with_progress)

__all__ = ["run_loop_sweep", "print_loop_sweep", "LOOP_KEYS"]

#: Verdicts of the loop whose transitions are bracketed.
LOOP_KEYS = ("rigid_caging", "soft_deformation", "grasp")


class _LoopChecker:
    """Cached loop checks of one scenario; ``ranges``: the closed form (for :func:`verify.sweep._compare`)."""

    def __init__(self, scenario, resolution, angle_resolution, memory_budget_gb):
        self.scenario = scenario
        self.loop = loop_from_scenario(scenario)
        self.hand = scenario.hand()
        self.resolution, self.angle_resolution = resolution, angle_resolution
        self.memory_budget_gb = memory_budget_gb
        self.ranges = (scenario.closed_form_ranges()
                       if scenario.closed_form and scenario.closed_form_applicability() is None else None)
        self.cache = {}
        self.count = 0

    def check(self, d: float, refine: int = DEFAULT_REFINE_LEVELS):
        key = (round(d, 9), refine)
        if key not in self.cache:
            self.count += 1
            r = check_loop(
                self.loop,
                self.hand,
                d,
                resolution=self.resolution,
                angle_resolution=self.angle_resolution,
                memory_budget_gb=self.memory_budget_gb,
                refine=refine,
                label=False,
            )
            r.code = None  # keep the verdicts, not the grid
            self.cache[key] = r
        return self.cache[key]

    def decided(self, d: float, key: str, max_refine: int):
        """The check at ``d`` deciding ``key``, refining up to ``max_refine`` levels (else the last)."""
        r = self.check(d)
        if r.verdict[key] == UNKNOWN and max_refine > DEFAULT_REFINE_LEVELS:
            r = self.check(d, max_refine)
        return r

    def closed_form(self, d: float):
        if self.ranges is None:
            return None
        return {k: getattr(self.ranges, k).contains(d) for k in LOOP_KEYS}


def _transitions(rows, key):
    decided = [(r.d, r.numeric[key]) for r in rows if r.numeric[key] in (PROVEN, REFUTED)]
    for (d0, v0), (d1, v1) in zip(decided, decided[1:], strict=False):
        if v0 != v1:
            yield d0, v0, d1, v1


def _witness_of(result) -> dict | None:
    """The configuration that decided a check: a soft-free one if found, else the rigid-caging witness."""
    return result.witnesses.get("soft_free") or result.witnesses.get("rigid_caging")


def run_loop_sweep(
    scenario,
    values=None,
    *,
    resolution: float | None = None,
    angle_resolution: float | None = None,
    tolerance: float = 0.1,
    max_refine: int = 8,
    time_limit: float = 120.0,
    memory_budget_gb: float | None = None,
    progress: bool | None = None,
) -> SweepResult:
    """Sweep a four-bar scenario over ``values`` of ``d_mn`` (mm) and bracket each transition.

    Parameters
    ----------
    scenario : Scenario
        A scenario whose ``[object]`` is ``shape = "four_bar"``.
    values : array_like, optional
        ``d_mn`` values, mm; default from the scenario's ``[sweep]`` table.
    resolution, angle_resolution : float, optional
        Cells of the rows: mm in x and y, degrees in theta and phi; default the
        ``[sweep]`` table's, else the ``[grid]``'s, else 1 mm and 1 degree.
    tolerance : float
        Bisect each bracket down to this width, mm.
    max_refine : int
        Levels of refinement of the undecided cells for a midpoint that is
        ``unknown`` with the default levels (each halves the cells in all four axes).
    time_limit : float
        Seconds after which bisection stops (the brackets stay sound).
    memory_budget_gb : float, optional
    progress : bool, optional
        A progress bar on stderr; default when stderr is a terminal.

    Returns
    -------
    SweepResult
        As :func:`verify.sweep.run_sweep`'s, with the verdicts ``rigid_caging``,
        ``soft_deformation`` and ``grasp`` in each row.
    """
    start = time.perf_counter()
    g, sw = scenario.grid, scenario.sweep
    checker = _LoopChecker(
        scenario,
        first_given(resolution, sw.get("resolution"), g.get("resolution"), 1.0),
        first_given(angle_resolution, sw.get("angle_resolution"), g.get("angle_resolution"), 1.0),
        first_given(memory_budget_gb, g.get("memory_budget_gb"), 4.0),
    )
    values = [float(v) for v in (scenario_sweep_values(scenario) if values is None else values)]
    rows = []
    for d in with_progress(values, f"sweep {scenario.name}", progress):
        r = checker.check(d)
        rows.append(
            SweepRow(
                d,
                checker.closed_form(d),
                dict(r.verdict),
                r.grid.cell_mm if r.grid else checker.resolution,
                r.grid.cell_theta_deg if r.grid else checker.angle_resolution,
                r.seconds,
            )
        )
    deadline = start + time_limit
    critical = {}
    for key in LOOP_KEYS:
        for d0, v0, d1, v1 in _transitions(rows, key):
            before = checker.count
            finest = [checker.resolution, checker.angle_resolution]

            def decide(d, key=key, finest=finest):
                r = checker.decided(d, key, max_refine)
                for refined in r.cells.get("refined", {}).values():  # the finest boxes this check split into
                    finest[0] = min(finest[0], 2 * refined["finest_half_mm"])
                    finest[1] = min(finest[1], 2 * refined["finest_half_deg"])
                return r.verdict[key], r.reasons[key]

            lo, hi, why, _ = _shrink(decide, d0, v0, d1, v1, tolerance=tolerance, deadline=deadline)
            kind = "upper" if v0 == PROVEN else "lower"
            b = Bracket(key, kind, lo, hi, finest[0], finest[1], checker.count - before, why)
            critical[unique_name(critical, b.name)] = b
    closed_range, numeric_range, bounds, findings = _compare(checker, rows, critical)
    findings += _conservative_findings(checker, critical, max_refine)
    conservativeness = {end: v["at_least"] for end, v in bounds.items()}
    result = SweepResult(
        scenario.name,
        scenario.parameter,
        rows,
        critical,
        closed_range,
        numeric_range,
        conservativeness,
        bounds,
        findings,
        time.perf_counter() - start,
        checker.ranges,
    )
    result.witnesses = {
        name: {
            "lo": _witness_of(checker.decided(b.lo, b.key, max_refine)),
            "hi": _witness_of(checker.decided(b.hi, b.key, max_refine)),
        }
        for name, b in critical.items()
    }
    return result


def _conservative_findings(checker, critical, max_refine) -> list:
    """Closed-form ends that give away a setting the verifier proves, with the witness configuration there."""
    findings = []
    g = checker.ranges.grasp if checker.ranges else None
    if g is None:
        return findings
    upper, lower = critical.get("grasp_upper"), critical.get("grasp_lower")
    if upper and g.upper is not None and upper.lo > g.upper:
        w = checker.decided(upper.lo, "grasp", max_refine).witnesses["rigid_caging"]
        findings.append(
            f"the closed-form upper end {g.upper:.3f} mm is conservative: the grasp is proven at "
            f"{upper.lo:.3f} mm, loop at {_config(w)}"
        )
    if lower and g.lower is not None and lower.hi < g.lower:
        w = checker.decided(lower.hi, "grasp", max_refine).witnesses["rigid_caging"]
        findings.append(
            f"the closed-form lower end {g.lower:.3f} mm is conservative: the grasp is proven at "
            f"{lower.hi:.3f} mm, loop at {_config(w)}"
        )
    return findings


def _config(w) -> str:
    if not w:
        return "-"
    return (
        f"(x {w['x_mm']:.4f} mm, y {w['y_mm']:.4f} mm, theta {w['theta_deg']:.4f} deg, "
        f"phi {w['phi_deg']:.4f} deg)"
    )


def print_loop_sweep(result: SweepResult, *, as_json: bool = False) -> int:
    """Print a loop sweep as text (or one JSON object); return the exit code 0."""
    if as_json:
        doc = result.to_dict()
        doc["witnesses"] = getattr(result, "witnesses", {})
        print(json.dumps(doc, indent=2))
        return 0
    short = {PROVEN: "yes", REFUTED: "no", UNKNOWN: "?"}
    name = result.parameter
    print(
        f"scenario {result.scenario}: sweep of {name} (mm), {len(result.rows)} settings, "
        f"{result.seconds:.1f} s"
    )
    print(f"  {name:>8}  {'closed form: cage soft grasp':<30}  numeric: cage soft grasp")
    for r in result.rows:
        cf = " ".join("yes" if r.closed_form[k] else "no" for k in LOOP_KEYS) if r.closed_form else "-"
        print(f"  {r.d:>8.3f}  {cf:<30}  {' '.join(short[r.numeric[k]] for k in LOOP_KEYS)}")
    print("critical settings (the verdict changes inside [lo, hi], mm):")
    for n, b in result.critical.items():
        w = getattr(result, "witnesses", {}).get(n, {})
        print(f"  {b.name:<24} [{b.lo:.3f}, {b.hi:.3f}]  width {b.width:.3f} mm  ({b.checks} checks)")
        for end in ("lo", "hi"):
            if w.get(end):
                print(f"    witness at {end}: loop at {_config(w[end])}")
    if result.closed_form_range:
        c = result.closed_form_range
        print(f"closed-form grasp range (Eq. 25): {c['lower']:.3f} < {name} <= {c['upper']:.3f} mm")
        for end, v in result.conservativeness_bounds_mm.items():
            print(f"  {end} end gives away {v['at_least']:.3f} .. {v['at_most']:.3f} mm of the true range")
    for f in result.findings:
        print(f"  FINDING: {f}")
    return 0
