"""The ``caging-verify`` command line; every subcommand works through :mod:`verify.interface`.

Lengths are in mm and angles in degrees everywhere. Subcommands:

``conditions SCENARIO``
    The paper's closed-form sufficient conditions for the scenario's swept hand
    parameter, each end with the equation that binds it (or why the closed form
    does not apply to this hand and pose).
``check SCENARIO --d D``
    The certified numeric verdicts at one hand setting.
``sweep SCENARIO``
    Verdicts over a range of the hand parameter and the brackets of every change.
``plot SCENARIO --d D --out FILE``
    A figure of the check at one setting.
``energy SCENARIO --d D``
    Certified bounds on the escape energy under the scenario's ``[gravity]``.
``design SCENARIO``
    The most robust hand setting: certified margins over the grasp range.
``escape SCENARIO --d D``
    An independent escape search with OMPL (the optional extra ``[ompl]``).

``init FILE``
    Write a commented scenario template to start from.

With ``--fail-unless-proven[=VERDICT]`` (default the grasp), ``check`` exits 1 when
the verdict is not proven at D, and ``sweep`` when it is proven at no setting:
a script or CI job can gate on a verdict by its exit status.
``study STUDY.toml [--out DIR] [--scheduler ADDRESS] [--workers N]``
    A design study on dask.distributed, one Parquet row per point (:mod:`verify.study`).

The CLI never asks which kind of object it holds: the scenario's verifier
(:func:`verify.interface.verifier_for`) answers, :mod:`verify.report` prints.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from cspace.errors import CagingError
from cspace.tolerances import DEFAULT_BUDGET_CELLS, DEFAULT_MEMORY_BUDGET_GB, DEFAULT_TOLERANCE_MM, MAX_BUDGET_CELLS
from verify.verdicts import Verdict

__all__ = ["main", "build_parser"]

_EPILOG = """\
Units: every length is in millimetres (mm), every angle in degrees.
Equations are those of Kim, Maeda and Komiyama, "Caging-based grasping of
deformable objects for geometry-based robotic manipulation": Eqs. 1-10 define
the conditions, Eqs. 11-22 the cross, Eqs. 23-25 and 44-49 the four-bar loop,
Eqs. 26-40 the cuboids on a string.
Exit status: 0 done; 1 the verdict of --fail-unless-proven is not proven;
2 a bad input (one line naming it); 3 an internal error (a bug: please report
it; CAGING_VERIFY_TRACEBACK=1 prints the traceback); 130 interrupted (Ctrl-C).
"""

#: Exit statuses (documented in the epilog of every command).
EXIT_DONE, EXIT_NOT_PROVEN, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

#: The range of every numeric option, checked before any computing: option dest -> (least, most, unit).
#: Cells and tolerances are bounded so that a grid's size, a bisection and a timer stay finite.
OPTION_RANGES = {
    "resolution": (1e-3, 1e3, "mm"),
    "angle_resolution": (1e-3, 90.0, "degrees"),
    "memory_budget": (1e-3, 1024.0, "GB"),
    "tolerance": (1e-6, 1e3, "mm"),
    "step": (1e-6, 1e6, "mm"),
    "time_limit": (1e-3, 86_400.0, "s"),
    "settings": (2, 1000, ""),
    "max_refine": (0, 8, ""),
    "energy_cells": (1, 100_000_000, ""),
    "seed": (0, 2**31 - 1, ""),
    "d": (-1e6, 1e6, "mm"),
    "start": (-1e6, 1e6, "mm"),
    "stop": (-1e6, 1e6, "mm"),
    "theta": (-1e6, 1e6, "degrees"),
}


def _scenario_help() -> str:
    from verify.scenario import builtin_scenarios

    return (
        f"a scenario TOML file, or a built-in scenario ({', '.join(builtin_scenarios())}); a name with a "
        "path separator, or naming an existing file, is a file"
    )


def _subcommand(
    sub, name: str, help: str, description: str, *, positional: tuple[str, str, str] | None = None
) -> argparse.ArgumentParser:
    """A subcommand taking SCENARIO (or ``positional``: dest, metavar, help), with the shared epilog."""
    p = sub.add_parser(
        name, help=help, description=description, epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    dest, metavar, text = positional or ("scenario", "SCENARIO", _scenario_help())
    p.add_argument(dest, metavar=metavar, help=text)
    p.add_argument("--quiet", action="store_true", help="no progress bars and no notices on stderr")
    return p


def _cells(p, what: str) -> None:
    p.add_argument(
        "--resolution",
        type=float,
        metavar="MM",
        help=f"cell size in x and y {what}, mm (default: the scenario's; boxes of poses for bodies on a string)",
    )
    p.add_argument(
        "--angle-resolution",
        type=float,
        metavar="DEG",
        help="cell size in theta (and in the four-bar's joint angle phi), degrees (default: the scenario's)",
    )
    p.add_argument(
        "--memory-budget",
        type=float,
        metavar="GB",
        help=f"refuse grids above this many GB (default {DEFAULT_MEMORY_BUDGET_GB:g})",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``caging-verify``."""
    parser = argparse.ArgumentParser(
        prog="caging-verify",
        description="Caging-based grasping of deformable objects: the paper's closed-form sufficient "
        "conditions and a certified numeric verifier of its definition (Eqs. 1-10).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from verify._version import __version__

    parser.add_argument("--version", action="version", version=f"caging-verify {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _subcommand(
        sub,
        "conditions",
        help="closed-form ranges of the swept hand parameter (mm)",
        description="Print the paper's closed-form sufficient conditions for SCENARIO: the range of the "
        "swept hand parameter (d_mn or d_tip, mm) where the rigid-part caging condition holds "
        "(cross: Eqs. 11-13, 20; four-bar: Eq. 23 via Eqs. 44-46; cuboids: Eqs. 26-37; strap: our "
        "convex-hull condition), where the soft-part deformation condition holds (cross: Eqs. 14-17; "
        "four-bar: Eq. 23; cuboids: Eq. 38), and their intersection, the grasp range, with the "
        "equation that binds each end. A closed form is applied only to the hand and pose it was "
        "derived for; elsewhere it is reported as not applicable.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (values unrounded, mm)")
    p.set_defaults(run=_run_conditions)

    p = _subcommand(
        sub,
        "check",
        help="certified numeric verdicts at one hand setting",
        description="Compute the paper's definition (Eqs. 1-10) for SCENARIO at hand parameter D (mm) and "
        "print certified verdicts: rigid-part caging (Eqs. 7-9), soft-part deformation as the grasp "
        "needs it, the grasp, and the kind's own (q_obj free and Eq. 10 as printed for polygons; body "
        "and string for bodies on a string). 'proven' and 'refuted' are proofs; 'unknown' means the "
        "resolution cannot decide (try a finer one).",
    )
    p.add_argument(
        "--d",
        type=float,
        metavar="D",
        help="the swept hand parameter (d_mn, r_d, a finger radius, ...), mm; not needed for a fixed hand",
    )
    _cells(p, "")
    p.add_argument(
        "--fast",
        action="store_true",
        help="leave out the verdicts that need every cell (Eq. 10 as printed, then 'unknown': not "
        "computed); the grasp's verdicts come from fills from q_obj, whose cost grows with the cage",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _gate(p, "is not proven at D")
    p.set_defaults(run=_run_check)

    p = _subcommand(
        sub,
        "sweep",
        help="verdicts over a range of the hand parameter, and the critical settings",
        description="Run the certified check at every value of the swept hand parameter (mm) from D0 to "
        "D1 in steps of S, beside the paper's closed-form verdicts; settle rows left unknown; then "
        "locate every change of every verdict by bisection to a bracket [lo, hi] proven on both "
        "sides (a bracket wider than --tolerance says what limited it), and compare the numeric "
        "ranges with the closed-form ones (how many mm each closed-form end gives away, or a "
        "finding when it is not sound).",
    )
    p.add_argument("--from", dest="start", type=float, metavar="D0", help="first value, mm (default: scenario)")
    p.add_argument("--to", dest="stop", type=float, metavar="D1", help="last value, mm (default: scenario)")
    p.add_argument("--step", type=float, metavar="S", help="step, mm (default: scenario)")
    _cells(p, "of the sweep rows (default: the scenario's [sweep], else [grid])")
    p.add_argument(
        "--tolerance",
        type=float,
        metavar="MM",
        help="bisect each bracket down to this width, mm (default: the scenario's [sweep] tolerance, else 0.1)",
    )
    p.add_argument(
        "--max-refine",
        type=int,
        default=2,
        metavar="N",
        help="refinement depth (default 2): each kind halves its undecided cells or boxes up to its "
        "default depth + N - 2 times and splits up to 4^(N - 2) times its default number of them "
        "(polygons: 6 halvings of a cell, 200000 split cells a verdict; with --no-adaptive, grids "
        "up to 2^N times finer)",
    )
    p.add_argument(
        "--no-adaptive",
        action="store_true",
        help="polygons: re-check unknown settings on finer uniform grids (--max-refine) instead of "
        "splitting only the mixed cells that decide",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=120.0,
        metavar="SECONDS",
        help="stop bisecting brackets this long after the rows are done, and covering the ranges by "
        "interval proofs this long after that; both stay sound and say that the time limit stopped "
        "them (default 120 s)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (no progress bar)")
    p.add_argument("--plot", metavar="FILE", help="draw the sweep as a band chart (.png, .svg or .pdf)")
    _gate(p, "is proven at no setting of the sweep")
    p.set_defaults(run=_run_sweep)

    p = _subcommand(
        sub,
        "plot",
        help="draw a theta slice of configuration space, an escape, or a witness",
        description="Check SCENARIO at hand parameter D (mm) and draw it. Polygons: --kind slice (default), "
        "the x-y plane of configurations at one theta (degrees; default q_obj's) with the rigid "
        "C-obstacles, q_obj's component of C_free, C'_free and the uncertain cells, beside the "
        "object at q_obj; --kind escape, when the cage is open, the object's path from q_obj to "
        "Q_dist through surely free cells as a filmstrip (and an animated GIF with --gif). The "
        "four-bar loop: its witness configuration around the fingers at D.",
    )
    p.add_argument("--d", type=float, metavar="D", help="the swept hand parameter, mm; not needed for a fixed hand")
    p.add_argument("--kind", choices=("slice", "escape"), default="slice", help="what to draw")
    p.add_argument("--out", required=True, metavar="FILE", help="figure file, .png, .svg or .pdf")
    p.add_argument("--gif", metavar="FILE", help="with --kind escape: also write an animated GIF")
    p.add_argument("--theta", type=float, metavar="DEG", help="with --kind slice: the slice's theta, degrees")
    p.add_argument("--resolution", type=float, metavar="MM", help="cell size in x and y, mm")
    p.add_argument("--angle-resolution", type=float, metavar="DEG", help="cell size in theta, degrees")
    p.set_defaults(run=_run_plot)

    p = sub.add_parser(
        "init",
        help="write a commented scenario template to start from",
        description="Write a commented scenario TOML file to FILE: an H in a two-finger hand, with every "
        "other object source and hand commented out (--hand discs, the default), or a nut between two "
        "polygon V-jaws with rubber pads, with turning fingers and obstacles commented out (--hand polygons).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="the scenario file to write (.toml)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.add_argument(
        "--hand",
        choices=("discs", "polygons"),
        default="discs",
        help="the template's hand: disc fingers (default) or polygon jaws with pads (lengths mm)",
    )
    p.set_defaults(run=_run_init)

    p = _subcommand(
        sub,
        "energy",
        help="certified bounds on the escape energy under gravity (mJ, mm of climb)",
        description="Bound the escape energy of SCENARIO at hand parameter D (mm) under its [gravity] table: "
        "the least, over paths from q_obj to Q_dist in C_free, of the highest potential energy on "
        "the path minus that at q_obj. The lower bound is a proof (from the possibly free cells, each "
        "at its lowest potential); the upper bound comes with an escape path through surely free "
        "cells. A cage has infinite escape energy. The cells that decide either bound are split until "
        "the bounds are within --tolerance (or 1 %% of the climb, whichever is larger), or the cell "
        "budget, the time limit or the finest level stops it (the result says which).",
    )
    p.add_argument("--d", type=float, required=True, metavar="D", help="the swept hand parameter, mm")
    _cells(p, "")
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.1,
        metavar="MM",
        help="refine until the bounds on the climb are this close, mm, or within 1 %% of it (default 0.1)",
    )
    p.add_argument(
        "--energy-cells",
        type=int,
        default=2_000_000,
        metavar="N",
        help="most split cells of the refinement (default 2000000)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=30.0,
        metavar="SECONDS",
        help="stop refining after this long; the bounds stay sound and say so (default 30 s)",
    )
    p.add_argument("--no-refine", action="store_true", help="the grid's own bounds, unrefined")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_run_energy)

    p = _subcommand(
        sub,
        "design",
        help="the most robust hand setting: certified margins over the grasp range",
        description="Scan the certified grasp range of SCENARIO (from its sweep) on a coarse set of settings and "
        "report the setting that maximizes a margin, each a certified lower bound (docs/design.md): "
        "d-margin (mm of hand parameter), pose-tolerance (mm in x and y, degrees in theta), "
        "finger-margin (mm of finger growth, wear or displacement), escape-energy (mJ, with "
        "[gravity]); and the paper's setting beside the best.",
    )
    p.add_argument(
        "--objective",
        default="d-margin",
        choices=("d-margin", "pose-tolerance", "finger-margin", "escape-energy"),
        help="the margin to maximize",
    )
    p.add_argument("--settings", type=int, default=7, metavar="N", help="settings scanned in the grasp range (7)")
    p.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        metavar="SECONDS",
        help="time the sweep's bisection may take (default 60 s)",
    )
    _cells(p, "of the design checks (default: the scenario's [grid])")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE", help="draw the margins against the setting (.png, .svg or .pdf)")
    p.set_defaults(run=_run_design)

    p = _subcommand(
        sub,
        "escape",
        help="an independent escape search with OMPL (optional extra [ompl])",
        description="Search an escape of SCENARIO's rigid part from q_obj to Q_dist at hand parameter D (mm) with "
        "OMPL in SE(2) (theta periodic over a whole turn, no symmetry), the state validity being the "
        "exact clearance of the rigid part. A found path is re-checked exactly. Finding none within "
        "the time limit is no proof of a cage. Needs: pip install .[ompl]",
    )
    p.add_argument("--d", type=float, required=True, metavar="D", help="the swept hand parameter, mm")
    p.add_argument("--time-limit", type=float, default=5.0, metavar="SECONDS", help="planning time (default 5 s)")
    p.add_argument(
        "--planner",
        default="RRTConnect",
        choices=("RRTConnect", "RRT", "KPIECE1", "BKPIECE1", "PRM"),
        help="OMPL planner (default RRTConnect)",
    )
    p.add_argument("--seed", type=int, metavar="N", help="OMPL's random seed")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE", help="draw a found path as a filmstrip (.png, .svg or .pdf)")
    p.set_defaults(run=_run_escape, resolution=None, angle_resolution=None)
    p = _subcommand(
        sub,
        "study",
        help="a design study: a scenario over a grid of object and hand variants, on Dask",
        description="Compute every point of STUDY (a study file: a base scenario, parameter axes and what to "
        "compute at each point; format in docs/studies.md) on dask.distributed, a local cluster "
        "over all cores by default, and save one row per point to OUT/results.parquet as it "
        "finishes. Rerunning the same command computes only the points not yet saved; a changed "
        "study file or product version is refused, never mixed. Needs the extra: pip install "
        "'caging-verifier[study]'.",
        positional=("study", "STUDY", "a study TOML file"),
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="results directory (default: STUDY's name without .toml, plus '-results', beside it)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running dask scheduler, e.g. tcp://host:8786 (default: a local cluster)",
    )
    p.add_argument("--workers", type=int, metavar="N", help="workers of the local cluster (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON object (no progress bar)")
    p.set_defaults(run=_run_study)
    for action in [a for sp in sub.choices.values() for a in sp._actions]:
        if action.dest in OPTION_RANGES and action.help:
            lo, hi, unit = OPTION_RANGES[action.dest]
            action.help += f" [{lo:g} to {hi:g}{' ' + unit if unit else ''}]"
    return parser


def check_option_ranges(args) -> None:
    """Refuse a numeric option outside its range (:data:`OPTION_RANGES`), named as the user wrote it.

    :func:`main` calls it before any subcommand runs, so the subcommands take their numbers as checked.
    """
    for dest, (lo, hi, unit) in OPTION_RANGES.items():
        value = getattr(args, dest, None)
        if value is None or isinstance(value, bool):
            continue
        flag = {"start": "--from", "stop": "--to"}.get(dest, "--" + dest.replace("_", "-"))
        if not math.isfinite(value) or not lo <= value <= hi:
            raise ValueError(
                f"{flag} must be a number from {lo:g} to {hi:g}{' ' + unit if unit else ''}, got {value!r}"
            )
    workers = getattr(args, "workers", None)
    if workers is not None and not 1 <= workers <= (os.cpu_count() or 1):
        raise ValueError(
            f"--workers must be from 1 to this machine's {os.cpu_count() or 1} cores, got {workers} "
            "(use --scheduler for a larger cluster)"
        )


def _gate(p, when: str) -> None:
    p.add_argument(
        "--fail-unless-proven",
        nargs="?",
        const="grasp",
        metavar="VERDICT",
        help=f"exit with status 1 when VERDICT (default grasp; e.g. rigid_caging, soft_deformation) {when}, "
        "after printing the output as usual",
    )


def _gate_key(args, verifier) -> str | None:
    """The verdict key of ``--fail-unless-proven``, checked against the verifier's keys before any computing."""
    key = getattr(args, "fail_unless_proven", None)
    if key is not None and key not in verifier.labels:
        raise ValueError(
            f"--fail-unless-proven {key!r}: not a verdict of this scenario; one of "
            f"{', '.join(verifier.labels)} (write --fail-unless-proven=VERDICT after SCENARIO)"
        )
    return key


def _verifier(args, *, for_sweep: bool = False):
    """The scenario's verifier, with the command's cell sizes and budget."""
    from verify.interface import verifier_for
    from verify.scenario import load_scenario
    from verify.verdicts import Budget

    scenario = load_scenario(args.scenario)
    memory = getattr(args, "memory_budget", None)
    if memory is None:
        memory = scenario.grid.get("memory_budget_gb", DEFAULT_MEMORY_BUDGET_GB)
    extra = getattr(args, "max_refine", 2) - 2
    cells = min(MAX_BUDGET_CELLS, int(DEFAULT_BUDGET_CELLS * 4.0**extra))
    budget = Budget(memory_gb=memory, levels=6 + extra, cells=cells)
    return verifier_for(
        scenario,
        for_sweep=for_sweep,
        resolution=args.resolution,
        angle_resolution=args.angle_resolution,
        budget=budget,
        adaptive=not getattr(args, "no_adaptive", False),
    )


def _print_object(verifier) -> None:
    """What the verifier says of the object (its size against the cells, notes, warnings), before a result."""
    for line in verifier.object_lines():
        print(line)


def _setting(args, verifier) -> float:
    """``--d``, or the setting of a fixed hand; a one-line error when a moving hand is given no ``--d``."""
    fixed = verifier.scenario.fixed_setting
    if args.d is None:
        if fixed is None:
            raise ValueError(
                f"--d is required: the hand of {verifier.scenario.name!r} moves with {verifier.scenario.parameter} (mm)"
            )
        return fixed
    return args.d


def _run_conditions(args) -> int:
    from verify.interface import verifier_for
    from verify.report import conditions_document, conditions_text
    from verify.scenario import ScenarioError, load_scenario

    scenario = load_scenario(args.scenario)
    verifier = verifier_for(scenario)
    if not scenario.closed_form and verifier.known_conditions() is None:
        raise ScenarioError(
            f"{scenario.source}: scenario {scenario.name!r} has no closed form of the paper "
            f"(its numeric ranges: caging-verify sweep {scenario.command_argument})"
        )
    if args.json:
        print(json.dumps(conditions_document(verifier), indent=2, allow_nan=False))
    else:
        print(conditions_text(verifier))
    return 0


def _run_check(args) -> int:
    from verify.report import check_text

    verifier = _verifier(args)
    d = _setting(args, verifier)
    gate = _gate_key(args, verifier)
    keys = tuple(k for k in verifier.labels if k not in verifier.whole_grid_keys) if args.fast else None
    result = verifier.check(d, keys=keys)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, allow_nan=False))
    else:
        print(check_text(verifier, result))
    if gate is not None and result.verdict[gate] != Verdict.PROVEN:
        print(
            f"caging-verify: {gate} is {result.verdict[gate]} at {result.parameter} = {result.d:g} mm, not proven "
            "(--fail-unless-proven)",
            file=sys.stderr,
        )
        return 1
    return 0


def _run_sweep(args) -> int:
    from verify.figures import check_figure_path
    from verify.report import sweep_text
    from verify.sweeps import run_sweep, scenario_sweep_values

    if args.plot:
        check_figure_path(args.plot, "--plot")
    verifier = _verifier(args, for_sweep=True)
    if verifier.scenario.fixed_setting is not None:
        raise ValueError(
            f"scenario {verifier.scenario.name!r} has a fixed hand: nothing to sweep; use "
            '`caging-verify check` (no --d), or sweep a finger radius ([hand] swept = "r_rigid")'
        )
    gate = _gate_key(args, verifier)
    values = scenario_sweep_values(verifier.scenario, args.start, args.stop, args.step)
    tolerance = (
        args.tolerance if args.tolerance is not None else verifier.scenario.sweep.get("tolerance", DEFAULT_TOLERANCE_MM)
    )
    result = run_sweep(
        verifier,
        values,
        tolerance=tolerance,
        time_limit=args.time_limit,
        progress=False if args.json or getattr(args, "quiet", False) else None,
        extend=args.start is None and args.stop is None,  # the [sweep] table's range: extended to where all fails
    )
    # The answer is printed first: a figure that cannot be written then costs only the figure.
    print(json.dumps(result.to_dict(), indent=2, allow_nan=False) if args.json else sweep_text(result), flush=True)
    if args.plot:
        verifier.plot_sweep(result, args.plot)
        if not args.json:
            print(f"band chart written to {args.plot}")
    if gate is not None and not any(r.numeric[gate] == Verdict.PROVEN for r in result.rows):
        print(f"caging-verify: {gate} is proven at no setting of the sweep (--fail-unless-proven)", file=sys.stderr)
        return 1
    return 0


def _run_plot(args) -> int:
    from verify.figures import check_figure_path
    from verify.scenario import check_output_path

    check_figure_path(args.out, "--out")
    if args.gif:
        if args.kind != "escape":
            raise ValueError("--gif draws an escape's animation: give it with --kind escape")
        check_output_path(args.gif, "--gif", suffixes=(".gif",))
    verifier = _verifier(args)
    _print_object(verifier)
    print(verifier.plot(_setting(args, verifier), args.out, kind=args.kind, theta=args.theta, gif=args.gif))
    return 0


def _run_init(args) -> int:
    from pathlib import Path

    from verify.scenario import ScenarioError, check_output_path

    check_output_path(args.file, "scenario file", suffixes=(".toml",))
    if os.path.lexists(args.file) and not args.force:
        raise ScenarioError(f"scenario file {args.file!r}: exists; give --force to overwrite it")
    name, d = ("polygon-hand.toml", 19.5) if args.hand == "polygons" else ("scenario.toml", 31)
    template = Path(__file__).parent / "templates" / name
    tmp = Path(args.file).with_name(f".{Path(args.file).name}.partial")
    tmp.write_text(template.read_text(encoding="utf-8"), encoding="utf-8")
    os.replace(tmp, args.file)  # atomically: a write that fails leaves no half file
    print(f"scenario template written to {args.file}; try: caging-verify check {args.file} --d {d:g}")
    return 0


def _run_energy(args) -> int:
    from cspace.energy import EnergyLimits

    verifier = _verifier(args)
    limits = None if args.no_refine else EnergyLimits(args.tolerance, 0.01, 6, args.energy_cells, args.time_limit)
    options = {}
    if limits is not None and not args.json and not args.quiet and sys.stderr.isatty():
        options["progress"] = _energy_status
    result = verifier.escape_energy(args.d, limits=limits, **options)
    if "progress" in options:
        print(file=sys.stderr, flush=True)  # end the status line
    if not args.json:
        _print_object(verifier)
    print(json.dumps(result.to_dict(), indent=2, allow_nan=False) if args.json else result.text())
    return 0


def _energy_status(rounds: int, climb_lo: float, climb_hi: float, split_cells: int) -> None:
    """One status line on stderr, rewritten after each round of the escape energy's refinement (mm)."""
    hi = "inf" if math.isinf(climb_hi) else f"{climb_hi:.4g}"
    print(
        f"\rrefining the escape energy: round {rounds}, climb in [{climb_lo:.4g}, {hi}] mm, {split_cells} split cells ",
        end="",
        file=sys.stderr,
        flush=True,
    )


def _run_design(args) -> int:
    from verify.design import design_text, plot_design, run_design
    from verify.figures import check_figure_path

    if args.plot:
        check_figure_path(args.plot, "--plot")
    verifier = _verifier(args)
    if args.objective == "escape-energy" and verifier.scenario.gravity is None:
        raise ValueError(f"--objective escape-energy needs a [gravity] table; {verifier.scenario.name!r} has none")
    result = run_design(
        verifier,
        objective=args.objective,
        settings=args.settings,
        time_limit=args.time_limit,
        progress=False if args.json or args.quiet else None,
    )
    if not args.json:
        _print_object(verifier)
    print(json.dumps(result.to_dict(), indent=2, allow_nan=False) if args.json else design_text(result), flush=True)
    if args.plot:
        plot_design(result, args.plot)
        if not args.json:
            print(f"margins written to {args.plot}")
    return 0


def _run_escape(args) -> int:
    from verify.figures import check_figure_path

    if args.plot:
        check_figure_path(args.plot, "--plot")
    verifier = _verifier(args)
    result = verifier.ompl_escape(
        args.d, time_limit=args.time_limit, planner=args.planner, seed=args.seed, plot=args.plot or None
    )
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, allow_nan=False))
    else:
        _print_object(verifier)
        print(result.text())
        if args.plot:
            print(f"filmstrip written to {args.plot}" if result.path is not None else "no path to draw")
    return 0


def _run_study(args) -> int:
    from pathlib import Path

    from verify.study import StudyInterrupted, load_study, results_lines, run_study

    if args.workers is not None and args.scheduler is not None:
        raise ValueError("give --workers (a local cluster) or --scheduler (an existing one), not both")
    study = load_study(args.study)
    out = args.out or str(Path(args.study).with_suffix("")) + "-results"
    try:
        report = run_study(
            study,
            out,
            scheduler=args.scheduler,
            workers=args.workers,
            progress=False if args.json or getattr(args, "quiet", False) else None,
        )
    except StudyInterrupted as exc:
        print(
            f"caging-verify: interrupted: {exc.saved} of {exc.total} points saved in {exc.out}; run the same "
            f"command again to compute the other {exc.total - exc.saved}",
            file=sys.stderr,
        )
        return 130
    if args.json:
        print(json.dumps(report.to_dict(), indent=2, allow_nan=False))
        return 0
    status = ", ".join(f"{n} {s}" for s, n in report.by_status.items())
    for note in report.notes:
        print(f"note: {note}")
    print(f"study {report.name}: {report.points} points ({status}) in {report.results}")
    print(
        f"this run: {report.computed} computed, {report.already_saved} already saved, {report.seconds:.1f} s"
        + (
            f", {report.points_per_minute:.2f} points/min on {report.workers} workers ({report.scheduler})"
            if report.computed
            else ""
        )
    )
    print("results (mm):")
    for line in results_lines(study, report.results):
        print(line)
    return 0


#: Commands that run numba kernels (a notice when they would compile first).
_COMPUTING = frozenset({"check", "sweep", "plot", "energy", "design", "escape", "study"})


def _compile_notice() -> None:
    """One line on stderr when numba's cache is empty: the first check compiles every kernel."""
    from cspace.config import kernels_cached

    if not kernels_cached():
        print(
            "caging-verify: compiling the numba kernels on first use (20-50 s on a 2-core machine; "
            "cached for later runs)",
            file=sys.stderr,
            flush=True,
        )


def main(argv: list[str] | None = None) -> int:
    """Run ``caging-verify`` with ``argv`` (default: the process arguments); return the exit code.

    Exit codes: 0 done, 1 the verdict of ``--fail-unless-proven`` is not proven,
    2 a bad input (one line on stderr naming it), 3 an internal error, 130 interrupted (Ctrl-C).
    """
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        check_option_ranges(args)
        if args.command in _COMPUTING and not getattr(args, "quiet", False):
            _compile_notice()
        return args.run(args)
    except KeyboardInterrupt:
        print("caging-verify: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (CagingError, ValueError, MemoryError) as exc:  # every error of ours derives from CagingError
        print(f"caging-verify: error: {' '.join(str(exc).split()) or type(exc).__name__}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # the reader (e.g. `| head`) stopped early: not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except OSError as exc:  # the output could not be written (a full disk, a vanished folder)
        print(
            f"caging-verify: error: cannot write: {exc.strerror or exc}"
            + (f" ({exc.filename})" if exc.filename else ""),
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug (or Ctrl-C that landed inside a compiled kernel)
        if isinstance(exc, SystemError) and isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            print("caging-verify: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        if os.environ.get("CAGING_VERIFY_TRACEBACK"):
            raise
        print(
            f"caging-verify: internal error: {type(exc).__name__}: {' '.join(str(exc).split())} (a bug: please "
            "report it with the command; CAGING_VERIFY_TRACEBACK=1 prints the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
