"""The one contract every object kind fills in, and the registry that maps a scenario to its verifier.

A :class:`Verifier` is built from a scenario (:mod:`verify.scenario`) and
answers the same questions for every kind of object:

- :meth:`Verifier.check`: certified verdicts at one hand setting ``d`` (mm),
  as one :class:`~verify.verdicts.CheckResult`;
- :meth:`Verifier.settle`: refine one undecided verdict at ``d`` within a
  :class:`~verify.verdicts.Budget`;
- :meth:`Verifier.closed_form`: the paper's closed form, when it applies to
  this scenario's object, hand and pose (else the reason why not);
- :attr:`Verifier.monotone`: which verdicts are monotone in ``d``; the sweep
  relies on monotonicity only where it is declared.

The sweep (:mod:`verify.sweeps`), the report (:mod:`verify.report`) and the
command line use nothing else. Kinds register themselves by name
(:data:`KINDS`); the modules are imported only when a scenario needs them.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from abc import ABC, abstractmethod
from typing import ClassVar

from verify.verdicts import COMMON_KEYS, Budget, CheckResult, Settled

__all__ = ["Verifier", "KINDS", "verifier_for", "verifier_class"]

#: Object kind -> ``"module:class"`` of its verifier (imported on first use).
KINDS = {
    "polygon": "verify.kinds.polygon:PolygonVerifier",
    "four_bar": "verify.kinds.four_bar:FourBarVerifier",
    "n_bar": "verify.kinds.n_bar:NBarVerifier",
    "string_bodies": "verify.kinds.string_bodies:StringBodiesVerifier",
}


class Verifier(ABC):
    """Certified verdicts of one scenario, for one kind of object (lengths mm, angles degrees).

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    resolution : float, optional
        Cell size of the checks in x and y (or the kind's box size), mm;
        default the scenario's ``[grid]`` table's, then the kind's default.
    angle_resolution : float, optional
        Cell size in theta (and joint angles), degrees; likewise.
    budget : Budget, optional
        Default limits of checks and refinements.
    """

    #: The scenario kind this verifier serves.
    kind: ClassVar[str]
    #: What the verifier is, in a few words (printed in reports).
    method: ClassVar[str]
    #: Human labels of the verdict keys, in the order they are printed; the keys of every result
    #: (a kind may set them per scenario, e.g. one per cross-section).
    labels: dict[str, str]
    #: Verdicts monotone in d: key -> ``"holds below"`` (proven up to a threshold) or ``"holds above"``.
    monotone: dict[str, str] = {}
    #: Verdicts that need every cell of the grid (``check --fast`` leaves them out).
    whole_grid_keys: ClassVar[tuple[str, ...]] = ()
    #: Why ``plot`` has no figure for this kind (None: it has one).
    no_plot: ClassVar[str | None] = None
    #: Default cell sizes, mm and degrees.
    default_resolution: ClassVar[float] = 0.5
    default_angle_resolution: ClassVar[float] = 0.5

    def __init__(self, scenario, *, resolution: float | None = None, angle_resolution: float | None = None,
                 budget: Budget | None = None):
        self.scenario = scenario
        grid = scenario.grid
        self.resolution = _first(resolution, grid.get("resolution"), self.default_resolution)
        self.angle_resolution = _first(angle_resolution, grid.get("angle_resolution"),
                                       self.default_angle_resolution)
        for name, value in (("resolution", self.resolution), ("angle resolution", self.angle_resolution)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
                    or value == float("inf"):
                raise ValueError(f"the {name} must be a finite number > 0 (mm or degrees), got {value!r}")
        memory = _first(grid.get("memory_budget_gb"), None)
        self.budget = budget or (Budget(memory_gb=memory) if memory is not None else Budget())

    # ----------------------------------------------------------------- the contract
    @property
    def verdict_keys(self) -> tuple[str, ...]:
        """The verdicts of every result of this verifier, in print order (always the common three)."""
        keys = tuple(self.labels)
        missing = [k for k in COMMON_KEYS if k not in keys]
        assert not missing, f"{type(self).__name__} lacks the verdicts {missing}"
        return keys

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful hand parameter, mm: 0 for a distance (an opening, a radius, a tip gap).

        Only a hand of explicit fingers (``type = "fingers"``) moves them along
        directions where a negative parameter means something.
        """
        return -math.inf if self.scenario.hand_spec.get("type") == "fingers" else 0.0

    def validate_setting(self, d) -> float:
        """``d`` as a float (mm), or a ValueError naming the parameter and its allowed range."""
        name = self.scenario.parameter
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not math.isfinite(d):
            raise ValueError(f"the hand parameter {name} must be a finite number (mm), got {d!r}")
        if d < self.parameter_minimum:
            raise ValueError(f"the hand parameter {name} is a distance: it must be >= {self.parameter_minimum:g} mm, "
                             f"got {d:g} mm")
        return float(d)

    def check(self, d: float, budget: Budget | None = None, *, keys=None) -> CheckResult:
        """Certified verdicts at hand parameter ``d`` (mm) within ``budget``.

        ``keys``: the verdicts the caller needs (default all); a kind may skip
        the work of the others and report them ``unknown`` ("not computed").
        """
        return self._check(self.validate_setting(d), budget or self.budget, keys=keys)

    def decided_with(self, keys) -> frozenset | None:
        """The verdicts that a check asked for ``keys`` decides as a check asked for them would (None: all).

        A sweep reuses such a check for any of them. Default: ``keys`` themselves.
        """
        return None if keys is None else frozenset(keys)

    def settle(self, d: float, key: str, budget: Budget | None = None) -> Settled | None:
        """Refine verdict ``key`` at ``d`` (mm) where :meth:`check` left it undecided.

        Returns None when this kind has no refinement for ``key`` (the check's
        verdict stands).
        """
        if key not in self.labels:
            raise ValueError(f"unknown verdict {key!r}; this kind has {', '.join(self.labels)}")
        return self._settle(self.validate_setting(d), key, budget or self.budget)

    @abstractmethod
    def _check(self, d: float, budget: Budget, *, keys=None) -> CheckResult:
        """The kind's check at a validated ``d`` (mm)."""

    def _settle(self, d: float, key: str, budget: Budget) -> Settled | None:
        """The kind's refinement at a validated ``d`` (mm); None: no refinement for ``key``."""
        return None

    def exact(self, key: str) -> bool:
        """Whether ``key`` is decided exactly (no grid): its brackets are bisected to 0.001 mm."""
        return False

    def bracket_hints(self, key: str, lo: float, hi: float, tolerance: float) -> list:
        """Settings (mm) in ``(lo, hi)`` to check first when bisecting a change of ``key`` there.

        A guess of where the change lies, from what the kind has computed; the bisection takes any
        decided setting as a bracket end, so hints affect the number of checks only, never a verdict.
        Default: none.
        """
        return []

    def closed_form(self):
        """The paper's closed-form ranges (:class:`conditions.interval.ConditionRanges`) or None.

        None when the scenario names no closed form, or when its closed form was
        not derived for this hand and pose (:meth:`closed_form_note` says why).
        """
        if not self.scenario.closed_form or self.closed_form_note() is not None:
            return None
        return self.scenario.closed_form_ranges()

    def closed_form_note(self) -> str | None:
        """Why the scenario's closed form does not apply here (None when it applies or there is none)."""
        if not self.scenario.closed_form:
            return None
        return self.scenario.closed_form_applicability()

    def closed_form_at(self, d: float) -> dict | None:
        """The closed form's verdicts at ``d`` (mm), as written in a result (None without a closed form)."""
        if not self.scenario.closed_form:
            return None
        note = self.closed_form_note()
        if note is not None:
            return {"applies": False, "reason": note}
        ranges = self.scenario.closed_form_ranges()
        return {"applies": True, "rigid_caging": ranges.rigid_caging.contains(d),
                "soft_deformation": ranges.soft_deformation.contains(d), "grasp": ranges.grasp.contains(d),
                "grasp_range": ranges.grasp.describe(ranges.parameter, digits=3)}

    def closed_form_intervals(self) -> dict:
        """Verdict key -> closed-form :class:`~conditions.interval.Interval` where it is sufficient (mm).

        The sweep compares each with the numeric brackets of that verdict. By
        default the three of :meth:`closed_form` (empty when it does not apply).
        """
        ranges = self.closed_form()
        if ranges is None:
            return {}
        return {k: getattr(ranges, k) for k in COMMON_KEYS}

    def known_conditions(self) -> dict | None:
        """What is known in closed form where the paper gives none (e.g. necessary bounds), or None."""
        return None

    # ----------------------------------------------------------------- beyond the paper
    #: Why this kind has no escape energy under gravity (None: it has one).
    no_energy: ClassVar[str | None] = "the escape energy is computed over (x, y, theta) cells of one rigid part"

    def escape_energy(self, d: float, budget: Budget | None = None):
        """Certified bounds on the escape energy under the scenario's ``[gravity]`` at ``d`` (mm).

        Returns a :class:`verify.energy.EscapeEnergy`. Raises a ValueError when the scenario
        has no ``[gravity]`` table or the kind has no escape energy (:attr:`no_energy` says why).
        """
        d = self.validate_setting(d)
        if self.no_energy is not None:
            raise ValueError(f"the escape energy is not available for {self.scenario.name!r} "
                             f"({self.kind}): {self.no_energy}")
        if self.scenario.gravity is None:
            raise ValueError(f"{self.scenario.source}: scenario {self.scenario.name!r} has no [gravity] table "
                             "(direction or angle, mass in g, com in mm)")
        return self._escape_energy(d, budget or self.budget)

    def _escape_energy(self, d: float, budget: Budget):
        raise NotImplementedError

    #: Why this kind has no certified robustness to a change of the fingers (None: :meth:`robust_grasp` works).
    no_robustness: ClassVar[str | None] = "no argument that the grasp at d holds when the fingers change"
    #: Why this kind has no pose tolerance (None: :meth:`pose_tolerance` works).
    no_pose_tolerance: ClassVar[str | None] = "the object has no distinguished pose q_obj"

    def with_finger_change(self, delta: float) -> Verifier:
        """The same verifier on the same scenario with every finger's radii (rigid and soft) changed by ``delta`` mm.

        Raises a ValueError when the hand has no disc fingers, or a rigid radius would not stay > 0.
        """
        spec = dict(self.scenario.hand_spec)
        if spec.get("swept") is not None:
            raise ValueError(f"the hand of {self.scenario.name!r} sweeps a finger radius: a change of the fingers "
                             "is a change of the swept parameter itself")

        def change(f: dict) -> dict:
            f = dict(f)
            if f["r_rigid"] + delta <= 0:
                raise ValueError(f"fingers of radius {f['r_rigid']:g} mm cannot shrink by {-delta:g} mm")
            f["r_rigid"] = f["r_rigid"] + delta
            if f.get("r_soft") is not None:
                f["r_soft"] = f["r_soft"] + delta
            return f
        kind = spec.get("type")
        if kind in ("two-finger", "three-finger"):
            spec = change(spec)
        elif kind == "fingers":
            spec["finger"] = [change(f) for f in spec["finger"]]
        else:
            raise ValueError(f"the hand of {self.scenario.name!r} ({kind}) has no disc fingers to grow or shrink")
        scenario = dataclasses.replace(self.scenario, hand_spec=spec)
        return type(self)(scenario, resolution=self.resolution, angle_resolution=self.angle_resolution,
                          budget=self.budget)

    @property
    def finger_speed(self) -> float:
        """The largest distance a finger centre moves per mm of the hand parameter (dimensionless)."""
        return max(math.hypot(*f.direction) for f in self.scenario.hand().fingers)

    def robust_grasp(self, d: float, delta: float, budget: Budget | None = None) -> tuple[bool, str]:
        """Whether the grasp at ``d`` is proven to hold for every change of the fingers within ``delta`` mm.

        "Every change": each finger's radii grown or shrunk by up to ``delta``, or its centre
        moved by up to ``delta`` in any direction (a hand position error; with
        :attr:`finger_speed` this covers every setting within ``delta / finger_speed`` of ``d``).
        Returns ``(proven, reason)``; a ValueError when the kind has no such argument
        (:attr:`no_robustness`).
        """
        d = self.validate_setting(d)
        if self.no_robustness is not None:
            raise ValueError(f"finger and d margins are not available for {self.kind}: {self.no_robustness}")
        if not (math.isfinite(delta) and delta >= 0):
            raise ValueError(f"delta must be a finite number >= 0 (mm), got {delta!r}")
        return self._robust_grasp(d, float(delta), budget or self.budget)

    def _robust_grasp(self, d: float, delta: float, budget: Budget) -> tuple[bool, str]:
        raise NotImplementedError

    def pose_tolerance(self, result: CheckResult) -> dict:
        """The largest box of initial poses around q_obj inside q_obj's cage, from a check's cells.

        Returns ``{"xy_mm": a, "theta_deg": b, "reason": ...}``: every pose within ``a`` mm in x and
        in y and ``b`` degrees in theta of q_obj is caged with q_obj (0 when the grasp is not proven).
        A ValueError when the kind has none (:attr:`no_pose_tolerance`).
        """
        if self.no_pose_tolerance is not None:
            raise ValueError(f"the pose tolerance is not available for {self.kind}: {self.no_pose_tolerance}")
        return self._pose_tolerance(result)

    def _pose_tolerance(self, result: CheckResult) -> dict:
        raise NotImplementedError

    def ompl_escape(self, d: float, *, time_limit: float = 5.0, planner: str = "RRTConnect", seed=None):
        """An independent escape search with OMPL at ``d`` (mm); a :class:`verify.ompl_escape.OmplEscape`.

        Needs the optional extra ``[ompl]``; a ValueError for a kind without one (:attr:`no_energy`:
        the search is over the same (x, y, theta) configurations of one rigid part).
        """
        d = self.validate_setting(d)
        if self.no_energy is not None:
            raise ValueError(f"the OMPL escape search is not available for {self.kind}: it plans over the "
                             "(x, y, theta) configurations of one rigid part")
        return self._ompl_escape(d, time_limit=time_limit, planner=planner, seed=seed)

    def _ompl_escape(self, d: float, **options):
        raise NotImplementedError

    def plot(self, d: float, out: str, *, kind: str = "slice", **options) -> str:
        """Draw the check at ``d`` (mm) into ``out``; returns a sentence saying what was written."""
        raise ValueError(f"`plot` is not available for {self.scenario.name!r}: {self.no_plot or self.method}; "
                         "use `check` and `sweep`, which report witness configurations")

    def plot_sweep(self, sweep, out: str) -> None:
        """Draw a sweep (:class:`verify.sweeps.SweepResult`) as a band chart into ``out``."""
        from verify.plots import plot_sweep
        plot_sweep(sweep, out)

    def describe(self) -> str:
        """One line saying what is verified (the object and hand, in mm)."""
        return self.scenario.description

    def summary_lines(self, result: CheckResult) -> list[str]:
        """Kind-specific lines of the text report of a check (the grid, volumes, boxes...)."""
        return []


def _first(*values):
    return next((v for v in values if v is not None), None)


def verifier_class(kind: str) -> type[Verifier]:
    """The verifier class registered for ``kind`` (imported on first use)."""
    target = KINDS.get(kind)
    if target is None:
        raise ValueError(f"no verifier for object kind {kind!r}; known: {', '.join(KINDS)}")
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def verifier_for(scenario, *, for_sweep: bool = False, **options) -> Verifier:
    """The verifier of ``scenario``'s kind, built with ``options`` (see :class:`Verifier`).

    With ``for_sweep``, cell sizes not given default to the scenario's ``[sweep]``
    table (the rows of a sweep may be coarser than a single check's grid).
    """
    if for_sweep:
        for key in ("resolution", "angle_resolution"):
            if options.get(key) is None:
                options[key] = scenario.sweep.get(key)
    return verifier_class(scenario.kind)(scenario, **options)
