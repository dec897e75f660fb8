"""Speed and sharpness of the escape-energy refinement: the disc on two fingers (hand value 8.0 mm).

For each grid (1 mm and 0.5 mm cells, the data file's angle cell), after JIT warm-up: the bounds on the
climb without refinement (the grid's own cells) and with it (``cspace.energy.refine_height_bounds``),
the seconds of the refinement and of the whole call, the split cells and the finest cells, and what
limited it if it stopped short of the tolerance.

Run ``python benchmarks/bench_energy.py``; results go to ``benchmarks/results/energy_disc.json``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from verify.interface import verifier_for  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
DISC = ROOT / "tests" / "data" / "disc-on-two-fingers.toml"
HAND_VALUE_MM = 8.0  # (R + r) - y(q_obj) = 27 - 19


def bench_energy(resolutions=(1.0, 0.5), d=40.0) -> list[dict]:
    """One row per resolution: bounds before and after refinement, seconds, cells."""
    sc = load_scenario(str(DISC))
    verifier_for(sc, resolution=2.0).escape_energy(d)  # JIT warm-up (numba's cache)
    rows = []
    for res in resolutions:
        v = verifier_for(sc, resolution=res)
        v.escape_energy(d, limits=None)  # the grid check, kept by the verifier
        coarse = v.escape_energy(d, limits=None)
        t = time.perf_counter()
        e = v.escape_energy(d)
        seconds = time.perf_counter() - t
        rows.append(
            {
                "resolution_mm": res,
                "cell_deg": e.resolution["cell_deg"],
                "hand_value_mm": HAND_VALUE_MM,
                "grid_bounds_mm": [coarse.height_lower_mm, coarse.height_upper_mm],
                "refined_bounds_mm": [e.height_lower_mm, e.height_upper_mm],
                "width_mm": e.width_mm,
                "tolerance_mm": e.target_mm,
                "limited_by": e.limited_by,
                "seconds_refinement": e.refinement["seconds"],
                "seconds_call": round(seconds, 4),
                "split_cells": e.refinement["split_cells"],
                "rounds": e.refinement["rounds"],
                "finest_cell_mm": e.refinement["finest_cell_mm"],
                "finest_cell_deg": e.refinement["finest_cell_deg"],
            }
        )
    return rows


def bench_off_centre(d=40.0) -> dict:
    """The disc with its centre of mass 5 mm off (hand value 1.0 mm), 1 mm cells, as in the tests."""
    import tempfile

    from tests.verify.kinds.polygon.test_energy_refined import _scenario

    with tempfile.TemporaryDirectory() as tmp:
        sc, d = _scenario(Path(tmp), 20.0, 7.0, 20.0, 21.0, (5.0, 0.0))
        v = verifier_for(sc)
        v.escape_energy(d, limits=None)
        t = time.perf_counter()
        e = v.escape_energy(d)
        seconds = time.perf_counter() - t
    return {
        "hand_value_mm": 1.0,
        "refined_bounds_mm": [e.height_lower_mm, e.height_upper_mm],
        "width_mm": e.width_mm,
        "limited_by": e.limited_by,
        "seconds_call": round(seconds, 4),
        "split_cells": e.refinement["split_cells"],
        "rounds": e.refinement["rounds"],
    }


def main() -> None:
    rows = bench_energy()
    for r in rows:
        lo, hi = r["refined_bounds_mm"]
        glo, ghi = r["grid_bounds_mm"]
        print(
            f"{r['resolution_mm']:g} mm x {r['cell_deg']:g} deg: grid [{glo:.4f}, {ghi:.4f}] -> refined "
            f"[{lo:.4f}, {hi:.4f}] mm (hand value {r['hand_value_mm']}), {r['seconds_call']:.2f} s, "
            f"{r['split_cells']} split cells down to {r['finest_cell_mm']:g} mm"
            + (f", limited by the {r['limited_by']}" if r["limited_by"] else "")
        )
    off = bench_off_centre()
    lo, hi = off["refined_bounds_mm"]
    print(f"off-centre centre of mass (hand value 1.0 mm): [{lo:.4f}, {hi:.4f}] mm, {off['seconds_call']:.2f} s")
    RESULTS.mkdir(exist_ok=True)
    doc = {"disc_on_two_fingers": rows, "off_centre_centre_of_mass": off}
    (RESULTS / "energy_disc.json").write_text(json.dumps(doc, indent=2) + "\n")


if __name__ == "__main__":
    main()
