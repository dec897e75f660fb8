"""Hands with polygon fingers, turning fingers and fixed obstacles, through the Python API and scenario files.

Hand truths (mm, degrees):

- a disc of radius ``R`` in a box of fixed walls whose lid is two plates sliding apart (the gap is ``d``)
  is caged exactly while ``d < 2 R``;
- a square of side ``s`` in the same box is caged exactly while ``d < s`` (it passes the slot side on);
- a box whose lid turns open about a hinge: caged while the lid is shut, escapes once it has turned away.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import shapely.affinity
from shapely.geometry import box

from cspace.hands import Finger, Hand, PolygonFinger
from cspace.shapes import disc, rectangle
from verify import check, sweep
from verify.scenario import Scenario, ScenarioError, load_scenario, scenario_from_data
from verify.verdicts import PROVEN, REFUTED

#: The box: inner half-width 15 mm, walls 4 mm thick.
INNER, WALL = 15.0, 4.0


def _walls():
    """The box's bottom and sides, fixed obstacles (world frame, mm)."""
    bottom = box(-INNER - WALL, -INNER - WALL, INNER + WALL, -INNER)
    left = box(-INNER - WALL, -INNER - WALL, -INNER, INNER + WALL)
    right = box(INNER, -INNER - WALL, INNER + WALL, INNER + WALL)
    return [PolygonFinger(g) for g in (bottom, left, right)]


def _sliding_lid_hand() -> Hand:
    """The box with a lid of two plates that slide apart: at ``d`` the gap between them is ``d`` mm."""
    left = PolygonFinger(box(-INNER - WALL, INNER, 0.0, INNER + WALL), direction=(-0.5, 0.0))
    right = PolygonFinger(box(0.0, INNER, INNER + WALL, INNER + WALL), direction=(0.5, 0.0))
    return Hand((*_walls(), left, right), parameter="gap")


def test_disc_in_a_box_is_caged_exactly_while_the_gap_is_below_its_diameter():
    r = 5.0
    obj, err = disc(r)
    hand = _sliding_lid_hand()
    kw = dict(resolution=0.5, angle_resolution=2.0, polygonization_error_mm=err)
    assert check(obj, None, hand, d=9.0, **kw).verdict["rigid_caging"] == PROVEN
    assert check(obj, None, hand, d=11.0, **kw).verdict["rigid_caging"] == REFUTED
    # 0.2 mm from the diameter: cells of 0.2 mm x 0.5 deg (bound 0.16 mm) decide it.
    fine = dict(kw, resolution=0.2, angle_resolution=0.5)
    assert check(obj, None, hand, d=9.6, **fine).verdict["rigid_caging"] == PROVEN
    assert check(obj, None, hand, d=10.4, **fine).verdict["rigid_caging"] == REFUTED


def test_a_square_in_the_box_is_caged_exactly_while_the_gap_is_below_its_side():
    side = 10.0
    obj = rectangle(side, side)
    hand = _sliding_lid_hand()
    kw = dict(resolution=0.5, angle_resolution=2.0)
    assert check(obj, None, hand, d=9.0, **kw).verdict["rigid_caging"] == PROVEN
    assert check(obj, None, hand, d=11.0, **kw).verdict["rigid_caging"] == REFUTED


@pytest.mark.slow
def test_the_sweep_brackets_the_disc_at_its_diameter_and_proves_each_side_everywhere():
    r = 5.0
    obj, err = disc(r)
    result = sweep(
        obj,
        None,
        _sliding_lid_hand(),
        start=6.0,
        stop=14.0,
        step=2.0,
        resolution=0.5,
        angle_resolution=2.0,
        polygonization_error_mm=err,
        tolerance=0.1,
        progress=False,
    )
    bracket = result.critical["rigid_caging_upper"]
    assert bracket.lo <= 2 * r <= bracket.hi and bracket.hi - bracket.lo <= 0.2
    # Each side of the change is proven at every setting of a range reaching within 0.2 mm of it.
    caged = [iv for iv in result.intervals if iv.key == "rigid_caging" and iv.value == PROVEN and iv.everywhere]
    escapes = [iv for iv in result.intervals if iv.key == "rigid_caging" and iv.value == REFUTED and iv.everywhere]
    assert caged and caged[0].lo <= 6.0 and 2 * r - 0.2 < caged[0].hi < 2 * r
    assert escapes and 2 * r < escapes[0].lo < 2 * r + 0.2 and escapes[0].hi >= 14.0


def _hinged_lid(turn: float) -> PolygonFinger:
    """The lid in one piece, hinged at the box's upper-left corner, turning ``turn`` degrees per mm of ``d``."""
    corner = (-INNER - WALL, INNER + WALL)
    return PolygonFinger(box(-INNER - WALL, INNER, INNER + WALL, INNER + WALL), pivot=corner, turn=turn)


def test_a_turning_lid_is_where_shapely_turns_it_and_opens_the_box():
    lid = _hinged_lid(10.0)
    expected = shapely.affinity.rotate(lid.polygon, 45.0, origin=lid.pivot)
    assert lid.polygon_at(4.5).equals_exact(expected, 1e-9)
    hand = Hand((*_walls(), lid), parameter="opening")
    obj, err = disc(5.0)
    kw = dict(resolution=0.5, angle_resolution=2.0, polygonization_error_mm=err)
    assert check(obj, None, hand, d=0.0, **kw).verdict["rigid_caging"] == PROVEN
    assert check(obj, None, hand, d=9.0, **kw).verdict["rigid_caging"] == REFUTED  # turned 90 degrees away


def test_polygon_pads_grasp_where_the_soft_pad_is_squeezed():
    """A disc between two flat plates with soft pads, in a box: the grasp needs the pads to be pressed."""
    r, pad = 5.0, 1.0
    obj, err = disc(r)
    plate = box(-2.0, -INNER, 0.0, INNER)
    left = PolygonFinger(plate, direction=(-0.5, 0.0), soft_pad=pad)
    right = PolygonFinger(shapely.affinity.scale(plate, -1.0, 1.0, origin=(0, 0)), direction=(0.5, 0.0), soft_pad=pad)
    bottom, top = box(-30, -INNER - WALL, 30, -INNER), box(-30, INNER, 30, INNER + WALL)
    hand = Hand((left, right, PolygonFinger(bottom), PolygonFinger(top)), parameter="d")
    kw = dict(resolution=0.25, angle_resolution=3.0, polygonization_error_mm=err)
    # Plates 11 mm apart: rigid gap 11 > 10, soft gap 9 < 10: caged by the walls and plates, pads pressed.
    squeezed = check(obj, None, hand, d=11.0, **kw)
    assert squeezed.verdict["rigid_caging"] == PROVEN
    assert squeezed.verdict["soft_deformation"] == PROVEN and squeezed.verdict["grasp"] == PROVEN
    # 13 mm apart: the soft gap (11) holds the disc undeformed: no grasp, though it is still caged.
    loose = check(obj, None, hand, d=13.0, **kw)
    assert loose.verdict["rigid_caging"] == PROVEN and loose.verdict["grasp"] == REFUTED


def test_a_scenario_file_with_polygon_fingers_and_obstacles_round_trips(tmp_path):
    data = {
        "name": "slot",
        "parameter": "gap",
        "object": {"shape": "disc", "radius": 5.0},
        "hand": {
            "type": "fingers",
            "finger": [
                {"wkt": box(-19, 15, 0, 19).wkt, "origin": [0.0, 0.0], "direction": [-0.5, 0.0]},
                {
                    "wkt": box(0, 15, 19, 19).wkt,
                    "origin": [0.0, 0.0],
                    "direction": [0.5, 0.0],
                    "soft_offset": 0.5,
                    "rounding": 0.25,
                },
            ],
        },
        "obstacle": [{"wkt": f.polygon.wkt} for f in _walls()],
    }
    scenario = scenario_from_data(data, "<test>")
    hand = scenario.hand()
    assert len(hand.polygon_fingers) == 5 and not hand.discs and not hand.fixed
    assert hand.polygon_fingers[1].pad == 0.25 and hand.polygon_fingers[1].soft_pad == 0.75
    again = load_scenario(scenario.to_toml(tmp_path / "slot.toml"))
    assert again.hand() == hand
    assert scenario.closed_form_applicability() is None  # names none
    with_cf = scenario_from_data({**data, "object": {"shape": "cross", "W1": 60, "W2": 60, "t1": 12, "t2": 12},
                                  "closed_form": "cross"}, "<test>")  # fmt: skip
    assert "paper's conditions are for disc fingers" in with_cf.closed_form_applicability()


@pytest.mark.parametrize(
    "finger, message",
    [
        ({"origin": [0, 0], "r_rigid": 2.0, "wkt": "POLYGON ((0 0, 1 0, 1 1, 0 0))"}, "a disc .* or a polygon"),
        ({"origin": [0, 0]}, "give one of them"),
        ({"origin": [0, 0], "r_rigid": 2.0, "turn": 3.0}, "a turning finger is a polygon"),
        ({"origin": [0, 0], "r_rigid": 2.0, "soft_offset": 1.0}, "a key of a polygon finger"),
        ({"origin": [0, 0], "wkt": "POLYGON ((0 0, 1 0, 1 1, 0 0))", "r_soft": 3.0}, "r_soft: a key of a disc"),
        ({"origin": [0, 0], "file": "pad.png"}, "mm_per_pixel"),
        ({"origin": [0, 0], "file": "pad.step"}, "must be .png, .dxf or .csv"),
        ({"origin": [0, 0], "wkt": "POLYGON ((0 0, 1 0, 1 1, 0 0))", "mm_per_unit": 2.0}, "not a key of a polygon"),
    ],
)
def test_bad_finger_tables_are_named(finger, message):
    data = {"object": {"shape": "disc", "radius": 5.0}, "hand": {"type": "fingers", "finger": [finger]}}
    with pytest.raises(ScenarioError, match=message):
        scenario_from_data(data, "<test>")


def test_bad_polygon_fingers_are_named():
    bowtie = "POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))"
    data = {"object": {"shape": "disc", "radius": 5.0}, "hand": {"type": "fingers", "finger": [
        {"origin": [0, 0], "wkt": bowtie}]}}  # fmt: skip
    with pytest.raises(ScenarioError, match=r"\[\[hand.finger\]\] 1 is not a valid polygon"):
        scenario_from_data(data, "<test>").hand()
    with pytest.raises(ValueError, match="soft polygon must contain"):
        PolygonFinger(box(0, 0, 4, 4), soft_polygon=box(1, 1, 3, 3))
    with pytest.raises(ValueError, match="soft pad"):
        PolygonFinger(box(0, 0, 4, 4), pad=1.0, soft_pad=0.5)
    loop = {"object": {"shape": "four_bar", "a": 20.0, "t": 2.0}, "hand": {"type": "two-finger", "r_rigid": 3.0},
            "obstacle": [{"wkt": "POLYGON ((0 0, 1 0, 1 1, 0 0))"}]}  # fmt: skip
    with pytest.raises(ScenarioError, match="rigid polygon object"):
        scenario_from_data(loop, "<test>")
    with pytest.raises(ScenarioError, match="an obstacle is a polygon"):
        scenario_from_data(
            {**loop, "object": {"shape": "disc", "radius": 5.0}, "obstacle": [{"origin": [0, 0]}]}, "<t>"
        )


def test_the_python_api_writes_polygon_fingers_as_a_scenario():
    lid = _hinged_lid(10.0)
    hand = Hand((*_walls(), lid, Finger((0.0, 0.0), (0.0, 0.0), 1.0)), parameter="opening")
    scenario = Scenario.from_geometry(disc(5.0)[0], None, hand)
    assert scenario.hand() == hand


def test_bounding_polygon_fingers_hold_the_finger_at_every_setting():
    """The interval proof's inner and outer fingers: the finger at sampled settings lies between them."""
    finger = PolygonFinger(box(2, -3, 9, 3), origin=(1.0, 2.0), direction=(0.4, -0.3), pivot=(2, 0), turn=7.0)
    lo, hi = 1.0, 2.5
    inner, outer = finger.bounding_fingers(lo, hi)
    for d in np.linspace(lo, hi, 13):
        p = finger.polygon_at(d)
        assert outer.polygon.buffer(1e-9).covers(p)
        assert p.buffer(1e-9).covers(inner.polygon)
    hand = Hand((finger,))
    h_in, h_out = hand.bounding(lo, hi)
    assert h_in.fixed and h_out.fixed
    assert math.isclose(finger.max_displacement(lo, hi), 0.5 * 0.75 + finger.radius * math.radians(7.0) * 0.75)


def test_shrinking_a_polygon_finger_is_sound():
    """grown(-delta): the shrunk finger lies inside the true erosion grown by its stated error."""
    finger = PolygonFinger(shapely.Polygon([(0, 0), (10, 0), (10, 10), (5, 4), (0, 10)]), soft_pad=0.5)
    shrunk = finger.grown(-1.0)
    assert shrunk.pad == 0.0 and shrunk.soft_pad == 0.0 and shrunk.soft_polygon is not None
    eroded = finger.polygon.buffer(-1.0, quad_segs=256)
    assert eroded.buffer(shrunk.error + 1e-6).covers(shrunk.polygon)
    assert shrunk.polygon.buffer(shrunk.error + 1e-6).covers(eroded)
    assert finger.grown(0.25).pad == 0.25 and finger.grown(0.25).soft_pad == 0.75
    with pytest.raises(ValueError, match="nothing of it is left"):
        finger.grown(-6.0)


def test_fingers_from_outline_files_are_centred_and_carry_their_error(tmp_path):
    """A CSV finger (exact) and a PNG finger (traced: its error enters the bounds), centred on their boxes."""
    from tests.helpers.shapes import write_disc_mask

    (tmp_path / "pad.csv").write_text("x,y\n10,0\n16,0\n16,20\n10,20\n")
    write_disc_mask(tmp_path / "pin.png", radius_px=40, n=100)
    text = """
[object]
shape = "disc"
radius = 5.0

[hand]
type = "fingers"

[[hand.finger]]
file = "pad.csv"
origin = [9.0, 0.0]
direction = [0.5, 0.0]

[[hand.finger]]
file = "pin.png"
mm_per_pixel = 0.1
origin = [-9.0, 0.0]
direction = [-0.5, 0.0]
"""
    (tmp_path / "s.toml").write_text(text)
    hand = load_scenario(str(tmp_path / "s.toml")).hand()
    pad, pin = hand.polygon_fingers
    assert pad.polygon.bounds == pytest.approx((-3.0, -10.0, 3.0, 10.0)) and pad.error == 0.0
    assert pin.polygon.area == pytest.approx(math.pi * 4.0**2, rel=0.03) and pin.error > 0
    assert pad.polygon_at(2.0).bounds == pytest.approx((7.0, -10.0, 13.0, 10.0))


def test_rounded_lid_plates_narrow_the_gap_by_twice_their_rounding():
    """Lid plates grown by a 1 mm rounding: the gap is d - 2, so a disc of radius 5 is caged exactly while d < 12."""
    left = PolygonFinger(box(-INNER - WALL, INNER, 0.0, INNER + WALL), direction=(-0.5, 0.0), pad=1.0)
    right = PolygonFinger(box(0.0, INNER, INNER + WALL, INNER + WALL), direction=(0.5, 0.0), pad=1.0)
    hand = Hand((*_walls(), left, right), parameter="gap")
    obj, err = disc(5.0)
    kw = dict(resolution=0.5, angle_resolution=2.0, polygonization_error_mm=err)
    assert check(obj, None, hand, d=11.0, **kw).verdict["rigid_caging"] == PROVEN
    assert check(obj, None, hand, d=13.0, **kw).verdict["rigid_caging"] == REFUTED
    assert Scenario.from_geometry(obj, None, hand).hand() == hand  # written as rounding = 1.0
