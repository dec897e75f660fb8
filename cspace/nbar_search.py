"""Branch-and-bound decision of the loop questions: a surrounding configuration that clears the discs.

For a closed loop of ``n`` equal links (:class:`cspace.nbar.LoopParameters`, mm)
around two disc fingers at ``(+-d/2, 0)`` (mm), :func:`search` decides whether a
configuration exists in which the loop surrounds both finger centres (winding
number nonzero about each) and every link clears discs of radius ``rho = r + t``
(mm) about them. The search runs over boxes of the parametrization of
:mod:`cspace.nbar` (joint centroid, first ``n - 1`` link directions), whose
module docstring gives the soundness argument of every pruning rule. Outcomes:

- ``"witness"``: a closed configuration evaluated exactly at itself (proof of existence);
- ``"empty"``: every box was removed by a certified rule, or the loop is too short
  for the perimeter bound below (proof of non-existence);
- ``"budget"``: the box or time budget ran out first (unknown).

Perimeter bound (a necessary condition, used as a refutation): the discs lie in
the convex hull of a polygon that surrounds them without entering them, so
``n a >= perimeter of that hull >= perimeter of the hull of the two discs =
2 d + 2 pi rho`` (perimeter is monotone under inclusion of convex sets). This is
the strap's closed form (conditions/strap.py); it is necessary, not sufficient,
for a loop with finitely many links.

The verdicts: rigid-part caging at ``d`` is *proven* by a witness with
``rho = r_rigid + t`` (a surrounding configuration cannot reach Q_dist without a
link crossing a finger, so it is caged by topology) and *refuted* by ``"empty"``;
soft-part deformation is *proven* by ``"empty"`` with ``rho = r_soft + t`` and
*refuted* by a witness; the grasp is both.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from cspace._nbar_kernels import _eval_box, _run
from cspace.nbar import (
    N_HULL_DIRECTIONS,
    LoopParameters,
    finger_centres,
    is_simple,
    link_distances,
    weights,
    winding_number,
)
from cspace.tolerances import LENGTH_TOLERANCE, WITNESS_CLEARANCE_MM

__all__ = ["SearchResult", "SearchState", "search", "search_domain", "perimeter_bound"]

_STACK = 4096
N_RAYS = 8


@dataclass(frozen=True)
class SearchState:
    """The undecided boxes of a search that ran out of budget (mm, radians), and the boxes examined."""

    lo: np.ndarray = field(repr=False)
    hi: np.ndarray = field(repr=False)
    boxes: int


@dataclass(frozen=True)
class SearchResult:
    """Outcome of one search.

    Attributes
    ----------
    status : str
        ``"witness"``, ``"empty"`` or ``"budget"``.
    reason : str
        One sentence: what proves it, or what ran out.
    boxes : int
        Boxes examined.
    seconds : float
    witness : ndarray or None
        Joint positions (n x 2, mm) of the witness configuration.
    witness_clearance : float or None
        Its clearance (mm): smallest centre-to-link distance minus ``rho``.
    state : SearchState or None
        For ``"budget"`` after boxes were examined: the undecided boxes, to resume the search.
    """

    status: str
    reason: str
    boxes: int
    seconds: float
    witness: np.ndarray | None = field(default=None, repr=False)
    witness_clearance: float | None = None
    state: SearchState | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON form (mm); the witness as a list of joints."""
        return {
            "status": self.status,
            "reason": self.reason,
            "boxes": self.boxes,
            "seconds": round(self.seconds, 3),
            "witness_joints_mm": None if self.witness is None else np.round(self.witness, 9).tolist(),
            "witness_clearance_mm": self.witness_clearance,
        }


def perimeter_bound(p: LoopParameters, rho: float) -> float:
    """Largest ``d`` (mm) allowed by the necessary condition ``n a >= 2 d + 2 pi rho``."""
    return (p.perimeter - 2 * math.pi * rho) / 2


def search_domain(p: LoopParameters, d: float, rho: float, *, symmetry: bool = True):
    """The initial box (mm, radians), or ``None`` when it is empty (the loop cannot reach around).

    The centroid lies within ``R = n a / 2 - rho`` of both centres (cspace.nbar, rule 7);
    with the reflections ``cx, cy >= 0``; ``phi_0`` in ``[0, pi]``, the others in ``[0, 2 pi]``.
    Without ``symmetry``: ``cx``, ``cy`` of both signs and every direction in ``[0, 2 pi]``.
    """
    R = p.perimeter / 2 - rho
    b = d / 2
    if R <= b:
        return None
    lo = np.zeros(p.n + 1)
    hi = np.empty(p.n + 1)
    hi[0] = R - b
    hi[1] = math.sqrt(R * R - b * b)
    hi[2] = math.pi
    hi[3:] = 2 * math.pi
    if not symmetry:
        lo[:2] = -hi[:2]
        hi[2] = 2 * math.pi
    return lo, hi


def search(
    p: LoopParameters,
    d: float,
    rho: float,
    *,
    max_boxes: int = 50_000_000,
    time_limit: float = 30.0,
    use_perimeter_bound: bool = True,
    symmetry: bool = True,
    workers: int = 2,
    resume: SearchState | None = None,
) -> SearchResult:
    """Decide whether a surrounding, clearing, closed configuration exists (see the module docstring).

    Parameters
    ----------
    p : LoopParameters
    d : float
        Finger centre distance ``d_mn``, mm (``>= 0``).
    rho : float
        Finger radius plus the links' half thickness, mm (``> 0``).
    max_boxes : int
        Box budget (counted from the first box, also when resuming); then the answer is ``"budget"``.
    time_limit : float
        Seconds of this call; checked between chunks of boxes.
    use_perimeter_bound : bool
        Refute at once when ``n a < 2 d + 2 pi rho`` (a proof); off, the boxes must do it.
    symmetry : bool
        Use the symmetry reductions of :mod:`cspace.nbar` (off: the whole domain, for tests).
    workers : int
        Depth-first searches run side by side in threads (each on its share of the boxes, shares
        rebalanced between chunks of a fixed number of boxes): the outcome does not depend on timing,
        only on ``workers``, except where the time limit stops the search.
    resume : SearchState, optional
        The boxes a ``"budget"`` answer left undecided (:attr:`SearchResult.state`), for the same
        ``p``, ``d``, ``rho`` and ``symmetry``: the search goes on with them instead of starting over.
    """
    if not (math.isfinite(d) and d >= 0):
        raise ValueError(f"d_mn must be finite and >= 0 mm, got {d!r}")
    if not (math.isfinite(rho) and rho > 0):
        raise ValueError(f"rho = r + t must be finite and > 0 mm, got {rho!r}")
    if max_boxes < 1:
        raise ValueError(f"max_boxes must be >= 1, got {max_boxes!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    start = time.perf_counter()
    if use_perimeter_bound and p.perimeter < 2 * d + 2 * math.pi * rho:
        return SearchResult(
            "empty",
            f"perimeter n a = {p.perimeter:.4f} mm < 2 d + 2 pi rho = "
            f"{2 * d + 2 * math.pi * rho:.4f} mm (hull of the discs)",
            0,
            time.perf_counter() - start,
        )
    dom = search_domain(p, d, rho, symmetry=symmetry)
    if dom is None:
        return SearchResult(
            "empty",
            f"n a / 2 - rho = {p.perimeter / 2 - rho:.4f} mm <= d/2: no joint can be within reach of both fingers",
            0,
            time.perf_counter() - start,
        )
    n = p.n
    W = weights(n)
    absW = np.abs(W)
    cen = finger_centres(d)
    ang = np.arange(N_HULL_DIRECTIONS) * (2 * math.pi / N_HULL_DIRECTIONS)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    rang = np.arange(N_RAYS) * (2 * math.pi / N_RAYS)
    rays = np.stack([np.cos(rang), np.sin(rang)], axis=1)
    ray_len = p.perimeter / 2 + 1.0  # beyond every joint's reach (rule 7)
    args = (n, p.a, W, absW, cen, rho, dirs, rays, ray_len)
    stacks = [(np.empty((_STACK, n + 1)), np.empty((_STACK, n + 1))) for _ in range(workers)]
    wits = [np.zeros((n, 2)) for _ in range(workers)]
    tops = [0] * workers
    if resume is None:
        lo, hi = dom
        work = np.empty((9, 2 * n + 2))
        alive, _ = _eval_box(lo, hi, *args, work, symmetry)
        boxes = 1
        if not alive:
            return SearchResult(
                "empty", "the whole domain is removed by the bounds", boxes, time.perf_counter() - start
            )
        stacks[0][0][0] = lo
        stacks[0][1][0] = hi
        tops[0] = 1
    else:
        boxes = resume.boxes
        for i in range(len(resume.lo)):  # round-robin: every worker gets large and small boxes
            w = i % workers
            if tops[w] >= _STACK:
                raise ValueError("the resumed state holds more boxes than the workers' stacks")
            stacks[w][0][tops[w]] = resume.lo[i]
            stacks[w][1][tops[w]] = resume.hi[i]
            tops[w] += 1
    chunk = 4_000
    pool = ThreadPoolExecutor(max_workers=workers) if workers > 1 else None
    try:
        while True:
            _rebalance(stacks, tops)
            budget = max(1, min(chunk, (max_boxes - boxes) // max(1, sum(t > 0 for t in tops))))

            def one(w, budget=budget):
                return _run(stacks[w][0], stacks[w][1], tops[w], budget, *args, wits[w], symmetry)

            busy = [w for w in range(workers) if tops[w] > 0]
            outs = list(pool.map(one, busy)) if pool is not None and len(busy) > 1 else [one(w) for w in busy]
            for w, (_, top, pops, _) in zip(busy, outs, strict=True):
                tops[w] = top
                boxes += pops
            elapsed = time.perf_counter() - start
            for w, (status, _, _, _) in zip(busy, outs, strict=True):  # the lowest worker's witness
                if status == 1:
                    return _checked_witness(p, wits[w].copy(), cen, rho, boxes, elapsed)
            if any(o[0] == 3 for o in outs):
                return SearchResult("budget", f"box stack of {_STACK} full after {boxes} boxes", boxes, elapsed)
            if sum(tops) == 0:
                return SearchResult(
                    "empty",
                    f"all {boxes} boxes removed by certified bounds (closure, a link "
                    "surely overlapping a disc, a disc outside the joints' hull, or a ray from a "
                    "finger no link can cross)",
                    boxes,
                    elapsed,
                )
            if boxes >= max_boxes or elapsed > time_limit:
                state = SearchState(
                    np.concatenate([stacks[w][0][: tops[w]] for w in range(workers)]),
                    np.concatenate([stacks[w][1][: tops[w]] for w in range(workers)]),
                    boxes,
                )
                return SearchResult(
                    "budget",
                    f"budget spent ({boxes} boxes, {elapsed:.1f} s) with {sum(tops)} boxes undecided",
                    boxes,
                    elapsed,
                    state=state,
                )
    finally:
        if pool is not None:
            pool.shutdown()


def _rebalance(stacks, tops) -> None:
    """Give every idle worker every other box of the fullest stack, bottom first (large boxes), in place."""
    for w in range(len(tops)):
        if tops[w] > 0:
            continue
        src = max(range(len(tops)), key=lambda k: (tops[k], -k))
        if tops[src] < 2:
            return
        lo, hi = stacks[src]
        give = np.arange(0, tops[src], 2)
        keep = np.arange(1, tops[src], 2)
        stacks[w][0][: len(give)] = lo[give]
        stacks[w][1][: len(give)] = hi[give]
        tops[w] = len(give)
        lo[: len(keep)] = lo[keep]
        hi[: len(keep)] = hi[keep]
        tops[src] = len(keep)


def _checked_witness(p, v, cen, rho, boxes, elapsed) -> SearchResult:
    """Re-evaluate the kernel's witness in numpy (independently of the kernel) before claiming it."""
    lengths = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
    clearance = float(link_distances(v, cen).min() - rho)
    ok = (
        np.abs(lengths - p.a).max() <= LENGTH_TOLERANCE * max(1.0, p.a)
        and clearance >= WITNESS_CLEARANCE_MM
        and is_simple(v)
        and all(winding_number(v, c) != 0 for c in cen)
    )
    if not ok:  # the kernel does not re-measure link lengths: rounding at a large scale can fail here
        return SearchResult(
            "budget",
            "the search's candidate configuration failed the exact re-check "
            "(link lengths or clearance after rounding); nothing is claimed",
            boxes,
            elapsed,
        )
    return SearchResult(
        "witness",
        f"a closed simple loop around both fingers with clearance {clearance:.6f} mm (found after {boxes} boxes)",
        boxes,
        elapsed,
        v,
        clearance,
    )
