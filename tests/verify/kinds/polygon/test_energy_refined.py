"""Refined escape energies (cspace.energy.refine_height_bounds through verify/kinds/polygon/energy.py).

Hand values: a disc of radius R resting on two disc fingers of radius r at (+-s, 0), s < R + r, gravity
along -y, its centre of mass c off its centre by |c|. On the vertical line x = s the centre must be at
least R + r above the fingers' centres (or as far below, beyond the overlapping finger discs), so every
escape path reaches a centre height R + r, where the centre of mass is at least R + r - |c| high; turning
the centre of mass straight down first (its height only falls on the shorter arc) and rolling over a
finger attains it. From q_obj = (0, y0, theta0) the climb is therefore

    max(0, R + r - |c| - h(q_obj)),   h(q_obj) = y0 + c_x sin(theta0) + c_y cos(theta0).

Every bound must contain it (lower never above, upper never below), and reach the tolerance or name
the limit that stopped it. The off-centre case and the seeded family must come within 0.1 mm of it on
both sides at 1 mm cells inside the stated time limits (each takes about 5 s on two cores).
"""

import dataclasses
import math

import numpy as np
import pytest

from cspace.energy import EnergyLimits
from tests.helpers import DATA
from verify.interface import verifier_for
from verify.scenario import load_scenario

DISC = str(DATA / "disc-on-two-fingers.toml")


def _scenario(tmp_path, R, r, s, y0, com, theta0=0.0, name="case"):
    text = f"""
name = "{name}"
parameter = "d_mn"
[object]
shape = "disc"
radius = {R!r}
[hand]
type = "two-finger"
r_rigid = {r!r}
[pose]
x = 0.0
y = {y0!r}
theta = {theta0!r}
[grid]
resolution = 1.0
angle_resolution = 5.0
[gravity]
direction = [0.0, -1.0]
mass = 10.0
com = [{com[0]!r}, {com[1]!r}]
"""
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return load_scenario(str(p)), 2 * s


def _truth(R, r, y0, com, theta0=0.0):
    t = math.radians(theta0)
    h_q = y0 + com[0] * math.sin(t) + com[1] * math.cos(t)
    return max(0.0, R + r - math.hypot(*com) - h_q)


#: The time limit (s) of a refinement that must reach the hand value within SHARP_MM (about 5 s each).
SHARP_SECONDS = 20.0
SHARP_MM = 0.1


def _check(e, truth, sharp: bool = False):
    assert e.height_lower_mm <= truth + 1e-9, (e.height_lower_mm, truth)
    assert truth <= e.height_upper_mm + 1e-9, (e.height_upper_mm, truth)
    assert e.width_mm <= e.target_mm + 1e-9 or e.limited_by, (e.width_mm, e.target_mm, e.limited_by)
    if sharp:
        assert not e.limited_by, e.limited_by
        assert truth - SHARP_MM <= e.height_lower_mm and e.height_upper_mm <= truth + SHARP_MM, (
            e.height_lower_mm,
            e.height_upper_mm,
            truth,
        )


def test_disc_on_two_fingers_is_sharp():
    """The data file's disc: hand value 8.0 mm of climb, bounds within [7.9, 8.1] and the tolerance."""
    e = verifier_for(load_scenario(DISC), resolution=1.0).escape_energy(40.0)
    assert 7.9 <= e.height_lower_mm <= 8.0 <= e.height_upper_mm <= 8.1
    assert e.width_mm <= e.target_mm and not e.limited_by and e.target_mm == pytest.approx(0.1)
    w = e.witness
    assert w is not None and w.clearance_mm > 0 and w.extra["highest_vertex_height_mm"] <= e.height_upper_mm + 1e-9
    doc = e.to_dict()
    assert doc["limited_by"] == "" and doc["refinement"]["split_cells"] > 0 and doc["tolerance_mm"] == e.target_mm
    assert "refined: width" in e.text()


def test_unrefined_bounds_are_the_grids():
    e = verifier_for(load_scenario(DISC), resolution=1.0).escape_energy(40.0, limits=None)
    assert (e.height_lower_mm, e.height_upper_mm) == pytest.approx((6.5, 10.5)) and not e.refinement


def test_off_centre_centre_of_mass(tmp_path):
    """Centre of mass 5 mm to the side; q_obj at y = 21: the climb is 27 - 5 - 21 = 1 mm."""
    s, d = _scenario(tmp_path, 20.0, 7.0, 20.0, 21.0, (5.0, 0.0))
    truth = _truth(20.0, 7.0, 21.0, (5.0, 0.0))
    assert truth == pytest.approx(1.0)
    e = verifier_for(s).escape_energy(d, limits=EnergyLimits(seconds=SHARP_SECONDS))
    _check(e, truth, sharp=True)
    assert e.refinement["whole_turn"]


def test_tight_case_has_an_upper_bound(tmp_path):
    """q_obj 0.1 mm above rest at the default angle cell: the grid alone has no surely free cell joined to it."""
    R, r, s = 20.0, 7.0, 20.0
    y0 = math.sqrt((R + r) ** 2 - s * s) + 0.1
    sc, d = _scenario(tmp_path, R, r, s, y0, (0.0, 0.0))
    v = verifier_for(sc)
    coarse = v.escape_energy(d, limits=None)
    e = v.escape_energy(d)
    assert math.isinf(coarse.height_upper_mm)
    assert math.isfinite(e.height_upper_mm) and e.witness is not None and e.witness.clearance_mm > 0
    _check(e, _truth(R, r, y0, (0.0, 0.0)))


@pytest.mark.parametrize("seed", range(6))
def test_family_of_hand_values(tmp_path, seed):
    """Seeded random discs, fingers, spacings, lifts, centres of mass: both bounds within 0.1 mm of the hand value."""
    rng = np.random.default_rng(seed)
    R, r = float(rng.uniform(14, 24)), float(rng.uniform(4, 9))
    s = float(rng.uniform(0.45, 0.8) * (R + r))
    y0 = math.sqrt((R + r) ** 2 - s * s) + float(rng.uniform(0.3, 2.0))
    radius = 0.0 if seed % 2 == 0 else float(rng.uniform(1.0, 4.0))
    angle = float(rng.uniform(0, 2 * math.pi))
    com = (radius * math.cos(angle), radius * math.sin(angle))
    sc, d = _scenario(tmp_path, R, r, s, y0, com, name=f"family-{seed}")
    e = verifier_for(sc).escape_energy(d, limits=EnergyLimits(seconds=SHARP_SECONDS))
    _check(e, _truth(R, r, y0, com), sharp=True)


def test_limits_are_validated():
    with pytest.raises(ValueError, match="tolerance_mm"):
        EnergyLimits(tolerance_mm=0.0)
    with pytest.raises(ValueError, match="max_level"):
        EnergyLimits(max_level=13)
    with pytest.raises(ValueError, match="relative"):
        EnergyLimits(relative=1.5)


def test_budget_limit_is_named():
    e = verifier_for(load_scenario(DISC), resolution=1.0).escape_energy(40.0, limits=EnergyLimits(max_cells=2000))
    assert e.limited_by == "cell budget" and "limited by the cell budget" in e.text()
    assert e.height_lower_mm <= 8.0 <= e.height_upper_mm


def test_dataclass_replace_keeps_refinement():
    e = verifier_for(load_scenario(DISC), resolution=1.0).escape_energy(40.0)
    assert dataclasses.replace(e).refinement == e.refinement
