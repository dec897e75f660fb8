"""The example scenarios of docs/examples: each loads, proves its grasp at its setting, and meets its hand truth.

Each file says its hand truth in its comments: where q_obj stops overlapping a finger (exact, up to the
outline's error), checked on both sides.
"""

import pytest

from tests.helpers import REPO
from verify.interface import verifier_for
from verify.scenario import load_scenario
from verify.verdicts import PROVEN, REFUTED

EXAMPLES = REPO / "docs" / "examples"
CAGE = ("rigid_caging", "soft_deformation", "grasp")
#: Example -> the setting (mm) from which q_obj is free, by hand (the file's comments).
FREE_FROM = {
    "hex-nut-3f": 12.5,  # a flat at 8.5 mm from the centre, fingers of radius 4
    "plate-fingers": 46.0,  # the plate's ends at +-20 mm, fingers of radius 3 at +-d/2
    "plate-dxf": 46.0,
    "washer-png": None,  # free below 8 mm (inside the hole): checked the other way round
    "h-plate": None,
}


def test_every_example_is_listed():
    assert sorted(p.stem for p in EXAMPLES.glob("*.toml")) == sorted(FREE_FROM)


@pytest.mark.parametrize("name", sorted(FREE_FROM))
def test_an_example_proves_its_grasp_at_its_setting(name):
    s = load_scenario(str(EXAMPLES / f"{name}.toml"))
    if s.paper_setting is None:
        pytest.skip("no setting named")
    r = verifier_for(s).check(s.paper_setting, keys=CAGE)
    assert all(r.verdict[k] == PROVEN for k in CAGE), r.reasons


@pytest.mark.parametrize("name", [n for n, v in FREE_FROM.items() if v is not None])
def test_an_example_is_free_from_its_hand_derived_setting(name):
    v = verifier_for(load_scenario(str(EXAMPLES / f"{name}.toml")))
    at = FREE_FROM[name]
    err = v.obj.polygonization_error + 0.05
    assert v.check(at - err, keys=("q_obj_free",)).verdict["q_obj_free"] == REFUTED
    assert v.check(at + err, keys=("q_obj_free",)).verdict["q_obj_free"] == PROVEN


def test_the_washer_is_free_inside_its_hole_up_to_its_hand_derived_setting():
    v = verifier_for(load_scenario(str(EXAMPLES / "washer-png.toml")))
    err = v.obj.polygonization_error + 0.05  # the tracing error, said in the check's text
    assert v.check(8.0 - 2 * err, keys=("q_obj_free",)).verdict["q_obj_free"] == PROVEN
    assert v.check(8.0 + 2 * err, keys=("q_obj_free",)).verdict["q_obj_free"] == REFUTED
