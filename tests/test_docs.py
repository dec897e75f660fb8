"""The committed figures are exactly those docs/figures.py makes; the band chart draws brackets, not half steps."""

import importlib.util
from pathlib import Path

from verify.plots import _verdict_spans
from verify.verdicts import Bracket

ROOT = Path(__file__).resolve().parents[1]


def test_committed_figures_are_the_script_list():
    spec = importlib.util.spec_from_file_location("docs_figures", ROOT / "docs" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    committed = sorted(p.name for p in (ROOT / "docs" / "figures").iterdir() if p.is_file())
    assert committed == sorted(module.FIGURES)


def test_band_spans_follow_the_brackets():
    b = Bracket("grasp", "upper", 66.05, 66.14, "proven", "refuted")
    spans = _verdict_spans([64.0, 66.0, 68.0, 70.0], ["proven", "proven", "refuted", "unknown"], [b])
    assert spans == [(64.0, 66.0, "proven"), (66.0, 66.05, "proven"), (66.05, 66.14, "undecided"),
                     (66.14, 68.0, "refuted"), (68.0, 70.0, "undecided")]
    # a bracket that straddles an unknown row still places the change
    b = Bracket("grasp", "lower", 26.993, 27.007, "refuted", "proven")
    spans = _verdict_spans([26.0, 27.0, 28.0], ["refuted", "unknown", "proven"], [b])
    assert spans == [(26.0, 26.993, "refuted"), (26.993, 27.0, "undecided"), (27.0, 27.007, "undecided"),
                     (27.007, 28.0, "proven")]
