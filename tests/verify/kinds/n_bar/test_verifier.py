"""The n-bar verifier (verify/kinds/n_bar/): brackets against Eq. 25, the strap's closed form, scenarios, CLI (mm)."""

import math
import re

import pytest

from conditions.four_bar import FourBarParameters, four_bar_conditions
from conditions.strap import critical_opening
from cspace.nbar import LoopParameters, stadium_loop
from tests.helpers.shapes import FOUR_BAR
from verify.cli import main
from verify.kinds.n_bar import NBarVerifier
from verify.kinds.n_bar.setting import LoopSetting, decide, exact_witness_clearance, loop_setting
from verify.scenario import ScenarioError, load_scenario
from verify.sweeps import run_sweep

FOUR = FourBarParameters(**FOUR_BAR)


@pytest.mark.parametrize("key, end", [("rigid_caging", "upper"), ("soft_deformation", "lower")])
def test_four_bar_brackets_contain_eq25(key, end):
    # Eq. 25: 81.9 < d_mn <= 95.6 (conditions/four_bar.py, root of Eq. 46 in Eq. 44).
    ranges = four_bar_conditions(FOUR)
    exact = getattr(getattr(ranges, key), end)
    sweep = run_sweep(
        load_scenario("four-bar-nbar"), [exact - 1.3, exact + 1.7], tolerance=0.4, time_limit=60, progress=False
    )
    (b,) = [b for b in sweep.critical.values() if b.key == key]
    assert b.lo <= exact <= b.hi and b.hi - b.lo <= 0.4
    assert round(exact, 1) == (95.6 if key == "rigid_caging" else 81.9)


@pytest.mark.parametrize("l, t, r", [(319.6, 3.7, 7.0), (250.0, 2.0, 5.0)])
def test_strap_closed_form_against_many_link_loops(l, t, r):  # noqa: E741 - the paper's l
    # A loop of n links of total length l is one shape of the strap, so its critical opening
    # D_n <= (l - 2 pi (r + t)) / 2; the stadium construction shows D_n >= D_strap - O(a^2 / rho).
    strap = critical_opening(l, t, r)
    rho = r + t
    gaps = []
    for n in (16, 64, 256):
        p = LoopParameters(n, l / n, t)
        setting = LoopSetting("n_bar", p, r, r)
        assert decide(setting, strap + 0.01, rho).status == "empty"  # perimeter bound
        # the largest opening (0.1 mm steps) at which the explicit stadium loop is a witness
        d = strap
        while exact_witness_clearance(p, stadium_loop(p, d, rho), d, rho) is None:
            d -= 0.1
        gaps.append(strap - d)
        a = l / n
        # The stadium's radius is R = sqrt(rho^2 + a^2/4) ~ rho + a^2/(8 rho), which costs
        # pi (R - rho) of the opening: the construction's gap, by hand.
        assert strap - d <= math.pi * a * a / (8 * rho) + 0.2
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 0.3


def test_scenarios_and_cli(capsys):
    assert main(["conditions", "five-bar"]) == 0
    out = capsys.readouterr().out
    assert "NECESSARY (not sufficient): d_mn <= 126.2" in out and "SUFFICIENT:" in out
    assert main(["check", "four-bar-nbar", "--d", "88.8"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"caging-based grasp +proven", out) and "holds at 88.8 mm" in out
    assert main(["check", "strap", "--d", "126.5"]) == 0
    assert re.search(r"rigid-part caging +refuted", capsys.readouterr().out)
    assert NBarVerifier(load_scenario("six-bar")).setting.loop.n == 6
    assert main(["sweep", "four-bar-nbar", "--from", "94", "--to", "97", "--step", "1.5", "--tolerance", "0.5"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"rigid_caging_upper +\[9[45]\.\d+, 9[56]\.\d+\]", out)
    assert re.search(r"rigid_caging upper end gives away -\d\.\d+ \.\. \d\.\d+ mm", out)  # Eq. 25 inside
    assert main(["plot", "five-bar", "--d", "90", "--out", "x.png"]) == 2  # no (x, y, theta) slice of a loop


@pytest.mark.parametrize(
    "obj, match",
    [
        ('shape = "n_bar"\nn = 5\na = 60.0\nt = 3.0\nfoo = 1', "unknown key"),
        ('shape = "n_bar"\nn = 3\na = 60.0\nt = 3.0', "integer >= 4"),
        ('shape = "n_bar"\nn = 5\nt = 3.0', "missing key 'a'"),
        ('shape = "strap"\nl = 300.0\nt = 3.0\nlinks = 2', "links"),
        ('shape = "strap"\nl = 300.0\nt = 3.0\nlinks = 100000', "links"),
        ('shape = "n_bar"\nn = 100000\na = 60.0\nt = 3.0', "limited to n <= 12"),
    ],
)
def test_bad_scenarios(tmp_path, obj, match):
    f = tmp_path / "loop.toml"
    f.write_text(
        f'name = "x"\nparameter = "d_mn"\n[object]\n{obj}\n[hand]\ntype = "two-finger"\nr_rigid = 7.0\nr_soft = 10.0\n'
    )
    with pytest.raises(ScenarioError, match=match):
        loop_setting(load_scenario(f))
    assert main(["check", str(f), "--d", "50"]) == 2


def test_soft_radius_below_rigid_names_the_hand(tmp_path):
    f = tmp_path / "loop.toml"
    f.write_text(
        'name = "x"\nparameter = "d_mn"\n[object]\nshape = "n_bar"\nn = 5\na = 60.0\nt = 3.0\n'
        '[hand]\ntype = "two-finger"\nr_rigid = 7.0\nr_soft = 5.0\n'
    )
    with pytest.raises(ScenarioError, match=r"\[hand\]: r_soft: must be >= r_rigid"):
        loop_setting(load_scenario(f))
