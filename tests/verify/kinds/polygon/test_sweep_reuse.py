"""What a sweep reuses between nearby settings, and that the reuse changes no verdict's soundness.

A sweep's cage refinements start by splitting where decided refinements nearby split (only *where*
to split is reused; every child is classified at its own setting), and its Eq. 10 checks first try
the pockets of C'_free_ICS found nearby (the candidate's clearance and the fill are computed afresh).
Here: a reused pocket is re-verified against the whole grid, a warm start from an unrelated setting
proves nothing false, grids shifted by whole cells carry split boxes to the same places, and sweeps
with and without reuse give brackets that hold the same critical settings.
"""

import numpy as np
import pytest

from cspace.clearance import BLOCKED, clearance
from verify.interface import verifier_for
from verify.kinds.polygon import PolygonVerifier
from verify.kinds.polygon.check import check_setting
from verify.kinds.polygon.refine import RefineBudget, SplitCells, refine_cage
from verify.scenario import load_scenario
from verify.sweeps import run_sweep
from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED

EQ10 = "eq10_soft_ics_empty"


@pytest.fixture(scope="module")
def cross():
    return verifier_for(load_scenario("cross"), for_sweep=True)


def _fresh(cross):
    return verifier_for(cross.scenario, for_sweep=True)


def test_a_pocket_found_nearby_is_verified_afresh_against_the_whole_grid(cross):
    v = _fresh(cross)
    v.check(74.0, keys=v.verdict_keys)  # a row: the whole soft grid, whose pocket seeds the nearby settings
    assert v.memory.latest("pockets") is not None, "the row at 74 mm holds a pocket of C'_free_ICS"
    used = 0
    for d in (73.0, 72.5, 72.25, 75.0):
        fast = v._pocket_nearby(d, v.budget)
        whole = check_setting(
            v.obj, v.hand.at(d), d, v.scenario.pose, resolution=v.resolution, angle_resolution=v.angle_resolution
        )
        if fast is None:
            continue
        used += 1
        assert fast.verdict[EQ10] == REFUTED
        # The same cage verdicts as the whole grid's.
        for key in ("q_obj_free", "rigid_caging", "soft_deformation", "grasp"):
            assert fast.verdict[key] == whole.verdict[key], (d, key)
        # The witness: exactly soft-free at d, in a component the whole grid's labels call enclosed.
        p = v.memory.get("pockets", d)
        hand = v.hand.at(d)
        assert clearance(v.obj.soft, hand.centres(d), hand.soft_radii, [p])[0] > v.obj.polygonization_error
        cell = whole.grid.cell_of(*p)
        assert whole.soft_class[cell] != BLOCKED
        label = whole.soft_over.labels[cell]
        assert label > 0 and not whole.soft_over.touches_border[label]
        assert whole.verdict[EQ10] != EMPTY_AT_RESOLUTION
    assert used >= 3


def test_no_pocket_nearby_where_eq10_holds(cross):
    v = _fresh(cross)
    v.memory.put("pockets", 70.0, (0.0, 0.0, 46.0))  # a candidate where no pocket exists (Eq. 10 holds below 72 mm)
    assert v._pocket_nearby(69.0, v.budget) is None
    assert v._pocket_nearby(71.0, v.budget) is None


def test_a_warm_start_from_elsewhere_proves_nothing_false(cross):
    v = _fresh(cross)
    b = v.budget
    rb = RefineBudget(max_level=b.levels, max_leaves=b.cells, seconds=b.seconds)

    def refine(d, warm=None):
        return refine_cage(v.obj, v.hand.at(d), v._base(d, eq10=False), rb, warm=warm)

    caged, open_ = refine(66.0), refine(66.25)  # proven / refuted by refinement
    assert caged.verdict["rigid_caging"] == PROVEN and open_.verdict["rigid_caging"] == REFUTED
    # Each end's boxes at the other end (the wrong side), and both together: the verdicts stand.
    assert refine(66.25, caged.splits).verdict["rigid_caging"] == REFUTED
    assert refine(66.0, open_.splits).verdict["rigid_caging"] == PROVEN
    both = SplitCells(np.concatenate([caged.splits.addresses, open_.splits.on(caged.splits.grid)]), caged.splits.grid)
    for d, want in ((66.0, PROVEN), (66.25, REFUTED)):
        assert refine(d, both).verdict["rigid_caging"] == want
    # Garbage addresses (out of the grid, unsplittable levels) are skipped.
    junk = SplitCells(np.array([[0, -5, 3, 2], [3, 10**6, 0, 0], [2, 1, 1, 1]], dtype=np.int64), caged.splits.grid)
    assert refine(66.25, junk).verdict["rigid_caging"] == REFUTED


def test_split_boxes_move_with_a_grid_shifted_by_whole_cells(cross):
    v = _fresh(cross)
    g1, g2 = v._base(66.0, eq10=False).grid, v._base(68.0, eq10=False).grid
    addr = np.array([[0, 10, 20, 5], [2, 41, 83, 21]], dtype=np.int64)
    moved = SplitCells(addr, g1).on(g2)
    for (lv, a, b, e), (lv2, a2, b2, e2) in zip(addr, moved, strict=True):
        f = 2.0**lv
        assert lv2 == lv and e2 == e
        assert g1.x_lo + (a + 0.5) / f * g1.cell_mm == pytest.approx(g2.x_lo + (a2 + 0.5) / f * g2.cell_mm)
        assert g1.y_lo + (b + 0.5) / f * g1.cell_mm == pytest.approx(g2.y_lo + (b2 + 0.5) / f * g2.cell_mm)


def _nested_or_overlapping(a, b):
    """Both brackets hold the true critical setting: they overlap (equal verdict pairs on the same key)."""
    return max(a.lo, b.lo) <= min(a.hi, b.hi)


@pytest.mark.parametrize(
    "name, values, cells, tolerance",
    [
        ("cross", [62.0, 66.0, 70.0, 74.0, 92.0, 96.0], (2.0, 2.0), 0.25),
        ("disc-3f", [26.0, 28.0, 30.0, 32.0], (0.5, 1.0), 0.1),
    ],
)
@pytest.mark.slow
def test_sweeps_with_and_without_reuse_agree(name, values, cells, tolerance, monkeypatch):
    sweeps = {}
    for reuse in (True, False):
        monkeypatch.setattr(PolygonVerifier, "reuse_nearby", reuse)
        sweeps[reuse] = run_sweep(
            load_scenario(name),
            values,
            resolution=cells[0],
            angle_resolution=cells[1],
            tolerance=tolerance,
            progress=False,
        )
    with_, without = sweeps[True], sweeps[False]
    assert [r.numeric for r in with_.rows] == [r.numeric for r in without.rows] or all(
        all(a == b or {a, b} & {"unknown"} for a, b in zip(ra.numeric.values(), rb.numeric.values(), strict=True))
        for ra, rb in zip(with_.rows, without.rows, strict=True)
    )
    assert set(with_.critical) == set(without.critical) and with_.critical  # (each sweep crosses changes)
    for key, a in with_.critical.items():
        b = without.critical[key]
        assert (a.v_lo, a.v_hi) == (b.v_lo, b.v_hi), key
        assert _nested_or_overlapping(a, b), (key, a.lo, a.hi, b.lo, b.hi)


@pytest.mark.parametrize("name, ds", [("cross", (66.0, 66.25)), ("disc-3f", (29.0, 31.2))])
def test_a_cage_refinement_from_the_on_demand_check_equals_the_whole_grids(name, ds):
    """The refinement's start without labelling the whole grid: the same classes read, the same outcome."""
    from verify.kinds.polygon.refine import refine_soft

    v = verifier_for(load_scenario(name), for_sweep=True)
    b = v.budget
    rb = RefineBudget(max_level=b.levels, max_leaves=b.cells, seconds=b.seconds)
    proven = 0
    for d in ds:
        whole, light = v._base(d, eq10=False), v._cage_base(d)
        assert np.array_equal(whole.rigid_class, light.rigid_class)
        seen = light.soft_class >= 0
        assert np.array_equal(whole.soft_class[seen], light.soft_class[seen])
        assert whole.verdict == light.verdict
        a, c = refine_cage(v.obj, v.hand.at(d), whole, rb), refine_cage(v.obj, v.hand.at(d), light, rb)
        assert (a.verdict, a.rounds, a.leaves) == (c.verdict, c.rounds, c.leaves)
        if a.verdict["rigid_caging"] == PROVEN:
            proven += 1
            cage = None if whole.verdict["rigid_caging"] == PROVEN else a.cage_cells
            assert refine_soft(v.obj, v.hand.at(d), whole, rb, cage) == refine_soft(
                v.obj, v.hand.at(d), light, rb, cage
            )
    assert proven > 0, "no cage proven: the soft refinements were not compared"


def test_the_memory_keeps_each_store_s_most_recent_entries_under_one_key():
    from verify.kinds.polygon.reuse import SettingMemory, setting_key

    m = SettingMemory()
    # One key: two floats that print alike are one setting; 1 nm apart are two.
    m.put("pockets", 65.0, "a")
    m.put("pockets", 65.0 + 1e-12, "b")
    assert m.get("pockets", 65.0) == "b" and setting_key(65.0) != setting_key(65.0 + 1e-9)
    # One eviction rule: a store keeps its CAPACITY most recently stored entries.
    for n in range(m.CAPACITY["soft_whole"] + 2):
        m.put("soft_whole", 60.0 + n, n)
    kept = [n for n in range(m.CAPACITY["soft_whole"] + 2) if m.get("soft_whole", 60.0 + n) is not None]
    assert kept == list(range(2, m.CAPACITY["soft_whole"] + 2))
    m.put("soft_whole", 62.0, "again")  # storing again makes it the most recent
    m.put("soft_whole", 70.0, "new")
    assert m.get("soft_whole", 62.0) == "again" and m.get("soft_whole", 63.0) is None
    # Nearby: other settings within the distance, nearest first, the setting itself left out.
    m.put("pockets", 66.0, "c")
    m.put("pockets", 67.5, "d")
    assert [v for _, _, v in m.nearby("pockets", 66.0, 2.0)] == ["b", "d"]
    assert m.nearby("pockets", 70.0, 2.0) == []


def test_a_pocket_reused_leaves_the_nearby_check_unchanged(cross):
    # Results are never changed after they are made: the refuted Eq. 10 is a new result.
    v = _fresh(cross)
    v.check(74.0, keys=v.verdict_keys)
    base = check_setting(
        v.obj,
        v.hand.at(73.0),
        73.0,
        v.scenario.pose,
        resolution=v.resolution,
        angle_resolution=v.angle_resolution,
        eq10=False,
        on_demand=True,
    )
    from verify.kinds.polygon.reuse import pocket_nearby

    found = pocket_nearby(v.memory, 73.0, v.obj, v.hand.at(73.0), lambda: base, v.resolution, v.angle_resolution)
    assert found is not None
    result, _ = found
    assert result.verdict[EQ10] == REFUTED and base.verdict[EQ10] != REFUTED and result is not base
