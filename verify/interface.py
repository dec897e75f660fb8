"""The one contract every object kind fills in, with the optional capabilities it declares.

A :class:`Verifier` is built from a scenario (:mod:`verify.scenario`) and
answers the same questions for every kind of object:

- :meth:`Verifier.check`: certified verdicts at one hand setting ``d`` (mm),
  as one :class:`~verify.verdicts.CheckResult` whose ``grasp`` the base derives
  from ``rigid_caging`` and ``soft_deformation`` (a kind never computes it);
- :meth:`Verifier.settle`: refine one undecided verdict at ``d`` within a
  :class:`~verify.verdicts.Budget`;
- :meth:`Verifier.closed_form`: the paper's closed form, when it applies to
  this scenario's object, hand and pose (else the reason why not);
- :attr:`Verifier.monotone`: which verdicts are monotone in ``d``; the sweep
  relies on monotonicity only where it is declared.

Beyond these, a kind declares in :attr:`Verifier.capabilities` which optional
questions it answers (a figure of one setting, the escape energy under gravity,
the finger and d margins, the pose tolerance, an OMPL escape search); each is
either available or carries the reason it is not, and the base refuses the
question with that reason (:class:`CapabilityError`). A new kind fills in
``kind``, ``method``, ``labels``, ``capabilities``, ``_check`` and, where it
refines, ``_settle``; the hooks of the capabilities it declares available.

The sweep (:mod:`verify.sweeps`), the report (:mod:`verify.report`), the design
command, the study and the command line use nothing else; the kinds are found
through the registry (:mod:`verify.kinds`).
"""

from __future__ import annotations

import math
import numbers
from abc import ABC, abstractmethod
from dataclasses import dataclass, fields
from typing import ClassVar

from cspace.errors import CagingError
from cspace.tolerances import DEFAULT_ANGLE_RESOLUTION_DEG, DEFAULT_RESOLUTION_MM
from verify.kinds import verifier_class
from verify.verdicts import (
    COMMON_KEYS,
    PROVEN,
    REFUTED,
    UNKNOWN,
    Budget,
    CheckResult,
    Label,
    Settled,
    Verdict,
    conjunction,
)

__all__ = [
    "Verifier",
    "Capability",
    "Capabilities",
    "CapabilityError",
    "AVAILABLE",
    "unavailable",
    "verifier_for",
    "verifier_class",
    "grasp_reason",
    "LOOP_EDGE_STATES",
]


#: The verdicts beyond a sweep's ends for a closed loop around two fingers (the four-bar and the n-link
#: loops, :attr:`Verifier.edge_states`): fingers close together, the loop surrounds them slack (caged,
#: not held); far apart, it cannot surround them (no cage; no surrounding pose is soft-free, trivially).
LOOP_EDGE_STATES: dict[str, dict[str, Verdict]] = {
    "low": {"rigid_caging": PROVEN, "soft_deformation": REFUTED, "grasp": REFUTED},
    "high": {"rigid_caging": REFUTED, "soft_deformation": PROVEN, "grasp": REFUTED},
}


class CapabilityError(CagingError, ValueError):
    """A question this kind of object does not answer (the message says why)."""


@dataclass(frozen=True)
class Capability:
    """One optional capability of a kind: available (``reason`` None) or the reason it is not.

    >>> bool(AVAILABLE), bool(unavailable("a loop has no pose")), unavailable("a loop has no pose").reason
    (True, False, 'a loop has no pose')
    """

    reason: str | None = None

    @property
    def available(self) -> bool:
        """Whether the kind answers this question."""
        return self.reason is None

    def __bool__(self) -> bool:
        return self.available


#: A capability the kind has.
AVAILABLE = Capability()


def unavailable(reason: str) -> Capability:
    """A capability the kind lacks, with the one-line ``reason`` printed when it is asked for."""
    return Capability(reason)


@dataclass(frozen=True)
class Capabilities:
    """What a kind answers beyond :meth:`Verifier.check` and :meth:`Verifier.settle`.

    Each field is a :class:`Capability`: available, or the reason it is not.

    Attributes
    ----------
    plot : Capability
        A figure of one setting (:meth:`Verifier.plot`: a slice, an escape, witnesses).
    escape_energy : Capability
        Certified bounds on the escape energy under gravity (:meth:`Verifier.escape_energy`).
    robust_grasp : Capability
        The grasp proven for every change of the fingers within a distance
        (:meth:`Verifier.robust_grasp`: the finger and d margins of ``design``).
    pose_tolerance : Capability
        The box of initial poses around q_obj caged with it (:meth:`Verifier.pose_tolerance`).
    ompl_escape : Capability
        An independent escape search with OMPL (:meth:`Verifier.ompl_escape`).
    """

    plot: Capability = unavailable("this kind has no figure of one setting; `check` and `sweep` report witnesses")
    escape_energy: Capability = unavailable("the escape energy is computed over (x, y, theta) cells of one rigid part")
    robust_grasp: Capability = unavailable("no argument that the grasp at d holds when the fingers change")
    pose_tolerance: Capability = unavailable("the object has no distinguished pose q_obj")
    ompl_escape: Capability = unavailable(
        "the OMPL search plans over the (x, y, theta) configurations of one rigid part"
    )

    def available(self) -> tuple[str, ...]:
        """The names of the available capabilities."""
        return tuple(f.name for f in fields(self) if getattr(self, f.name))


#: Capability -> the hook a kind declaring it available overrides.
_HOOKS = {
    "plot": "_plot",
    "escape_energy": "_escape_energy",
    "robust_grasp": "_robust_grasp",
    "pose_tolerance": "_pose_tolerance",
    "ompl_escape": "_ompl_escape",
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

    #: The scenario kind this verifier serves (its name in :data:`verify.kinds.KINDS`).
    kind: ClassVar[str]
    #: What the verifier is, in a few words (printed in reports).
    method: ClassVar[str]
    #: The verdict keys with their labels (:class:`~verify.verdicts.Label`: text and short column name),
    #: in the order they are printed; the keys of every result (a kind may set them per scenario).
    labels: dict[str, Label]
    #: The optional questions this kind answers, each available or the reason it is not.
    capabilities: ClassVar[Capabilities] = Capabilities()
    #: Verdicts monotone in d: key -> ``"holds below"`` (proven up to a threshold) or ``"holds above"``.
    monotone: dict[str, str] = {}
    #: How the kind proves a verdict at every setting of an interval (:meth:`over_interval`), in
    #: words for the reports; None where it proves verdicts only at the settings it checks.
    interval_argument: ClassVar[str | None] = None
    #: The verdicts that hold beyond each end of a sweep (``"low"``, ``"high"``): a default sweep adds
    #: rows at an end until its verdicts there are these. Default: no cage, soft-part deformation or grasp.
    edge_states: ClassVar[dict[str, dict[str, Verdict]]] = {
        side: {"rigid_caging": REFUTED, "soft_deformation": REFUTED, "grasp": REFUTED} for side in ("low", "high")
    }
    #: Verdicts proven at checked settings only even where the kind has an interval argument: key -> why.
    points_only: ClassVar[dict[str, str]] = {}
    #: Verdicts that need every cell of the grid (``check --fast`` leaves them out).
    whole_grid_keys: ClassVar[tuple[str, ...]] = ()
    #: Verdicts a design study brackets (``[study] brackets`` names them as ``<key>_lower`` / ``_upper``).
    study_brackets: ClassVar[tuple[str, ...]] = (
        "rigid_caging_lower",
        "rigid_caging_upper",
        "soft_deformation_lower",
        "soft_deformation_upper",
        "grasp_lower",
        "grasp_upper",
    )
    #: Whether the kind takes ``adaptive=False`` (settle on finer uniform grids instead of splitting cells).
    takes_adaptive: ClassVar[bool] = False
    #: Default cell sizes, mm and degrees.
    default_resolution: ClassVar[float] = DEFAULT_RESOLUTION_MM
    default_angle_resolution: ClassVar[float] = DEFAULT_ANGLE_RESOLUTION_DEG

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # A capability declared available has its hook; one declared unavailable keeps the base's.
        for name, hook in _HOOKS.items():
            has = getattr(cls, hook) is not getattr(Verifier, hook)
            if getattr(cls.capabilities, name).available and not has:
                raise TypeError(f"{cls.__name__} declares {name} available but does not define {hook}")

    def __init__(
        self,
        scenario,
        *,
        resolution: float | None = None,
        angle_resolution: float | None = None,
        budget: Budget | None = None,
    ):
        self.scenario = scenario
        grid = scenario.grid
        self.resolution = _first(resolution, grid.get("resolution"), self.default_resolution)
        self.angle_resolution = _first(angle_resolution, grid.get("angle_resolution"), self.default_angle_resolution)
        for name, value, lo, hi, unit in (
            ("resolution", self.resolution, 1e-3, 1e3, "mm"),
            ("angle resolution", self.angle_resolution, 1e-3, 90.0, "degrees"),
        ):
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not lo <= float(value) <= hi:
                raise ValueError(f"the {name} must be a number from {lo:g} to {hi:g} {unit}, got {value!r}")
        memory = _first(grid.get("memory_budget_gb"), None)
        self.budget = budget or (Budget(memory_gb=memory) if memory is not None else Budget())

    def rebuilt(self, scenario) -> Verifier:
        """A verifier of the same kind, cell sizes and budget on another ``scenario`` (a changed hand, say)."""
        return type(self)(
            scenario, resolution=self.resolution, angle_resolution=self.angle_resolution, budget=self.budget
        )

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
        """The least meaningful hand parameter, mm (the scenario's hand says: 0 for a distance)."""
        return self.scenario.parameter_minimum

    def validate_setting(self, d) -> float:
        """``d`` as a float (mm), or a ValueError naming the parameter and its allowed range.

        A number of any real type is taken (numpy scalars too), not a bool. A fixed hand (``[hand]
        setting``, or fingers that do not move) is verified at its own setting only: another ``d`` is
        refused, so that the setting printed is always the setting verified.
        """
        name = self.scenario.parameter
        if (
            isinstance(d, bool)
            or type(d).__name__ == "bool_"
            or not isinstance(d, numbers.Real)
            or not math.isfinite(d)
        ):
            raise ValueError(f"the hand parameter {name} must be a finite number (mm), got {d!r}")
        d = float(d)
        if d < self.parameter_minimum:
            raise ValueError(
                f"the hand parameter {name} is a distance: it must be >= {self.parameter_minimum:g} mm, got {d:g} mm"
            )
        fixed = self.scenario.fixed_setting
        if fixed is not None and d != fixed:
            raise ValueError(
                f"{self.scenario.source}: the hand of {self.scenario.name!r} is fixed at {name} = "
                f"{fixed:g} mm ([hand] setting, or fingers that do not move), so {name} = {d:g} mm "
                "cannot be verified: give no setting (it is the hand's own), or remove `setting` from "
                "[hand] to move the fingers"
            )
        return d

    def check(self, d: float, budget: Budget | None = None, *, keys=None) -> CheckResult:
        """Certified verdicts at hand parameter ``d`` (mm) within ``budget``.

        ``keys``: the verdicts the caller needs (default all); a kind may skip
        the work of the others and report them ``unknown`` ("not computed").
        The grasp is derived here, from the two conditions the kind decided.
        """
        result = self._check(self.validate_setting(d), budget or self.budget, keys=keys)
        result.verdict["grasp"] = conjunction(result.verdict["rigid_caging"], result.verdict["soft_deformation"])
        result.reasons["grasp"] = grasp_reason(result.verdict, result.reasons)
        return result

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

    # ----------------------------------------------------------------- intervals of settings
    def over_interval(self, lo: float, hi: float, wanted: dict, budget: Budget | None = None) -> dict:
        """Which of the ``wanted`` verdicts hold at every setting ``d`` in ``[lo, hi]`` (mm), by a proof.

        ``wanted`` maps a verdict key to ``PROVEN`` or ``REFUTED``: what to establish over the whole
        interval. Returns key -> ``(verdict, reason)``: the wanted verdict where the kind's argument
        (:attr:`interval_argument`) establishes it for every setting of the interval, else
        ``UNKNOWN`` with why not. A verdict the kind declares monotone (:attr:`monotone`) is
        decided at the interval's end where it changes last; a point interval (``lo == hi``) is
        one check, settled where it is undecided.
        """
        lo, hi = self.validate_setting(lo), self.validate_setting(hi)
        if hi < lo:
            raise ValueError(f"the interval's ends must be lo <= hi (mm), got [{lo:g}, {hi:g}]")
        for key, verdict in wanted.items():
            if key not in self.labels:
                raise ValueError(f"unknown verdict {key!r}; this kind has {', '.join(self.labels)}")
            if verdict not in (PROVEN, REFUTED):
                raise ValueError(f"a verdict over an interval is proven or refuted, got {verdict!r} for {key!r}")
        budget = budget or self.budget
        out = {k: (UNKNOWN, f"no argument of this kind that {k} holds between settings") for k in wanted}
        if lo == hi:
            for key, (v, why) in self._decide(lo, tuple(wanted), budget).items():
                out[key] = (v, why) if v == wanted[key] else (UNKNOWN, why)
            return out
        rest = {}
        for key, verdict in wanted.items():
            side = self.monotone.get(key)
            if side is None:
                rest[key] = verdict
                continue
            # "holds below": holding at d implies holding below d, failing implies failing above.
            end = hi if (side == "holds below") == (verdict == PROVEN) else lo
            v, why = self._decide(end, (key,), budget)[key]
            out[key] = (
                (v, f"{why} at {end:g} mm, and the verdict is monotone ({side} its threshold)")
                if v == verdict
                else (UNKNOWN, f"{key} is {v} at {end:g} mm")
            )
        if rest:
            out.update(self._over_interval(lo, hi, rest, budget))
        return out

    def _decide(self, d: float, keys: tuple, budget: Budget) -> dict:
        """The verdicts ``keys`` at ``d`` (mm), key -> ``(verdict, reason)``: one check, each undecided one settled."""
        r = self.check(d, budget, keys=keys)
        out = {}
        for key in keys:
            v, why = r.verdict[key], r.reasons[key]
            if v not in (PROVEN, REFUTED):
                s = self.settle(d, key, budget)
                if s is not None and s.verdict in (PROVEN, REFUTED):
                    v, why = s.verdict, s.reason
            out[key] = (v, why)
        return out

    def _over_interval(self, lo: float, hi: float, wanted: dict, budget: Budget) -> dict:
        """The kind's argument for the non-monotone ``wanted`` verdicts over ``[lo, hi]``, ``lo < hi`` (mm).

        Returns key -> ``(verdict, reason)`` for the keys it decides; default none (the kind has no
        argument between settings, and :attr:`interval_argument` is None).
        """
        return {}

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

    # ----------------------------------------------------------------- closed forms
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
        return {
            "applies": True,
            "rigid_caging": ranges.rigid_caging.contains(d),
            "soft_deformation": ranges.soft_deformation.contains(d),
            "grasp": ranges.grasp.contains(d),
            "grasp_range": ranges.grasp.describe(ranges.parameter, digits=3),
        }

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

    # ----------------------------------------------------------------- capabilities
    def _require(self, name: str, question: str) -> None:
        """Raise :class:`CapabilityError` ("``question`` not available ...: reason") unless ``name`` is available."""
        capability = getattr(self.capabilities, name)
        if not capability.available:
            raise CapabilityError(
                f"{question} not available for {self.scenario.name!r} ({self.kind}): {capability.reason}"
            )

    def escape_energy(self, d: float, budget: Budget | None = None, **options):
        """Certified bounds on the escape energy under the scenario's ``[gravity]`` at ``d`` (mm).

        Returns a :class:`verify.energy.EscapeEnergy`. Raises a :class:`CapabilityError` when the kind
        has no escape energy, a ValueError when the scenario has no ``[gravity]`` table. ``options`` go
        to the kind (the polygon kind: ``limits``, a :class:`cspace.energy.EnergyLimits`, or None).
        """
        d = self.validate_setting(d)
        self._require("escape_energy", "the escape energy is")
        if self.scenario.gravity is None:
            raise ValueError(
                f"{self.scenario.source}: scenario {self.scenario.name!r} has no [gravity] table "
                "(direction or angle, mass in g, com in mm)"
            )
        return self._escape_energy(d, budget or self.budget, **options)

    def with_finger_change(self, delta: float) -> Verifier:
        """The same verifier with every finger's radii (rigid and soft) changed by ``delta`` mm.

        Raises a ValueError when the hand has no disc fingers, or a rigid radius would not stay > 0.
        """
        return self.rebuilt(self.scenario.with_finger_change(delta))

    @property
    def finger_speed(self) -> float:
        """The largest distance a point of a finger moves per mm of the hand parameter (dimensionless)."""
        return self.scenario.hand().speed

    def robust_grasp(self, d: float, delta: float, budget: Budget | None = None) -> tuple[bool, str]:
        """Whether the grasp at ``d`` is proven to hold for every change of the fingers within ``delta`` mm.

        "Every change": each finger's radii grown or shrunk by up to ``delta``, or its centre
        moved by up to ``delta`` in any direction (a hand position error; with
        :attr:`finger_speed` this covers every setting within ``delta / finger_speed`` of ``d``).
        Returns ``(proven, reason)``; a :class:`CapabilityError` when the kind has no such argument.
        """
        d = self.validate_setting(d)
        self._require("robust_grasp", "finger and d margins are")
        if not (math.isfinite(delta) and delta >= 0):
            raise ValueError(f"delta must be a finite number >= 0 (mm), got {delta!r}")
        return self._robust_grasp(d, float(delta), budget or self.budget)

    def pose_tolerance(self, result: CheckResult) -> dict:
        """The largest box of initial poses around q_obj inside q_obj's cage, from a check's cells.

        Returns ``{"xy_mm": a, "theta_deg": b, "reason": ...}``: every pose within ``a`` mm in x and
        in y and ``b`` degrees in theta of q_obj is caged with q_obj (0 when the grasp is not proven).
        A :class:`CapabilityError` when the kind has none.
        """
        self._require("pose_tolerance", "the pose tolerance is")
        return self._pose_tolerance(result)

    def ompl_escape(
        self, d: float, *, time_limit: float = 5.0, planner: str = "RRTConnect", seed=None, plot: str | None = None
    ):
        """An independent escape search with OMPL at ``d`` (mm) and ``time_limit`` s.

        Needs the optional extra ``[ompl]``; a :class:`CapabilityError` for a kind without one. With
        ``plot`` (a figure path), an escape found is drawn there.
        """
        d = self.validate_setting(d)
        self._require("ompl_escape", "the OMPL escape search is")
        return self._ompl_escape(d, time_limit=time_limit, planner=planner, seed=seed, plot=plot)

    def plot(self, d: float, out: str, *, kind: str = "slice", **options) -> str:
        """Draw the check at ``d`` (mm) into ``out``; returns a sentence saying what was written."""
        self._require("plot", "`plot` is")
        return self._plot(self.validate_setting(d), out, kind=kind, **options)

    def plot_sweep(self, sweep, out: str) -> None:
        """Draw a sweep (:class:`verify.sweeps.SweepResult`) as a band chart into ``out``."""
        from verify.figures import plot_sweep

        plot_sweep(sweep, out)

    # The hooks of the capabilities: a kind that declares one available overrides its hook.
    def _escape_energy(self, d: float, budget: Budget, **options):
        raise CapabilityError(self.capabilities.escape_energy.reason)

    def _robust_grasp(self, d: float, delta: float, budget: Budget) -> tuple[bool, str]:
        raise CapabilityError(self.capabilities.robust_grasp.reason)

    def _pose_tolerance(self, result: CheckResult) -> dict:
        raise CapabilityError(self.capabilities.pose_tolerance.reason)

    def _ompl_escape(self, d: float, **options):
        raise CapabilityError(self.capabilities.ompl_escape.reason)

    def _plot(self, d: float, out: str, *, kind: str, **options) -> str:
        raise CapabilityError(self.capabilities.plot.reason)

    # ----------------------------------------------------------------- text
    def describe(self) -> str:
        """One line saying what is verified (the object and hand, in mm)."""
        return self.scenario.description

    def summary_lines(self, result: CheckResult) -> list[str]:
        """Kind-specific lines of the text report of a check (the grid, volumes, boxes...)."""
        return []

    def object_lines(self) -> list[str]:
        """What every command says of the object before its verdicts: its size against the cells, notes, warnings.

        Default none; a kind whose object has a size in the cells' terms says it (lines of text, mm).
        """
        return []


def grasp_reason(verdict: dict, reasons: dict) -> str:
    """Why the grasp (both conditions) has its verdict: the condition that decides it, with its reason.

    >>> grasp_reason({"rigid_caging": "proven", "soft_deformation": "refuted"}, {"soft_deformation": "a pocket"})
    'soft-part deformation refuted: a pocket'
    """
    names = {"rigid_caging": "rigid-part caging", "soft_deformation": "soft-part deformation"}
    for value in ("refuted", "unknown"):
        failing = [k for k in names if verdict[k] == value]
        if len(failing) == 2 and reasons.get(failing[0]) == reasons.get(failing[1]):
            failing = failing[:1]
            names = {failing[0]: "rigid-part caging and soft-part deformation"}
        if failing:
            return "; ".join(f"{names[k]} {value}: {reasons.get(k, '')}".rstrip(": ") for k in failing)
    return "rigid-part caging and soft-part deformation both proven"


def _first(*values):
    return next((v for v in values if v is not None), None)


def verifier_for(scenario, *, for_sweep: bool = False, **options) -> Verifier:
    """The verifier of ``scenario``'s kind, built with ``options`` (see :class:`Verifier`).

    With ``for_sweep``, cell sizes not given default to the scenario's ``[sweep]``
    table (the rows of a sweep may be coarser than a single check's grid).
    """
    if for_sweep:
        for key in ("resolution", "angle_resolution"):
            if options.get(key) is None:
                options[key] = scenario.sweep.get(key)
    cls = verifier_class(scenario.kind)
    if not cls.takes_adaptive and "adaptive" in options:
        if not options.pop("adaptive"):
            raise ValueError(
                f"uniform refinement (--no-adaptive) is for polygon objects; {scenario.name!r} is {scenario.kind}"
            )
    return cls(scenario, **options)
