"""The setting printed is the setting verified: fixed hands, radius sweeps, settings of any number type (mm)."""

import numpy as np
import pytest

from verify.cli import main
from verify.interface import verifier_for
from verify.scenario import load_scenario

DISC = 'name = "disc"\n[object]\nshape = "disc"\nradius = 20.0\n[hand]\ntype = "three-finger"\nr_rigid = 7.0\n'


def _file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_a_fixed_hand_is_verified_at_its_own_setting_only(tmp_path, capsys):
    fixed = _file(tmp_path, DISC + "setting = 28.0\n")
    v = verifier_for(load_scenario(fixed))
    assert v.scenario.fixed_setting == 28.0
    assert v.validate_setting(28.0) == 28.0
    with pytest.raises(ValueError, match="fixed at d = 28 mm.*d = 58 mm cannot be verified"):
        v.check(58.0)
    # Every command that takes --d refuses it (one line, exit 2); without --d the hand's own setting is used.
    for command in (["check", fixed, "--d", "58"], ["plot", fixed, "--d", "58", "--out", str(tmp_path / "a.png")]):
        assert main(command) == 2
        assert "fixed at d = 28 mm" in capsys.readouterr().err
    assert main(["check", fixed, "--fast", "--resolution", "1", "--angle-resolution", "2"]) == 0
    assert "d = 28 mm" in capsys.readouterr().out
    assert main(["check", fixed, "--d", "28", "--fast", "--resolution", "1", "--angle-resolution", "2"]) == 0


def test_fingers_that_do_not_move_are_a_fixed_hand_at_zero(tmp_path):
    still = _file(
        tmp_path,
        'name = "still"\n[object]\nshape = "disc"\nradius = 20.0\n[hand]\ntype = "fingers"\n'
        "[[hand.finger]]\norigin = [27.0, 0.0]\nr_rigid = 7.0\n"
        "[[hand.finger]]\norigin = [-27.0, 0.0]\nr_rigid = 7.0\n",
    )
    v = verifier_for(load_scenario(still))
    assert v.scenario.fixed_setting == 0.0
    with pytest.raises(ValueError, match="is fixed at d = 0 mm"):
        v.check(3.0)


def test_a_radius_sweep_needs_its_setting(tmp_path):
    from verify.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r"\[hand\]: setting: a sweep of the finger radius .* needs"):
        load_scenario(_file(tmp_path, DISC + 'swept = "r_rigid"\n'))
    s = load_scenario(_file(tmp_path, DISC + 'swept = "r_rigid"\nsetting = 28.0\n'))
    assert s.fixed_setting is None and s.parameter == "r_rigid"


@pytest.mark.parametrize("d", [np.float64(65.0), np.float32(65.0), np.int64(65), 65, 65.0])
def test_a_setting_of_any_real_number_type_is_taken(d):
    v = verifier_for(load_scenario("cross"))
    assert v.validate_setting(d) == 65.0 and type(v.validate_setting(d)) is float


@pytest.mark.parametrize("d", [True, np.bool_(True), "65", [65.0], None, float("nan"), float("inf")])
def test_a_setting_that_is_not_a_finite_number_is_refused(d):
    v = verifier_for(load_scenario("cross"))
    with pytest.raises(ValueError, match="must be a finite number"):
        v.validate_setting(d)


@pytest.mark.parametrize("soft, needle", [(True, "got True"), ("2 mm", "got str"), ([1.0], "got list")])
def test_the_api_refuses_what_is_not_geometry_or_a_number(soft, needle):
    from shapely.geometry import box

    import verify
    from cspace.hands import two_finger_hand

    with pytest.raises(verify.ScenarioError, match=needle):
        verify.check(box(-10, -10, 10, 10), soft, two_finger_hand(5.0), d=30.0)
    with pytest.raises(verify.ScenarioError, match="hand must be a cspace.hands.Hand"):
        verify.check(box(-10, -10, 10, 10), None, "two fingers", d=30.0)
    with pytest.raises(verify.ScenarioError, match="rigid part must be a shapely Polygon"):
        verify.check([(0, 0), (1, 0), (1, 1)], None, two_finger_hand(5.0), d=30.0)


def test_an_unwritable_numba_cache_folder_of_the_user_s_is_replaced(tmp_path):
    from cspace.config import configure_numba_cache

    (tmp_path / "a-file").write_text("not a folder")  # no one, not even root, makes a folder inside a file
    bad = str(tmp_path / "a-file" / "cache")
    env = {"NUMBA_CACHE_DIR": bad}
    configure_numba_cache(str(tmp_path), environ=env)  # tmp_path is writable: numba's in-tree cache works
    assert "NUMBA_CACHE_DIR" not in env
    good = {"NUMBA_CACHE_DIR": str(tmp_path / "mine")}
    assert configure_numba_cache(str(tmp_path), environ=good) is None
    assert good["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")


def test_wkt_with_z_and_outputs_that_cannot_be_are_refused(tmp_path, capsys):
    from cspace.shapes import GeometryError, from_wkt

    with pytest.raises(GeometryError, match="z coordinates"):
        from_wkt("POLYGON Z ((0 0 1, 10 0 1, 10 10 1, 0 0 1))")
    (tmp_path / "dangling.toml").symlink_to(tmp_path / "nowhere.toml")
    assert main(["init", str(tmp_path / "dangling.toml")]) == 2
    assert "symbolic link to nothing" in capsys.readouterr().err
    assert main(["plot", "cross", "--d", "65", "--out", str(tmp_path / "s.png"), "--gif", str(tmp_path / "a.gif")]) == 2
    assert "--gif draws an escape's animation" in capsys.readouterr().err


def test_a_verdict_is_no_truth_value_and_a_result_prints_in_one_line():
    from verify.verdicts import Verdict

    v = verifier_for(load_scenario("disc-3f"), resolution=1.0, angle_resolution=2.0)
    result = v.check(28.0, keys=("rigid_caging", "soft_deformation", "grasp"))
    assert result.verdict["grasp"] == Verdict.PROVEN  # by hand: 27 <= r_d < 29
    for verdict in (Verdict.PROVEN, Verdict.REFUTED):
        with pytest.raises(TypeError, match="not a truth value"):
            bool(verdict)
    text = str(result)
    assert (
        "\n" not in text and len(text) < 200 and text.startswith("disc-3f at r_d = 28 mm: ") and "grasp proven" in text
    )


@pytest.mark.parametrize(
    "name, needle",
    [
        ("four-bar", "four links of 79.9 mm between joints, 7.4 mm thick"),
        ("five-bar", "5 links of a = 63.92 mm"),
        ("cuboids", "a x b face 25.1 x 45.1 mm"),
    ],
)
def test_every_kind_says_its_object_s_size(name, needle):
    lines = verifier_for(load_scenario(name)).object_lines()
    assert len(lines) == 1 and lines[0].startswith("object: ") and needle in lines[0]
