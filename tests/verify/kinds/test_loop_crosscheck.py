"""Cross-validation of the two loop verifiers on the paper's four-bar (Eq. 25).

The 4D grid verifier (``four-bar``: cells over x, y, theta, phi; verify/kinds/four_bar/) and the
branch-and-bound over loop configurations (``four-bar-nbar``: joint centroid and link directions;
verify/kinds/n_bar/) decide the same questions for the same loop (a = 79.9, t = 3.7 mm) and hand
(r_rigid = 7, r_soft = 10.5 mm) by different methods. Their proofs must never contradict each other,
and away from Eq. 25's ends (81.926 and 95.628 mm, which both verifiers bracket) both must decide the
value that Eq. 23 gives exactly for the rhombus (see docs/kinds.md, the four-bar loop).
"""

import pytest

from conditions.four_bar import four_bar_conditions
from verify.kinds.four_bar.check import check_loop_scenario
from verify.kinds.n_bar.setting import check_loop, loop_setting
from verify.scenario import load_scenario
from verify.verdicts import PROVEN, REFUTED, UNKNOWN

GRID = load_scenario("four-bar")
BNB = load_scenario("four-bar-nbar")
RANGES = four_bar_conditions(GRID.closed_form_parameters())


def _expected(key: str, d: float) -> str:
    interval = RANGES.rigid_caging if key == "rigid_caging" else RANGES.soft_deformation
    return PROVEN if interval.contains(d) else REFUTED


# Openings (mm) at least 0.5 mm from both of Eq. 25's ends, on every side of each.
@pytest.mark.parametrize("d", [60.0, 80.5, 83.0, 88.8, 95.0, 96.5, 105.0])
def test_grid_and_branch_and_bound_agree_with_eq25(d):
    grid = check_loop_scenario(GRID, d)  # the scenario's cells: 1 mm x 1 degree x 1 degree
    bnb = check_loop(loop_setting(BNB), d, time_limit=20.0)
    for key in ("rigid_caging", "soft_deformation", "grasp"):
        verdicts = {grid.verdict[key], bnb.verdict[key]}
        assert verdicts != {PROVEN, REFUTED}, (key, d, grid.reasons[key], bnb.reasons[key])
        assert UNKNOWN not in verdicts, (key, d, grid.reasons[key], bnb.reasons[key])
    for key in ("rigid_caging", "soft_deformation"):
        assert grid.verdict[key] == bnb.verdict[key] == _expected(key, d), (key, d)
    assert grid.verdict["grasp"] == (PROVEN if RANGES.grasp.contains(d) else REFUTED)
