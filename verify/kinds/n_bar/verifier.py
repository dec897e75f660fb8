"""Loops of n equal links (n >= 4) and the strap around two fingers: the branch-and-bound verifier.

Verdicts at an opening ``d_mn`` (mm), each with its witness loop checked exactly:

- ``rigid_caging``: proven by a closed loop around both fingers clear of the
  rigid discs (caged by topology), refuted when none exists;
- ``soft_deformation``: proven when no surrounding loop clears the soft discs,
  refuted by a witness that does;
- ``grasp``: both.

Existence and non-existence come from :mod:`cspace.nbar_search` (an explicit
stadium loop, a loop found at another opening or moved to a larger clearance by
:mod:`cspace.nbar_witness`, each evaluated exactly, or the certified
branch-and-bound), and for the strap from the perimeter theorem (see
:mod:`verify.kinds.n_bar.setting`). The verifier's :class:`LoopMemory` keeps the
decided searches and witnesses of every opening it checked, so that a sweep's
bisection reuses them; they also give its bracket hints. The paper names these
loops without conditions; the strap's perimeter bound is our closed form
(:mod:`conditions.strap`). Lengths are mm.
"""

from __future__ import annotations

import math

from cspace.tolerances import SEARCH_SECONDS
from verify.interface import LOOP_EDGE_STATES, Capabilities, Verifier, unavailable
from verify.kinds.n_bar.setting import LoopMemory, check_loop, describe_setting, loop_setting, perimeter_bound
from verify.verdicts import UNKNOWN, Budget, CheckResult, Label, Limit, Settled, Verdict, Witness

__all__ = ["NBarVerifier", "SEARCH_SECONDS", "HINT_SCALE_MM"]

#: Least bracket (mm) the hints of a bisection aim at (:meth:`NBarVerifier.bracket_hints`).
HINT_SCALE_MM = 0.5


def _witness(proves: str, search) -> Witness | None:
    if search.witness is None:
        return None
    joints = [(float(x), float(y)) for x, y in search.witness]
    axes = tuple(f"{c}{i}_mm" for i in range(len(joints)) for c in "xy")
    return Witness(
        proves,
        axes,
        (tuple(v for j in joints for v in j),),
        search.witness_clearance,
        {"configuration": "joint centres of the closed loop, in order"},
    )


class NBarVerifier(Verifier):
    """Certified verdicts of an n-bar loop or the strap around two disc fingers (mm).

    ``budget.boxes`` and ``budget.seconds`` (default :data:`SEARCH_SECONDS`)
    bound each branch-and-bound search; resolutions do not apply.
    """

    kind = "n_bar"
    method = "branch-and-bound over loop configurations"
    labels = {
        "rigid_caging": Label("rigid-part caging", "cage"),
        "soft_deformation": Label("soft-part deformation", "soft"),
        "grasp": Label("caging-based grasp", "grasp"),
    }
    edge_states = LOOP_EDGE_STATES
    default_resolution = 1.0
    default_angle_resolution = 1.0
    capabilities = Capabilities(
        plot=unavailable(
            "a loop changes shape, so it has no (x, y, theta) slice to draw; "
            "`check` and `sweep` report witness configurations"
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
        setting = loop_setting(scenario)
        assert setting is not None  # this verifier is registered for the loop shapes only
        self.setting = setting
        #: Decided searches, witnesses and undecided boxes, reused at other openings (a sweep's bisection).
        self.memory = LoopMemory()

    def _seconds(self, budget: Budget, factor: float = 1.0) -> float:
        return factor * (SEARCH_SECONDS if math.isinf(budget.seconds) else budget.seconds)

    @staticmethod
    def _discs(keys) -> tuple:
        """The searches that decide ``keys`` (None: all verdicts)."""
        if keys is None or "grasp" in keys:
            return ("rigid", "soft")
        return tuple(w for w, k in (("rigid", "rigid_caging"), ("soft", "soft_deformation")) if k in keys)

    def _check(self, d: float, budget: Budget, *, keys=None) -> CheckResult:
        """Certified verdicts at ``d_mn = d`` (mm): the searches of ``keys`` only (the others "not computed")."""
        return self._result(
            check_loop(
                self.setting,
                d,
                time_limit=self._seconds(budget),
                max_boxes=budget.boxes,
                discs=self._discs(keys),
                memory=self.memory,
            )
        )

    def _result(self, res) -> CheckResult:
        witnesses = {}
        w = _witness("rigid_caging proven: a closed loop around both fingers clear of the rigid discs", res.rigid)
        if w is not None:
            witnesses["rigid_caging"] = w
        w = _witness("soft_deformation refuted: a closed loop around both fingers clear of the soft discs", res.soft)
        if w is not None:
            witnesses["soft_deformation"] = w
        details = {
            "object": describe_setting(self.setting),
            "method": "loop branch-and-bound",
            "rigid_search": res.rigid.to_dict(),
            "soft_search": res.soft.to_dict(),
        }
        return CheckResult(
            scenario=self.scenario.name,
            kind=self.kind,
            parameter=self.scenario.parameter,
            d=res.d,
            verdict={k: Verdict(res.verdict[k]) for k in self.labels},
            reasons=dict(res.reasons),
            seconds=res.seconds,
            resolution={"cell_mm": None, "cell_deg": None},
            witnesses=witnesses,
            closed_form=self.closed_form_at(res.d),
            details=details,
            native=res,
            legacy_keys=("method", "rigid_search", "soft_search"),
        )

    def _settle(self, d: float, key: str, budget: Budget) -> Settled:
        """Search on (the check's undecided boxes) up to four times the boxes, three times the seconds."""
        res = self._result(
            check_loop(
                self.setting,
                d,
                time_limit=self._seconds(budget, 3.0),
                max_boxes=4 * budget.boxes,
                discs=self._discs((key,)),
                memory=self.memory,
            )
        )
        v = res.verdict[key]
        return Settled(
            v, res.reasons[key], None, None, Limit.BOX_BUDGET if v == UNKNOWN else None, res.witnesses.get(key)
        )

    def object_lines(self) -> list[str]:
        """The loop's size (mm), as every command says it (its search uses boxes, not cells)."""
        return [f"object: {describe_setting(self.setting)}"]

    def bracket_hints(self, key: str, lo: float, hi: float, tolerance: float) -> list:
        """Two settings around the guessed change (mm): ``0.2 T`` on the witness side, ``0.7 T`` beyond.

        ``T = max(tolerance, HINT_SCALE_MM)``: a refutation closer to the change costs more boxes than a
        sweep's time allows on a small machine; bisection goes on from there. The guess is where
        locally optimized witness loops lose their clearance (:meth:`LoopMemory.transition_guess`);
        the searches there decide, so the guess never enters a verdict. No hints when the ends are not
        both decided by the memory.
        """
        tolerance = max(tolerance, HINT_SCALE_MM)
        discs = {"rigid_caging": ("rigid",), "soft_deformation": ("soft",), "grasp": ("rigid", "soft")}.get(key, ())
        for which in discs:
            guess = self.memory.transition_guess(self.setting, which, lo, hi)
            if guess is None:
                continue
            lo_res = self.memory.decided[(round(lo, 9), which)]
            toward = 1.0 if lo_res.status == "witness" else -1.0  # from the witness side to the refuted side
            # rounded to 1 um, so that the brackets' ends read well; still only guesses
            hints = (round(guess - toward * 0.2 * tolerance, 3), round(guess + toward * 0.7 * tolerance, 3))
            return [h for h in hints if lo < h < hi]
        return []

    def describe(self) -> str:
        """The loop, in mm."""
        return describe_setting(self.setting)

    def summary_lines(self, result: CheckResult) -> list[str]:
        """Boxes the searches used (text report)."""
        return [
            f"boxes: rigid {result.details['rigid_search']['boxes']}, soft {result.details['soft_search']['boxes']}"
        ]

    def known_conditions(self) -> dict:
        """The perimeter bounds (mm): necessary for rigid caging, sufficient for soft deformation."""
        p = self.setting.loop
        return {
            "rigid_caging": {
                "necessary": {
                    "upper": perimeter_bound(p, self.setting.rho_rigid),
                    "upper_inclusive": True,
                    "binding": "perimeter: n a >= 2 d_mn + 2 pi (r_rigid + t)",
                }
            },
            "soft_deformation": {
                "sufficient": {
                    "lower": perimeter_bound(p, self.setting.rho_soft),
                    "lower_inclusive": False,
                    "binding": "perimeter: n a < 2 d_mn + 2 pi (r_soft + t)",
                }
            },
            "notes": ["The paper gives no condition for this loop. Exact ranges: caging-verify sweep."],
        }
