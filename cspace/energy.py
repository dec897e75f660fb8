"""Potential energy under gravity over grid cells, and the minimax path that bounds the escape energy.

The object's potential is ``U(q) = m g0 h(q)``, where ``h`` is the height of its
centre of mass ``c`` (object frame, mm) at ``q = (x, y, theta)`` against the
unit gravity direction ``u`` (the direction things fall, in the plane)::

    h(x, y, theta) = -u . ((x, y) + R(theta) c)
                   = -(u_x x + u_y y) - |c| cos(theta + gamma - beta)

with ``gamma`` the angle of ``c`` and ``beta`` that of ``u``. The term in
``(x, y)`` and the term in ``theta`` are separate, so the least and the largest
``h`` over a cell box ``[x_i, x_i+1] x [y_j, y_j+1] x [theta_k +- dtheta/2]`` are
sums of three exact one-dimensional bounds (the cosine's extremes are included
where the interval holds them). On a grid whose theta period is ``360/n``
degrees (an n-fold symmetric object, :mod:`cspace.symmetry`), a cell stands
for all n images ``theta + j 360/n`` of its angles, and its bounds are taken
over all of them.

The escape energy (Mahler et al.'s energy-bounded caging, here with certified
bounds both ways) is a minimax path problem: the least, over chains of cells
from q_obj to the window border (``Q_dist``), of the largest cell cost on the
chain (:func:`minimax_path`). Lengths mm, angles degrees, heights mm.
"""

from __future__ import annotations

import math

import numpy as np

from cspace._energy_kernels import _minimax
from cspace.grid import GridSpec
from cspace.tolerances import HEIGHT_ALLOWANCE_MM

__all__ = ["STANDARD_GRAVITY", "com_height", "height_bounds", "minimax_path", "energy_mj"]

#: Standard gravity g0, m/s^2.
STANDARD_GRAVITY = 9.80665


def energy_mj(mass_g: float, height_mm: float) -> float:
    """Potential energy ``m g0 h`` in mJ of ``mass_g`` grams raised by ``height_mm`` mm (inf stays inf).

    >>> round(energy_mj(100.0, 10.0), 4)
    9.8066
    """
    return mass_g * STANDARD_GRAVITY * height_mm / 1000.0


def _unit(down) -> tuple[float, float]:
    ux, uy = (float(v) for v in down)
    norm = math.hypot(ux, uy)
    if not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f"the gravity direction must be a non-zero finite vector, got {down!r}")
    return ux / norm, uy / norm


def com_height(configs, down, com) -> np.ndarray:
    """Exact height ``h`` (mm) of the centre of mass at configurations ``(x mm, y mm, theta deg)``.

    Parameters
    ----------
    configs : array_like, shape (n, 3)
    down : tuple of float
        The gravity direction (normalized here).
    com : tuple of float
        The centre of mass in the object's frame, mm.

    Returns
    -------
    ndarray, shape (n,)
        Heights, mm (up is against ``down``).

    >>> float(com_height([(3.0, 5.0, 90.0)], (0.0, -1.0), (2.0, 0.0))[0])
    7.0
    """
    ux, uy = _unit(down)
    q = np.atleast_2d(np.asarray(configs, dtype=float))
    t = np.radians(q[:, 2])
    cx, cy = float(com[0]), float(com[1])
    px = q[:, 0] + cx * np.cos(t) - cy * np.sin(t)
    py = q[:, 1] + cx * np.sin(t) + cy * np.cos(t)
    return -(ux * px + uy * py)


def _cos_range(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least and largest ``cos`` over ``[a, b]`` (radians, ``a <= b``), exactly."""
    lo = np.minimum(np.cos(a), np.cos(b))
    hi = np.maximum(np.cos(a), np.cos(b))
    two_pi = 2.0 * math.pi
    has_max = np.floor(b / two_pi) >= np.ceil(a / two_pi)  # a multiple of 2 pi inside
    has_min = np.floor((b - math.pi) / two_pi) >= np.ceil((a - math.pi) / two_pi)  # pi + 2 pi k inside
    return np.where(has_min, -1.0, lo), np.where(has_max, 1.0, hi)


def height_bounds(grid: GridSpec, down, com) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Exact least and largest centre-of-mass height over each cell, as separable terms (mm).

    Parameters
    ----------
    grid : GridSpec
        The (x, y, theta) grid; each theta cell stands for its images a period apart.
    down : tuple of float
        The gravity direction in the plane (normalized here).
    com : tuple of float
        The centre of mass in the object's frame, mm.

    Returns
    -------
    (lo_x, lo_y, lo_t), (hi_x, hi_y, hi_t) : tuples of ndarray
        Shapes ``(nx,)``, ``(ny,)``, ``(ntheta,)``: the least height over cell ``(i, j, k)``
        is ``lo_x[i] + lo_y[j] + lo_t[k]``, the largest ``hi_x[i] + hi_y[j] + hi_t[k]``, each
        widened by :data:`cspace.tolerances.HEIGHT_ALLOWANCE_MM`.
    """
    ux, uy = _unit(down)
    x0 = grid.x_lo + np.arange(grid.nx) * grid.cell_mm
    y0 = grid.y_lo + np.arange(grid.ny) * grid.cell_mm
    ex = np.stack([-ux * x0, -ux * (x0 + grid.cell_mm)])
    ey = np.stack([-uy * y0, -uy * (y0 + grid.cell_mm)])
    radius = math.hypot(float(com[0]), float(com[1]))
    if radius == 0.0:
        lo_t = hi_t = np.zeros(grid.ntheta)
    else:
        phase = math.atan2(float(com[1]), float(com[0])) - math.atan2(uy, ux)
        order = max(1, round(360.0 / grid.period_deg))
        lo_t = np.full(grid.ntheta, np.inf)
        hi_t = np.full(grid.ntheta, -np.inf)
        for image in range(order):
            centre = np.radians(grid.thetas_deg + image * grid.period_deg) + phase
            half = math.radians(grid.cell_deg / 2)
            cmin, cmax = _cos_range(centre - half, centre + half)
            lo_t = np.minimum(lo_t, -radius * cmax)
            hi_t = np.maximum(hi_t, -radius * cmin)
    eps = HEIGHT_ALLOWANCE_MM / 3
    return (
        (ex.min(axis=0) - eps, ey.min(axis=0) - eps, lo_t - eps),
        (ex.max(axis=0) + eps, ey.max(axis=0) + eps, hi_t + eps),
    )


def minimax_path(
    allowed: np.ndarray, costs, seeds, seed_costs=None, *, full: bool, want_path: bool = False
) -> tuple[float, np.ndarray | None]:
    """Least bottleneck over chains of ``allowed`` cells from a seed to the x/y border of the grid.

    The bottleneck of a chain is its largest cell cost; theta (the last axis) is periodic.

    Parameters
    ----------
    allowed : ndarray of bool, shape (nx, ny, ntheta)
        Cells a chain may use.
    costs : tuple of ndarray
        ``(cost_x, cost_y, cost_t)``, shapes ``(nx,)``, ``(ny,)``, ``(ntheta,)``: cell ``(i, j, k)``
        costs ``cost_x[i] + cost_y[j] + cost_t[k]`` (e.g. heights from :func:`height_bounds`).
    seeds : array_like of int, shape (m, 3)
        Cells a chain may start from.
    seed_costs : array_like of float, shape (m,), optional
        Least cost of starting at each seed (the cost of reaching it); default ``-inf``.
    full : bool
        True: full (26-) connectivity; False: face (6-) connectivity.
    want_path : bool
        Also return the chain.

    Returns
    -------
    value : float
        The least bottleneck; ``inf`` when no chain reaches the border.
    chain : ndarray of int, shape (n, 3), or None
        With ``want_path``, a chain of cells attaining ``value``, from a seed to the border.

    >>> allowed = np.ones((5, 5, 1), dtype=bool); allowed[1:4, 1:4] = False; allowed[2, 2] = True
    >>> minimax_path(allowed, (np.zeros(5), np.zeros(5), np.zeros(1)), [(2, 2, 0)], full=True)[0]
    inf
    >>> allowed[3, 3] = True  # a way out through (3, 3), cost 3, then the border cell (2, 4), cost 2
    >>> minimax_path(allowed, (np.arange(5.0), np.zeros(5), np.zeros(1)), [(2, 2, 0)], full=True)[0]
    3.0
    """
    allowed = np.ascontiguousarray(allowed, dtype=np.bool_)
    if allowed.ndim != 3:
        raise ValueError(f"allowed must have shape (nx, ny, ntheta), got shape {allowed.shape}")
    cx, cy, ct = (np.ascontiguousarray(c, dtype=np.float64) for c in costs)
    if (cx.shape, cy.shape, ct.shape) != tuple((n,) for n in allowed.shape):
        raise ValueError(
            f"costs must have shapes {[(n,) for n in allowed.shape]}, got {[cx.shape, cy.shape, ct.shape]}"
        )
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1, 3)
    if np.any(seeds < 0) or np.any(seeds >= np.array(allowed.shape)):
        raise ValueError(f"seed cells must lie inside the grid of shape {allowed.shape}, got {seeds.tolist()}")
    sc = np.full(seeds.shape[0], -np.inf) if seed_costs is None else np.asarray(seed_costs, dtype=np.float64)
    if sc.shape != (seeds.shape[0],):
        raise ValueError(f"seed_costs must have one value per seed ({seeds.shape[0]}), got shape {sc.shape}")
    value, end, parents = _minimax(allowed, cx, cy, ct, seeds, sc, bool(full), bool(want_path))
    if not want_path or end < 0:
        return float(value), None
    nx, ny, nt = allowed.shape
    chain = []
    f = int(end)
    while f >= 0:
        chain.append((f // (nt * ny), (f // nt) % ny, f % nt))
        f = int(parents[f])
    return float(value), np.array(chain[::-1], dtype=np.int64)
