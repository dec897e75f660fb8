"""Speed and bracket widths of ``caging-verify sweep cross --json`` (the scenario's 1 mm x 1 degree rows).

Runs the CLI in a fresh process after a short warm-up run (so numba's on-disk cache is filled and
no kernel compiles while timed), records the wall time, the CPU time of the process, the machine's
load, and every critical bracket's width (mm) with and, unless ``--no-uniform``, without adaptive
refinement of mixed cells (``run_sweep(adaptive=False)``: finer uniform grids over sub-windows, the
previous method, with a 600 s time limit so that it finishes its brackets).

Run ``python benchmarks/bench_sweep.py [--no-uniform]``; results go to
``benchmarks/results/sweep_cross_1mm.json`` (the CLI's JSON document) and
``benchmarks/results/bench_sweep_cross.json`` (the measurements).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RESULTS = ROOT / "benchmarks" / "results"
GOAL_WIDTH_MM = 0.1
GOAL_SECONDS = 10.0  # the goal: every bracket <= 0.1 mm in <= 10 s on a 2-core machine


def _cli(*args):
    exe = str(Path(sys.executable).with_name("caging-verify"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run([exe, *args], check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return out, wall, cpu


def _widths(critical: dict) -> dict:
    return {
        name: {
            "lo": round(b["lo"], 4),
            "hi": round(b["hi"], 4),
            "width": round(b["width"], 4),
            "finest_cell_mm": b["finest_cell_mm"],
            "checks": b["checks"],
        }
        for name, b in critical.items()
    }


def bench_sweep(uniform: bool = True) -> dict:
    """Time the CLI sweep of the cross; return the measurements (mm, seconds)."""
    _cli("sweep", "cross", "--from", "66", "--to", "67", "--step", "1", "--json")  # warm-up: fills the cache
    load = os.getloadavg()
    out, wall, cpu = _cli("sweep", "cross", "--json")
    doc = json.loads(out)
    (RESULTS / "sweep_cross_1mm.json").write_text(out if out.endswith("\n") else out + "\n")
    widths = [b["width"] for b in doc["critical"].values()]
    result = {
        "command": "caging-verify sweep cross --json",
        "rows": len(doc["rows"]),
        "row_cell_mm": doc["rows"][0]["cell_mm"],
        "row_cell_deg": doc["rows"][0]["cell_deg"],
        "row_seconds": round(sum(r["seconds"] for r in doc["rows"]), 2),
        "wall_seconds": round(wall, 2),
        "cpu_seconds": round(cpu, 2),
        "load_average_1min_before": round(load[0], 2),
        "cores": os.cpu_count(),
        "max_width_mm": round(max(widths), 4),
        "goal": {
            "max_width_mm": GOAL_WIDTH_MM,
            "seconds": GOAL_SECONDS,
            "width_met": max(widths) <= GOAL_WIDTH_MM + 1e-12,
            "time_met": wall <= GOAL_SECONDS,
        },
        "critical": _widths(doc["critical"]),
        "conservativeness_bounds_mm": doc["conservativeness_bounds_mm"],
        "findings": doc["findings"],
    }
    if uniform:
        from verify.scenario import load_scenario
        from verify.sweeps import run_sweep

        t = time.perf_counter()
        old = run_sweep(load_scenario("cross"), adaptive=False, progress=False, time_limit=600.0).to_dict()
        result["uniform_refinement"] = {
            "wall_seconds": round(time.perf_counter() - t, 2),
            "max_width_mm": round(max(b["width"] for b in old["critical"].values()), 4),
            "critical": _widths(old["critical"]),
        }
    return result


def main():
    RESULTS.mkdir(parents=True, exist_ok=True)
    uniform = "--no-uniform" not in sys.argv[1:]
    out = bench_sweep(uniform=uniform)
    previous = RESULTS / "bench_sweep_cross.json"
    if not uniform and previous.exists():  # keep the slow uniform baseline of an earlier run, saying so
        old = json.loads(previous.read_text()).get("uniform_refinement")
        if old is not None:
            out["uniform_refinement"] = {**old, "note": old.get("note", "measured in an earlier run")}
    (RESULTS / "bench_sweep_cross.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ("--no-uniform",))
    main()
