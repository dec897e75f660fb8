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

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cspace.nbar import LoopParameters, finger_centres, is_simple, link_distances, stadium_loop, winding_number
from cspace.nbar_search import LENGTH_TOLERANCE, SearchResult, perimeter_bound, search
from verify.verdicts import conjunction

__all__ = ["LOOP_SHAPES", "LoopSetting", "loop_setting", "decide", "check_loop", "describe_setting",
           "exact_witness_clearance", "perimeter_bound"]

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
        raise ScenarioError(f"{scenario.source} [hand]: missing key 'r_soft': a loop's verdicts need the soft "
                            "layer's outer radius (mm)")
    r_rigid, r_soft = float(h["r_rigid"]), float(h["r_soft"])
    if kind == "n_bar":
        return LoopSetting("n_bar", LoopParameters(o["n"], o["a"], o["t"]), r_rigid, r_soft)
    links = o.get("links", 256)
    return LoopSetting("strap", LoopParameters(links, o["l"] / links, o["t"]), r_rigid, r_soft,
                       strap_length=float(o["l"]))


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
    """Whether a closed loop around both fingers clears discs of radius ``rho`` (mm) at opening ``d`` (mm)."""
    start = time.perf_counter()
    loop = setting.loop
    v = stadium_loop(loop, d, rho)
    clear = exact_witness_clearance(loop, v, d, rho)
    if clear is not None:
        return SearchResult("witness", f"explicit stadium loop of {loop.n} links around both fingers, "
                            f"clearance "
                            f"{clear:.6f} mm (evaluated exactly)", 0, time.perf_counter() - start, v, clear)
    if setting.kind == "strap":
        assert setting.strap_length is not None  # loop_setting sets it for a strap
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


def describe_setting(setting: LoopSetting) -> str:
    """The loop in one line (mm)."""
    if setting.kind == "strap":
        return (f"strap l = {setting.strap_length:g} mm, t = {setting.loop.t:g} mm (witnesses from the "
                f"{setting.loop.n}-link loop of that length)")
    p = setting.loop
    return f"{p.n} links of a = {p.a:g} mm, t = {p.t:g} mm (perimeter {p.perimeter:g} mm)"
