"""Wall time and widest bracket of ``caging-verify sweep NAME --json`` for every built-in polygon scenario.

Each sweep runs the CLI in a fresh process (its own [sweep] table: rows, tolerance 0.1 mm, the default
time limit) after one warm-up sweep of the cross on a coarse grid, so that no kernel compiles while
timed; the processes' peak memory is read from the children's resource usage (the largest so far).
The target: every sweep <= 10 s, the cross <= 5 s, every bracket <= 0.1 mm or a stated limit. The
machine and its load are recorded.

Run ``python benchmarks/bench_builtins.py [NAME ...]``; results go to ``benchmarks/results/builtins.json``.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
NAMES = (
    "cross",
    "H",
    "U",
    "T-3f",
    "c-ring",
    "disc-3f",
    "triangle-3f",
    "v-jaws-hex",
    "flat-jaws",
    "table-finger",
    "linkage-2f",
)


def _sweep(name: str) -> dict:
    cmd = [sys.executable, "-m", "verify", "sweep", name, "--json", "--quiet"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    seconds = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    doc = json.loads(out)
    widths = {
        k: b["hi"] - b["lo"] for k, b in doc["critical"].items() if b.get("lo") is not None and b.get("hi") is not None
    }
    widest = max(widths, key=widths.get) if widths else None
    limits = sorted({b.get("limited_by") for b in doc["critical"].values() if b.get("limited_by")})
    return {
        "name": name,
        "seconds": round(seconds, 2),
        "cpu_seconds": round((after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime), 2),
        "peak_rss_mb": round(after.ru_maxrss / 1024, 1),
        "widest_bracket": widest,
        "widest_mm": round(widths[widest], 4) if widest else None,
        "limited_by": limits,
    }


def main(names) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    warm = ["sweep", "cross", "--from", "60", "--to", "66", "--step", "6", "--resolution", "4"]
    subprocess.run([sys.executable, "-m", "verify", *warm, "--angle-resolution", "8", "--quiet"], cwd=ROOT, check=True,
                   capture_output=True)  # fmt: skip
    load = os.getloadavg()[0]
    rows = [_sweep(n) for n in names]
    out = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "load_average_1min_at_start": round(load, 2),
        "rows": rows,
    }
    (RESULTS / "builtins.json").write_text(json.dumps(out, indent=2) + "\n")
    for r in rows:
        widest = f"{r['widest_mm']} mm ({r['widest_bracket']})"
        print(f"{r['name']:14s} {r['seconds']:8.1f} s  widest {widest} {', '.join(r['limited_by'])}")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main(sys.argv[1:] or NAMES)
