"""Scenario files are validated in one place (verify/schema.py): each rule of the schema, one test."""

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import REPO
from verify.cli import main
from verify.scenario import (
    MAX_SCENARIO_BYTES,
    SCENARIO_DIR,
    ScenarioError,
    builtin_scenarios,
    check_output_path,
    load_scenario,
)


def _builtin_text(name: str) -> str:
    return (SCENARIO_DIR / f"{name}.toml").read_text()


def _write(tmp_path, text: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _error(tmp_path, text: str) -> str:
    """The one-line message of loading ``text`` (with the file name replaced by FILE)."""
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert "\n" not in message and "pydantic" not in message and "validation error" not in message
    return message.replace(str(path), "FILE")


_DISC = (
    'name = "d"\nparameter = "d_mn"\n[object]\nshape = "disc"\nradius = 10.0\n'
    '[hand]\ntype = "two-finger"\nr_rigid = 2.0\n'
)


# --- rule 1: unknown keys, with the nearest valid key ---------------------------------------------


def test_unknown_key_in_the_cuboids_hand_names_the_nearest_key(tmp_path):
    text = _builtin_text("cuboids").replace("soft_offset = 4.8", "soft_ofset = 4.8")
    assert _error(tmp_path, text) == "FILE [hand]: unknown key 'soft_ofset'; did you mean 'soft_offset'?"


@pytest.mark.parametrize(
    "scenario, old, new, expected",
    [
        ("cross", 'parameter = "d_mn"', 'paramter = "d_mn"', "FILE: unknown key 'paramter'; did you mean 'parameter'?"),
        ("cross", "W1 = 79.2", "W11 = 79.2", "FILE [object]: unknown key 'W11'; did you mean 'W1'?"),
        ("cross", "W3 = 99.7", "W33 = 99.7", "FILE [soft]: unknown key 'W33'; did you mean 'W3'?"),
        (
            "H",
            "offset = 5.0",
            "offset = 5.0\nquad_seg = 8",
            "FILE [soft]: unknown key 'quad_seg'; did you mean 'quad_segs'?",
        ),
        (
            "cross",
            "r_rigid = 7.0",
            "r_rigid = 7.0\nr_sotf = 7.0",
            "FILE [hand]: unknown key 'r_sotf'; did you mean 'r_soft'?",
        ),
        ("disc-3f", "r_rigid = 7.0", "r_rigid = 7.0\nfirst_angel = 90", "did you mean 'first_angle'?"),
        (
            "c-ring",
            "r_rigid = 12.0 }",
            "r_rigid = 12.0, r_sof = 12.0 }",
            "FILE [hand]: unknown key 'finger[0].r_sof'; did you mean 'r_soft'?",
        ),
        ("cross", "theta = 45.0", "thta = 45.0", "FILE [pose]: unknown key 'thta'; did you mean 'theta'?"),
        (
            "cross",
            "angle_resolution = 0.5",
            "angle_resolutoin = 0.5",
            "FILE [grid]: unknown key 'angle_resolutoin'; did you mean 'angle_resolution'?",
        ),
        ("cross", "step = 2.0", "stpe = 2.0", "FILE [sweep]: unknown key 'stpe'; did you mean 'step'?"),
        ("strap", "links = 256", "link = 256", "FILE [object]: unknown key 'link'; did you mean 'links'?"),
        ("five-bar", "n = 5 ", "nn = 5 ", "FILE [object]: unknown key 'nn'; did you mean 'n'?"),
        ("spheres", "r_string = 4.0", "r_string = 4.0\nradius = 3.0", "FILE [object]: unknown key 'radius'; allowed: "),
    ],
)
def test_unknown_keys_are_refused_in_every_table(tmp_path, scenario, old, new, expected):
    text = _builtin_text(scenario)
    assert old in text
    message = _error(tmp_path, text.replace(old, new, 1))
    assert message.startswith(expected) or message.endswith(expected), message


# --- rule 2: booleans and strings are never numbers; integers are floats ---------------------------


@pytest.mark.parametrize(
    "scenario, old, new, expected",
    [
        (
            "cross",
            "r_rigid = 7.0",
            "r_rigid = true",
            "FILE [hand]: r_rigid: must be a finite number > 0 (mm), got True",
        ),
        ("cross", "W1 = 79.2", 'W1 = "79.2"', "FILE [object]: W1: must be a finite number > 0 (mm), got '79.2'"),
        ("cross", "theta = 45.0", "theta = false", "FILE [pose]: theta: must be a finite number (degrees), got False"),
        ("five-bar", "n = 5 ", "n = true ", "FILE [object]: n: must be an integer >= 4"),
        ("five-bar", "n = 5 ", "n = 5.0 ", "FILE [object]: n: must be an integer >= 4"),
        ("strap", "links = 256", 'links = "256"', "FILE [object]: links: must be an integer from 4 to 4096"),
        ("cross", "paper_setting = 65.0", "paper_setting = true", "FILE: paper_setting: must be a finite number (mm)"),
    ],
)
def test_booleans_and_strings_are_not_numbers(tmp_path, scenario, old, new, expected):
    assert _error(tmp_path, _builtin_text(scenario).replace(old, new, 1)).startswith(expected)


def test_integers_are_taken_for_floats(tmp_path):
    text = _builtin_text("cross").replace("W1 = 79.2", "W1 = 79").replace("r_rigid = 7.0", "r_rigid = 7")
    s = load_scenario(_write(tmp_path, text.replace("theta = 45.0", "theta = 45")))
    assert s.object_spec["W1"] == 79.0 and isinstance(s.object_spec["W1"], float)
    assert isinstance(s.hand_spec["r_rigid"], float) and s.pose == (0.0, 0.0, 45.0)
    assert s.closed_form_applicability() is None


# --- rule 3: every wrong type is one line ---------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        (
            'object = "cross"\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n',
            "FILE: object: must be a table ([object] with shape",
        ),
        (_DISC + "pose = 3\n", None),  # a key after [hand] belongs to it
        ("pose = 3\n" + _DISC, "FILE: pose: must be a table ([pose] with x, y, theta), got 3"),
        ("grid = [1, 2]\n" + _DISC, "FILE: grid: must be a table ([grid] with resolution"),
        ('soft = "thick"\n' + _DISC, "FILE: soft: must be a table ([soft] with shape"),
        ('hand = 1\n[object]\nshape = "disc"\nradius = 1.0\n', "FILE: hand: must be a table ([hand] with type"),
        (
            '[object]\nwkt = 5\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n',
            "FILE [object]: wkt: must be a WKT string (POLYGON or MULTIPOLYGON, mm), got 5",
        ),
        (
            '[object]\nshape = "disc"\nradius = 1.0\n[hand]\ntype = "fingers"\nfinger = 3\n',
            "FILE [hand]: finger: must be an array of 1 to 64 finger tables",
        ),
        (
            '[object]\nshape = "disc"\nradius = 1.0\n[hand]\ntype = "fingers"\nfinger = [3]\n',
            "FILE [hand]: finger[0]: must be a table (with origin, direction, r_rigid, r_soft, pivot, turn, wkt, "
            "file, mm_per_pixel, mm_per_unit, layer, threshold, invert, polygonization_error_mm, rounding, "
            "soft_offset, soft_wkt), got 3",
        ),
        (
            '[object]\nshape = "disc"\nradius = 1.0\n[hand]\ntype = "fingers"\n'
            "finger = [{ origin = 1, r_rigid = 1.0 }]\n",
            "FILE [hand]: finger[0].origin: must be an array of two finite numbers [x, y] (mm), got 1",
        ),
        (
            '[object]\nshape = 7\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n',
            "FILE [object]: shape: must be one of cross, H,",
        ),
        (
            '[object]\nshape = "pyramid"\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n',
            "FILE [object]: shape: must be one of",
        ),
        ('[object]\nradius = 1.0\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n', "FILE [object]: give 'shape'"),
        ('[object]\nshape = "disc"\nradius = 1.0\n[hand]\ntype = 2\n', "FILE [hand]: type: must be one of two-finger,"),
        ('[object]\nshape = "disc"\nradius = 1.0\n[hand]\nr_rigid = 1.0\n', "FILE [hand]: missing key 'type'"),
        ('[object]\nshape = "disc"\nradius = 1.0\n', "FILE: missing table [hand]"),
        (
            '[object]\nshape = "disc"\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n',
            "FILE [object]: missing key 'radius'",
        ),
        ("closed_form = 3\n" + _DISC, "FILE: closed_form: must be one of cross, four-bar,"),
        (_DISC.replace('name = "d"', "name = 3"), "FILE: name: must be a string"),
    ],
)
def test_wrong_types_are_one_line(tmp_path, text, expected):
    if expected is None:
        assert _error(tmp_path, text).startswith("FILE [hand]: unknown key 'pose'")
        return
    assert _error(tmp_path, text).startswith(expected)


def test_the_cli_prints_one_line(tmp_path, capsys):
    path = _write(tmp_path, 'object = "cross"\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\n')
    for command in (["conditions", str(path)], ["check", str(path), "--d", "3"], ["sweep", str(path)]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err and f"{path}: object: must be a table" in err


# --- rule 4: sizes are bounded before anything is allocated ---------------------------------------


@pytest.mark.parametrize(
    "obj, expected",
    [
        ('shape = "disc"\nradius = 5.0\nsegments = 1000000000', "segments: must be an integer from 8 to 4096"),
        ('shape = "ellipse"\na = 5.0\nb = 3.0\nsegments = 4097', "segments: must be an integer from 8 to 4096"),
        ('shape = "disc"\nradius = 5.0\nsegments = 7', "segments: must be an integer from 8 to 4096"),
        ('shape = "n_bar"\nn = 13\na = 10.0\nt = 1.0', "n: must be an integer >= 4 (links), limited to n <= 12"),
        ('shape = "n_bar"\nn = 3\na = 10.0\nt = 1.0', "n: must be an integer >= 4"),
        ('shape = "strap"\nl = 300.0\nt = 1.0\nlinks = 4097', "links: must be an integer from 4 to 4096"),
    ],
)
def test_sizes_are_bounded(tmp_path, obj, expected):
    text = f'[object]\n{obj}\n[hand]\ntype = "two-finger"\nr_rigid = 1.0\nr_soft = 2.0\n'
    assert _error(tmp_path, text).startswith(f"FILE [object]: {expected}")


def test_disc_segments_within_bounds_are_used(tmp_path):
    s = load_scenario(_write(tmp_path, _DISC.replace("radius = 10.0", "radius = 10.0\nsegments = 4096")))
    assert s.object_spec["segments"] == 4096 and len(s.object_model().rigid.exterior.coords) == 4097


def test_quad_segs_is_bounded(tmp_path):
    text = _DISC.replace("[hand]", "[soft]\noffset = 1.0\nquad_segs = 100000\n[hand]")
    assert "quad_segs: must be an integer >= 1" in _error(tmp_path, text)


def test_file_over_one_megabyte_is_refused(tmp_path):
    text = _DISC + "# " + "x" * MAX_SCENARIO_BYTES + "\n"
    assert _error(tmp_path, text).startswith("FILE: ") and "at most 1000000 bytes (1 MB)" in _error(tmp_path, text)


# --- rule 5: values without meaning are refused -----------------------------------------------------


@pytest.mark.parametrize(
    "scenario, old, new, expected",
    [
        (
            "cross",
            "r_rigid = 7.0",
            "r_rigid = -7.0",
            "FILE [hand]: r_rigid: must be a finite number > 0 (mm), got -7.0",
        ),
        ("cross", "r_rigid = 7.0", "r_rigid = 0", "FILE [hand]: r_rigid: must be a finite number > 0 (mm), got 0"),
        ("four-bar", "r_soft = 10.5", "r_soft = 5.0", "FILE [hand]: r_soft: must be >= r_rigid"),
        (
            "cuboids",
            "soft_offset = 4.8",
            "soft_offset = -0.1",
            "FILE [hand]: soft_offset: must be a finite number >= 0",
        ),
        ("cuboids", "L = 30.7", "L = inf", "FILE [hand]: L: must be a finite number > 0 (mm), got inf"),
        ("cuboids", "c = 55.2", "c = nan", "FILE [object]: c: must be a finite number > 0 (mm), got nan"),
        ("H", "thickness = 12.0", "thickness = -12.0", "FILE [object]: thickness: must be a finite number > 0"),
        ("H", "offset = 5.0", "offset = -1.0", "FILE [soft]: offset: must be a finite number >= 0 (mm)"),
        ("cross", "t3 = 35.6", "t3 = 0.0", "FILE [soft]: t3: must be a finite number > 0 (mm)"),
        (
            "cross",
            "paper_setting = 65.0",
            "paper_setting = inf",
            "FILE: paper_setting: must be a finite number (mm), got inf",
        ),
        ("cross", "x = 0.0", "x = -inf", "FILE [pose]: x: must be a finite number (mm), got -inf"),
        ("cross", "theta = 45.0", "theta = nan", "FILE [pose]: theta: must be a finite number (degrees), got nan"),
        ("cross", "resolution = 0.5", "resolution = 0.0", "FILE [grid]: resolution: must be a number from 0.001 to"),
        (
            "cross",
            "angle_resolution = 0.5",
            "angle_resolution = inf",
            "FILE [grid]: angle_resolution: must be a number",
        ),
        (
            "four-bar",
            "[sweep]",
            "memory_budget_gb = -1\n[sweep]",
            "FILE [grid]: memory_budget_gb: must be a number from 0.001 to 1024 (GB)",
        ),
        ("cross", "step = 2.0", "step = -2.0", "FILE [sweep]: step: must be a number from 1e-06 to 1e+06 (mm)"),
        ("cross", "from = 40.0", "from = nan", "FILE [sweep]: from: must be a finite number (mm)"),
        ("cross", "step = 2.0", "step = 2.0\ntolerance = 0", "FILE [sweep]: tolerance: must be a number from 1e-06"),
        (
            "c-ring",
            "origin = [0.0, 0.0]",
            "origin = [0.0, inf]",
            "FILE [hand]: finger[0].origin: must be an array of two",
        ),
        ("disc-3f", "r_rigid = 7.0", "r_rigid = 7.0\nfirst_angle = nan", "FILE [hand]: first_angle: must be a finite"),
    ],
)
def test_meaningless_values_are_refused(tmp_path, scenario, old, new, expected):
    text = _builtin_text(scenario)
    assert old in text
    assert _error(tmp_path, text.replace(old, new, 1)).startswith(expected)


def test_sweep_tolerance_is_the_default_of_sweep_tolerance(tmp_path, capsys):
    import json

    from verify.cli import main

    assert load_scenario("six-bar").sweep["tolerance"] == 0.5
    text = _builtin_text("disc-3f").replace("[sweep]", "[sweep]\ntolerance = 0.75", 1)
    path = _write(tmp_path, text)
    args = [
        "sweep",
        str(path),
        "--from",
        "26",
        "--to",
        "30",
        "--step",
        "4",
        "--resolution",
        "2",
        "--angle-resolution",
        "10",
        "--json",
    ]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["tolerance_mm"] == 0.75
    assert main([*args, "--tolerance", "0.5"]) == 0
    assert json.loads(capsys.readouterr().out)["tolerance_mm"] == 0.5


# --- rule 6: closed forms apply to the hand and pose they were derived for -------------------------


def test_every_builtin_closed_form_applies():
    for name in builtin_scenarios():
        assert load_scenario(name).closed_form_applicability() is None, name


@pytest.mark.parametrize(
    "scenario, old, new, reason",
    [
        ("cross", 'type = "two-finger"', 'type = "three-finger"', "derived for a two-finger hand, not a three-finger"),
        ("cross", "theta = 45.0", "theta = 30.0", "opposite concave corners"),
        ("cross", "theta = 45.0", "theta = 0.0", "opposite concave corners"),
        ("cross", "x = 0.0", "x = 1.0", "x = y = 0"),
        ("cross", "r_rigid = 7.0", "r_rigid = 7.0\nr_soft = 9.0", "rigid fingers"),
        ("four-bar", "r_soft = 10.5", "", "give r_soft"),
    ],
)
def test_a_closed_form_off_its_hand_or_pose_does_not_apply(tmp_path, scenario, old, new, reason):
    text = _builtin_text(scenario)
    assert old in text
    s = load_scenario(_write(tmp_path, text.replace(old, new, 1)))
    why = s.closed_form_applicability()
    assert why is not None and reason in why and "\n" not in why
    with pytest.raises(ScenarioError, match="does not apply"):
        s.closed_form_ranges()


@pytest.mark.parametrize("theta", [45.0, 135.0, -45.0, 225.0, 405.0])
def test_cross_closed_form_applies_modulo_90_degrees(tmp_path, theta):
    text = _builtin_text("cross").replace("theta = 45.0", f"theta = {theta}")
    assert load_scenario(_write(tmp_path, text)).closed_form_applicability() is None


def test_cross_closed_form_needs_a_soft_cross(tmp_path):
    text = _builtin_text("cross")
    start, end = text.index("[soft]"), text.index("[hand]")
    s = load_scenario(_write(tmp_path, text[:start] + "[soft]\noffset = 5.0\n" + text[end:]))
    assert "soft cross" in s.closed_form_applicability()


def test_a_parallel_gripper_closed_form_needs_a_parallel_gripper(tmp_path):
    text = _builtin_text("spheres")
    start, end = text.index("[hand]"), text.index("[grid]")
    s = load_scenario(_write(tmp_path, text[:start] + '[hand]\ntype = "two-finger"\nr_rigid = 7.0\n' + text[end:]))
    assert "parallel gripper" in s.closed_form_applicability()


@pytest.mark.parametrize(
    "scenario, old, new, expected",
    [
        (
            "H",
            'name = "H"',
            'name = "H"\nclosed_form = "cross"',
            "FILE: closed_form: 'cross' was derived for [object] shape = \"cross\", got shape 'H'",
        ),
        (
            "four-bar-nbar",
            "n = 4",
            "n = 5",
            "FILE: closed_form: 'four-bar' was derived for [object] shape = \"four_bar\" "
            "or shape = \"n_bar\" with n = 4, got shape 'n_bar' with n = 5",
        ),
        (
            "cylinders",
            'closed_form = "cylinders"',
            'closed_form = "spheres"',
            "FILE: closed_form: 'spheres' was derived",
        ),
        ("five-bar", 'name = "five-bar"', 'name = "five-bar"\nclosed_form = "strap"', "FILE: closed_form: 'strap'"),
        (
            "cross",
            'closed_form = "cross"',
            'closed_form = "Cross"',
            "FILE: closed_form: must be one of cross, four-bar",
        ),
    ],
)
def test_a_closed_form_for_another_object_is_an_error(tmp_path, scenario, old, new, expected):
    text = _builtin_text(scenario)
    assert old in text
    assert _error(tmp_path, text.replace(old, new, 1)).startswith(expected)


# --- rule 7: files ------------------------------------------------------------------------------------


def test_a_path_is_a_file_never_a_builtin(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match=r"^\./H: no such scenario file$"):
        load_scenario("./H")
    Path("H").write_text(_DISC)  # a file named like a built-in: the file wins
    for arg in ("./H", "H", str(tmp_path / "H")):
        s = load_scenario(arg)
        assert s.name == "d" and s.object_spec["shape"] == "disc", arg
    assert load_scenario("cross").name == "cross"  # no file named cross here: the built-in
    os.mkdir("cross")  # a directory does not hide the built-in name
    assert load_scenario("cross").name == "cross"
    with pytest.raises(ScenarioError, match="no scenario 'nonesuch': not a file, and not a built-in"):
        load_scenario("nonesuch")


def test_unusable_files_are_one_line_errors(tmp_path):
    cases = [(tmp_path, "is a directory")]
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(_DISC.encode().replace(b'"d"', b'"\xe9"'))
    cases.append((bad, "not UTF-8 text"))
    cases.append((_write(tmp_path, "name = \n", "broken.toml"), "not valid TOML"))
    cases.append((_write(tmp_path, "x = " + "[" * 3000 + "]" * 3000 + "\n", "deep.toml"), "not valid TOML"))
    if os.path.exists("/dev/zero"):
        cases.append((Path("/dev/zero"), "not a regular file"))
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "fifo.toml"
        os.mkfifo(fifo)
        cases.append((fifo, "not a regular file"))  # refused before opening: reading would block
    for path, expected in cases:
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        message = str(info.value)
        assert message.startswith(f"{path}: ") and expected in message and "\n" not in message, message


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file_is_a_one_line_error(tmp_path):
    path = _write(tmp_path, _DISC)
    path.chmod(0)
    try:
        with pytest.raises(ScenarioError, match=r"s\.toml: cannot read the scenario file: Permission denied$"):
            load_scenario(path)
    finally:
        path.chmod(0o644)


def test_check_output_path(tmp_path):
    check_output_path(tmp_path / "fig.png", "--out", (".png", ".svg"))
    check_output_path(tmp_path / "any.data", "output file")
    for path, suffixes, expected in [
        (tmp_path / "missing" / "fig.png", None, "does not exist"),
        (tmp_path, None, "is a directory"),
        (tmp_path / "fig.jpg", (".png", ".svg"), "suffix '.jpg' is not supported; use one of .png, .svg"),
        (tmp_path / "fig", (".png", ".svg"), "suffix '(none)' is not supported"),
    ]:
        with pytest.raises(ScenarioError) as info:
            check_output_path(path, "--out", suffixes)
        assert str(info.value).startswith(f"--out '{path}': ") and expected in str(info.value)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes anywhere")
def test_check_output_path_refuses_a_read_only_directory(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(ScenarioError, match="is not writable"):
            check_output_path(ro / "fig.png", "--out", (".png",))
    finally:
        ro.chmod(0o755)


# --- rule 8: parsing imports no verifier; kind -------------------------------------------------------


def test_scenario_parsing_imports_no_verifier():
    code = (
        "import sys\nfrom verify.scenario import builtin_scenarios, load_scenario\n"
        "for n in builtin_scenarios():\n    s = load_scenario(n)\n    s.kind\n"
        "    s.closed_form_applicability()\n    s.closed_form and s.closed_form_ranges()\n"
        "print(sorted(m for m in sys.modules if m.startswith('verify.')))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, check=True
    ).stdout
    # the scenario, its schema, the closed forms' registry and the kinds' registry: no kind, no verifier
    assert eval(out) == ["verify.closed_forms", "verify.kinds", "verify.scenario", "verify.schema"]  # noqa: S307


@pytest.mark.parametrize(
    "name, kind",
    [
        ("cross", "polygon"),
        ("H", "polygon"),
        ("c-ring", "polygon"),
        ("disc-3f", "polygon"),
        ("four-bar", "four_bar"),
        ("four-bar-nbar", "n_bar"),
        ("five-bar", "n_bar"),
        ("strap", "n_bar"),
        ("cuboids", "string_bodies"),
        ("cylinders", "string_bodies"),
        ("spheres", "string_bodies"),
    ],
)
def test_kind(name, kind):
    assert load_scenario(name).kind == kind


def test_closed_forms_read_scenarios_in_one_place():
    # conditions/ holds the formulas on parameter sets; the registry builds them from a scenario.
    from conditions import round_bodies
    from verify.closed_forms import CLOSED_FORM_REGISTRY
    from verify.schema import CLOSED_FORMS

    assert set(CLOSED_FORM_REGISTRY) == set(CLOSED_FORMS)
    assert not hasattr(round_bodies, "round_body_parameters")
    p = load_scenario("spheres").closed_form_parameters()
    assert isinstance(p, round_bodies.SphereStringParameters)
    assert math.isclose(round_bodies.round_body_conditions(p).grasp.upper, 6.0)


@pytest.mark.parametrize(
    "shape",
    [
        'shape = "n_bar"\nn = 5\na = 60.0\nt = 3.0',
        'shape = "four_bar"\na = 79.9\nt = 3.7',
        'shape = "strap"\nl = 300.0\nt = 3.0',
    ],
)
def test_loops_need_a_two_finger_hand(tmp_path, shape):
    # The loop verifiers put the fingers at (+-d_mn/2, 0); another hand would be silently ignored.
    f = tmp_path / "loop.toml"
    f.write_text(f'parameter = "d_mn"\n[object]\n{shape}\n[hand]\ntype = "three-finger"\nr_rigid = 7.0\nr_soft = 9.0\n')
    with pytest.raises(ScenarioError, match=r'type must be "two-finger", got .three-finger.'):
        load_scenario(f)
