"""A study verifies the files its base scenario names: resolved beside that scenario, part of its fingerprint."""

import os
from pathlib import Path

import pytest

from verify.study import load_study, study_points
from verify.study.schema import StudyError

BASE = """\
name = "part"
[object]
shape = "csv"
file = "part.csv"
[hand]
type = "two-finger"
r_rigid = 5.0
"""
STUDY = """\
name = "parts"
scenario = "../model/part.toml"
compute = "check"
[axes]
r = [4.0, 5.0]
[set]
"hand.r_rigid" = "r"
[check]
d = "40"
"""


def _square(side: float) -> str:
    h = side / 2
    return "x,y\n" + "\n".join(f"{x},{y}" for x, y in ((-h, -h), (h, -h), (h, h), (-h, h))) + "\n"


@pytest.fixture
def layout(tmp_path, monkeypatch):
    """The base scenario and its outline in model/, the study in studies/, run from elsewhere/ (mm)."""
    for folder in ("model", "studies", "elsewhere"):
        (tmp_path / folder).mkdir()
    (tmp_path / "model" / "part.toml").write_text(BASE)
    (tmp_path / "model" / "part.csv").write_text(_square(30.0))
    (tmp_path / "elsewhere" / "part.csv").write_text(_square(10.0))  # a decoy with the same name
    (tmp_path / "studies" / "s.toml").write_text(STUDY)
    monkeypatch.chdir(tmp_path / "elsewhere")
    return tmp_path


def test_outlines_are_read_beside_the_base_scenario_not_the_working_folder(layout):
    assert Path(os.getcwd()) == layout / "elsewhere"
    points = study_points(load_study(layout / "studies" / "s.toml"))
    assert len(points) == 2 and all(p.error is None for p in points)
    for p in points:
        assert p.scenario.object_model().rigid.area == pytest.approx(900.0)  # the 30 mm square, not the decoy


def test_the_outline_s_content_is_part_of_the_fingerprint(layout):
    before = load_study(layout / "studies" / "s.toml").fingerprint
    assert load_study(layout / "studies" / "s.toml").fingerprint == before
    (layout / "model" / "part.csv").write_text(_square(31.0))
    assert load_study(layout / "studies" / "s.toml").fingerprint != before


def test_a_missing_outline_is_an_error_before_any_point(layout):
    (layout / "model" / "part.csv").unlink()
    with pytest.raises(StudyError, match=r"part.toml \[object\]: file 'part.csv' .* cannot be read"):
        load_study(layout / "studies" / "s.toml")
