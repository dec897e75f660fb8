"""Bad input found by review: each is refused with a message naming the problem, or answered soundly."""

import pytest
from shapely.geometry import box

from cspace.shapes import ObjectModel
from verify.cli import main
from verify.kinds.polygon.check import PROVEN, REFUTED, UNKNOWN, check_scenario
from verify.scenario import ScenarioError, load_scenario

_SQUARE = """name = "sq"
parameter = "d_mn"
[object]
shape = "rectangle"
width = 30.0
height = 30.0
[soft]
offset = 4.0
{soft}
[hand]
type = "two-finger"
r_rigid = 1.0
{extra}
"""


@pytest.mark.parametrize("quad_segs", [0, -3, 2.5, True])
def test_soft_offset_needs_whole_positive_quad_segs(tmp_path, quad_segs):
    # shapely treats quad_segs <= 1 as one segment per corner (a chamfer), while the arc error
    # r (1 - cos(pi / (4 q))) ignores the sign of q: q = -3 would claim 0.136 mm for a real 1.17 mm.
    f = tmp_path / "sq.toml"
    f.write_text(_SQUARE.format(soft=f"quad_segs = {str(quad_segs).lower()}", extra=""))
    with pytest.raises(ScenarioError, match=r"\[soft\]: quad_segs: .*integer >= 1"):
        load_scenario(f).object_model()
    with pytest.raises(ValueError, match="quad_segs"):
        ObjectModel(box(-1, -1, 1, 1), box(-1, -1, 1, 1), 0.0).with_soft(offset=1.0, quad_segs=quad_segs)


@pytest.mark.parametrize(
    "extra, match",
    [
        ('[grid]\nresolution = "fine"', r"\[grid\]: resolution: must be a number from 0.001 to 1000 \(mm\)"),
        ("[grid]\nangle_resolution = 1e-320", r"\[grid\]: angle_resolution: must be a number from 0.001 to 90"),
        (
            "[sweep]\nfrom = 1.0\nto = 2.0\nstep = true",
            r"\[sweep\]: step: must be a number from 1e-06 to 1e\+06 \(mm\)",
        ),
        ('[pose]\nx = "abc"', r"\[pose\]: x: must be a finite number"),
    ],
)
def test_table_values_must_be_numbers(tmp_path, extra, match):
    f = tmp_path / "sq.toml"
    f.write_text(_SQUARE.format(soft="", extra=extra))
    with pytest.raises(ScenarioError, match=match):
        load_scenario(f)


def test_huge_settings_and_zero_cells_are_errors(capsys):
    assert main(["check", "cross", "--d", "1e308"]) == 2
    assert "--d must be a number from -1e+06 to 1e+06 mm, got 1e+308" in capsys.readouterr().err
    assert main(["check", "disc-3f", "--d", "1e200"]) == 2
    assert "--d must be a number from -1e+06 to 1e+06 mm" in capsys.readouterr().err
    cross = load_scenario("cross")
    for kw, match in [
        ({"resolution": 0.0}, "resolution"),
        ({"angle_resolution": 0.0}, "angle resolution"),
        ({"memory_budget_gb": 0.0}, "memory budget"),
    ]:
        with pytest.raises(ValueError, match=match):  # 0 is an error, not "use the scenario's"
            check_scenario(cross, 65.0, **kw)


def test_threshold_not_claimed_at_zero_when_unknown_there():
    # A verdict held below 0.05 mm, refuted from 0.0605 mm, and undecided at 0 even after settling: no
    # bracket may rest on d = 0, and the one found still bounds the threshold from both sides.
    from tests.helpers.toy_verifier import ToyVerifier
    from verify.sweeps import run_sweep

    toy = ToyVerifier(load_scenario("disc-3f"), truth=lambda d: d < 0.05, undecided=lambda d: d == 0.0)
    sweep = run_sweep(toy, [0.0, 0.02, 1.0], tolerance=0.01, progress=False)
    assert sweep.rows[0].numeric["grasp"] == UNKNOWN
    b = sweep.critical["grasp_upper"]
    assert 0.02 <= b.lo < 0.05 <= b.hi <= 0.0605 + 0.01 and b.v_lo == PROVEN and b.v_hi == REFUTED
