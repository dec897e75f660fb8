"""The ``caging-verify`` command line.

Lengths are in mm and angles in degrees everywhere. Subcommands:

``conditions SCENARIO``
    The paper's closed-form sufficient conditions for the scenario's swept hand
    parameter: rigid-part caging, soft-part deformation, and the grasp range,
    each end with the equation that binds it.
``check SCENARIO --d D``
    The certified numeric verdicts of Eqs. 1-10 at one hand setting.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from verify.scenario import ScenarioError, builtin_scenarios, load_scenario

__all__ = ["main"]

_EPILOG = """\
Units: every length is in millimetres (mm), every angle in degrees.
Equations are those of Kim, Maeda and Komiyama, "Caging-based grasping of
deformable objects for geometry-based robotic manipulation": Eqs. 1-10 define
the conditions, Eqs. 11-22 the cross, Eqs. 23-25 and 44-49 the four-bar loop,
Eqs. 26-40 the cuboids on a string.
"""


def _scenario_help() -> str:
    return f"a built-in scenario ({', '.join(builtin_scenarios())}) or a path to a scenario TOML file"


def _subcommand(sub, name: str, help: str, description: str) -> argparse.ArgumentParser:
    """A subcommand taking SCENARIO, with the shared epilog on units and equations."""
    p = sub.add_parser(name, help=help, description=description, epilog=_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", metavar="SCENARIO", help=_scenario_help())
    return p


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``caging-verify``."""
    parser = argparse.ArgumentParser(
        prog="caging-verify",
        description="Caging-based grasping of deformable objects: the paper's closed-form sufficient "
                    "conditions and a certified numeric verifier of its definition (Eqs. 1-10).",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _subcommand(
        sub, "conditions", help="closed-form ranges of the swept hand parameter (mm)",
        description="Print the paper's closed-form sufficient conditions for SCENARIO: the range of the "
                    "swept hand parameter (d_mn or d_tip, mm) where the rigid-part caging condition holds "
                    "(cross: Eqs. 11-13, 20; four-bar: Eq. 23 via Eqs. 44-46; cuboids: Eqs. 26-37; strap: our "
                    "convex-hull condition), where "
                    "the soft-part deformation condition holds (cross: Eqs. 14-17; four-bar: Eq. 23; "
                    "cuboids: Eq. 38), and their intersection, the grasp range, with the equation that "
                    "binds each end and the opening the paper grasped with.")
    p.add_argument("--json", action="store_true", help="print one JSON object (values unrounded, mm)")
    p.set_defaults(run=_run_conditions)

    p = _subcommand(
        sub, "check", help="certified numeric verdicts at one hand setting",
        description="Compute the paper's definition (Eqs. 1-10) on an (x, y, theta) grid for SCENARIO at "
                    "hand parameter D (mm) and print certified verdicts: q_obj free (Eq. 9), rigid-part "
                    "caging (Eqs. 7-8), soft-part deformation as the grasp needs it (no configuration of "
                    "q_obj's cage is free of the soft parts), Eq. 10 as printed (C'_free_ICS empty), and "
                    "the grasp. 'proven' and 'refuted' are proofs; 'unknown' means the resolution cannot "
                    "decide (try a finer one). Loops (shape n_bar, strap) are decided by branch-and-bound "
                    "over loop configurations instead (verify/nbar_check.py).")
    p.add_argument("--d", type=float, required=True, metavar="D",
                   help="the swept hand parameter (d_mn, r_d, ...), mm")
    p.add_argument("--resolution", type=float, metavar="MM",
                   help="cell size in x and y, mm (default: the scenario's, else 0.5)")
    p.add_argument("--angle-resolution", type=float, metavar="DEG",
                   help="cell size in theta (and in the four-bar's joint angle phi), degrees "
                        "(default: the scenario's, else 0.5)")
    p.add_argument("--memory-budget", type=float, metavar="GB",
                   help="refuse grids above this many GB (default 4)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_run_check)

    p = _subcommand(
        sub, "sweep", help="verdicts over a range of the hand parameter, and the critical settings",
        description="Run the certified check at every value of the swept hand parameter (mm) from D0 to "
                    "D1 in steps of S, beside the paper's closed-form verdicts; then locate every change "
                    "of a numeric verdict by bisection to a bracket [lo, hi] proven on both sides, and "
                    "compare the numeric grasp range with the closed-form one (how many mm each "
                    "closed-form end gives away, or a finding when it is not sound).")
    p.add_argument("--from", dest="start", type=float, metavar="D0", help="first value, mm (default: scenario)")
    p.add_argument("--to", dest="stop", type=float, metavar="D1", help="last value, mm (default: scenario)")
    p.add_argument("--step", type=float, metavar="S", help="step, mm (default: scenario)")
    p.add_argument("--resolution", type=float, metavar="MM", help="cell size of the sweep rows in x and y, mm")
    p.add_argument("--angle-resolution", type=float, metavar="DEG",
                   help="cell size in theta (and in the four-bar's joint angle phi), degrees")
    p.add_argument("--tolerance", type=float, default=0.1, metavar="MM",
                   help="bisect each bracket down to this width, mm (default 0.1)")
    p.add_argument("--max-refine", type=int, default=2, metavar="N",
                   help="refinement depth (default 2): with --no-adaptive, re-check an unknown midpoint on grids "
                        "up to 2^N times finer; the four-bar splits its undecided cells N + 6 times; bodies on "
                        "a string halve their boxes of poses up to 8 + 2N times")
    p.add_argument("--no-adaptive", action="store_true",
                   help="re-check unknown midpoints on finer uniform grids (--max-refine) instead of splitting "
                        "only the mixed cells that decide (the default: unknown rows and midpoints, cells down to "
                        "1/64 of the rows', mm and degrees)")
    p.add_argument("--time-limit", type=float, default=120.0, metavar="SECONDS",
                   help="stop refining brackets after this long; they stay sound (default 120 s)")
    p.add_argument("--memory-budget", type=float, metavar="GB", help="refuse grids above this many GB")
    p.add_argument("--json", action="store_true", help="print one JSON object (no progress bar)")
    p.add_argument("--plot", metavar="FILE", help="draw the sweep as a band chart (.png or .svg)")
    p.set_defaults(run=_run_sweep)

    p = _subcommand(
        sub, "plot", help="draw a theta slice of configuration space, or an escape",
        description="Check SCENARIO at hand parameter D (mm) and draw it. --kind slice (default): the x-y "
                    "plane of configurations at one theta (degrees; default q_obj's) with the rigid "
                    "C-obstacles, q_obj's component of C_free, C'_free and the uncertain cells, beside the "
                    "object at q_obj. --kind escape: when the cage is open, the object's path from q_obj "
                    "to Q_dist through surely free cells as a filmstrip (and an animated GIF with --gif). For the "
                    "four-bar loop: its witness configuration around the fingers at D.")
    p.add_argument("--d", type=float, required=True, metavar="D", help="the swept hand parameter, mm")
    p.add_argument("--kind", choices=("slice", "escape"), default="slice", help="what to draw")
    p.add_argument("--out", required=True, metavar="FILE", help="figure file, .png or .svg")
    p.add_argument("--gif", metavar="FILE", help="with --kind escape: also write an animated GIF")
    p.add_argument("--theta", type=float, metavar="DEG", help="with --kind slice: the slice's theta, degrees")
    p.add_argument("--resolution", type=float, metavar="MM", help="cell size in x and y, mm")
    p.add_argument("--angle-resolution", type=float, metavar="DEG", help="cell size in theta, degrees")
    p.set_defaults(run=_run_plot)
    return parser


def _loop_setting(scenario):
    """The n-bar or strap setting of a scenario of kind ``"n_bar"`` (verify/nbar_check.py), else None."""
    if scenario.kind != "n_bar":
        return None
    from verify.nbar_check import loop_setting
    return loop_setting(scenario)


def _conditions_document(scenario) -> dict:
    ranges = scenario.closed_form_ranges()
    doc = {"scenario": scenario.name}
    doc.update(ranges.to_dict())
    doc["paper_setting"] = scenario.paper_setting
    doc["paper_setting_in_grasp_range"] = (None if scenario.paper_setting is None
                                           else ranges.grasp.contains(scenario.paper_setting))
    return doc


def _run_conditions(args) -> int:
    scenario = load_scenario(args.scenario)
    loop = _loop_setting(scenario)
    if loop is not None and (not scenario.closed_form or scenario.closed_form_applicability() is not None):
        # n-bar loops without an applicable closed form: what is known (verify/nbar_check.py)
        from verify.nbar_check import run_conditions_cli
        return run_conditions_cli(args, scenario, loop)
    ranges = scenario.closed_form_ranges()
    if args.json:
        print(json.dumps(_conditions_document(scenario), indent=2))
        return 0
    name = ranges.parameter
    print(f"scenario {scenario.name}: {scenario.description}")
    print(f"closed-form sufficient conditions on {name} (mm):")
    for label, interval in (("rigid-part caging", ranges.rigid_caging),
                            ("soft-part deformation", ranges.soft_deformation),
                            ("grasp (both)", ranges.grasp)):
        bind = [f"lower: {interval.lower_binding}" if interval.lower_binding else "",
                f"upper: {interval.upper_binding}" if interval.upper_binding else ""]
        bind = "; ".join(b for b in bind if b)
        print(f"  {label:<22} {interval.describe(name):<28} {('[' + bind + ']') if bind else ''}")
    if scenario.paper_setting is not None:
        inside = "inside" if ranges.grasp.contains(scenario.paper_setting) else "OUTSIDE"
        print(f"  paper's setting        {name} = {scenario.paper_setting:.1f} ({inside} the grasp range)")
    for note in ranges.notes:
        print(f"  note: {note}")
    return 0


def _run_check(args) -> int:
    from verify.check import check_scenario

    scenario = load_scenario(args.scenario)
    if scenario.kind == "string_bodies":  # bodies on a string: the jaw-window passage check
        from verify.string_check import run_check_command
        return run_check_command(scenario, args)
    if scenario.kind == "four_bar":  # the four-bar loop: (x, y, theta, phi), verify/loop_check.py
        from verify.loop_check import check_loop_scenario, print_loop_check
        return print_loop_check(scenario, check_loop_scenario(scenario, args.d, resolution=args.resolution,
                                angle_resolution=args.angle_resolution, memory_budget_gb=args.memory_budget),
                                as_json=args.json)
    loop = _loop_setting(scenario)
    if loop is not None:  # n-bar loops and the strap: branch-and-bound (verify/nbar_check.py)
        from verify.nbar_check import run_check_cli
        return run_check_cli(args, scenario, loop)
    result = check_scenario(scenario, args.d, resolution=args.resolution,
                            angle_resolution=args.angle_resolution, memory_budget_gb=args.memory_budget)
    doc = {"scenario": scenario.name, "parameter": scenario.parameter}
    doc.update(result.to_dict())
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    g = result.grid
    print(f"scenario {scenario.name}: {scenario.parameter} = {args.d:g} mm, q_obj = "
          f"({result.q_obj[0]:g} mm, {result.q_obj[1]:g} mm, {result.q_obj[2]:g} deg)")
    print(f"grid {g.nx} x {g.ny} x {g.ntheta} cells of {g.cell_mm:g} mm x {g.cell_deg:g} deg, "
          f"theta period {g.period_deg:g} deg, {result.seconds:.2f} s")
    labels = {"q_obj_free": "q_obj free (Eq. 9)", "rigid_caging": "rigid-part caging (Eqs. 7-9)",
              "soft_deformation": "soft-part deformation", "eq10_soft_ics_empty": "Eq. 10: C'_free_ICS empty",
              "grasp": "caging-based grasp"}
    for key, label in labels.items():
        print(f"  {label:<30} {result.verdict[key]:<26} {result.reasons[key]}")
    qv, sv = result.volumes["q_component"], result.volumes["soft_ics"]
    fmt = lambda v: "unbounded" if v is None else f"{v:.1f}"  # noqa: E731
    print(f"  volume of q_obj's component: {fmt(qv['lower'])} .. {fmt(qv['upper'])} mm^2 deg; "
          f"C'_free_ICS: {fmt(sv['lower'])} .. {fmt(sv['upper'])} mm^2 deg")
    if scenario.closed_form and scenario.closed_form_applicability() is None:
        try:
            ranges = scenario.closed_form_ranges()
            cf = "holds" if ranges.grasp.contains(args.d) else "does not hold"
            print(f"  closed form ({ranges.grasp.describe(ranges.parameter)}): {cf} at {args.d:g} mm")
        except ValueError:
            pass
    return 0


def _run_sweep(args) -> int:
    from verify.sweep import run_sweep, scenario_sweep_values

    scenario = load_scenario(args.scenario)
    if scenario.kind == "string_bodies":  # bodies on a string: the jaw-window passage check
        from verify.string_check import run_sweep_command
        return run_sweep_command(scenario, args)
    values = scenario_sweep_values(scenario, args.start, args.stop, args.step)
    if args.max_refine < 0:
        raise ValueError(f"--max-refine must be >= 0, got {args.max_refine}")
    if not args.tolerance > 0:
        raise ValueError(f"--tolerance must be > 0 mm, got {args.tolerance}")
    if scenario.kind == "four_bar":  # the four-bar loop: verify/loop_sweep.py
        from verify.loop_sweep import print_loop_sweep, run_loop_sweep
        if args.plot:
            raise ValueError("--plot is not available for the four-bar loop")
        return print_loop_sweep(run_loop_sweep(
            scenario, values, resolution=args.resolution, angle_resolution=args.angle_resolution,
            tolerance=args.tolerance, max_refine=args.max_refine + 6, time_limit=args.time_limit,
            memory_budget_gb=args.memory_budget, progress=False if args.json else None), as_json=args.json)
    loop = _loop_setting(scenario)
    if loop is not None:  # n-bar loops and the strap: branch-and-bound (verify/nbar_check.py)
        from verify.nbar_check import run_sweep_cli
        return run_sweep_cli(args, scenario, loop, values)
    result = run_sweep(scenario, values, resolution=args.resolution, angle_resolution=args.angle_resolution,
                       tolerance=args.tolerance, max_refine=args.max_refine, time_limit=args.time_limit,
                       memory_budget_gb=args.memory_budget,
                       progress=False if args.json else None, adaptive=not args.no_adaptive)
    if args.plot:
        from verify.plots import plot_sweep
        plot_sweep(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    name = result.parameter
    print(f"scenario {result.scenario}: sweep of {name} (mm), {len(result.rows)} settings, {result.seconds:.1f} s")
    short = {"proven": "yes", "refuted": "no", "unknown": "?", "empty at this resolution": "empty?"}
    head = f"  {name:>8}  {'closed form: cage soft grasp':<30}  numeric: free cage soft grasp eq10"
    print(head)
    for r in result.rows:
        cf = r.closed_form
        cf_text = " ".join("yes" if cf[k] else "no" for k in ("rigid_caging", "soft_deformation", "grasp")) \
            if cf else "-"
        n = r.numeric
        num = " ".join(short[n[k]] for k in ("q_obj_free", "rigid_caging", "soft_deformation", "grasp",
                                              "eq10_soft_ics_empty"))
        print(f"  {r.d:>8.3f}  {cf_text:<30}  {num}")
    print("critical settings (the verdict changes inside [lo, hi], mm):")
    for b in result.critical.values():
        print(f"  {b.name:<32} [{b.lo:.3f}, {b.hi:.3f}]  width {b.width:.3f} mm  "
              f"(finest cells {b.finest_cell_mm:g} mm x {b.finest_cell_deg:g} deg, {b.checks} checks)")
    if result.closed_form_range:
        c = result.closed_form_range
        print(f"closed-form grasp range: {c['lower']} .. {c['upper']} mm")
        for end, v in result.conservativeness_bounds_mm.items():
            print(f"  {end} end gives away {v['at_least']:.3f} .. {v['at_most']:.3f} mm of the true range")
    for f in result.findings:
        print(f"  FINDING: {f}")
    if args.plot:
        print(f"band chart written to {args.plot}")
    return 0


def _run_plot(args) -> int:
    from verify.check import check_scenario
    from verify.paths import escape_path
    from verify.plots import plot_escape, plot_slice

    scenario = load_scenario(args.scenario)
    if scenario.kind == "string_bodies":
        raise ValueError("plot draws (x, y, theta) configuration space; bodies on a string have `check` and "
                         "`sweep --plot` (the jaw window: docs/figures/jaw_window.png)")
    if scenario.kind == "four_bar":  # the four-bar: draw the check's witness configuration around the fingers
        from verify.loop_check import check_loop_scenario, loop_from_scenario
        from verify.loop_plots import plot_loop_checks
        result = check_loop_scenario(scenario, args.d, resolution=args.resolution,
                                     angle_resolution=args.angle_resolution)
        out = plot_loop_checks([result], loop_from_scenario(scenario), scenario.hand(), args.out)
        print(f"witness configuration written to {out}")
        return 0
    if scenario.kind == "n_bar":
        raise ValueError("plot draws the (x, y, theta) configuration space of one rigid object; a loop changes shape, "
                         "so the n-bar loops and the strap have `check`, `sweep` and `conditions`, which report witness "
                         "configurations (`plot four-bar` draws the four-bar's)")
    result = check_scenario(scenario, args.d, resolution=args.resolution, angle_resolution=args.angle_resolution)
    obj, hand = scenario.object_model(), scenario.hand()
    if args.kind == "slice":
        out = plot_slice(result, obj, hand, args.out, theta_deg=args.theta,
                         title=f"{scenario.name}: {scenario.parameter} = {args.d:g} mm")
        print(f"slice written to {out}")
        return 0
    if result.escape_start is None:
        raise ValueError(f"no escape to draw at {scenario.parameter} = {args.d:g} mm: rigid caging is "
                         f"{result.verdict['rigid_caging']} ({result.reasons['rigid_caging']})")
    path = escape_path(result.rigid_class, result.grid, result.escape_start)
    out = plot_escape(result, obj, hand, path, args.out, args.gif)
    print(f"escape filmstrip written to {out}" + (f", animation to {args.gif}" if args.gif else ""))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``caging-verify`` with ``argv`` (default: the process arguments); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (ScenarioError, ValueError, MemoryError) as exc:
        print(f"caging-verify: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader (e.g. `| head`) stopped early: not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
