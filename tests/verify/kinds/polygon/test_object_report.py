"""Every check and sweep says the object's size against the cells, what building it assumed, and warns (mm)."""

import json

import pytest

from verify.cli import main

CROSS = """\
name = "c"
[object]
shape = "cross"
W1 = {w}
W2 = {w}
t1 = {t}
t2 = {t}
[hand]
type = "two-finger"
r_rigid = 7.0
"""


def _file(tmp_path, text, name="s.toml"):
    (tmp_path / name).write_text(text)
    return str(tmp_path / name)


def test_the_check_says_the_object_s_size_against_the_cells(tmp_path, capsys):
    path = _file(tmp_path, CROSS.format(w=60.0, t=20.0))
    assert main(["check", path, "--d", "70", "--fast", "--resolution", "2", "--angle-resolution", "4"]) == 0
    out = capsys.readouterr().out
    # Its thickness is the largest disc inside: at the centre, reaching the four concave corners, 20 sqrt(2) mm.
    assert (
        "object: 60 x 60 mm, 2000 mm^2, 28.3 mm thick (the reference point at its bounding box's centre); "
        "14.1 cells of 2 mm across its thickness"
    ) in out
    assert "warning" not in out


def test_lengths_in_metres_and_objects_smaller_than_the_cells_are_warned_of(tmp_path, capsys):
    path = _file(tmp_path, CROSS.format(w=0.06, t=0.02))
    assert main(["check", path, "--d", "1", "--fast"]) == 0
    out = capsys.readouterr().out
    assert "are its lengths in metres?" in out and "far smaller than the fingers" in out
    assert "the object is 0.057 cells thick" in out  # 0.02 sqrt(2) mm on 0.5 mm cells


def test_the_sweep_says_it_too_in_text_and_json(tmp_path, capsys):
    path = _file(tmp_path, CROSS.format(w=0.06, t=0.02))
    assert main(["sweep", path, "--from", "1", "--to", "3", "--step", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert any("metres" in line for line in doc["object"])


def test_what_a_drawing_assumed_is_printed(tmp_path, capsys):
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new(units=0)
    doc.modelspace().add_lwpolyline([(-30, -10), (30, -10), (30, 10), (-30, 10)], close=True)
    doc.saveas(tmp_path / "bar.dxf")
    path = _file(tmp_path, '[object]\nshape = "dxf"\nfile = "bar.dxf"\n[hand]\ntype = "two-finger"\nr_rigid = 5.0\n')
    assert main(["check", path, "--d", "40", "--fast", "--resolution", "2", "--angle-resolution", "4"]) == 0
    out = capsys.readouterr().out
    assert "note: " in out and "no units ($INSUNITS = 0): taken as mm" in out and "60 x 20 mm, 1200 mm^2" in out


def test_the_object_lines_say_the_symmetry_the_check_uses():
    from tests.helpers import REPO
    from verify.interface import verifier_for
    from verify.scenario import load_scenario

    def line(name):
        return next(x for x in verifier_for(load_scenario(name)).object_lines() if x.startswith("symmetry"))

    # The cross is 4-fold, its soft cross (W3 != W4) only 2-fold: the check turns theta over 180 degrees.
    assert line("cross").startswith("symmetry: the rigid part 4-fold, with its soft part 2-fold") and "180 deg" in line(
        "cross"
    )
    # A nut typed with 4-decimal coordinates keeps its six folds (its hole a 36-gon).
    assert line(str(REPO / "docs" / "examples" / "hex-nut-3f.toml")).startswith("symmetry: 6-fold")
    # A traced washer has no exact symmetry: the whole turn.
    assert "none found" in line(str(REPO / "docs" / "examples" / "washer-png.toml"))
