"""OMPL as an independent check.

It never finds an escape where the verifier proves a cage, and every escape path the verifier
returns is valid under OMPL's checker. Every case checks at least one of the two. Skipped without
the extra [ompl].
"""

import numpy as np
import pytest

pytest.importorskip("ompl")

from cspace.hands import Finger, Hand  # noqa: E402
from cspace.paths import escape_path  # noqa: E402
from cspace.shapes import ObjectModel  # noqa: E402
from tests.helpers.shapes import random_polygon  # noqa: E402
from verify.interface import verifier_for  # noqa: E402
from verify.kinds.polygon.check import check_setting  # noqa: E402
from verify.kinds.polygon.ompl import recheck_path, search_escape, state_validity  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

BUILTIN = [
    ("cross", 65.0),
    ("cross", 80.0),
    ("H", 31.0),
    ("disc-3f", 28.0),
    ("disc-3f", 32.0),
    ("T-3f", 22.0),
    ("triangle-3f", 27.0),
    ("U", None),
    ("flat-jaws", 20.0),  # polygon jaws: the nut slides out
    ("v-jaws-hex", 27.0),
    ("table-finger", 17.0),  # a polygon finger and an obstacle
    ("linkage-2f", 5.0),  # turning fingers
]
# Cells (mm, degrees) where 1 mm x 2 degree cells leave the cage undecided (the cross's paper setting, the
# disc 0.8 mm past its escape at 31.18 mm): finer ones decide it, so that the case checks something.
FINER = {
    ("cross", 65.0): (0.5, 1.0),
    ("disc-3f", 32.0): (0.5, 1.0),
    ("table-finger", 17.0): (0.25, 1.0),
    ("v-jaws-hex", 27.0): (0.25, 0.5),
    ("linkage-2f", 5.0): (0.25, 1.0),
}


def _agree(obj, hand, d, pose, res=1.0, ares=2.0, time_limit=1.0):
    """How many of the two agreements were checked at ``d``: a proven cage OMPL cannot escape, a valid path.

    The check is the verifier's own for the cage (fills from q_obj, ``on_demand``), which returns the start
    of its escape path when it refutes the cage.
    """
    native = check_setting(obj, hand, d, pose, resolution=res, angle_resolution=ares, eq10=False, on_demand=True)
    found = search_escape(obj, hand, d, pose, time_limit=time_limit, seed=3)
    checked = 0
    if native.verdict["rigid_caging"] == "proven":
        assert not found.certified, f"OMPL escaped a proven cage at d = {d}"
        checked += 1
    if native.escape_start is not None:
        assert native.verdict["rigid_caging"] == "refuted"
        path = escape_path(native.rigid_class, native.grid, native.escape_start)
        path = np.vstack([native.q_obj, path])
        valid = state_validity(obj, hand, d)
        assert all(valid(*p) for p in path), "a verifier escape state is invalid under OMPL's checker"
        assert recheck_path(obj, hand, d, path)[0]
        checked += 1
    return checked


@pytest.mark.parametrize("name, d", BUILTIN)
def test_builtin_scenarios(name, d):
    s = load_scenario(name)
    v = verifier_for(s)
    res, ares = FINER.get((name, d), (1.0, 2.0))
    d = s.paper_setting if d is None else d
    assert _agree(v.obj, v.hand, d, s.pose, res, ares) > 0, f"{name} at {d} mm: the cage is undecided, nothing checked"


@pytest.mark.parametrize("fingers", [2, 3])
@pytest.mark.parametrize("seed", range(3))
def test_seeded_random_polygons(fingers, seed):
    rng = np.random.default_rng(100 * fingers + seed)
    poly = random_polygon(rng, vertices=(5, 9), radius=(8.0, 20.0))  # then the fingers from rng
    obj = ObjectModel(poly, poly, 0.0, name="random")
    dirs = [(np.cos(a), np.sin(a)) for a in np.linspace(0, 2 * np.pi, fingers, endpoint=False) + rng.uniform(0, 1)]
    hand = Hand(tuple(Finger((0.0, 0.0), tuple(u), 4.0) for u in dirs), parameter="r")
    checked = sum(_agree(obj, hand, d, (0.0, 0.0, 0.0)) for d in (22.0, 30.0))
    assert checked > 0, "no cage decided at either setting: nothing checked"


def test_ompl_finds_the_open_cross():
    s = load_scenario("cross")
    v = verifier_for(s)
    found = v.ompl_escape(80.0, time_limit=10.0, seed=1)
    assert found.found and found.certified and found.min_clearance_mm > 0


def test_ompl_finds_the_nut_sliding_out_of_flat_jaws():
    v = verifier_for(load_scenario("flat-jaws"))
    found = v.ompl_escape(20.0, time_limit=10.0, seed=1)
    assert found.found and found.certified and found.min_clearance_mm > 0
