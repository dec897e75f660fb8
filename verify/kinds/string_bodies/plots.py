"""Figures for bodies on a string: the jaw window with cross-sections, and a sweep's thresholds (mm).

:func:`window_figure` draws ``docs/figures/jaw_window.png`` (the figure of
the window model); :func:`plot_string_sweep` draws ``caging-verify sweep --plot``
for a parallel-gripper scenario.
"""

from __future__ import annotations

from cspace.jaws import CrossSection, JawWindow, containment_margin, find_passage, section_polygon
from verify.figures import pyplot, save
from verify.verdicts import PROVEN

plt = pyplot()
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402

__all__ = ["draw_window", "window_figure", "plot_string_sweep"]


def draw_window(ax, window: JawWindow, *, depth: float = 20.0, jaw_width: float = 3.0) -> None:
    """Draw ``W(d_tip)`` (shaded) and the jaws' rigid parts around it on ``ax`` (mm)."""
    wh, g, L = window.half_width, window.half_gap, window.L
    region = [(-wh, L), (wh, L), (wh, 0), (g, 0), (g, -depth), (-g, -depth), (-g, 0), (-wh, 0)]
    ax.add_patch(MplPolygon(region, closed=True, facecolor="#dbe9f6", edgecolor="none", zorder=0))
    jw = jaw_width
    for sx in (-1, 1):  # each jaw: side, tip; the upper part spans both
        side = [(sx * wh, -jw), (sx * (wh + jw), -jw), (sx * (wh + jw), L + jw), (sx * wh, L + jw)]
        tip = [(sx * g, 0), (sx * g, -jw), (sx * wh, -jw), (sx * wh, 0)]
        ax.add_patch(MplPolygon(side, closed=True, facecolor="#555555", zorder=2))
        ax.add_patch(MplPolygon(tip, closed=True, facecolor="#555555", zorder=2))
    ax.add_patch(
        MplPolygon(
            [(-wh - jw, L), (wh + jw, L), (wh + jw, L + jw), (-wh - jw, L + jw)],
            closed=True,
            facecolor="#888888",
            zorder=2,
        )
    )
    ax.annotate("", xy=(-wh, L + 2 * jw), xytext=(wh, L + 2 * jw), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text(0, L + 2.4 * jw, f"2T + d_tip = {2 * window.T + window.d_tip:g}", ha="center", va="bottom", fontsize=7)
    ax.annotate("", xy=(wh + 2 * jw, 0), xytext=(wh + 2 * jw, L), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text(wh + 2.4 * jw, L / 2, f"L = {L:g}", rotation=90, va="center", fontsize=7)
    ax.text(0, -depth + 1, f"tip gap\nd_tip = {window.d_tip:g}", ha="center", va="bottom", fontsize=7)
    ax.text(wh - window.T / 2, -jw - 1, f"tip T = {window.T:g}", ha="center", va="top", fontsize=7)
    ax.set_aspect("equal")
    ax.set_xlim(-wh - 4 * jw, wh + 5 * jw)
    ax.set_ylim(-depth - 1, L + 5 * jw)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def _draw_section(ax, section: CrossSection, window: JawWindow, pose, label: str) -> float:
    m = float(containment_margin(section, window, pose)[0])
    color = "#2a9d2a" if m >= 0 else "#d62728"
    poly = section_polygon(section, pose)
    ax.add_patch(
        MplPolygon(
            list(poly.exterior.coords), closed=True, facecolor=color, alpha=0.45, edgecolor=color, lw=1.2, zorder=3
        )
    )
    ax.set_title(f"{label}\nmargin {m:+.2f} mm: {'passes' if m >= 0 else 'blocked'}", fontsize=8)
    return m


def window_figure(out: str) -> str:
    """The figure of the window model (docs/kinds.md), written to ``out`` (PNG or SVG); returns ``out``.

    Three panels: the paper's ``a x b`` face (25.1 x 45.1 mm) on its side at
    ``d_tip = 4`` (blocked by the sides: 45.1 > 2T + d_tip = 44) and at a
    witness pose found by the search at ``d_tip = 6``; the end disc of the
    ``cylinders`` scenario (D = 32 > L) at ``d_tip = 14``, its cap hanging
    through the tip gap.
    """
    face = CrossSection.rectangle("a x b face", 25.1, 45.1)
    disc = CrossSection.disc("end disc", 32.0)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.6))
    w4 = JawWindow(30.7, 20.0, 4.0)
    draw_window(axes[0], w4)
    _draw_section(axes[0], face, w4, (0.0, 15.35, 90.0), "a x b face on its side, d_tip = 4 mm")
    w6 = JawWindow(30.7, 20.0, 6.0)
    r = find_passage(face, w6)
    draw_window(axes[1], w6)
    _draw_section(axes[1], face, w6, r.witness, "a x b face, witness pose, d_tip = 6 mm")
    w14 = JawWindow(30.7, 20.0, 14.0)
    draw_window(axes[2], w14)
    _draw_section(axes[2], disc, w14, (0.0, 14.6, 0.0), "disc D = 32 > L dips into the gap, d_tip = 14 mm")
    fig.suptitle(
        "Jaw window W(d_tip) = box (2T + d_tip) x L  U  tip gap d_tip open below (shaded); jaws grey", fontsize=9
    )
    fig.tight_layout()
    return str(save(fig, out, tight=False))


def plot_string_sweep(result, out: str) -> str:
    """Bars of each monotone verdict over ``d_tip`` (mm), written to ``out``.

    ``result`` is a :class:`verify.sweeps.SweepResult` whose verdicts hold below their thresholds:
    each lane is proven held (green) up to its bracket (grey: the threshold lies inside), refuted
    (red) beyond it up to the last row, with the closed form's end (blue) where it has one. Lanes
    are named by the verdicts' labels.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    brackets = {b.key: b for b in result.critical.values() if b.monotone and b.kind == "upper"}
    # A verdict with no bracket held (or failed) at every row: drawn over the rows, said in its label.
    keys = [k for k in result.labels if k in brackets or k in result.monotone]
    last = result.rows[-1].d if result.rows else 0.0
    fig, ax = plt.subplots(figsize=(8.5, 0.45 * len(keys) + 2.2))
    labels = []
    for i, key in enumerate(keys):
        label = str(result.labels[key]).strip()
        t = brackets.get(key)
        if t is not None:
            ax.barh(i, t.lo, color="#2a9d2a", alpha=0.6)
            ax.barh(i, t.hi - t.lo, left=t.lo, color="#bbbbbb")
            ax.barh(i, max(last - t.hi, 0.0), left=t.hi, color="#d0433a", alpha=0.6)
            labels.append(label)
        else:
            held = all(r.numeric[key] == PROVEN for r in result.rows)
            ax.barh(i, last, color="#2a9d2a" if held else "#d0433a", alpha=0.6)
            labels.append(f"{label} ({'held' if held else 'not held'} at every row)")
        cf = result.closed_form_by_verdict.get(key)
        if cf and cf["upper"] is not None:
            ax.plot([cf["upper"]] * 2, [i - 0.4, i + 0.4], color="#1f77b4", lw=2)
    ax.set_yticks(range(len(keys)), labels, fontsize=8)
    ax.set_xlabel(f"{result.parameter} (mm)")
    ax.legend(
        handles=[
            Patch(color="#2a9d2a", alpha=0.6, label="proven (for every setting: monotone)"),
            Patch(color="#bbbbbb", label="bracket: the threshold lies inside"),
            Patch(color="#d0433a", alpha=0.6, label="refuted"),
            Line2D([], [], color="#1f77b4", lw=2, label="closed form's end"),
        ],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.18),
        ncol=2,
        fontsize=7,
        frameon=False,
    )
    ax.set_title(f"{result.scenario}: where each verdict holds, over {result.parameter}", fontsize=9)
    fig.tight_layout()
    return str(save(fig, out, dpi=120, tight=False))
