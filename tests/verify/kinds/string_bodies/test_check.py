"""Bodies on a string, verified (verify/kinds/string_bodies/): built-in scenarios' verdicts and brackets, errors, CLI.

Lengths in mm, angles in degrees; the jaw window itself is tested in tests/cspace/test_jaws.py.
"""

import json
import math

import pytest

from conditions.round_bodies import (
    CylinderStringParameters,
    SphereStringParameters,
    cylinder_string_conditions,
    sphere_string_conditions,
)
from cspace.jaws import (
    NEVER,
    PASSES,
    JawWindow,
    find_passage,
)
from verify.cli import main
from verify.kinds.string_bodies.check import check_string_bodies, string_bodies_model
from verify.scenario import ScenarioError, load_scenario
from verify.sweeps import run_sweep


@pytest.fixture(scope="module")
def cuboid_sweep():
    return run_sweep(load_scenario("cuboids"), [0.0, 2.0, 4.0, 4.9, 6.0, 10.0], tolerance=0.02, progress=False)


def test_paper_cuboids_thresholds(cuboid_sweep):
    t = {b.key: b for b in cuboid_sweep.critical.values()}
    assert all(b.kind == "upper" and b.monotone for b in t.values())  # held below, not held above
    # By hand: the face on its side needs 2T + d >= b, i.e. d >= 45.1 - 40 = 5.1 (Eq. 28, exact in
    # the model: upright it needs L >= b, in the gap d >= a = 25.1, and tilting only widens it).
    assert t["body_held"].lo <= 5.1 <= t["body_held"].hi and t["body_held"].width <= 0.02
    # Eq. 26: the string (diameter 5.0) passes the gap iff d >= 5.0; Eq. 38 with d_soft = d - 4.8: 9.8.
    assert t["string_caged"].lo <= 5.0 <= t["string_caged"].hi
    assert t["soft_deformation"].lo <= 9.8 <= t["soft_deformation"].hi
    # The grasp ends where the string escapes: Eq. 39's 5.0 lies inside the bracket.
    assert t["grasp"].lo <= 5.0 <= t["grasp"].hi and t["grasp"].hi < 5.1
    assert cuboid_sweep.findings == []
    cons = cuboid_sweep.conservativeness_by_verdict_mm["grasp"]["upper"]
    assert cons["at_least"] <= 0.0 <= cons["at_most"] < 0.02
    # The body's own closed-form bound is Eq. 28's 5.1, inside the body's bracket.
    cons = cuboid_sweep.conservativeness_by_verdict_mm["body_held"]["upper"]
    assert cons["at_least"] <= 0.0 <= cons["at_most"] < 0.02


def test_paper_cuboids_closed_form_never_refuted(cuboid_sweep):
    # Eq. 39 (d_tip < 5.0) and Eq. 40 (d_tip < 9.8) are sufficient: where they hold, the verifier
    # must not refute, and here it proves them.
    held = {"rigid_caging": 0, "soft_deformation": 0, "grasp": 0}
    for row in cuboid_sweep.rows:
        for key in held:
            if row.closed_form[key]:
                held[key] += 1
                assert row.numeric[key] == "proven", (row.d, key)
    # The rows 0, 2, 4 and 4.9 mm lie below Eq. 39's 5.0 mm, and 6 mm also below Eq. 40's 9.8 mm.
    assert held == {"rigid_caging": 4, "soft_deformation": 5, "grasp": 4}, held
    by_d = {row.d: row.numeric for row in cuboid_sweep.rows}
    assert by_d[4.0]["grasp"] == "proven"  # the paper's grasp
    assert by_d[6.0]["body_held"] == "refuted" and by_d[6.0]["string_caged"] == "refuted"
    assert by_d[6.0]["soft_deformation"] == "proven"
    assert by_d[10.0]["soft_deformation"] == "refuted"


def test_cylinder_by_hand():
    # The cylinders scenario: D = 32, length 45, r_string = 5, L = 30.7, T = 20.
    # End disc: D > L, so it cannot lie in the box; with its top at the upper part (centre at
    # y = L - D/2 = 14.7) its cap hangs 16 - 14.7 = 1.3 mm below the tips, a chord of
    # 2 sqrt(16^2 - 14.7^2) = 2 sqrt(L (D - L)) = 2 sqrt(30.7 * 1.3) = 12.6349 mm; the box is
    # 2T + d >= 40 > 32 wide. So the disc passes iff d >= 12.6349. The side rectangle's short side
    # 32 > L too: it passes only through the gap. The string (10 mm) escapes first: grasp < 10.
    model = string_bodies_model(load_scenario("cylinders"))
    assert 2 * math.sqrt(30.7 * 1.3) == pytest.approx(12.6349, abs=1e-4)
    disc = model.sections[0]
    assert find_passage(disc, JawWindow(30.7, 20.0, 12.60)).verdict == NEVER
    assert find_passage(disc, JawWindow(30.7, 20.0, 12.67)).verdict == PASSES
    side = model.sections[1]
    assert find_passage(side, JawWindow(30.7, 20.0, 20.0)).verdict == NEVER
    r = check_string_bodies(model, 9.9)
    assert r.verdict["grasp"] == "proven"
    r = check_string_bodies(model, 10.1)
    assert r.verdict["body_held"] == "proven" and r.verdict["string_caged"] == "refuted"
    assert r.verdict["grasp"] == "refuted"
    # Our closed form keeps the paper's Eq. 32 for the side rectangle: 4.07 mm, sound but 5.9 mm short.
    cf = cylinder_string_conditions(
        CylinderStringParameters(D=32, length=45, r_string=5, L=30.7, T=20, soft_offset=4.8)
    )
    assert cf.grasp.upper == pytest.approx(4.0665, abs=1e-4) and cf.grasp.upper_binding == "side Eq. 32"


def test_spheres_scenario():
    # D = 30 <= L = 30.7 with T = 12: held iff 2T + d < 30, i.e. d < 6.0 (the gap alone needs 30);
    # string 8.0, soft 8.0 + 4.8 = 12.8. The body binds.
    cf = sphere_string_conditions(SphereStringParameters(D=30, r_string=4, L=30.7, T=12, soft_offset=4.8))
    assert cf.grasp.upper == pytest.approx(6.0) and cf.grasp.upper_binding == "disc (box)"
    model = string_bodies_model(load_scenario("spheres"))
    assert check_string_bodies(model, 5.95).verdict["grasp"] == "proven"
    r = check_string_bodies(model, 6.05)
    assert r.verdict["body_held"] == "refuted" and r.verdict["string_caged"] == "proven"


def _write(tmp_path, obj: str, hand: str = 'type = "parallel-gripper"\nL = 30.7\nT = 20.0\n') -> str:
    path = tmp_path / "s.toml"
    path.write_text(f'name = "s"\nparameter = "d_tip"\n[object]\n{obj}\n[hand]\n{hand}\n')
    return str(path)


@pytest.mark.parametrize(
    "obj,match",
    [
        ('shape = "cuboids"\na = -25.1\nb = 45.1\nc = 55.2\nr_string = 2.5', "a: must be a finite number > 0"),
        ('shape = "spheres"\nD = 0.0\nr_string = 2.5', "D: must be a finite number > 0"),
        ('shape = "cylinders"\nD = 30.0\nr_string = 2.5', "missing key 'length'"),
        ('shape = "spheres"\nD = 30.0\nr_string = 2.5\nradius = 3.0', "unknown key"),
        ('shape = "pyramids"\nD = 30.0\nr_string = 2.5', "shape: must be one of"),
        ('shape = "spheres"\nD = 30.0\nr_string = "thick"', "r_string: must be a finite number > 0"),
    ],
)
def test_bad_objects(tmp_path, obj, match):
    with pytest.raises(ScenarioError, match=match):
        string_bodies_model(load_scenario(_write(tmp_path, obj)))


def test_bad_hand_and_cli_errors(tmp_path, capsys):
    path = _write(
        tmp_path, 'shape = "spheres"\nD = 30.0\nr_string = 2.5', 'type = "parallel-gripper"\nL = 30.7\nT = -1.0'
    )
    with pytest.raises(ScenarioError, match="T: must be a finite number > 0"):
        string_bodies_model(load_scenario(path))
    path = _write(
        tmp_path,
        'shape = "spheres"\nD = 30.0\nr_string = 2.5',
        'type = "parallel-gripper"\nL = 30.7\nT = 1.0\nfinger_radius = 3.0',
    )
    assert main(["check", path, "--d", "4"]) == 2
    assert "unknown key" in capsys.readouterr().err
    assert main(["check", "spheres", "--d", "-1"]) == 2
    assert "d_tip is a distance: it must be >= 0 mm" in capsys.readouterr().err
    assert main(["check", "spheres", "--d", "4", "--resolution", "0"]) == 2
    assert "resolution must be" in capsys.readouterr().err


def test_unsorted_cuboid_sides_are_sorted(tmp_path):
    # The paper's a <= b <= c may be given in any order (the sides can be exchanged).
    m = string_bodies_model(
        load_scenario(_write(tmp_path, 'shape = "cuboids"\na = 55.2\nb = 25.1\nc = 45.1\nr_string = 2.5'))
    )
    assert (m.sections[0].width, m.sections[0].height) == (25.1, 45.1)


def test_cli_check_conditions_sweep(capsys):
    assert main(["check", "cuboids", "--d", "4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["parameter"] == "d_tip" and doc["verdict"]["grasp"] == "proven"
    assert doc["sections"][0]["verdict"] == "never passes"
    assert main(["check", "spheres", "--d", "7"]) == 0
    out = capsys.readouterr().out
    assert "body held (Eqs. 27-36)           refuted" in out and "checked exactly" in out
    for name in ("cylinders", "spheres"):
        assert main(["conditions", name, "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["parameter"] == "d_tip" and doc["grasp"]["upper"] > 0
    assert main(["sweep", "spheres", "--from", "5", "--to", "7", "--step", "1", "--tolerance", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "body_held[disc]" in out and "gives away" in out


def test_cli_sweep_json_and_plot(capsys, tmp_path):
    out = tmp_path / "sweep.png"
    assert main(["sweep", "spheres", "--from", "5", "--to", "7", "--step", "2", "--json", "--plot", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    t = doc["thresholds"]["grasp"]
    assert t["lo"] <= 6.0 <= t["hi"] and t["width"] <= 0.1  # the default --tolerance, 0.1 mm
    assert [r["numeric"]["grasp"] for r in doc["rows"]] == ["proven", "refuted"]  # d_tip = 5, 7
    assert out.stat().st_size > 0
    assert main(["plot", "spheres", "--d", "4", "--out", str(tmp_path / "x.png")]) == 2
    assert "`plot` is not available for 'spheres'" in capsys.readouterr().err
