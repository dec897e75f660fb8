"""Escape energy under gravity (verify/kinds/polygon/energy.py).

Certified bounds that enclose hand-derived escape heights and tighten with resolution, the [gravity]
table, the CLI. The kernels themselves (minimax paths, cell height bounds): tests/cspace/test_energy.py.
"""

import dataclasses
import json
import math
from pathlib import Path

import pytest

from cspace.energy import EnergyLimits
from tests.helpers import DATA
from verify.cli import main
from verify.interface import verifier_for
from verify.scenario import ScenarioError, load_scenario

DISC = str(DATA / "disc-on-two-fingers.toml")
R, r = 20.0, 7.0  # the disc's and the fingers' radii in that file, mm


# ------------------------------------------------------------------------------------- the kernel


# ------------------------------------------------------------------------------ cell height bounds


# ----------------------------------------------------------------- the disc on two fingers, by hand
def _disc_at(d: float, lift: float = 1.5):
    """The disc at ``lift`` mm above its resting height on fingers at (+-d/2, 0); its hand escape height."""
    s = load_scenario(DISC)
    rest = math.sqrt((R + r) ** 2 - d * d / 4)
    s = dataclasses.replace(s, pose=(0.0, rest + lift, 0.0))
    # (R + r) - sqrt((R + r)^2 - d^2/4) from rest; q_obj sits `lift` above rest.
    return s, (R + r) - rest - lift


@pytest.mark.parametrize("d", [30.0, 40.0, 48.0])
def test_disc_on_two_fingers_bounds_enclose_the_hand_height(d):
    s, expected = _disc_at(d)
    e = verifier_for(s, resolution=0.5).escape_energy(d, limits=EnergyLimits(seconds=3.0))
    assert e.height_lower_mm <= expected <= e.height_upper_mm
    assert e.height_upper_mm - e.height_lower_mm < 2.5
    assert e.energy_lower_mj == pytest.approx(50.0 * 9.80665 * e.height_lower_mm / 1000)
    w = e.witness
    assert w is not None and w.is_path and w.clearance_mm > 0  # the path is free, checked exactly
    assert tuple(w.points[0]) == pytest.approx(s.pose)
    assert w.extra["highest_vertex_height_mm"] <= e.height_upper_mm + 1e-9
    assert not e.caged and "holds against disturbances below" in e.statement()


def test_disc_on_two_fingers_bounds_tighten_with_resolution():
    s, expected = _disc_at(40.0)
    widths = []
    for res in (1.0, 0.5, 0.25):
        e = verifier_for(s, resolution=res).escape_energy(40.0, limits=None)  # the grid's own bounds
        assert e.height_lower_mm <= expected <= e.height_upper_mm
        widths.append(e.height_upper_mm - e.height_lower_mm)
    assert widths[0] > widths[1] > widths[2]
    assert widths[2] < 2.0


def test_off_centre_mass_turns_with_theta():
    """The centre of mass off the disc's centre turns with theta.

    From q_obj (centre of mass 5 mm above the disc's centre) the disc may turn to hang it 5 mm below,
    then roll over: the climb is the centred one less 10 mm (at least 0).
    """
    s, expected = _disc_at(40.0)
    s = dataclasses.replace(
        s, gravity={**s.gravity, "com": (0.0, 5.0)}, grid={"resolution": 0.5, "angle_resolution": 2.0}
    )
    e = verifier_for(s).escape_energy(40.0, limits=EnergyLimits(seconds=3.0))
    assert e.height_lower_mm <= max(0.0, expected - 10.0) + 1e-9 <= e.height_upper_mm


def test_a_caged_object_has_infinite_escape_energy():
    s = dataclasses.replace(load_scenario("disc-3f"), gravity={"down": (0.0, -1.0), "mass_g": 10.0, "com": (0.0, 0.0)})
    e = verifier_for(s).escape_energy(28.0)
    assert e.caged and math.isinf(e.height_lower_mm) and math.isinf(e.height_upper_mm)
    doc = e.to_dict()
    assert doc["lower_infinite"] and doc["height_mm"]["lower"] is None and "caged" in doc["statement"]


# ---------------------------------------------------------------------------------- the table, CLI
def _write(tmp_path, gravity: str):
    text = Path(DISC).read_text().split("[gravity]")[0] + "[gravity]\n" + gravity
    p = tmp_path / "g.toml"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize(
    "table, needle",
    [
        ("mass = 5.0\n", "give the gravity direction once"),
        ("angle = -90.0\ndirection = [0.0, -1.0]\nmass = 5.0\n", "not both"),
        ("direction = [0.0, -2.0]\nmass = 5.0\n", "unit vector"),
        ("angle = -90.0\nmass = 0.0\n", "mass"),
        ("angle = -90.0\nmass = 5.0\nweight = 1.0\n", "weight"),
    ],
)
def test_gravity_table_is_strict(tmp_path, table, needle):
    with pytest.raises(ScenarioError, match=needle):
        load_scenario(_write(tmp_path, table))


def test_gravity_angle_is_the_direction(tmp_path):
    g = load_scenario(_write(tmp_path, "angle = -90.0\nmass = 5.0\ncom = [1.0, 2.0]\n")).gravity
    assert g["down"] == pytest.approx((0.0, -1.0)) and g["mass_g"] == 5.0 and g["com"] == (1.0, 2.0)


def test_cli_energy(capsys):
    assert main(["energy", DISC, "--d", "40", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["height_mm"]["lower"] <= (R + r) - 19.0 <= doc["height_mm"]["upper"]
    assert doc["witness"]["kind"] == "path"


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["energy", "cross", "--d", "65"], "has no [gravity] table"),
        (["energy", "four-bar", "--d", "88.8"], "not available"),
    ],
)
def test_cli_energy_errors(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err


@pytest.mark.slow
def test_cross_in_a_vertical_plane():
    """The paper's cross in a vertical plane.

    At its grasp setting it is caged (infinite energy); opened past the cage it drops out of the hand
    (a lower bound of 0: no disturbance is needed).
    """
    v = verifier_for(load_scenario("cross-vertical"))
    assert v.escape_energy(65.0).caged
    e = v.escape_energy(70.0)
    assert e.height_lower_mm == 0.0 and e.height_upper_mm <= 1.0
