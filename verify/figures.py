"""The figures every kind shares: one way to save a figure, and the sweep's band chart.

Every figure of the product is matplotlib (Agg backend) and is written by :func:`save`, whose
suffixes (:data:`FIGURE_SUFFIXES`) are the only ones any command accepts; a command checks its
output path with :func:`check_figure_path` before it computes anything. A kind's own figures
(theta slices, escapes, loop witnesses, jaw windows) live in its folder of :mod:`verify.kinds`.
Lengths are mm, angles degrees. matplotlib is imported on first use (start-up of the other commands).
"""

from __future__ import annotations

import os
from pathlib import Path

from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED

__all__ = ["FIGURE_SUFFIXES", "VERDICT_COLOURS", "check_figure_path", "figure_suffix", "pyplot", "save", "plot_sweep"]

#: The file suffixes every figure can be saved as.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
#: Colours of the verdicts in every figure.
VERDICT_COLOURS = {PROVEN: "#2e9e44", REFUTED: "#d0433a", EMPTY_AT_RESOLUTION: "#c7e9c0", "unknown": "#bdbdbd"}


def pyplot():
    """Matplotlib's pyplot on the Agg backend (no screen needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def check_figure_path(path, option: str = "--plot") -> Path:
    """``path`` as a :class:`~pathlib.Path` if a figure can be written there, else a ValueError naming ``option``.

    Checked before any computing: the suffix is one of :data:`FIGURE_SUFFIXES` and the folder is writable.
    """
    from verify.scenario import check_output_path

    check_output_path(str(path), option, suffixes=FIGURE_SUFFIXES)
    return Path(path)


def figure_suffix(path) -> Path:
    """``path`` as a :class:`~pathlib.Path`, or a ValueError when its suffix is not one of :data:`FIGURE_SUFFIXES`."""
    path = Path(path)
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        allowed = ", ".join(FIGURE_SUFFIXES[:-1]) + f" or {FIGURE_SUFFIXES[-1]}"
        raise ValueError(f"figure file must end in {allowed}, got {path.name!r}")
    return path


def save(fig, path, *, dpi: int = 130, tight: bool = True) -> Path:
    """Write ``fig`` to ``path`` (a suffix of :data:`FIGURE_SUFFIXES`) atomically, close it and return the path."""
    plt = pyplot()
    try:
        path = figure_suffix(path)
    except ValueError:
        plt.close(fig)
        raise
    path.parent.mkdir(parents=True, exist_ok=True)
    # Written beside it and renamed: a figure that cannot be written leaves no half file behind.
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight" if tight else None, format=path.suffix[1:].lower())
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return path


_UNDECIDED = "#f2c94c"  # the span where a change lies (a bracket's inside, or between differing rows)
_HATCH = {"unknown": "xx", EMPTY_AT_RESOLUTION: "..", "undecided": "////"}


def _verdict_spans(ds, values, brackets):
    """Spans ``(a, b, verdict)`` (mm) of one lane: a verdict only where it is known, a change as ``"undecided"``.

    The evidence is the rows' verdicts and the brackets' ends, in order of the setting: between two
    neighbouring points with one verdict the lane has it; between points that differ (or where one is
    unknown and the other decided) the change lies somewhere there, drawn as undecided.
    """
    points = sorted(
        [(float(d), str(v)) for d, v in zip(ds, values, strict=True)]
        + [(b.lo, str(b.v_lo)) for b in brackets]
        + [(b.hi, str(b.v_hi)) for b in brackets]
    )
    if len(points) == 1:
        return [(points[0][0], points[0][0], points[0][1])]
    spans = []
    for (a, v), (b, w) in zip(points[:-1], points[1:], strict=True):
        if b - a <= 0:
            continue
        spans.append((a, b, v if v == w else "undecided"))
    return spans


def plot_sweep(sweep, path, *, title: str = ""):
    """The sweep as a band chart: each verdict where it is certified, each change at its bracket (mm).

    One lane per numeric verdict (and per closed-form condition, drawn as its exact interval): green
    proven, red refuted (solid where proven at every setting by the sweep's interval proofs, washed
    out and hatched where only at the settings checked), grey hatched unknown, pale green dotted
    "empty at this resolution" (no proof); amber hatched where a verdict changes and the sweep could
    not say where (inside a certified bracket, or between two rows that differ). Nothing is drawn
    beyond the first and last settings.
    """
    import numpy as np

    rows = sweep.rows
    ds = np.array([r.d for r in rows])
    ranges = sweep.closed_form_ranges
    lanes = []  # (label, spans, is_closed_form)
    if ranges is not None:
        for key, label in (
            ("rigid_caging", "closed form: rigid caging"),
            ("soft_deformation", "closed form: soft deformation"),
            ("grasp", "closed form: grasp"),
        ):
            interval = getattr(ranges, key)
            a = ds[0] if interval.lower is None else max(ds[0], interval.lower)
            b = ds[-1] if interval.upper is None else min(ds[-1], interval.upper)
            lanes.append((label, [(a, b, "holds")] if b > a else [], True))
    for key, label in sweep.labels.items():
        brackets = [b for b in sweep.critical.values() if b.key == key]
        lanes.append((f"numeric: {label}", _verdict_spans(ds, [r.numeric[key] for r in rows], brackets), False))
    plt = pyplot()
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(11, 0.45 * len(lanes) + 2.0))
    width = max(ds[-1] - ds[0], 1e-9)
    for n, (_, spans, closed) in enumerate(lanes):
        y = len(lanes) - 1 - n
        if closed:
            ax.barh(y, ds[-1] - ds[0], left=ds[0], height=0.7, color="white", ec="#2f6db3", lw=0.8)
        for a, b, v in spans:
            w = max(b - a, width * 0.002)  # a single row (or a hair-thin span) stays visible
            colour = "#2f6db3" if v == "holds" else _UNDECIDED if v == "undecided" else VERDICT_COLOURS[v]
            ax.barh(
                y,
                w,
                left=a - (w - (b - a)) / 2,
                height=0.7,
                color=colour,
                lw=0,
                hatch=_HATCH.get(v),
                ec="#555555" if v in _HATCH else None,
            )
    lane_y = {label: len(lanes) - 1 - i for i, (label, _, c) in enumerate(lanes) if not c}
    checked_only = [iv for iv in getattr(sweep, "intervals", ()) if not iv.everywhere and iv.hi > iv.lo]
    for iv in checked_only:  # decided at the settings checked, not proven between them: washed out, hatched
        ax.barh(
            lane_y[f"numeric: {sweep.labels[iv.key]}"],
            iv.hi - iv.lo,
            left=iv.lo,
            height=0.7,
            color="white",
            alpha=0.6,
            lw=0,
            hatch="\\\\",
            ec="#333333",
        )
    for b in sweep.critical.values():  # the brackets' ends, so a hair-thin bracket is still seen
        lane = next(i for i, (label, _, c) in enumerate(lanes) if not c and label == f"numeric: {sweep.labels[b.key]}")
        y = len(lanes) - 1 - lane
        ax.plot([b.lo, b.hi], [y, y], ls="", marker="|", color="black", ms=13, mew=1.2)
    ax.set_xlim(ds[0] - 0.01 * width, ds[-1] + 0.01 * width)
    ax.set_yticks(range(len(lanes)))
    ax.set_yticklabels([label for label, _, _ in reversed(lanes)], fontsize=8)
    ax.set_xlabel(f"{sweep.parameter} (mm)")
    handles = [
        Patch(color=VERDICT_COLOURS[PROVEN], label="proven"),
        Patch(color=VERDICT_COLOURS[REFUTED], label="refuted"),
        Patch(fc=VERDICT_COLOURS["unknown"], ec="#555555", hatch="xx", label="unknown (resolution)"),
        Patch(fc=_UNDECIDED, ec="#555555", hatch="////", label="verdict changes somewhere here"),
        plt.Line2D([], [], ls="", marker="|", color="black", ms=10, label="certified bracket ends"),
    ]
    if checked_only:
        handles.insert(
            2,
            Patch(fc="#bfe3bf", ec="#333333", hatch="\\\\", label="at the settings checked only (not between)"),
        )
    if any(v == EMPTY_AT_RESOLUTION for r in rows for v in r.numeric.values()):
        handles.insert(
            3,
            Patch(
                fc=VERDICT_COLOURS[EMPTY_AT_RESOLUTION],
                ec="#555555",
                hatch="..",
                label="empty at this resolution (no proof)",
            ),
        )
    if ranges is not None:
        handles = [
            Patch(color="#2f6db3", label="closed form holds"),
            Patch(fc="white", ec="#2f6db3", label="closed form silent"),
        ] + handles
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.16 - 0.9 / (len(lanes) + 4)),
        ncol=4,
        fontsize=7,
        frameon=False,
    )
    if title:
        pass
    elif ranges is not None:
        title = f"{sweep.scenario}: the paper's closed-form ranges against certified verdicts"
    elif sweep.closed_form_note:
        title = f"{sweep.scenario}: certified verdicts (closed form not applicable: {sweep.closed_form_note})"
    else:
        title = f"{sweep.scenario}: certified verdicts over {sweep.parameter}"
    ax.set_title(title, fontsize=9 if len(title) > 90 else 11)
    return save(fig, path)
