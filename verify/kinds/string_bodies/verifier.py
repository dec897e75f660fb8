"""Bodies on a string held by a parallel gripper: the jaw-window verifier (Eqs. 26-40).

The bodies (two cuboids, cylinders or spheres) hang on a string between the
gripper's jaws; a body escapes when one of its cross-sections passes the jaw
window (:mod:`cspace.jaws`), the string when it passes the tip gap. Verdicts at
one tip gap ``d_tip`` (mm), each proven by certified boxes of poses or refuted
by a pose checked exactly:

``body_held`` (Eqs. 27-36), one per cross-section (``body_held[<section>]``) and all together;
``string_caged`` (Eq. 26); ``rigid_caging`` (Eq. 37): both; ``soft_deformation``
(Eq. 38): the string cannot sit between the soft parts; ``grasp`` (Eqs. 39-40).

Every verdict is monotone in ``d_tip``: the window and the gaps only grow
with it, so each holds below a threshold and fails above it. The closed forms
that apply: the paper's cuboids (Eqs. 26-40) and ours for cylinders and spheres
(:mod:`conditions.round_bodies`). Lengths are mm, angles degrees.
"""

from __future__ import annotations

import math

from conditions.interval import Interval
from conditions.round_bodies import closed_form_body_bound
from cspace.tolerances import DEFAULT_DEPTH, DEFAULT_STRING_ANGLE_RESOLUTION_DEG, DEFAULT_STRING_RESOLUTION_MM
from verify.interface import Capabilities, Verifier, unavailable
from verify.kinds.string_bodies.check import check_string_bodies, passage_reason, string_bodies_model
from verify.verdicts import PROVEN, REFUTED, UNKNOWN, Budget, CheckResult, Label, Limit, Settled, Verdict, Witness

__all__ = ["StringBodiesVerifier"]

_AXES = ("x_mm", "y_mm", "theta_deg")


class StringBodiesVerifier(Verifier):
    """Certified verdicts of bodies on a string in a parallel gripper (mm, degrees).

    ``resolution`` and ``angle_resolution`` are the coarse boxes of poses (default
    1 mm and 2 degrees); a check halves an undecided box up to 12 times, a
    settle up to ``12 + budget.levels - 2`` times.
    """

    kind = "string_bodies"
    method = "certified boxes of poses of each cross-section in the jaw window"
    interval_argument = (
        "every verdict is monotone in d_tip (the window and the gaps only grow with it): proven at a "
        "setting, it holds at every smaller one; refuted, at every larger one"
    )
    #: Jaws that touch (d_tip = 0) hold everything; jaws wide apart hold nothing.
    edge_states = {
        "low": {"rigid_caging": PROVEN, "soft_deformation": PROVEN, "grasp": PROVEN},
        "high": {"rigid_caging": REFUTED, "soft_deformation": REFUTED, "grasp": REFUTED},
    }
    default_resolution = DEFAULT_STRING_RESOLUTION_MM
    default_angle_resolution = DEFAULT_STRING_ANGLE_RESOLUTION_DEG
    capabilities = Capabilities(
        plot=unavailable(
            "bodies on a string pass the jaw window, not an (x, y, theta) plane "
            "(`sweep --plot` draws thresholds); `check` and `sweep` report "
            "witness configurations"
        )
    )

    def __init__(
        self,
        scenario,
        *,
        resolution: float | None = None,
        angle_resolution: float | None = None,
        budget: Budget | None = None,
    ):
        super().__init__(scenario, resolution=resolution, angle_resolution=angle_resolution, budget=budget)
        self.model = string_bodies_model(scenario)
        sections = {
            f"body_held[{s.name}]": Label(f"  {s.name} held", f"b{n + 1}") for n, s in enumerate(self.model.sections)
        }
        self.labels = {
            **sections,
            "body_held": Label("body held (Eqs. 27-36)", "body"),
            "string_caged": Label("string caged (Eq. 26)", "string"),
            "rigid_caging": Label("rigid-part caging (Eq. 37)", "cage"),
            "soft_deformation": Label("soft-part deformation (Eq. 38)", "soft"),
            "grasp": Label("caging-based grasp", "grasp"),
        }
        self.monotone = {k: "holds below" for k in self.labels}

    def _check(self, d: float, budget: Budget, *, keys=None, depth: int = DEFAULT_DEPTH) -> CheckResult:
        """Certified verdicts at ``d_tip = d`` (mm, >= 0)."""
        r = check_string_bodies(
            self.model, d, resolution=self.resolution, angle_resolution=self.angle_resolution, max_depth=depth
        )
        verdict = {f"body_held[{s.section.name}]": _held(s) for s in r.sections}
        verdict.update({k: Verdict(v) for k, v in r.verdict.items()})
        reasons = {f"body_held[{s.section.name}]": passage_reason(s, s.section.name) for s in r.sections}
        reasons.update(r.reasons)
        witnesses = {}
        for s in r.sections:
            if s.witness is not None:
                witnesses[f"body_held[{s.section.name}]"] = Witness(
                    f"body_held[{s.section.name}] refuted: the cross-section fits through the jaw window",
                    _AXES,
                    (tuple(float(v) for v in s.witness),),
                    s.witness_margin_mm,
                )
        doc = r.to_dict()
        details = {k: doc[k] for k in ("sections", "string", "soft", "grid")}
        return CheckResult(
            scenario=self.scenario.name,
            kind=self.kind,
            parameter=self.scenario.parameter,
            d=r.d,
            verdict=verdict,
            reasons=reasons,
            seconds=r.seconds,
            resolution={
                "cell_mm": min(s.finest_mm for s in r.sections),
                "cell_deg": min(s.finest_deg for s in r.sections),
            },
            witnesses=witnesses,
            closed_form=self.closed_form_at(r.d),
            details=details,
            native=r,
            legacy_keys=("sections", "string", "soft", "grid"),
        )

    def _settle(self, d: float, key: str, budget: Budget) -> Settled:
        """Halve undecided boxes more times (``12 + budget.levels - 2``)."""
        depth = DEFAULT_DEPTH + budget.levels - 2
        if depth <= DEFAULT_DEPTH:
            return Settled(UNKNOWN, "no deeper boxes in the budget", limited_by=Limit.CELL_BUDGET)
        res = self._check(d, budget, depth=depth)
        v = res.verdict[key]
        return Settled(
            v,
            res.reasons[key],
            res.resolution["cell_mm"],
            res.resolution["cell_deg"],
            Limit.CELL_BUDGET if v == UNKNOWN else None,
            res.witnesses.get(key),
        )

    def describe(self) -> str:
        """The bodies and the jaw window (mm)."""
        m = self.model
        return f"{m.body}; jaw window L = {m.L:g} mm, T = {m.T:g} mm"

    def summary_lines(self, result: CheckResult) -> list[str]:
        """The window and the search's boxes (text report)."""
        m, d, g = self.model, result.d, result.details["grid"]
        return [
            f"jaw window: box {2 * m.T + d:g} x {m.L:g} mm, tip gap {d:g} mm; boxes of {g['cell_mm']:g} mm x "
            f"{g['cell_deg']:g} deg halved up to {g['max_depth']} times"
        ]

    def closed_form_intervals(self) -> dict:
        """The three of the closed form and the body's own bound (Eqs. 27-36, or ours for round bodies), mm."""
        intervals = super().closed_form_intervals()
        if intervals:
            bound, binding = closed_form_body_bound(self.scenario.closed_form_parameters())
            if math.isfinite(bound) and bound > 0:
                intervals["body_held"] = Interval.below(bound, binding)
        return intervals

    def object_lines(self) -> list[str]:
        """The bodies' cross-sections (mm) against the boxes of poses, as every command says it."""
        parts = [
            f"{s.name} {s.width:g} x {s.height:g} mm" if s.kind == "rectangle" else f"{s.name} D = {s.width:g} mm"
            for s in self.model.sections
        ]
        return [
            f"object: cross-sections {', '.join(parts)}; coarse boxes of {self.resolution:g} mm and "
            f"{self.angle_resolution:g} deg"
        ]

    def plot_sweep(self, sweep, out: str) -> None:
        """Draw the thresholds of a sweep (mm) into ``out``."""
        from verify.kinds.string_bodies.plots import plot_string_sweep

        plot_string_sweep(sweep, out)


def _held(passage) -> Verdict:
    from cspace.jaws import NEVER, PASSES

    return {NEVER: Verdict.PROVEN, PASSES: Verdict.REFUTED}.get(passage.verdict, Verdict.UNKNOWN)
