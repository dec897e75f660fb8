"""Speed of the jaw-window passage check for bodies on a string (cuboids, cylinders, spheres).

Measures, after JIT warm-up (best of 3): one ``check`` at a setting where the
body is held (every box must be certified blocked: the slow case) and one
where it passes, at the scenario's default boxes (1 mm x 2 degrees halved up
to 12 times), and one whole ``sweep`` (the scenario's rows, then every
threshold bisected to 0.01 mm). Boxes visited come from the passage results.

Run ``python benchmarks/bench_strings.py`` (or ``make bench``); results go to
``benchmarks/results/strings.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import best_of  # noqa: E402  (benchmarks/_timing.py)

from verify.kinds.string_bodies.check import check_string_bodies, string_bodies_model  # noqa: E402
from verify.scenario import load_scenario  # noqa: E402
from verify.sweeps import run_sweep  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"

#: (scenario, d_tip held mm, d_tip passing mm): the held setting just below the body's threshold.
CASES = (("cuboids", 5.05, 6.0), ("cylinders", 12.5, 13.0), ("spheres", 5.9, 7.0))


def main() -> dict:
    """Run the benchmark, write ``strings.json`` and return its document."""
    doc = {"machine_note": "2 shared cores; seconds after JIT warm-up, best of 3", "unit": "s", "cases": []}
    for name, held, passing in CASES:
        scenario = load_scenario(name)
        model = string_bodies_model(scenario)
        check_string_bodies(model, held)  # warm-up (compiles or loads the numba cache)
        t_held, r_held = best_of(lambda model=model, held=held: check_string_bodies(model, held))
        t_pass, r_pass = best_of(lambda model=model, passing=passing: check_string_bodies(model, passing))
        t_sweep, sweep = best_of(
            lambda scenario=scenario: run_sweep(scenario, tolerance=0.01, progress=False), repeat=1
        )
        entry = {
            "scenario": name,
            "check_held": {
                "d_tip_mm": held,
                "seconds": round(t_held, 4),
                "verdict": r_held.verdict["body_held"],
                "boxes": sum(s.boxes for s in r_held.sections),
            },
            "check_passing": {
                "d_tip_mm": passing,
                "seconds": round(t_pass, 4),
                "verdict": r_pass.verdict["body_held"],
                "boxes": sum(s.boxes for s in r_pass.sections),
            },
            "sweep": {
                "rows": len(sweep.rows),
                "seconds": round(t_sweep, 3),
                "checks": sum(b.checks for b in sweep.critical.values()),
                "thresholds_mm": {b.key: [b.lo, b.hi] for b in sweep.critical.values()},
            },
        }
        doc["cases"].append(entry)
        print(
            f"{name}: check held {t_held:.3f} s ({entry['check_held']['boxes']} boxes), passing {t_pass:.4f} s, "
            f"sweep {t_sweep:.2f} s ({len(sweep.rows)} rows)",
            flush=True,
        )
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "strings.json").write_text(json.dumps(doc, indent=2) + "\n")
    return doc


if __name__ == "__main__":
    from _timing import usage

    usage(__doc__, sys.argv[1:], ())
    main()
