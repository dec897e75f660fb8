"""The n-bar verifier's memory and bracket hints give the verdicts of the plain search (mm)."""

import pytest

from verify.kinds.n_bar import NBarVerifier
from verify.kinds.n_bar.setting import LoopMemory, check_loop, loop_setting
from verify.scenario import load_scenario
from verify.verdicts import Budget

FIVE = loop_setting(load_scenario("five-bar"))


def test_memory_reuses_and_the_asked_verdicts_only():
    memory = LoopMemory()
    full = check_loop(FIVE, 90.0, memory=memory)
    assert full.verdict == {"rigid_caging": "proven", "soft_deformation": "proven", "grasp": "proven"}
    again = check_loop(FIVE, 90.0, memory=memory, discs=("rigid",))
    assert again.rigid is full.rigid  # decided: reused
    assert again.verdict["soft_deformation"] == "unknown" and again.soft.reason == "not computed"
    assert [d for d, _ in memory.witnesses["rigid"]] == [90.0]
    ver = NBarVerifier(load_scenario("five-bar"))
    one = ver.check(90.0, Budget(seconds=20), keys=("soft_deformation",))
    assert one.verdict["soft_deformation"] == "proven" and one.verdict["rigid_caging"] == "unknown"
    assert ver.check(90.0, Budget(seconds=20)).verdict == full.verdict


def test_bracket_hints_guess_the_five_bar_change():
    ver = NBarVerifier(load_scenario("five-bar"))
    assert ver.bracket_hints("rigid_caging", 90.0, 95.0, 0.5) == []  # ends not decided yet
    for d in (90.0, 95.0):
        ver.check(d, Budget(seconds=30))
    lo, hi = ver.bracket_hints("rigid_caging", 90.0, 95.0, 0.5)
    assert hi - lo == pytest.approx(0.45)
    assert 92.4 < lo < 92.65 < hi < 93.2  # the change lies in [92.617, 92.650] mm
    assert ver.bracket_hints("grasp", 90.0, 95.0, 0.5) == [lo, hi]
