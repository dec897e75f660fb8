"""Loops of n equal links and the strap: the model read from a scenario and the decisions at one opening.

Lengths are mm, angles degrees at every interface. A loop scenario has
``[object] shape = "n_bar"`` with ``n`` (>= 4), ``a`` (link length between
joints, mm), ``t`` (half the link thickness, mm), or ``shape = "strap"`` with
``l`` (centre-line length, mm), ``t`` and optionally ``links`` (the many-link
loop used for the strap's witnesses, default 256), and a two-finger hand with
``r_rigid`` and ``r_soft`` (mm).

Verdicts at an opening ``d_mn`` (see :mod:`cspace.nbar_search` for the proofs):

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

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.nbar import LoopParameters, finger_centres, is_simple, link_distances, stadium_loop, winding_number
from cspace.nbar_search import SearchResult, perimeter_bound, search
from cspace.tolerances import LENGTH_TOLERANCE, WITNESS_CLEARANCE_MM
from verify.verdicts import PROVEN, REFUTED, conjunction

__all__ = [
    "LOOP_SHAPES",
    "LoopSetting",
    "LoopMemory",
    "loop_setting",
    "decide",
    "check_loop",
    "describe_setting",
    "exact_witness_clearance",
    "perimeter_bound",
]

LOOP_SHAPES = ("n_bar", "strap")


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


def loop_setting(scenario) -> LoopSetting | None:
    """The :class:`LoopSetting` of a scenario whose object is a loop (``n_bar`` or ``strap``), else ``None``.

    The scenario's tables are validated already (:mod:`verify.schema`: keys, types, ranges, link counts);
    a loop also needs soft fingers.

    Raises
    ------
    ScenarioError
        ``r_soft`` missing from ``[hand]``.
    """
    from verify.scenario import ScenarioError

    o, h = scenario.object_spec, scenario.hand_spec
    kind = o.get("shape")
    if kind not in LOOP_SHAPES:
        return None
    if h.get("r_soft") is None:
        raise ScenarioError(
            f"{scenario.source} [hand]: missing key 'r_soft': a loop's verdicts need the soft layer's outer radius (mm)"
        )
    r_rigid, r_soft = float(h["r_rigid"]), float(h["r_soft"])
    if kind == "n_bar":
        return LoopSetting("n_bar", LoopParameters(o["n"], o["a"], o["t"]), r_rigid, r_soft)
    links = o.get("links", 256)
    return LoopSetting(
        "strap", LoopParameters(links, o["l"] / links, o["t"]), r_rigid, r_soft, strap_length=float(o["l"])
    )


# ----------------------------------------------------------------------------- decisions
def exact_witness_clearance(loop: LoopParameters, v, d: float, rho: float):
    """Clearance (mm) of ``v`` if it is a valid witness (closed, simple, around both, clear), else None."""
    if v is None:
        return None
    cen = finger_centres(d)
    lengths = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
    clearance = float(link_distances(v, cen).min() - rho)
    if (
        np.abs(lengths - loop.a).max() <= LENGTH_TOLERANCE * max(1.0, loop.a)
        and clearance >= WITNESS_CLEARANCE_MM
        and is_simple(v)
        and all(winding_number(v, c) != 0 for c in cen)
    ):
        return clearance
    return None


#: Openings (fractions of d) of the thin stadium loops that seed the witness optimization.
STADIUM_SEED_FRACTIONS = (1.0, 0.8, 0.6, 0.4)


def decide(
    setting: LoopSetting,
    d: float,
    rho: float,
    *,
    time_limit: float = 20.0,
    max_boxes: int = 50_000_000,
    seeds=(),
    resume=None,
) -> SearchResult:
    """Whether a closed loop around both fingers clears discs of radius ``rho`` (mm) at opening ``d`` (mm).

    In order: the explicit stadium loop; each of ``seeds`` (joints, mm: witnesses found at other
    openings) as it is; the stadium loop, the seeds and (the first two that exist) the stadium loops
    around points (``rho`` -> 0) at ``f d`` for ``f`` in :data:`STADIUM_SEED_FRACTIONS`, each moved to
    a larger clearance by :func:`cspace.nbar_witness.optimize_clearance`; then the branch-and-bound
    (continuing ``resume``, the undecided boxes of an earlier search at the same ``d`` and ``rho``,
    when given). Every candidate is evaluated exactly (:func:`exact_witness_clearance`) before it is claimed.
    """
    from cspace.nbar_witness import optimize_clearance

    start = time.perf_counter()
    loop = setting.loop
    v = stadium_loop(loop, d, rho)
    clear = exact_witness_clearance(loop, v, d, rho)
    if clear is not None:
        return SearchResult(
            "witness",
            f"explicit stadium loop of {loop.n} links around both fingers, "
            f"clearance "
            f"{clear:.6f} mm (evaluated exactly)",
            0,
            time.perf_counter() - start,
            v,
            clear,
        )
    if setting.kind == "strap":
        assert setting.strap_length is not None  # loop_setting sets it for a strap
        bound = (setting.strap_length - 2 * math.pi * rho) / 2
        if d > bound:
            return SearchResult(
                "empty",
                f"l = {setting.strap_length:g} mm < 2 d + 2 pi rho = "
                f"{2 * d + 2 * math.pi * rho:.4f} mm: no closed curve of length l surrounds "
                "both discs (perimeter of their convex hull)",
                0,
                time.perf_counter() - start,
            )
        return SearchResult(
            "budget",
            f"between the {loop.n}-link construction and the perimeter bound {bound:.4f} mm: undecided",
            0,
            time.perf_counter() - start,
        )
    if resume is None and loop.perimeter >= 2 * d + 2 * math.pi * rho:
        seeds = [(str(name), np.asarray(sd, dtype=float)) for name, sd in seeds]
        for name, sd in seeds:
            clear = exact_witness_clearance(loop, sd, d, rho)
            if clear is not None:
                return SearchResult(
                    "witness",
                    f"the witness loop {name}, clearance {clear:.6f} mm at this opening (evaluated exactly)",
                    0,
                    time.perf_counter() - start,
                    sd,
                    clear,
                )
        starts = ([("the stadium loop", v)] if v is not None else []) + seeds
        thin = [
            (f"the stadium loop at d_mn = {f * d:g} mm around points", stadium_loop(loop, f * d, 1e-3 * rho))
            for f in STADIUM_SEED_FRACTIONS
        ]
        starts += [(name, sd) for name, sd in thin if sd is not None][:2]
        for name, sd in starts:
            cand = optimize_clearance(loop, sd, d, rho)
            clear = exact_witness_clearance(loop, cand, d, rho)
            if clear is not None:
                return SearchResult(
                    "witness",
                    f"a closed simple loop around both fingers with clearance "
                    f"{clear:.6f} mm (evaluated exactly; found by local optimization from "
                    f"{name})",
                    0,
                    time.perf_counter() - start,
                    cand,
                    clear,
                )
    res = search(
        loop,
        d,
        rho,
        time_limit=max(0.0, time_limit - (time.perf_counter() - start)),
        max_boxes=max_boxes,
        resume=resume,
    )
    return dataclasses.replace(res, seconds=time.perf_counter() - start)


_VERDICT = {"witness": "proven", "empty": "refuted", "budget": "unknown"}
_SOFT = {"witness": "refuted", "empty": "proven", "budget": "unknown"}
#: The two searches of a check: which disc, and the verdict each decides.
DISCS = {"rigid": "rigid_caging", "soft": "soft_deformation"}


class LoopMemory:
    """What the searches of one loop setting found, reused at later openings (mm).

    Decided searches (a witness or a refutation is a proof whatever the budget) are kept by opening
    and disc; witnesses seed the searches at other openings (each re-evaluated exactly there); the
    undecided boxes of the latest searches that ran out of budget are kept to resume them.
    """

    #: Searches whose undecided boxes are kept.
    MAX_PENDING = 8

    def __init__(self):
        self.decided: dict = {}
        self.witnesses: dict = {"rigid": [], "soft": []}
        self.pending: dict = {}
        #: (opening mm, disc) of every search that ran out of budget, in order.
        self.undecided: list = []

    def seeds(self, which: str, d: float, count: int = 3):
        """The ``count`` witnesses of disc ``which`` found nearest to ``d`` (mm), as ``(name, joints)``."""
        near = sorted(self.witnesses[which], key=lambda w: (abs(w[0] - d), w[0]))[:count]
        return [(f"found at d_mn = {dw:g} mm", v) for dw, v in near]

    def decide(self, setting: LoopSetting, d: float, which: str, **limits) -> SearchResult:
        """:func:`decide` for disc ``which`` (``"rigid"`` or ``"soft"``) at ``d`` (mm), reusing this memory."""
        key = (round(d, 9), which)
        if key in self.decided:
            return self.decided[key]
        rho = setting.rho_rigid if which == "rigid" else setting.rho_soft
        pending = self.pending.pop(key, None)
        res = decide(setting, d, rho, seeds=self.seeds(which, d), resume=pending, **limits)
        if res.status == "budget":
            self.undecided.append(key)
            if res.state is not None:
                self.pending[key] = res.state
                while len(self.pending) > self.MAX_PENDING:
                    self.pending.pop(next(iter(self.pending)))
            return res
        self.decided[key] = res
        if res.witness is not None and all(abs(dw - d) > 1e-9 for dw, _ in self.witnesses[which]):
            self.witnesses[which].append((float(d), res.witness))
        return res

    def transition_guess(self, setting: LoopSetting, which: str, lo: float, hi: float, *, steps: int = 10):
        """Where the loops' best clearance for disc ``which`` reaches 0 between ``lo`` and ``hi`` (mm), or None.

        Needs a decided witness at one end and a refutation at the other. The clearance of the witness
        moved to a locally largest clearance (:func:`cspace.nbar_witness.optimize_clearance`) is
        followed by false position (Illinois) towards the refuted end. A guess, not a bound: the
        optimum is local, so the change may lie beyond it.
        """
        from cspace.nbar_witness import optimize_clearance

        found = [self.decided.get((round(e, 9), which)) for e in (lo, hi)]
        ends = [r for r in found if r is not None]
        if len(ends) != 2 or {r.status for r in ends} != {"witness", "empty"}:
            return None
        wi = 0 if ends[0].status == "witness" else 1
        d_pos, d_neg = (lo, hi) if wi == 0 else (hi, lo)
        rho = setting.rho_rigid if which == "rigid" else setting.rho_soft
        cen_clear = lambda v, d: float(link_distances(v, finger_centres(d)).min() - rho)  # noqa: E731
        v_pos = optimize_clearance(setting.loop, ends[wi].witness, d_pos, rho)
        if v_pos is None:
            return None
        c_pos = cen_clear(v_pos, d_pos)
        v_neg = optimize_clearance(setting.loop, v_pos, d_neg, rho)
        if v_neg is None or c_pos <= 0:
            return None
        c_neg = cen_clear(v_neg, d_neg)
        if c_neg >= 0:
            return None
        side = 0
        for _ in range(steps):
            d = (d_pos * c_neg - d_neg * c_pos) / (c_neg - c_pos)
            v = optimize_clearance(setting.loop, v_pos, d, rho)
            if v is None:
                return None
            c = cen_clear(v, d)
            if c > 0:
                d_pos, c_pos, v_pos = d, c, v
                c_neg = c_neg / 2 if side == 1 else c_neg
                side = 1
            else:
                d_neg, c_neg = d, c
                c_pos = c_pos / 2 if side == -1 else c_pos
                side = -1
            if abs(d_neg - d_pos) < 1e-3:
                break
        return 0.5 * (d_pos + d_neg)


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
        return {
            "d": self.d,
            "unit": "mm",
            "verdict": dict(self.verdict),
            "reasons": dict(self.reasons),
            "rigid_search": self.rigid.to_dict(),
            "soft_search": self.soft.to_dict(),
            "seconds": round(self.seconds, 3),
        }


def check_loop(
    setting: LoopSetting,
    d: float,
    *,
    time_limit: float = 20.0,
    max_boxes: int = 50_000_000,
    discs=("rigid", "soft"),
    memory: LoopMemory | None = None,
) -> LoopCheck:
    """The certified verdicts at opening ``d`` (mm); each search gets ``time_limit`` seconds.

    ``discs``: the searches to run (a verdict whose search is not run is ``unknown``, "not computed";
    the grasp needs both). ``memory``: reuse and record decided searches and witnesses (a fresh one
    by default).
    """
    start = time.perf_counter()
    memory = LoopMemory() if memory is None else memory
    res = {}
    for which in ("rigid", "soft"):
        res[which] = (
            memory.decide(setting, d, which, time_limit=time_limit, max_boxes=max_boxes)
            if which in discs
            else SearchResult("budget", "not computed", 0, 0.0)
        )
    rig, soft = res["rigid"], res["soft"]
    verdict = {"rigid_caging": _VERDICT[rig.status], "soft_deformation": _SOFT[soft.status]}
    verdict["grasp"] = conjunction(verdict["rigid_caging"], verdict["soft_deformation"])
    reasons = {
        "rigid_caging": f"rigid discs (rho = {setting.rho_rigid:g} mm): {rig.reason}",
        "soft_deformation": f"soft discs (rho = {setting.rho_soft:g} mm): {soft.reason}",
        "grasp": "both proven"
        if verdict["grasp"] == PROVEN
        else ("one refuted" if verdict["grasp"] == REFUTED else "one undecided"),
    }
    return LoopCheck(d, verdict, reasons, rig, soft, time.perf_counter() - start)


def describe_setting(setting: LoopSetting) -> str:
    """The loop in one line (mm)."""
    if setting.kind == "strap":
        return (
            f"strap l = {setting.strap_length:g} mm, t = {setting.loop.t:g} mm (witnesses from the "
            f"{setting.loop.n}-link loop of that length)"
        )
    p = setting.loop
    return f"{p.n} links of a = {p.a:g} mm, t = {p.t:g} mm (perimeter {p.perimeter:g} mm)"
