"""One sweep for every kind: rows over the hand parameter, brackets of every change, the closed form beside.

A sweep checks the scenario at each value of the swept hand parameter ``d``
(mm) through its :class:`~verify.interface.Verifier`, settles the rows' undecided
verdicts (:meth:`~verify.interface.Verifier.settle`), then locates every change
of every verdict by bisection to a bracket ``[lo, hi]`` decided on both sides:
the true critical setting lies inside. A midpoint that the check leaves
undecided is settled in the same way; one that stays undecided joins an
undecided band, and bisection goes on beside it, so the bracket closes in on
what the budget cannot decide and says why (:attr:`~verify.verdicts.Bracket.limited_by`).

Monotonicity is used only where a kind declares it (``Verifier.monotone``):
the report then says that a verdict holds on the whole side of its bracket.
The numeric ranges are put beside the paper's closed form, when it applies:
how many mm each closed-form end gives away (an interval, since the true end
lies in a bracket), or a finding where it is not sound.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.tolerances import DEFAULT_TOLERANCE_MM, EXACT_TOLERANCE_MM
from verify.coverage import cover_runs
from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, Bracket, Budget, CheckResult, Limit

__all__ = ["SweepRow", "SweepResult", "run_sweep", "sweep_values", "scenario_sweep_values", "DEFAULT_TOLERANCE_MM"]

#: Longest sweep, values.
MAX_SWEEP_VALUES = 10_000
#: Rows a default sweep may add beyond each end of its range (each step twice the last).
MAX_EXTENSIONS = 5


@dataclass
class SweepRow:
    """One value of the swept parameter: the closed form's booleans and the numeric verdicts (mm)."""

    d: float
    closed_form: dict | None
    numeric: dict
    cell_mm: float | None
    cell_deg: float | None
    seconds: float
    #: Why each verdict left ``unknown`` is undecided (the check's or its refinement's reason).
    unknown_reasons: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON form of one row."""
        return {
            "d": self.d,
            "closed_form": self.closed_form,
            "numeric": {k: str(v) for k, v in self.numeric.items()},
            "cell_mm": self.cell_mm,
            "cell_deg": self.cell_deg,
            "seconds": round(self.seconds, 3),
        }


@dataclass
class SweepResult:
    """A sweep, its critical brackets and the closed-form comparison (lengths mm).

    Attributes
    ----------
    scenario, kind, parameter : str
    rows : list of SweepRow
    critical : dict of str to Bracket
        Every change of every verdict, named ``<key>_<lower|upper>`` (numbered
        when a verdict changes more than once).
    closed_form_range : dict or None
        The closed-form grasp range, when the closed form applies.
    closed_form_note : str or None
        Why the scenario's closed form does not apply, when it does not.
    numeric_range : dict
        The grasp's lower and upper brackets.
    conservativeness_mm : dict
        ``lower`` / ``upper``: how much of the true grasp range each closed-form
        end is proven to give away at least (negative: the bracket straddles it).
    conservativeness_bounds_mm : dict
        ``lower`` / ``upper``: ``at_least`` .. ``at_most``, mm.
    conservativeness_by_verdict_mm : dict
        The same for each of rigid caging, soft deformation and grasp.
    findings : list of str
        Where the closed form is not sound: it claims a setting the verifier refutes.
    conservative : list of str
        Where a closed-form end gives away settings the verifier proves, and by how much (mm).
    monotone : dict
        The kind's monotone verdicts (key -> ``"holds below"`` / ``"holds above"``).
    """

    scenario: str
    kind: str
    parameter: str
    rows: list
    critical: dict
    closed_form_range: dict | None
    numeric_range: dict
    conservativeness_mm: dict
    conservativeness_bounds_mm: dict = field(default_factory=dict)
    conservativeness_by_verdict_mm: dict = field(default_factory=dict)
    findings: list = field(default_factory=list)
    conservative: list = field(default_factory=list)
    seconds: float = 0.0
    closed_form_ranges: object = None
    closed_form_note: str | None = None
    monotone: dict = field(default_factory=dict)
    labels: dict = field(default_factory=dict)
    tolerance: float = DEFAULT_TOLERANCE_MM
    closed_form_by_verdict: dict = field(default_factory=dict)
    #: What the verifier says of the object (size against the cells, notes, warnings), lines of text.
    object_lines: list = field(default_factory=list)
    #: Every range of every verdict, covered by interval proofs where the kind has an argument
    #: (:class:`verify.coverage.VerdictInterval`, mm).
    intervals: list = field(default_factory=list)
    #: The covering's cost and argument: ``checks``, ``seconds``, ``argument`` (None: points only).
    coverage: dict = field(default_factory=dict)
    #: Rows added beyond the sweep's ends: ``low`` / ``high`` -> ``{"added": [mm], "settled": bool, "why"}``.
    extension: dict = field(default_factory=dict)
    #: Seconds the bisection (and again the covering) might take, s.
    time_limit: float | None = None

    def to_dict(self) -> dict:
        """The JSON document of ``caging-verify sweep --json`` (the same keys for every kind)."""
        from verify.report import answer_lines

        thresholds = {
            b.key: {
                "lo": b.lo,
                "hi": b.hi,
                "width": b.width,
                "checks": b.checks,
                "note": b.limited_by or "",
                "holds": self.monotone[b.key],
            }
            for b in self.critical.values()
            if b.key in self.monotone
        }
        return {
            "scenario": self.scenario,
            "kind": self.kind,
            "parameter": self.parameter,
            "unit": "mm",
            "tolerance_mm": self.tolerance,
            "rows": [r.to_dict() for r in self.rows],
            "critical": {k: b.to_dict() for k, b in self.critical.items()},
            "closed_form_range": self.closed_form_range,
            "closed_form_note": self.closed_form_note,
            "numeric_range": self.numeric_range,
            "conservativeness_mm": self.conservativeness_mm,
            "conservativeness_bounds_mm": self.conservativeness_bounds_mm,
            "conservativeness_by_verdict_mm": self.conservativeness_by_verdict_mm,
            "closed_form_by_verdict": self.closed_form_by_verdict,
            "monotone": self.monotone,
            "thresholds": thresholds,
            "findings": self.findings,
            "conservative": self.conservative,
            "intervals": [iv.to_dict() for iv in self.intervals],
            "coverage": dict(self.coverage),
            "extension": dict(self.extension),
            "answer": answer_lines(self),
            "object": list(self.object_lines),
            "seconds": round(self.seconds, 2),
        }

    def to_json(self) -> str:
        """The text of ``caging-verify sweep --json`` (:meth:`to_dict` as indented JSON)."""
        import json

        return json.dumps(self.to_dict(), indent=2, allow_nan=False)


def sweep_values(start: float, stop: float, step: float) -> np.ndarray:
    """Values ``start, start + step, ..., <= stop`` (mm), validated."""
    for name, v in (("from", start), ("to", stop), ("step", step)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not math.isfinite(v):
            raise ValueError(f"sweep {name} must be a finite number (mm), got {v!r}")
    if step <= 0:
        raise ValueError(f"sweep step must be > 0 mm, got {step!r}")
    if stop < start:
        raise ValueError(f"sweep 'to' ({stop} mm) must not be below 'from' ({start} mm)")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_SWEEP_VALUES:
        raise ValueError(f"sweep of {n} values is too long (at most {MAX_SWEEP_VALUES}); use a larger step")
    return np.round(start + step * np.arange(n), 10)


def scenario_sweep_values(
    scenario, start: float | None = None, stop: float | None = None, step: float | None = None
) -> np.ndarray:
    """The swept values (mm): ``start``, ``stop`` and ``step`` as given, else from the ``[sweep]`` table."""
    sw = scenario.sweep
    start, stop, step = (sw.get(k) if v is None else v for v, k in ((start, "from"), (stop, "to"), (step, "step")))
    if None in (start, stop, step):
        raise ValueError(
            f"scenario {scenario.name!r} has no [sweep] table (from, to, step): give --from, --to and --step (mm)"
        )
    return sweep_values(start, stop, step)


def with_progress(values, desc: str, progress: bool | None, unit: str = "setting"):
    """``values``, in a tqdm progress bar on stderr when ``progress`` (default: when stderr is a terminal)."""
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return values
    from tqdm import tqdm

    return tqdm(values, desc=desc, unit=unit, file=sys.stderr)


def _undecided(v) -> bool:
    return v in (UNKNOWN, EMPTY_AT_RESOLUTION)


class _Decider:
    """Cached checks and settled verdicts of one verifier: brackets of different verdicts share points."""

    def __init__(self, verifier, budget: Budget, adaptive_rows: bool = True):
        self.verifier = verifier
        self.budget = budget
        self.results: dict = {}  # d -> [(verdict keys decided, or None for all, CheckResult)]
        self.settled: dict = {}  # (d, key) -> Settled or None
        self.checks = 0
        self.finest: dict = {}  # d -> (cell_mm, cell_deg) finest behind its verdicts

    def check(self, d: float, keys=None) -> CheckResult:
        """The check at ``d`` (mm) deciding ``keys`` (None: the whole report), reusing one that covers them."""
        dk = round(d, 9)
        wanted = None if keys is None else frozenset(keys)
        for have, result in self.results.get(dk, ()):
            if have is None or (wanted is not None and wanted <= have):
                return result
        self.checks += 1
        # Keep the verdicts, not the kind's arrays: a sweep holds many results.
        result = dataclasses.replace(self.verifier.check(d, self.budget, keys=keys), native=None)
        # The check may decide more than was asked (the kind says which): reuse it for those too.
        self.results.setdefault(dk, []).append((self.verifier.decided_with(keys), result))
        return result

    def settle(self, d: float, key: str):
        dk = (round(d, 9), key)
        if dk not in self.settled:
            self.checks += 1
            self.settled[dk] = self.verifier.settle(d, key, self.budget)
        return self.settled[dk]

    def decide(self, d: float, key: str):
        """``(verdict, reason, settled)`` of ``key`` at ``d``: the check's, settled when it is undecided."""
        r = self.check(d, keys=(key,))
        v, why = r.verdict[key], r.reasons[key]
        s = None
        if _undecided(v):
            s = self.settle(d, key)
            if s is not None and (s.verdict in (PROVEN, REFUTED) or v == UNKNOWN):
                v, why = s.verdict, s.reason
        return v, why, s


def _transitions(rows: list, key: str):
    """Neighbouring decided rows (only ``unknown`` between) whose verdicts differ.

    "empty at this resolution" counts as decided: such a bracket is one-sided.
    """
    decided = [(r.d, r.numeric[key]) for r in rows if r.numeric[key] != UNKNOWN]
    for (d0, v0), (d1, v1) in zip(decided, decided[1:], strict=False):
        if v0 != v1:
            yield d0, v0, d1, v1


def _shrink(decide, lo: float, v_lo: str, hi: float, v_hi: str, *, tolerance: float, deadline: float, hints=()):
    """Shrink ``[lo, hi]`` (verdict ``v_lo`` at lo, ``v_hi`` at hi, mm) towards ``tolerance`` mm.

    ``decide(d)`` returns ``(verdict, witness, limited_by)``. A midpoint that is
    neither ``v_lo`` nor ``v_hi`` joins an undecided band ``[band_lo, band_hi]``;
    bisection then goes on in the gaps between the band and each decided end,
    so the bracket closes in on the band that the budget cannot decide.
    ``hints`` are settings (mm) to try first; any decided setting is a valid
    end, so hints never affect soundness, only the number of checks.

    Returns ``(lo, hi, witness, evaluations, limited_by)``.
    """
    band_lo = band_hi = None
    witness, limit = "", None
    evaluations = 0
    for mid in sorted(hints):
        if not lo < mid < hi or hi - lo <= tolerance:
            continue
        if time.perf_counter() >= deadline:
            break
        v, why, _ = decide(mid)
        evaluations += 1
        if v == v_lo:
            lo = mid
        elif v == v_hi:
            hi, witness = mid, why
    while hi - lo > tolerance:
        if time.perf_counter() >= deadline:
            limit = Limit.TIME_LIMIT
            break
        if band_lo is None or band_hi is None:  # the band's ends are set and cleared together
            mid = 0.5 * (lo + hi)
        elif band_lo - lo >= hi - band_hi:
            mid = 0.5 * (lo + band_lo)
        else:
            mid = 0.5 * (band_hi + hi)
        if min(mid - lo, hi - mid) < 1e-9:
            limit = limit or Limit.FLOATING_POINT
            break
        v, why, why_not = decide(mid)
        evaluations += 1
        if v == v_lo:
            lo = mid
        elif v == v_hi:
            hi, witness = mid, why
        else:
            limit = why_not or Limit.RESOLUTION
            band_lo = mid if band_lo is None else min(band_lo, mid)
            band_hi = mid if band_hi is None else max(band_hi, mid)
        # Keep the band inside the bracket; drop it once it is left behind.
        if band_lo is not None and band_hi is not None:
            band_lo, band_hi = max(band_lo, lo), min(band_hi, hi)
            if band_lo >= band_hi and not (lo < band_lo < hi):
                band_lo = band_hi = None
        if (
            band_lo is not None
            and band_hi is not None
            and (band_lo - lo) <= tolerance / 4
            and (hi - band_hi) <= tolerance / 4
        ):
            break
    return lo, hi, witness, evaluations, (None if hi - lo <= tolerance else limit or Limit.RESOLUTION)


def _unique_name(critical: dict, name: str) -> str:
    return name if name not in critical else f"{name}_{sum(k.startswith(name) for k in critical)}"


def run_sweep(
    verifier,
    values=None,
    *,
    tolerance: float = DEFAULT_TOLERANCE_MM,
    time_limit: float = 120.0,
    budget: Budget | None = None,
    progress: bool | None = None,
    brackets=None,
    extend: bool | None = None,
    cover: bool = True,
    **options,
) -> SweepResult:
    """Sweep a scenario over ``values`` (mm) and bracket every change of every verdict.

    Parameters
    ----------
    verifier : Verifier or Scenario
        The scenario's verifier (:func:`verify.interface.verifier_for`), or a
        scenario, whose verifier is then built with ``options`` (``resolution``
        mm, ``angle_resolution`` degrees, ``adaptive``; cell sizes default to
        the scenario's ``[sweep]`` table, then its ``[grid]``).
    values : array_like, optional
        Hand parameter values, mm; default from the scenario's ``[sweep]`` table.
    tolerance : float
        Bisect each bracket down to this width, mm (exactly decided verdicts: 0.001 mm).
    time_limit : float
        Seconds the bisection may take after the rows; then it stops, and the
        brackets stay sound and say so (``limited_by = "time limit"``).
    budget : Budget, optional
        Limits of each check and refinement; default the verifier's.
    progress : bool, optional
        Progress bars on stderr; default when stderr is a terminal.
    brackets : sequence of str, optional
        Verdict keys whose changes are bisected (default all); the rows still
        hold every verdict. A design study needs only a few.
    extend : bool, optional
        Add rows beyond the sweep's ends (steps doubling, at most :data:`MAX_EXTENSIONS` on each side,
        never below the parameter's minimum) until the cage, soft-part deformation and the grasp are
        all refuted at each end. Default: when ``values`` is not given (the ``[sweep]`` table's range).
    cover : bool
        Cover every range of every verdict by interval proofs (:mod:`verify.coverage`), with its own
        ``time_limit``; False leaves every range proven at the settings checked only (a study that
        needs the brackets alone).

    Returns
    -------
    SweepResult
    """
    from verify.interface import Verifier, verifier_for

    if not isinstance(verifier, Verifier):
        verifier = verifier_for(verifier, for_sweep=True, budget=budget, **options)
    elif options:
        raise ValueError(f"options {sorted(options)} apply only when a scenario is given, not a verifier")
    if (
        isinstance(tolerance, bool)
        or not isinstance(tolerance, (int, float))
        or not tolerance > 0
        or not math.isfinite(tolerance)
    ):
        raise ValueError(f"the tolerance must be a finite number > 0 mm, got {tolerance!r}")
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) or not time_limit > 0:
        raise ValueError(f"the time limit must be a number > 0 s, got {time_limit!r}")
    scenario = verifier.scenario
    start = time.perf_counter()
    budget = budget or verifier.budget
    decider = _Decider(verifier, budget)
    if extend is None:
        extend = values is None
    values = [float(v) for v in (scenario_sweep_values(scenario) if values is None else values)]
    keys = verifier.verdict_keys

    def row_at(d: float) -> SweepRow:
        t = time.perf_counter()
        result = decider.check(d, keys=keys)  # the verdicts only: a kind may skip the work of its full report
        numeric = dict(result.verdict)
        why_unknown = {}
        for key in keys:  # rows left unknown are settled before bisection
            if numeric[key] == UNKNOWN:
                numeric[key], why, _ = decider.decide(d, key)
                if numeric[key] == UNKNOWN:
                    why_unknown[key] = why
        return SweepRow(
            d,
            verifier.closed_form_at(d),
            numeric,
            result.resolution.get("cell_mm"),
            result.resolution.get("cell_deg"),
            time.perf_counter() - t,
            why_unknown,
        )

    rows = [row_at(d) for d in with_progress(values, f"sweep {scenario.name}", progress)]
    extension = _extend_edges(row_at, rows, verifier) if extend and len(rows) > 1 else {}
    _settle_one_sided_ends(decider, rows, keys)

    # The rows are the sweep itself; the time limit bounds the bisection that follows them.
    deadline = time.perf_counter() + time_limit
    critical: dict = {}
    if brackets is not None:
        unknown = [k for k in brackets if k not in keys]
        if unknown:
            raise ValueError(f"unknown verdicts {unknown} to bracket; this kind has {', '.join(keys)}")
    pairs = [(key, t) for key in keys if brackets is None or key in brackets for t in _transitions(rows, key)]
    for key, (d0, v0, d1, v1) in with_progress(pairs, "critical settings", progress, unit="bracket"):
        exact = verifier.exact(key)
        before = decider.checks
        finest = [verifier.resolution, verifier.angle_resolution]

        def decide(d, key=key, finest=finest):
            v, why, s = decider.decide(d, key)
            r = decider.check(d, keys=(key,))
            for i, axis in enumerate(("cell_mm", "cell_deg")):
                for source in (r.resolution.get(axis), None if s is None else getattr(s, axis)):
                    if source is not None:
                        finest[i] = min(finest[i], source)
            return v, why, None if s is None else s.limited_by

        hints = [] if exact else [e for b in critical.values() if verifier.exact(b.key) for e in (b.lo, b.hi)]
        hints += [] if exact else verifier.bracket_hints(key, d0, d1, tolerance)
        lo, hi, _, _, limit = _shrink(
            decide,
            d0,
            v0,
            d1,
            v1,
            tolerance=EXACT_TOLERANCE_MM if exact else tolerance,
            deadline=math.inf if exact else deadline,
            hints=hints,
        )
        if exact and limit == Limit.RESOLUTION:  # an exact verdict is undecided only within the error of contact
            limit = Limit.POLYGONIZATION_ERROR
        (v_lo, why_lo), (v_hi, why_hi) = _end_verdict(decider, lo, key, v0), _end_verdict(decider, hi, key, v1)
        kind = "upper" if v_lo in (PROVEN, EMPTY_AT_RESOLUTION) else "lower"
        why = why_lo if v_lo == REFUTED else why_hi  # what decided the end where the statement fails
        # An exactly decided verdict needs no cells: its finest cells are 0.
        b = Bracket(
            key,
            kind,
            lo,
            hi,
            str(v_lo),
            str(v_hi),
            0.0 if exact else finest[0],
            0.0 if exact else finest[1],
            decider.checks - before,
            why,
            limit,
            key in verifier.monotone,
            _end_witnesses(decider, key, lo, hi),
        )
        critical[_unique_name(critical, b.name)] = b

    # Every range of every verdict, covered by proofs over intervals (verify.coverage); its own time limit.
    cover_start = time.perf_counter()
    covered, proofs = cover_runs(
        verifier,
        rows,
        critical,
        keys,
        tolerance=tolerance,
        deadline=cover_start + (time_limit if cover else 0.0),
        budget=budget,
    )
    coverage = {
        "checks": proofs,
        "seconds": round(time.perf_counter() - cover_start, 3),
        "argument": verifier.interval_argument,
    }
    ranges = verifier.closed_form()
    intervals = verifier.closed_form_intervals()
    closed, numeric_range, by_verdict, findings, conservative = _compare(ranges, intervals, rows, critical)
    bounds = by_verdict.get("grasp", {})
    return SweepResult(
        scenario=scenario.name,
        kind=verifier.kind,
        parameter=scenario.parameter,
        rows=rows,
        critical=critical,
        closed_form_range=closed,
        numeric_range=numeric_range,
        conservativeness_mm={end: v["at_least"] for end, v in bounds.items()},
        conservativeness_bounds_mm=bounds,
        conservativeness_by_verdict_mm=by_verdict,
        findings=findings,
        conservative=conservative,
        seconds=time.perf_counter() - start,
        closed_form_ranges=ranges,
        closed_form_note=verifier.closed_form_note(),
        monotone=dict(verifier.monotone),
        labels=dict(verifier.labels),
        tolerance=tolerance,
        closed_form_by_verdict={k: iv.to_dict() for k, iv in intervals.items()},
        object_lines=verifier.object_lines(),
        intervals=covered,
        coverage=coverage,
        extension=extension,
        time_limit=time_limit,
    )


def _extend_edges(row_at, rows: list, verifier) -> dict:
    """Rows beyond the sweep's ends (in place) until the verdicts there are those that hold beyond.

    The kind says which verdicts hold beyond each end (:attr:`verify.interface.Verifier.edge_states`;
    by default the cage, soft-part deformation and the grasp all fail): once an end's row has them,
    nothing of the answer is left open there. Steps double from the sweep's own step, at most
    :data:`MAX_EXTENSIONS` per end, never below the parameter's minimum. Returns, for each end that
    needed rows, the settings added, whether the end reached those verdicts, and why not.
    """
    step, minimum = rows[1].d - rows[0].d, verifier.parameter_minimum
    out = {}
    for side in ("low", "high"):
        added: list = []
        expected = verifier.edge_states[side]
        for k in range(MAX_EXTENSIONS + 1):
            edge = rows[0] if side == "low" else rows[-1]
            held = [key for key, value in expected.items() if edge.numeric[key] != value]
            if not held:
                break
            d = edge.d - step * 2**k if side == "low" else edge.d + step * 2**k
            if side == "low" and d < minimum:
                d = minimum
            if k == MAX_EXTENSIONS or (side == "low" and d >= edge.d - 1e-9):
                break
            row = row_at(round(d, 10))
            if side == "low":
                rows.insert(0, row)
            else:
                rows.append(row)
            added.append(row.d)
        if added or held:
            why = (
                ""
                if not held
                else f"{', '.join(f'{key} not {expected[key]}' for key in held)} at {edge.d:g} mm, "
                + (
                    "the least setting"
                    if side == "low" and abs(edge.d - minimum) < 1e-9
                    else f"after {len(added)} rows beyond the sweep's {'start' if side == 'low' else 'end'}"
                )
            )
            out[side] = {"added": added, "settled": not held, "why": why}
    return out


def _end_verdict(decider: _Decider, d: float, key: str, default):
    """``(verdict, reason)`` of ``key`` at a bracket end ``d`` (mm); the row's ``default`` where it is unknown."""
    v, why, _ = decider.decide(d, key)
    return (default, why) if v == UNKNOWN else (v, why)


def _settle_one_sided_ends(decider: _Decider, rows: list, keys) -> None:
    """Settle "empty at this resolution" only at rows that end a bracket (in place), until none changes.

    Such a row is no proof; its refinement (a search for a pocket behind mixed
    cells) is costly, so it runs only where it decides where a bracket ends.
    """
    for key in keys:
        changed = True
        while changed:
            changed = False
            for d0, v0, d1, v1 in list(_transitions(rows, key)):
                for d, v in ((d0, v0), (d1, v1)):
                    if v != EMPTY_AT_RESOLUTION or (round(d, 9), key) in decider.settled:
                        continue
                    new = decider.decide(d, key)[0]
                    if new != v:
                        next(r for r in rows if r.d == d).numeric[key] = new
                        changed = True


def _end_witnesses(decider: _Decider, key: str, lo: float, hi: float) -> dict:
    out = {}
    for end, d in (("lo", lo), ("hi", hi)):
        w = decider.check(d, keys=(key,)).witnesses.get(key)
        s = decider.settled.get((round(d, 9), key))
        if s is not None and s.witness is not None:
            w = s.witness
        if w is not None:
            out[end] = w.to_dict()
    return out


def _compare(ranges, intervals: dict, rows, critical):
    """The closed-form ranges against the brackets: how much each closed-form end gives away, findings.

    ``intervals``: verdict key -> closed-form interval (mm) where that verdict is claimed to hold.
    """
    lower, upper = critical.get("grasp_lower"), critical.get("grasp_upper")
    numeric_range = {"lower": lower.to_dict() if lower else None, "upper": upper.to_dict() if upper else None}
    if ranges is None:
        return None, numeric_range, {}, [], []
    g = ranges.grasp
    closed = {
        "lower": g.lower,
        "lower_inclusive": g.lower_inclusive,
        "upper": g.upper,
        "upper_inclusive": g.upper_inclusive,
        "binding": {"lower": g.lower_binding, "upper": g.upper_binding},
        "empty": g.is_empty,
    }
    by_verdict, findings, conservative = {}, [], []
    for key, interval in intervals.items():
        if interval.is_empty:
            continue
        ends = {}
        lo_b, hi_b = critical.get(f"{key}_lower"), critical.get(f"{key}_upper")
        # The true lower end lies in [lo_b.lo, lo_b.hi]; the closed form starts at interval.lower. A one-sided
        # bracket bounds the true end on its proven side only: it can show the closed form unsound, no more.
        if lo_b and interval.lower is not None:
            if not lo_b.one_sided:
                ends["lower"] = {"at_least": interval.lower - lo_b.hi, "at_most": interval.lower - lo_b.lo}
            if lo_b.v_lo == REFUTED and (
                interval.lower < lo_b.lo or (interval.lower == lo_b.lo and interval.lower_inclusive)
            ):
                findings.append(
                    f"closed-form lower end of {key} ({interval.lower:.3f} mm) is not sound: "
                    f"refuted at {lo_b.lo:.3f} mm ({lo_b.witness or 'see the bracket'})"
                )
            elif not lo_b.one_sided and lo_b.hi < interval.lower:
                conservative.append(
                    f"closed-form lower end of {key} ({interval.lower:.3f} mm) is conservative by at least "
                    f"{interval.lower - lo_b.hi:.3f} mm: proven from {lo_b.hi:.3f} mm"
                )
        if hi_b and interval.upper is not None:
            if not hi_b.one_sided:
                ends["upper"] = {"at_least": hi_b.lo - interval.upper, "at_most": hi_b.hi - interval.upper}
            if hi_b.v_hi == REFUTED and (
                interval.upper > hi_b.hi or (interval.upper == hi_b.hi and interval.upper_inclusive)
            ):
                findings.append(
                    f"closed-form upper end of {key} ({interval.upper:.3f} mm) is not sound: "
                    f"refuted at {hi_b.hi:.3f} mm ({hi_b.witness or 'see the bracket'})"
                )
            elif not hi_b.one_sided and hi_b.lo > interval.upper:
                conservative.append(
                    f"closed-form upper end of {key} ({interval.upper:.3f} mm) is conservative by at least "
                    f"{hi_b.lo - interval.upper:.3f} mm: proven up to {hi_b.lo:.3f} mm"
                )
        if ends:
            by_verdict[key] = ends
    for r in rows:
        for key, interval in intervals.items():
            if interval.contains(r.d) and r.numeric.get(key) == REFUTED:
                findings.append(f"at {r.d:g} mm the closed form claims {key} that the verifier refutes")
    return closed, numeric_range, by_verdict, findings, conservative
