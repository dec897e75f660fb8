"""Regenerate every figure in docs/figures/ (``make figures``); the list below is the whole folder.

Each figure is made by the command a user would run (``caging-verify ...``) or, for the two that
combine several checks, by the plotting function that the command uses. Run from the repository
root: ``python docs/figures.py [NAME ...]`` (default all; a sweep takes minutes on two cores).
tests/docs/test_docs.py checks that docs/figures/ holds exactly the files named here.
"""

from __future__ import annotations

import sys
from pathlib import Path

OUT = Path(__file__).resolve().parent / "figures"


def _cli(*args: str) -> None:
    from verify.cli import main

    code = main(list(args))
    if code != 0:
        raise SystemExit(f"caging-verify {' '.join(args)} exited {code}")


def _four_bar_witnesses(path: Path) -> None:
    from cspace.tolerances import DEFAULT_REFINE_LEVELS
    from verify.interface import verifier_for
    from verify.kinds.four_bar.plots import plot_loop_checks
    from verify.scenario import load_scenario

    v = verifier_for(load_scenario("four-bar"))
    results = [v._run(d, DEFAULT_REFINE_LEVELS, v.budget.memory_gb, label=True) for d in (80.0, 88.8, 95.5, 97.0)]
    plot_loop_checks(results, v.loop, v.hand, path)


def _cost(path: Path) -> None:
    import runpy

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "benchmarks"))
    argv, sys.argv = sys.argv, [sys.argv[0], "--figure"]  # redraw from benchmarks/results/cost.json only
    try:
        runpy.run_path(str(root / "benchmarks" / "bench_cost.py"), run_name="__main__")  # writes this figure
    finally:
        sys.argv = argv


def _study(path: Path) -> None:
    import runpy

    root = Path(__file__).resolve().parents[1]
    argv, sys.argv = sys.argv, [sys.argv[0]]  # its own defaults: the stored study, this figure
    try:
        runpy.run_path(str(root / "benchmarks" / "cross_family_study.py"), run_name="__main__")  # writes this figure
    finally:
        sys.argv = argv


def _jaw_window(path: Path) -> None:
    from verify.kinds.string_bodies.plots import window_figure

    window_figure(str(path))


def _table_finger_energy(path: Path) -> None:
    """The escape energy of table-finger's cylinder against the finger's height (the energy command, per setting)."""
    import numpy as np

    from cspace.energy import EnergyLimits
    from verify.interface import verifier_for
    from verify.kinds.polygon.plots import plot_energy_curve
    from verify.scenario import load_scenario

    v = verifier_for(load_scenario("table-finger"))
    limits = EnergyLimits(tolerance_mm=0.1, seconds=20.0)
    energies = [v.escape_energy(float(d), limits=limits) for d in np.arange(14.5, 20.01, 0.5)]
    plot_energy_curve(energies, v.obj, v.hand, v.scenario.pose, path, parameter=v.scenario.parameter,
                      title="table-finger: a cylinder in a V-block under one flat finger, 50 g")  # fmt: skip


#: file name -> how it is made (a command line, or a function of the output path).
FIGURES = {
    "cross_sweep.png": ("sweep", "cross", "--plot", "{out}"),
    "cross_slice_65.png": ("plot", "cross", "--d", "65", "--out", "{out}"),
    "cross_escape_80.png": (
        "plot",
        "cross",
        "--d",
        "80",
        "--kind",
        "escape",
        "--out",
        "{out}",
        "--gif",
        "{dir}/cross_escape_80.gif",
    ),
    "cross_escape_80.gif": None,  # written with cross_escape_80.png
    "cylinders_sweep.png": ("sweep", "cylinders", "--plot", "{out}"),
    "four_bar_witnesses.png": _four_bar_witnesses,
    "jaw_window.png": _jaw_window,
    "cost_against_resolution.png": _cost,  # redrawn from benchmarks/results/cost.json (bench_cost.py measures)
    "cross_design.png": ("design", "cross", "--settings", "5", "--time-limit", "30", "--plot", "{out}"),
    "cross_family_study.png": _study,  # benchmarks/cross_family_study.py, from the study's dataset
    "v_jaws_hex_sweep.png": ("sweep", "v-jaws-hex", "--quiet", "--plot", "{out}"),
    "v_jaws_hex_slice.png": ("plot", "v-jaws-hex", "--d", "19.5", "--out", "{out}"),
    "flat_jaws_escape.png": ("plot", "flat-jaws", "--d", "20", "--kind", "escape", "--out", "{out}"),
    "linkage_2f_slice.png": ("plot", "linkage-2f", "--d", "15", "--out", "{out}"),
    "table_finger_energy.png": _table_finger_energy,
}


def make(name: str) -> None:
    """Write ``docs/figures/<name>``."""
    how = FIGURES[name]
    out = OUT / name
    if how is None:
        return
    if callable(how):
        how(out)
    else:
        _cli(*(a.format(out=out, dir=OUT) for a in how))
    print(f"wrote {out.relative_to(OUT.parent.parent)}")


if __name__ == "__main__":
    sys.path.insert(0, str(OUT.parent.parent))
    for n in sys.argv[1:] or list(FIGURES):
        make(n)
