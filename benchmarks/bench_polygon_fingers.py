"""Speed of polygon fingers: ns per cell for 4-edge pads against disc fingers on the same grid.

The paper's rigid cross between two fingers at ``(+-d/2, 0)``, ``d = 65`` mm, over the cross's theta
period (90 degrees), classified by :func:`cspace.clearance.classify` (after JIT warm-up, best of 3)
three ways on the same grid:

- ``disc``: two disc fingers of radius 7 mm;
- ``pad``: two square pads 14 mm a side (4 edges each, :class:`cspace.clearance.PolygonFingers`) in
  place of the discs;
- ``pad_table``: the pads and a fixed table (a 4-edge rectangle 300 mm wide) 5 mm under the cross's reach.

Also the exact clearance at single configurations near the fingers (ns per configuration). The
target: a pad costs at most 3x a disc finger per cell.

Run ``python benchmarks/bench_polygon_fingers.py`` (or ``make bench``); results go to
``benchmarks/results/polygon_fingers.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from shapely.geometry import box

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of  # noqa: E402  (benchmarks/_timing.py)

from cspace.clearance import PolygonFingers, classify, clearance  # noqa: E402
from cspace.grid import GridSpec  # noqa: E402
from tests.helpers.shapes import paper_cross  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
D, R_FINGER = 65.0, 7.0


def _grid(cell_mm: float, cell_deg: float) -> GridSpec:
    half = 80.0
    n = int(round(2 * half / cell_mm))
    nt = int(round(90.0 / cell_deg))
    return GridSpec(-half, -half, cell_mm, n, n, 90.0 / nt, nt, 90.0)


def bench(cell_mm: float, cell_deg: float) -> dict:
    """Nanoseconds per cell of each hand on one grid."""
    cross = paper_cross()
    grid = _grid(cell_mm, cell_deg)
    centres = np.array([(-D / 2, 0.0), (D / 2, 0.0)])
    radii = np.array([R_FINGER, R_FINGER])
    pads = [box(cx - R_FINGER, -R_FINGER, cx + R_FINGER, R_FINGER) for cx, _ in centres]
    reach = float(np.max(np.hypot(*np.asarray(cross.exterior.coords).T)))
    table = box(-150.0, -reach - 5.0 - 20.0, 150.0, -reach - 5.0)
    runs = {
        "disc": lambda: classify(cross, centres, radii, grid),
        "pad": lambda: classify(cross, None, None, grid, polygons=PolygonFingers.of(pads)),
        "pad_table": lambda: classify(cross, None, None, grid, polygons=PolygonFingers.of(pads + [table])),
    }
    out: dict = {"grid_shape": list(grid.shape), "cells": grid.n_cells, "cell_mm": cell_mm, "cell_deg": grid.cell_deg}
    classes = {}
    for name, fn in runs.items():
        fn()  # warm-up (JIT, caches)
        seconds, classes[name] = best_of(fn)
        out[f"{name}_ns_per_cell"] = round(seconds / grid.n_cells * 1e9, 2)
        out[f"{name}_mixed_fraction"] = round(float(np.mean(classes[name] == 1)), 4)
    out["pad_over_disc"] = round(out["pad_ns_per_cell"] / out["disc_ns_per_cell"], 2)
    return out


def bench_points(n: int = 20000) -> dict:
    """Nanoseconds per exact clearance at configurations near the fingers (every finger within reach)."""
    cross = paper_cross()
    rng = np.random.default_rng(0)
    configs = np.column_stack([rng.uniform(-8, 8, n), rng.uniform(-8, 8, n), rng.uniform(0, 90, n)])
    centres = np.array([(-D / 2, 0.0), (D / 2, 0.0)])
    radii = np.array([R_FINGER, R_FINGER])
    pads = [box(cx - R_FINGER, -R_FINGER, cx + R_FINGER, R_FINGER) for cx, _ in centres]
    fingers = PolygonFingers.of(pads)
    clearance(cross, centres, radii, configs[:10])
    clearance(cross, None, None, configs[:10], polygons=fingers)
    t_disc, _ = best_of(lambda: clearance(cross, centres, radii, configs))
    t_pad, _ = best_of(lambda: clearance(cross, None, None, configs, polygons=fingers))
    return {
        "configurations": n,
        "disc_ns_per_configuration": round(t_disc / n * 1e9, 1),
        "pad_ns_per_configuration": round(t_pad / n * 1e9, 1),
        "pad_over_disc": round(t_pad / t_disc, 2),
    }


def main():
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = {
        "object": "paper cross",
        "fingers_at_mm": [-D / 2, D / 2],
        "grids": [bench(1.0, 1.0), bench(0.5, 0.5)],
        "exact_clearance": bench_points(),
    }
    (RESULTS / "polygon_fingers.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main()
