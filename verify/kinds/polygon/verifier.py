"""Rigid polygons with a soft part in a hand of disc and polygon fingers: the (x, y, theta) verifier (Eqs. 1-10).

The object's rigid and soft parts are polygons (any shape: the paper's cross,
an H, a U, a T, a triangle, a disc, WKT of the user's own); the hand is a set of
disc fingers whose centres move with the swept parameter ``d`` (mm) and polygon
fingers (jaws, pads, links, fixed obstacles) that slide and turn with it
(:mod:`cspace.hands`), each with an optional soft layer or pad. A check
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
two-finger hand at the caging pose (never for polygon fingers or obstacles).
"""

from __future__ import annotations

import dataclasses
import functools
import time
from typing import TYPE_CHECKING

from cspace.tolerances import (
    CLEARANCE_SLACK_MM,
    DEFAULT_ANGLE_RESOLUTION_DEG,
    DEFAULT_RESOLUTION_MM,
    SYMMETRY_TOLERANCE_MM,
)
from verify.interface import AVAILABLE, Capabilities, Verifier
from verify.kinds.polygon.reuse import SettingMemory, grid_pocket, pocket_nearby, warm_start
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
    pass

# The grid check, its refinement and their numba kernels are imported where a check runs, so that the
# closed-form questions (``caging-verify conditions``) load neither numba nor scipy.

__all__ = ["PolygonVerifier", "REFINEMENT_MAX_CELLS"]

#: Largest grid (cells) of a uniform refinement check (``adaptive=False``); larger ones are skipped.
REFINEMENT_MAX_CELLS = 40_000_000
#: Keys that the cage refinement settles (the proven side is a cage).
_CAGE_KEYS = ("rigid_caging", "soft_deformation", "grasp")
_EQ10 = "eq10_soft_ics_empty"
_AXES = ("x_mm", "y_mm", "theta_deg")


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
    labels = {
        "q_obj_free": Label("q_obj free (Eq. 9)", "free"),
        "rigid_caging": Label("rigid-part caging (Eqs. 7-9)", "cage"),
        "soft_deformation": Label("soft-part deformation", "soft"),
        "grasp": Label("caging-based grasp", "grasp"),
        "eq10_soft_ics_empty": Label("Eq. 10: C'_free_ICS empty", "eq10"),
    }
    capabilities = Capabilities(
        plot=AVAILABLE, escape_energy=AVAILABLE, robust_grasp=AVAILABLE, pose_tolerance=AVAILABLE, ompl_escape=AVAILABLE
    )
    interval_argument = (
        "the fingers at every setting of an interval lie between the hand shrunk and the hand grown by "
        "how far they move over it: a cage and soft-part deformation proven with the shrunk hand hold "
        "throughout, an escape or a soft-free pose of the grown hand is one throughout"
    )
    points_only = {_EQ10: "Eq. 10 as printed is not monotone in the fingers: no argument between settings"}
    study_brackets = ("q_obj_free_lower", *Verifier.study_brackets)
    takes_adaptive = True
    default_resolution = DEFAULT_RESOLUTION_MM
    default_angle_resolution = DEFAULT_ANGLE_RESOLUTION_DEG
    whole_grid_keys = (_EQ10,)

    def __init__(
        self,
        scenario,
        *,
        resolution: float | None = None,
        angle_resolution: float | None = None,
        budget: Budget | None = None,
        adaptive: bool = True,
    ):
        super().__init__(scenario, resolution=resolution, angle_resolution=angle_resolution, budget=budget)
        self.adaptive = adaptive
        #: What is kept between settings (one key type, one eviction rule): :mod:`verify.kinds.polygon.reuse`.
        self.memory = SettingMemory()

    @functools.cached_property
    def obj(self):
        """The object's rigid and soft parts (:class:`cspace.shapes.ObjectModel`, mm), built on first use."""
        return self.scenario.object_model()

    @functools.cached_property
    def hand(self):
        """The disc fingers (:class:`cspace.hands.Hand`, mm), built on first use."""
        return self.scenario.hand()

    def _grid_check(self, d: float, *, finer: float = 1.0, memory_gb: float | None = None, **options):
        """The grid check at ``d`` (mm) on this verifier's cells, ``finer`` times smaller, within ``memory_gb``.

        :func:`verify.kinds.polygon.check.check_setting` with this scenario's object, hand and pose;
        ``options`` are its modes (``eq10``, ``on_demand``, ``window``, ``escape_map``).
        """
        from verify.kinds.polygon.check import check_setting

        return check_setting(
            self.obj,
            self.hand.at(d),
            d,
            self.scenario.pose,
            resolution=self.resolution / finer,
            angle_resolution=self.angle_resolution / finer,
            memory_budget_gb=self.budget.memory_gb if memory_gb is None else memory_gb,
            **options,
        )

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
        if keys is not None and set(keys) == {"q_obj_free"}:
            return self._q_obj_only(d)
        eq10 = keys is None or _EQ10 in keys
        # The verdicts come from fills from q_obj that classify the rigid part only where they reach (the
        # same verdicts as the whole grid; check.check_on_demand); Eq. 10 as printed, when asked
        # for, classifies and labels the soft part everywhere. Uniform refinement (``adaptive=False``),
        # whose sub-window checks use the whole grid's escape map, takes the whole grid. A sweep (which
        # names the verdicts it needs) first tries the pockets of Eq. 10 found nearby (re-verified here).
        on_demand = self.adaptive
        if on_demand and eq10 and keys is not None:
            nearby = self._pocket_nearby(d, budget)
            if nearby is not None:
                return self._result(nearby)
        native = self._grid_check(d, memory_gb=budget.memory_gb, eq10=eq10, on_demand=on_demand)
        if not on_demand:  # a whole grid, kept for refinement at the same setting
            self.memory.put("whole", d, (eq10, native))
        elif eq10:  # the soft part classified and labelled on the whole grid: what Eq. 10's refinement needs
            self.memory.put("soft_whole", d, native)
        else:  # its cage verdicts, fills and soft classes: what a cage refinement at d starts from
            self.memory.put("on_demand", d, native)
        if eq10 and native.verdict[_EQ10] == REFUTED and native.soft_over is not None:
            self._keep_pocket(d, grid_pocket(native, self.obj, self.hand.at(d)))
        if native.verdict["rigid_caging"] == PROVEN and native.q_over.count():
            self.memory.put("cage_window", d, native.q_component_window())
        return self._result(native)

    def _q_obj_only(self, d: float) -> CheckResult:
        from verify.kinds.polygon.check import _decide_free

        start = time.perf_counter()
        q = self.scenario.pose
        c = float(self.hand.at(d).clearance(self.obj.rigid, d, [q])[0])
        v = Verdict(_decide_free(c, self.obj.polygonization_error))
        verdict = {k: UNKNOWN for k in self.labels}
        reasons = {k: "not computed" for k in self.labels}
        verdict["q_obj_free"] = v
        reasons["q_obj_free"] = f"rigid clearance at q_obj is {c:.6f} mm"
        return CheckResult(
            scenario=self.scenario.name,
            kind=self.kind,
            parameter=self.scenario.parameter,
            d=float(d),
            verdict=verdict,
            reasons=reasons,
            seconds=time.perf_counter() - start,
            resolution={"cell_mm": None, "cell_deg": None},
            witnesses={"q_obj_free": Witness(f"q_obj_free {v}", _AXES, (tuple(q),), c)},
        )

    def _result(self, native) -> CheckResult:
        doc = native.to_dict()
        details = {k: doc[k] for k in ("grid", "volumes", "components", "q_obj", "q_obj_clearance_mm")}
        witnesses = {
            "q_obj_free": Witness(
                f"q_obj_free {native.verdict['q_obj_free']}", _AXES, (native.q_obj,), native.q_clearance["rigid"]
            )
        }
        if native.escape_start is not None:
            centre = native.grid.cell_centre(*native.escape_start)
            witnesses["rigid_caging"] = Witness(
                "rigid_caging refuted: a surely free cell joined to q_obj and to Q_dist by surely free cells",
                _AXES,
                (native.q_obj, tuple(float(v) for v in centre)),
                None,
                {"escape_start_cell": [int(v) for v in native.escape_start]},
            )
        verdict = {k: Verdict(native.verdict[k]) for k in self.labels}
        return CheckResult(
            scenario=self.scenario.name,
            kind=self.kind,
            parameter=self.scenario.parameter,
            d=native.d,
            verdict=verdict,
            reasons={k: native.reasons[k] for k in self.labels},
            seconds=native.seconds,
            resolution={"cell_mm": native.grid.cell_mm, "cell_deg": native.grid.cell_deg},
            witnesses=witnesses,
            closed_form=self.closed_form_at(native.d),
            details=details,
            native=native,
            legacy_keys=("grid", "volumes", "components", "q_obj", "q_obj_clearance_mm"),
        )

    def _base(self, d: float, eq10: bool):
        """The whole-window check at ``d`` (mm) with its cell classes (kept from the latest check, or redone)."""
        kept = self.memory.get("whole", d)
        if kept is not None and (kept[0] or not eq10):
            return kept[1]
        native = self._grid_check(d, eq10=eq10)
        self.memory.put("whole", d, (eq10, native))
        return native

    def _keep_pocket(self, d: float, point) -> None:
        if point is not None:
            self.memory.put("pockets", d, tuple(float(v) for v in point))

    def _pocket_nearby(self, d: float, budget: Budget):
        """The on-demand check at ``d`` (mm) with Eq. 10 refuted by a pocket found nearby, or None.

        See :func:`verify.kinds.polygon.reuse.pocket_nearby` (and why it is sound); None when reuse is
        off or no candidate holds (the caller labels the whole grid).
        """
        if not self.reuse_nearby:
            return None
        hand = self.hand.at(d)

        def on_demand_check():
            return self._grid_check(d, memory_gb=budget.memory_gb, eq10=False, on_demand=True)

        found = pocket_nearby(self.memory, d, self.obj, hand, on_demand_check, self.resolution, self.angle_resolution)
        if found is None:
            return None
        native, point = found
        self._keep_pocket(d, point)
        return native

    def _soft_base(self, d: float):
        """A check at ``d`` (mm) whose soft part is classified and labelled on the whole window.

        Eq. 10's refinement (:func:`verify.kinds.polygon.refine.refine_pockets`) needs only the soft
        part's classes, its labels of possibly soft-free cells and the verdict of Eq. 10, all of the whole
        window: an on-demand check with Eq. 10 (``check_on_demand(eq10=True)``) computes them exactly as
        the whole-grid check does (the same ``classify`` and labelling of the same grid) and leaves only
        the rigid part on demand, which the refinement does not read. So the sweep's own check at ``d`` is
        reused, or such a check is made; never a whole-grid check of both parts.
        """
        kept = self.memory.get("soft_whole", d)
        if kept is not None:
            return kept
        native = self._grid_check(d, eq10=True, on_demand=True)
        self.memory.put("soft_whole", d, native)
        return native

    # ----------------------------------------------------------------- gravity
    def _escape_energy(self, d: float, budget: Budget, **options):
        """Bounds on the escape energy at ``d`` (mm) from the whole-window check's cell classes, refined.

        ``options``: ``limits`` (:class:`cspace.energy.EnergyLimits`, or None for the grid's bounds
        alone), ``progress`` (called after each round of refinement, see
        :func:`cspace.energy.refine_height_bounds`). See :mod:`verify.kinds.polygon.energy`.
        """
        from verify.kinds.polygon.energy import escape_energy

        native = self._base(d, eq10=False)
        return escape_energy(
            self.obj,
            self.hand.at(d),
            native,
            self.scenario.pose,
            self.scenario.gravity,
            scenario=self.scenario.name,
            memory_gb=budget.memory_gb,
            angle_cell_deg=self.angle_resolution,
            **options,
        )

    def _ompl_escape(self, d: float, *, plot: str | None = None, **options):
        """OMPL's escape search at ``d`` (mm); an escape it finds is drawn into ``plot`` when given."""
        from verify.kinds.polygon.ompl import search_escape

        result = search_escape(self.obj, self.hand.at(d), d, self.scenario.pose, **options)
        if plot is not None and result.path is not None:
            from verify.kinds.polygon.plots import plot_escape

            native = self._grid_check(d)
            plot_escape(native, self.obj, self.hand.at(d), result.path, plot, None, parameter=self.scenario.parameter)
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
        q, hand = self.scenario.pose, self.hand.at(d)
        c = float(hand.clearance(self.obj.rigid, d, [q])[0])
        err = self.obj.polygonization_error + CLEARANCE_SLACK_MM
        if c < delta + err:
            return False, f"q_obj's rigid clearance {c:.4f} mm does not exceed {delta:.4g} mm"
        if delta == 0:
            r = self.check(d, budget, keys=("rigid_caging", "soft_deformation", "grasp"))
        else:
            # The hand at d shrunk (its fingers fixed where they are at d): a swept radius is shrunk too.
            try:
                shrunk_hand = hand.placed(d).grown(-delta)
            except ValueError as e:
                return False, str(e)
            r = self.with_hand(shrunk_hand).check(d, budget, keys=("rigid_caging", "soft_deformation", "grasp"))
        ok = r.verdict["grasp"] == PROVEN
        return ok, (
            f"grasp {r.verdict['grasp']} with every finger {delta:.4g} mm thinner; q_obj's clearance {c:.4f} mm"
        )

    # ----------------------------------------------------------------- intervals of settings
    def with_hand(self, hand) -> PolygonVerifier:
        """The same object, pose, cells and budget with another ``hand`` (fixed discs, mm).

        The new verifier has its own memory; ``hand.at(d)`` is the hand at every ``d``.
        """
        other = type(self)(
            self.scenario,
            resolution=self.resolution,
            angle_resolution=self.angle_resolution,
            budget=self.budget,
            adaptive=self.adaptive,
        )
        other.__dict__["obj"] = self.obj  # the cached properties: the same object, the given hand
        other.__dict__["hand"] = hand
        return other

    def _over_interval(self, lo: float, hi: float, wanted: dict, budget: Budget) -> dict:
        """Verdicts at every ``d`` in ``[lo, hi]`` (mm), between the hands that bound it.

        At every setting of the interval each finger's discs contain those of the inner hand and
        lie inside those of the outer one (:meth:`cspace.hands.Hand.bounding`), for the rigid and
        the soft discs alike. Obstacles only grow from inner to outer, so ``C_free`` and
        ``C'_free`` only shrink, and so does q_obj's component ``P`` of ``C_free`` (while q_obj is
        free). Hence, with q_obj free of the outer hand (its exact clearance beyond the error):

        - a cage proven for the inner hand (``P`` bounded, Eqs. 7-9) holds at every setting,
          and so does soft-part deformation (``P`` and ``C'_free`` do not meet);
        - an escape of the outer hand (a free path from q_obj to ``Q_dist``), or a soft-free
          configuration in its ``P``, is one at every setting: the verdict is refuted throughout.

        q_obj free of the outer hand is free at every setting; q_obj overlapping the inner hand
        overlaps at every setting (and every verdict fails there, Eq. 9). Eq. 10 as printed (every
        component of ``C'_free`` reaches ``Q_dist``) is not monotone under the inclusion of
        obstacles: it has no such argument.
        """
        from verify.kinds.polygon.check import grid_error

        inner, outer = self.hand.bounding(lo, hi)
        q, mid = self.scenario.pose, 0.5 * (lo + hi)
        err = grid_error(self.obj) + CLEARANCE_SLACK_MM

        def q_clearance(hand) -> float:
            return float(hand.clearance(self.obj.rigid, mid, [q])[0])

        c_out = q_clearance(outer)
        c_in = None if inner is None else q_clearance(inner)
        free_all, blocked_all = c_out > err, c_in is not None and c_in < -err
        span = f"over [{lo:g}, {hi:g}] mm"
        out: dict = {}
        if _EQ10 in wanted:
            out[_EQ10] = (UNKNOWN, self.points_only[_EQ10])
        if "q_obj_free" in wanted:
            if wanted["q_obj_free"] == PROVEN and free_all:
                out["q_obj_free"] = (PROVEN, f"q_obj's rigid clearance >= {c_out:.4f} mm {span}")
            elif wanted["q_obj_free"] == REFUTED and blocked_all:
                out["q_obj_free"] = (REFUTED, f"q_obj's rigid clearance <= {c_in:.4f} mm {span}")
        cage = [k for k in _CAGE_KEYS if k in wanted]
        prove = tuple(k for k in cage if wanted[k] == PROVEN)
        refute = tuple(k for k in cage if wanted[k] == REFUTED)
        if blocked_all:
            for key in refute:
                out[key] = (REFUTED, f"q_obj overlaps a rigid finger at every setting {span} (Eq. 9 fails)")
            return out
        if not free_all:
            return out
        if prove and inner is not None:
            for key, (v, why) in self.with_hand(inner)._decide(mid, prove, budget).items():
                if v == PROVEN:
                    out[key] = (PROVEN, f"{why}, with every finger shrunk to its discs common to the interval")
        if refute:
            for key, (v, why) in self.with_hand(outer)._decide(mid, refute, budget).items():
                if v == REFUTED:
                    out[key] = (REFUTED, f"{why}, with every finger grown to its reach over the interval")
        return out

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
        what = "eq10" if key == _EQ10 else "cage"
        outcome = self.memory.get("refined", d, what, budget)
        if outcome is None:
            outcome = self._refine_pockets(d, budget) if key == _EQ10 else self._refine_cage(d, budget)
            self.memory.put("refined", d, outcome, what, budget)
        return outcome if key == _EQ10 else outcome[key]

    def _refine_pockets(self, d: float, budget: Budget) -> Settled:
        """Eq. 10 by splitting enclosed pockets (ten times the cells, four more levels) and the CEGAR loop."""
        from verify.kinds.polygon.refine import RefineBudget, refine_pockets

        base = self._soft_base(d)
        pockets = RefineBudget(
            max_level=min(12, budget.levels + 4),
            max_leaves=10 * budget.cells,
            seconds=budget.seconds,
            memory_gb=budget.memory_gb,
        )
        cage = RefineBudget(
            max_level=budget.levels, max_leaves=budget.cells, seconds=budget.seconds, memory_gb=budget.memory_gb
        )
        found: list = []
        v, why = refine_pockets(
            self.obj, self.hand.at(d), base, pockets, cage, witness=found, workspace=self.memory.workspace
        )
        if v == REFUTED and found:
            self._keep_pocket(d, found[0])
        f = 2.0**pockets.max_level
        return Settled(
            Verdict(v),
            why,
            base.grid.cell_mm / f,
            base.grid.cell_deg / f,
            None if v in (PROVEN, REFUTED) else Limit.CELL_BUDGET,
        )

    def _cage_base(self, d: float):
        """What a cage refinement at ``d`` (mm) starts from, without labelling the whole grid.

        The on-demand check at ``d`` (the sweep's own, kept, or made) has the verdicts, q_obj's fills
        (the possibly-free component when closed, the surely free cells joined to q_obj) and the
        soft classes it read, all equal to the whole grid's (``check.check_on_demand``); the
        refinement also needs every rigid class, so the rigid part is classified on its window exactly
        as the whole-grid check does (:func:`cspace.clearance.classify` on :func:`cspace.grid.sub_window`,
        surely free outside it). The soft classes still unseen are classified by the refinement where it
        reads them. Without adaptive refinement, the whole-grid check (:meth:`_base`).
        """
        from cspace.clearance import FREE, classify
        from cspace.grid import sub_window
        from verify.kinds.polygon.check import Embedded, grid_error

        if not self.adaptive:
            return self._base(d, eq10=False)
        native = self.memory.get("on_demand", d)
        if native is None:
            native = self._grid_check(d, eq10=False, on_demand=True)
        if native.rigid_class.size == 0:
            return native  # q_obj is not free: nothing to refine
        obj, hand, q = self.obj, self.hand.at(d), self.scenario.pose
        centres = hand.centres(d)
        err = grid_error(obj)
        rgrid, (i0, j0) = sub_window(
            native.grid, centres, hand.rigid_radii, obj.radius, q[:2], err, finger_boxes=hand.boxes(d)
        )
        rigid = classify(
            obj.rigid, centres, hand.rigid_radii, rgrid, polygonization_error=err, polygons=hand.rigid_polygons(d)
        )
        return dataclasses.replace(native, rigid=Embedded(rigid, (i0, j0), FREE))

    def _refine_cage(self, d: float, budget: Budget) -> dict:
        """The cage keys settled together.

        The CEGAR loop where the cage is undecided; where the grid closed the cage but left soft
        deformation open, the cage's possibly soft-free cells split.
        """
        from verify.kinds.polygon.refine import RefineBudget, refine_cage, refine_soft

        base = self._cage_base(d)
        rb = RefineBudget(
            max_level=budget.levels, max_leaves=budget.cells, seconds=budget.seconds, memory_gb=budget.memory_gb
        )
        rc = refine_cage(self.obj, self.hand.at(d), base, rb, warm=self._warm_start(d), workspace=self.memory.workspace)
        if rc.splits is not None and rc.rounds + rc.leaves:
            self.memory.put("cage_splits", d, (rc.verdict["rigid_caging"], rc.splits))
        verdict, reasons = dict(rc.verdict), dict(rc.reasons)
        limits = {k: Limit(rc.limited_by) if rc.limited_by else Limit.CELL_BUDGET for k in _CAGE_KEYS}
        cells = (rc.finest_cell_mm, rc.finest_cell_deg)
        if verdict["rigid_caging"] == PROVEN and verdict["soft_deformation"] == UNKNOWN:
            # The cage is closed (by the grid, or by the CEGAR loop, which says which cells hold it) but
            # soft deformation is open: split the cage's possibly soft-free cells.
            v, why, limit = refine_soft(
                self.obj, self.hand.at(d), base, rb, None if base.verdict["rigid_caging"] == PROVEN else rc.cage_cells
            )
            verdict["soft_deformation"], reasons["soft_deformation"] = v, why
            verdict["grasp"] = conjunction(verdict["rigid_caging"], v)
            limits["soft_deformation"] = limits["grasp"] = Limit(limit) if limit else Limit.CELL_BUDGET
            f = 2.0**rb.max_level
            cells = (base.grid.cell_mm / f, base.grid.cell_deg / f)
        out = {}
        for k in _CAGE_KEYS:
            v = Verdict(verdict[k])
            out[k] = Settled(v, reasons[k], *cells, limited_by=None if v != UNKNOWN else limits[k])
        return out

    #: Whether work done at nearby settings is reused: cage refinements start from the boxes that
    #: decided refinements nearby split, and Eq. 10 is first tried on the pockets found nearby
    #: (:mod:`verify.kinds.polygon.reuse`). Either only aims the work; verdicts stay as sound.
    reuse_nearby = True

    def _warm_start(self, d: float):
        """The boxes decided cage refinements near ``d`` (mm) split (:func:`~verify.kinds.polygon.reuse.warm_start`)."""
        return warm_start(self.memory, d) if self.reuse_nearby else None

    def _settle_uniform(self, d: float, key: str, budget: Budget) -> Settled:
        """Re-check at ``d`` on finer grids.

        First on a sub-window around the latest proven cage (a component closed inside a sub-window is
        closed everywhere), then over the whole window.
        """
        from cspace.grid import BYTES_PER_CELL

        small = dataclasses.replace(
            budget, memory_gb=min(budget.memory_gb, REFINEMENT_MAX_CELLS * BYTES_PER_CELL / 1e9)
        )
        max_refine = max(0, 2 + budget.levels - 6)
        finest = [self.resolution, self.angle_resolution]
        cage_window = self.memory.latest("cage_window")
        if key in _CAGE_KEYS and cage_window is not None:
            x0, x1, y0, y1, t0, t1 = cage_window
            margin = 0.1 * max(x1 - x0, y1 - y0) + self.resolution
            window: tuple = (x0 - margin, x1 + margin, y0 - margin, y1 + margin)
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
        return Settled(
            UNKNOWN,
            "undecided on the finest uniform grid within the memory budget",
            finest[0],
            finest[1],
            Limit.RESOLUTION,
        )

    def _finer(self, d, level, budget, *, window=None, eq10=False):

        f = 2.0**level
        try:
            escape_map = None
            whole = self.memory.get("whole", d)
            if window is not None and whole is not None:
                escape_map = whole[1].q_dist_reach
            return self._grid_check(
                d,
                finer=f,
                memory_gb=budget.memory_gb,
                window=window,
                eq10=eq10 and window is None,
                escape_map=escape_map,
            )
        except (MemoryError, ValueError):
            return None

    #: Fewest cells across the object's smaller side before a warning; an extent (mm) below which lengths
    #: look like metres.
    FEW_CELLS, METRES_MM = 4, 1.0

    @functools.cached_property
    def symmetry_orders(self) -> tuple[int, int]:
        """``(rigid, both)``: the rotational symmetry order of the rigid part alone, and of both parts.

        The check's theta period is ``360 / both`` degrees (:func:`cspace.symmetry.rotational_symmetry`).
        """
        from cspace.symmetry import rotational_symmetry

        return rotational_symmetry(self.obj.rigid), rotational_symmetry(self.obj.rigid, self.obj.soft)

    def object_lines(self) -> list[str]:
        """The object's extent and area (mm) against the cells, what building it assumed, and warnings.

        The reference point is the centre of the rigid part's bounding box for outlines read from files
        (PNG, DXF, CSV), else the shape's own origin. Warns when the object is smaller than
        :data:`FEW_CELLS` cells across, or smaller than :data:`METRES_MM` in both directions (lengths
        that look like metres), or much smaller than the fingers.
        """
        rigid = self.obj.rigid
        x0, y0, x1, y1 = rigid.bounds
        w, h = x1 - x0, y1 - y0
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        where = (
            "the reference point at its bounding box's centre"
            if max(abs(cx), abs(cy)) < 1e-9
            else f"its bounding box's centre at ({cx:.4g}, {cy:.4g}) mm from the reference point"
        )
        import shapely

        # Its thickness: the diameter of the largest disc inside it (an arm of a cross, a ring's wall).
        thick = 2.0 * shapely.maximum_inscribed_circle(rigid, tolerance=max(w, h) * 1e-4).length
        lines = [
            f"object: {w:.4g} x {h:.4g} mm, {rigid.area:.4g} mm^2, {thick:.3g} mm thick ({where}); "
            f"{thick / self.resolution:.3g} cells of {self.resolution:g} mm across its thickness"
        ]
        rigid_order, order = self.symmetry_orders
        period = 360.0 / order
        lines.append(
            (
                f"symmetry: {order}-fold (rigid and soft parts), so theta is checked over {period:g} deg"
                if order == rigid_order and order > 1
                else f"symmetry: the rigid part {rigid_order}-fold, with its soft part {order}-fold, so theta "
                f"is checked over {period:g} deg"
                if order != rigid_order
                else "symmetry: none found, so theta is checked over the whole turn"
            )
            + f" (parts turned by 360/k deg coincide within {SYMMETRY_TOLERANCE_MM * 1000:g} um)"
        )
        lines += [f"note: {n}" for n in self.obj.notes]
        if max(w, h) < self.METRES_MM:
            lines.append(
                f"warning: the object is {w:.3g} x {h:.3g} mm: are its lengths in metres? Every length is in mm"
            )
        sizes = [f.r_rigid for f in self.hand.discs] + [
            max(f.polygon.bounds[2] - f.polygon.bounds[0], f.polygon.bounds[3] - f.polygon.bounds[1])
            for f in self.hand.polygon_fingers
        ]
        if max(w, h) < 0.05 * min(sizes):
            lines.append(
                f"warning: the object ({max(w, h):.3g} mm) is far smaller than the fingers "
                f"({min(sizes):.3g} mm): are the object's and the hand's lengths in the same unit (mm)?"
            )
        if thick < self.FEW_CELLS * self.resolution:
            lines.append(
                f"warning: the object is {thick / self.resolution:.2g} cells thick: verdicts may stay "
                f"unknown at {self.resolution:g} mm cells; give --resolution {thick / 10:.2g} or less"
            )
        return lines

    def summary_lines(self, result: CheckResult) -> list[str]:
        """q_obj, the grid and the volume bounds (text report)."""
        q, g = result.details["q_obj"], result.details["grid"]
        lines = [f"q_obj = ({q['x_mm']:g} mm, {q['y_mm']:g} mm, {q['theta_deg']:g} deg)"]
        lines.append(
            f"grid {' x '.join(map(str, g['shape']))} cells of {g['cell_mm']:g} mm x "
            f"{g['cell_deg']:g} deg, theta period {g['theta_period_deg']:g} deg"
        )
        vol = result.details["volumes"]
        if vol:
            qv, sv = vol["q_component"], vol["soft_ics"]

            def fmt(v):
                return "unbounded" if v is None else f"{v:.1f}"

            lines.append(
                f"volume of q_obj's component: {fmt(qv['lower'])} .. {fmt(qv['upper'])} mm^2 deg; "
                f"C'_free_ICS: {fmt(sv['lower'])} .. {fmt(sv['upper'])} mm^2 deg"
            )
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
    def _plot(
        self, d: float, out: str, *, kind: str = "slice", theta: float | None = None, gif: str | None = None, **options
    ) -> str:
        """Draw the check at ``d`` (mm): a theta slice (``kind="slice"``, theta in degrees) or an escape."""
        from cspace.paths import escape_path
        from verify.kinds.polygon.plots import plot_escape, plot_slice

        if kind not in ("slice", "escape"):
            raise ValueError(f"plot kind must be 'slice' or 'escape', got {kind!r}")
        native = self._grid_check(d)
        if kind == "slice":
            path = plot_slice(
                native,
                self.obj,
                self.hand.at(d),
                out,
                theta_deg=theta,
                title=f"{self.scenario.name}: {self.scenario.parameter} = {d:g} mm",
            )
            return f"slice written to {path}"
        if native.escape_start is None:
            raise ValueError(
                f"no escape to draw at {self.scenario.parameter} = {d:g} mm: rigid caging is "
                f"{native.verdict['rigid_caging']} ({native.reasons['rigid_caging']})"
            )
        configs = escape_path(native.rigid_class, native.grid, native.escape_start)
        path = plot_escape(native, self.obj, self.hand.at(d), configs, out, gif, parameter=self.scenario.parameter)
        return f"escape filmstrip written to {path}" + (f", animation to {gif}" if gif else "")
