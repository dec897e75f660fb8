"""Rigid polygons with a soft part in a hand of disc fingers: the (x, y, theta) verifier (Eqs. 1-10).

The object's rigid and soft parts are polygons (any shape: the paper's cross,
an H, a U, a T, a triangle, a disc, WKT of the user's own); the hand is a set of
disc fingers whose centres move with the swept parameter ``d`` (mm). A check
(:func:`verify.kinds.polygon.check.check_setting`) classifies the cells of a
discretized (x, y, theta) configuration space as surely free, surely blocked
or mixed and labels their components (theta periodic); undecided verdicts are
settled by adaptive refinement of the mixed cells that decide them
(:mod:`verify.kinds.polygon.refine`), or, with ``adaptive=False``, by finer
uniform grids. Lengths are mm, angles degrees.

Verdicts: ``q_obj_free`` (Eq. 9, exact at q_obj), ``rigid_caging`` (Eqs. 7-9),
``soft_deformation`` (what the grasp needs of Eq. 10), ``grasp`` (both) and
``eq10_soft_ics_empty`` (Eq. 10 as printed; "empty at this resolution" is no
proof). The closed form that applies: the paper's cross (Eqs. 11-22) on the
two-finger hand at the caging pose.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from typing import TYPE_CHECKING

from cspace.tolerances import CLEARANCE_SLACK_MM, DEFAULT_ANGLE_RESOLUTION_DEG, DEFAULT_RESOLUTION_MM
from verify.interface import AVAILABLE, Capabilities, Verifier
from verify.verdicts import (
    EMPTY_AT_RESOLUTION,
    PROVEN,
    REFUTED,
    UNKNOWN,
    Budget,
    CheckResult,
    Label,
    Limit,
    Settled,
    Verdict,
    Witness,
    conjunction,
)

if TYPE_CHECKING:
    from verify.kinds.polygon.check import GridCheck

# The grid check, its refinement and their numba kernels are imported where a check runs, so that the
# closed-form questions (``caging-verify conditions``) load neither numba nor scipy.

__all__ = ["PolygonVerifier", "REFINEMENT_MAX_CELLS"]

#: Largest grid (cells) of a uniform refinement check (``adaptive=False``); larger ones are skipped.
REFINEMENT_MAX_CELLS = 40_000_000
#: Keys that the cage refinement settles (the proven side is a cage).
_CAGE_KEYS = ("rigid_caging", "soft_deformation", "grasp")
_EQ10 = "eq10_soft_ics_empty"
_AXES = ("x_mm", "y_mm", "theta_deg")


def _grid_pocket(native, obj, hand):
    """A candidate pocket (mm, mm, degrees) for nearby settings: a cell centre of an enclosed component, or None.

    Of (up to 4096 evenly chosen) possibly soft-free cells in components of ``native`` that do not reach
    the border, the centre farthest from the soft fingers: the deepest in its pocket, so the likeliest
    to stay in one at a nearby setting. Only a candidate: that setting checks it afresh.
    """
    import numpy as np

    from cspace.clearance import clearance
    from cspace.topology import POSSIBLY_FREE

    over = native.soft_over
    enclosed = ~over.touches_border
    enclosed[0] = False
    if not over.n_enclosed:
        return None
    # The enclosed components' cells from their runs (no label array); at most 2^20 of them are listed.
    cells, _ = over.cells_where(enclosed, native.soft_class, POSSIBLY_FREE, limit=1 << 20)
    if cells.shape[0] == 0:
        return None
    cells = cells[::max(1, cells.shape[0] // 4096)]
    pts = np.array([native.grid.cell_centre(*c) for c in cells])
    c = clearance(obj.soft, hand.centres(native.d), hand.soft_radii, pts)
    return tuple(float(v) for v in pts[int(np.argmax(c))])


class PolygonVerifier(Verifier):
    """Certified verdicts of a rigid polygon with a soft part among disc fingers (mm, degrees).

    Parameters
    ----------
    scenario : Scenario
    resolution, angle_resolution : float, optional
        Cell sizes, mm and degrees (default the scenario's ``[grid]``, else 0.5 and 0.5).
    budget : Budget, optional
        ``memory_gb`` bounds each grid; ``cells`` and ``levels`` bound each
        adaptive refinement of a cage (Eq. 10 pockets get ten times the cells
        and four more levels, since they are small).
    adaptive : bool
        Settle undecided verdicts by splitting only the mixed cells that decide
        (default); False re-checks on uniform grids up to ``2^levels`` times finer
        (levels capped at 2 + ``budget.levels - 6``), within :data:`REFINEMENT_MAX_CELLS`.
    """

    kind = "polygon"
    method = "certified cell classes on an (x, y, theta) grid"
    labels = {"q_obj_free": Label("q_obj free (Eq. 9)", "free"),
              "rigid_caging": Label("rigid-part caging (Eqs. 7-9)", "cage"),
              "soft_deformation": Label("soft-part deformation", "soft"), "grasp": Label("caging-based grasp", "grasp"),
              "eq10_soft_ics_empty": Label("Eq. 10: C'_free_ICS empty", "eq10")}
    capabilities = Capabilities(plot=AVAILABLE, escape_energy=AVAILABLE, robust_grasp=AVAILABLE,
                                pose_tolerance=AVAILABLE, ompl_escape=AVAILABLE)
    study_brackets = ("q_obj_free_lower", *Verifier.study_brackets)
    takes_adaptive = True
    default_resolution = DEFAULT_RESOLUTION_MM
    default_angle_resolution = DEFAULT_ANGLE_RESOLUTION_DEG
    whole_grid_keys = (_EQ10,)

    def __init__(self, scenario, *, resolution: float | None = None, angle_resolution: float | None = None,
                 budget: Budget | None = None, adaptive: bool = True):
        super().__init__(scenario, resolution=resolution, angle_resolution=angle_resolution, budget=budget)
        self.adaptive = adaptive
        # (d, eq10, result) of the latest whole-window check, with its cell classes
        self._native: tuple[float, bool, GridCheck] | None = None
        self._cage_window = None  # the latest proven cage's bounding box (a hint for uniform refinement)
        self._refined: dict = {}  # (d, "cage" | "eq10", budget) -> refinement outcome: the cage keys share one
        # d -> the latest on-demand checks with Eq. 10 (their soft part is the whole grid's), for refine_pockets
        self._soft_whole: dict = {}
        # d -> (rigid_caging, the boxes split) of each adaptive cage refinement: warm starts nearby
        self._cage_splits: dict = {}
        # d -> a configuration (mm, mm, degrees) of C'_free_ICS found there: candidates nearby
        self._pockets: dict = {}
        self._on_demand: tuple | None = None  # (d, result) of the latest on-demand check without Eq. 10

    @functools.cached_property
    def obj(self):
        """The object's rigid and soft parts (:class:`cspace.shapes.ObjectModel`, mm), built on first use."""
        return self.scenario.object_model()

    @functools.cached_property
    def hand(self):
        """The disc fingers (:class:`cspace.hands.Hand`, mm), built on first use."""
        return self.scenario.hand()

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful ``d``, mm: that of a swept finger radius, else the hand's (see the base class)."""
        if self.scenario.hand_spec.get("swept") is not None:
            return self.hand.parameter_minimum
        return super().parameter_minimum

    # ----------------------------------------------------------------- checks
    def exact(self, key: str) -> bool:
        """``q_obj_free`` is decided exactly at q_obj (Eq. 9), with no grid."""
        return key == "q_obj_free"

    def decided_with(self, keys) -> frozenset | None:
        """A check for any cage verdict decides all three (one fill from q_obj); one with Eq. 10, all."""
        if keys is None or _EQ10 in keys:
            return None if keys is None else frozenset(self.labels)
        if set(keys) == {"q_obj_free"}:
            return frozenset(keys)
        return frozenset(keys) | frozenset(_CAGE_KEYS)

    def _check(self, d: float, budget: Budget, *, keys=None) -> CheckResult:
        """Certified verdicts at ``d`` (mm); ``keys``: the verdicts wanted (others may stay ``unknown``)."""
        from verify.kinds.polygon.check import check_setting
        if keys is not None and set(keys) == {"q_obj_free"}:
            return self._q_obj_only(d)
        eq10 = keys is None or _EQ10 in keys
        # The verdicts come from fills from q_obj that classify the rigid part only where they reach (the
        # same verdicts as the whole grid; polygon_check._check_on_demand); Eq. 10 as printed, when asked
        # for, classifies and labels the soft part everywhere. Uniform refinement (``adaptive=False``),
        # whose sub-window checks use the whole grid's escape map, takes the whole grid. A sweep (which
        # names the verdicts it needs) first tries the pockets of Eq. 10 found nearby (re-verified here).
        on_demand = self.adaptive
        if on_demand and eq10 and keys is not None:
            nearby = self._pocket_nearby(d, budget)
            if nearby is not None:
                return self._result(nearby)
        native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                               angle_resolution=self.angle_resolution, memory_budget_gb=budget.memory_gb, eq10=eq10,
                               on_demand=on_demand)
        if not on_demand:  # a whole grid, kept for refinement at the same setting
            self._native = (round(float(d), 9), eq10, native)
        elif eq10:  # the soft part classified and labelled on the whole grid: what Eq. 10's refinement needs
            self._keep_soft_whole(d, native)
        else:  # its cage verdicts, fills and soft classes: what a cage refinement at d starts from
            self._on_demand = (round(float(d), 9), native)
        if eq10 and native.verdict[_EQ10] == REFUTED and native.soft_over is not None:
            self._keep_pocket(d, _grid_pocket(native, self.obj, self.hand.at(d)))
        if native.verdict["rigid_caging"] == PROVEN and native.q_over.count():
            self._cage_window = native.q_component_window()
        return self._result(native)

    def _q_obj_only(self, d: float) -> CheckResult:
        from cspace.clearance import clearance
        from verify.kinds.polygon.check import _decide_free
        start = time.perf_counter()
        q = self.scenario.pose
        c = float(clearance(self.obj.rigid, self.hand.at(d).centres(d), self.hand.at(d).rigid_radii, [q])[0])
        v = Verdict(_decide_free(c, self.obj.polygonization_error))
        verdict = {k: UNKNOWN for k in self.labels}
        reasons = {k: "not computed" for k in self.labels}
        verdict["q_obj_free"] = v
        reasons["q_obj_free"] = f"rigid clearance at q_obj is {c:.6f} mm"
        return CheckResult(self.scenario.name, self.kind, self.scenario.parameter, float(d), verdict, reasons,
                           time.perf_counter() - start, {"cell_mm": None, "cell_deg": None},
                           {"q_obj_free": Witness(f"q_obj_free {v}", _AXES, (tuple(q),), c)})

    def _result(self, native) -> CheckResult:
        doc = native.to_dict()
        details = {k: doc[k] for k in ("grid", "volumes", "components", "q_obj", "q_obj_clearance_mm")}
        witnesses = {"q_obj_free": Witness(f"q_obj_free {native.verdict['q_obj_free']}", _AXES, (native.q_obj,),
                                           native.q_clearance["rigid"])}
        if native.escape_start is not None:
            centre = native.grid.cell_centre(*native.escape_start)
            witnesses["rigid_caging"] = Witness(
                "rigid_caging refuted: a surely free cell joined to q_obj and to Q_dist by surely free cells",
                _AXES, (native.q_obj, tuple(float(v) for v in centre)), None,
                {"escape_start_cell": [int(v) for v in native.escape_start]})
        verdict = {k: Verdict(native.verdict[k]) for k in self.labels}
        return CheckResult(self.scenario.name, self.kind, self.scenario.parameter, native.d, verdict,
                           {k: native.reasons[k] for k in self.labels}, native.seconds,
                           {"cell_mm": native.grid.cell_mm, "cell_deg": native.grid.cell_deg}, witnesses,
                           self.closed_form_at(native.d), details, native,
                           legacy_keys=("grid", "volumes", "components", "q_obj", "q_obj_clearance_mm"))

    def _base(self, d: float, eq10: bool):
        """The whole-window check at ``d`` (mm) with its cell classes (kept from the latest check, or redone)."""
        from verify.kinds.polygon.check import check_setting

        kept = self._native
        if kept is not None and kept[0] == round(float(d), 9) and (kept[1] or not eq10):
            return kept[2]
        native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                               angle_resolution=self.angle_resolution, memory_budget_gb=self.budget.memory_gb,
                               eq10=eq10)
        self._native = (round(float(d), 9), eq10, native)
        return native

    #: Farthest setting (mm) whose pocket of C'_free_ICS is tried at another.
    POCKET_NEARBY_MM = 2.0
    #: Most pockets found nearby tried at one setting.
    POCKET_TRIES = 2

    def _keep_pocket(self, d: float, point) -> None:
        if point is not None:
            self._pockets[round(float(d), 9)] = tuple(float(v) for v in point)

    def _pocket_nearby(self, d: float, budget: Budget):
        """Eq. 10 refuted at ``d`` (mm) by a configuration of C'_free_ICS found at a nearby setting, or None.

        The check that a sweep asks for its verdicts with Eq. 10 (an on-demand check), when a pocket
        found within :data:`POCKET_NEARBY_MM` is still one: for such a configuration ``p`` (mm, mm,
        degrees) the exact soft clearance at ``d`` exceeds the polygonization error (so ``p`` lies in
        C'_free at ``d``), and the fill of possibly soft-free cells from ``p``'s cell (full connectivity,
        theta periodic: :meth:`cspace.fill.LazyClasses.fill`) closes without meeting the window's border.
        Every configuration of ``p``'s component of C'_free lies in a cell that is not surely blocked,
        and a path between configurations passes through touching cells, so that component lies in
        the cells the fill reached; none touches the border, so it does not reach Q_dist: ``p`` is in
        C'_free_ICS (the argument of the whole grid's point witness,
        :func:`verify.kinds.polygon.check._decide_eq10`). Only the candidate is reused, never a class:
        the clearance and the classes are computed at ``d``. The cage verdicts come from the on-demand
        check without Eq. 10. None (the caller labels the whole grid) when no candidate holds.
        """
        import numpy as np

        from cspace.clearance import BLOCKED, clearance
        from cspace.fill import LazyClasses
        from verify.kinds.polygon.check import _decide_free, check_setting, grid_error

        if not self.reuse_nearby:
            return None
        dk = round(float(d), 9)
        near = sorted((abs(e - dk), p) for e, p in self._pockets.items() if 0 < abs(e - dk) <= self.POCKET_NEARBY_MM)
        if not near:
            return None
        hand, obj = self.hand.at(d), self.obj
        centres = hand.centres(d)
        err = grid_error(obj)
        native = soft = None
        for _, p in near[:self.POCKET_TRIES]:
            # The candidate and points around it (a pocket moves and shrinks with d): the most soft-free one.
            h = np.array([self.resolution, self.resolution, self.angle_resolution])
            steps = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * 3, indexing="ij")).reshape(3, -1).T
            pts = np.concatenate([np.asarray(p)[None, :] + steps * (h / f) for f in (4.0, 32.0, 256.0)])
            c = clearance(obj.soft, centres, hand.soft_radii, pts)
            best = int(np.argmax(c))
            if _decide_free(float(c[best]), err) != PROVEN:
                continue
            p = tuple(float(v) for v in pts[best])
            if native is None:
                native = check_setting(obj, hand, d, self.scenario.pose, resolution=self.resolution,
                                       angle_resolution=self.angle_resolution, memory_budget_gb=budget.memory_gb,
                                       eq10=False, on_demand=True)
                if native.soft_class.shape != native.grid.shape or not native.grid.periodic:
                    # q_obj is not free (nothing was classified), or theta has ends (which the fill does not
                    # count as the border): label the whole grid
                    return None
                soft = LazyClasses(obj.soft, centres, hand.soft_radii, native.grid, polygonization_error=err)
            assert soft is not None
            try:
                cell = np.array([native.grid.cell_of(*p)], dtype=np.int64)
            except ValueError:
                continue
            if soft.classes_of(cell)[0] == BLOCKED:
                continue
            closed, _, cells, _ = soft.fill(cell, full=True)
            if closed:
                native.verdict[_EQ10] = REFUTED
                native.reasons[_EQ10] = (
                    "C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): exactly soft-free beyond the polygonization "
                    "error, in a component of %d possibly soft-free cells that cannot reach Q_dist (a pocket "
                    "found at a nearby setting)" % (*p, cells.shape[0]))
                self._keep_pocket(d, p)
                return native
        return None

    #: On-demand checks with Eq. 10 kept for :meth:`_refine_pockets` (a sweep settles a row's Eq. 10
    #: right after checking it, or, for a bracket's end, after the rows: then it is checked again).
    _SOFT_WHOLE_KEPT = 4

    def _keep_soft_whole(self, d: float, native) -> None:
        kept = self._soft_whole
        kept.pop(round(float(d), 9), None)
        kept[round(float(d), 9)] = native
        while len(kept) > self._SOFT_WHOLE_KEPT:
            kept.pop(next(iter(kept)))

    def _soft_base(self, d: float):
        """A check at ``d`` (mm) whose soft part is classified and labelled on the whole window.

        Eq. 10's refinement (:func:`verify.kinds.polygon.refine.refine_pockets`) needs only the soft
        part's classes, its labels of possibly soft-free cells and the verdict of Eq. 10, all of the whole
        window: an on-demand check with Eq. 10 (``_check_on_demand(eq10=True)``) computes them exactly as
        the whole-grid check does (the same ``classify`` and labelling of the same grid) and leaves only
        the rigid part on demand, which the refinement does not read. So the sweep's own check at ``d`` is
        reused, or such a check is made; never a whole-grid check of both parts.
        """
        from verify.kinds.polygon.check import check_setting

        kept = self._soft_whole.get(round(float(d), 9))
        if kept is not None:
            return kept
        native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                               angle_resolution=self.angle_resolution, memory_budget_gb=self.budget.memory_gb,
                               eq10=True, on_demand=True)
        self._keep_soft_whole(d, native)
        return native

    # ----------------------------------------------------------------- gravity
    def _escape_energy(self, d: float, budget: Budget):
        """Bounds on the escape energy at ``d`` (mm) from the whole-window check's cell classes.

        See :mod:`verify.kinds.polygon.energy`.
        """
        from verify.kinds.polygon.energy import escape_energy
        native = self._base(d, eq10=False)
        return escape_energy(self.obj, self.hand.at(d), native, self.scenario.pose, self.scenario.gravity,
                             scenario=self.scenario.name)

    def _ompl_escape(self, d: float, *, plot: str | None = None, **options):
        """OMPL's escape search at ``d`` (mm); an escape it finds is drawn into ``plot`` when given."""
        from verify.kinds.polygon.ompl import search_escape

        result = search_escape(self.obj, self.hand.at(d), d, self.scenario.pose, **options)
        if plot is not None and result.path is not None:
            from verify.kinds.polygon.check import check_setting
            from verify.kinds.polygon.plots import plot_escape

            native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                                   angle_resolution=self.angle_resolution, memory_budget_gb=self.budget.memory_gb)
            plot_escape(native, self.obj, self.hand.at(d), result.path, plot, None)
        return result

    # ----------------------------------------------------------------- robustness
    def _robust_grasp(self, d: float, delta: float, budget: Budget) -> tuple[bool, str]:
        """The grasp at ``d`` (mm) for every change of the fingers within ``delta`` mm.

        A configuration free among the changed fingers is free among the nominal fingers shrunk by
        ``delta``, so q_obj's component of ``C_free`` (and of ``C'_free``) after the change lies in
        that of the shrunk hand: the grasp proven with every radius shrunk by ``delta`` (rigid and
        soft) holds after the change, provided q_obj stays free, i.e. its exact rigid clearance at
        ``d`` exceeds ``delta`` beyond the polygonization error.
        """
        from cspace.clearance import clearance

        q, hand = self.scenario.pose, self.hand.at(d)
        c = float(clearance(self.obj.rigid, hand.centres(d), hand.rigid_radii, [q])[0])
        err = self.obj.polygonization_error + CLEARANCE_SLACK_MM
        if c < delta + err:
            return False, f"q_obj's rigid clearance {c:.4f} mm does not exceed {delta:.4g} mm"
        if delta == 0:
            r = self.check(d, budget, keys=("rigid_caging", "soft_deformation", "grasp"))
        else:
            try:
                shrunk = self.with_finger_change(-delta)
            except ValueError as exc:
                return False, str(exc)
            r = shrunk.check(d, budget, keys=("rigid_caging", "soft_deformation", "grasp"))
        ok = r.verdict["grasp"] == PROVEN
        return ok, (f"grasp {r.verdict['grasp']} with every finger {delta:.4g} mm thinner; q_obj's clearance "
                    f"{c:.4f} mm")

    def _pose_tolerance(self, result: CheckResult) -> dict:
        """Half-widths ``a`` (mm, x and y) and ``a / R`` (rad, theta) of the largest pose box around q_obj.

        Inside surely free cells (a free convex box holding q_obj is in q_obj's component), or inside
        q_obj's exact free ball (clearance changes by at most ``hypot(dx, dy) + R |dtheta|``).
        """
        from verify.kinds.polygon.pose import pose_box
        return pose_box(result, self.obj, self.scenario.pose)

    # ----------------------------------------------------------------- refinement
    def _settle(self, d: float, key: str, budget: Budget) -> Settled | None:
        """Settle ``key`` at ``d`` (mm) by refinement (see the class docstring); None for ``q_obj_free``."""
        if key == "q_obj_free":
            return None
        if not self.adaptive:
            return self._settle_uniform(d, key, budget)
        memo = (round(float(d), 9), "eq10" if key == _EQ10 else "cage", budget)
        if memo not in self._refined:
            self._refined[memo] = self._refine_pockets(d, budget) if key == _EQ10 else self._refine_cage(d, budget)
        outcome = self._refined[memo]
        return outcome if key == _EQ10 else outcome[key]

    def _refine_pockets(self, d: float, budget: Budget) -> Settled:
        """Eq. 10 by splitting enclosed pockets (ten times the cells, four more levels) and the CEGAR loop."""
        from verify.kinds.polygon.refine import RefineBudget, refine_pockets
        base = self._soft_base(d)
        pockets = RefineBudget(max_level=min(12, budget.levels + 4), max_leaves=10 * budget.cells,
                               seconds=budget.seconds, memory_gb=budget.memory_gb)
        cage = RefineBudget(max_level=budget.levels, max_leaves=budget.cells, seconds=budget.seconds,
                            memory_gb=budget.memory_gb)
        found: list = []
        v, why = refine_pockets(self.obj, self.hand.at(d), base, pockets, cage, witness=found)
        if v == REFUTED and found:
            self._keep_pocket(d, found[0])
        f = 2.0 ** pockets.max_level
        return Settled(Verdict(v), why, base.grid.cell_mm / f, base.grid.cell_deg / f,
                       None if v in (PROVEN, REFUTED) else Limit.CELL_BUDGET)

    def _cage_base(self, d: float):
        """What a cage refinement at ``d`` (mm) starts from, without labelling the whole grid.

        The on-demand check at ``d`` (the sweep's own, kept, or made) has the verdicts, q_obj's fills
        (the possibly-free component when closed, the surely free cells joined to q_obj) and the
        soft classes it read, all equal to the whole grid's (``polygon_check._check_on_demand``); the
        refinement also needs every rigid class, so the rigid part is classified on its window exactly
        as the whole-grid check does (:func:`cspace.clearance.classify` on :func:`cspace.grid.sub_window`,
        surely free outside it). The soft classes still unseen are classified by the refinement where it
        reads them. Without adaptive refinement, the whole-grid check (:meth:`_base`).
        """
        from cspace.clearance import FREE, classify
        from cspace.grid import sub_window
        from verify.kinds.polygon.check import Embedded, check_setting, grid_error

        if not self.adaptive:
            return self._base(d, eq10=False)
        kept = self._on_demand
        if kept is not None and kept[0] == round(float(d), 9):
            native = kept[1]
        else:
            native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                                   angle_resolution=self.angle_resolution, memory_budget_gb=self.budget.memory_gb,
                                   eq10=False, on_demand=True)
        if native.rigid_class.size == 0:
            return native  # q_obj is not free: nothing to refine
        obj, hand, q = self.obj, self.hand.at(d), self.scenario.pose
        centres = hand.centres(d)
        err = grid_error(obj)
        rgrid, (i0, j0) = sub_window(native.grid, centres, hand.rigid_radii, obj.radius, q[:2], err)
        rigid = classify(obj.rigid, centres, hand.rigid_radii, rgrid, polygonization_error=err)
        return dataclasses.replace(native, rigid=Embedded(rigid, (i0, j0), FREE))

    def _refine_cage(self, d: float, budget: Budget) -> dict:
        """The cage keys settled together.

        The CEGAR loop where the cage is undecided; where the grid closed the cage but left soft
        deformation open, the cage's possibly soft-free cells split.
        """
        from verify.kinds.polygon.refine import RefineBudget, refine_cage, refine_soft
        base = self._cage_base(d)
        rb = RefineBudget(max_level=budget.levels, max_leaves=budget.cells, seconds=budget.seconds,
                          memory_gb=budget.memory_gb)
        rc = refine_cage(self.obj, self.hand.at(d), base, rb, warm=self._warm_start(d))
        if rc.splits is not None and rc.rounds + rc.leaves:
            self._cage_splits[round(float(d), 9)] = (rc.verdict["rigid_caging"], rc.splits)
        verdict, reasons = dict(rc.verdict), dict(rc.reasons)
        limits = {k: rc.limited_by or Limit.CELL_BUDGET for k in _CAGE_KEYS}
        cells = (rc.finest_cell_mm, rc.finest_cell_deg)
        if verdict["rigid_caging"] == PROVEN and verdict["soft_deformation"] == UNKNOWN:
            # The cage is closed (by the grid, or by the CEGAR loop, which says which cells hold it) but
            # soft deformation is open: split the cage's possibly soft-free cells.
            v, why, limit = refine_soft(self.obj, self.hand.at(d), base, rb,
                                        None if base.verdict["rigid_caging"] == PROVEN else rc.cage_cells)
            verdict["soft_deformation"], reasons["soft_deformation"] = v, why
            verdict["grasp"] = conjunction(verdict["rigid_caging"], v)
            limits["soft_deformation"] = limits["grasp"] = limit or Limit.CELL_BUDGET
            f = 2.0 ** rb.max_level
            cells = (base.grid.cell_mm / f, base.grid.cell_deg / f)
        out = {}
        for k in _CAGE_KEYS:
            v = Verdict(verdict[k])
            out[k] = Settled(v, reasons[k], *cells, limited_by=None if v != UNKNOWN else limits[k])
        return out

    #: Farthest setting (mm) whose cage refinement warm-starts another's.
    WARM_START_MM = 2.0
    #: Whether work done at nearby settings is reused: cage refinements start from the boxes that
    #: decided refinements nearby split (:meth:`_warm_start`), and Eq. 10 is first tried on the pockets
    #: found nearby (:meth:`_pocket_nearby`). Either only aims the work; verdicts stay as sound.
    reuse_nearby = True

    def _warm_start(self, d: float):
        """The boxes that the nearest decided cage refinements on either side of ``d`` (mm) split.

        A bisection midpoint lies between two bracket ends; where a refinement decided an end, the
        boxes it split are where the cage's narrow passages (or the escape's) are, which move little
        with ``d``. They are only where to split: :func:`verify.kinds.polygon.refine.refine_cage`
        classifies every child afresh at ``d`` (so the verdict is as sound as without a warm start).
        None when no decided refinement lies within :data:`WARM_START_MM`.
        """
        import numpy as np

        from verify.kinds.polygon.refine import SplitCells

        if not self.reuse_nearby:
            return None
        dk = round(float(d), 9)
        decided = [(e, s) for e, (v, s) in self._cage_splits.items()
                   if v in (PROVEN, REFUTED) and e != dk and abs(e - dk) <= self.WARM_START_MM]
        below = max((x for x in decided if x[0] < dk), default=None, key=lambda x: x[0])
        above = min((x for x in decided if x[0] > dk), default=None, key=lambda x: x[0])
        ends = [x[1] for x in (below, above) if x is not None]
        if not ends:
            return None
        if len(ends) == 1:
            return ends[0]
        grid = ends[0].grid
        parts = [a for a in (ends[0].addresses, ends[1].on(grid)) if a is not None]
        return SplitCells(np.concatenate(parts), grid)

    def _settle_uniform(self, d: float, key: str, budget: Budget) -> Settled:
        """Re-check at ``d`` on finer grids.

        First on a sub-window around the latest proven cage (a component closed inside a sub-window is
        closed everywhere), then over the whole window.
        """
        from cspace.grid import BYTES_PER_CELL

        small = dataclasses.replace(budget,
                                    memory_gb=min(budget.memory_gb, REFINEMENT_MAX_CELLS * BYTES_PER_CELL / 1e9))
        max_refine = max(0, 2 + budget.levels - 6)
        finest = [self.resolution, self.angle_resolution]
        if key in _CAGE_KEYS and self._cage_window is not None:
            x0, x1, y0, y1, t0, t1 = self._cage_window
            margin = 0.1 * max(x1 - x0, y1 - y0) + self.resolution
            window = (x0 - margin, x1 + margin, y0 - margin, y1 + margin)
            if t0 is not None:
                t_margin = 0.1 * (t1 - t0) + 2 * self.angle_resolution
                window += (t0 - t_margin, t1 + t_margin)
            for level in range(1, max_refine + 3):
                r = self._finer(d, level, small, window=window)
                if r is None:
                    break
                finest = [r.grid.cell_mm, r.grid.cell_deg]
                if r.verdict[key] != UNKNOWN:
                    return Settled(Verdict(r.verdict[key]), r.reasons[key], *finest)
        for level in range(1, max_refine + 1):
            r = self._finer(d, level, small, eq10=key == _EQ10)
            if r is None:
                break
            finest = [min(finest[0], r.grid.cell_mm), min(finest[1], r.grid.cell_deg)]
            if r.verdict[key] not in (UNKNOWN, EMPTY_AT_RESOLUTION):
                return Settled(Verdict(r.verdict[key]), r.reasons[key], *finest)
        return Settled(UNKNOWN, "undecided on the finest uniform grid within the memory budget", finest[0], finest[1],
                       Limit.RESOLUTION)

    def _finer(self, d, level, budget, *, window=None, eq10=False):
        from verify.kinds.polygon.check import check_setting
        f = 2.0 ** level
        try:
            escape_map = None
            if window is not None and self._native is not None and self._native[0] == round(float(d), 9):
                escape_map = self._native[2].q_dist_reach
            return check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution / f,
                                 angle_resolution=self.angle_resolution / f, memory_budget_gb=budget.memory_gb,
                                 window=window, eq10=eq10 and window is None, escape_map=escape_map)
        except (MemoryError, ValueError):
            return None

    def summary_lines(self, result: CheckResult) -> list[str]:
        """q_obj, the grid and the volume bounds (text report)."""
        q, g = result.details["q_obj"], result.details["grid"]
        lines = [f"q_obj = ({q['x_mm']:g} mm, {q['y_mm']:g} mm, {q['theta_deg']:g} deg)"]
        lines.append(f"grid {' x '.join(map(str, g['shape']))} cells of {g['cell_mm']:g} mm x "
                     f"{g['cell_deg']:g} deg, theta period {g['theta_period_deg']:g} deg")
        vol = result.details["volumes"]
        if vol:
            qv, sv = vol["q_component"], vol["soft_ics"]

            def fmt(v):
                return "unbounded" if v is None else f"{v:.1f}"
            lines.append(f"volume of q_obj's component: {fmt(qv['lower'])} .. {fmt(qv['upper'])} mm^2 deg; "
                         f"C'_free_ICS: {fmt(sv['lower'])} .. {fmt(sv['upper'])} mm^2 deg")
        return lines

    def closed_form_intervals(self) -> dict:
        """The cross's closed form against the verdicts it speaks of (mm).

        Eqs. 11-13 and 20 (rigid-part caging) against ``rigid_caging``; Eqs. 14-17
        and 22 (soft-part deformation, i.e. Eq. 10 as printed: no pocket of
        ``C'_free_ICS``) against ``eq10_soft_ics_empty``, not against
        ``soft_deformation``, which is about q_obj's cage and fails wherever the
        cage does; Eq. 21 (the grasp) against ``grasp``.
        """
        ranges = self.closed_form()
        if ranges is None:
            return {}
        return {"rigid_caging": ranges.rigid_caging, _EQ10: ranges.soft_deformation, "grasp": ranges.grasp}

    # ----------------------------------------------------------------- figures
    def _plot(self, d: float, out: str, *, kind: str = "slice", theta: float | None = None, gif: str | None = None,
              **options) -> str:
        """Draw the check at ``d`` (mm): a theta slice (``kind="slice"``, theta in degrees) or an escape."""
        from cspace.paths import escape_path
        from verify.kinds.polygon.check import check_setting
        from verify.kinds.polygon.plots import plot_escape, plot_slice

        if kind not in ("slice", "escape"):
            raise ValueError(f"plot kind must be 'slice' or 'escape', got {kind!r}")
        native = check_setting(self.obj, self.hand.at(d), d, self.scenario.pose, resolution=self.resolution,
                               angle_resolution=self.angle_resolution, memory_budget_gb=self.budget.memory_gb)
        if kind == "slice":
            path = plot_slice(native, self.obj, self.hand.at(d), out, theta_deg=theta,
                              title=f"{self.scenario.name}: {self.scenario.parameter} = {d:g} mm")
            return f"slice written to {path}"
        if native.escape_start is None:
            raise ValueError(f"no escape to draw at {self.scenario.parameter} = {d:g} mm: rigid caging is "
                             f"{native.verdict['rigid_caging']} ({native.reasons['rigid_caging']})")
        configs = escape_path(native.rigid_class, native.grid, native.escape_start)
        path = plot_escape(native, self.obj, self.hand.at(d), configs, out, gif)
        return f"escape filmstrip written to {path}" + (f", animation to {gif}" if gif else "")

