"""Adaptive refinement of mixed cells where a uniform grid cannot decide: the polygon kind's verdicts.

A check on a uniform grid (:func:`verify.kinds.polygon.check.check_setting`) leaves a verdict
``unknown`` when mixed cells (neither surely free nor surely blocked) decide it: a narrow passage of
q_obj's cage, or a small pocket of ``C'_free``. The splitting and the searches are
:mod:`cspace.refine`'s, which states geometric facts only (its module docstring argues them); this
module runs them on a check's grid, whose window border is Q_dist, and draws the verdicts.

Rigid caging
------------
A CEGAR search (:class:`cspace.refine.CegarSearch`) from q_obj over the rigid part's cells ends
``CLOSED`` (q_obj's component of possibly-free refined cells does not reach the border): **caging is
proven**; ``ESCAPE`` (a chain of surely free refined cells joins q_obj to the border, an escape path
to Q_dist): **refuted**; or ``UNDECIDED``, stopped by the cell budget, the time limit or the
resolution (``unknown``, with that :class:`~verify.verdicts.Limit`). A grid too large for the memory
budget is not refined (``unknown``, limited by the memory budget). Splitting only ever shrinks the
over-approximation and grows the under-approximation, so a verdict proven at any round is the
verdict of the exact configuration space.

Soft deformation follows: once the cage is proven, it is proven when every leaf the search reached
lies in a grid cell that is surely soft-blocked (``C'_free``, Eq. 2); an escape refutes it (Q_dist is
soft-free). Otherwise :func:`refine_soft` splits the cage's cells that may be soft-free
(:func:`cspace.refine.split_soft_cells`).

Eq. 10 pockets
--------------
A component of possibly soft-free cells that does not reach the border (an *enclosed* component,
full connectivity) made of MIXED cells only leaves Eq. 10 ``unknown``. Splitting its cells
recursively either finds a FREE leaf, a **witness** that ``C'_free_ICS`` is not empty (the leaf's own
component is part of the enclosed one, which nothing outside it touches: splitting cannot join
components), or proves every leaf BLOCKED: the pocket holds no soft-free configuration. When every
enclosed component is so removed, every remaining component reaches the border, which is what
``"empty at this resolution"`` says on the uniform grid.

``"empty at this resolution"`` is no proof: a pocket may be joined to Q_dist through mixed cells
only. The CEGAR search, run on the soft part against the soft fingers from a surely soft-free cell
(in a component of surely soft-free cells that does not touch the border), refutes it when it finds
that cell's possibly soft-free component ``CLOSED``: the cell is then in ``C'_free_ICS``.

Units: mm and degrees at every interface.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from cspace.clearance import BLOCKED, FREE, classifier_inputs
from cspace.grid import GridTooLargeError, make_grid
from cspace.refine import (
    CEGAR_BYTES_PER_CELL,
    CegarOutcome,
    CegarSearch,
    CegarWorkspace,
    Closure,
    RefineBudget,
    SoftSplitStatus,
    SplitCells,
    split_soft_cells,
)
from cspace.symmetry import rotational_symmetry
from cspace.tolerances import DEFAULT_MAX_LEVEL
from cspace.topology import POSSIBLY_FREE, SURELY_FREE, label_periodic
from verify.kinds.polygon.check import GridCheck, grid_error
from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, Limit

__all__ = [
    "RefineBudget",
    "RefinedCage",
    "SplitCells",
    "refine_cage",
    "refine_pockets",
    "refine_soft",
    "DEFAULT_MAX_LEVEL",
    "CEGAR_BYTES_PER_CELL",
]

#: The budget of a refinement that is given none (frozen: one instance serves every call).
_DEFAULT_BUDGET = RefineBudget()

#: The rigid-caging verdict of each outcome of a CEGAR search from q_obj (the window's border is Q_dist).
_VERDICT = {Closure.CLOSED: PROVEN, Closure.ESCAPE: REFUTED, Closure.UNDECIDED: UNKNOWN}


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


# ---------------------------------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------------------------------


def _part_inputs(obj, hand, d: float, err: float, *, soft: bool, grid=None):
    """:func:`cspace.clearance.classifier_inputs` of the rigid (or soft) part against the hand at ``d`` (mm)."""
    if soft:
        return classifier_inputs(
            obj.soft, hand.centres(d), hand.soft_radii, err, polygons=hand.soft_polygons(d), grid=grid
        )
    return classifier_inputs(
        obj.rigid, hand.centres(d), hand.rigid_radii, err, polygons=hand.rigid_polygons(d), grid=grid
    )


def _cell_error(obj, hand, result: GridCheck) -> float:
    """The error (mm) the cells allow for, as :func:`verify.kinds.polygon.check.check_setting` uses it.

    Checks first that ``result`` is a whole-window check of ``obj`` in ``hand``: its border must be Q_dist.

    Raises ``ValueError`` for a sub-window check (its border is not Q_dist, so no escape could be
    concluded) or a result of another object or hand.
    """
    order = rotational_symmetry(obj.rigid, obj.soft)
    err = grid_error(obj, order)
    g = result.grid
    whole = make_grid(
        hand.centres(result.d),
        hand.soft_radii,
        obj.soft_radius,
        result.q_obj[:2],
        pose_theta_deg=result.q_obj[2],
        cell_mm=g.cell_mm,
        cell_deg=g.cell_deg,
        period_deg=360.0 / order,
        extra_bound=err,
        memory_budget_gb=1e12,
        finger_boxes=hand.boxes(result.d, soft=True),
    )
    if whole != g:
        raise ValueError(
            "adaptive refinement needs a whole-window check of this object and hand (its border is "
            f"Q_dist); got a check on the grid {g.to_dict()}"
        )
    return err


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
    lazy = LazyClasses(
        obj.soft,
        hand.centres(result.d),
        hand.soft_radii,
        result.grid,
        polygonization_error=grid_error(obj),
        polygons=hand.soft_polygons(result.d),
    )
    soft[tuple(cells.T)] = lazy.classes_of(cells)
    return soft


def _how(run: CegarOutcome, presplit: int = 0) -> str:
    warm = f", {presplit} boxes split first where a refinement nearby had split" if presplit else ""
    return (
        f"after {run.rounds} rounds of splitting mixed cells ({run.split_cells} split cells{warm}, down to "
        f"{run.finest_cell_mm:g} mm x {run.finest_cell_deg:g} deg)"
    )


def refine_cage(
    obj,
    hand,
    result: GridCheck,
    budget: RefineBudget = _DEFAULT_BUDGET,
    warm: SplitCells | None = None,
    workspace: CegarWorkspace | None = None,
) -> RefinedCage:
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
    part = _part_inputs(obj, hand, result.d, _cell_error(obj, hand, result), soft=False, grid=g)
    try:
        search = CegarSearch(result.rigid_class, g, part, budget, workspace=workspace)
    except GridTooLargeError as e:
        why["rigid_caging"] = f"undecided at this resolution; not refined: {e}"
        return RefinedCage({k: v[k] for k in why}, why, 0, 0, g.cell_mm, g.cell_deg, 0.0, Limit.MEMORY_BUDGET)
    addresses = None if warm is None else warm.on(g)
    presplit = search.presplit(addresses, budget.max_leaves // 2) if addresses is not None and addresses.size else 0
    run = search.run(result.q_obj, start)
    status, how = _VERDICT[run.closure], _how(run, presplit)
    cage_cells: np.ndarray | None = None
    verdict = {"rigid_caging": status, "soft_deformation": v["soft_deformation"], "grasp": v["grasp"]}
    if status == PROVEN:
        why["rigid_caging"] = "q_obj's possibly-free component of refined cells does not reach Q_dist " + how
        # The grid cells holding the cage's leaves: all the soft classes read below (the FREE components
        # reached lie in them whole), classified here if the check left them unseen.
        reached = search.reached_cells()
        if search.reached_only_in_blocked(_soft_classes_at(obj, hand, result, reached)):
            verdict["soft_deformation"] = PROVEN
            why["soft_deformation"] = "every refined cell of q_obj's possibly-free component is surely soft-blocked"
        else:  # the grid cells holding the cage, for refine_soft
            cage_cells = reached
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
    splits = search.split_cells()
    search.release()
    limited_by = Limit(run.stopped_by) if run.stopped_by is not None else ""
    return RefinedCage(
        verdict,
        why,
        run.rounds,
        run.leaves,
        run.finest_cell_mm,
        run.finest_cell_deg,
        time.perf_counter() - start,
        limited_by,
        cage_cells,
        splits,
    )


def refine_pockets(
    obj,
    hand,
    result: GridCheck,
    budget: RefineBudget = _DEFAULT_BUDGET,
    cage_budget: RefineBudget | None = None,
    witness: list | None = None,
    workspace: CegarWorkspace | None = None,
) -> tuple[str, str]:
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
    err = _cell_error(obj, hand, result)
    if result.soft_class.shape != result.grid.shape or result.soft_class.min() < 0:
        raise ValueError("refine_pockets needs the soft part's classes on the whole window")
    part = _part_inputs(obj, hand, result.d, err, soft=True, grid=result.grid)
    out = [] if witness is None else witness
    if verdict == UNKNOWN:
        verdict, why = _split_pockets(result, budget, part, start, out)
    if verdict != REFUTED and cage_budget is not None:
        found = _closed_soft_component(result, cage_budget, part, out, workspace)
        if found is not None:
            return REFUTED, found
    return verdict, why


#: Most components of surely soft-free cells from which :func:`refine_pockets` runs the CEGAR loop.
MAX_SOFT_CANDIDATES = 3


def _closed_soft_component(result, budget, part, witness, workspace=None) -> str | None:
    """A witness of C'_free_ICS found by proving a surely soft-free cell's component closed, or None."""
    g = result.grid
    free = label_periodic(result.soft_class == FREE, full=True, periodic=g.periodic)
    inner = [n for n in range(1, free.count + 1) if not free.touches_border[n]]
    if not inner:
        return None
    try:
        search = CegarSearch(result.soft_class, g, part, budget, free, workspace=workspace)
    except GridTooLargeError:
        return None  # a pocket behind mixed cells is only looked for: nothing is claimed without it
    start = time.perf_counter()
    for n in sorted(inner, key=lambda n: -free.sizes[n])[:MAX_SOFT_CANDIDATES]:
        cell = tuple(free.cells_where(free.keep([n]), result.soft_class, SURELY_FREE, limit=1)[0][0])
        point = g.cell_centre(*cell)
        run = search.run(point, start)
        if run.closure == Closure.CLOSED:
            search.release()
            witness.append(tuple(float(v) for v in point))
            return (
                "C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free cell whose component of "
                "possibly soft-free refined cells cannot reach Q_dist %s" % (*point, _how(run))
            )
    search.release()
    return None


def _split_pockets(result, budget, part, start, witness):
    """Split every enclosed component of possibly soft-free cells (all MIXED): a witness, or all blocked."""
    g = result.grid
    verdict, why = result.verdict["eq10_soft_ics_empty"], result.reasons["eq10_soft_ics_empty"]
    over = result.soft_over or label_periodic(result.soft_class != BLOCKED, full=True, periodic=g.periodic)
    enclosed = [n for n in range(1, over.count + 1) if not over.touches_border[n]]
    f = 2.0**budget.max_level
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
        cells = np.ascontiguousarray(rows[first[n] : first[n + 1]], dtype=np.int64)
        if np.any(result.soft_class[tuple(cells.T)] == FREE):  # decided by the grid already
            return verdict, why
        # The pocket's cells split for the soft part alone (no rigid part: every child is rigid-free).
        split = split_soft_cells(
            cells, np.ones(cells.shape[0], dtype=np.bool_), g, part, max_level=budget.max_level, max_leaves=per_pocket
        )
        if split.config is not None:
            witness.append(split.config)
            return REFUTED, (
                "C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free refined cell (or its "
                "exactly soft-free centre) in a component of possibly soft-free cells that cannot reach "
                "Q_dist" % split.config
            )
        if split.status != SoftSplitStatus.BLOCKED:
            open_pockets += 1
        if time.perf_counter() - start > budget.seconds:
            open_pockets += 1
            break
    if open_pockets == 0:
        return EMPTY_AT_RESOLUTION, (
            f"every enclosed component of possibly soft-free cells ({len(enclosed)}) is "
            f"surely soft-blocked after splitting down to {g.cell_mm / f:g} mm x "
            f"{g.cell_deg / f:g} deg; the others reach Q_dist"
        )
    return UNKNOWN, (
        f"{open_pockets} of {len(enclosed)} enclosed component(s) of possibly soft-free cells stay "
        f"undecided down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg"
    )


# ---------------------------------------------------------------------------------------------------
# Soft deformation inside a proven cage
# ---------------------------------------------------------------------------------------------------


def refine_soft(
    obj, hand, result: GridCheck, budget: RefineBudget = _DEFAULT_BUDGET, cage: np.ndarray | None = None
) -> tuple[str, str, str]:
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
    if (
        v != UNKNOWN
        or (result.verdict["rigid_caging"] != PROVEN and cage is None)
        or result.rigid_class.size == 0
        or result.q_component_under is None
    ):
        return v, why, ""
    g = result.grid
    err = _cell_error(obj, hand, result)
    rigid = _part_inputs(obj, hand, result.d, err, soft=False, grid=g)
    soft = _part_inputs(obj, hand, result.d, err, soft=True, grid=g)
    held = result.q_component_over if cage is None else cage
    mask = held & (_soft_classes_at(obj, hand, result, held) != BLOCKED)
    cells = np.argwhere(mask).astype(np.int64)
    linked = np.ascontiguousarray(result.q_component_under[tuple(cells.T)])
    # Cells joined to q_obj first: a witness is more likely there.
    order = np.argsort(~linked, kind="stable")
    cells, linked = np.ascontiguousarray(cells[order]), linked[order]
    split = split_soft_cells(cells, linked, g, soft, rigid, max_level=budget.max_level, max_leaves=budget.max_leaves)
    f = 2.0**budget.max_level
    if split.config is not None:
        return (
            REFUTED,
            (
                "the object can sit undeformed at (%.3f mm, %.3f mm, %.3f deg) (a surely soft-free refined "
                "cell, or its exactly soft-free centre), inside a surely free cell joined to q_obj" % split.config
            ),
            "",
        )
    if split.status == SoftSplitStatus.BLOCKED:
        return (
            PROVEN,
            (
                f"every refined cell of q_obj's closed possibly-free component ({cells.shape[0]} cells split, "
                f"down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg) is surely rigid- or soft-blocked"
            ),
            "",
        )
    limit = Limit.CELL_BUDGET if split.status == SoftSplitStatus.CELL_BUDGET else Limit.RESOLUTION
    return (
        UNKNOWN,
        (
            why + f"; still undecided after splitting {cells.shape[0]} cells (limited by {limit}: "
            f"down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg)"
        ),
        limit,
    )
