"""Cost per cell against the outline's number of edges: the exact kernel and the distance table, one run.

A star outline of ``n`` edges (radius 20 +- 5 mm, 5 lobes) between two disc fingers of radius 7 mm at
``(+-27, 0)``, classified on 0.5 mm x 0.5 degree cells over the whole turn (the certified classes of
:func:`cspace.clearance.classify`, after JIT warm-up, best of 3) twice: with the part's distance table
(:mod:`cspace.distance_field`, built once per outline and cell size; its build time is reported
beside) and with the exact kernel alone (every finger's clearance visits every edge). The classes of
both are compared cell for cell. The target: the table's ns per cell flat within 2x from 8 to 2,048
edges. The machine and its load are recorded with the results.

Run ``python benchmarks/bench_edges.py`` (``--quick``: a coarser grid); results go to
``benchmarks/results/edges.json``.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of  # noqa: E402  (benchmarks/_timing.py)

import cspace.clearance as clearance_module  # noqa: E402
import cspace.distance_field as field_module  # noqa: E402
from cspace.clearance import classify  # noqa: E402
from cspace.grid import GridSpec  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
EDGES = (8, 32, 128, 512, 2048)


def star(n: int) -> shapely.Polygon:
    """A five-lobed star outline of ``n`` edges about the origin, mm."""
    phi = np.arange(n) * (2 * math.pi / n)
    rho = 20.0 + 5.0 * np.cos(5 * phi)
    return shapely.Polygon(np.column_stack([rho * np.cos(phi), rho * np.sin(phi)]))


def bench(n: int, cell_mm: float, cell_deg: float) -> dict:
    geom = star(n)
    centres, radii = np.array([(-27.0, 0.0), (27.0, 0.0)]), np.array([7.0, 7.0])
    half = 40.0
    nxy = int(round(2 * half / cell_mm))
    nt = int(round(360.0 / cell_deg))
    grid = GridSpec(-half, -half, cell_mm, nxy, nxy, 360.0 / nt, nt, 360.0)
    saved = clearance_module.MIN_EDGES
    try:
        clearance_module.MIN_EDGES = 0  # the table for every outline, the cross's size too
        field_module._cached.cache_clear()
        t = time.perf_counter()
        classify(geom, centres, radii, grid)  # builds the table (and warms the kernels)
        build_and_first = time.perf_counter() - t
        t_table, table = best_of(lambda: classify(geom, centres, radii, grid))
        clearance_module.MIN_EDGES = 10**9  # the exact kernel alone
        classify(geom, centres, radii, grid)
        t_exact, exact = best_of(lambda: classify(geom, centres, radii, grid))
    finally:
        clearance_module.MIN_EDGES = saved
    return {
        "edges": n,
        "cells": grid.n_cells,
        "table_ns_per_cell": round(t_table / grid.n_cells * 1e9, 2),
        "exact_ns_per_cell": round(t_exact / grid.n_cells * 1e9, 2),
        "first_call_with_table_build_s": round(build_and_first, 3),
        "same_classes": bool(np.array_equal(table, exact)),
    }


def main(quick: bool = False):
    RESULTS.mkdir(parents=True, exist_ok=True)
    cell_mm, cell_deg = (1.0, 2.0) if quick else (0.5, 0.5)
    rows = [bench(n, cell_mm, cell_deg) for n in EDGES]
    table = [r["table_ns_per_cell"] for r in rows]
    out = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "load_average_1min": round(os.getloadavg()[0], 2),
        "cell_mm": cell_mm,
        "cell_deg": cell_deg,
        "rows": rows,
        "table_max_over_min": round(max(table) / min(table), 2),
    }
    if not quick:
        (RESULTS / "edges.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ("--quick",))
    main(quick="--quick" in sys.argv[1:])
