"""Outlines from files (cspace/outlines.py): PNG masks, DXF drawings, CSV files, and the error each states."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, box

from cspace import outlines
from tests.helpers.shapes import write_disc_mask


def test_png_trace_error_bounds_the_true_disc(tmp_path):
    write_disc_mask(tmp_path / "m.png")
    geom, err = outlines.from_png(tmp_path / "m.png", 0.25)
    true = Point(0, 0).buffer(20.0, quad_segs=256)  # the disc the mask samples, mm
    hausdorff = max(shapely.hausdorff_distance(geom.exterior, true.exterior, densify=0.001), 0.0)
    assert hausdorff <= err, (hausdorff, err)
    assert 0.25 < err <= 0.25 * 1.5 + 1e-9  # one pixel plus at most tolerance_px
    assert geom.bounds == pytest.approx((-20, -20, 20, 20), abs=0.25)


def test_png_refusals(tmp_path):
    (tmp_path / "x.png").write_bytes(b"not a png")
    with pytest.raises(outlines.OutlineError, match="not a PNG"):
        outlines.from_png(tmp_path / "x.png", 0.1)
    from skimage.io import imsave

    imsave(tmp_path / "empty.png", np.zeros((8, 8), np.uint8), check_contrast=False)
    with pytest.raises(outlines.OutlineError, match="no object pixels"):
        outlines.from_png(tmp_path / "empty.png", 0.1)


def test_approximation_error_is_exact_on_a_square_wave():
    pts = np.array([(0, 0), (1, 0.3), (2, 0), (2, 2), (0, 2), (0, 0)], float)
    simple = pts[[0, 2, 3, 4, 5]]
    assert outlines.approximation_error(pts, simple) == pytest.approx(0.3)


def test_dxf_outlines(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new(units=4)  # mm
    msp = doc.modelspace()
    msp.add_lwpolyline([(-20, -10, 0), (20, -10, 1), (20, 10, 0), (-20, 10, 1)], format="xyb", close=True)
    msp.add_circle((0, 0), 4)
    doc.saveas(tmp_path / "stadium.dxf")
    geom, err = outlines.from_dxf(tmp_path / "stadium.dxf", arc_error_mm=0.01)
    exact = (
        box(-20, -10, 20, 10)
        .union(Point(-20, 0).buffer(10, 512))
        .union(Point(20, 0).buffer(10, 512))
        .difference(Point(0, 0).buffer(4, 512))
    )
    assert len(geom.interiors) == 1 and 0 < err <= 0.01
    assert shapely.hausdorff_distance(geom.exterior, exact.exterior, densify=0.001) <= err + 1e-6
    doc = ezdxf.new(units=4)  # mm
    msp = doc.modelspace()
    msp.add_line((0, 0), (10, 0))
    msp.add_arc((10, 5), 5, -90, 90)
    msp.add_line((0, 10), (10, 10))
    msp.add_line((0, 10), (0, 0))
    doc.saveas(tmp_path / "chain.dxf")
    geom, err = outlines.from_dxf(tmp_path / "chain.dxf")
    assert geom.area == pytest.approx(100 + math.pi * 12.5, rel=1e-3)
    assert geom.bounds == pytest.approx((-7.5, -5, 7.5, 5), abs=0.01)


def test_csv_and_its_errors(tmp_path):
    (tmp_path / "t.csv").write_text("x,y\n0,0\n30,0\n15,20  # apex\n")
    geom, err = outlines.from_csv(tmp_path / "t.csv")
    assert geom.area == 300 and err == 0 and geom.bounds == (-15, -10, 15, 10)
    (tmp_path / "bad.csv").write_text("0,0\n1,zero\n")
    with pytest.raises(outlines.OutlineError, match="line 2"):
        outlines.from_csv(tmp_path / "bad.csv")
