"""A verifier whose truth is a formula: tests of the sweep and the report that need no geometry."""

from verify.interface import Verifier
from verify.verdicts import PROVEN, REFUTED, UNKNOWN, CheckResult, Settled, Verdict


class ToyVerifier(Verifier):
    """Every verdict is ``truth(d)``; ``undecided(d)`` makes the check (and ``settled(d)`` the settle) unknown."""

    kind = "toy"
    method = "a formula"
    labels = {"rigid_caging": "rigid", "soft_deformation": "soft", "grasp": "grasp"}

    def __init__(self, scenario, *, truth, undecided=lambda d: False, settled=lambda d: False, monotone=False):
        super().__init__(scenario)
        self.truth, self.undecided, self.settled_ok = truth, undecided, settled
        self.monotone = {k: "holds below" for k in self.labels} if monotone else {}
        self.calls = []

    def _verdict(self, d, known) -> Verdict:
        if not known:
            return UNKNOWN
        return PROVEN if self.truth(d) else REFUTED

    def _check(self, d, budget, *, keys=None):
        self.calls.append(("check", d))
        v = self._verdict(d, not self.undecided(d))
        return CheckResult(
            "toy",
            self.kind,
            "d",
            d,
            {k: v for k in self.labels},
            {k: f"the formula says {v}" for k in self.labels},
            0.0,
        )

    def _settle(self, d, key, budget):
        self.calls.append(("settle", d))
        v = self._verdict(d, self.settled_ok(d))
        return Settled(v, "settled formula", limited_by=None if v != UNKNOWN else "cell budget")
