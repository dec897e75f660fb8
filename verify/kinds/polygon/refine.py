"""Adaptive refinement of mixed cells where a uniform grid cannot decide.

A check on a uniform grid (:func:`verify.kinds.polygon.check.check_setting`) leaves a verdict
``unknown`` when mixed cells (neither surely free nor surely blocked) decide
it: a narrow passage of q_obj's cage, or a small pocket of ``C'_free``. This
module refines only those cells, octree-like: a MIXED cell is split into
2 x 2 x 2 children (halving x, y and theta), each classified by the same
certified kernel (:func:`cspace._kernels._classify_box`) with its own, halved
bound; MIXED children are split again, down to ``max_level`` halvings
(cells ``2^-max_level`` times the grid's, mm and degrees).

Rigid caging: a CEGAR loop
--------------------------
The *leaves* are the grid's cells that were never split and the children
that were not split again. Their closed boxes cover the window. Two leaves
are *adjacent* when their closed boxes meet (a face, an edge or a corner, at
any levels; theta is periodic, so leaves meet across the seam). Each round:

1. A 0-1 breadth-first search from q_obj's leaf over the non-BLOCKED leaves
   (cost 1 for entering a MIXED leaf, 0 for a FREE one) finds the fewest MIXED
   leaves on any chain from q_obj to the window border (``Q_dist``).
2. No chain at all: **caging is proven.** Every free configuration lies in a
   non-BLOCKED leaf (a BLOCKED leaf holds none), and a continuous path that
   leaves a closed box enters a box meeting it, so any path of free
   configurations from q_obj stays among the leaves the search reached
   (full, 26-like connectivity across levels and the theta seam: the
   over-approximation). None touches the border, so no path reaches Q_dist.
3. A chain of FREE leaves only: **an escape is proven.** A FREE leaf is free
   throughout its closed box (the certified bound holds on the closed box), so
   two FREE leaves whose closed boxes share a point are joined by the straight
   segments from their centres to that point, inside their union; q_obj lies in
   the first leaf (a box is convex) and the last touches Q_dist. This is the
   under-approximation; it is sound with corner contacts, so it needs no face
   connectivity (face-adjacent chains, as on the uniform grid, are a special
   case).
4. Otherwise a second search from the border gives each leaf the fewest MIXED
   leaves on a chain through it; every MIXED leaf on a cheapest chain (within
   ``slack``) is split, and the round repeats, until a budget of leaves or
   seconds is spent (``unknown``).

A coarse FREE cell is free throughout, so the grid's FREE cells are merged
into components (full connectivity) once: each component is one node of the
search, whatever its size. Splitting only ever shrinks the over-approximation
and grows the under-approximation, so a verdict proven at any round is the
verdict of the exact configuration space.

Soft deformation follows: once the cage is proven, it is proven when every
leaf the first search reached lies in a grid cell that is surely soft-blocked
(``C'_free``, Eq. 2); an escape refutes it (Q_dist is soft-free).

Eq. 10 pockets
--------------
A component of possibly soft-free cells that does not reach the border
(an *enclosed* component, full connectivity) made of MIXED cells only leaves
Eq. 10 ``unknown``. Splitting its cells recursively either finds a FREE leaf,
a **witness** that ``C'_free_ICS`` is not empty (the leaf's own component is
part of the enclosed one, which nothing outside it touches: splitting cannot
join components), or proves every leaf BLOCKED: the pocket holds no soft-free
configuration. When every enclosed component is so removed, every remaining
component reaches the border, which is what ``"empty at this resolution"``
says on the uniform grid.

``"empty at this resolution"`` is no proof: a pocket may be joined to Q_dist
through mixed cells only. The CEGAR loop above, run on the soft part against
the soft fingers from a surely soft-free cell (in a component of surely
soft-free cells that does not touch the border), refutes it when it proves
that cell's possibly soft-free component closed: the cell is then in
``C'_free_ICS``.

Units: mm and degrees at every interface.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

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
from cspace.clearance import BLOCKED, FLOAT_ALLOWANCE_MM, FREE, polygon_edges
from cspace.grid import DEFAULT_MEMORY_BUDGET_GB, GridSpec, GridTooLargeError, make_grid
from cspace.symmetry import rotational_symmetry
from cspace.topology import POSSIBLY_FREE, SURELY_FREE, label_periodic
from verify.kinds.polygon.check import GridCheck, grid_error
from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN

__all__ = ["RefineBudget", "RefinedCage", "SplitCells", "refine_cage", "refine_pockets", "refine_soft",
           "DEFAULT_MAX_LEVEL"]

#: An edge array of no rows: a part with no edges is free everywhere (the pockets' missing rigid part).
_NO_EDGES = np.zeros((0, 4))

#: Default number of halvings of the grid's cells (1 mm -> 1/64 mm, 1 degree -> 1/64 degree).
DEFAULT_MAX_LEVEL = 6


@dataclass(frozen=True)
class RefineBudget:
    """Limits of one refinement.

    Attributes
    ----------
    max_level : int
        Most halvings of a grid cell (its children are ``2^-max_level`` of its size, mm and degrees).
    max_leaves : int
        Most cells created by splitting; beyond it the verdict stays ``unknown``.
    seconds : float
        Wall-time limit, s.
    max_rounds : int
        Most rounds of search and splitting.
    slack : int
        Split the MIXED cells of every chain with at most this many more MIXED cells than the cheapest.
    memory_gb : float
        The CEGAR loop is not run on a grid whose arrays (:data:`CEGAR_BYTES_PER_CELL` a cell) would take
        more GB; the verdict then stays ``unknown``, limited by the memory budget.
    """

    max_level: int = DEFAULT_MAX_LEVEL
    max_leaves: int = 4_000_000
    seconds: float = 60.0
    max_rounds: int = 400
    slack: int = 0
    memory_gb: float = DEFAULT_MEMORY_BUDGET_GB

    def __post_init__(self):
        if not (isinstance(self.max_level, int) and 1 <= self.max_level <= 12):
            raise ValueError(f"max_level must be an integer from 1 to 12, got {self.max_level!r}")
        if not (self.max_leaves > 0 and self.seconds > 0 and self.max_rounds > 0):
            raise ValueError("refinement budget (leaves, seconds, rounds) must be > 0")


@dataclass
class RefinedCage:
    """Outcome of :func:`refine_cage`: verdicts and how they were reached."""

    verdict: dict
    reasons: dict
    rounds: int
    leaves: int
    finest_cell_mm: float
    finest_cell_deg: float
    seconds: float
    limited_by: str = ""  # when rigid_caging stays unknown: "cell budget", "time limit", "resolution", "memory budget"
    #: When the cage is proven but soft deformation is not: the grid cells holding the leaves of q_obj's
    #: component (bool, the grid's shape), for :func:`refine_soft`.
    cage_cells: np.ndarray | None = None
    #: The cells the CEGAR loop split, as a warm start for a nearby setting (:class:`SplitCells`).
    splits: SplitCells | None = None


@dataclass(frozen=True)
class SplitCells:
    """Which boxes a refinement split: rows ``(level, a, b, e)`` in split order, on ``grid``.

    A box of level ``l`` is ``2^-l`` of a grid cell, at integer coordinates ``(a, b, e)`` of that level
    (see :mod:`cspace._refine_kernels`). Only *where* to split is kept, never a class: a refinement
    at another setting that starts by splitting the same boxes (:func:`refine_cage`'s ``warm``)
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
        if (f.cell_mm != g.cell_mm or f.cell_deg != g.cell_deg or f.ntheta != g.ntheta or f.periodic != g.periodic
                or abs(f.theta_lo_deg - g.theta_lo_deg) > 1e-9 * max(1.0, abs(g.theta_lo_deg))):
            return None
        shift = []
        for lo_f, lo_g in ((f.x_lo, g.x_lo), (f.y_lo, g.y_lo)):
            cells = (lo_f - lo_g) / g.cell_mm
            if abs(cells - round(cells)) > 1e-6:
                return None
            shift.append(int(round(cells)))
        out = self.addresses.copy()
        out[:, 1] += np.int64(shift[0]) << out[:, 0]
        out[:, 2] += np.int64(shift[1]) << out[:, 0]
        return out


# ---------------------------------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------------------------------


def _error_bound(obj, hand, result: GridCheck) -> float:
    """The cells' extra bound (mm) as :func:`verify.kinds.polygon.check.check_setting` uses it.

    Checks first that ``result`` is a whole-window check of ``obj`` in ``hand``: its border must be Q_dist.

    Raises ``ValueError`` for a sub-window check (its border is not Q_dist, so no escape could be
    concluded) or a result of another object or hand.
    """
    order = rotational_symmetry(obj.rigid, obj.soft)
    err = grid_error(obj, order)
    g = result.grid
    whole = make_grid(hand.centres(result.d), hand.soft_radii, obj.soft_radius, result.q_obj[:2],
                      pose_theta_deg=result.q_obj[2], cell_mm=g.cell_mm,
                      cell_deg=g.cell_deg, period_deg=360.0 / order, extra_bound=err, memory_budget_gb=1e12)
    if whole != g:
        raise ValueError("adaptive refinement needs a whole-window check of this object and hand (its border is "
                         f"Q_dist); got a check on the grid {g.to_dict()}")
    return err + FLOAT_ALLOWANCE_MM


def _soft_classes_at(obj, hand, result: GridCheck, mask: np.ndarray) -> np.ndarray:
    """``result.soft_class`` with every cell of ``mask`` classified (an on-demand check leaves some UNSEEN).

    The cells are classified by :class:`cspace.fill.LazyClasses` on the same grid with the same error
    bound: the same blocks and the same certified test as the whole grid's
    :func:`cspace.clearance.classify`, so each class is the one a whole-grid check would hold.
    """
    from cspace.fill import UNSEEN, LazyClasses

    soft = result.soft_class
    cells = np.argwhere(mask & (soft == UNSEEN))
    if cells.shape[0] == 0:
        return soft
    soft = soft.copy()
    lazy = LazyClasses(obj.soft, hand.centres(result.d), hand.soft_radii, result.grid,
                       polygonization_error=grid_error(obj))
    soft[tuple(cells.T)] = lazy.classes_of(cells)
    return soft


def _part(geom):
    import shapely
    coords = shapely.get_coordinates(geom)
    return polygon_edges(geom), float(np.max(np.hypot(coords[:, 0], coords[:, 1])))


def _fingers(centres, radii):
    return (np.ascontiguousarray(np.asarray(centres, dtype=np.float64).reshape(-1, 2)),
            np.ascontiguousarray(np.asarray(radii, dtype=np.float64).reshape(-1)))


#: The CEGAR searches' per-node arrays, kept between refinements (one set per thread): see ``_Cegar._workspace``.
_WORKSPACE = threading.local()


@dataclass
class _Search:
    """What one CEGAR run leaves: its verdict and the leaves its last search from the source reached."""

    status: str
    rounds: int
    n_tree: int
    deepest: int
    leaves: int
    dq: np.ndarray
    nc: int
    nlab: int
    flab: np.ndarray
    tree: tuple
    limited_by: str = ""  # when unknown: "cell budget", "time limit" or "resolution"


#: Bytes the CEGAR loop holds per cell of its grid: the FREE components' labels (int64) and the cells'
#: tree roots (int64), its search arrays per node (distances, queues, marks), the classes' copy.
CEGAR_BYTES_PER_CELL = 72


class _Cegar:
    """The CEGAR loop of the module docstring for one part against its fingers.

    It runs on the grid ``g``'s cell classes ``cls3`` (a whole window: its border is Q_dist). The split
    cells are kept between runs from different configurations: splitting is sound whatever aimed it.
    """

    def __init__(self, cls3: np.ndarray, g, edges, part_radius, centres, radii, extra, budget: RefineBudget,
                 free=None):
        self.g, self.budget = g, budget
        self.kernel_args = (edges, part_radius, centres, radii, extra)
        nx, ny, nt = g.shape
        need = g.n_cells * CEGAR_BYTES_PER_CELL
        if need > budget.memory_gb * 1e9:
            raise GridTooLargeError(f"refining the mixed cells of a {nx} x {ny} x {nt} grid needs about "
                                    f"{need / 1e9:.1f} GB ({CEGAR_BYTES_PER_CELL} bytes a cell), more than the "
                                    f"memory budget of {budget.memory_gb:g} GB")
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
        kept = getattr(_WORKSPACE, "root", None)
        _WORKSPACE.root = None
        self._root_base = kept if kept is not None and kept.size >= self.nc else np.full(self.nc, -1, dtype=np.int64)
        self.root = self._root_base[:self.nc]
        self.n_tree = 0
        self.out = np.empty(1 << 20, dtype=np.int64)
        self.stack = np.empty(16 * (budget.max_level + 2), dtype=np.int64)
        lvl, ta, tb, te, tcls, tchild, _ = self.tree
        # The grid's border cells and components (nothing is split yet; split ones are filtered out later).
        self._coarse_border = _border_sources(np.int64(1) << budget.max_level, budget.max_level, nx, ny, nt,
                                              g.periodic, self.cls0, self.root, self.nc, self.nlab, self.ftouch, lvl,
                                              ta, tb, te, tcls, tchild, 0)

    def release(self) -> None:
        """Hand the cells' node array back, reset, to the next refinement on this thread (then unusable)."""
        lvl, tcell = self.tree[0], self.tree[6]
        self.root[tcell[:self.n_tree][lvl[:self.n_tree] == 0]] = -1
        _WORKSPACE.root = self._root_base

    def _workspace(self):
        """The searches' arrays, one entry per node, reset to "not reached".

        Allocated for every node up to the budget's leaves (again only when a tree outgrows them) and
        kept between rounds, runs and refinements (one set per thread): ``dq``, ``db`` and ``near`` are
        reset only where the previous searches set them (their ``touched`` lists ``t_q``, ``t_b``), so
        that a round costs what the searches reach, not the grid's size, and a refinement allocates no
        grid-sized arrays afresh. So a :class:`_Search`'s ``dq`` is valid only until the next
        :meth:`run` of any refinement on the same thread.
        """
        nodes = self.nc + self.nlab + self.n_tree
        w = getattr(_WORKSPACE, "arrays", None)
        if w is None or w[0].size < nodes + 16:
            size = self.nc + self.nlab + max(self.n_tree + 16, min(self.budget.max_leaves + 16, 1 << 20))
            queues = (np.empty(size + 8, dtype=np.int64), np.empty(size + 8, dtype=np.int64))
            w = (np.full(size, _INF, dtype=np.int64), np.full(size, _INF, dtype=np.int64),
                 np.zeros(size, dtype=np.int8), queues,
                 np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64),
                 np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64))
            _WORKSPACE.arrays = w
        else:
            dq, db, near, _, t_q, t_b, n_q, n_b = w
            reset = t_q[:n_q[0]]
            dq[reset] = _INF
            near[reset] = 0
            db[t_b[:n_b[0]]] = _INF
            n_q[0] = n_b[0] = 0
        return w

    def split_cells(self) -> SplitCells:
        """The boxes split so far, in split order (a parent before its children)."""
        lvl, ta, tb, te, _, tchild, _ = self.tree
        n = np.flatnonzero(tchild[:self.n_tree] >= 0)
        return SplitCells(np.column_stack([lvl[n], ta[n], tb[n], te[n]]).astype(np.int64), self.g)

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
            ids = _replay_ids(addresses, level, nx, ny, nt, self.nc, self.nlab, self.budget.max_level, self.cls0,
                              self.root, lvl, ta, tb, te, tcls, tchild)
            need = self.n_tree + 9 * ids.size
            if ids.size == 0 or need > max_leaves:
                break
            if need > lvl.size:
                self.tree = _grow(self.tree, max(need, 2 * lvl.size))
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            self.n_tree = _split(ids, self.n_tree, self.nc, self.nlab, nx, ny, nt, self.root, lvl, ta, tb, te, tcls,
                                 tchild, tcell, g.x_lo, g.y_lo, g.cell_mm, math.radians(g.theta_lo_deg),
                                 math.radians(g.cell_deg), *self.kernel_args)
            done += ids.size
        return done

    def run(self, point, start: float) -> _Search:
        """From the configuration ``point`` (x mm, y mm, theta degrees): proven, refuted or unknown.

        Proven: its possibly-free component is closed; refuted: a surely free chain reaches Q_dist.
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
        rounds, slack, status = 0, budget.slack, UNKNOWN
        lvl, ta, tb, te, tcls, tchild, tcell = self.tree
        coarse_border = self._coarse_border
        limit = ""
        while True:
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            dq, db, near, bufs, t_q, t_b, n_q, n_b = self._workspace()
            src = np.array([_leaf_at(*q_f, q_cell, nc, nlab, cls0, flab, root, tchild, ta, tb, te)], dtype=np.int64)
            args = (S, L, nx, ny, nt, g.periodic, cls0, root, flab, self.ftouch, nc, nlab, *self.pairs,
                    lvl, ta, tb, te, tcls, tchild)
            m = _search(src, dq, *args, slack, bufs[0], bufs[1], self.out, self.stack, dq, _INF, False, near, t_q, n_q)
            if m < 0:
                limit = "cell budget"
                break
            if m == _INF:
                status = PROVEN
                break
            if m == 0:
                status = REFUTED
                break
            if rounds >= budget.max_rounds or time.perf_counter() - start > budget.seconds:
                limit = "cell budget" if rounds >= budget.max_rounds else "time limit"
                break
            reached = t_q[:n_q[0]]
            border = np.concatenate([coarse_border[(coarse_border < nc)
                                                   & (root[np.minimum(coarse_border, nc - 1)] < 0)],
                                     _tree_border(S, L, nx, ny, nt, g.periodic, nc, nlab, self.ftouch, lvl, ta, tb, te,
                                                  tcls, tchild, self.n_tree), np.sort(reached[near[reached] != 0])])
            if _search(border, db, *args, m + slack, bufs[0], bufs[1], self.out, self.stack, dq, m + slack, True, near,
                       t_b, n_b) < 0:
                limit = "cell budget"
                break
            ids = _select(dq, db, m + slack, nc, nlab, self.n_tree, L, cls0, root, lvl, tcls, tchild, t_b, n_b[0])
            if ids.size == 0:
                slack += 1
                if slack > budget.slack + 8:
                    limit = "resolution"  # the cheapest chains' mixed cells are at max_level
                    break
                continue
            need = self.n_tree + 9 * ids.size
            if need > budget.max_leaves:
                limit = "cell budget"
                break
            if need > lvl.size:
                self.tree = _grow(self.tree, max(need, 2 * lvl.size))
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            self.n_tree = _split(ids, self.n_tree, nc, nlab, nx, ny, nt, root, lvl, ta, tb, te, tcls, tchild, tcell,
                                 g.x_lo, g.y_lo, g.cell_mm, math.radians(g.theta_lo_deg), math.radians(g.cell_deg),
                                 *self.kernel_args)
            rounds += 1
            slack = budget.slack
        lvl, tchild = self.tree[0], self.tree[5]
        deepest = int(lvl[:self.n_tree].max()) if self.n_tree else 0
        leaves = int(np.count_nonzero(tchild[:self.n_tree] < 0))
        return _Search(status, rounds, self.n_tree, deepest, leaves, dq, nc, nlab, flab, self.tree,
                       limit if status == UNKNOWN else "")


def _how(run: _Search, g, presplit: int = 0) -> str:
    f = 2.0 ** run.deepest
    warm = f", {presplit} boxes split first where a refinement nearby had split" if presplit else ""
    return (f"after {run.rounds} rounds of splitting mixed cells ({run.n_tree} split cells{warm}, down to "
            f"{g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg)")


def refine_cage(obj, hand, result: GridCheck, budget: RefineBudget = RefineBudget(),
                warm: SplitCells | None = None) -> RefinedCage:
    """Settle ``rigid_caging`` (and ``soft_deformation``, ``grasp``) by splitting the mixed cells that decide.

    Parameters
    ----------
    obj : ObjectModel
        The object (mm) that ``result`` was checked for.
    hand : Hand
        The hand (mm).
    result : GridCheck
        A whole-window check (not a sub-window one) at hand parameter ``result.d`` (mm), with its
        rigid part's cell classes on the whole window. Its soft classes may be ``cspace.fill.UNSEEN``
        where an on-demand check did not reach: the cells read (those holding the cage) are then
        classified here, as the whole grid would classify them.
    budget : RefineBudget
    warm : SplitCells, optional
        Boxes to split before the first round (those a refinement at a nearby setting split: its
        ``splits``). Only where to split is reused: each box is split only if it is a MIXED leaf at
        this setting, and its children are classified at this setting, so the verdicts are as sound
        as without it (the module docstring's argument holds for any tree of split MIXED leaves);
        it saves the rounds that would find those boxes again. At most half the budget's leaves go to
        it.

    Returns
    -------
    RefinedCage
        Verdicts ``rigid_caging``, ``soft_deformation``, ``grasp`` (``proven`` / ``refuted`` /
        ``unknown``), never contradicting the exact configuration space (see the module docstring).
    """
    start = time.perf_counter()
    g = result.grid
    v = dict(result.verdict)
    why = {k: result.reasons[k] for k in ("rigid_caging", "soft_deformation", "grasp")}
    if v["q_obj_free"] != PROVEN or v["rigid_caging"] != UNKNOWN or result.rigid_class.size == 0:
        return RefinedCage({k: v[k] for k in why}, why, 0, 0, g.cell_mm, g.cell_deg, 0.0)
    extra = _error_bound(obj, hand, result)
    edges, part_radius = _part(obj.rigid)
    centres, radii = _fingers(hand.centres(result.d), hand.rigid_radii)
    try:
        cegar = _Cegar(result.rigid_class, g, edges, part_radius, centres, radii, extra, budget)
    except GridTooLargeError as e:
        why["rigid_caging"] = f"undecided at this resolution; not refined: {e}"
        return RefinedCage({k: v[k] for k in why}, why, 0, 0, g.cell_mm, g.cell_deg, 0.0, "memory budget")
    addresses = None if warm is None else warm.on(g)
    presplit = cegar.presplit(addresses, budget.max_leaves // 2) if addresses is not None and addresses.size else 0
    run = cegar.run(result.q_obj, start)
    status, how = run.status, _how(run, g, presplit)
    cage_cells: np.ndarray | None = None
    verdict = {"rigid_caging": status, "soft_deformation": v["soft_deformation"], "grasp": v["grasp"]}
    if status == PROVEN:
        why["rigid_caging"] = "q_obj's possibly-free component of refined cells does not reach Q_dist " + how
        tcls, tchild, tcell = run.tree[4], run.tree[5], run.tree[6]
        # The grid cells holding the cage's leaves: all the soft classes read below (the FREE components
        # reached lie in them whole), classified here if the check left them unseen.
        reached = np.zeros(run.nc, dtype=np.bool_)
        _reached_cells(run.dq, run.nc, run.nlab, run.n_tree, run.flab, tcell, tchild, tcls, reached)
        soft0 = np.ascontiguousarray(_soft_classes_at(obj, hand, result, reached.reshape(g.shape)).ravel())
        cls0 = result.rigid_class.ravel()
        # Which FREE components are surely soft-blocked throughout (those not reached are not read).
        bad = np.bincount(run.flab[(cls0 == FREE) & (soft0 != BLOCKED)], minlength=run.nlab + 1)
        if _soft_blocked_reached(run.dq, run.nc, run.nlab, run.n_tree, soft0, bad == 0, tcell, tchild, tcls):
            verdict["soft_deformation"] = PROVEN
            why["soft_deformation"] = "every refined cell of q_obj's possibly-free component is surely soft-blocked"
        else:  # the grid cells holding the cage, for refine_soft
            cage_cells = reached.reshape(g.shape)
    elif status == REFUTED:
        why["rigid_caging"] = "a chain of surely free refined cells joins q_obj to Q_dist: an escape path " + how
        verdict["soft_deformation"] = REFUTED
        why["soft_deformation"] = "q_obj's component reaches Q_dist, where the object sits undeformed"
    else:
        why["rigid_caging"] += f"; still undecided {how}"
    if verdict["rigid_caging"] == PROVEN and verdict["soft_deformation"] == PROVEN:
        verdict["grasp"] = PROVEN
    elif REFUTED in (verdict["rigid_caging"], verdict["soft_deformation"]):
        verdict["grasp"] = REFUTED
    f = 2.0 ** run.deepest
    splits = cegar.split_cells()
    cegar.release()
    return RefinedCage(verdict, why, run.rounds, run.leaves, g.cell_mm / f, g.cell_deg / f,
                       time.perf_counter() - start, run.limited_by, cage_cells, splits)


def _new_tree(cap):
    return (np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64),
            np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int8), np.full(cap, -1, dtype=np.int64),
            np.zeros(cap, dtype=np.int64))


def _grow(tree, cap):
    new = _new_tree(cap)
    for a, b in zip(new, tree, strict=True):
        a[:b.size] = b
    return new


def refine_pockets(obj, hand, result: GridCheck, budget: RefineBudget = RefineBudget(),
                   cage_budget: RefineBudget | None = None, witness: list | None = None) -> tuple[str, str]:
    """Settle ``eq10_soft_ics_empty``.

    Split enclosed components of possibly soft-free cells that are all MIXED, and (with ``cage_budget``)
    try to close the component of surely soft-free cells that the grid joins to Q_dist only through
    mixed cells.

    Parameters
    ----------
    obj, hand
        As checked in ``result`` (mm).
    result : GridCheck
        A whole-window check with Eq. 10 decided ``unknown`` or ``empty at this resolution``, whose soft
        part is classified on the whole window (an on-demand check with Eq. 10 will do: only its
        rigid classes are partial, and they are not read here).
    budget : RefineBudget
        For splitting enclosed components.
    cage_budget : RefineBudget, optional
        For the CEGAR loop of the module docstring run on the soft part (``C'_free``) from a surely
        soft-free cell in a component of surely soft-free cells that does not touch the border
        (at most :data:`MAX_SOFT_CANDIDATES` of them, largest first): when it proves that cell's
        possibly soft-free component closed, the cell is in ``C'_free_ICS``.
    witness : list, optional
        When the verdict is ``refuted``, the witness configuration ``(x mm, y mm, theta deg)`` is
        appended to it.

    Returns
    -------
    (verdict, reason) : tuple of str
        ``refuted`` with a witness configuration (mm, mm, degrees) in a pocket; ``empty at this
        resolution`` when every enclosed component is proven to hold no soft-free configuration (and
        no pocket was found behind mixed cells); else ``unknown``.
    """
    verdict = result.verdict["eq10_soft_ics_empty"]
    why = result.reasons["eq10_soft_ics_empty"]
    if verdict not in (UNKNOWN, EMPTY_AT_RESOLUTION) or result.soft_class.size == 0:
        return verdict, why
    start = time.perf_counter()
    extra = _error_bound(obj, hand, result)
    if result.soft_class.shape != result.grid.shape or result.soft_class.min() < 0:
        raise ValueError("refine_pockets needs the soft part's classes on the whole window")
    edges, part_radius = _part(obj.soft)
    centres, radii = _fingers(hand.centres(result.d), hand.soft_radii)
    out = [] if witness is None else witness
    if verdict == UNKNOWN:
        verdict, why = _split_pockets(result, budget, edges, part_radius, centres, radii, extra, start, out)
    if verdict != REFUTED and cage_budget is not None:
        found = _closed_soft_component(result, cage_budget, edges, part_radius, centres, radii, extra, out)
        if found is not None:
            return REFUTED, found
    return verdict, why


#: Most components of surely soft-free cells from which :func:`refine_pockets` runs the CEGAR loop.
MAX_SOFT_CANDIDATES = 3


def _closed_soft_component(result, budget, edges, part_radius, centres, radii, extra, witness) -> str | None:
    """A witness of C'_free_ICS found by proving a surely soft-free cell's component closed, or None."""
    g = result.grid
    free = label_periodic(result.soft_class == FREE, full=True, periodic=g.periodic)
    inner = [n for n in range(1, free.count + 1) if not free.touches_border[n]]
    if not inner:
        return None
    try:
        cegar = _Cegar(result.soft_class, g, edges, part_radius, centres, radii, extra, budget, free)
    except GridTooLargeError:
        return None  # a pocket behind mixed cells is only looked for: nothing is claimed without it
    start = time.perf_counter()
    for n in sorted(inner, key=lambda n: -free.sizes[n])[:MAX_SOFT_CANDIDATES]:
        cell = tuple(free.cells_where(free.keep([n]), result.soft_class, SURELY_FREE, limit=1)[0][0])
        point = g.cell_centre(*cell)
        run = cegar.run(point, start)
        if run.status == PROVEN:
            cegar.release()
            witness.append(tuple(float(v) for v in point))
            return ("C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free cell whose component of "
                    "possibly soft-free refined cells cannot reach Q_dist %s" % (*point, _how(run, g)))
    cegar.release()
    return None


def _split_pockets(result, budget, edges, part_radius, centres, radii, extra, start, witness):
    """Split every enclosed component of possibly soft-free cells (all MIXED): a witness, or all blocked."""
    g = result.grid
    verdict, why = result.verdict["eq10_soft_ics_empty"], result.reasons["eq10_soft_ics_empty"]
    over = result.soft_over or label_periodic(result.soft_class != BLOCKED, full=True, periodic=g.periodic)
    enclosed = [n for n in range(1, over.count + 1) if not over.touches_border[n]]
    f = 2.0 ** budget.max_level
    open_pockets = 0
    per_pocket = max(1, budget.max_leaves // max(1, len(enclosed)))
    # Every enclosed component's cells from one pass over its runs (no label array), grouped by component.
    is_enclosed = over.keep(enclosed)
    total = int(over.count_where(is_enclosed, result.soft_class, POSSIBLY_FREE).sum()) if enclosed else 0
    rows, _ = over.cells_where(is_enclosed, result.soft_class, POSSIBLY_FREE, limit=total)
    labels = over.label_at(rows)
    order = np.argsort(labels, kind="stable")
    rows, labels = rows[order], labels[order]
    first = np.searchsorted(labels, np.arange(over.count + 2))
    for n in sorted(enclosed, key=lambda n: over.sizes[n]):
        cells = np.ascontiguousarray(rows[first[n]:first[n + 1]], dtype=np.int64)
        if np.any(result.soft_class[tuple(cells.T)] == FREE):   # decided by the grid already
            return verdict, why
        # The pocket's cells split for the soft part alone (no rigid part: every child is rigid-free).
        status, x, y, th = _soft_cells(cells, np.ones(cells.shape[0], dtype=np.bool_), budget.max_level, per_pocket,
                                       g.x_lo, g.y_lo, g.cell_mm, math.radians(g.theta_lo_deg),
                                       math.radians(g.cell_deg), _NO_EDGES, 0.0, centres, radii, edges, part_radius,
                                       centres, radii, extra)
        if status == 1:
            witness.append((float(x), float(y), math.degrees(th)))
            return REFUTED, ("C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free refined cell (or its "
                             "exactly soft-free centre) in a component of possibly soft-free cells that cannot reach "
                             "Q_dist" % (x, y, math.degrees(th)))
        if status < 0:
            open_pockets += 1
        if time.perf_counter() - start > budget.seconds:
            open_pockets += 1
            break
    if open_pockets == 0:
        return EMPTY_AT_RESOLUTION, (f"every enclosed component of possibly soft-free cells ({len(enclosed)}) is "
                                     f"surely soft-blocked after splitting down to {g.cell_mm / f:g} mm x "
                                     f"{g.cell_deg / f:g} deg; the others reach Q_dist")
    return UNKNOWN, (f"{open_pockets} of {len(enclosed)} enclosed component(s) of possibly soft-free cells stay "
                     f"undecided down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg")


# ---------------------------------------------------------------------------------------------------
# Soft deformation inside a proven cage
# ---------------------------------------------------------------------------------------------------


def refine_soft(obj, hand, result: GridCheck, budget: RefineBudget = RefineBudget(),
                cage: np.ndarray | None = None) -> tuple[str, str, str]:
    """Settle ``soft_deformation`` inside a closed cage by splitting its cells that may be soft-free.

    Every free configuration of q_obj's component P lies in a cell of q_obj's possibly-free component
    (``result.q_component_over`` when the grid closed the cage, or ``cage``: the grid cells holding
    the leaves of a cage that :func:`refine_cage` proved closed); splitting those cells until each child is
    rigid-BLOCKED or
    soft-BLOCKED proves that P and C'_free do not meet. A soft-free child (or child centre, exact
    clearance beyond the polygonization error) inside a surely free cell joined to q_obj
    (``result.q_component_under``) refutes it.

    Returns
    -------
    (verdict, reason, limited_by) : tuple of str
        ``limited_by`` is ``"resolution"`` (children still mixed at ``budget.max_level``), ``"cell budget"``
        (``budget.max_leaves`` spent) or ``""``.
    """
    v, why = result.verdict["soft_deformation"], result.reasons["soft_deformation"]
    if (v != UNKNOWN or (result.verdict["rigid_caging"] != PROVEN and cage is None) or result.rigid_class.size == 0
            or result.q_component_under is None):
        return v, why, ""
    g = result.grid
    extra = _error_bound(obj, hand, result)
    r_edges, r_radius = _part(obj.rigid)
    s_edges, s_radius = _part(obj.soft)
    r_centres, r_radii = _fingers(hand.centres(result.d), hand.rigid_radii)
    s_centres, s_radii = _fingers(hand.centres(result.d), hand.soft_radii)
    held = result.q_component_over if cage is None else cage
    mask = held & (_soft_classes_at(obj, hand, result, held) != BLOCKED)
    cells = np.argwhere(mask).astype(np.int64)
    linked = np.ascontiguousarray(result.q_component_under[tuple(cells.T)])
    # Cells joined to q_obj first: a witness is more likely there.
    order = np.argsort(~linked, kind="stable")
    cells, linked = np.ascontiguousarray(cells[order]), linked[order]
    status, x, y, th = _soft_cells(cells, linked, budget.max_level, budget.max_leaves, g.x_lo, g.y_lo, g.cell_mm,
                                   math.radians(g.theta_lo_deg), math.radians(g.cell_deg), r_edges, r_radius,
                                   r_centres, r_radii, s_edges, s_radius, s_centres, s_radii, extra)
    f = 2.0 ** budget.max_level
    if status == 1:
        return REFUTED, ("the object can sit undeformed at (%.3f mm, %.3f mm, %.3f deg) (a surely soft-free refined "
                         "cell, or its exactly soft-free centre), inside a surely free cell joined to q_obj"
                         % (x, y, math.degrees(th))), ""
    if status == 0:
        return PROVEN, (f"every refined cell of q_obj's closed possibly-free component ({cells.shape[0]} cells split, "
                        f"down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg) is surely rigid- or soft-blocked"), ""
    limit = "cell budget" if status == -2 else "resolution"
    return UNKNOWN, (why + f"; still undecided after splitting {cells.shape[0]} cells (limited by {limit}: "
                     f"down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg)"), limit
