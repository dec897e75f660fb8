"""Sweeps and critical brackets.

Hand-derived truths inside the brackets, the JSON contract, and cross-validation of the paper's
closed form (its claim is sufficiency).
"""

import json
import math

import numpy as np
import pytest

from tests.helpers.shapes import DISC_3F_CAGED_BELOW, DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT
from verify.cli import main
from verify.kinds.polygon.check import PROVEN, REFUTED, UNKNOWN
from verify.scenario import load_scenario
from verify.sweeps import run_sweep, sweep_values

# disc-3f: rigid disc R = 20 mm with a 2 mm soft layer, three rigid fingers r = 7 mm at r_d (tests/helpers/shapes.py):
# q_obj free iff r_d >= 27; soft layer squeezed iff r_d < 29; gap sqrt(3) r_d - 2r < 2R iff r_d < 31.18.
FREE_AT, SOFT_BELOW, CAGED_BELOW = DISC_3F_FREE_AT, DISC_3F_SOFT_FITS_AT, DISC_3F_CAGED_BELOW


def sc_error():
    return load_scenario("disc-3f").object_model().polygonization_error


@pytest.fixture(scope="module")
def disc_sweeps():
    sc = load_scenario("disc-3f")
    values = sweep_values(26.0, 33.0, 1.0)
    coarse = run_sweep(sc, values, resolution=0.5, angle_resolution=1.0, tolerance=0.2, progress=False)
    fine = run_sweep(sc, values, resolution=0.25, angle_resolution=0.5, tolerance=0.1, progress=False)
    return coarse, fine


@pytest.mark.slow
def test_brackets_contain_the_hand_derived_critical_settings(disc_sweeps):
    for sweep in disc_sweeps:
        c = sweep.critical
        assert c["q_obj_free_lower"].lo <= FREE_AT <= c["q_obj_free_lower"].hi
        # Decided exactly at q_obj, up to the disc's polygonization error (6 micrometres) either side.
        assert c["q_obj_free_lower"].width <= 2 * sc_error() + 1e-3
        assert c["rigid_caging_lower"].lo <= FREE_AT <= c["rigid_caging_lower"].hi
        assert c["rigid_caging_upper"].lo <= CAGED_BELOW <= c["rigid_caging_upper"].hi
        assert c["soft_deformation_upper"].lo <= SOFT_BELOW <= c["soft_deformation_upper"].hi
        assert c["grasp_upper"].lo <= SOFT_BELOW <= c["grasp_upper"].hi
        for b in c.values():
            assert b.lo < b.hi


def test_brackets_of_two_resolutions_are_consistent(disc_sweeps):
    coarse, fine = disc_sweeps
    shared = sorted(set(fine.critical) & set(coarse.critical))
    assert "rigid_caging_upper" in shared, shared  # at least the cage's end is compared
    for name in shared:
        a, b = coarse.critical[name], fine.critical[name]
        assert max(a.lo, b.lo) <= min(a.hi, b.hi), name  # both hold the true setting
    # The finer grid decides closer to the truth on the cage's upper end.
    assert fine.critical["rigid_caging_upper"].width <= coarse.critical["rigid_caging_upper"].width + 1e-9


def test_rows_never_contradict_the_hand_formulas(disc_sweeps):
    for sweep in disc_sweeps:
        seen = {"q_obj_free": set(), "rigid_caging": set()}
        for row in sweep.rows:
            n = row.numeric
            if n["q_obj_free"] == PROVEN:
                assert row.d >= FREE_AT - 0.02
            if n["q_obj_free"] == REFUTED:
                assert row.d < FREE_AT + 0.02
            if n["rigid_caging"] == PROVEN:
                assert FREE_AT - 0.02 <= row.d < CAGED_BELOW
            if n["rigid_caging"] == REFUTED and row.d >= FREE_AT + 0.02:
                assert row.d > CAGED_BELOW
            for key, verdicts in seen.items():
                verdicts.add(n[key])
        # The rows (26 to 33 mm) lie on both sides of both transitions (27 and 31.18 mm) by at least 0.8 mm:
        # each verdict is decided both ways there, so every implication above was exercised.
        assert all({PROVEN, REFUTED} <= verdicts for verdicts in seen.values()), seen


def test_sweep_json_contract(capsys):
    assert (
        main(
            [
                "sweep",
                "disc-3f",
                "--from",
                "27.5",
                "--to",
                "32.5",
                "--step",
                "1",
                "--resolution",
                "0.5",
                "--angle-resolution",
                "1",
                "--max-refine",
                "0",
                "--tolerance",
                "0.5",
                "--json",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert (doc["scenario"], doc["parameter"], doc["unit"]) == ("disc-3f", "r_d", "mm")
    assert [r["d"] for r in doc["rows"]] == [27.5, 28.5, 29.5, 30.5, 31.5, 32.5]
    row = doc["rows"][0]
    assert row["closed_form"] is None  # the paper has no closed form for the disc
    assert set(row["numeric"]) == {"q_obj_free", "rigid_caging", "soft_deformation", "grasp", "eq10_soft_ics_empty"}
    assert {"lo", "hi", "width"} <= set(doc["critical"]["rigid_caging_upper"])
    assert set(doc) >= {"rows", "critical", "closed_form_range", "numeric_range", "conservativeness_mm"}


def test_sweep_bad_input(capsys):
    assert main(["sweep", "cross", "--from", "60", "--to", "50", "--step", "1"]) == 2
    assert "must not be below" in capsys.readouterr().err
    assert main(["sweep", "cross", "--from", "50", "--to", "60", "--step", "0"]) == 2
    assert "--step must be a number from 1e-06 to 1e+06 mm, got 0.0" in capsys.readouterr().err


def test_cross_closed_form_is_never_contradicted():
    """Cross-validation against Eq. 21 and Eq. 22 (the closed form's claim is sufficiency).

    Where Eq. 21 says the rigid part is caged and Eq. 22 the soft part is squeezed, both hold (the truth
    is "proven" there): the verifier proves them or leaves them unknown, never refutes; likewise the grasp.
    """
    sc = load_scenario("cross")
    values = np.round(np.linspace(43.0, 65.5, 6), 3)
    sweep = run_sweep(sc, values, resolution=1.0, angle_resolution=1.0, tolerance=5.0, progress=False)
    proven = {"rigid_caging": 0, "soft_deformation": 0, "grasp": 0}
    for row in sweep.rows:
        assert row.closed_form["grasp"]
        for key in proven:
            assert row.numeric[key] in (PROVEN, UNKNOWN), (row.d, key, row.numeric[key])
            proven[key] += row.numeric[key] == PROVEN
    assert all(proven.values()), f"a verdict proven at no row: nothing was checked ({proven})"
    assert sweep.findings == []


def test_bisection_goes_on_past_an_undecided_band():
    """Regression: once the proven end passed the undecided band, bisection once stopped early."""
    from verify.sweeps import _shrink

    def decide(d):
        if 4.9 < d < 5.1:
            return "unknown", "", "cell budget"
        return ("proven", "", None) if d < 8.0 else ("refuted", "", None)

    lo, hi, _, n, limit = _shrink(decide, 0.0, "proven", 10.0, "refuted", tolerance=0.01, deadline=math.inf)
    assert lo <= 8.0 <= hi and hi - lo <= 0.01 and limit is None


def test_a_bracket_stuck_at_an_undecided_band_says_why():
    from verify.sweeps import _shrink

    def decide(d):
        if 4.0 < d < 6.0:
            return "unknown", "", "cell budget"
        return ("proven", "", None) if d < 5.0 else ("refuted", "", None)

    lo, hi, _, _, limit = _shrink(decide, 0.0, "proven", 10.0, "refuted", tolerance=0.01, deadline=math.inf)
    assert 3.99 <= lo <= 4.0 and 6.0 <= hi <= 6.01 and limit == "cell budget"
    _, _, _, _, limit = _shrink(decide, 0.0, "proven", 10.0, "refuted", tolerance=0.01, deadline=0.0)
    assert limit == "time limit"


@pytest.mark.slow
def test_cross_soft_pocket_end_is_one_sided_and_below_the_hand_value():
    """The soft cross alone is caged (Eq. 10 refuted) until its own Eq. 11 critical state.

    By hand hypot((W3 + t3)/2 + r, t4 + r) + r = 94.268 mm. Beyond the pocket the grid can only say
    "empty at this resolution", which is no proof: the bracket is one-sided.
    """
    W3, t3, t4, r = 99.7, 35.6, 38.2, 7.0
    by_hand = math.hypot((W3 + t3) / 2 + r, t4 + r) + r
    assert abs(by_hand - 94.268) < 1e-3
    # Rows on 1 mm x 1 deg cells: a pocket at 92 mm, none found at 96 (the pocket search runs at bracket ends).
    sweep = run_sweep(load_scenario("cross"), [92.0, 96.0], tolerance=0.1, progress=False)
    (b,) = [b for b in sweep.critical.values() if b.key == "eq10_soft_ics_empty"]
    assert b.kind == "lower" and b.one_sided and b.v_lo == REFUTED and b.v_hi == "empty at this resolution"
    assert by_hand - 0.2 <= b.proven_end <= by_hand  # a pocket is proven at the end, never beyond the truth
    doc = b.to_dict()
    assert doc["one_sided"] and doc["not_proven_beyond"] == b.proven_end


def test_a_bracket_quotes_the_reason_of_the_end_where_the_statement_fails():
    from tests.helpers.toy_verifier import ToyVerifier

    # A lower end: refuted below 5, proven above; its witness must be the refutation's reason.
    toy = ToyVerifier(load_scenario("disc-3f"), truth=lambda d: d >= 5.0)
    b = run_sweep(toy, [4.0, 6.0], tolerance=0.1, progress=False).critical["grasp_lower"]
    assert b.v_lo == REFUTED and b.lo < 5.0 <= b.hi and b.witness.endswith("refuted: the formula says refuted")


def test_a_bracket_kept_wide_names_the_option_that_narrows_it():
    from tests.helpers.toy_verifier import ToyVerifier
    from verify.report import sweep_text

    toy = ToyVerifier(load_scenario("disc-3f"), truth=lambda d: d < 5.3)
    sweep = run_sweep(toy, [4.0, 6.0], tolerance=0.01, time_limit=1e-9, progress=False)
    assert sweep.critical["grasp_upper"].limited_by == "time limit"
    assert "limited by the time limit; raise --time-limit (it was 1e-09 s)" in sweep_text(sweep)


def test_a_sweep_whose_every_row_is_unknown_says_why():
    from tests.helpers.toy_verifier import ToyVerifier
    from verify.report import answer_lines

    toy = ToyVerifier(load_scenario("disc-3f"), truth=lambda d: True, undecided=lambda d: True)
    sweep = run_sweep(toy, [4.0, 5.0], tolerance=0.1, progress=False)
    grasp = next(line for line in answer_lines(sweep) if line.startswith("grasp"))
    assert "unknown at every setting checked (at 4 mm: settled formula)" in grasp, grasp
    assert "--resolution" in grasp
