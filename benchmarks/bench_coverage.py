"""What covering every range by interval proofs costs, per kind: proofs, seconds, and the sweep without it.

For each built-in scenario below, the default sweep (its ``[sweep]`` table, extended at its ends) is
run twice in this process, with and without the covering (:mod:`verify.coverage`), after a warm-up
that fills numba's cache. Reported: the sweep's seconds both ways and their ratio, the covering's
interval proofs and seconds, and the covered grasp range against the checked one (mm).

Run ``python benchmarks/bench_coverage.py [SCENARIO ...]``; results go to
``benchmarks/results/coverage.json``. Times are for this machine and its load at the time (stated).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RESULTS = ROOT / "benchmarks" / "results"
SCENARIOS = ("cross", "disc-3f", "four-bar", "cuboids", "five-bar")


def _grasp(sweep, everywhere: bool):
    ivs = [iv for iv in sweep.intervals if iv.key == "grasp" and iv.value == "proven" and iv.everywhere == everywhere]
    return [[round(iv.lo, 4), round(iv.hi, 4)] for iv in ivs]


def bench(name: str) -> dict:
    from verify.scenario import load_scenario
    from verify.sweeps import run_sweep

    scenario = load_scenario(name)
    t = time.perf_counter()
    run_sweep(scenario, progress=False, cover=False)
    seconds_plain = time.perf_counter() - t
    t = time.perf_counter()
    covered = run_sweep(scenario, progress=False)
    seconds = time.perf_counter() - t
    return {
        "scenario": name,
        "kind": covered.kind,
        "sweep_seconds_without_covering": round(seconds_plain, 2),
        "sweep_seconds": round(seconds, 2),
        "ratio": round(seconds / seconds_plain, 2),
        "covering_proofs": covered.coverage["checks"],
        "covering_seconds": covered.coverage["seconds"],
        "argument": covered.coverage["argument"],
        "grasp_proven_everywhere_mm": _grasp(covered, True),
        "grasp_proven_at_checked_settings_only_mm": _grasp(covered, False),
    }


def main(names) -> dict:
    from verify.scenario import load_scenario
    from verify.sweeps import run_sweep

    run_sweep(load_scenario("cross"), [66.0, 67.0], progress=False)  # warm-up: numba's cache
    load = os.getloadavg()
    doc = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "load_before": load},
        "results": [bench(n) for n in names],
        "load_after": os.getloadavg(),
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "coverage.json").write_text(json.dumps(doc, indent=2) + "\n")
    return doc


if __name__ == "__main__":
    if any(a in ("-h", "--help") for a in sys.argv[1:]):
        print(__doc__)
        sys.exit(0)
    out = main(sys.argv[1:] or SCENARIOS)
    for r in out["results"]:
        print(
            f"{r['scenario']:>10} ({r['kind']}): {r['sweep_seconds_without_covering']:.1f} s"
            f" -> {r['sweep_seconds']:.1f} s"
            f" (x{r['ratio']}), {r['covering_proofs']} proofs in {r['covering_seconds']:.1f} s;"
            f" grasp everywhere {r['grasp_proven_everywhere_mm']}"
        )
