"""Speed of one certified check: the paper's cross at 0.5 mm and 0.5 degrees over its full theta period.

Measures, after JIT warm-up: the whole check (kernels, labelling, verdicts),
the classification kernels alone and their throughput in cells per second,
peak memory, the slow shapely reference (``tests/helpers/naive.py``) on a slice of the
same grid extrapolated to the whole grid, and two CLI runs in fresh processes
(the second must not compile again: numba's on-disk cache).

Run ``python benchmarks/bench_check.py`` (or ``make bench``); results go to
``benchmarks/results/check_cross.json``.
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

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "helpers"))

from _timing import best_of, peak_traced_bytes  # noqa: E402  (benchmarks/_timing.py)

from cspace.clearance import classify  # noqa: E402
from verify.kinds.polygon.check import check_scenario  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def bench_check(d=65.0, resolution=0.5, angle_resolution=0.5):
    """Time the whole check and its kernels; return a dict of measurements."""
    sc = load_scenario("cross")
    check_scenario(sc, d, resolution=2.0, angle_resolution=5.0)  # JIT warm-up
    seconds, result = best_of(lambda: check_scenario(sc, d, resolution=resolution, angle_resolution=angle_resolution))
    grid = result.grid
    obj, hand = sc.object_model(), sc.hand()
    centres = hand.centres(d)
    k_rigid, _ = best_of(lambda: classify(obj.rigid, centres, hand.rigid_radii, grid))
    k_soft, _ = best_of(lambda: classify(obj.soft, centres, hand.soft_radii, grid))

    peak = peak_traced_bytes(lambda: check_scenario(sc, d, resolution=resolution, angle_resolution=angle_resolution))

    from naive import naive_clearance  # the slow, plainly correct shapely reference

    rng = np.random.default_rng(0)
    n_sample = 2000
    cells = np.column_stack([rng.integers(0, n, n_sample) for n in grid.shape])
    t = time.perf_counter()
    for i, j, k in cells:
        x, y, th = grid.cell_centre(i, j, k)
        naive_clearance(obj.rigid, centres, hand.rigid_radii, x, y, th)
        naive_clearance(obj.soft, centres, hand.soft_radii, x, y, th)
    naive_per_cell = (time.perf_counter() - t) / n_sample
    naive_total = naive_per_cell * grid.n_cells

    # Two CLI runs against an empty numba cache: the first compiles the kernels and stores them,
    # the second loads them from disk.
    cli = [str(Path(sys.executable).with_name("caging-verify")), "check", "cross", "--d", str(d), "--json"]
    cli_seconds = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(2):
            t = time.perf_counter()
            subprocess.run(cli, check=True, capture_output=True, env=env)
            cli_seconds.append(time.perf_counter() - t)

    return {
        "scenario": "cross",
        "d_mn": d,
        "grid_shape": list(grid.shape),
        "cells": grid.n_cells,
        "cell_mm": grid.cell_mm,
        "cell_deg": grid.cell_deg,
        "theta_period_deg": grid.period_deg,
        "verdict": result.verdict,
        "check_seconds": round(seconds, 3),
        "kernel_seconds": {"rigid": round(k_rigid, 3), "soft": round(k_soft, 3)},
        "kernel_cells_per_second": round(2 * grid.n_cells / (k_rigid + k_soft)),
        "peak_traced_memory_mb": round(peak / 1e6, 1),
        "max_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3, 1),
        "shapely_reference_seconds_per_cell": naive_per_cell,
        "shapely_reference_seconds_extrapolated": round(naive_total, 1),
        "speedup_over_shapely_reference": round(naive_total / (k_rigid + k_soft)),
        "cli_seconds_cold_cache_then_warm": [round(s, 2) for s in cli_seconds],
    }


def main():
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = bench_check()
    (RESULTS / "check_cross.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main()
