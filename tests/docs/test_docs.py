"""Committed figures are those docs/figures.py makes; band charts draw brackets; every shown output is current."""

import importlib.util

import pytest

from tests.helpers import REPO
from verify.figures import _verdict_spans
from verify.verdicts import Bracket


def test_committed_figures_are_the_script_list():
    spec = importlib.util.spec_from_file_location("docs_figures", REPO / "docs" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    committed = sorted(p.name for p in (REPO / "docs" / "figures").iterdir() if p.is_file())
    assert committed == sorted(module.FIGURES)


def test_band_spans_follow_the_brackets():
    b = Bracket("grasp", "upper", 66.05, 66.14, "proven", "refuted")
    spans = _verdict_spans([64.0, 66.0, 68.0, 70.0], ["proven", "proven", "refuted", "unknown"], [b])
    assert spans == [
        (64.0, 66.0, "proven"),
        (66.0, 66.05, "proven"),
        (66.05, 66.14, "undecided"),
        (66.14, 68.0, "refuted"),
        (68.0, 70.0, "undecided"),
    ]
    # a bracket that straddles an unknown row still places the change
    b = Bracket("grasp", "lower", 26.993, 27.007, "refuted", "proven")
    spans = _verdict_spans([26.0, 27.0, 28.0], ["refuted", "unknown", "proven"], [b])
    assert spans == [
        (26.0, 26.993, "refuted"),
        (26.993, 27.0, "undecided"),
        (27.0, 27.007, "undecided"),
        (27.007, 28.0, "proven"),
    ]


def _generate():
    spec = importlib.util.spec_from_file_location("docs_generate", REPO / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GENERATE = _generate()
SHOWN = [
    (path.relative_to(REPO).as_posix(), command, shown)
    for path in GENERATE.markdown_files()
    for command, shown in GENERATE.blocks(path.read_text())
]


def test_outputs_are_marked():
    """README.md and docs/ show outputs; every marked block names a caging-verify command or a benchmark's report."""
    files = {f for f, _, _ in SHOWN}
    assert {"README.md", "docs/method.md"} <= files
    for path in GENERATE.markdown_files():
        text = path.read_text()
        assert text.count("<!-- output: ") == text.count("<!-- end output -->") == len(GENERATE.blocks(text))


def test_normalize_ignores_only_timings():
    n = GENERATE.normalize
    assert n("sweep of d_mn (mm), 3 settings, 4.7 s") == n("sweep of d_mn (mm), 3 settings, 28.3 s")
    assert n('{"seconds": 1.8407, "d": 60.0}') == n('{"seconds": 12, "d": 60.0}')
    assert n("width 0.500 mm") != n("width 0.600 mm")
    assert n('"cells": 4811') != n('"cells": 4812')


def _shown_param(f, command, shown):
    marks = [pytest.mark.slow] if " sweep " in f" {command} " else []
    return pytest.param(command, shown, id=f"{f}: {command}", marks=marks)


@pytest.mark.slow
@pytest.mark.parametrize(("command", "shown"), [_shown_param(*s) for s in SHOWN])
def test_shown_output_is_current(command, shown):
    """Each shown output is what its command prints now (``make docs`` rewrites them), timings aside."""
    assert GENERATE.normalize(GENERATE.run(command)) == GENERATE.normalize(shown), (
        f"the output shown for `{command}` is stale: run `make docs`"
    )


def test_readme_example_is_the_example_file():
    """The README's scenario example is docs/examples/h-plate.toml (its header comments aside)."""
    readme = (REPO / "README.md").read_text()
    example = (REPO / "docs" / "examples" / "h-plate.toml").read_text()
    body = example[example.index('name = "h-plate"') :]
    assert f"```toml\n{body}```" in readme


def test_rendered_notebooks_are_current():
    """Every notebook has a rendering in docs/notebooks/ (``make docs``), and no rendering is orphaned."""
    notebooks = {p.stem for p in (REPO / "benchmarks").glob("*.ipynb")}
    rendered = {p.stem for p in (REPO / "docs" / "notebooks").glob("*.md")}
    assert notebooks and rendered == notebooks  # (two empty globs would agree)
    for stem in notebooks:
        import nbformat

        nb = nbformat.read(REPO / "benchmarks" / f"{stem}.ipynb", as_version=4)
        text = (REPO / "docs" / "notebooks" / f"{stem}.md").read_text()
        for cell in nb.cells:
            assert cell.source in text, f"docs/notebooks/{stem}.md predates a change to its notebook: run `make docs`"
