"""Verdicts proven over whole intervals of settings: the bounding hands, interval proofs and the covering.

Hand truths: a disc of radius R with a soft layer s among three fingers of radius r at distance r_d is
free at its centre iff r_d >= R + r, caged iff sqrt(3) r_d - 2 r < 2 R, and its soft layer squeezed
iff r_d < R + s + r (docs: verify/scenarios/disc-3f.toml). An interval inside a truth's range must be
provable (sharp), one that straddles a change never is (sound).
"""

import json
import math

import numpy as np
import pytest
from shapely.geometry import Point

from cspace.hands import Finger, Hand, three_finger_hand
from tests.helpers.shapes import DISC_3F_CAGED_BELOW, DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT
from verify.cli import main
from verify.interface import verifier_for
from verify.scenario import Scenario, load_scenario
from verify.sweeps import run_sweep, sweep_values
from verify.verdicts import PROVEN, REFUTED, UNKNOWN

CAGE = ("rigid_caging", "soft_deformation", "grasp")


# ------------------------------------------------------------------ the bounding hands
@pytest.mark.parametrize("seed", range(20))
def test_bounding_hands_hold_the_hand_at_every_setting_between(seed):
    rng = np.random.default_rng(seed)
    fingers = []
    for _ in range(rng.integers(1, 5)):
        r = float(rng.uniform(1.0, 10.0))
        fingers.append(
            Finger(tuple(rng.uniform(-30, 30, 2)), tuple(rng.uniform(-1.5, 1.5, 2)), r, r + float(rng.uniform(0, 3)))
        )
    hand = Hand(tuple(fingers))
    lo = float(rng.uniform(-20, 20))
    hi = lo + float(rng.uniform(0.0, 6.0))
    inner, outer = hand.bounding(lo, hi)
    for d in np.linspace(lo, hi, 9):
        for i, f in enumerate(fingers):
            c = np.array(f.centre(d))
            o = outer.fingers[i]
            for r_f, r_o in ((f.r_rigid, o.r_rigid), (f.r_soft, o.r_soft)):  # the disc at d lies inside outer's
                assert np.hypot(*(c - o.origin)) + r_f <= r_o + 1e-9
            if inner is not None:
                n = inner.fingers[i]
                for r_f, r_n in ((f.r_rigid, n.r_rigid), (f.r_soft, n.r_soft)):  # inner's lies inside it
                    assert np.hypot(*(c - n.origin)) + r_n <= r_f + 1e-9
    if inner is None:  # only when some finger moves farther over the interval than its radius
        assert any(math.hypot(*f.direction) * (hi - lo) / 2 >= f.r_rigid for f in fingers)


def test_bounding_hands_of_a_swept_radius_are_its_ends():
    hand = Hand((Finger((0.0, 10.0), (0.0, 0.0), 3.0),), swept="r_rigid", setting=0.0)
    inner, outer = hand.bounding(2.0, 5.0)
    assert inner.fingers[0].r_rigid == 2.0 and outer.fingers[0].r_rigid == 5.0
    with pytest.raises(ValueError, match="lo <= hi"):
        hand.bounding(5.0, 2.0)


# ------------------------------------------------------------------ interval proofs, hand truths
def _disc_3f(R: float, s: float, r: float) -> Scenario:
    rigid = Point(0, 0).buffer(R, 64)
    return Scenario.from_geometry(
        rigid,
        s,
        three_finger_hand(r),
        name=f"disc R={R:g} s={s:g} r={r:g}",
        polygonization_error_mm=R * (1 - math.cos(math.pi / 256)) + 1e-9,
        resolution=0.5,
        angle_resolution=2.0,
    )


def _truths(R, s, r):
    return R + r, R + s + r, 2 * (R + r) / math.sqrt(3)  # free from, squeezed below, caged below


@pytest.mark.parametrize("seed", range(4))
def test_interval_proofs_are_sound_and_sharp_on_discs_among_three_fingers(seed):
    rng = np.random.default_rng(100 + seed)
    R, s, r = float(rng.uniform(10, 25)), float(rng.uniform(1.5, 4)), float(rng.uniform(3, 9))
    free_at, soft_below, caged_below = _truths(R, s, r)
    v = verifier_for(_disc_3f(R, s, r))
    grasp_hi = min(soft_below, caged_below)
    margin = 0.6  # cells of 0.5 mm: an interval this far inside a truth's range is decided
    inside = (free_at + margin, grasp_hi - margin)
    out = v.over_interval(*inside, {k: PROVEN for k in ("q_obj_free", *CAGE)})
    assert all(out[k][0] == PROVEN for k in out), out
    # Straddling the change of the grasp at its upper end: neither proven nor refuted throughout.
    across = (grasp_hi - 0.3, grasp_hi + 0.3)
    assert v.over_interval(*across, {"grasp": PROVEN})["grasp"][0] == UNKNOWN
    assert v.over_interval(*across, {"grasp": REFUTED})["grasp"][0] == UNKNOWN
    # Beyond the cage: an escape throughout.
    beyond = (caged_below + margin, caged_below + 3.0)
    assert v.over_interval(*beyond, {"rigid_caging": REFUTED})["rigid_caging"][0] == REFUTED
    # Inside the fingers: q_obj overlaps a finger throughout, and every verdict fails (Eq. 9).
    below = (free_at - 3.0, free_at - margin)
    out = v.over_interval(*below, {"q_obj_free": REFUTED, "grasp": REFUTED, "rigid_caging": REFUTED})
    assert all(out[k][0] == REFUTED for k in out), out
    # Straddling q_obj's contact: not free throughout, not blocked throughout.
    touch = (free_at - 0.2, free_at + 0.2)
    assert v.over_interval(*touch, {"q_obj_free": PROVEN})["q_obj_free"][0] == UNKNOWN
    assert v.over_interval(*touch, {"q_obj_free": REFUTED})["q_obj_free"][0] == UNKNOWN


def test_over_interval_refuses_bad_requests():
    v = verifier_for(load_scenario("disc-3f"))
    with pytest.raises(ValueError, match="lo <= hi"):
        v.over_interval(29.0, 28.0, {"grasp": PROVEN})
    with pytest.raises(ValueError, match="unknown verdict"):
        v.over_interval(28.0, 29.0, {"held": PROVEN})
    with pytest.raises(ValueError, match="proven or refuted"):
        v.over_interval(28.0, 29.0, {"grasp": UNKNOWN})


def test_a_monotone_kind_proves_an_interval_at_its_decisive_end():
    v = verifier_for(load_scenario("cuboids"))
    key = "grasp"
    assert v.monotone[key] == "holds below"
    assert v.over_interval(0.0, 4.0, {key: PROVEN})[key][0] == PROVEN  # proven at 4 mm, so below it
    assert v.over_interval(6.0, 12.0, {key: REFUTED})[key][0] == REFUTED  # refuted at 6 mm, so above it
    assert v.over_interval(4.0, 6.0, {key: PROVEN})[key][0] == UNKNOWN  # the threshold (4.95-5.05) inside


# ------------------------------------------------------------------ the covering in a sweep
@pytest.fixture(scope="module")
def disc_sweep():
    sc = load_scenario("disc-3f")
    return run_sweep(sc, sweep_values(26.0, 33.0, 1.0), resolution=0.5, angle_resolution=1.0, progress=False)


@pytest.mark.slow
def test_covered_ranges_hold_the_hand_truths_and_come_close_to_them(disc_sweep):
    truth = {
        "rigid_caging": (DISC_3F_FREE_AT, DISC_3F_CAGED_BELOW),
        "soft_deformation": (DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT),
        "grasp": (DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT),
    }
    err = load_scenario("disc-3f").object_model().polygonization_error
    for key, (lo, hi) in truth.items():
        ivs = [iv for iv in disc_sweep.intervals if iv.key == key and iv.everywhere]
        for iv in ivs:  # sound: proven throughout only inside the truth, refuted throughout only outside it
            if iv.value == PROVEN:
                assert lo - err <= iv.lo and iv.hi <= hi + err, (key, iv)
            else:
                assert iv.hi <= lo + err or iv.lo >= hi - err, (key, iv)
        proven = [iv for iv in ivs if iv.value == PROVEN]
        assert len(proven) == 1, (key, proven)
        # Sharp: the covered range reaches within 0.3 mm of each true end (tolerance 0.1, cells 0.5 mm).
        assert proven[0].lo <= lo + 0.3 and proven[0].hi >= hi - 0.3, (key, proven[0], lo, hi)


def test_the_pieces_of_each_verdict_tile_its_decided_runs(disc_sweep):
    for key in CAGE:
        pieces = [iv for iv in disc_sweep.intervals if iv.key == key]
        assert pieces and pieces[0].open_lo and pieces[-1].open_hi
        for a, b in zip(pieces, pieces[1:], strict=False):
            assert a.lo <= a.hi <= b.lo
            if a.value == b.value:
                assert b.lo == a.hi  # a run is cut into its covered and checked-only parts
        for iv in pieces:
            assert iv.value in (PROVEN, REFUTED)


def test_answer_lines_say_for_every_only_where_covered(disc_sweep):
    lines = disc_sweep.to_dict()["answer"]
    grasp = next(line for line in lines if line.startswith("grasp"))
    covered = next(iv for iv in disc_sweep.intervals if iv.key == "grasp" and iv.everywhere and iv.value == PROVEN)
    assert f"for every r_d in [{math.ceil(covered.lo * 1000 - 1e-9) / 1000:.3f}" in grasp, grasp


@pytest.mark.slow
def test_sweep_cross_json_covers_the_grasp_range(capsys):
    # The done-when of the product's interval proofs: the paper's cross, default sweep.
    assert main(["sweep", "cross", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    grasp = [iv for iv in doc["intervals"] if iv["verdict"] == "grasp" and iv["value"] == "proven"]
    covered = [iv for iv in grasp if iv["everywhere"]]
    assert len(covered) == 1, grasp
    assert covered[0]["lo"] <= 42.25 and covered[0]["hi"] >= 65.95, covered
    assert set(covered[0]) >= {"verdict", "value", "lo", "hi", "everywhere", "checks", "open_lo", "open_hi"}
    assert any("for every d_mn in" in line for line in doc["answer"])
    assert doc["coverage"]["checks"] > 0 and doc["coverage"]["argument"]


# ------------------------------------------------------------------ the sweep's ends
def _toy(truth, **kw):
    from tests.helpers.toy_verifier import ToyVerifier

    return ToyVerifier(load_scenario("disc-3f"), truth=truth, **kw)


def test_a_default_sweep_extends_its_ends_until_every_verdict_fails_there():
    toy = _toy(lambda d: 3.0 <= d <= 12.0)  # by hand: the grasp holds on [3, 12]
    sweep = run_sweep(toy, [4.0, 5.0, 6.0], tolerance=0.1, progress=False, extend=True)
    assert sweep.extension["low"] == {"added": [3.0, 1.0], "settled": True, "why": ""}
    assert sweep.extension["high"]["added"] == [7.0, 9.0, 13.0] and sweep.extension["high"]["settled"]
    lo, hi = sweep.critical["grasp_lower"], sweep.critical["grasp_upper"]
    assert lo.lo < 3.0 <= lo.hi and hi.lo <= 12.0 < hi.hi
    # The toy has no argument between settings: its range is proven at the settings checked, and says so.
    (proven,) = [iv for iv in sweep.intervals if iv.key == "grasp" and iv.value == PROVEN]
    assert not proven.everywhere and not proven.open_lo and not proven.open_hi
    line = next(x for x in sweep.to_dict()["answer"] if x.startswith("grasp"))
    assert "at the settings checked in" in line and "for every" not in line, line


def test_an_end_that_never_fails_is_said_open():
    toy = _toy(lambda d: True)
    sweep = run_sweep(toy, [4.0, 5.0], tolerance=0.1, progress=False, extend=True)
    low, high = sweep.extension["low"], sweep.extension["high"]
    assert low["added"][-1] == 0.0 and not low["settled"] and "the least setting" in low["why"]  # r_d >= 0
    assert len(high["added"]) == 5 and not high["settled"] and "after 5 rows" in high["why"]
    (proven,) = [iv for iv in sweep.intervals if iv.key == "grasp"]
    assert proven.open_lo and proven.open_hi
    line = next(x for x in sweep.to_dict()["answer"] if x.startswith("grasp"))
    assert "the sweep's start; not checked below" in line and "the sweep's end; not checked beyond" in line


def test_given_values_are_not_extended_and_a_monotone_kind_is_covered_by_its_ends():
    toy = _toy(lambda d: d <= 5.0, monotone=True)
    sweep = run_sweep(toy, [4.0, 6.0], tolerance=0.1, progress=False)
    assert sweep.extension == {} and [r.d for r in sweep.rows][:1] == [4.0] and sweep.rows[-1].d == 6.0
    pieces = [iv for iv in sweep.intervals if iv.key == "grasp"]
    assert [iv.value for iv in pieces] == [PROVEN, REFUTED] and all(iv.everywhere for iv in pieces)
    assert pieces[0].hi <= 5.0 < pieces[1].lo and sweep.coverage["checks"] == 0
