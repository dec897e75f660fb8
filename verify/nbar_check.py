"""Verdicts, sweeps and text output for loops of n equal links and the strap (issue 5, items 2-3).

Lengths are mm, angles degrees at every interface. A loop scenario has
``[object] shape = "n_bar"`` with ``n`` (>= 4), ``a`` (link length between
joints, mm), ``t`` (half the link thickness, mm), or ``shape = "strap"`` with
``l`` (centre-line length, mm), ``t`` and optionally ``links`` (the many-link
loop used for the strap's witnesses, default 256), and a two-finger hand with
``r_rigid`` and ``r_soft`` (mm).

Verdicts at an opening ``d_mn`` (see :mod:`verify.loop_bnb` for the proofs):

- ``rigid_caging``: proven by a witness (a closed loop around both fingers,
  clear of the rigid discs), refuted when none exists;
- ``soft_deformation``: proven when no surrounding loop clears the soft discs,
  refuted by a witness that does;
- ``grasp``: proven when both are, refuted when either is.

For ``n_bar`` a witness comes from an explicit stadium loop (:func:`cspace.nbar.stadium_loop`,
evaluated exactly) or from the branch-and-bound search, which also proves
non-existence. For the strap (any closed curve of length ``l``, thickness ``2t``):
non-existence is the perimeter theorem (the discs' convex hull has perimeter
``2 d + 2 pi rho``), exact for every closed curve; existence is shown by a
witness of the ``links``-link loop of the same length, which is one of the
strap's shapes. A loop with finitely many links is less flexible than the strap,
so its critical openings lie at or below the strap's: ``D_n(rho) <= (l - 2 pi rho)/2``;
between the witness and the perimeter bound the strap's answer is ``unknown``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.nbar import (LoopParameters, finger_centres, is_simple, link_distances, stadium_loop,
                         winding_number)
from verify.check import conjunction
from verify.loop_bnb import LENGTH_TOLERANCE, SearchResult, perimeter_bound, search

__all__ = ["LOOP_SHAPES", "LoopSetting", "loop_setting", "decide", "check_loop", "sweep_loop",
           "run_check_cli", "run_sweep_cli", "run_conditions_cli", "exact_witness_clearance"]

LOOP_SHAPES = ("n_bar", "strap")
_N_BAR_KEYS = {"shape", "n", "a", "t"}
_STRAP_KEYS = {"shape", "l", "t", "links"}


@dataclass(frozen=True)
class LoopSetting:
    """A loop scenario's object and hand, mm.

    Attributes
    ----------
    kind : str
        ``"n_bar"`` or ``"strap"``.
    loop : LoopParameters
        The loop (for the strap: the ``links``-link loop of its length, used for witnesses).
    r_rigid, r_soft : float
        Finger radii, mm.
    strap_length : float or None
        The strap's centre-line length ``l`` (mm), for ``kind == "strap"``.
    """

    kind: str
    loop: LoopParameters
    r_rigid: float
    r_soft: float
    strap_length: float | None = None

    @property
    def rho_rigid(self) -> float:
        """``r_rigid + t``, mm."""
        return self.r_rigid + self.loop.t

    @property
    def rho_soft(self) -> float:
        """``r_soft + t``, mm."""
        return self.r_soft + self.loop.t


#: Most links of an ``n_bar`` loop (its search has n + 1 dimensions) and of the strap's witness loop.
MAX_LINKS_N_BAR = 12
MAX_LINKS_STRAP = 4096


def loop_setting(scenario) -> LoopSetting | None:
    """The :class:`LoopSetting` of a scenario whose object is a loop, else ``None``.

    Raises
    ------
    ScenarioError
        An unknown or missing key, or a value out of range (naming the table and key).
    """
    from verify.scenario import ScenarioError

    o = scenario.object_spec
    kind = o.get("shape")
    if kind not in LOOP_SHAPES:
        return None
    where = f"{scenario.source} [object]"
    allowed = _N_BAR_KEYS if kind == "n_bar" else _STRAP_KEYS
    unknown = set(o) - allowed
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {sorted(unknown)} for shape {kind!r}; "
                            f"allowed: {sorted(allowed)}")
    h = scenario.hand_spec
    hwhere = f"{scenario.source} [hand]"
    if h.get("type") != "two-finger":
        raise ScenarioError(f"{hwhere}: a loop needs type = \"two-finger\", got {h.get('type')!r}")
    try:
        for key in ("t",) + (("n", "a") if kind == "n_bar" else ("l",)):
            if key not in o:
                raise ScenarioError(f"{where}: missing key {key!r}")
        for key in ("r_rigid", "r_soft"):
            if key not in h:
                raise ScenarioError(f"{hwhere}: missing key {key!r}")
        r_rigid, r_soft = (_positive(h[k], k) for k in ("r_rigid", "r_soft"))
        if r_soft < r_rigid:
            raise ScenarioError(f"{hwhere}: r_soft must be >= r_rigid, got r_soft={r_soft}, r_rigid={r_rigid} mm")
        if kind == "n_bar":
            n = o["n"]
            if isinstance(n, int) and not isinstance(n, bool) and n > MAX_LINKS_N_BAR:
                raise ValueError(f"n = {n} links: the branch-and-bound searches n - 1 link directions and is "
                                 f"limited to n <= {MAX_LINKS_N_BAR}; model a longer loop as a strap")
            return LoopSetting("n_bar", LoopParameters(o["n"], o["a"], o["t"]), r_rigid, r_soft)
        links = o.get("links", 256)
        length = _positive(o["l"], "l")
        if isinstance(links, bool) or not isinstance(links, int) or not 4 <= links <= MAX_LINKS_STRAP:
            raise ValueError(f"links (the many-link loop for the strap's witnesses) must be an integer from 4 "
                             f"to {MAX_LINKS_STRAP}, got {links!r}")
        loop = LoopParameters(links, length / links, o["t"])
        return LoopSetting("strap", loop, r_rigid, r_soft, strap_length=length)
    except ScenarioError:
        raise
    except ValueError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def _positive(v, name):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a finite number > 0 (mm), got {v!r}")
    return float(v)


# ----------------------------------------------------------------------------- decisions
def exact_witness_clearance(loop: LoopParameters, v, d: float, rho: float):
    """Clearance (mm) of ``v`` if it is a valid witness (closed, simple, around both, clear), else None."""
    if v is None:
        return None
    cen = finger_centres(d)
    lengths = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
    clearance = float(link_distances(v, cen).min() - rho)
    if (np.abs(lengths - loop.a).max() <= LENGTH_TOLERANCE * max(1.0, loop.a) and clearance >= 1e-7 and is_simple(v)
            and all(winding_number(v, c) != 0 for c in cen)):
        return clearance
    return None


def decide(setting: LoopSetting, d: float, rho: float, *, time_limit: float = 20.0,
           max_boxes: int = 50_000_000) -> SearchResult:
    """Does a closed loop around both fingers clear discs of radius ``rho`` (mm) at opening ``d`` (mm)?"""
    start = time.perf_counter()
    loop = setting.loop
    v = stadium_loop(loop, d, rho)
    clear = exact_witness_clearance(loop, v, d, rho)
    if clear is not None:
        return SearchResult("witness", f"explicit stadium loop of {loop.n} links around both fingers, "
                            f"clearance "
                            f"{clear:.6f} mm (evaluated exactly)", 0, time.perf_counter() - start, v, clear)
    if setting.kind == "strap":
        bound = (setting.strap_length - 2 * math.pi * rho) / 2
        if d > bound:
            return SearchResult("empty", f"l = {setting.strap_length:g} mm < 2 d + 2 pi rho = "
                                f"{2 * d + 2 * math.pi * rho:.4f} mm: no closed curve of length l surrounds "
                                "both discs (perimeter of their convex hull)", 0, time.perf_counter() - start)
        return SearchResult("budget", f"between the {loop.n}-link construction and the perimeter bound "
                            f"{bound:.4f} mm: undecided", 0, time.perf_counter() - start)
    return search(loop, d, rho, time_limit=time_limit, max_boxes=max_boxes)


_VERDICT = {"witness": "proven", "empty": "refuted", "budget": "unknown"}
_SOFT = {"witness": "refuted", "empty": "proven", "budget": "unknown"}


@dataclass(frozen=True)
class LoopCheck:
    """Verdicts at one opening ``d`` (mm): ``rigid_caging``, ``soft_deformation``, ``grasp``."""

    d: float
    verdict: dict
    reasons: dict
    rigid: SearchResult = field(repr=False)
    soft: SearchResult = field(repr=False)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        """JSON form (mm)."""
        return {"d": self.d, "unit": "mm", "verdict": dict(self.verdict), "reasons": dict(self.reasons),
                "rigid_search": self.rigid.to_dict(), "soft_search": self.soft.to_dict(),
                "seconds": round(self.seconds, 3)}


def check_loop(setting: LoopSetting, d: float, *, time_limit: float = 20.0,
               max_boxes: int = 50_000_000) -> LoopCheck:
    """The certified verdicts at opening ``d`` (mm); each search gets ``time_limit`` seconds."""
    start = time.perf_counter()
    rig = decide(setting, d, setting.rho_rigid, time_limit=time_limit, max_boxes=max_boxes)
    soft = decide(setting, d, setting.rho_soft, time_limit=time_limit, max_boxes=max_boxes)
    verdict = {"rigid_caging": _VERDICT[rig.status], "soft_deformation": _SOFT[soft.status]}
    verdict["grasp"] = conjunction(verdict["rigid_caging"], verdict["soft_deformation"])
    reasons = {"rigid_caging": f"rigid discs (rho = {setting.rho_rigid:g} mm): {rig.reason}",
               "soft_deformation": f"soft discs (rho = {setting.rho_soft:g} mm): {soft.reason}",
               "grasp": "both proven" if verdict["grasp"] == "proven" else
               ("one refuted" if verdict["grasp"] == "refuted" else "one undecided")}
    return LoopCheck(d, verdict, reasons, rig, soft, time.perf_counter() - start)


@dataclass(frozen=True)
class LoopBracket:
    """A verdict's change inside ``[lo, hi]`` (mm), both ends proven; ``unknown`` settings met inside."""

    key: str
    lo: float
    v_lo: str
    hi: float
    v_hi: str
    checks: int
    unknown: tuple = ()

    def to_dict(self) -> dict:
        return {"key": self.key, "lo": self.lo, "v_lo": self.v_lo, "hi": self.hi, "v_hi": self.v_hi,
                "width": self.hi - self.lo, "checks": self.checks, "unknown_at": list(self.unknown)}


def sweep_loop(setting: LoopSetting, values, *, tolerance: float = 0.1, time_limit: float = 20.0,
               total_time: float = 600.0, max_boxes: int = 50_000_000):
    """Check every opening in ``values`` (mm); bisect each change of a verdict to ``tolerance`` (mm).

    Returns ``(rows, brackets)``: a :class:`LoopCheck` per value, and a :class:`LoopBracket` per change
    of ``rigid_caging`` or ``soft_deformation`` between proven and refuted. A bisection midpoint
    that is unknown is skipped by trying the quarter points; when they are unknown too, the bracket
    stays as it is (sound, wider). ``total_time`` (s) bounds the bisection.
    """
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0 mm, got {tolerance}")
    deadline = time.perf_counter() + total_time
    rows = [check_loop(setting, float(d), time_limit=time_limit, max_boxes=max_boxes) for d in values]
    brackets = []
    for key, rho, table in (("rigid_caging", setting.rho_rigid, _VERDICT),
                            ("soft_deformation", setting.rho_soft, _SOFT)):
        decided = [(r.d, r.verdict[key]) for r in rows if r.verdict[key] != "unknown"]
        for (d0, v0), (d1, v1) in zip(decided, decided[1:]):
            if v0 == v1:
                continue

            def verdict_at(x):
                return table[decide(setting, x, rho, time_limit=time_limit, max_boxes=max_boxes).status]
            lo, hi, checks, unknown = d0, d1, 0, []
            while hi - lo > tolerance and time.perf_counter() < deadline:
                moved = False
                for x in ((lo + hi) / 2, (3 * lo + hi) / 4, (lo + 3 * hi) / 4):
                    v = verdict_at(x)
                    checks += 1
                    if v == v0:
                        lo, moved = x, True
                        break
                    if v == v1:
                        hi, moved = x, True
                        break
                    unknown.append(round(x, 4))
                if not moved:
                    break
            brackets.append(LoopBracket(key, lo, v0, hi, v1, checks, tuple(unknown)))
    return rows, brackets


# ----------------------------------------------------------------------------- command line
def _closed_form(scenario):
    if not scenario.closed_form or scenario.closed_form_applicability() is not None:
        return None
    return scenario.closed_form_ranges()


def _describe(setting: LoopSetting) -> str:
    if setting.kind == "strap":
        return (f"strap l = {setting.strap_length:g} mm, t = {setting.loop.t:g} mm (witnesses from the "
                f"{setting.loop.n}-link loop of that length)")
    p = setting.loop
    return f"{p.n} links of a = {p.a:g} mm, t = {p.t:g} mm (perimeter {p.perimeter:g} mm)"


def run_check_cli(args, scenario, setting: LoopSetting) -> int:
    """``caging-verify check`` on a loop scenario (``--resolution`` etc. do not apply)."""
    import json

    limit = getattr(args, "time_limit", None) or 20.0
    res = check_loop(setting, args.d, time_limit=limit)
    doc = {"scenario": scenario.name, "parameter": "d_mn", "method": "loop branch-and-bound"}
    doc.update(res.to_dict())
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"scenario {scenario.name}: d_mn = {args.d:g} mm, {_describe(setting)}, {res.seconds:.2f} s")
    labels = {"rigid_caging": "rigid-part caging", "soft_deformation": "soft-part deformation",
              "grasp": "caging-based grasp"}
    for key, label in labels.items():
        print(f"  {label:<24} {res.verdict[key]:<9} {res.reasons[key]}")
    print(f"  boxes: rigid {res.rigid.boxes}, soft {res.soft.boxes}")
    ranges = _closed_form(scenario)
    if ranges is not None:
        cf = "holds" if ranges.grasp.contains(args.d) else "does not hold"
        print(f"  closed form ({ranges.grasp.describe('d_mn')}): {cf} at {args.d:g} mm")
    return 0


def run_sweep_cli(args, scenario, setting: LoopSetting, values=None) -> int:
    """``caging-verify sweep`` on a loop scenario: rows, then brackets of each change (mm).

    ``--time-limit`` (s) bounds the bisection, and each search gets a tenth of it (at least 20 s).
    """
    import json

    if values is None:
        from verify.sweep import scenario_sweep_values
        values = scenario_sweep_values(scenario)
    start = time.perf_counter()
    # --time-limit bounds the bisection; each search gets a tenth of it (at least 20 s).
    rows, brackets = sweep_loop(setting, values, tolerance=args.tolerance, total_time=args.time_limit,
                                time_limit=max(20.0, args.time_limit / 10))
    ranges = _closed_form(scenario)
    findings = []
    ends = {}
    if ranges is not None:
        ends = {"rigid_caging": ranges.rigid_caging.upper, "soft_deformation": ranges.soft_deformation.lower}
        for b in brackets:
            e = ends.get(b.key)
            if e is not None and not (b.lo <= e <= b.hi):
                findings.append(f"{b.key}: closed-form end {e:.3f} mm lies outside the proven bracket "
                                f"[{b.lo:.3f}, {b.hi:.3f}] mm")
    doc = {"scenario": scenario.name, "parameter": "d_mn", "unit": "mm", "object": _describe(setting),
           "rows": [r.to_dict() for r in rows], "critical": [b.to_dict() for b in brackets],
           "closed_form_ends": ends, "perimeter_bound": {
               "rigid_caging_upper_necessary": perimeter_bound(setting.loop, setting.rho_rigid),
               "soft_deformation_lower_sufficient": perimeter_bound(setting.loop, setting.rho_soft)},
           "findings": findings, "seconds": round(time.perf_counter() - start, 2)}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"scenario {scenario.name}: sweep of d_mn (mm), {_describe(setting)}, {len(rows)} settings, "
          f"{doc['seconds']:.1f} s")
    short = {"proven": "yes", "refuted": "no", "unknown": "?"}
    print(f"  {'d_mn':>8}  cage soft grasp   boxes (rigid, soft)")
    for r in rows:
        v = r.verdict
        print(f"  {r.d:>8.3f}  {short[v['rigid_caging']]:<4} {short[v['soft_deformation']]:<4} "
              f"{short[v['grasp']]:<6}  {r.rigid.boxes}, {r.soft.boxes}")
    print("critical settings (the verdict changes inside [lo, hi], both ends proven, mm):")
    for b in brackets:
        extra = f", unknown at {list(b.unknown)}" if b.unknown else ""
        print(f"  {b.key:<18} {b.v_lo} -> {b.v_hi}  [{b.lo:.3f}, {b.hi:.3f}]  width {b.hi - b.lo:.3f} mm "
              f"({b.checks} checks{extra})")
        if b.key in ends:
            print(f"    closed form: {ends[b.key]:.3f} mm "
                  f"({'inside' if b.lo <= ends[b.key] <= b.hi else 'OUTSIDE'} the bracket)")
    for f in findings:
        print(f"  FINDING: {f}")
    return 0


def run_conditions_cli(args, scenario, setting: LoopSetting) -> int:
    """``caging-verify conditions`` on an n-bar loop without a closed form: what is known (mm)."""
    import json

    p = setting.loop
    up = perimeter_bound(p, setting.rho_rigid)
    low = perimeter_bound(p, setting.rho_soft)
    doc = {"scenario": scenario.name, "parameter": "d_mn", "unit": "mm", "closed_form": None,
           "rigid_caging": {"necessary": {"upper": up, "upper_inclusive": True,
                                          "binding": "perimeter: n a >= 2 d_mn + 2 pi (r_rigid + t)"}},
           "soft_deformation": {"sufficient": {"lower": low, "lower_inclusive": False,
                                               "binding": "perimeter: n a < 2 d_mn + 2 pi (r_soft + t)"}},
           "notes": ["The paper gives no condition for this loop. Exact ranges: caging-verify sweep."]}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"scenario {scenario.name}: {scenario.description}")
    print(f"  {_describe(setting)}; the paper gives no closed form for this loop. Known (strap bound):")
    print(f"  rigid-part caging      NECESSARY (not sufficient): d_mn <= {up:.1f}  "
          "[n a >= 2 d_mn + 2 pi (r_rigid + t): the loop's convex hull contains both discs]")
    print(f"  soft-part deformation  SUFFICIENT:                 d_mn > {low:.1f}  "
          "[n a < 2 d_mn + 2 pi (r_soft + t): no loop surrounds both soft discs]")
    print("  the numeric ranges (certified brackets): caging-verify sweep " + scenario.name)
    return 0
