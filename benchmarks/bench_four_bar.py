"""Speed of one certified check of the paper's four-bar loop at 1 mm and 1 degree in theta and phi.

The grid covers the window of every caged configuration (``cspace.loops.loop_window``)
in x and y, theta over its period of 180 degrees and the joint angle phi over
[0, 180] degrees. Measures, after JIT warm-up, the whole check (classification,
witnesses, refinement, labelling), the classification kernel alone, peak memory,
the same at three more settings, and two CLI runs in fresh processes against an
empty numba cache (the second must not compile again).

Run ``python benchmarks/bench_four_bar.py`` (or ``make bench``); results go to
``benchmarks/results/check_four_bar.json``.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of, peak_traced_bytes  # noqa: E402  (benchmarks/_timing.py)

from cspace.loops import classify_loop  # noqa: E402
from verify.kinds.four_bar.check import check_loop_scenario, loop_from_scenario  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def bench(d=88.8, resolution=1.0, angle_resolution=1.0):
    """Time the check of the four-bar scenario at ``d`` (mm); return a dict of measurements."""
    sc = load_scenario("four-bar")
    check_loop_scenario(sc, d, resolution=4.0, angle_resolution=4.0)  # JIT warm-up
    seconds, result = best_of(
        lambda: check_loop_scenario(sc, d, resolution=resolution, angle_resolution=angle_resolution)
    )
    grid = result.grid
    hand = sc.hand()
    loop = loop_from_scenario(sc)
    kernel, _ = best_of(lambda: classify_loop(loop, hand.centres(d), hand.rigid_radii, hand.soft_radii, grid))
    peak = peak_traced_bytes(
        lambda: check_loop_scenario(sc, d, resolution=resolution, angle_resolution=angle_resolution)
    )
    others = {}
    for other in (70.0, 82.5, 95.5, 96.5):
        t, r = best_of(
            lambda other=other: check_loop_scenario(
                sc, other, resolution=resolution, angle_resolution=angle_resolution
            ),
            repeat=1,
        )
        others[str(other)] = {"seconds": round(t, 3), "cells": r.grid.n_cells, "verdict": r.verdict}

    cli = [str(Path(sys.executable).with_name("caging-verify")), "check", "four-bar", "--d", str(d), "--json"]
    cli_seconds = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(2):
            t = time.perf_counter()
            subprocess.run(cli, check=True, capture_output=True, env=env)
            cli_seconds.append(time.perf_counter() - t)
    return {
        "scenario": "four-bar",
        "d_mn": d,
        "grid_shape": list(grid.shape),
        "cells": grid.n_cells,
        "cell_mm": grid.cell_mm,
        "cell_theta_deg": grid.cell_theta_deg,
        "cell_phi_deg": grid.cell_phi_deg,
        "verdict": result.verdict,
        "witness": result.witnesses["rigid_caging"],
        "check_seconds": round(seconds, 3),
        "kernel_seconds": round(kernel, 3),
        "kernel_cells_per_second": round(grid.n_cells / kernel),
        "peak_traced_memory_mb": round(peak / 1e6, 1),
        "max_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3, 1),
        "other_settings": others,
        "cli_seconds_cold_cache_then_warm": [round(s, 2) for s in cli_seconds],
    }


def main():
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = bench()
    (RESULTS / "check_four_bar.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main()
