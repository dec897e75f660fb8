"""Ranges proven over whole intervals: each range of a verdict covered by checks that hold between settings.

A sweep decides its verdicts at the settings it checks (rows and bisection
points); between two of them a verdict could flip and flip back unseen. Here
every maximal range of a verdict (from one change of it to the next, or to the
sweep's end) is covered by interval proofs (:meth:`verify.interface.Verifier.over_interval`):
each proves or refutes the verdict at every setting of an interval, by the
kind's argument (:attr:`verify.interface.Verifier.interval_argument`; for disc
fingers, the fingers at every setting lie between the hand shrunk and the hand
grown by how far they move). A verdict the kind declares monotone is covered by
the checked end of its range alone.

The covering tries the whole range first, short of each change by
``tolerance / 4`` (no proof reaches a change: the verdict holds there with no
room to spare); an interval that fails is split, toward the end of the range it
touches when it touches one (a quarter at that end, three quarters away from it:
near a change the proofs shrink geometrically), in halves otherwise, down to
``tolerance / 2``. Intervals
proven for one verdict are asked for every verdict whose range holds them
(one check proves the cage, soft-part deformation and the grasp alike), and a
proven interval serves every part of itself. What is not covered when the
widths reach the tolerance, the time limit or the check limit stays a range
"proven at the checked settings only", and says so. Lengths mm.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass

from verify.verdicts import PROVEN, REFUTED, Verdict

__all__ = ["VerdictInterval", "Run", "verdict_runs", "cover_runs", "MAX_COVER_CHECKS"]

#: Interval proofs one range may take before the rest of it is left as checked at settings only.
MAX_COVER_CHECKS = 48
#: Share of the sweep's refinement cells that one interval proof may split (measured on the cross: a quarter
#: fails too often near a change, the whole budget spends too long on proofs that fail).
PROOF_CELLS_SHARE = 0.5
#: The grasp's two parts (Eq. 7-10): covered first, the grasp is their conjunction.
_PARTS = ("rigid_caging", "soft_deformation")


@dataclass(frozen=True)
class VerdictInterval:
    """A range of settings where a verdict is proven or refuted (mm).

    Attributes
    ----------
    key : str
        The verdict.
    value : Verdict
        ``PROVEN`` or ``REFUTED``.
    lo, hi : float
        The interval, mm.
    everywhere : bool
        True: the verdict holds at every setting of ``[lo, hi]`` (covered by interval proofs).
        False: only at the settings checked inside it (rows and bisection points).
    checks : int
        Interval proofs spent on the range it is part of (0 where a monotone verdict's end covers it).
    open_lo, open_hi : bool
        The interval reaches the sweep's first (last) setting: the verdict may hold beyond it.
    note : str
        Why it is not covered, or by what argument it is.
    """

    key: str
    value: Verdict
    lo: float
    hi: float
    everywhere: bool
    checks: int = 0
    open_lo: bool = False
    open_hi: bool = False
    note: str = ""

    def to_dict(self) -> dict:
        """The JSON form of one entry of ``sweep --json``'s ``intervals``."""
        return {
            "verdict": self.key,
            "value": str(self.value),
            "lo": self.lo,
            "hi": self.hi,
            "everywhere": self.everywhere,
            "checks": self.checks,
            "open_lo": self.open_lo,
            "open_hi": self.open_hi,
            "note": self.note,
        }


@dataclass(frozen=True)
class Run:
    """A maximal range ``[lo, hi]`` (mm) of decided settings of one verdict, between its changes.

    ``lo`` and ``hi`` are settings where the verdict was decided (the proven ends of the
    brackets around it, or the sweep's first and last rows, then ``open_lo`` / ``open_hi``).
    """

    key: str
    value: Verdict
    lo: float
    hi: float
    open_lo: bool
    open_hi: bool


def verdict_runs(rows, critical: dict, key: str) -> list[Run]:
    """The runs of ``key``'s proven and refuted rows, widened to their brackets' decided ends (mm)."""
    decided = [(r.d, r.numeric[key]) for r in rows if r.numeric[key] in (PROVEN, REFUTED)]
    brackets = [b for b in critical.values() if b.key == key]
    runs: list[Run] = []
    i = 0
    while i < len(decided):
        j = i
        while j + 1 < len(decided) and decided[j + 1][1] == decided[i][1]:
            j += 1
        value = Verdict(decided[i][1])
        first, last = decided[i][0], decided[j][0]
        lo, hi = first, last
        before = decided[i - 1][0] if i > 0 else None
        after = decided[j + 1][0] if j + 1 < len(decided) else None
        for b in brackets:
            if before is not None and before - 1e-9 <= b.lo and b.hi <= first + 1e-9 and b.v_hi == value:
                lo = min(lo, b.hi)
            if after is not None and last - 1e-9 <= b.lo and b.hi <= after + 1e-9 and b.v_lo == value:
                hi = max(hi, b.lo)
        runs.append(Run(key, value, lo, hi, before is None, after is None))
        i = j + 1
    return runs


class _Proofs:
    """Interval proofs made so far: ``(lo, hi, key -> verdict)``; proven intervals serve every part of their union."""

    def __init__(self, verifier, budget):
        # A proof near a change fails at any budget; a smaller one makes it fail sooner, and the
        # covering splits instead (each part is proved with more room to spare).
        self.verifier, self.budget = verifier, budget.scaled(cells=PROOF_CELLS_SHARE)
        self.made: list = []
        self.failed: set = set()  # (key, lo, hi) asked and not established
        self.checks = 0

    def known(self, key: str, value, lo: float, hi: float) -> bool:
        """Whether proofs made so far establish ``key = value`` at every setting of ``[lo, hi]``."""
        x = lo
        for a, b in sorted((a, b) for a, b, found in self.made if found.get(key) == value):
            if a > x + 1e-12:
                break
            x = max(x, b)
            if x >= hi - 1e-12:
                return True
        return False

    def tried(self, key: str, lo: float, hi: float) -> bool:
        return (key, round(lo, 9), round(hi, 9)) in self.failed

    def prove(self, lo: float, hi: float, wanted: dict) -> dict:
        self.checks += 1
        result = self.verifier.over_interval(lo, hi, wanted, self.budget)
        found = {k: v for k, (v, _) in result.items() if v in (PROVEN, REFUTED)}
        self.made.append((lo, hi, found))
        self.failed.update((k, round(lo, 9), round(hi, 9)) for k in wanted if k not in found)
        return found


def cover_runs(verifier, rows, critical: dict, keys, *, tolerance: float, deadline: float, budget) -> tuple:
    """Every run of every key in ``keys``, covered by interval proofs where the kind has an argument.

    Returns ``(intervals, proofs)``: the :class:`VerdictInterval` list, in key order then by
    ``lo`` (for each run, its covered parts, ``everywhere`` true, and the parts between them,
    which tile it), and the number of interval proofs made.
    """
    runs = {key: verdict_runs(rows, critical, key) for key in keys}
    proofs = _Proofs(verifier, budget)
    argued = verifier.interval_argument is not None
    out: dict = {key: [] for key in keys}
    # The grasp's parts first: where both are covered proven (or either covered refuted), so is the grasp.
    order = [k for k in keys if k != "grasp"] + [k for k in keys if k == "grasp"]
    order.sort(key=lambda k: k not in _PARTS)
    for key in order:
        if key == "grasp":
            proofs.made += _conjunction(proofs)
        for run in runs[key]:
            if key in verifier.monotone:
                out[key].append(_monotone_interval(verifier, run))
                continue
            if not argued or key in verifier.points_only:
                why = verifier.points_only.get(key) or "this kind has no argument between the settings it checks"
                out[key].append(_checked_only(run, why))
                continue
            covered, spent, limit = _cover(proofs, runs, key, run, tolerance, deadline)
            out[key] += _tile(run, covered, spent, limit)
    return [iv for key in keys for iv in sorted(out[key], key=lambda iv: iv.lo)], proofs.checks


def _union(proofs: _Proofs, key: str, value) -> list:
    """The union of the intervals (mm) where ``key = value`` is proven throughout, merged and sorted."""
    merged: list = []
    for a, b in sorted((a, b) for a, b, found in proofs.made if found.get(key) == value):
        if merged and a <= merged[-1][1] + 1e-12:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def _conjunction(proofs: _Proofs) -> list:
    """Grasp facts from its parts: proven where both parts are proven throughout, refuted where either is refuted."""
    rigid, soft = (_union(proofs, k, PROVEN) for k in _PARTS)
    both = [(max(a, c), min(b, d)) for a, b in rigid for c, d in soft if max(a, c) <= min(b, d)]
    facts = [(a, b, {"grasp": PROVEN}) for a, b in both]
    facts += [(a, b, {"grasp": REFUTED}) for k in _PARTS for a, b in _union(proofs, k, REFUTED)]
    return facts


def _monotone_interval(verifier, run: Run) -> VerdictInterval:
    side = verifier.monotone[run.key]
    return VerdictInterval(
        run.key,
        run.value,
        run.lo,
        run.hi,
        True,
        0,
        run.open_lo,
        run.open_hi,
        f"monotone ({side} its threshold): decided at the end of the range nearest the change",
    )


def _checked_only(run: Run, why: str) -> VerdictInterval:
    return VerdictInterval(run.key, run.value, run.lo, run.hi, run.lo == run.hi, 0, run.open_lo, run.open_hi, why)


def _wanted(runs: dict, key: str, value, lo: float, hi: float, proofs: _Proofs) -> dict:
    """``key``'s wish, and every other key's whose run holds ``[lo, hi]`` and is not yet known there."""
    wanted = {key: value}
    verifier = proofs.verifier
    if verifier.exact(key):  # an exact verdict's proof is cheap: it does not pay for the others'
        return wanted
    for other, other_runs in runs.items():
        if other == key or other in verifier.monotone or other in verifier.points_only:
            continue
        for r in other_runs:
            if r.lo <= lo + 1e-12 and hi <= r.hi + 1e-12 and not proofs.known(other, r.value, lo, hi):
                wanted[other] = r.value
    return wanted


def _cover(proofs: _Proofs, runs: dict, key: str, run: Run, tolerance: float, deadline: float):
    """Proven sub-intervals of ``run`` (mm), the proofs spent, and what stopped the covering early."""
    if run.lo == run.hi:
        return [(run.lo, run.hi)], 0, None
    min_width = tolerance / 2
    covered, spent, limit = [], 0, None
    # Next to a change the verdict holds with no room to spare, so no proof reaches a bracket's end:
    # the covering aims a quarter of the tolerance short of it (an open end, the sweep's edge, at itself),
    # so that what stays uncovered there is less than the tolerance.
    start = run.lo if run.open_lo else min(run.lo + tolerance / 4, run.hi)
    end = run.hi if run.open_hi else max(run.hi - tolerance / 4, run.lo)
    # What earlier proofs (of other verdicts, or of the grasp's parts) cover already needs no proof.
    x, pending = start, []
    for a, b in _union(proofs, key, run.value):
        a, b = max(a, run.lo), min(b, run.hi)
        if a > b:
            continue
        covered.append((a, b))
        if a > x and x < end:
            pending.append((-(min(a, end) - x), x, min(a, end)))
        x = max(x, b)
    if x < end:
        pending.append((-(end - x), x, end))
    while pending:
        width, lo, hi = heapq.heappop(pending)
        width = -width
        if proofs.known(key, run.value, lo, hi):
            covered.append((lo, hi))
            continue
        if width < min_width:
            continue
        if not proofs.tried(key, lo, hi):
            if spent >= MAX_COVER_CHECKS:
                limit = f"the limit of {MAX_COVER_CHECKS} interval proofs per range"
                break
            if time.perf_counter() >= deadline:
                limit = "time limit"
                break
            spent += 1
            found = proofs.prove(lo, hi, _wanted(runs, key, run.value, lo, hi, proofs))
            if found.get(key) == run.value:
                covered.append((lo, hi))
                continue
        at_lo, at_hi = math.isclose(lo, start, abs_tol=1e-12), math.isclose(hi, end, abs_tol=1e-12)
        cut = (
            lo + 0.25 * width if at_lo and not at_hi else hi - 0.25 * width if at_hi and not at_lo else lo + 0.5 * width
        )
        for a, b in ((lo, cut), (cut, hi)):
            heapq.heappush(pending, (-(b - a), a, b))
    return covered, spent, limit


def _tile(run: Run, covered: list, spent: int, limit: str | None) -> list:
    """``run`` cut into its covered parts (merged) and the checked-only parts between them."""
    merged: list = []
    for a, b in sorted(covered):
        if merged and a <= merged[-1][1] + 1e-12:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    pieces, x = [], run.lo
    gap_note = "proven at the settings checked in it only: " + (
        f"the covering stopped at {limit}" if limit else "the interval proofs do not reach closer to the change"
    )
    for a, b in merged:
        if a > x + 1e-12:
            pieces.append((x, a, False))
        pieces.append((a, b, True))
        x = b
    if x < run.hi - 1e-12:
        pieces.append((x, run.hi, False))
    return [
        VerdictInterval(
            run.key,
            run.value,
            a,
            b,
            ok,
            spent,
            run.open_lo and math.isclose(a, run.lo, abs_tol=1e-12),
            run.open_hi and math.isclose(b, run.hi, abs_tol=1e-12),
            "" if ok else gap_note,
        )
        for a, b, ok in pieces
    ]
