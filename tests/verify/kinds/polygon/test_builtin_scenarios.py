"""The built-in scenarios without a closed form: H, U, disc-3f, triangle-3f, T-3f, c-ring.

Each file's ``paper_setting`` (not the paper's: a setting chosen for the file) is
one where the certified verifier proves the grasp at the file's own grid. The
disc held by three fingers has a hand-derived answer (R = disc radius, r =
finger radius, s = soft offset):

- q_obj (the centre) is free iff ``r_d >= R + r``;
- the rigid disc is caged iff the gap between neighbouring fingers is narrower
  than the disc: ``sqrt(3) r_d - 2 r < 2 R``;
- some caged configuration leaves the soft layer undeformed iff ``r_d >= R + s + r``
  (the centre is the configuration farthest from all three fingers).

Certified verdicts must never contradict these, and must decide them a few cells
away from each transition.
"""

import math

import numpy as np
import pytest

from verify.kinds.polygon.check import PROVEN, REFUTED, UNKNOWN, check_scenario
from verify.scenario import builtin_scenarios, load_scenario

NEW = ["H", "U", "disc-3f", "triangle-3f", "T-3f", "c-ring"]


@pytest.mark.parametrize("name", NEW)
def test_file_is_complete(name):
    assert name in builtin_scenarios()
    s = load_scenario(name)
    assert s.closed_form is None and s.description and s.paper_setting is not None
    assert s.parameter == s.hand().parameter
    assert {"resolution", "angle_resolution"} <= set(s.grid)
    assert s.sweep["from"] <= s.paper_setting <= s.sweep["to"] and s.sweep["step"] > 0


@pytest.mark.parametrize("name", NEW)
def test_grasp_proven_at_paper_setting(name):
    s = load_scenario(name)
    res = check_scenario(s, s.paper_setting)
    assert res.verdict["q_obj_free"] == PROVEN, res.reasons
    assert res.verdict["rigid_caging"] == PROVEN, res.reasons
    assert res.verdict["soft_deformation"] == PROVEN, res.reasons
    assert res.verdict["grasp"] == PROVEN, res.reasons


def _disc_numbers():
    s = load_scenario("disc-3f")
    R, r, soft = s.object_spec["radius"], s.hand_spec["r_rigid"], s.soft_spec["offset"]
    return s, R, r, soft


def test_disc_3f_decided_a_few_cells_from_the_hand_formula():
    s, R, r, _ = _disc_numbers()
    cell = s.grid["resolution"]
    r_free = R + r  # 27 mm
    r_cage = 2 * (R + r) / math.sqrt(3)  # 31.18 mm
    inside = check_scenario(s, r_cage - 3 * cell)
    assert inside.verdict["q_obj_free"] == PROVEN
    assert inside.verdict["rigid_caging"] == PROVEN, inside.reasons
    outside = check_scenario(s, r_cage + 3 * cell)
    assert math.sqrt(3) * (r_cage + 3 * cell) - 2 * r > 2 * R
    assert outside.verdict["q_obj_free"] == PROVEN
    assert outside.verdict["rigid_caging"] == REFUTED, outside.reasons
    assert outside.verdict["grasp"] == REFUTED
    blocked = check_scenario(s, r_free - 3 * cell)
    assert blocked.verdict["q_obj_free"] == REFUTED
    assert blocked.verdict["rigid_caging"] == REFUTED and blocked.verdict["grasp"] == REFUTED
    free = check_scenario(s, r_free + 3 * cell)
    assert free.verdict["q_obj_free"] == PROVEN and free.verdict["rigid_caging"] == PROVEN


def test_disc_3f_sweep_never_contradicts_the_hand_formula():
    s, R, r, soft = _disc_numbers()
    seen = {key: set() for key in ("q_obj_free", "rigid_caging", "soft_deformation")}
    for r_d in np.arange(s.sweep["from"], s.sweep["to"] + 1e-9, 0.5):
        res = check_scenario(s, float(r_d), resolution=0.5, angle_resolution=1.0)
        truth = {
            "q_obj_free": r_d >= R + r,
            "rigid_caging": R + r <= r_d < 2 * (R + r) / math.sqrt(3),
            "soft_deformation": R + r <= r_d < R + soft + r,
        }
        for key, holds in truth.items():
            v = res.verdict[key]
            seen[key].add(v)
            assert v == UNKNOWN or (v == PROVEN) == holds, (r_d, key, v, res.reasons[key])
    # the coarse sweep still decides both sides of every transition
    assert all({PROVEN, REFUTED} <= verdicts for verdicts in seen.values()), seen


def test_c_ring_rod_outside_the_ring_escapes():
    s = load_scenario("c-ring")
    res = check_scenario(s, 35.0, resolution=1.0, angle_resolution=2.0)
    assert res.verdict["q_obj_free"] == PROVEN
    assert res.verdict["rigid_caging"] == REFUTED and res.verdict["grasp"] == REFUTED
    inside_wall = check_scenario(s, 10.0, resolution=1.0, angle_resolution=2.0)
    assert inside_wall.verdict["q_obj_free"] == REFUTED
