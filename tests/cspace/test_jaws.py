"""Bodies on a string, verified numerically: jaw window (cspace.jaws), its verdicts (verify.kinds.string_bodies.check).

Lengths in mm, angles in degrees. The window W(d) is the box |x| <= T + d/2,
0 <= y <= L with the tip gap |x| <= d/2 open below it (cspace/jaws.py).
"""

import json
import math
import random

import numpy as np
import pytest

from conditions.round_bodies import (
    CylinderStringParameters,
    SphereStringParameters,
    cylinder_string_conditions,
    disc_bound,
    disc_bound_case,
    sphere_string_conditions,
)
from conditions.string_bodies import (
    CuboidStringParameters,
    diagonal_bound,
    lateral_bound,
    longitudinal_bound,
    tip_gap_bound,
)
from cspace.jaws import (
    NEVER,
    PASSES,
    CrossSection,
    JawWindow,
    containment_margin,
    find_passage,
    section_polygon,
    window_polygon,
)
from verify.cli import main
from verify.kinds.string_bodies.check import check_string_bodies, string_bodies_model
from verify.scenario import ScenarioError, load_scenario
from verify.sweeps import run_sweep

PAPER_L, PAPER_T = 30.7, 20.0
FACE = CrossSection.rectangle("a x b face", 25.1, 45.1)


# --- the paper's cuboids (Eqs. 26-40) --------------------------------------------------------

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
    for row in cuboid_sweep.rows:
        for key in ("rigid_caging", "soft_deformation", "grasp"):
            if row.closed_form[key]:
                assert row.numeric[key] == "proven", (row.d, key)
    by_d = {row.d: row.numeric for row in cuboid_sweep.rows}
    assert by_d[4.0]["grasp"] == "proven"  # the paper's grasp
    assert by_d[6.0]["body_held"] == "refuted" and by_d[6.0]["string_caged"] == "refuted"
    assert by_d[6.0]["soft_deformation"] == "proven"
    assert by_d[10.0]["soft_deformation"] == "refuted"


def test_paper_terms_match_the_window():
    # Eq. 28's 5.1 is where the face on its side just fits: at d = 5.1 the centred pose touches both sides.
    w = JawWindow(PAPER_L, PAPER_T, 5.1)
    assert containment_margin(FACE, w, (0.0, PAPER_L / 2, 90.0))[0] == pytest.approx(0.0, abs=1e-9)
    assert find_passage(FACE, JawWindow(PAPER_L, PAPER_T, 5.08)).verdict == NEVER
    assert find_passage(FACE, JawWindow(PAPER_L, PAPER_T, 5.12)).verdict == PASSES
    # Eq. 36's min d1 = a = 25.1: standing in the gap. Eq. 36 binds at theta_1 = 0 in the model too.
    tall = JawWindow(10.0, 1.0, 25.2)  # a box too low and narrow for the face: only the gap is left
    r = find_passage(FACE, tall)
    assert r.verdict == PASSES and r.witness[1] < 0
    assert find_passage(FACE, JawWindow(10.0, 1.0, 25.0)).verdict == NEVER


def test_paper_closed_form_sufficient_on_random_cuboids():
    # Eqs. 27, 28, 32, 36 (the body's part of Eq. 37) are sufficient in the window model: just
    # below their bound no pose fits. Seeded random measures.
    rng = random.Random(7)
    tested = 0
    while tested < 12:
        a, b = sorted((rng.uniform(5, 60), rng.uniform(5, 60)))
        L, T = rng.uniform(5, 60), rng.uniform(0.5, 25)
        p = CuboidStringParameters(a=a, b=b, c=b, r_string=50, L=L, T=T, soft_offset=0)
        bound = min(longitudinal_bound(p), lateral_bound(p), diagonal_bound(p), tip_gap_bound(p))
        if not (math.isfinite(bound) and bound > 0.05):
            continue
        tested += 1
        r = find_passage(CrossSection.rectangle("f", a, b), JawWindow(L, T, bound - 0.05), max_depth=10)
        assert r.verdict != PASSES, (a, b, L, T, bound, r.witness)


# --- cases known by hand -----------------------------------------------------------------------

def test_square_bigger_than_window_never_passes():
    # A 62 x 62 square at d = 10, L = 30.7, T = 20: the box (50 x 30.7, diagonal 58.7) is smaller
    # than the square in both directions and the gap is 10 wide. The square contains the disc of
    # diameter 62 about its centre, and that disc fits nowhere: it is higher than the box plus
    # any dip (62 > 2L = 61.4, so its centre would be below the tips and its widest row, 62 mm,
    # in the 10 mm gap). So no pose of the square fits: never passes.
    square = CrossSection.rectangle("square", 62.0, 62.0)
    r = find_passage(square, JawWindow(PAPER_L, PAPER_T, 10.0))
    assert r.verdict == NEVER and r.unknown_boxes == 0 and r.witness is None
    assert math.hypot(2 * PAPER_T + 10.0, PAPER_L) < 62.0


def test_sphere_smaller_than_gap_passes():
    # A sphere of diameter 8 and a 10 mm tip gap under a box only L = 3.5 high: the disc cannot stay
    # in the box (8 > 2L, so its centre is below the tips and its widest row is in the gap), but it
    # stands in the gap with 1 mm on each side (centre x = 0, y <= -4), so it passes; the witness
    # is checked exactly and lies below the tips.
    disc = CrossSection.disc("disc", 8.0)
    r = find_passage(disc, JawWindow(3.5, 2.0, 10.0), resolution=1.0)
    assert r.verdict == PASSES and r.witness_margin_mm > 0 and r.witness[1] < 0
    assert window_polygon(r.window, 30.0).contains(section_polygon(r.section, r.witness))
    # By the same argument a gap narrower than the disc holds it: disc_bound = D for D > 2L.
    assert disc_bound(8.0, 3.5, 2.0) == 8.0
    assert find_passage(disc, JawWindow(3.5, 2.0, 7.9)).verdict == NEVER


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
    cf = cylinder_string_conditions(CylinderStringParameters(D=32, length=45, r_string=5, L=30.7, T=20,
                                                             soft_offset=4.8))
    assert cf.grasp.upper == pytest.approx(4.0665, abs=1e-4) and cf.grasp.upper_binding == "side Eq. 32"


@pytest.mark.parametrize("D,L,T,state", [(30.0, 30.7, 12.0, "box"), (36.0, 30.7, 20.0, "tip gap dip"),
                                         (31.5, 30.7, 6.0, "box"), (70.0, 30.7, 20.0, "tip gap"),
                                         (45.0, 30.7, 20.0, "tip gap dip")])
def test_disc_closed_form_is_exact(D, L, T, state):
    bound, got = disc_bound_case(D, L, T)
    assert got == state
    disc = CrossSection.disc("disc", D)
    if bound - 0.03 > 0:
        assert find_passage(disc, JawWindow(L, T, bound - 0.03)).verdict == NEVER
    assert find_passage(disc, JawWindow(L, T, max(bound, 0.0) + 0.03)).verdict == PASSES


def test_spheres_scenario():
    # D = 30 <= L = 30.7 with T = 12: held iff 2T + d < 30, i.e. d < 6.0 (the gap alone needs 30);
    # string 8.0, soft 8.0 + 4.8 = 12.8. The body binds.
    cf = sphere_string_conditions(SphereStringParameters(D=30, r_string=4, L=30.7, T=12, soft_offset=4.8))
    assert cf.grasp.upper == pytest.approx(6.0) and cf.grasp.upper_binding == "disc (box)"
    model = string_bodies_model(load_scenario("spheres"))
    assert check_string_bodies(model, 5.95).verdict["grasp"] == "proven"
    r = check_string_bodies(model, 6.05)
    assert r.verdict["body_held"] == "refuted" and r.verdict["string_caged"] == "proven"


# --- the margin against shapely ------------------------------------------------------------------

@pytest.mark.parametrize("section", [FACE, CrossSection.rectangle("r", 8.0, 3.0), CrossSection.disc("disc", 12.0)])
def test_margin_sign_and_size_against_shapely(section):
    rng = np.random.default_rng(3)
    w = JawWindow(20.0, 6.0, 7.0)
    region = window_polygon(w, 200.0)
    poses = np.column_stack([rng.uniform(-14, 14, 400), rng.uniform(-15, 22, 400), rng.uniform(0, 180, 400)])
    m = containment_margin(section, w, poses)
    poly_error = 0.5 * section.width * (1 - math.cos(math.pi / 256)) if section.kind == "disc" else 0.0
    for pose, mi in zip(poses, m, strict=True):
        placed = section_polygon(section, pose, quad_segs=64)
        if mi > 1e-6 + poly_error:
            assert region.contains(placed)
            # positive margin is a lower bound of the distance to the jaws (W's boundary)
            assert mi <= region.exterior.distance(placed) + 1e-9 + poly_error
        elif mi < -1e-6:
            assert not region.buffer(-poly_error - 1e-9).contains(placed)


def test_margin_is_lipschitz_in_the_pose():
    # |m(p) - m(p')| <= |dxy| + R |dtheta| (radians): the bound the certified boxes rely on.
    rng = np.random.default_rng(5)
    w = JawWindow(PAPER_L, PAPER_T, 6.0)
    p = np.column_stack([rng.uniform(-25, 25, 300), rng.uniform(-25, 31, 300), rng.uniform(0, 180, 300)])
    step = np.column_stack([rng.uniform(-0.5, 0.5, 300), rng.uniform(-0.5, 0.5, 300), rng.uniform(-2, 2, 300)])
    m0, m1 = containment_margin(FACE, w, p), containment_margin(FACE, w, p + step)
    bound = np.hypot(step[:, 0], step[:, 1]) + FACE.radius * np.radians(np.abs(step[:, 2]))
    assert np.all(np.abs(m1 - m0) <= bound + 1e-9)


# --- input errors --------------------------------------------------------------------------------

def _write(tmp_path, obj: str, hand: str = 'type = "parallel-gripper"\nL = 30.7\nT = 20.0\n') -> str:
    path = tmp_path / "s.toml"
    path.write_text(f'name = "s"\nparameter = "d_tip"\n[object]\n{obj}\n[hand]\n{hand}\n')
    return str(path)


@pytest.mark.parametrize("obj,match", [
    ('shape = "cuboids"\na = -25.1\nb = 45.1\nc = 55.2\nr_string = 2.5', "a: must be a finite number > 0"),
    ('shape = "spheres"\nD = 0.0\nr_string = 2.5', "D: must be a finite number > 0"),
    ('shape = "cylinders"\nD = 30.0\nr_string = 2.5', "missing key 'length'"),
    ('shape = "spheres"\nD = 30.0\nr_string = 2.5\nradius = 3.0', "unknown key"),
    ('shape = "pyramids"\nD = 30.0\nr_string = 2.5', "shape: must be one of"),
    ('shape = "spheres"\nD = 30.0\nr_string = "thick"', "r_string: must be a finite number > 0"),
])
def test_bad_objects(tmp_path, obj, match):
    with pytest.raises(ScenarioError, match=match):
        string_bodies_model(load_scenario(_write(tmp_path, obj)))


def test_bad_hand_and_cli_errors(tmp_path, capsys):
    path = _write(tmp_path, 'shape = "spheres"\nD = 30.0\nr_string = 2.5',
                  'type = "parallel-gripper"\nL = 30.7\nT = -1.0')
    with pytest.raises(ScenarioError, match="T: must be a finite number > 0"):
        string_bodies_model(load_scenario(path))
    path = _write(tmp_path, 'shape = "spheres"\nD = 30.0\nr_string = 2.5',
                  'type = "parallel-gripper"\nL = 30.7\nT = 1.0\nfinger_radius = 3.0')
    assert main(["check", path, "--d", "4"]) == 2
    assert "unknown key" in capsys.readouterr().err
    assert main(["check", "spheres", "--d", "-1"]) == 2
    assert "d_tip is a distance: it must be >= 0 mm" in capsys.readouterr().err
    assert main(["check", "spheres", "--d", "4", "--resolution", "0"]) == 2
    assert "resolution must be" in capsys.readouterr().err


def test_unsorted_cuboid_sides_are_sorted(tmp_path):
    # The paper's a <= b <= c may be given in any order (the sides can be exchanged).
    m = string_bodies_model(load_scenario(_write(tmp_path, 'shape = "cuboids"\na = 55.2\nb = 25.1\nc = 45.1\n'
                                                           'r_string = 2.5')))
    assert (m.sections[0].width, m.sections[0].height) == (25.1, 45.1)


@pytest.mark.parametrize("call,match", [
    (lambda: JawWindow(30.7, 20.0, -1.0), "d_tip must be"),
    (lambda: JawWindow(0.0, 20.0, 1.0), "L must be"),
    (lambda: CrossSection.rectangle("face", -3.0, 4.0), "face width must be"),
    (lambda: CrossSection("x", "triangle", 3.0, 3.0), "kind must be"),
    (lambda: find_passage(FACE, JawWindow(30.7, 20.0, 4.0), max_depth=40), "max_depth"),
    (lambda: find_passage(FACE, JawWindow(30.7, 20.0, 4.0), resolution=0.001, angle_resolution=0.01),
     "coarse boxes"),
    (lambda: containment_margin(FACE, JawWindow(30.7, 20.0, 4.0), [[0.0, 1.0]]), "poses"),
    (lambda: disc_bound(-1.0, 30.7, 20.0), "D"),
])
def test_bad_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- the CLI -------------------------------------------------------------------------------------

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
