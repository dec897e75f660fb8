"""The polygon kind's figures: a theta slice of configuration space, and an escape as a filmstrip.

Written by :func:`verify.figures.save` (its suffixes); the sweep's band chart is
:func:`verify.figures.plot_sweep`. Lengths in mm, angles in degrees.
"""

from __future__ import annotations

from pathlib import Path

from verify.figures import pyplot, save

plt = pyplot()
import numpy as np  # noqa: E402
import shapely.affinity  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Circle, Patch  # noqa: E402

from cspace.clearance import BLOCKED, FREE, MIXED  # noqa: E402
from cspace.hands import PolygonFinger  # noqa: E402

__all__ = ["plot_slice", "plot_escape", "draw_object"]


def _placed(geom, x, y, theta_deg):
    return shapely.affinity.translate(shapely.affinity.rotate(geom, theta_deg, origin=(0, 0)), x, y)


def _fill(ax, geom, **kw):
    for part in getattr(geom, "geoms", [geom]):
        ax.fill(*part.exterior.xy, **kw)
        for hole in part.interiors:
            ax.fill(*hole.xy, color="white", zorder=kw.get("zorder", 1) + 0.1)


def draw_object(ax, obj, hand, d, q, *, soft=True, alpha=1.0, fingers=True):
    """Draw the object at ``q = (x mm, y mm, theta deg)`` and the hand's fingers at ``d`` (mm)."""
    if soft and not obj.soft.equals(obj.rigid):
        _fill(ax, _placed(obj.soft, *q), color="#f4c27a", alpha=0.6 * alpha, lw=0, zorder=1)
    _fill(ax, _placed(obj.rigid, *q), color="#3b6ea8", alpha=alpha, lw=0, zorder=2)
    if fingers:
        for c, f in zip(hand.centres(d), hand.discs, strict=True):
            if f.r_soft > f.r_rigid:
                ax.add_patch(Circle(c, f.r_soft, color="#e58f8f", alpha=0.6, lw=0, zorder=3))
            ax.add_patch(Circle(c, f.r_rigid, color="#444444", lw=0, zorder=4))
        if hand.has_polygons:
            for f, r, sp in zip(hand.fingers, hand.rigid_geometry(d), hand.soft_geometry(d), strict=True):
                if not isinstance(f, PolygonFinger):
                    continue  # drawn as a circle above
                if f.has_soft:
                    _fill(ax, sp, color="#e58f8f", alpha=0.6, lw=0, zorder=3)
                _fill(ax, r, color="#444444", lw=0, zorder=4)
    ax.set_aspect("equal")


def plot_slice(result, obj, hand, path, *, theta_deg: float | None = None, title: str = ""):
    """A theta slice of configuration space beside the object at q_obj.

    Left: the x-y plane of configurations at one theta (default q_obj's): rigid
    C-obstacles (surely blocked), q_obj's component of C_free (over-approximation),
    the rest of C_free, configurations free of the soft parts too (C'_free), and
    the certified uncertain (mixed) cells. Right: the object at q_obj (rigid part
    blue, soft part orange) and the fingers (rigid dark, soft layer red).
    """
    grid = result.grid
    q = result.q_obj
    th = q[2] if theta_deg is None else theta_deg
    k = grid.cell_of(grid.xs[0], grid.ys[0], th)[2]
    rigid = result.rigid_class[:, :, k]
    soft = result.soft_class[:, :, k]
    comp = result.q_component_over[:, :, k]
    # 0 blocked, 1 free (other component), 2 q's component, 3 soft-free, 4 mixed
    img = np.where(rigid == BLOCKED, 0, 1)
    img = np.where(comp & (rigid != BLOCKED), 2, img)
    img = np.where(soft == FREE, 3, img)
    img = np.where((rigid == MIXED) | ((soft == MIXED) & (rigid != BLOCKED)), 4, img)
    cmap = ListedColormap(["#4a4a4a", "#ffffff", "#7fb2e5", "#cfe8c9", "#f0a030"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5.2))
    extent = [grid.x_lo, grid.x_lo + grid.nx * grid.cell_mm, grid.y_lo, grid.y_lo + grid.ny * grid.cell_mm]
    ax.imshow(img.T, origin="lower", extent=extent, cmap=cmap, vmin=-0.5, vmax=4.5, interpolation="nearest")
    ax.plot([q[0]], [q[1]], marker="*", color="black", ms=12, ls="")
    ax.set_xlabel("x of the object's reference point (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"configurations at theta = {grid.thetas_deg[k]:.1f} deg")
    ax.legend(
        handles=[
            Patch(color="#4a4a4a", label="rigid part hits a rigid finger"),
            Patch(color="#7fb2e5", label="q_obj's component of C_free"),
            Patch(color="#ffffff", ec="#999999", label="other free configurations"),
            Patch(color="#cfe8c9", label="free of the soft parts too (C'_free)"),
            Patch(color="#f0a030", label="uncertain at this resolution"),
            plt.Line2D([], [], marker="*", color="black", ls="", label="q_obj"),
        ],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.13),
        ncol=3,
        fontsize=7,
        frameon=False,
    )
    draw_object(bx, obj, hand, result.d, q)
    parts = [Patch(color="#3b6ea8", label="rigid part A_obj")]
    if not obj.soft.equals(obj.rigid):
        parts.append(Patch(color="#f4c27a", alpha=0.6, label="soft part A'_obj"))
    parts.append(Patch(color="#444444", label="rigid finger"))
    if hand.has_soft:
        parts.append(Patch(color="#e58f8f", alpha=0.6, label="finger's soft layer"))
    bx.legend(handles=parts, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
    bx.set_xlabel("x (mm)")
    bx.set_ylabel("y (mm)")
    v = result.verdict
    bx.set_title(
        f"object at q_obj; cage {v['rigid_caging']}, soft {v['soft_deformation']}, grasp {v['grasp']}", fontsize=9
    )
    fig.suptitle(title or f"d = {result.d:g} mm, cells {grid.cell_mm:g} mm x {grid.cell_deg:g} deg")
    return save(fig, path)


def _pose_text(q) -> str:
    """``(x, y) mm, theta deg`` rounded for a title: theta in (-180, 180], no ``-0``."""
    x, y = (round(float(v), 1) + 0.0 for v in q[:2])
    theta = (float(q[2]) + 180.0) % 360.0 - 180.0
    theta = 180.0 if theta == -180.0 else round(theta, 1) + 0.0
    return f"({x:g}, {y:g}) mm, {theta:g} deg"


def plot_escape(result, obj, hand, path_configs, png_path, gif_path=None, *, frames: int = 8, parameter: str = "d"):
    """An escape drawn as the object's motion past the fingers: a filmstrip PNG and an animated GIF.

    ``path_configs`` is an array of ``(x mm, y mm, theta deg)`` from q_obj to Q_dist
    (:func:`cspace.paths.escape_path`); ``parameter`` names the hand setting in the titles. Every
    panel has the same axes in mm; the reference point's path is drawn over the part.
    """
    configs = np.vstack([np.array(result.q_obj)[None, :], path_configs])
    pick = np.unique(np.linspace(0, len(configs) - 1, frames).round().astype(int))
    reach = obj.soft_radius
    centres = hand.centres(result.d)
    boxes = hand.boxes(result.d)
    corners = np.vstack([centres, boxes[:, :2], boxes[:, 2:]])
    lo = np.minimum(configs[:, :2].min(axis=0), corners.min(axis=0)) - reach
    hi = np.maximum(configs[:, :2].max(axis=0), corners.max(axis=0)) + reach
    ncols = min(4, len(pick))
    nrows = -(-len(pick) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.2 * ncols, 3.2 * nrows + 0.4), squeeze=False)
    for ax in axes.ravel()[len(pick) :]:
        ax.axis("off")
    for i, (ax, n) in enumerate(zip(axes.ravel(), pick, strict=False)):
        draw_object(ax, obj, hand, result.d, configs[n], soft=False)
        ax.plot(configs[: n + 1, 0], configs[: n + 1, 1], color="#d0433a", lw=1.2, zorder=6)
        ax.plot(*configs[n, :2], "o", color="#d0433a", ms=3, zorder=7)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
        if i % ncols == 0:
            ax.set_ylabel("y (mm)", fontsize=7)
        if i >= len(pick) - ncols:
            ax.set_xlabel("x (mm)", fontsize=7)
        ax.set_title(f"step {n} of {len(configs) - 1}: {_pose_text(configs[n])}", fontsize=8)
    fig.suptitle(
        f"escape at {parameter} = {result.d:g} mm: the rigid part (blue) slips past the rigid fingers "
        f"(dark) along a chain of surely free cells to Q_dist (red: its reference point's path)",
        fontsize=9,
    )
    out = save(fig, png_path)
    if gif_path is not None:
        from matplotlib.animation import FuncAnimation, PillowWriter

        fig, ax = plt.subplots(figsize=(4, 4))
        every = max(1, len(configs) // 60)
        seq = list(range(0, len(configs), every)) + [len(configs) - 1]

        def frame(n):
            ax.clear()
            draw_object(ax, obj, hand, result.d, configs[n], soft=False)
            ax.plot(configs[: n + 1, 0], configs[: n + 1, 1], color="#d0433a", lw=1.2, zorder=6)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_aspect("equal")
            ax.set_xlabel("x (mm)", fontsize=7)
            ax.set_title(f"escape at {parameter} = {result.d:g} mm: {_pose_text(configs[n])}", fontsize=9)

        anim = FuncAnimation(fig, frame, frames=seq)
        Path(gif_path).parent.mkdir(parents=True, exist_ok=True)
        anim.save(gif_path, writer=PillowWriter(fps=12))
        plt.close(fig)
    return out


def plot_energy_curve(energies, obj, hand, q, path, *, parameter: str = "d", title: str = ""):
    """The certified escape energy against the hand setting, beside the object and hand at the last one.

    ``energies`` are :class:`verify.energy.EscapeEnergy` results (mJ, mm) at increasing settings: each
    setting gets its bracket ``[lower, upper]`` as a bar (the lower bound is the proof: no escape below
    it); a setting with no escape at any energy (a cage) is marked along the top; one whose upper bound
    was not found is drawn open upwards. Lengths mm, energies mJ.
    """
    plt = pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.4, 1]})
    finite = [e.energy_upper_mj for e in energies if np.isfinite(e.energy_upper_mj)]
    finite += [e.energy_lower_mj for e in energies if np.isfinite(e.energy_lower_mj)]
    top = 1.25 * max(finite) if finite else 1.0
    caged_label = upper_label = lower_label = True
    for e in energies:
        lo, hi = e.energy_lower_mj, e.energy_upper_mj
        if not np.isfinite(lo):
            ax.plot(
                [e.d],
                [top],
                marker="^",
                color="#3b6ea8",
                ls="",
                ms=9,
                label="caged: no escape" if caged_label else None,
            )
            caged_label = False
            continue
        ax.plot([e.d, e.d], [lo, hi if np.isfinite(hi) else top], color="#555555", lw=2, zorder=2)
        ax.plot([e.d], [lo], marker="o", color="#d0433a", ls="", label="lower bound (proof)" if lower_label else None)
        lower_label = False
        if np.isfinite(hi):
            ax.plot(
                [e.d],
                [hi],
                marker="_",
                color="#555555",
                ms=14,
                mew=2,
                ls="",
                label="upper bound (an escape path)" if upper_label else None,
            )
            upper_label = False
    ax.set_ylim(0, top * 1.08)
    ax.set_xlabel(f"{parameter} (mm)")
    ax.set_ylabel("escape energy (mJ)")
    ax.set_title("certified escape energy under gravity, per setting", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center right")
    last = energies[-1]
    draw_object(bx, obj, hand, last.d, q)
    bx.set_xlabel("x (mm)")
    bx.set_ylabel("y (mm)")
    bx.set_title(f"{parameter} = {last.d:g} mm; gravity along ({last.down[0]:g}, {last.down[1]:g})", fontsize=10)
    fig.suptitle(title or "escape energy as the hand opens")
    return save(fig, path)
