"""The four-bar closed loop around two fingers with soft layers: the (x, y, theta, phi) verifier (Eqs. 23-25).

A loop with joints changes shape: its configuration space has the joint angle
``phi`` besides ``(x, y, theta)``. Rigid-part caging holds by topology (the loop
surrounds both fingers); the check (:func:`verify.kinds.four_bar.check.check_loop`)
classifies the surrounding configurations on a 4D grid and refines the
undecided cells; each verdict comes with a witness configuration checked
exactly. The closed form that applies: Eq. 25 (with the erratum of Eq. 24, see
:mod:`conditions.four_bar`). Lengths are mm, angles degrees.
"""

from __future__ import annotations

import functools

from cspace.tolerances import DEFAULT_LOOP_ANGLE_RESOLUTION_DEG, DEFAULT_LOOP_RESOLUTION_MM
from verify.interface import AVAILABLE, LOOP_EDGE_STATES, Capabilities, Verifier, unavailable
from verify.verdicts import PROVEN, REFUTED, UNKNOWN, Budget, CheckResult, Label, Limit, Settled, Verdict, Witness

# The check and its numba kernels (verify.kinds.four_bar.check) are imported where a check runs, so that
# the closed-form questions (``caging-verify conditions``) load neither numba nor scipy.


def _default_levels() -> int:
    """Levels of a check's refinement (``check.DEFAULT_REFINE_LEVELS``)."""
    from verify.kinds.four_bar.check import DEFAULT_REFINE_LEVELS

    return DEFAULT_REFINE_LEVELS


__all__ = ["FourBarVerifier"]

_AXES = ("x_mm", "y_mm", "theta_deg", "phi_deg")


def _witness(proves: str, w: dict | None) -> Witness | None:
    if not w:
        return None
    point = tuple(float(w[a]) for a in _AXES)
    return Witness(
        proves, _AXES, (point,), float(w["rigid_clearance_mm"]), {"soft_clearance_mm": float(w["soft_clearance_mm"])}
    )


class FourBarVerifier(Verifier):
    """Certified verdicts of the four-bar loop around two disc fingers (mm, degrees).

    ``budget.levels`` is the number of levels of splitting undecided cells that
    :meth:`settle` may reach (each halves the cells in all four axes; the check
    uses 3); ``budget.memory_gb`` bounds the grid.
    """

    kind = "four_bar"
    method = "certified cells of (x, y, theta, phi) where the loop surrounds both fingers"
    labels = {
        "rigid_caging": Label("rigid-part caging (topology)", "cage"),
        "soft_deformation": Label("soft-part deformation", "soft"),
        "grasp": Label("caging-based grasp", "grasp"),
    }
    capabilities = Capabilities(
        plot=AVAILABLE,
        robust_grasp=AVAILABLE,
        pose_tolerance=unavailable(
            "the loop has no distinguished pose: its verdicts are about every configuration that surrounds both fingers"
        ),
    )
    interval_argument = (
        "the fingers at every setting of an interval lie between the hand shrunk and the hand grown by "
        "how far they move over it: a free surrounding loop among the grown fingers, and no soft-free one "
        "among the shrunk fingers, hold throughout (and the other way round for refutations)"
    )
    edge_states = LOOP_EDGE_STATES
    default_resolution = DEFAULT_LOOP_RESOLUTION_MM
    default_angle_resolution = DEFAULT_LOOP_ANGLE_RESOLUTION_DEG
    #: Levels a settle may reach beyond the check's, with the default budget (6 levels).
    settle_levels = 8

    def __init__(
        self,
        scenario,
        *,
        resolution: float | None = None,
        angle_resolution: float | None = None,
        budget: Budget | None = None,
    ):
        super().__init__(scenario, resolution=resolution, angle_resolution=angle_resolution, budget=budget)
        self.hand = scenario.hand()
        self._cache: dict = {}  # (d, levels, label) -> check.LoopCheckResult

    @functools.cached_property
    def loop(self):
        """The four-bar loop (:class:`cspace.loops.FourBarLoop`, mm), built on first use."""
        from verify.kinds.four_bar.check import loop_from_scenario

        return loop_from_scenario(self.scenario)

    def _robust_grasp(self, d: float, delta: float, budget: Budget) -> tuple[bool, str]:
        """The grasp at ``d`` (mm) for every change of the fingers within ``delta`` mm.

        Rigid-part caging: a witness free among fingers grown by ``delta`` is free, and winds
        about the fingers alike, after any change within ``delta``. Soft-part deformation: a
        surrounding soft-free configuration after the change is a surrounding soft-free one among
        the nominal fingers shrunk by ``delta``; so ``S ∩ C'_free`` stays empty when it is proven
        empty for the shrunk fingers.
        """
        if delta == 0:
            r = self.check(d, budget)
            return r.verdict["grasp"] == PROVEN, f"grasp {r.verdict['grasp']}"
        try:
            grown, shrunk = self.with_finger_change(delta), self.with_finger_change(-delta)
        except ValueError as exc:
            return False, str(exc)
        rigid = grown.check(d, budget).verdict["rigid_caging"]
        if rigid != PROVEN:
            return False, f"rigid-part caging {rigid} with fingers {delta:.4g} mm thicker"
        soft = shrunk.check(d, budget).verdict["soft_deformation"]
        return soft == PROVEN, (
            f"rigid-part caging proven with fingers {delta:.4g} mm thicker, soft-part "
            f"deformation {soft} with them {delta:.4g} mm thinner"
        )

    def with_hand(self, hand) -> FourBarVerifier:
        """The same loop, cells and budget with another ``hand`` (fixed disc fingers, mm)."""
        other = type(self)(
            self.scenario, resolution=self.resolution, angle_resolution=self.angle_resolution, budget=self.budget
        )
        other.__dict__["loop"] = self.loop
        other.hand = hand
        return other

    def _over_interval(self, lo: float, hi: float, wanted: dict, budget: Budget) -> dict:
        """Verdicts at every ``d`` in ``[lo, hi]`` (mm), between the hands that bound it.

        At every setting each finger disc contains the inner hand's and lies inside the outer
        hand's (:meth:`cspace.hands.Hand.bounding`). A loop that surrounds a finger and is free of
        it surrounds every smaller disc inside it, and is free of them. So: a free surrounding
        configuration among the outer fingers is one at every setting (rigid-part caging proven
        throughout); none among the inner fingers means none at any setting (refuted throughout);
        no soft-free surrounding configuration among the inner fingers means none at any setting
        (soft-part deformation proven throughout); one among the outer fingers is one at every
        setting (refuted throughout). The grasp is the conjunction.
        """
        inner, outer = self.hand.bounding(lo, hi)
        mid = 0.5 * (lo + hi)
        # Which hand decides each verdict's wanted value.
        needs = {
            ("rigid_caging", PROVEN): outer,
            ("rigid_caging", REFUTED): inner,
            ("soft_deformation", PROVEN): inner,
            ("soft_deformation", REFUTED): outer,
        }
        asked: dict = {}
        for key, value in wanted.items():
            parts = [("rigid_caging", value), ("soft_deformation", value)] if key == "grasp" else [(key, value)]
            for part in parts:
                asked.setdefault(part, needs[part])
        decided: dict = {}
        for hand in {id(h): h for h in asked.values() if h is not None}.values():
            keys = tuple(k for (k, _), h in asked.items() if h is hand)
            decided[id(hand)] = self.with_hand(hand)._decide(mid, keys, budget)
        holds = {
            part: decided[id(h)][part[0]]
            for part, h in asked.items()
            if h is not None and decided[id(h)][part[0]][0] == part[1]
        }
        out: dict = {}
        for key, value in wanted.items():
            if key != "grasp":
                if (key, value) in holds:
                    out[key] = (value, f"{holds[key, value][1]}, with the fingers bounding the interval")
                continue
            parts = [p for p in (("rigid_caging", value), ("soft_deformation", value)) if p in holds]
            if (value == PROVEN and len(parts) == 2) or (value == REFUTED and parts):
                out[key] = (value, "; ".join(holds[p][1] for p in parts) + ", with the fingers bounding the interval")
        return out

    def _run(self, d: float, levels: int, memory_gb: float, label: bool):
        key = (round(float(d), 9), levels, label)
        if key not in self._cache:
            from verify.kinds.four_bar.check import check_loop

            r = check_loop(
                self.loop,
                self.hand,
                d,
                resolution=self.resolution,
                angle_resolution=self.angle_resolution,
                memory_budget_gb=memory_gb,
                refine=levels,
                label=label,
            )
            r.code = None if not label else r.code
            self._cache[key] = r
        return self._cache[key]

    def _check(self, d: float, budget: Budget, *, keys=None) -> CheckResult:
        """Certified verdicts at ``d_mn = d`` (mm)."""
        r = self._run(d, _default_levels(), budget.memory_gb, label=keys is None)
        return self._result(r)

    def _result(self, r) -> CheckResult:
        witnesses = {}
        w = _witness(
            "rigid_caging proven: the loop surrounds both fingers clear of the rigid discs",
            r.witnesses.get("rigid_caging"),
        )
        if w is not None:
            witnesses["rigid_caging"] = w
        w = _witness(
            "soft_deformation refuted: a surrounding configuration clear of the soft layers",
            r.witnesses.get("soft_free"),
        )
        if w is not None:
            witnesses["soft_deformation"] = w
        doc = r.to_dict()
        details = {k: doc[k] for k in ("grid", "cells", "components")}
        details["witnesses"] = doc["witnesses"]
        cell_mm = r.grid.cell_mm if r.grid else self.resolution
        cell_deg = r.grid.cell_theta_deg if r.grid else self.angle_resolution
        for refined in r.cells.get("refined", {}).values():
            cell_mm = min(cell_mm, 2 * refined["finest_half_mm"])
            cell_deg = min(cell_deg, 2 * refined["finest_half_deg"])
        return CheckResult(
            scenario=self.scenario.name,
            kind=self.kind,
            parameter=self.scenario.parameter,
            d=r.d,
            verdict={k: Verdict(r.verdict[k]) for k in self.labels},
            reasons=dict(r.reasons),
            seconds=r.seconds,
            resolution={"cell_mm": cell_mm, "cell_deg": cell_deg},
            witnesses=witnesses,
            closed_form=self.closed_form_at(r.d),
            details=details,
            native=r,
            legacy_keys=("grid", "cells", "components"),
        )

    def _settle(self, d: float, key: str, budget: Budget) -> Settled | None:
        """Split the undecided cells more times (up to ``settle_levels`` + ``budget.levels`` - 6 levels)."""
        levels = self.settle_levels + budget.levels - 6
        if levels <= _default_levels():
            return None
        res = self._result(self._run(d, levels, budget.memory_gb, label=False))
        v = res.verdict[key]
        return Settled(
            v,
            res.reasons[key],
            res.resolution["cell_mm"],
            res.resolution["cell_deg"],
            Limit.CELL_BUDGET if v == UNKNOWN else None,
            res.witnesses.get(key),
        )

    def object_lines(self) -> list[str]:
        """The loop's size against the cells (mm), as every command says it."""
        a, t = self.loop.a, self.loop.t
        return [
            f"object: four links of {a:g} mm between joints, {2 * t:g} mm thick; cells of {self.resolution:g} "
            f"mm and {self.angle_resolution:g} deg, {2 * t / self.resolution:.3g} cells across a link"
        ]

    def summary_lines(self, result: CheckResult) -> list[str]:
        """The grid and the cell counts behind a check (text report)."""
        g, c = result.details["grid"], result.details["cells"]
        if g is None:
            return ["no grid: the fingers are too far apart for the loop to surround them"]
        lines = [
            f"grid {' x '.join(map(str, g['shape']))} cells of {g['cell_mm']:g} mm x {g['cell_theta_deg']:g} deg "
            f"x {g['cell_phi_deg']:g} deg (x, y, theta, phi)",
            f"cells: {c['possibly_caged']:,} possibly caged ({c['surely_caged']:,} surely), "
            f"{c['possibly_soft_free']:,} of them possibly soft-free ({c['surely_soft_free']:,} surely)",
        ]
        if result.details["components"]:
            lines.append(
                f"components of the possibly caged cells (4D, theta periodic): {result.details['components']['count']}"
            )
        return lines

    def _plot(self, d: float, out: str, *, kind: str = "slice", **options) -> str:
        """Draw the check's witness configuration around the fingers at ``d`` (mm)."""
        from verify.kinds.four_bar.plots import plot_loop_checks

        r = self._run(d, _default_levels(), self.budget.memory_gb, label=True)
        path = plot_loop_checks([r], self.loop, self.hand, out)
        return f"witness configuration written to {path}"
