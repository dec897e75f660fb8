"""The JSON contracts of `check`, `sweep` and `conditions`: one shape that every object kind fills in.

Each kind runs each command once on a small setting; the documents must carry the common keys with
the right types, verdicts from the one Verdict vocabulary, and the kind's extras under its own key.
"""

import json
import math

import pytest

from verify.cli import main
from verify.verdicts import COMMON_KEYS, Verdict

VERDICTS = {v.value for v in Verdict}

#: (kind, scenario, check arguments, sweep arguments): one cheap setting per kind.
KINDS = [
    (
        "polygon",
        "disc-3f",
        ["--d", "28", "--resolution", "1", "--angle-resolution", "2"],
        [
            "--from",
            "28",
            "--to",
            "30",
            "--step",
            "2",
            "--resolution",
            "1",
            "--angle-resolution",
            "2",
            "--tolerance",
            "1",
        ],
    ),
    (
        "four_bar",
        "four-bar",
        ["--d", "88.8", "--resolution", "2", "--angle-resolution", "2"],
        [
            "--from",
            "94",
            "--to",
            "97",
            "--step",
            "3",
            "--resolution",
            "2",
            "--angle-resolution",
            "2",
            "--tolerance",
            "1",
        ],
    ),
    ("n_bar", "strap", ["--d", "120"], ["--from", "120", "--to", "130", "--step", "10", "--tolerance", "1"]),
    ("string_bodies", "spheres", ["--d", "7"], ["--from", "5", "--to", "7", "--step", "2", "--tolerance", "0.5"]),
]
# Each check setting has a witness to check the shape of: disc-3f at 28 mm the exact clearance at q_obj, the
# four-bar at 88.8 mm a caged loop, the strap at 120 mm a caged strap, the spheres at 7 mm a sphere passing
# the jaws (held below 6 mm).

CHECK_KEYS = {
    "scenario",
    "kind",
    "parameter",
    "d",
    "unit",
    "angle_unit",
    "verdict",
    "reasons",
    "seconds",
    "resolution",
    "witnesses",
    "closed_form",
}
SWEEP_KEYS = {
    "scenario",
    "kind",
    "parameter",
    "unit",
    "tolerance_mm",
    "rows",
    "critical",
    "closed_form_range",
    "closed_form_note",
    "numeric_range",
    "conservativeness_mm",
    "conservativeness_bounds_mm",
    "conservativeness_by_verdict_mm",
    "closed_form_by_verdict",
    "monotone",
    "thresholds",
    "findings",
    "seconds",
}
ROW_KEYS = {"d", "closed_form", "numeric", "cell_mm", "cell_deg", "seconds"}
BRACKET_KEYS = {
    "key",
    "kind",
    "lo",
    "hi",
    "width",
    "v_lo",
    "v_hi",
    "finest_cell_mm",
    "finest_cell_deg",
    "checks",
    "witness",
    "limited_by",
    "one_sided",
    "monotone",
}
CONDITIONS_KEYS = {
    "scenario",
    "kind",
    "parameter",
    "unit",
    "closed_form",
    "applies",
    "not_applicable_reason",
    "paper_setting",
    "paper_setting_in_grasp_range",
}


def _json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def _verdicts(doc: dict) -> set:
    assert set(COMMON_KEYS) <= set(doc)
    assert set(doc.values()) <= VERDICTS, doc
    return set(doc)


@pytest.mark.slow
@pytest.mark.parametrize("kind, name, check_args, sweep_args", KINDS, ids=[k[0] for k in KINDS])
def test_check_document(capsys, kind, name, check_args, sweep_args):
    doc = _json(capsys, "check", name, *check_args, "--json")
    assert CHECK_KEYS <= set(doc) and doc["kind"] == kind and doc["scenario"] == name
    assert (doc["unit"], doc["angle_unit"]) == ("mm", "deg") and isinstance(doc["d"], float)
    keys = _verdicts(doc["verdict"])
    assert set(doc["reasons"]) == keys and all(isinstance(r, str) and r for r in doc["reasons"].values())
    assert isinstance(doc[kind], dict)  # the kind's extras, under its own name
    assert doc["witnesses"], "no witness in the document: their shape goes unchecked"
    for w in doc["witnesses"].values():
        assert {"proves", "kind", "axes", "points"} <= set(w)
        assert all(len(p) == len(w["axes"]) and all(math.isfinite(v) for v in p) for p in w["points"])
    cf = doc["closed_form"]
    assert cf is None or (cf["applies"] in (True, False) and (cf["applies"] or cf["reason"]))


@pytest.mark.slow
@pytest.mark.parametrize("kind, name, check_args, sweep_args", KINDS, ids=[k[0] for k in KINDS])
def test_sweep_document(capsys, kind, name, check_args, sweep_args):
    doc = _json(capsys, "sweep", name, *sweep_args, "--json")
    assert SWEEP_KEYS <= set(doc) and doc["kind"] == kind and doc["unit"] == "mm"
    assert doc["rows"] and all(ROW_KEYS <= set(r) for r in doc["rows"])
    keys = {frozenset(_verdicts(r["numeric"])) for r in doc["rows"]}
    assert len(keys) == 1  # every row has the same verdicts
    assert doc["critical"], "each of these small sweeps crosses a change of a verdict"
    for name_, b in doc["critical"].items():
        assert BRACKET_KEYS <= set(b) and name_.startswith(f"{b['key']}_{b['kind']}")
        assert b["lo"] < b["hi"] and b["v_lo"] != b["v_hi"] and {b["v_lo"], b["v_hi"]} <= VERDICTS
        assert b["limited_by"] is None or b["width"] > doc["tolerance_mm"]
    assert isinstance(doc["findings"], list)


@pytest.mark.parametrize("name", ["cross", "four-bar", "five-bar", "cuboids", "strap", "spheres"])
def test_conditions_document(capsys, name):
    doc = _json(capsys, "conditions", name, "--json")
    assert CONDITIONS_KEYS <= set(doc)
    if doc["applies"]:
        assert {"rigid_caging", "soft_deformation", "grasp"} <= set(doc)
    else:
        assert "known" in doc or doc["not_applicable_reason"]
