"""Speed of the n-bar branch-and-bound (cspace/nbar_search.py): boxes and seconds per search and per check.

For the four-, five- and six-bar loops of the built-in scenarios (perimeter 319.6 mm, t = 3.7 mm,
fingers r_rigid = 7, r_soft = 10.5 mm), searches at openings on both sides of each transition
(a witness or a proof of emptiness; the plain branch-and-bound, two workers), after JIT warm-up; one
search with one and with two workers; checks (stadium, seeded and optimized witnesses, then the
branch-and-bound); and the strap's 256-link stadium witness. The load average is recorded: the
machine may be shared.

Run ``python benchmarks/bench_nbar.py`` (or ``make bench``); results go to ``benchmarks/results/nbar.json``.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cspace.nbar_search import search  # noqa: E402
from verify.kinds.n_bar.setting import check_loop, decide, loop_setting  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"

# (scenario, d_mn mm, which disc): openings near and away from the transitions
CASES = [
    ("four-bar-nbar", 90.0, "rigid"),
    ("four-bar-nbar", 97.0, "rigid"),
    ("four-bar-nbar", 81.0, "soft"),
    ("four-bar-nbar", 83.0, "soft"),
    ("five-bar", 90.0, "rigid"),
    ("five-bar", 95.0, "rigid"),
    ("five-bar", 80.0, "soft"),
    ("five-bar", 85.0, "soft"),
    ("six-bar", 100.0, "rigid"),
    ("six-bar", 110.0, "rigid"),
    ("six-bar", 90.0, "soft"),
    ("six-bar", 100.0, "soft"),
    # the refuting ends of the six-bar sweep's brackets (docs/kinds.md): the most expensive searches
    ("six-bar", 103.681, "rigid"),
    ("six-bar", 91.511, "soft"),
]
#: Searches timed with one worker and with two (the machine's cores are shared: see the load average).
WORKERS_CASES = [("six-bar", 103.681, "rigid")]


def main() -> dict:
    warm = loop_setting(load_scenario("four-bar-nbar"))
    search(warm.loop, 90.0, warm.rho_rigid)  # JIT warm-up (numba cache)
    out = {
        "unit": {"d_mn": "mm", "seconds": "s"},
        "cpus": os.cpu_count(),
        "load_average_before": [round(x, 2) for x in os.getloadavg()],
        "searches": [],
        "workers": [],
        "checks": [],
    }
    for name, d, which in CASES:
        s = loop_setting(load_scenario(name))
        rho = s.rho_rigid if which == "rigid" else s.rho_soft
        t0 = time.perf_counter()
        r = search(s.loop, d, rho, time_limit=120.0)
        sec = time.perf_counter() - t0
        out["searches"].append(
            {
                "scenario": name,
                "n": s.loop.n,
                "d_mn": d,
                "disc": which,
                "rho_mm": rho,
                "status": r.status,
                "boxes": r.boxes,
                "seconds": round(sec, 3),
                "boxes_per_second": round(r.boxes / sec) if sec > 0 else None,
            }
        )
        print(f"{name:<14} d = {d:6.1f} {which:<5} {r.status:<8} {r.boxes:>9} boxes {sec:7.2f} s", flush=True)
    for name, d, which in WORKERS_CASES:
        s = loop_setting(load_scenario(name))
        rho = s.rho_rigid if which == "rigid" else s.rho_soft
        for workers in (1, 2):
            t0 = time.perf_counter()
            r = search(s.loop, d, rho, time_limit=120.0, workers=workers)
            sec = time.perf_counter() - t0
            out["workers"].append(
                {
                    "scenario": name,
                    "d_mn": d,
                    "disc": which,
                    "workers": workers,
                    "status": r.status,
                    "boxes": r.boxes,
                    "seconds": round(sec, 3),
                }
            )
            print(
                f"{name:<14} d = {d:6.1f} {which:<5} {workers} worker(s) {r.status:<8} {r.boxes:>9} boxes {sec:7.2f} s",
                flush=True,
            )
    for name, d in (("four-bar-nbar", 88.8), ("five-bar", 87.5), ("six-bar", 95.0), ("strap", 120.0)):
        s = loop_setting(load_scenario(name))
        res = check_loop(s, d, time_limit=120.0)
        out["checks"].append(
            {
                "scenario": name,
                "d_mn": d,
                "verdict": res.verdict,
                "boxes": {"rigid": res.rigid.boxes, "soft": res.soft.boxes},
                "seconds": round(res.seconds, 3),
            }
        )
        print(f"check {name:<14} d = {d:6.1f} {res.verdict} {res.seconds:.2f} s", flush=True)
    s = loop_setting(load_scenario("strap"))
    t0 = time.perf_counter()
    r = decide(s, 126.0, s.rho_rigid)
    out["strap_witness_256_links"] = {
        "d_mn": 126.0,
        "status": r.status,
        "clearance_mm": r.witness_clearance,
        "seconds": round(time.perf_counter() - t0, 3),
    }
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "nbar.json").write_text(json.dumps(out, indent=2) + "\n")
    return out


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main()
