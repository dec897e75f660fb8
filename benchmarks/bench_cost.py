"""Cost against resolution: the cross's check on the whole grid, as ``check`` runs it, and its cage verdicts alone.

For each resolution (mm and degrees alike; down to 0.25 mm with 0.5 degree cells), the paper's
cross at d_mn = 60 mm (caged) and 80 mm (an escape, with an Eq. 10 pocket): seconds, cells classified and
peak traced memory of three checks that give the same verdicts:

- ``whole grid``: every cell of both parts classified, components labelled (Eq. 10 as printed);
- ``check``: what ``caging-verify check`` runs: the rigid part by fills from q_obj, the soft part
  classified everywhere and labelled by runs (Eq. 10 as printed);
- ``cage only``: fills from q_obj for both parts, no Eq. 10 (the sweep's rows and bisection).

Then the process times of ``caging-verify conditions cross`` and ``check cross --d 60`` (warm numba
cache). Writes ``benchmarks/results/cost.json`` and the figure ``docs/figures/cost_against_resolution.png``.
Not a test: run ``python benchmarks/bench_cost.py`` on a quiet machine; ``--figure`` only redraws the
figure from ``benchmarks/results/cost.json`` (what ``make figures`` does).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of, peak_traced_bytes  # noqa: E402

from verify.kinds.polygon.check import check_setting  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
FIGURE = ROOT / "docs" / "figures" / "cost_against_resolution.png"
#: (mm, degrees)
RESOLUTIONS = ((2.0, 2.0), (1.0, 1.0), (0.5, 0.5), (0.25, 0.5))
SETTINGS = (60.0, 80.0)
#: name -> (eq10, on_demand)
MODES = {"whole grid": (True, False), "check": (True, True), "cage only": (False, True)}
KEYS = ("q_obj_free", "rigid_caging", "soft_deformation", "grasp")


def _process_seconds(argv, repeat=3) -> float:
    exe = str(Path(sys.executable).with_name("caging-verify"))
    subprocess.run([exe, *argv], check=True, capture_output=True)  # warm the cache
    return best_of(lambda: subprocess.run([exe, *argv], check=True, capture_output=True), repeat)[0]


def main() -> dict:
    """Run the benchmark, write its results and figure, and return the results."""
    s = load_scenario("cross")
    obj, hand = s.object_model(), s.hand()
    for eq10, on_demand in MODES.values():  # JIT warm-up
        check_setting(obj, hand, 60.0, s.pose, resolution=2.0, angle_resolution=2.0, eq10=eq10, on_demand=on_demand)
    rows = []
    for res, ares in RESOLUTIONS:
        for d in SETTINGS:
            row: dict = {"resolution_mm": res, "resolution_deg": ares, "d_mn": d}
            verdicts = {}
            for mode, (eq10, on_demand) in MODES.items():

                def run(eq10=eq10, on_demand=on_demand, d=d, res=res, ares=ares):
                    return check_setting(
                        obj,
                        hand,
                        d,
                        s.pose,
                        resolution=res,
                        angle_resolution=ares,
                        eq10=eq10,
                        on_demand=on_demand,
                        memory_budget_gb=8.0,
                    )

                seconds, result = best_of(run, 2 if res < 0.5 else 3)
                verdicts[mode] = {k: str(result.verdict[k]) for k in KEYS}
                if eq10:
                    verdicts[mode]["eq10_soft_ics_empty"] = str(result.verdict["eq10_soft_ics_empty"])
                cells = result.grid.n_cells
                classified = result.classified_cells if result.classified_cells is not None else 2 * cells
                peak = peak_traced_bytes(run)
                row[mode] = {
                    "seconds": round(seconds, 4),
                    "classified_cells": int(classified),
                    "peak_mb": round(peak / 1e6, 1),
                    "bytes_per_cell": round(peak / cells, 2),
                }
            assert verdicts["whole grid"] == verdicts["check"], verdicts
            assert {k: verdicts["check"][k] for k in KEYS} == verdicts["cage only"], verdicts
            row["cells_per_part"] = cells
            row["verdict"] = verdicts["check"]
            rows.append(row)
            print(json.dumps(row), flush=True)
    doc = {
        "note": "2 cores; in-process seconds after JIT warm-up (best of 2-3); peak = tracemalloc (numpy arrays)",
        "rows": rows,
        "process_seconds": {
            "conditions cross": round(_process_seconds(["conditions", "cross"]), 3),
            "check cross --d 60 (0.5 mm, 0.5 deg, with Eq. 10)": round(
                _process_seconds(["check", "cross", "--d", "60"], 3), 3
            ),
        },
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "cost.json").write_text(json.dumps(doc, indent=2) + "\n")
    _figure(rows)
    print(json.dumps(doc["process_seconds"], indent=2))
    return doc


def _figure(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"whole grid": "#888888", "check": "#2f6db3", "cage only": "#e08a1e"}
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for d, marker in zip(SETTINGS, ("o", "s"), strict=True):
        sub = [r for r in rows if r["d_mn"] == d]
        cells = [r["cells_per_part"] for r in sub]
        what = "caged" if sub[0]["verdict"]["rigid_caging"] == "proven" else "escape"
        for mode, colour in colours.items():
            label = f"{mode}, {d:g} mm ({what})"
            axes[0].loglog(cells, [r[mode]["seconds"] for r in sub], marker + "-", color=colour, label=label)
            axes[1].loglog(cells, [r[mode]["classified_cells"] for r in sub], marker + "-", color=colour, label=label)
            axes[2].loglog(cells, [r[mode]["peak_mb"] for r in sub], marker + "-", color=colour, label=label)
    for ax, title, ylabel in zip(
        axes,
        ("time of one check", "cells classified (rigid and soft parts)", "peak traced memory"),
        ("seconds (s)", "cells", "MB"),
        strict=True,
    ):
        ax.set_xlabel("grid cells per part (finer cells to the right)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=6.5)
    fig.suptitle(
        "The paper's cross, cells of 2, 1 and 0.5 mm (x the same in degrees) and 0.25 mm x 0.5 deg:\n"
        "every cell classified (whole grid), `caging-verify check`, and the cage verdicts alone",
        fontsize=10,
    )
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ("--figure",))
    if "--figure" in sys.argv[1:]:  # redraw from the recorded results: measure nothing, write no results
        _figure(json.loads((RESULTS / "cost.json").read_text())["rows"])
    else:
        main()
