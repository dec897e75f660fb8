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
    still = _file(tmp_path, 'name = "still"\n[object]\nshape = "disc"\nradius = 20.0\n[hand]\ntype = "fingers"\n'
                            '[[hand.finger]]\norigin = [27.0, 0.0]\nr_rigid = 7.0\n'
                            '[[hand.finger]]\norigin = [-27.0, 0.0]\nr_rigid = 7.0\n')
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
