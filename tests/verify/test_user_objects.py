"""A user's own object: files (PNG, DXF, CSV), rounded rectangles, WKT errors, radius sweeps, fixed hands, the API.

Also `init` and Scenario.from_geometry / to_toml.
"""

import json
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, box

from cspace import outlines, shapes
from cspace.hands import Finger, three_finger_hand, two_finger_hand
from verify import Scenario, ScenarioError, check, load_scenario, sweep
from verify.cli import main

FAST = dict(resolution=1.0, angle_resolution=3.0)


def _disc_mask(path, radius_px=80, n=200):
    from skimage.io import imsave
    yy, xx = np.mgrid[0:n, 0:n]
    mask = ((xx - (n - 1) / 2) ** 2 + (yy - (n - 1) / 2) ** 2 <= radius_px ** 2).astype(np.uint8) * 255
    imsave(path, mask, check_contrast=False)


def test_png_trace_error_bounds_the_true_disc(tmp_path):
    _disc_mask(tmp_path / "m.png")
    geom, err = outlines.from_png(tmp_path / "m.png", 0.25)
    true = Point(0, 0).buffer(20.0, quad_segs=256)  # the disc the mask samples, mm
    hausdorff = max(shapely.hausdorff_distance(geom.exterior, true.exterior, densify=0.001), 0.0)
    assert hausdorff <= err, (hausdorff, err)
    assert 0.25 < err <= 0.25 * 1.5 + 1e-9  # one pixel plus at most tolerance_px
    assert geom.bounds == pytest.approx((-20, -20, 20, 20), abs=0.25)


def test_png_refusals(tmp_path):
    (tmp_path / "x.png").write_bytes(b"not a png")
    with pytest.raises(outlines.OutlineError, match="not a PNG"):
        outlines.from_png(tmp_path / "x.png", 0.1)
    from skimage.io import imsave
    imsave(tmp_path / "empty.png", np.zeros((8, 8), np.uint8), check_contrast=False)
    with pytest.raises(outlines.OutlineError, match="no object pixels"):
        outlines.from_png(tmp_path / "empty.png", 0.1)


def test_approximation_error_is_exact_on_a_square_wave():
    pts = np.array([(0, 0), (1, 0.3), (2, 0), (2, 2), (0, 2), (0, 0)], float)
    simple = pts[[0, 2, 3, 4, 5]]
    assert outlines.approximation_error(pts, simple) == pytest.approx(0.3)


def test_dxf_outlines(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline([(-20, -10, 0), (20, -10, 1), (20, 10, 0), (-20, 10, 1)], format="xyb", close=True)
    msp.add_circle((0, 0), 4)
    doc.saveas(tmp_path / "stadium.dxf")
    geom, err = outlines.from_dxf(tmp_path / "stadium.dxf", arc_error_mm=0.01)
    exact = box(-20, -10, 20, 10).union(Point(-20, 0).buffer(10, 512)).union(Point(20, 0).buffer(10, 512)) \
        .difference(Point(0, 0).buffer(4, 512))
    assert len(geom.interiors) == 1 and 0 < err <= 0.01
    assert shapely.hausdorff_distance(geom.exterior, exact.exterior, densify=0.001) <= err + 1e-6
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((0, 0), (10, 0))
    msp.add_arc((10, 5), 5, -90, 90)
    msp.add_line((0, 10), (10, 10))
    msp.add_line((0, 10), (0, 0))
    doc.saveas(tmp_path / "chain.dxf")
    geom, err = outlines.from_dxf(tmp_path / "chain.dxf")
    assert geom.area == pytest.approx(100 + math.pi * 12.5, rel=1e-3)
    assert geom.bounds == pytest.approx((-7.5, -5, 7.5, 5), abs=0.01)


def test_csv_and_its_errors(tmp_path):
    (tmp_path / "t.csv").write_text("x,y\n0,0\n30,0\n15,20  # apex\n")
    geom, err = outlines.from_csv(tmp_path / "t.csv")
    assert geom.area == 300 and err == 0 and geom.bounds == (-15, -10, 15, 10)
    (tmp_path / "bad.csv").write_text("0,0\n1,zero\n")
    with pytest.raises(outlines.OutlineError, match="line 2"):
        outlines.from_csv(tmp_path / "bad.csv")


def test_rounded_rectangle():
    geom, err = shapes.rectangle(30, 20, corner_radius=5, quad_segs=16)
    assert err == pytest.approx(5 * (1 - math.cos(math.pi / 64)))
    assert 600 - (4 - math.pi) * 25 - 0.5 < geom.area < 600 - (4 - math.pi) * 25
    with pytest.raises(ValueError, match="half the smaller side"):
        shapes.rectangle(30, 20, corner_radius=11)


def _write(tmp_path, text, name="s.toml"):
    (tmp_path / name).write_text(text)
    return str(tmp_path / name)


HAND3 = '[hand]\ntype = "three-finger"\nr_rigid = 8.0\n'


def test_scenario_sources_png_csv_dxf(tmp_path):
    _disc_mask(tmp_path / "m.png")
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
    s = load_scenario(_write(tmp_path, '[object]\nwkt = "POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))"\n'
                                       f'polygonization_error_mm = 0.2\n{HAND3}'))
    assert s.object_model().polygonization_error == 0.2
    s = load_scenario(_write(tmp_path, f'[object]\nshape = "rectangle"\nwidth = 30\nheight = 20\ncorner_radius = 4\n'
                                       f'{HAND3}'))
    assert s.object_model().polygonization_error > 0
    with pytest.raises(ScenarioError, match="polygonization_error_mm"):
        load_scenario(_write(tmp_path, '[object]\nwkt = "POLYGON ((0 0, 1 0, 1 1, 0 0))"\n'
                                       f'polygonization_error_mm = -1\n{HAND3}'))


def test_radius_sweep_and_fixed_hand(tmp_path, capsys):
    base = '[object]\nshape = "disc"\nradius = 20.0\n[soft]\noffset = 2.0\n[grid]\nresolution = 1.0\n' \
           'angle_resolution = 3.0\n'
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
    s = Scenario.from_geometry(h, 5.0, two_finger_hand(7.0), pose=(0, 0, 90), name="my-h",
                               sweep=(60.0, 70.0, 5.0), resolution=1.0, angle_resolution=1.0)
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
