"""A user's own object as a scenario: PNG and CSV sources, WKT errors, radius sweeps, fixed hands, the API.

Also `init` and Scenario.from_geometry / to_toml. The outlines themselves: tests/cspace/test_outlines.py.
"""

import json

import pytest
from shapely.geometry import box

from cspace import shapes
from cspace.hands import Finger, three_finger_hand, two_finger_hand
from tests.helpers.shapes import write_disc_mask
from verify import Scenario, ScenarioError, check, load_scenario, sweep
from verify.cli import main
from verify.interface import verifier_for
from verify.verdicts import PROVEN

FAST = dict(resolution=1.0, angle_resolution=3.0)


def _write(tmp_path, text, name="s.toml"):
    (tmp_path / name).write_text(text)
    return str(tmp_path / name)


HAND3 = '[hand]\ntype = "three-finger"\nr_rigid = 8.0\n'


def test_scenario_sources_png_csv_dxf(tmp_path):
    write_disc_mask(tmp_path / "m.png")
    s = load_scenario(_write(tmp_path, f'[object]\nshape = "png"\nfile = "m.png"\nmm_per_pixel = 0.25\n{HAND3}'))
    model = s.object_model()
    assert 0.25 < model.polygonization_error <= 0.375 and model.rigid.bounds[2] == pytest.approx(20, abs=0.25)
    (tmp_path / "r.csv").write_text("0 0\n30 0\n30 20\n0 20\n")
    s = load_scenario(_write(tmp_path, f'[object]\nshape = "csv"\nfile = "r.csv"\n[soft]\noffset = 1.0\n{HAND3}'))
    assert s.object_model().rigid.area == 600
    with pytest.raises(ScenarioError, match=r"\[object\]: .*missing.csv"):
        load_scenario(_write(tmp_path, f'[object]\nshape = "csv"\nfile = "missing.csv"\n{HAND3}')).object_model()
    with pytest.raises(ScenarioError, match="did you mean 'mm_per_pixel'"):
        load_scenario(_write(tmp_path, f'[object]\nshape = "png"\nfile = "m.png"\nmm_per_pixl = 1\n{HAND3}'))


def test_wkt_polygonization_error_and_corner_radius(tmp_path):
    s = load_scenario(
        _write(
            tmp_path,
            f'[object]\nwkt = "POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))"\npolygonization_error_mm = 0.2\n{HAND3}',
        )
    )
    assert s.object_model().polygonization_error == 0.2
    s = load_scenario(
        _write(tmp_path, f'[object]\nshape = "rectangle"\nwidth = 30\nheight = 20\ncorner_radius = 4\n{HAND3}')
    )
    assert s.object_model().polygonization_error > 0
    with pytest.raises(ScenarioError, match="polygonization_error_mm"):
        load_scenario(
            _write(tmp_path, f'[object]\nwkt = "POLYGON ((0 0, 1 0, 1 1, 0 0))"\npolygonization_error_mm = -1\n{HAND3}')
        )


def test_radius_sweep_and_fixed_hand(tmp_path, capsys):
    base = (
        '[object]\nshape = "disc"\nradius = 20.0\n[soft]\noffset = 2.0\n[grid]\nresolution = 1.0\n'
        "angle_resolution = 3.0\n"
    )
    fixed = _write(tmp_path, base + HAND3 + "setting = 30.0\n", "fixed.toml")
    assert load_scenario(fixed).fixed_setting == 30.0
    assert main(["check", fixed, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["d"] == 30.0 and doc["verdict"]["rigid_caging"] == "proven"
    assert main(["sweep", fixed]) == 2
    assert "fixed hand" in capsys.readouterr().err
    swept = _write(tmp_path, base + HAND3 + 'swept = "r_rigid"\nsetting = 30.0\n', "swept.toml")
    s = load_scenario(swept)
    assert s.parameter == "r_rigid" and s.fixed_setting is None
    assert s.closed_form_applicability() is None  # no closed form named
    big = check(s, d=12.0)  # fingers of radius 12 at 30 mm overlap the 20 mm disc
    small = check(s, d=8.0, **FAST)
    assert big.verdict["q_obj_free"] == "refuted" and small.verdict["rigid_caging"] == "proven"
    moving = _write(tmp_path, base + HAND3, "moving.toml")
    assert main(["check", moving]) == 2
    assert "--d is required" in capsys.readouterr().err


def test_python_api_and_toml_round_trip(tmp_path):
    h = shapes.h_shape(60, 60, 12)
    r = check(h, h.buffer(5), two_finger_hand(7.0), d=31.0, pose=(0, 0, 90), resolution=1.0, angle_resolution=1.0)
    assert r.verdict["grasp"] == "proven" and json.loads(r.to_json())["d"] == 31.0
    s = Scenario.from_geometry(
        h,
        5.0,
        two_finger_hand(7.0),
        pose=(0, 0, 90),
        name="my-h",
        sweep=(60.0, 70.0, 5.0),
        resolution=1.0,
        angle_resolution=1.0,
    )
    t = load_scenario(s.to_toml(tmp_path / "c.toml"))
    assert t.to_dict() == s.to_dict()
    assert t.object_model().rigid.equals_exact(s.object_model().rigid, 0)
    fingers = [Finger((0, 0), (-0.5, 0), 7.0), Finger((0, 0), (0.5, 0), 7.0)]
    res = sweep(box(-10, -5, 10, 5), 1.0, fingers, start=20.0, stop=22.0, step=2.0, **FAST, time_limit=5)
    assert [row.d for row in res.rows] == [20.0, 22.0] and json.loads(res.to_json())["rows"]
    with pytest.raises(ValueError, match="give d"):
        check(box(-1, -1, 1, 1), None, three_finger_hand(1.0))


def test_init_writes_a_loadable_template(tmp_path, capsys):
    out = tmp_path / "mine.toml"
    assert main(["init", str(out)]) == 0
    s = load_scenario(str(out))
    assert s.object_model().rigid.area > 0 and s.hand()
    assert main(["init", str(out)]) == 2
    assert "--force" in capsys.readouterr().err


def test_init_writes_a_polygon_hand_template_that_grasps_at_its_suggested_setting(tmp_path, capsys):
    out = tmp_path / "jaws.toml"
    assert main(["init", str(out), "--hand", "polygons"]) == 0
    assert "--d 19.5" in capsys.readouterr().out
    s = load_scenario(str(out))
    hand = s.hand()
    assert len(hand.polygon_fingers) == 2 and all(f.soft_pad_mm == 1.0 for f in hand.polygon_fingers)
    assert verifier_for(s).check(19.5).verdict["grasp"] == PROVEN


def test_a_pose_within_the_outlines_error_of_contact_says_the_outline_decides():
    """Touching a finger within the polygonization error: unknown, and the advice is the outline, not cells."""
    r = check(box(-10, -5, 10, 5), None, two_finger_hand(3.0), d=26.0, resolution=1.0, angle_resolution=3.0,
              polygonization_error_mm=0.2)  # fmt: skip
    assert r.verdict["q_obj_free"] == "unknown"
    assert "the outline's error, not the cells, decides it" in r.reasons["q_obj_free"]
    assert "refine" not in r.reasons["rigid_caging"] and "error bound of contact" in r.reasons["rigid_caging"]
    exact = check(box(-10, -5, 10, 5), None, two_finger_hand(3.0), d=26.0, resolution=1.0, angle_resolution=3.0)
    assert exact.verdict["q_obj_free"] == "unknown" and "touches a finger" in exact.reasons["q_obj_free"]
