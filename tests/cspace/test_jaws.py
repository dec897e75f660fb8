"""The jaw window of a parallel gripper (cspace/jaws.py): containment margins, passages, against hand and closed forms.

Lengths in mm, angles in degrees. The window W(d) is the box |x| <= T + d/2,
0 <= y <= L with the tip gap |x| <= d/2 open below it (cspace/jaws.py).
"""

import math
import random

import numpy as np
import pytest

from conditions.round_bodies import (
    disc_bound,
    disc_bound_case,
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
    UNKNOWN,
    CrossSection,
    JawWindow,
    containment_margin,
    find_passage,
    section_polygon,
    window_polygon,
)
from tests.helpers.shapes import CUBOIDS

PAPER_L, PAPER_T = CUBOIDS["L"], CUBOIDS["T"]  # 30.7, 20.0
FACE = CrossSection.rectangle("a x b face", CUBOIDS["a"], CUBOIDS["b"])  # 25.1 x 45.1


# --- the paper's cuboids (Eqs. 26-40) --------------------------------------------------------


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
    tested = proven = 0
    while tested < 12:
        a, b = sorted((rng.uniform(5, 60), rng.uniform(5, 60)))
        L, T = rng.uniform(5, 60), rng.uniform(0.5, 25)
        p = CuboidStringParameters(a=a, b=b, c=b, r_string=50, L=L, T=T, soft_offset=0)
        bound = min(longitudinal_bound(p), lateral_bound(p), diagonal_bound(p), tip_gap_bound(p))
        if not (math.isfinite(bound) and bound > 0.05):
            continue
        tested += 1
        r = find_passage(CrossSection.rectangle("f", a, b), JawWindow(L, T, bound - 0.05), max_depth=10)
        assert r.verdict in (NEVER, UNKNOWN), (a, b, L, T, bound, r.witness)  # the truth is NEVER
        proven += r.verdict == NEVER
    assert proven > 0, "no case decided: nothing was checked"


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


@pytest.mark.parametrize(
    "D,L,T,state",
    [
        (30.0, 30.7, 12.0, "box"),
        (36.0, 30.7, 20.0, "tip gap dip"),
        (31.5, 30.7, 6.0, "box"),
        (70.0, 30.7, 20.0, "tip gap"),
        (45.0, 30.7, 20.0, "tip gap dip"),
    ],
)
def test_disc_closed_form_is_exact(D, L, T, state):
    bound, got = disc_bound_case(D, L, T)
    assert got == state
    disc = CrossSection.disc("disc", D)
    if bound - 0.03 > 0:
        assert find_passage(disc, JawWindow(L, T, bound - 0.03)).verdict == NEVER
    assert find_passage(disc, JawWindow(L, T, max(bound, 0.0) + 0.03)).verdict == PASSES


# --- the margin against shapely ------------------------------------------------------------------


@pytest.mark.parametrize("section", [FACE, CrossSection.rectangle("r", 8.0, 3.0), CrossSection.disc("disc", 12.0)])
def test_margin_sign_and_size_against_shapely(section):
    rng = np.random.default_rng(3)
    w = JawWindow(20.0, 6.0, 7.0)
    region = window_polygon(w, 200.0)
    poses = np.column_stack([rng.uniform(-14, 14, 400), rng.uniform(-15, 22, 400), rng.uniform(0, 180, 400)])
    m = containment_margin(section, w, poses)
    poly_error = 0.5 * section.width * (1 - math.cos(math.pi / 256)) if section.kind == "disc" else 0.0
    inside = outside = 0
    for pose, mi in zip(poses, m, strict=True):
        placed = section_polygon(section, pose, quad_segs=64)
        if mi > 1e-6 + poly_error:
            inside += 1
            assert region.contains(placed)
            # positive margin is a lower bound of the distance to the jaws (W's boundary)
            assert mi <= region.exterior.distance(placed) + 1e-9 + poly_error
        elif mi < -1e-6:
            outside += 1
            assert not region.buffer(-poly_error - 1e-9).contains(placed)
    assert outside > 0
    # The face's shorter side (25.1 mm) is wider than the box (2T + d = 19 mm) and the gap (7 mm): no pose of
    # it lies in W, so no margin of it may be positive. The 8 x 3 mm rectangle and the 12 mm disc fit in the
    # 19 x 20 mm box, and some sampled poses of theirs do: both branches above are exercised for them.
    fits = min(section.width, section.height) < 2 * w.T + w.d_tip
    assert (inside > 0) == fits, (section.name, inside, outside)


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


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: JawWindow(30.7, 20.0, -1.0), "d_tip must be"),
        (lambda: JawWindow(0.0, 20.0, 1.0), "L must be"),
        (lambda: CrossSection.rectangle("face", -3.0, 4.0), "face width must be"),
        (lambda: CrossSection("x", "triangle", 3.0, 3.0), "kind must be"),
        (lambda: find_passage(FACE, JawWindow(30.7, 20.0, 4.0), max_depth=40), "max_depth"),
        (
            lambda: find_passage(FACE, JawWindow(30.7, 20.0, 4.0), resolution=0.001, angle_resolution=0.01),
            "coarse boxes",
        ),
        (lambda: containment_margin(FACE, JawWindow(30.7, 20.0, 4.0), [[0.0, 1.0]]), "poses"),
        (lambda: disc_bound(-1.0, 30.7, 20.0), "D"),
    ],
)
def test_bad_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- the CLI -------------------------------------------------------------------------------------
