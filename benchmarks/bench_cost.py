"""Cost that grows with the cage: the cross's cage verdicts by on-demand fills against the whole grid.

For each resolution (mm and degrees alike), the paper's cross at d_mn = 60 mm (caged) and 80 mm (an
escape): seconds of the whole-grid check without Eq. 10 (every cell classified and labelled), of the
on-demand check (cells classified only where the fills from q_obj reach them), the cells each
classified, peak traced memory, and that both give the same verdicts; then the process times of
``caging-verify conditions cross`` and ``check cross --d 60`` (warm numba cache). Writes
``benchmarks/results/cost.json`` and the figure ``docs/figures/cost_against_resolution.png``.
Not a test: run ``python benchmarks/bench_cost.py`` on a quiet machine.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of, peak_traced_bytes  # noqa: E402

from verify.kinds.polygon_check import check_setting  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
FIGURE = ROOT / "docs" / "figures" / "cost_against_resolution.png"
RESOLUTIONS = (2.0, 1.0, 0.5)
SETTINGS = (60.0, 80.0)


def _process_seconds(argv, repeat=3) -> float:
    exe = str(Path(sys.executable).with_name("caging-verify"))
    subprocess.run([exe, *argv], check=True, capture_output=True)  # warm the cache
    return best_of(lambda: subprocess.run([exe, *argv], check=True, capture_output=True), repeat)[0]


def main() -> dict:
    """Run the benchmark, write its results and figure, and return the results."""
    s = load_scenario("cross")
    obj, hand = s.object_model(), s.hand()
    check_setting(obj, hand, 60.0, s.pose, resolution=2.0, angle_resolution=2.0, eq10=False, on_demand=True)
    rows = []
    for res in RESOLUTIONS:
        for d in SETTINGS:
            def run(on_demand, d=d, res=res):
                return check_setting(obj, hand, d, s.pose, resolution=res, angle_resolution=res, eq10=False,
                                     on_demand=on_demand)
            t_whole, whole = best_of(lambda: run(False), 2)
            t_lazy, lazy = best_of(lambda: run(True), 3)
            keys = ("rigid_caging", "soft_deformation", "grasp")
            assert {k: whole.verdict[k] for k in keys} == {k: lazy.verdict[k] for k in keys}
            cells = whole.grid.n_cells
            rows.append({
                "resolution": res, "d_mn": d, "cells_per_part": cells, "verdict": str(lazy.verdict["grasp"]),
                "rigid_caging": str(lazy.verdict["rigid_caging"]),
                "whole_grid_seconds": round(t_whole, 3), "on_demand_seconds": round(t_lazy, 4),
                "on_demand_classified_cells": lazy.classified_cells,
                "classified_fraction": round(lazy.classified_cells / (2 * cells), 5),
                "whole_grid_peak_mb": round(peak_traced_bytes(lambda: run(False)) / 1e6, 1),
                "on_demand_peak_mb": round(peak_traced_bytes(lambda: run(True)) / 1e6, 1),
            })
            print(rows[-1], flush=True)
    doc = {"note": "2 cores; in-process seconds after JIT warm-up (best of 2-3); peak = tracemalloc",
           "rows": rows,
           "process_seconds": {"conditions cross": round(_process_seconds(["conditions", "cross"]), 3),
                               "check cross --d 60 (0.5 mm, 0.5 deg, with Eq. 10)":
                                   round(_process_seconds(["check", "cross", "--d", "60"], 2), 3)}}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "cost.json").write_text(json.dumps(doc, indent=2) + "\n")
    _figure(rows)
    print(json.dumps(doc["process_seconds"], indent=2))
    return doc


def _figure(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for d, marker in zip(SETTINGS, ("o", "s"), strict=True):
        sub = [r for r in rows if r["d_mn"] == d]
        cells = [r["cells_per_part"] for r in sub]
        what = "caged" if sub[0]["rigid_caging"] == "proven" else "escape"
        axes[0].loglog(cells, [r["whole_grid_seconds"] for r in sub], marker + "-", color="#888888",
                       label=f"whole grid, {d:g} mm ({what})")
        axes[0].loglog(cells, [r["on_demand_seconds"] for r in sub], marker + "-", color="#2f6db3",
                       label=f"on demand, {d:g} mm ({what})")
        axes[1].loglog(cells, [2 * c for c in cells], marker + "-", color="#888888", label=f"whole grid, {d:g} mm")
        axes[1].loglog(cells, [r["on_demand_classified_cells"] for r in sub], marker + "-", color="#2f6db3",
                       label=f"on demand, {d:g} mm")
        axes[2].loglog(cells, [r["whole_grid_peak_mb"] for r in sub], marker + "-", color="#888888",
                       label=f"whole grid, {d:g} mm")
        axes[2].loglog(cells, [r["on_demand_peak_mb"] for r in sub], marker + "-", color="#2f6db3",
                       label=f"on demand, {d:g} mm")
    for ax, title in zip(axes, ("seconds (cage verdicts)", "cells classified", "peak memory, MB"), strict=True):
        ax.set_xlabel("grid cells per part (resolutions 2, 1, 0.5 mm = deg)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("The paper's cross: cage verdicts by fills from q_obj against the whole grid", fontsize=11)
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
