"""Closed forms claim only what is proven: a claim beside a refuted verdict is a finding; empty is empty (mm)."""

from types import SimpleNamespace

from conditions.interval import ConditionRanges, Interval
from verify.report import closed_form_findings
from verify.verdicts import PROVEN, REFUTED


def _verifier(intervals):
    return SimpleNamespace(
        closed_form_intervals=lambda: intervals,
        labels={"rigid_caging": "rigid-part caging (Eqs. 7-9)", "grasp": "caging-based grasp"},
    )


def test_a_closed_form_that_holds_beside_a_refuted_verdict_is_a_finding():
    v = _verifier({"rigid_caging": Interval.above(30.0, "Eq. 20", inclusive=True), "grasp": Interval.below(20.0, "x")})
    result = SimpleNamespace(
        d=31.0,
        parameter="d_mn",
        verdict={"rigid_caging": REFUTED, "grasp": REFUTED},
        reasons={"rigid_caging": "q_obj overlaps a rigid finger (Eq. 9 fails)"},
    )
    lines = closed_form_findings(v, result)
    assert lines == [
        "FINDING: the closed form holds at d_mn = 31 mm (30.0000 <= d_mn) but rigid-part caging "
        "(Eqs. 7-9) is refuted there: q_obj overlaps a rigid finger (Eq. 9 fails)"
    ]
    result.verdict["rigid_caging"] = PROVEN
    assert closed_form_findings(v, result) == []


def test_a_range_wholly_below_zero_is_empty_in_text_and_json():
    ranges = ConditionRanges("d_tip", Interval.below(-10.3, "Eq. 26"), Interval.below(5.0, "Eq. 38"))
    for iv in (ranges.rigid_caging, ranges.grasp):
        assert iv.is_empty and iv.describe("d_tip") == "no d_tip (empty)" and iv.to_dict()["empty"] is True
    assert not ranges.soft_deformation.is_empty and ranges.soft_deformation.describe("d_tip") == "d_tip < 5.0"
    edge = ConditionRanges("d_tip", Interval.below(0.0, "Eq. 26"), Interval.below(0.0, "Eq. 38", inclusive=True))
    assert edge.rigid_caging.is_empty and not edge.soft_deformation.is_empty  # d_tip = 0 satisfies <= 0
