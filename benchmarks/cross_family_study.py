"""The cross-family study's figure and findings table, from its dataset (lengths mm).

Usage::

    python benchmarks/cross_family_study.py [RESULTS.parquet] [--figure FILE]

Reads ``benchmarks/results/cross_family/results.parquet`` (written by
``caging-verify study benchmarks/studies/cross_family.toml --out benchmarks/results/cross_family``),
draws the parameter plane (thickness t against arm overhang h) coloured by where the closed-form
upper end of rigid-part caging lies against the certified bracket, and prints the findings table
in Markdown (docs/studies.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "cross_family" / "results.parquet"
FIGURE = ROOT / "docs" / "figures" / "cross_family_study.png"
COLOURS = {
    "exact": "#2e9e44",
    "conservative": "#2e6db3",
    "not sound": "#d0433a",
    "empty closed form, grasp proven": "#f0a030",
    "empty closed form": "#cccccc",
    "no bracket": "#999999",
    "no closed form": "#999999",
    "failed": "#000000",
}
MARKERS = {"i": "o", "ii": "s", "iii": "^"}


def load(path=RESULTS) -> list[dict]:
    """The study's rows (one per point) as dicts."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def verdict(row: dict, key: str = "rigid_caging") -> str:
    """Where the closed form's upper end of ``key`` lies: exact, conservative, not sound, empty, ...."""
    if row["status"] != "ok":
        return "failed"
    if key == "rigid_caging" and row["class_grasp_upper"] == "empty closed form, grasp proven":
        return "empty closed form, grasp proven"
    return row[f"class_{key}_upper"]


def given_away(row: dict, key: str = "rigid_caging") -> tuple[float, float] | None:
    """How much the closed-form upper end gives away, [at least, at most] mm (None: not measured)."""
    lo, hi = row.get(f"cons_{key}_upper_at_least"), row.get(f"cons_{key}_upper_at_most")
    if lo is None or hi is None:  # an empty closed-form range has no comparison in the sweep: from the columns
        b_lo, b_hi, cf = row.get(f"{key}_upper_lo"), row.get(f"{key}_upper_hi"), row.get(f"cf_{key}_upper")
        if None in (b_lo, b_hi, cf):
            return None
        lo, hi = b_lo - cf, b_hi - cf
    return lo, hi


def plot(rows: list[dict], out=FIGURE) -> None:
    """Draw the parameter plane of the study into ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    # The study's values on evenly spaced columns and rows (h = 6 and 6.5 would overlap on a true scale).
    hs = sorted({float(r["h"]) for r in rows})
    ts = sorted({float(r["t"]) for r in rows})
    col = {h: i for i, h in enumerate(hs)}
    line = {t: j for j, t in enumerate(ts)}
    fig, axes = plt.subplots(1, 2, figsize=(16, 6.6), sharey=True)
    for ax, key, title in (
        (axes[0], "rigid_caging", "upper end of rigid-part caging (Eqs. 11-13)"),
        (axes[1], "grasp", "upper end of the grasp (Eqs. 11-17)"),
    ):
        for row in rows:
            v = verdict(row, key)
            case = row.get("cf_closed_region_case") or "i"
            x, y = col[float(row["h"])], line[float(row["t"])]
            ax.scatter(
                x,
                y,
                s=300,
                c=COLOURS.get(v, "#999999"),
                marker=MARKERS.get(case, "o"),
                edgecolors="black",
                linewidths=0.4,
            )
            gap = given_away(row, key)
            if v in ("conservative", "not sound", "empty closed form, grasp proven") and gap is not None:
                ax.annotate(
                    f"{0.5 * (gap[0] + gap[1]):.1f}",
                    (x, y),
                    fontsize=6.5,
                    ha="center",
                    va="center",
                    color="white" if v != "empty closed form, grasp proven" else "black",
                )
        ax.set_xticks(range(len(hs)), [f"{h:g}" for h in hs], fontsize=7)
        ax.set_yticks(range(len(ts)), [f"{t:g}" for t in ts], fontsize=7)
        ax.set_xlabel("arm overhang h = (W1 - t)/2, mm (columns evenly spaced)")
        ax.set_title(title, fontsize=10)
        ax.axvline(float(np.interp(7.0, hs, range(len(hs)))), color="grey", ls=":", lw=1)  # h = r
        ax.axhline(float(np.interp(65.2, ts, range(len(ts)))), color="grey", ls=":", lw=1)  # t = W2 - 2 r
    axes[0].set_ylabel("arm thickness t1 = t2 = t (mm)")
    for name, colour in COLOURS.items():
        if name not in ("no closed form", "failed"):
            axes[1].scatter([], [], c=colour, s=80, edgecolors="black", linewidths=0.4, label=name)
    for case, m in MARKERS.items():
        axes[1].scatter([], [], marker=m, c="white", edgecolors="black", label=f"closed region case ({case})")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(
        "cross family (W2 = 79.2 mm, fingers r = 7 mm): closed form against certified 0.1 mm brackets "
        "(numbers: mm given away)",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(fig)


def findings_table(rows: list[dict]) -> str:
    """Markdown: per closed-region case and binding term, how the closed-form upper end fares."""
    groups: dict = {}
    for row in rows:
        if row["status"] != "ok":
            groups.setdefault(("failed", "", ""), []).append(row)
            continue
        terms = json.loads(row["cf_terms"] or "{}")
        binding = "min(W1,W2)+2r" if terms.get("min(W1,W2)+2r", 1e9) <= terms.get("X+r", 1e9) else "X+r"
        groups.setdefault((row["cf_closed_region_case"], binding, verdict(row)), []).append(row)
    lines = [
        "| case (Eqs. 11-13) | binding term | rigid-caging upper end | points | gives away (mm) |",
        "|---|---|---|---|---|",
    ]
    for (case, binding, v), members in sorted(groups.items()):
        gaps = [given_away(r) for r in members if given_away(r) is not None]
        span = (
            f"{min(g[0] for g in gaps):.2f} .. {max(g[1] for g in gaps):.2f}"
            if gaps and v in ("conservative", "not sound", "empty closed form, grasp proven")
            else ""
        )
        lines.append(f"| {case} | {binding} | {v} | {len(members)} | {span} |")
    return "\n".join(lines)


def main() -> None:  # noqa: D103
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="?", default=str(RESULTS))
    parser.add_argument("--figure", default=str(FIGURE))
    args = parser.parse_args()
    rows = load(args.results)
    plot(rows, args.figure)
    print(findings_table(rows))
    print(f"\n{len(rows)} points; figure written to {args.figure}")


if __name__ == "__main__":
    main()
