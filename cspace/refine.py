"""Adaptive refinement of mixed cells: the CEGAR search over split cells, and splitting soft-free suspects.

A uniform grid of certified cell classes (:func:`cspace.clearance.classify`) cannot decide where
mixed cells (neither surely free nor surely blocked) matter: a narrow passage, a small pocket. This
module refines only those cells, octree-like: a MIXED cell is split into 2 x 2 x 2 children (halving
x, y and theta), each classified by the same certified kernel as the grid's cells with its own,
halved bound; MIXED children are split again, down to ``max_level`` halvings (cells
``2^-max_level`` times the grid's, mm and degrees). It states geometric facts only; what they mean
for a grasp is drawn by the caller (:mod:`verify.kinds.polygon.refine`).

The CEGAR search (:class:`CegarSearch`)
---------------------------------------
The *leaves* are the grid's cells that were never split and the children that were not split
again. Their closed boxes cover the window. Two leaves are *adjacent* when their closed boxes meet
(a face, an edge or a corner, at any levels; theta is periodic, so leaves meet across the seam).
From a configuration ``q``, each round:

1. A 0-1 breadth-first search from q's leaf over the non-BLOCKED leaves (cost 1 for entering a
   MIXED leaf, 0 for a FREE one) finds the fewest MIXED leaves on any chain from q to the window's
   border.
2. No chain at all: q's component is **closed** (:attr:`Closure.CLOSED`). Every free configuration
   lies in a non-BLOCKED leaf (a BLOCKED leaf holds none), and a continuous path that leaves a closed
   box enters a box meeting it, so any path of free configurations from q stays among the leaves the
   search reached (full, 26-like connectivity across levels and the theta seam: the
   over-approximation). None touches the border, so no such path reaches it.
3. A chain of FREE leaves only: an **escape** (:attr:`Closure.ESCAPE`). A FREE leaf is free
   throughout its closed box (the certified bound holds on the closed box), so two FREE leaves whose
   closed boxes share a point are joined by the straight segments from their centres to that point,
   inside their union; q lies in the first leaf (a box is convex) and the last touches the border.
   This is the under-approximation; it is sound with corner contacts, so it needs no face
   connectivity (face-adjacent chains, as on the uniform grid, are a special case).
4. Otherwise a second search from the border gives each leaf the fewest MIXED leaves on a chain
   through it; every MIXED leaf on a cheapest chain (within ``slack``) is split, and the round
   repeats, until a budget of leaves, rounds or seconds is spent, or the cheapest chains' mixed
   leaves are at ``max_level`` (:attr:`Closure.UNDECIDED`, with its :class:`StopReason`).

A coarse FREE cell is free throughout, so the grid's FREE cells are merged into components (full
connectivity) once: each component is one node of the search, whatever its size. Splitting only
ever shrinks the over-approximation and grows the under-approximation, so a fact found at any round
holds of the exact configuration space.

Soft-free suspects (:func:`split_soft_cells`)
---------------------------------------------
Given grid cells that may hold a configuration free of the soft fingers, each is split depth first
until every child is BLOCKED for the rigid part (it holds no rigid-free configuration) or for the
soft part, or a child of a cell marked *linked* is soft-FREE (or its centre is exactly soft-free
beyond the bound): a soft-free configuration.

Units: mm and degrees at every interface (radians inside the kernels, :mod:`cspace._refine_kernels`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from cspace._refine_kernels import (
    _INF,
    _border_sources,
    _free_pairs,
    _leaf_at,
    _reached_cells,
    _replay_ids,
    _search,
    _select,
    _soft_blocked_reached,
    _soft_cells,
    _split,
    _tree_border,
)
from cspace.clearance import BLOCKED, FREE
from cspace.grid import GridSpec, GridTooLargeError
from cspace.tolerances import (
    CELL_ALIGNMENT,
    DEFAULT_MAX_LEAVES,
    DEFAULT_MAX_LEVEL,
    DEFAULT_MAX_ROUNDS,
    DEFAULT_MEMORY_BUDGET_GB,
    DEFAULT_REFINE_SECONDS,
    DEFAULT_REFINE_SLACK,
    THETA_ALIGNMENT,
)
from cspace.topology import label_periodic

__all__ = [
    "RefineBudget",
    "SplitCells",
    "CegarSearch",
    "CegarWorkspace",
    "CegarOutcome",
    "Closure",
    "StopReason",
    "SoftSplit",
    "SoftSplitStatus",
    "split_soft_cells",
    "CEGAR_BYTES_PER_CELL",
]

#: An edge array of no rows: a part with no edges is free everywhere (no rigid part, :func:`split_soft_cells`).
_NO_EDGES = np.zeros((0, 7))

#: Bytes the CEGAR search holds per cell of its grid: the FREE components' labels (int64) and the cells'
#: tree roots (int64), its search arrays per node (distances, queues, marks), the classes' copy.
CEGAR_BYTES_PER_CELL = 72


class Closure(StrEnum):
    """What a CEGAR run found about the component of its configuration (module docstring)."""

    #: The component among possibly-free leaves does not reach the window's border.
    CLOSED = "closed"
    #: A chain of surely free leaves joins the configuration to the window's border.
    ESCAPE = "escape"
    #: Neither, within the budget.
    UNDECIDED = "undecided"


class StopReason(StrEnum):
    """What stopped an undecided refinement."""

    #: The budget's leaves (or rounds) are spent.
    CELL_BUDGET = "cell budget"
    #: The budget's seconds are spent.
    TIME_LIMIT = "time limit"
    #: The deciding mixed cells are at the budget's finest level.
    RESOLUTION = "resolution"


@dataclass(frozen=True)
class RefineBudget:
    """Limits of one refinement.

    Attributes
    ----------
    max_level : int
        Most halvings of a grid cell (its children are ``2^-max_level`` of its size, mm and degrees).
    max_leaves : int
        Most cells created by splitting; beyond it the search stops undecided.
    seconds : float
        Wall-time limit, s.
    max_rounds : int
        Most rounds of search and splitting.
    slack : int
        Split the MIXED cells of every chain with at most this many more MIXED cells than the cheapest.
    memory_gb : float
        The CEGAR search is not run on a grid whose arrays (:data:`CEGAR_BYTES_PER_CELL` a cell) would take
        more GB (:class:`CegarSearch` raises :class:`cspace.grid.GridTooLargeError`).
    """

    max_level: int = DEFAULT_MAX_LEVEL
    max_leaves: int = DEFAULT_MAX_LEAVES
    seconds: float = DEFAULT_REFINE_SECONDS
    max_rounds: int = DEFAULT_MAX_ROUNDS
    slack: int = DEFAULT_REFINE_SLACK
    memory_gb: float = DEFAULT_MEMORY_BUDGET_GB

    def __post_init__(self):
        if not (isinstance(self.max_level, int) and 1 <= self.max_level <= 12):
            raise ValueError(f"max_level must be an integer from 1 to 12, got {self.max_level!r}")
        if not (self.max_leaves > 0 and self.seconds > 0 and self.max_rounds > 0):
            raise ValueError("refinement budget (leaves, seconds, rounds) must be > 0")


@dataclass(frozen=True)
class SplitCells:
    """Which boxes a refinement split: rows ``(level, a, b, e)`` in split order, on ``grid``.

    A box of level ``l`` is ``2^-l`` of a grid cell, at integer coordinates ``(a, b, e)`` of that level
    (see :mod:`cspace._refine_kernels`). Only *where* to split is kept, never a class: a refinement
    at another setting that starts by splitting the same boxes (:meth:`CegarSearch.presplit`)
    classifies every child afresh at its own setting.
    """

    addresses: np.ndarray
    grid: GridSpec

    def on(self, g) -> np.ndarray | None:
        """The addresses on grid ``g``, or None when the two grids' cells are not aligned.

        Aligned: the same cells and theta lattice, the window shifted by whole cells (a sweep's grids
        all put a cell centre on q_obj).
        """
        f = self.grid
        if (
            f.cell_mm != g.cell_mm
            or f.cell_deg != g.cell_deg
            or f.ntheta != g.ntheta
            or f.periodic != g.periodic
            or abs(f.theta_lo_deg - g.theta_lo_deg) > THETA_ALIGNMENT * max(1.0, abs(g.theta_lo_deg))
        ):
            return None
        shift = []
        for lo_f, lo_g in ((f.x_lo, g.x_lo), (f.y_lo, g.y_lo)):
            cells = (lo_f - lo_g) / g.cell_mm
            if abs(cells - round(cells)) > CELL_ALIGNMENT:
                return None
            shift.append(int(round(cells)))
        out = self.addresses.copy()
        out[:, 1] += np.int64(shift[0]) << out[:, 0]
        out[:, 2] += np.int64(shift[1]) << out[:, 0]
        return out


@dataclass(frozen=True)
class CegarOutcome:
    """What one :meth:`CegarSearch.run` found, and how far it split.

    Attributes
    ----------
    closure : Closure
        ``CLOSED``, ``ESCAPE`` or ``UNDECIDED``.
    stopped_by : StopReason or None
        What stopped an ``UNDECIDED`` run; None otherwise.
    rounds : int
        Rounds of search and splitting.
    split_cells : int
        Cells created by splitting so far (by every run of the search).
    deepest : int
        The finest level split down to (0: nothing split).
    leaves : int
        Leaves of the split cells.
    finest_cell_mm, finest_cell_deg : float
        The finest cells' size (mm, degrees): the grid's divided by ``2^deepest``.
    """

    closure: Closure
    stopped_by: StopReason | None
    rounds: int
    split_cells: int
    deepest: int
    leaves: int
    finest_cell_mm: float
    finest_cell_deg: float


class CegarWorkspace:
    """The CEGAR searches' reusable arrays: the cells' node array and the per-node search arrays.

    A search allocates them once and hands them on (:meth:`CegarSearch.release`), so that a sequence
    of refinements (a sweep's) allocates no grid-sized arrays afresh. Whoever runs the searches owns
    one workspace (a verifier keeps one in its memory of settings); searches that share a workspace
    run one after another, never at once. Without one, each search makes its own.
    """

    def __init__(self):
        self.root: np.ndarray | None = None
        self.arrays: tuple | None = None


class CegarSearch:
    """The CEGAR search of the module docstring for one part against its fingers, on one grid.

    Parameters
    ----------
    classes : ndarray of int8, shape ``grid.shape``
        The grid's certified cell classes (FREE, MIXED, BLOCKED of :mod:`cspace.clearance`) for this part
        on the whole window: the window's border stands for the configurations far from the hand.
    grid : GridSpec
        The grid (mm, degrees).
    part : tuple
        The part and its fingers as :func:`cspace.clearance.classifier_inputs` returns them:
        ``(centres, radii, polys, edges, part_radius, extra)`` (mm); each split cell is classified with them.
    budget : RefineBudget
    free : Components, optional
        The components of the FREE cells (full connectivity, :func:`cspace.topology.label_periodic`),
        when the caller has them already.

    Raises
    ------
    GridTooLargeError
        When the search's arrays (:data:`CEGAR_BYTES_PER_CELL` a cell) would exceed ``budget.memory_gb``.

    Notes
    -----
    The split cells are kept between runs from different configurations (:meth:`run`): splitting is
    sound whatever aimed it. :meth:`reached_cells` and :meth:`reached_only_in_blocked` read the last
    run's search arrays, which live in the ``workspace`` (:class:`CegarWorkspace`): they are valid until
    the next run of any search sharing it. Call :meth:`release` when done.
    """

    def __init__(
        self,
        classes: np.ndarray,
        grid: GridSpec,
        part: tuple,
        budget: RefineBudget = RefineBudget(),
        free=None,
        workspace: CegarWorkspace | None = None,
    ):
        cls3, g = classes, grid
        self.ws = workspace if workspace is not None else CegarWorkspace()
        centres, radii, polys, edges, part_radius, extra = part
        self.g, self.budget = g, budget
        self._last: np.ndarray | None = None  # the last run's distances from its point, per node
        self.kernel_args = (edges, part_radius, centres, radii, polys, extra)
        nx, ny, nt = g.shape
        need = g.n_cells * CEGAR_BYTES_PER_CELL
        if need > budget.memory_gb * 1e9:
            raise GridTooLargeError(
                f"refining the mixed cells of a {nx} x {ny} x {nt} grid needs about "
                f"{need / 1e9:.1f} GB ({CEGAR_BYTES_PER_CELL} bytes a cell), more than the "
                f"memory budget of {budget.memory_gb:g} GB"
            )
        self.cls0 = np.ascontiguousarray(cls3.ravel())
        # The FREE cells' components (full connectivity), unless given.
        self.free = free or label_periodic(cls3 == FREE, full=True, periodic=g.periodic)
        self.flab = np.ascontiguousarray(self.free.labels.ravel().astype(np.int64))
        self.nlab = self.free.count
        self.ftouch = self.free.touches_border.copy()
        self.nc = self.cls0.size
        p_lab, p_fi, p_fj, p_fk, p_mc = _free_pairs(self.cls0, self.flab, self.ftouch, nx, ny, nt, g.periodic)
        order = np.argsort(p_lab, kind="stable")
        p_fi, p_fj, p_fk, p_mc = (np.ascontiguousarray(a[order]) for a in (p_fi, p_fj, p_fk, p_mc))
        self.pairs = (np.searchsorted(p_lab[order], np.arange(self.nlab + 2)).astype(np.int64), p_fi, p_fj, p_fk, p_mc)
        self.tree = _new_tree(1 << 16)
        # Each grid cell's tree node (-1: not split); a released refinement's array, reset, if there is one.
        kept, self.ws.root = self.ws.root, None
        self._root_base = kept if kept is not None and kept.size >= self.nc else np.full(self.nc, -1, dtype=np.int64)
        self.root = self._root_base[: self.nc]
        self.n_tree = 0
        self.out = np.empty(1 << 20, dtype=np.int64)
        self.stack = np.empty(16 * (budget.max_level + 2), dtype=np.int64)
        lvl, ta, tb, te, tcls, tchild, _ = self.tree
        # The grid's border cells and components (nothing is split yet; split ones are filtered out later).
        self._coarse_border = _border_sources(
            np.int64(1) << budget.max_level,
            budget.max_level,
            nx,
            ny,
            nt,
            g.periodic,
            self.cls0,
            self.root,
            self.nc,
            self.nlab,
            self.ftouch,
            lvl,
            ta,
            tb,
            te,
            tcls,
            tchild,
            0,
        )

    def release(self) -> None:
        """Hand the cells' node array back, reset, to the next search of its workspace (then unusable)."""
        lvl, tcell = self.tree[0], self.tree[6]
        self.root[tcell[: self.n_tree][lvl[: self.n_tree] == 0]] = -1
        self.ws.root = self._root_base

    def _workspace(self):
        """The searches' arrays, one entry per node, reset to "not reached".

        Allocated for every node up to the budget's leaves (again only when a tree outgrows them) and
        kept between rounds, runs and refinements (in the search's :class:`CegarWorkspace`): ``dq``,
        ``db`` and ``near`` are reset only where the previous searches set them (their ``touched`` lists
        ``t_q``, ``t_b``), so that a round costs what the searches reach, not the grid's size, and a
        refinement allocates no grid-sized arrays afresh. So the last run's arrays (read by
        :meth:`reached_cells`) are valid only until the next :meth:`run` of any search sharing the
        workspace.
        """
        nodes = self.nc + self.nlab + self.n_tree
        w = self.ws.arrays
        if w is None or w[0].size < nodes + 16:
            size = self.nc + self.nlab + max(self.n_tree + 16, min(self.budget.max_leaves + 16, 1 << 20))
            queues = (np.empty(size + 8, dtype=np.int64), np.empty(size + 8, dtype=np.int64))
            w = (
                np.full(size, _INF, dtype=np.int64),
                np.full(size, _INF, dtype=np.int64),
                np.zeros(size, dtype=np.int8),
                queues,
                np.empty(size, dtype=np.int64),
                np.empty(size, dtype=np.int64),
                np.zeros(1, dtype=np.int64),
                np.zeros(1, dtype=np.int64),
            )
            self.ws.arrays = w
        else:
            dq, db, near, _, t_q, t_b, n_q, n_b = w
            reset = t_q[: n_q[0]]
            dq[reset] = _INF
            near[reset] = 0
            db[t_b[: n_b[0]]] = _INF
            n_q[0] = n_b[0] = 0
        return w

    def split_cells(self) -> SplitCells:
        """The boxes split so far, in split order (a parent before its children)."""
        lvl, ta, tb, te, _, tchild, _ = self.tree
        n = np.flatnonzero(tchild[: self.n_tree] >= 0)
        return SplitCells(np.column_stack([lvl[n], ta[n], tb[n], te[n]]).astype(np.int64), self.g)

    def _split_ids(self, ids: np.ndarray, need: int) -> None:
        """Split the MIXED leaves ``ids`` into 8 children each, classified by the certified kernel.

        The tree grows first when it holds fewer than ``need`` nodes.
        """
        if need > self.tree[0].size:
            self.tree = _grow(self.tree, max(need, 2 * self.tree[0].size))
        g = self.g
        nx, ny, nt = g.shape
        lvl, ta, tb, te, tcls, tchild, tcell = self.tree
        self.n_tree = _split(
            ids,
            self.n_tree,
            self.nc,
            self.nlab,
            nx,
            ny,
            nt,
            self.root,
            lvl,
            ta,
            tb,
            te,
            tcls,
            tchild,
            tcell,
            g.x_lo,
            g.y_lo,
            g.cell_mm,
            math.radians(g.theta_lo_deg),
            math.radians(g.cell_deg),
            *self.kernel_args,
        )

    def presplit(self, addresses: np.ndarray, max_leaves: int) -> int:
        """Split the boxes ``addresses`` (rows level, a, b, e on this grid) that are MIXED leaves here.

        Level by level, so that a box's parent is split before it; stops before ``max_leaves`` split
        cells. Sound whatever the addresses: only MIXED leaves are split, and each child is classified
        by the certified kernel at this setting (the module docstring's argument holds for any tree
        so made). Returns the number of boxes split.
        """
        g = self.g
        nx, ny, nt = g.shape
        addresses = np.unique(np.asarray(addresses, dtype=np.int64).reshape(-1, 4), axis=0)  # never split twice
        done = 0
        for level in range(min(int(addresses[:, 0].max(initial=-1)), self.budget.max_level - 1) + 1):
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            ids = _replay_ids(
                addresses,
                level,
                nx,
                ny,
                nt,
                self.nc,
                self.nlab,
                self.budget.max_level,
                self.cls0,
                self.root,
                lvl,
                ta,
                tb,
                te,
                tcls,
                tchild,
            )
            need = self.n_tree + 9 * ids.size
            if ids.size == 0 or need > max_leaves:
                break
            self._split_ids(ids, need)
            done += ids.size
        return done

    def run(self, point, start: float) -> CegarOutcome:
        """Search from the configuration ``point`` (x mm, y mm, theta degrees), splitting where it decides.

        ``start`` is the :func:`time.perf_counter` value the budget's seconds count from. The outcome is
        ``CLOSED`` when the component of ``point``'s leaf among the non-BLOCKED leaves does not reach the
        window's border, ``ESCAPE`` when a chain of FREE leaves joins it to the border, else
        ``UNDECIDED`` with what stopped it.
        """
        g, budget, nc, nlab, cls0, flab, root = self.g, self.budget, self.nc, self.nlab, self.cls0, self.flab, self.root
        L = budget.max_level
        S = np.int64(1) << L
        nx, ny, nt = g.shape
        x, y, th = point
        i, j, k = g.cell_of(x, y, th)
        dth = ((th - (g.theta_lo_deg + k * g.cell_deg)) + g.period_deg / 2) % g.period_deg - g.period_deg / 2
        q_f = ((x - g.x_lo) / g.cell_mm, (y - g.y_lo) / g.cell_mm, k + 0.5 + dth / g.cell_deg)
        q_cell = (i * ny + j) * nt + k
        rounds, slack, status = 0, budget.slack, Closure.UNDECIDED
        lvl, ta, tb, te, tcls, tchild, tcell = self.tree
        coarse_border = self._coarse_border
        limit: StopReason | None = None
        while True:
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            dq, db, near, bufs, t_q, t_b, n_q, n_b = self._workspace()
            src = np.array([_leaf_at(*q_f, q_cell, nc, nlab, cls0, flab, root, tchild, ta, tb, te)], dtype=np.int64)
            args = (
                S,
                L,
                nx,
                ny,
                nt,
                g.periodic,
                cls0,
                root,
                flab,
                self.ftouch,
                nc,
                nlab,
                *self.pairs,
                lvl,
                ta,
                tb,
                te,
                tcls,
                tchild,
            )
            m = _search(src, dq, *args, slack, bufs[0], bufs[1], self.out, self.stack, dq, _INF, False, near, t_q, n_q)
            if m < 0:
                limit = StopReason.CELL_BUDGET
                break
            if m == _INF:
                status = Closure.CLOSED
                break
            if m == 0:
                status = Closure.ESCAPE
                break
            if rounds >= budget.max_rounds or time.perf_counter() - start > budget.seconds:
                limit = StopReason.CELL_BUDGET if rounds >= budget.max_rounds else StopReason.TIME_LIMIT
                break
            reached = t_q[: n_q[0]]
            border = np.concatenate(
                [
                    coarse_border[(coarse_border < nc) & (root[np.minimum(coarse_border, nc - 1)] < 0)],
                    _tree_border(
                        S, L, nx, ny, nt, g.periodic, nc, nlab, self.ftouch, lvl, ta, tb, te, tcls, tchild, self.n_tree
                    ),
                    np.sort(reached[near[reached] != 0]),
                ]
            )
            if (
                _search(
                    border,
                    db,
                    *args,
                    m + slack,
                    bufs[0],
                    bufs[1],
                    self.out,
                    self.stack,
                    dq,
                    m + slack,
                    True,
                    near,
                    t_b,
                    n_b,
                )
                < 0
            ):
                limit = StopReason.CELL_BUDGET
                break
            ids = _select(dq, db, m + slack, nc, nlab, self.n_tree, L, cls0, root, lvl, tcls, tchild, t_b, n_b[0])
            if ids.size == 0:
                slack += 1
                if slack > budget.slack + 8:
                    limit = StopReason.RESOLUTION  # the cheapest chains' mixed cells are at max_level
                    break
                continue
            need = self.n_tree + 9 * ids.size
            if need > budget.max_leaves:
                limit = StopReason.CELL_BUDGET
                break
            self._split_ids(ids, need)
            rounds += 1
            slack = budget.slack
        lvl, tchild = self.tree[0], self.tree[5]
        deepest = int(lvl[: self.n_tree].max()) if self.n_tree else 0
        leaves = int(np.count_nonzero(tchild[: self.n_tree] < 0))
        self._last = dq
        f = 2.0**deepest
        return CegarOutcome(
            status,
            limit if status == Closure.UNDECIDED else None,
            rounds,
            self.n_tree,
            deepest,
            leaves,
            g.cell_mm / f,
            g.cell_deg / f,
        )

    def reached_cells(self) -> np.ndarray:
        """The grid cells (bool, the grid's shape) holding a leaf that the last :meth:`run`'s search reached.

        Unsplit cells by their own node, FREE cells by their component's node (every cell of a reached
        component), split cells by their reached non-BLOCKED leaves. After a ``CLOSED`` run they hold
        every configuration of the part's free space joined to the run's point.
        """
        tcls, tchild, tcell = self.tree[4], self.tree[5], self.tree[6]
        if self._last is None:
            raise RuntimeError("reached_cells needs a run first")
        reached = np.zeros(self.nc, dtype=np.bool_)
        _reached_cells(self._last, self.nc, self.nlab, self.n_tree, self.flab, tcell, tchild, tcls, reached)
        return reached.reshape(self.g.shape)

    def reached_only_in_blocked(self, classes: np.ndarray) -> bool:
        """Whether every leaf the last :meth:`run`'s search reached lies in a grid cell BLOCKED in ``classes``.

        ``classes`` (int8, the grid's shape) are another part's classes on the same grid (e.g. the soft
        part's); only the cells of :meth:`reached_cells` are read.
        """
        tcls, tchild, tcell = self.tree[4], self.tree[5], self.tree[6]
        if self._last is None:
            raise RuntimeError("reached_only_in_blocked needs a run first")
        other = np.ascontiguousarray(np.asarray(classes).ravel())
        # Which FREE components lie in BLOCKED cells of ``classes`` throughout (those not reached are not read).
        bad = np.bincount(self.flab[(self.cls0 == FREE) & (other != BLOCKED)], minlength=self.nlab + 1)
        return bool(
            _soft_blocked_reached(self._last, self.nc, self.nlab, self.n_tree, other, bad == 0, tcell, tchild, tcls)
        )


def _new_tree(cap):
    return (
        np.zeros(cap, dtype=np.int64),
        np.zeros(cap, dtype=np.int64),
        np.zeros(cap, dtype=np.int64),
        np.zeros(cap, dtype=np.int64),
        np.zeros(cap, dtype=np.int8),
        np.full(cap, -1, dtype=np.int64),
        np.zeros(cap, dtype=np.int64),
    )


def _grow(tree, cap):
    new = _new_tree(cap)
    for a, b in zip(new, tree, strict=True):
        a[: b.size] = b
    return new


class SoftSplitStatus(StrEnum):
    """What :func:`split_soft_cells` found."""

    #: A soft-free configuration in a linked cell (:attr:`SoftSplit.config`).
    SOFT_FREE = "soft free"
    #: Every child is BLOCKED for the rigid or for the soft part: the cells hold no configuration free of both.
    BLOCKED = "blocked"
    #: Some child is still MIXED at the finest level.
    RESOLUTION = "resolution"
    #: The budget's children were made before either was settled.
    CELL_BUDGET = "cell budget"


@dataclass(frozen=True)
class SoftSplit:
    """Outcome of :func:`split_soft_cells`: its status and, for ``SOFT_FREE``, the configuration found."""

    status: SoftSplitStatus
    #: ``(x mm, y mm, theta deg)`` of the soft-free child (or child centre), or None.
    config: tuple[float, float, float] | None = None


_SOFT_STATUS = {
    1: SoftSplitStatus.SOFT_FREE,
    0: SoftSplitStatus.BLOCKED,
    -1: SoftSplitStatus.RESOLUTION,
    -2: SoftSplitStatus.CELL_BUDGET,
}


def split_soft_cells(
    cells: np.ndarray,
    linked: np.ndarray,
    grid: GridSpec,
    soft: tuple,
    rigid: tuple | None = None,
    *,
    max_level: int,
    max_leaves: int,
) -> SoftSplit:
    """Split grid cells that may hold a soft-free configuration until each child is settled (module docstring).

    Parameters
    ----------
    cells : ndarray of int64, shape (n, 3)
        Grid cells ``(i, j, k)`` to split, in the order to visit them (depth first).
    linked : ndarray of bool, shape (n,)
        Cells where a soft-free child counts as found (e.g. surely rigid-free cells joined to a given
        configuration); in the others children are only settled.
    grid : GridSpec
    soft : tuple
        The part against the soft fingers, as :func:`cspace.clearance.classifier_inputs` returns it:
        ``(centres, radii, polys, edges, part_radius, extra)`` (mm).
    rigid : tuple, optional
        The rigid part against the rigid fingers, likewise (with the same ``extra``); None: no rigid part,
        every child is rigid-free.
    max_level : int
        Most halvings of a grid cell.
    max_leaves : int
        Most children made.

    Returns
    -------
    SoftSplit
        ``SOFT_FREE`` with the configuration (mm, mm, degrees), ``BLOCKED``, ``RESOLUTION`` or ``CELL_BUDGET``.
    """
    s_centres, s_radii, s_polys, s_edges, s_radius, extra = soft
    if rigid is None:
        r_edges, r_radius, r_centres, r_radii, r_polys = _NO_EDGES, 0.0, s_centres, s_radii, s_polys
    else:
        r_centres, r_radii, r_polys, r_edges, r_radius, _ = rigid
    g = grid
    status, x, y, th = _soft_cells(
        cells,
        linked,
        max_level,
        max_leaves,
        g.x_lo,
        g.y_lo,
        g.cell_mm,
        math.radians(g.theta_lo_deg),
        math.radians(g.cell_deg),
        r_edges,
        r_radius,
        r_centres,
        r_radii,
        r_polys,
        s_edges,
        s_radius,
        s_centres,
        s_radii,
        s_polys,
        extra,
    )
    if status == 1:
        return SoftSplit(SoftSplitStatus.SOFT_FREE, (float(x), float(y), math.degrees(th)))
    return SoftSplit(_SOFT_STATUS[int(status)])
