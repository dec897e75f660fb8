"""The sweep of a loop scenario (five- or six-bar), timed, as ``benchmarks/results/sweep_<scenario>.json``.

Runs :func:`verify.sweeps.run_sweep` in this process after a JIT warm-up (numba's on-disk cache), the
same as ``caging-verify sweep SCENARIO --from D0 --to D1 --step S --tolerance T --time-limit L``, and
writes every row's two searches (status, reason, boxes, seconds, witness joints in mm), every
bracket (mm; the settings inside it left undecided), the perimeter bounds (mm), the wall time and
the machine's load average (the machine is shared: times are as measured under that load).

Run ``python benchmarks/sweep_nbar.py six-bar --tolerance 0.5`` (defaults: the scenario's
``[sweep]`` rows, tolerance 0.5 mm, time limit 120 s).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from verify.interface import verifier_for  # noqa: E402
from verify.kinds.n_bar.setting import check_loop, loop_setting  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402
from verify.sweeps import run_sweep, scenario_sweep_values  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--from", dest="start", type=float)
    ap.add_argument("--to", dest="stop", type=float)
    ap.add_argument("--step", type=float)
    ap.add_argument("--tolerance", type=float, default=0.5)
    ap.add_argument("--time-limit", type=float, default=120.0)
    args = ap.parse_args(argv)
    scenario = load_scenario(args.scenario)
    check_loop(loop_setting(load_scenario("four-bar-nbar")), 90.0)  # JIT warm-up
    values = scenario_sweep_values(scenario, args.start, args.stop, args.step)
    verifier = verifier_for(scenario, for_sweep=True)
    load_before = os.getloadavg()
    t = time.perf_counter()
    res = run_sweep(verifier, values, tolerance=args.tolerance, time_limit=args.time_limit, progress=False)
    wall = time.perf_counter() - t
    memory = verifier.memory
    rows = []
    for r in res.rows:
        c = verifier.check(r.d)  # every search of a row is in the memory: no new search
        rows.append(
            {
                "d": r.d,
                "unit": "mm",
                "verdict": {k: str(v) for k, v in r.numeric.items()},
                "reasons": dict(c.reasons),
                "rigid_search": c.details["rigid_search"],
                "soft_search": c.details["soft_search"],
                "seconds": round(r.seconds, 3),
            }
        )
    disc = {"rigid_caging": "rigid", "soft_deformation": "soft"}
    critical = [
        {
            "key": b.key,
            "lo": b.lo,
            "v_lo": b.v_lo,
            "hi": b.hi,
            "v_hi": b.v_hi,
            "width": b.width,
            "checks": b.checks,
            "note": b.limited_by or "",
            "unknown_at": [round(d, 4) for d, w in memory.undecided if w == disc[b.key] and b.lo < d < b.hi],
        }
        for b in res.critical.values()
        if b.key in disc
    ]
    known = verifier.known_conditions()
    command = (
        f"caging-verify sweep {args.scenario}"
        + "".join(
            f" --{k} {v:g}" for k, v in (("from", args.start), ("to", args.stop), ("step", args.step)) if v is not None
        )
        + f" --tolerance {args.tolerance:g} --time-limit {args.time_limit:g}"
    )
    out = {
        "scenario": scenario.name,
        "parameter": scenario.parameter,
        "unit": "mm",
        "object": verifier.describe(),
        "command": command,
        "rows": rows,
        "critical": critical,
        "closed_form_ends": {},
        "perimeter_bound": {
            "rigid_caging_upper_necessary": known["rigid_caging"]["necessary"]["upper"],
            "soft_deformation_lower_sufficient": known["soft_deformation"]["sufficient"]["lower"],
        },
        "findings": res.findings,
        "seconds": round(wall, 2),
        "load_average_1_5_15_min": {
            "before": [round(x, 2) for x in load_before],
            "after": [round(x, 2) for x in os.getloadavg()],
        },
        "cpus": os.cpu_count(),
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"sweep_{scenario.name.replace('-', '_')}.json").write_text(json.dumps(out, indent=2) + "\n")
    for b in critical:
        print(
            f"{b['key']:<18} [{b['lo']:.3f}, {b['hi']:.3f}] width {b['width']:.3f} mm, {b['checks']} checks"
            f"{', undecided at ' + str(b['unknown_at']) if b['unknown_at'] else ''}"
        )
    print(f"{command}: {wall:.1f} s (load average before {load_before[0]:.2f})")
    return out


if __name__ == "__main__":
    main()
