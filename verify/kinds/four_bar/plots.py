"""Figures of the four-bar loop: its witness configurations around the fingers.

A loop check (:func:`verify.kinds.four_bar.check.check_loop`) proves rigid caging with a
configuration ``(x mm, y mm, theta deg, phi deg)`` where the loop surrounds both
fingers clear of their rigid discs, and refutes soft deformation with one that
also clears the soft layers. :func:`plot_loop_checks` draws those witnesses,
one panel per hand setting, so a reader sees how the loop sits in its cage.
Lengths are mm, angles degrees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely.geometry import LineString

from cspace.hands import Hand
from cspace.loops import FourBarLoop, vertices

__all__ = ["plot_loop_checks"]

_RIGID, _SOFT, _LINK = "#555555", "#f4b183", "#2f6db3"


def _draw_hand(ax, hand: Hand, d: float) -> None:
    import matplotlib.patches as mpatches

    for centre, f in zip(hand.centres(d), hand.discs, strict=True):
        assert f.r_soft is not None  # set by Finger.__post_init__
        ax.add_patch(mpatches.Circle(centre, f.r_soft, color=_SOFT, zorder=1))
        ax.add_patch(mpatches.Circle(centre, f.r_rigid, color=_RIGID, zorder=2))


def _draw_loop(ax, loop: FourBarLoop, config, colour: str) -> None:
    v = vertices(loop, config)
    closed = np.vstack([v, v[:1]])
    for p, q in zip(closed[:-1], closed[1:], strict=True):
        capsule = LineString([p, q]).buffer(loop.t, quad_segs=16)
        xs, ys = capsule.exterior.xy
        ax.fill(xs, ys, color=colour, alpha=0.45, lw=0, zorder=3)
    ax.plot(closed[:, 0], closed[:, 1], color=colour, lw=0.8, zorder=4)
    ax.plot(v[:, 0], v[:, 1], "o", color=colour, ms=3, zorder=5)


def plot_loop_checks(results, loop: FourBarLoop, hand: Hand, out, *, title: str | None = None) -> Path:
    """Draw each check's witness configuration around the fingers, one panel per check; return the path.

    Parameters
    ----------
    results : sequence of LoopCheckResult
        Checks at several hand settings ``d_mn`` (mm).
    loop : FourBarLoop
        The loop (link length ``a`` and half thickness ``t``, mm).
    hand : Hand
        The fingers: rigid discs dark grey, soft layers orange.
    out : str or Path
        Figure file (``.png`` or ``.svg``).

    Notes
    -----
    A panel shows the soft-free witness (refuting soft deformation: the loop
    sits without touching the soft layers) when there is one, else the caging
    witness (the loop surrounds both fingers clear of the rigid discs), else
    the fingers alone with the reason the cage is refuted.
    """
    from verify.figures import figure_suffix, pyplot, save

    plt = pyplot()
    results = list(results)
    if not results:
        raise ValueError("plot_loop_checks needs at least one check")
    out = figure_suffix(out)
    fig, axes = plt.subplots(1, len(results), figsize=(3.6 * len(results), 3.9), squeeze=False)
    reach = 2.0 * loop.a + loop.t
    for ax, r in zip(axes[0], results, strict=True):
        _draw_hand(ax, hand, r.d)
        w = r.witnesses.get("soft_free") or r.witnesses.get("rigid_caging")
        if w is not None:
            config = (w["x_mm"], w["y_mm"], w["theta_deg"], w["phi_deg"])
            _draw_loop(ax, loop, config, _LINK)
            kind = "soft-free" if r.witnesses.get("soft_free") else "caged"
            theta, phi = w["theta_deg"] + 0.0, w["phi_deg"] + 0.0  # + 0.0: no "-0.0"
            ax.set_xlabel(
                f"{kind} witness: theta {theta:.1f} deg, phi {phi:.1f} deg\n"
                f"rigid clearance {w['rigid_clearance_mm']:.2f} mm, "
                f"soft {w['soft_clearance_mm']:.2f} mm",
                fontsize=7.5,
            )
        else:
            ax.set_xlabel("no configuration surrounds both fingers\nclear of the rigid discs", fontsize=7.5)
        v = r.verdict
        ax.set_title(
            f"d_mn = {r.d:g} mm\ncage {v['rigid_caging']}, soft {v['soft_deformation']}, grasp {v['grasp']}",
            fontsize=8.5,
        )
        ax.set_xlim(-reach * 0.62, reach * 0.62)
        ax.set_ylim(-reach * 0.5, reach * 0.5)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.suptitle(
        title
        or f"four-bar loop (a = {loop.a:g} mm, t = {loop.t:g} mm): links blue, rigid fingers "
        "grey, soft layers orange (mm)",
        fontsize=9,
    )
    fig.tight_layout()
    return save(fig, out, tight=False)
