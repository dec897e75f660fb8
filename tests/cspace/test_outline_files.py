"""Outline files mean what they say: drawing units, overlapping outlines, unreadable entities, headers, specks.

Every number here is known by hand: a 60 x 20 mm bar has 1200 mm^2, a cross of two such bars 2000 mm^2,
a 40 mm square with a 20 mm square hole 1200 mm^2, and so on (mm).
"""

import math

import numpy as np
import pytest

from cspace import outlines
from cspace.outlines import OutlineError

ezdxf = pytest.importorskip("ezdxf")


def _dxf(tmp_path, draw, units=4, name="d.dxf"):
    doc = ezdxf.new(units=units)
    draw(doc.modelspace())
    path = tmp_path / name
    doc.saveas(path)
    return path


def _bar(msp, w=60.0, h=20.0, scale=1.0, cx=0.0, cy=0.0):
    x, y = w / 2 * scale, h / 2 * scale
    msp.add_lwpolyline([(cx - x, cy - y), (cx + x, cy - y), (cx + x, cy + y), (cx - x, cy + y)], close=True)


@pytest.mark.parametrize("units, scale", [(4, 1.0), (1, 1 / 25.4), (6, 1e-3), (5, 0.1), (2, 1 / 304.8)])
def test_drawing_units_are_converted_to_mm(tmp_path, units, scale):
    geom, _ = outlines.from_dxf(_dxf(tmp_path, lambda m: _bar(m, scale=scale), units=units))
    assert geom.area == pytest.approx(1200.0, rel=1e-9)
    assert geom.bounds == pytest.approx((-30.0, -10.0, 30.0, 10.0), abs=1e-9)


def test_a_drawing_without_units_is_taken_as_mm_and_says_so(tmp_path):
    notes = []
    geom, _ = outlines.from_dxf(_dxf(tmp_path, _bar, units=0), notes=notes)
    assert geom.area == pytest.approx(1200.0) and len(notes) == 1 and "no units" in notes[0]


def test_a_given_scale_is_used_and_a_disagreeing_header_is_noted(tmp_path):
    notes = []
    geom, _ = outlines.from_dxf(_dxf(tmp_path, _bar, units=1), mm_per_unit=1.0, notes=notes)
    assert geom.area == pytest.approx(1200.0) and "inches" in notes[0]


def test_overlapping_outlines_are_united_and_nested_ones_are_holes_and_islands(tmp_path):
    def cross(m):
        _bar(m)
        _bar(m, 20.0, 60.0)

    assert outlines.from_dxf(_dxf(tmp_path, cross))[0].area == pytest.approx(2000.0)

    def framed(m):  # a 40 mm square, a 20 mm hole in it, a 10 mm island in the hole, the square drawn twice
        for side in (40.0, 40.0, 20.0, 10.0):
            _bar(m, side, side)

    geom, _ = outlines.from_dxf(_dxf(tmp_path, framed))
    assert geom.area == pytest.approx(1600.0 - 400.0 + 100.0)
    assert geom.geom_type == "MultiPolygon" and len(geom.geoms) == 2


def test_a_self_intersecting_outline_is_refused_with_its_place(tmp_path):
    def bow(m):
        m.add_lwpolyline([(0, 0), (10, 10), (10, 0), (0, 10)], close=True)

    with pytest.raises(OutlineError, match=r"not a simple polygon: Self-intersection\[5 5\]"):
        outlines.from_dxf(_dxf(tmp_path, bow))


def test_ellipses_and_splines_are_flattened_within_the_error(tmp_path):
    def ellipse(m):
        m.add_ellipse((0, 0), major_axis=(30, 0), ratio=0.5)

    geom, err = outlines.from_dxf(_dxf(tmp_path, ellipse), arc_error_mm=0.01)
    assert err == pytest.approx(0.01)
    # The flattened ellipse lies inside the true one and within the error of it: its area is between.
    assert math.pi * 29.99 * 14.99 < geom.area <= math.pi * 30 * 15

    def spline(m):
        m.add_spline([(0, 0), (20, 0), (20, 20), (0, 20), (0, 0)])  # fit points, closed back on itself

    geom, _ = outlines.from_dxf(_dxf(tmp_path, spline))
    # A smooth closed curve through the corners of a 20 mm square holds the square, within its circumcircle.
    assert 400 < geom.area < math.pi * 200


def test_open_pieces_close_into_a_ring(tmp_path):
    def pieces(m):
        m.add_lwpolyline([(0, 0), (60, 0), (60, 20)])  # open
        m.add_line((60, 20), (0, 20))
        m.add_line((0, 20), (0, 0))

    assert outlines.from_dxf(_dxf(tmp_path, pieces))[0].area == pytest.approx(1200.0)


@pytest.mark.parametrize("kind", ["INSERT", "HATCH"])
def test_an_entity_that_cannot_be_read_is_refused_not_dropped(tmp_path, kind):
    def draw(m):
        _bar(m)
        if kind == "INSERT":
            block = m.doc.blocks.new("PART")
            _bar(block, 10.0, 10.0)
            m.add_blockref("PART", (100, 0))
        else:
            m.add_hatch().paths.add_polyline_path([(0, 0), (5, 0), (5, 5)], is_closed=True)

    with pytest.raises(OutlineError, match=f"a {kind} entity .* cannot be read as an outline"):
        outlines.from_dxf(_dxf(tmp_path, draw))


def test_annotation_is_skipped(tmp_path):
    def draw(m):
        _bar(m)
        m.add_text("PART 7")
        m.add_point((100, 100))

    assert outlines.from_dxf(_dxf(tmp_path, draw))[0].area == pytest.approx(1200.0)


# ---------------------------------------------------------------------------------------------- CSV
RECT = "-30,-10\n30,-10\n30,10\n-30,10\n"


@pytest.mark.parametrize("text", [RECT, "\ufeff" + RECT, "x,y\n" + RECT, "\ufeffx_mm; y_mm\n" + RECT.replace(",", ";")])
def test_a_csv_keeps_every_vertex_whatever_its_first_row(tmp_path, text):
    (tmp_path / "p.csv").write_text(text, encoding="utf-8")
    assert outlines.from_csv(tmp_path / "p.csv")[0].area == pytest.approx(1200.0)


@pytest.mark.parametrize("first, line", [("-3O,-10\n", 1), ("x,y\n-30,-1O\n", 2)])
def test_a_mistyped_number_is_an_error_naming_its_line(tmp_path, first, line):
    (tmp_path / "p.csv").write_text(first + RECT)
    with pytest.raises(OutlineError, match=f"line {line}: expected two numbers"):
        outlines.from_csv(tmp_path / "p.csv")


# ---------------------------------------------------------------------------------------------- PNG
def _png(path, array):
    from PIL import Image

    Image.fromarray(array).save(path)
    return path


def _is_the_bar(geom, err):
    """The traced 40 x 20 px bar (1 mm pixels) lies within the error bound of the pixels' outline (mm)."""
    return (40 - 2 * err) * (20 - 2 * err) <= geom.area <= (40 + 2 * err) * (20 + 2 * err)


def _part(dtype=np.uint8, on=255, off=0, speck=False, shape=(60, 80)):
    img = np.full(shape, off, dtype=dtype)
    img[20:40, 20:60] = on  # a 40 x 20 px bar
    if speck:
        img[5:7, 5:7] = on  # 2 x 2 px of dust
    return img


def test_a_speck_is_refused_with_the_parts_sizes_unless_asked_for(tmp_path):
    path = _png(tmp_path / "m.png", _part(speck=True))
    with pytest.raises(OutlineError, match=r"2 separate parts \(8\d\d.*, 4 mm\^2\): give parts = \"all\""):
        outlines.from_png(path, 1.0)
    notes = []
    one, _ = outlines.from_png(path, 1.0, min_area_mm2=10.0, notes=notes)
    both, _ = outlines.from_png(path, 1.0, parts="all")
    assert len(notes) == 1 and one.geom_type == "Polygon" and both.geom_type == "MultiPolygon"
    assert one.bounds[2] - one.bounds[0] == pytest.approx(40.0, abs=1.0)


def test_a_16_bit_mask_is_read_at_its_own_depth(tmp_path):
    # A dark 16-bit mask (object 1000 of 65535): two-valued, cut halfway between its two levels.
    geom, err = outlines.from_png(_png(tmp_path / "m.png", _part(np.uint16, on=1000)), 1.0)
    assert _is_the_bar(geom, err)


def test_an_image_that_is_not_two_valued_needs_a_threshold(tmp_path):
    img = _part()
    img[:, :10] = 128  # a grey band
    path = _png(tmp_path / "m.png", img)
    with pytest.raises(OutlineError, match="3 grey levels, not two.*give threshold"):
        outlines.from_png(path, 1.0)
    geom, err = outlines.from_png(path, 1.0, threshold=0.9)
    assert _is_the_bar(geom, err)


def test_a_dark_part_on_a_light_background_needs_invert(tmp_path):
    path = _png(tmp_path / "m.png", _part(on=0, off=255))
    with pytest.raises(OutlineError, match="touch all four edges.*give invert = true"):
        outlines.from_png(path, 1.0)
    geom, err = outlines.from_png(path, 1.0, invert=True)
    assert _is_the_bar(geom, err)
