"""On-demand fills from q_obj against the whole grid: the same verdicts and the same component sizes.

The on-demand check (``check_setting(..., on_demand=True)``) classifies only the rigid cells its fills
reach (with ``eq10``, the soft part everywhere, labelled by runs); the whole-grid check classifies and
labels every cell. Both must agree exactly, without and with Eq. 10 as printed, on every built-in
polygon scenario and on seeded random polygons held by two and three fingers.
"""

import numpy as np
import pytest

from cspace.fill import UNSEEN
from cspace.hands import three_finger_hand, two_finger_hand
from cspace.shapes import ObjectModel
from tests.helpers.shapes import random_polygon
from verify.kinds.polygon.check import check_setting
from verify.scenario import builtin_scenarios, load_scenario

KEYS = ("q_obj_free", "rigid_caging", "soft_deformation", "grasp", "eq10_soft_ics_empty")
SOFT_COMPONENTS = ("soft_possibly_free", "soft_possibly_free_enclosed", "soft_surely_free", "soft_surely_free_enclosed")


def _pair(obj, hand, d, pose, res, ares, eq10=False):
    whole = check_setting(obj, hand, d, pose, resolution=res, angle_resolution=ares, eq10=eq10)
    lazy = check_setting(obj, hand, d, pose, resolution=res, angle_resolution=ares, eq10=eq10, on_demand=True)
    return whole, lazy


def _same(whole, lazy, where):
    assert {k: whole.verdict[k] for k in KEYS} == {k: lazy.verdict[k] for k in KEYS}, where
    assert whole.reasons["eq10_soft_ics_empty"] == lazy.reasons["eq10_soft_ics_empty"], where  # the same witness
    assert whole.volumes == lazy.volumes, where  # q_obj's components (O and U) when caged, C'_free_ICS's bounds
    for key in SOFT_COMPONENTS:
        assert whole.components.get(key) == lazy.components.get(key), (where, key)
    if whole.verdict["rigid_caging"] == "proven":
        assert np.array_equal(whole.q_component_over, lazy.q_component_over), where
        assert np.array_equal(whole.q_component_under, lazy.q_component_under), where
    seen = lazy.rigid_class != UNSEEN
    assert np.array_equal(whole.rigid_class[seen], lazy.rigid_class[seen]), where  # classes agree where computed
    if lazy.escape_start is not None:  # a surely free cell joined to q_obj and to Q_dist
        assert whole.rigid_class[lazy.escape_start] == 2 and whole.verdict["rigid_caging"] == "refuted"


POLYGON_SCENARIOS = [n for n in builtin_scenarios() if load_scenario(n).kind == "polygon"]


@pytest.mark.parametrize("eq10", [False, True], ids=["cage", "eq10"])
@pytest.mark.parametrize("name", POLYGON_SCENARIOS)
def test_builtin_scenarios_agree(name, eq10):
    s = load_scenario(name)
    obj, hand = s.object_model(), s.hand()
    sw = s.sweep
    settings = {
        s.paper_setting,
        sw["from"],
        sw["to"],
        0.5 * (sw["from"] + sw["to"]),
        sw["from"] + 0.3 * (sw["to"] - sw["from"]),
    } - {None}
    for d in sorted(settings):
        whole, lazy = _pair(obj, hand, d, s.pose, 1.0, 2.0, eq10)
        _same(whole, lazy, (name, d))


@pytest.mark.parametrize("eq10", [False, True], ids=["cage", "eq10"])
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("fingers", [2, 3])
def test_random_polygons_agree(seed, fingers, eq10):
    rng = np.random.default_rng(1000 * fingers + seed)
    rigid = random_polygon(rng, vertices=(5, 11), radius=(6.0, 20.0))  # then the hand and the pose from rng
    obj = ObjectModel(rigid, rigid, 0.0).with_soft(offset=float(rng.uniform(1.0, 4.0)))
    r = float(rng.uniform(3.0, 8.0))
    hand = two_finger_hand(r) if fingers == 2 else three_finger_hand(r)
    pose = (float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)), float(rng.uniform(0, 360)))
    for d in rng.uniform(10.0, 55.0, 4):
        whole, lazy = _pair(obj, hand, float(d), pose, 1.0, 3.0, eq10)
        _same(whole, lazy, (seed, fingers, float(d)))


def test_on_demand_classifies_a_small_part_of_the_grid():
    s = load_scenario("cross")
    _, lazy = _pair(s.object_model(), s.hand(), 60.0, s.pose, 1.0, 1.0)
    assert lazy.verdict["grasp"] == "proven"
    assert lazy.classified_cells < 0.1 * (2 * lazy.grid.n_cells)


def test_check_at_a_quarter_millimetre_fits_the_default_budget_and_fast_leaves_out_eq10(capsys):
    import json

    from verify.cli import main

    # 0.25 mm x 0.5 deg: 133 million cells a part (refused at the default 4 GB when a check held 32 bytes
    # a cell); now the rigid part comes from fills and the soft part's components are runs: 3 bytes a cell.
    assert main(["check", "cross", "--d", "65", "--resolution", "0.25", "--angle-resolution", "0.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["grid"]["shape"][0] * doc["grid"]["shape"][1] * doc["grid"]["shape"][2] > 130e6
    assert doc["verdict"]["grasp"] == "proven"  # the paper's setting, inside the certified range [42.145, 66.047]
    assert doc["verdict"]["eq10_soft_ics_empty"] == "empty at this resolution"
    assert (
        main(["check", "cross", "--d", "65", "--resolution", "0.25", "--angle-resolution", "0.5", "--fast", "--json"])
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["verdict"]["grasp"] == "proven"
    assert doc["verdict"]["eq10_soft_ics_empty"] == "unknown"
    assert doc["reasons"]["eq10_soft_ics_empty"] == "not computed"
    # Still refused before anything is allocated when the grid is too large (4 billion cells).
    assert main(["check", "cross", "--d", "65", "--resolution", "0.1", "--angle-resolution", "0.1"]) == 2
    assert "memory budget" in capsys.readouterr().err


@pytest.mark.parametrize(
    "name, d", [("cross", 60.0), ("cross", 80.0), ("cross", 92.0), ("disc-3f", 33.45), ("U", 40.65)]
)
def test_with_eq10_the_same_verdicts_volumes_and_soft_components(name, d):
    # Eq. 10 needs the whole soft part; the rigid part may still come from fills.
    s = load_scenario(name)
    obj, hand = s.object_model(), s.hand()
    whole = check_setting(obj, hand, d, s.pose, resolution=1.0, angle_resolution=1.0)
    lazy = check_setting(obj, hand, d, s.pose, resolution=1.0, angle_resolution=1.0, on_demand=True)
    assert whole.verdict == lazy.verdict and whole.volumes == lazy.volumes
    assert lazy.components == {k: whole.components[k] for k in lazy.components} and lazy.components


def test_eq10_pocket_found_alike_on_demand_and_on_the_whole_grid():
    """The cross at 80 mm: the soft cross alone is caged (72 < d_mn < 94), so C'_free_ICS holds a pocket."""
    s = load_scenario("cross")
    whole, lazy = _pair(s.object_model(), s.hand(), 80.0, s.pose, 1.0, 1.0, eq10=True)
    _same(whole, lazy, 80.0)
    assert lazy.verdict["eq10_soft_ics_empty"] == "refuted" and lazy.verdict["rigid_caging"] == "refuted"
    assert lazy.volumes["soft_ics"]["lower"] > 0
