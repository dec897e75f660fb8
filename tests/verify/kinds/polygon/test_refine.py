"""Adaptive refinement of mixed cells (verify/kinds/polygon/refine.py).

Refined verdicts against answers known by hand, against uniform grids where those decide, and the
sweep's brackets with and without it.
"""

import math

import numpy as np
import pytest

from cspace.clearance import clearance
from tests.helpers.shapes import DISC_3F_CAGED_BELOW as CAGED_BELOW
from tests.helpers.shapes import DISC_3F_FREE_AT as FREE_AT
from tests.helpers.shapes import DISC_3F_SOFT_CAGED_BELOW as SOFT_CAGED_BELOW
from tests.helpers.shapes import DISC_3F_SOFT_FITS_AT as SOFT_FITS_AT
from tests.helpers.shapes import DISC_3F_r as r
from tests.helpers.shapes import c_ring_model, one_finger
from verify.kinds.polygon.check import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, check_setting
from verify.kinds.polygon.refine import RefineBudget, refine_cage, refine_pockets
from verify.scenario import load_scenario
from verify.sweeps import run_sweep
from verify.verdicts import Budget

# disc-3f: rigid disc R = 20 mm inside a soft disc of 22 mm, three rigid fingers r = 7 mm at r_d, 120 degrees
# apart. The rigid disc is free iff r_d >= R + r = 27; it is caged iff the gap between two fingers,
# sqrt(3) r_d - 2 r, is below 2 R: r_d < (2 R + 2 r) / sqrt(3) = 31.18. The soft disc fits among the
# fingers iff r_d - r >= 22, i.e. C'_free has configurations near the centre iff r_d >= 29, and they are
# caged (a pocket: C'_free_ICS not empty) while sqrt(3) r_d - 2 r < 44, i.e. r_d < 33.49 (tests/helpers/shapes.py).
COARSE = dict(resolution=1.0, angle_resolution=2.0)
BUDGET = RefineBudget(max_level=5, max_leaves=300_000)


@pytest.fixture(scope="module")
def disc():
    sc = load_scenario("disc-3f")
    return sc, sc.object_model(), sc.hand()


@pytest.mark.parametrize(
    "radius, expected",
    [
        (5.3, PROVEN),  # 2 r = 10.6 > g = 10: the finger cannot pass the slot, by 0.3 mm each side
        (4.7, REFUTED),  # 2 r = 9.4 < g = 10: it slides out through the slot
    ],
)
def test_c_ring_near_the_slot_width_is_decided_by_refinement(radius, expected):
    obj, hand = c_ring_model(10.0), one_finger(radius)
    coarse = check_setting(obj, hand, 0.0, (0, 0, 0), resolution=1.0, angle_resolution=4.0, eq10=False)
    assert coarse.verdict["rigid_caging"] == UNKNOWN  # 1 mm cells cannot tell 0.3 mm apart
    refined = refine_cage(obj, hand, coarse, BUDGET)
    assert refined.verdict["rigid_caging"] == expected
    assert refined.finest_cell_mm < 1.0 and refined.rounds > 0


@pytest.mark.parametrize("r_d", [26.5, 27.5, 28.5, 30.5, 31.0, 31.1, 31.3, 31.5, 32.5])
def test_refined_disc_verdicts_never_contradict_the_hand_truth(disc, r_d):
    sc, obj, hand = disc
    coarse = check_setting(obj, hand, r_d, sc.pose, **COARSE, eq10=False)
    refined = refine_cage(obj, hand, coarse, BUDGET).verdict
    truly_caged = FREE_AT <= r_d < CAGED_BELOW
    truly_grasped = FREE_AT <= r_d < SOFT_FITS_AT  # caged, and the soft layer squeezed throughout
    # Decided at every one of these settings (the nearest is 0.08 mm from a transition), and rightly.
    assert refined["rigid_caging"] == (PROVEN if truly_caged else REFUTED)
    if coarse.verdict["rigid_caging"] != UNKNOWN:  # decided by the grid: refinement keeps it
        assert refined["rigid_caging"] == coarse.verdict["rigid_caging"]
    if r_d in (31.1, 31.3):  # 0.08 and 0.12 mm from the transition
        assert coarse.verdict["rigid_caging"] == UNKNOWN
    assert refined["grasp"] != (REFUTED if truly_grasped else PROVEN)


def test_refined_verdicts_never_contradict_the_hand_truth_on_sampled_settings(disc):
    sc, obj, hand = disc
    rng = np.random.default_rng(1)
    cages_decided = escapes = pockets_found = 0
    for r_d in rng.uniform(30.6, 34.2, 12):
        coarse = check_setting(obj, hand, float(r_d), sc.pose, **COARSE)
        cage = refine_cage(obj, hand, coarse, BUDGET).verdict["rigid_caging"]
        eq10, _ = refine_pockets(obj, hand, coarse, RefineBudget(max_level=8), BUDGET)
        assert cage != (REFUTED if r_d < CAGED_BELOW else PROVEN), r_d
        cages_decided += cage != UNKNOWN
        if r_d >= SOFT_CAGED_BELOW:  # the soft disc escapes: no pocket may be claimed
            escapes += 1
            assert eq10 != REFUTED, r_d
        else:  # 29 <= r_d < 33.49: a pocket exists; finding it refutes Eq. 10
            pockets_found += eq10 == REFUTED
    # Something was decided: cages, samples where no pocket may be claimed, and pockets found.
    assert cages_decided > 0 and escapes > 0 and pockets_found > 0, (cages_decided, escapes, pockets_found)


@pytest.mark.parametrize("r_d", [30.0, 31.0, 31.5, 32.0])
def test_refined_agrees_with_a_finer_uniform_grid_where_that_decides(disc, r_d):
    sc, obj, hand = disc
    fine = check_setting(obj, hand, r_d, sc.pose, resolution=0.25, angle_resolution=0.5, eq10=False)
    refined = refine_cage(obj, hand, check_setting(obj, hand, r_d, sc.pose, **COARSE, eq10=False), BUDGET)
    compared = [
        key
        for key in ("rigid_caging", "soft_deformation", "grasp")
        if fine.verdict[key] != UNKNOWN and refined.verdict[key] != UNKNOWN
    ]
    for key in compared:
        assert refined.verdict[key] == fine.verdict[key], key
    assert compared, "neither side decides any verdict here: nothing was compared"


@pytest.mark.parametrize(
    "r_d, expected",
    [
        (28.9, EMPTY_AT_RESOLUTION),  # the soft disc does not fit among the fingers: no pocket
        (29.1, REFUTED),  # it fits, 0.1 mm to spare, and is caged: a pocket of C'_free_ICS
    ],
)
def test_eq10_pockets_are_settled_by_splitting(disc, r_d, expected):
    sc, obj, hand = disc
    coarse = check_setting(obj, hand, r_d, sc.pose, **COARSE)
    if coarse.verdict["eq10_soft_ics_empty"] == REFUTED:
        # The grid puts a cell centre on q_obj: its exact soft clearance is a point witness already.
        assert expected == REFUTED and "cell centre" in coarse.reasons["eq10_soft_ics_empty"]
        verdict, why = REFUTED, coarse.reasons["eq10_soft_ics_empty"]
    else:
        assert coarse.verdict["eq10_soft_ics_empty"] == UNKNOWN  # enclosed, but only mixed cells
        verdict, why = refine_pockets(obj, hand, coarse, RefineBudget(max_level=8))
    assert verdict == expected, why
    if verdict == REFUTED:  # the witness is soft-free: the true soft disc's centre is 22 + 7 mm clear
        x, y, th = (float(v.split()[0]) for v in why.split("(")[1].split(")")[0].split(","))
        # of each finger centre (up to the 3 decimals printed)
        assert min(math.hypot(x - fx, y - fy) for fx, fy in hand.centres(r_d)) >= 22.0 + r - 2e-3
        assert clearance(obj.soft, hand.centres(r_d), hand.soft_radii, [(x, y, th)])[0] >= -2e-3


@pytest.mark.parametrize("r_d", [33.0, 33.3, 33.7, 34.0])
def test_a_pocket_behind_mixed_cells_is_found_where_the_grid_says_empty(disc, r_d):
    """Near r_d = 33.49 the soft disc's pocket is joined to Q_dist by mixed cells only.

    So the grid says "empty at this resolution" (no proof); closing the pocket's component by splitting
    refutes it, and nothing is refuted where the soft disc truly escapes (r_d > 33.49).
    """
    sc, obj, hand = disc
    coarse = check_setting(obj, hand, r_d, sc.pose, **COARSE)
    assert coarse.verdict["eq10_soft_ics_empty"] == EMPTY_AT_RESOLUTION
    verdict, why = refine_pockets(obj, hand, coarse, RefineBudget(max_level=8), BUDGET)
    pocket_truly = SOFT_FITS_AT <= r_d < SOFT_CAGED_BELOW
    assert verdict == (REFUTED if pocket_truly else EMPTY_AT_RESOLUTION), why
    if verdict == REFUTED:
        x, y, th = (float(v.split()[0]) for v in why.split("(")[1].split(")")[0].split(","))
        assert min(math.hypot(x - fx, y - fy) for fx, fy in hand.centres(r_d)) >= 22.0 + r - 2e-3


def test_cross_near_its_closed_form_is_decided_by_refinement():
    """The cross opens near 66.08 mm (Eq. 11); 1 mm cells leave 67 mm unknown, refinement finds the escape.

    The closed form claims no cage there, so this never contradicts it.
    """
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    coarse = check_setting(obj, hand, 67.0, sc.pose, resolution=1.0, angle_resolution=1.0, eq10=False)
    assert coarse.verdict["rigid_caging"] == UNKNOWN
    refined = refine_cage(obj, hand, coarse)
    assert refined.verdict == {"rigid_caging": REFUTED, "soft_deformation": REFUTED, "grasp": REFUTED}


@pytest.mark.slow
def test_refined_sweep_bracket_lies_inside_the_uniform_one(disc):
    sc = disc[0]
    values = [30.0, 31.0, 32.0, 33.0]  # 1 mm x 2 degree rows: 31 and 32 unknown without refinement
    kw = dict(resolution=1.0, angle_resolution=2.0, tolerance=0.05, progress=False)
    uniform = run_sweep(sc, values, adaptive=False, budget=Budget(levels=4), **kw).critical["rigid_caging_upper"]
    refined = run_sweep(sc, values, budget=Budget(levels=BUDGET.max_level, cells=BUDGET.max_leaves), **kw).critical[
        "rigid_caging_upper"
    ]
    assert uniform.lo <= refined.lo <= CAGED_BELOW <= refined.hi <= uniform.hi
    assert refined.width <= 0.1 < uniform.width
    assert refined.finest_cell_mm < 1.0


def test_bad_input():
    with pytest.raises(ValueError, match="max_level must be an integer from 1 to 12"):
        RefineBudget(max_level=0)
    with pytest.raises(ValueError, match="budget .* must be > 0"):
        RefineBudget(max_leaves=0)
    sc = load_scenario("cross")
    obj, hand = sc.object_model(), sc.hand()
    part = check_setting(
        obj, hand, 66.1, sc.pose, resolution=1.0, angle_resolution=1.0, eq10=False, window=(-30, 30, -30, 30)
    )
    assert part.verdict["rigid_caging"] == UNKNOWN
    with pytest.raises(ValueError, match="needs a whole-window check"):  # its border is not Q_dist
        refine_cage(obj, hand, part)


@pytest.mark.slow
def test_soft_deformation_is_settled_inside_a_cage_that_only_refinement_closes():
    """U at 30.9 mm on 1 mm / 1 deg cells: refinement closes the cage and then settles the soft part.

    The grid leaves the cage open (its loss is near 31.0-31.1 mm), the CEGAR loop closes it, and the
    cells holding that cage are split for the soft part. By hand the soft base
    (t + 2s = 18 mm thick) cannot sit between fingers closer than t + 2s + 2r = 32 mm without touching one.
    """
    from verify.interface import verifier_for

    v = verifier_for(load_scenario("U"), for_sweep=True)
    check = v.check(30.9, keys=("soft_deformation",))
    assert check.verdict["rigid_caging"] == UNKNOWN and check.verdict["soft_deformation"] == UNKNOWN
    assert v.settle(30.9, "rigid_caging").verdict == PROVEN
    soft = v.settle(30.9, "soft_deformation")
    assert soft.verdict == PROVEN and "rigid- or soft-blocked" in soft.reason
    assert v.settle(30.9, "grasp").verdict == PROVEN


@pytest.mark.slow
def test_refinement_that_would_exceed_the_memory_budget_is_not_run_and_says_so():
    """The CEGAR loop holds about CEGAR_BYTES_PER_CELL a cell: above the budget the verdict stays unknown."""
    from cspace.grid import GridTooLargeError
    from verify.kinds.polygon.check import check_setting
    from verify.kinds.polygon.refine import CEGAR_BYTES_PER_CELL, RefineBudget, refine_cage
    from verify.scenario import load_scenario

    s = load_scenario("cross")
    obj, hand = s.object_model(), s.hand()
    r = check_setting(obj, hand, 66.08, s.pose, resolution=2.0, angle_resolution=2.0, eq10=False)
    assert r.verdict["rigid_caging"] == "unknown"  # near the cage's opening (66.05-66.14 mm)
    tight = r.grid.n_cells * CEGAR_BYTES_PER_CELL / 1e9 / 2
    rc = refine_cage(obj, hand, r, RefineBudget(memory_gb=tight))
    assert rc.verdict["rigid_caging"] == "unknown" and rc.limited_by == "memory budget"
    assert "memory budget" in rc.reasons["rigid_caging"] and rc.leaves == 0
    assert refine_cage(obj, hand, r, RefineBudget(memory_gb=4 * tight)).limited_by != "memory budget"
    assert issubclass(GridTooLargeError, MemoryError)
