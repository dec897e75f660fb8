"""The built-in scenarios with polygon hands at settings whose verdicts are known by hand (mm).

The hand truths are derived in each scenario file's header; here a setting on either side of each
change, far enough from it to be decided at the scenario's own cells.
"""

from __future__ import annotations

import pytest

from verify.interface import verifier_for
from verify.scenario import load_scenario
from verify.verdicts import PROVEN, REFUTED

P, R = PROVEN, REFUTED


@pytest.mark.parametrize(
    "name, d, expected",
    [
        # v-jaws-hex: free from 18.475, caged below 26, pads pressed below 20.785
        ("v-jaws-hex", 18.3, {"q_obj_free": R, "grasp": R}),
        ("v-jaws-hex", 19.5, {"q_obj_free": P, "rigid_caging": P, "soft_deformation": P, "grasp": P}),
        ("v-jaws-hex", 23.0, {"rigid_caging": P, "soft_deformation": R, "grasp": R}),
        ("v-jaws-hex", 27.0, {"rigid_caging": R}),
        # flat-jaws: an escape at every opening
        ("flat-jaws", 17.0, {"q_obj_free": P, "rigid_caging": R}),
        ("flat-jaws", 23.0, {"q_obj_free": P, "rigid_caging": R}),
        # table-finger: caged for 14 < d < 16
        ("table-finger", 15.0, {"q_obj_free": P, "rigid_caging": P}),
        ("table-finger", 16.5, {"rigid_caging": R}),
        # linkage-2f: caged from 6.4, grasped from 12.3, q_obj overlaps beyond 17.9
        ("linkage-2f", 5.0, {"q_obj_free": P, "rigid_caging": R}),
        ("linkage-2f", 9.0, {"rigid_caging": P, "soft_deformation": R}),
        ("linkage-2f", 15.0, {"rigid_caging": P, "soft_deformation": P, "grasp": P}),
        ("linkage-2f", 18.5, {"q_obj_free": R}),
    ],
)
def test_polygon_hand_builtins_match_their_hand_truths(name, d, expected):
    verifier = verifier_for(load_scenario(name))
    result = verifier.check(d)
    assert {k: result.verdict[k] for k in expected} == expected


def test_the_table_finger_escape_energy_brackets_the_climb_over_the_edge():
    """Once the finger is out of the way the cylinder climbs from y = 6 to 8 over the block's edge: 2 mm."""
    from cspace.energy import EnergyLimits

    verifier = verifier_for(load_scenario("table-finger"))
    rounds = []
    e = verifier.escape_energy(
        20.0, limits=EnergyLimits(tolerance_mm=0.3, seconds=10.0), progress=lambda *a: rounds.append(a)
    )
    assert e.height_lower_mm <= 2.0 + 1e-6 <= e.height_upper_mm + 2e-6
    # the status callback saw every round, its bounds narrowing to the result's
    assert rounds and [r[0] for r in rounds] == list(range(1, len(rounds) + 1))
    assert rounds[-1][1] == pytest.approx(e.height_lower_mm) and rounds[-1][2] >= e.height_upper_mm - 1e-9
    assert e.height_upper_mm - e.height_lower_mm < 0.6
    caged = verifier.escape_energy(15.0, limits=None)
    assert caged.height_lower_mm == float("inf")
