"""OMPL as an independent check.

It never finds an escape where the verifier proves a cage, and every escape path the verifier
returns is valid under OMPL's checker. Skipped without the extra [ompl].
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

BUILTIN = [("cross", 65.0), ("cross", 80.0), ("H", 31.0), ("disc-3f", 28.0), ("disc-3f", 32.0),
           ("T-3f", 22.0), ("triangle-3f", 27.0), ("U", None)]


def _agree(obj, hand, d, pose, res=1.0, ares=2.0, time_limit=1.0):
    native = check_setting(obj, hand, d, pose, resolution=res, angle_resolution=ares, eq10=False)
    found = search_escape(obj, hand, d, pose, time_limit=time_limit, seed=3)
    if native.verdict["rigid_caging"] == "proven":
        assert not found.certified, f"OMPL escaped a proven cage at d = {d}"
    if native.escape_start is not None:
        path = escape_path(native.rigid_class, native.grid, native.escape_start)
        path = np.vstack([native.q_obj, path])
        valid = state_validity(obj, hand, d)
        assert all(valid(*p) for p in path), "a verifier escape state is invalid under OMPL's checker"
        assert recheck_path(obj, hand, d, path)[0]
    return native.verdict["rigid_caging"], found


@pytest.mark.parametrize("name, d", BUILTIN)
def test_builtin_scenarios(name, d):
    s = load_scenario(name)
    v = verifier_for(s)
    d = s.paper_setting if d is None else d
    _agree(v.obj, v.hand, d, s.pose)


@pytest.mark.parametrize("fingers", [2, 3])
@pytest.mark.parametrize("seed", range(3))
def test_seeded_random_polygons(fingers, seed):
    rng = np.random.default_rng(100 * fingers + seed)
    poly = random_polygon(rng, vertices=(5, 9), radius=(8.0, 20.0))  # then the fingers from rng
    obj = ObjectModel(poly, poly, 0.0, name="random")
    dirs = [(np.cos(a), np.sin(a)) for a in np.linspace(0, 2 * np.pi, fingers, endpoint=False) + rng.uniform(0, 1)]
    hand = Hand(tuple(Finger((0.0, 0.0), tuple(u), 4.0) for u in dirs), parameter="r")
    for d in (22.0, 30.0):
        _agree(obj, hand, d, (0.0, 0.0, 0.0))


def test_ompl_finds_the_open_cross():
    s = load_scenario("cross")
    v = verifier_for(s)
    found = v.ompl_escape(80.0, time_limit=10.0, seed=1)
    assert found.found and found.certified and found.min_clearance_mm > 0
