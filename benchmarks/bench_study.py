"""Points per minute of a design study with 1 and 2 workers, the scaling efficiency, peak memory per worker.

Usage::

    python benchmarks/bench_study.py [--points-t 28 48] [--points-h 9 13 15.6] [--out FILE]

Runs a subset of the cross-family study (``benchmarks/studies/cross_family.toml`` with the axes
restricted to the given values) on a fresh local cluster of 1, then 2 workers, each into an empty
results directory, and writes ``benchmarks/results/bench_study.json``. The wall time includes the
cluster's start and the numba warm-up of each worker (a real study's cost), which a 6-point run
overstates. Peak memory is each worker process's maximum resident set (``ru_maxrss``), MB.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "benchmarks" / "studies" / "cross_family.toml"


def _subset(t_values, h_values, directory: Path) -> Path:
    text = STUDY.read_text()
    data = tomllib.loads(text)
    lines = [ln for ln in text.splitlines() if not ln.startswith(("t = ", "h = ", "name = "))]
    i = lines.index("[axes]                            # every combination: 16 x 13 = 208 points")
    lines[i + 1 : i + 1] = [f"t = {list(map(float, t_values))}", f"h = {list(map(float, h_values))}"]
    lines.insert(0, f'name = "{data["name"]}-bench"')
    path = directory / "bench.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def run(t_values, h_values) -> dict:
    """Run the subset with 1 and 2 workers; the measurements (points/min, efficiency, MB)."""
    import pyarrow.parquet as pq

    from verify.study import load_study, run_study

    out = {"points_t": list(t_values), "points_h": list(h_values), "runs": {}}
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        path = _subset(t_values, h_values, Path(tmp))
        study = load_study(path)
        for workers in (1, 2):
            report = run_study(study, Path(tmp) / f"out{workers}", workers=workers, progress=False)
            rows = pq.read_table(report.results).to_pylist()
            peak = {}
            for r in rows:
                peak[r["worker"]] = max(peak.get(r["worker"], 0.0), r["peak_rss_mb"] or 0.0)
            out["runs"][workers] = {
                "points": report.computed,
                "wall_s": round(report.seconds, 1),
                "points_per_minute": round(report.points_per_minute, 2),
                "point_seconds_sum": round(sum(r["seconds"] for r in rows), 1),
                "peak_rss_mb_per_worker": peak,
            }
    one, two = out["runs"][1], out["runs"][2]
    out["speedup"] = round(two["points_per_minute"] / one["points_per_minute"], 3)
    out["scaling_efficiency"] = round(out["speedup"] / 2, 3)
    return out


def main() -> None:  # noqa: D103
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points-t", nargs="+", type=float, default=[28.0, 48.0])
    parser.add_argument("--points-h", nargs="+", type=float, default=[9.0, 13.0, 15.6])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_study.json"))
    args = parser.parse_args()
    result = run(args.points_t, args.points_h)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
