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
import time
from dataclasses import dataclass

import numpy as np

from cspace._energy_kernels import _fewest_unsure, _leaf_minimax, _leaf_of, _leaves_meeting, _minimax, _split_leaves
from cspace._kernels import _signed_distance
from cspace.clearance import BLOCKED, FREE, MIXED
from cspace.grid import GridSpec
from cspace.tolerances import HEIGHT_ALLOWANCE_MM

__all__ = [
    "STANDARD_GRAVITY",
    "com_height",
    "height_bounds",
    "minimax_path",
    "energy_mj",
    "EnergyLimits",
    "RefinedBounds",
    "refine_height_bounds",
]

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


# ---------------------------------------------------------------------------------------------------
# Refinement of the cells that decide either bound
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class EnergyLimits:
    """What a refinement of the escape-energy bounds aims at and may spend.

    Attributes
    ----------
    tolerance_mm : float
        Stop when the bounds on the climb are this close (mm) ...
    relative : float
        ... or within this fraction of the lower bound's climb, whichever is larger.
    max_level : int
        Most halvings of a grid cell (1 to 12): the finest cells are ``2^-max_level`` of the grid's.
    max_cells : int
        Most split cells (tree nodes); beyond it the refinement stops, limited by the cell budget.
    seconds : float
        Wall-time limit, s.
    """

    tolerance_mm: float = 0.1
    relative: float = 0.01
    max_level: int = 6
    max_cells: int = 2_000_000
    seconds: float = 30.0

    def __post_init__(self):
        for name in ("tolerance_mm", "seconds"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"energy refinement {name} must be a finite number > 0, got {v!r}")
        if not (isinstance(self.relative, (int, float)) and 0 <= self.relative < 1):
            raise ValueError(f"energy refinement relative tolerance must be in [0, 1), got {self.relative!r}")
        if not (isinstance(self.max_level, int) and 1 <= self.max_level <= 12):
            raise ValueError(f"energy refinement max_level must be an integer from 1 to 12, got {self.max_level!r}")
        if not (isinstance(self.max_cells, int) and self.max_cells > 0):
            raise ValueError(f"energy refinement max_cells must be an integer > 0, got {self.max_cells!r}")

    def target(self, climb_lower: float) -> float:
        """The width (mm of climb) the bounds should reach, given the lower bound's climb (mm)."""
        return max(self.tolerance_mm, self.relative * climb_lower if math.isfinite(climb_lower) else 0.0)


@dataclass(frozen=True)
class RefinedBounds:
    """Bounds on the least, over escape paths, of the highest centre-of-mass height (mm, absolute).

    Attributes
    ----------
    lower, upper : float
        ``lower <= min over paths of max h <= upper`` (mm; ``upper`` inf when no chain of surely free
        cells was found; ``lower`` inf: no chain of possibly free cells, a cage).
    path : ndarray or None, shape (n, 3)
        The escape path behind ``upper``: configurations ``(x mm, y mm, theta deg)`` from q, every one in
        the closed box of a surely free cell, consecutive ones in a common such box.
    upper_cells : int
        Cells of the chain behind ``upper`` (0: none).
    rounds : int
        Rounds of search and splitting.
    split_cells : int
        Tree nodes made by splitting.
    deepest : int
        The finest level split down to (0: nothing split).
    finest_cell_mm, finest_cell_deg : float
        The finest cells' size.
    reached_tolerance : bool
        Whether the bounds are within the limits' target.
    limited_by : str
        What stopped it short of the target: ``""``, ``"cell budget"``, ``"time limit"`` or
        ``"resolution"`` (the deciding cells are at the finest level).
    seconds : float
    """

    lower: float
    upper: float
    path: np.ndarray | None
    upper_cells: int
    rounds: int
    split_cells: int
    deepest: int
    finest_cell_mm: float
    finest_cell_deg: float
    reached_tolerance: bool
    limited_by: str
    seconds: float


class _Tree:
    """The split cells over a grid and the two searches over their leaves (see :func:`refine_height_bounds`)."""

    def __init__(self, classes, grid: GridSpec, part, down, com, max_level: int):
        self.g, self.L = grid, max_level
        self.S = 1 << max_level
        self.cls0 = np.ascontiguousarray(classes.ravel(), dtype=np.int8)
        self.nc = self.cls0.size
        (lx, ly, lt), (hx, hy, ht) = height_bounds(grid, down, com)
        self.glo = np.ascontiguousarray((lx[:, None, None] + ly[None, :, None] + lt[None, None, :]).ravel())
        self.ghi = np.ascontiguousarray((hx[:, None, None] + hy[None, :, None] + ht[None, None, :]).ravel())
        self.root = np.full(self.nc, -1, dtype=np.int64)
        self.n_tree = 0
        #: The tree's arrays: x-y level, theta level, a, b, e, first child (-1: a leaf), number of
        #: children, class, least and largest height.
        self.arrays: tuple[np.ndarray, ...] = ()
        self._alloc(1 << 14)
        ux, uy = _unit(down)
        rho = math.hypot(float(com[0]), float(com[1]))
        phase = math.atan2(float(com[1]), float(com[0])) - math.atan2(uy, ux) if rho else 0.0
        order = max(1, round(360.0 / grid.period_deg))
        centres, radii, polys, edges, part_radius, extra = part
        # The signed distance at the reference point (minus: inside), for the angle-free enclosure of
        # cspace._energy_kernels._classify_leaf; widened by the floating-point allowance in extra.
        inner = -float(_signed_distance(0.0, 0.0, np.ascontiguousarray(edges, dtype=np.float64)))
        self.classify_args = (edges, part_radius, centres, radii, polys, extra, inner)
        self.height_args = (ux, uy, rho, phase, order, math.radians(grid.period_deg), HEIGHT_ALLOWANCE_MM)

    def _alloc(self, cap: int) -> None:
        old = self.arrays
        new: tuple[np.ndarray, ...] = tuple(np.zeros(cap, dtype=np.int64) for _ in range(5)) + (
            np.full(cap, -1, dtype=np.int64),
            np.zeros(cap, dtype=np.int64),
            np.zeros(cap, dtype=np.int8),
            np.zeros(cap),
            np.zeros(cap),
        )
        if old:
            for a, b in zip(new, old, strict=True):
                a[: self.n_tree] = b[: self.n_tree]
        self.arrays = new

    def split(self, ids: np.ndarray) -> None:
        """Split the leaves ``ids`` (sorted, distinct) into 2, 4 or 8 classified children each."""
        need = self.n_tree + 9 * ids.size
        if need > self.arrays[0].size:
            self._alloc(max(need, 2 * self.arrays[0].size))
        g = self.g
        lvl, lvt, ta, tb, te, tchild, nch, tcls, tlo, thi = self.arrays
        self.n_tree = _split_leaves(
            ids,
            self.n_tree,
            self.nc,
            g.nx,
            g.ny,
            g.ntheta,
            self.cls0,
            self.root,
            self.glo,
            self.ghi,
            lvl,
            lvt,
            ta,
            tb,
            te,
            tchild,
            nch,
            tcls,
            tlo,
            thi,
            self.L,
            g.x_lo,
            g.y_lo,
            g.cell_mm,
            math.radians(g.theta_lo_deg),
            math.radians(g.cell_deg),
            *self.classify_args,
            *self.height_args,
        )

    def children(self, ids: np.ndarray) -> np.ndarray:
        """Node ids of the children of each split node ``ids``."""
        tchild, nch = self.arrays[5], self.arrays[6]
        t = np.where(ids < self.nc, self.root[np.minimum(ids, self.nc - 1)], ids - self.nc)
        first, count = tchild[t], nch[t]
        if ids.size == 0:
            return ids
        return self.nc + np.concatenate([np.arange(f, f + c) for f, c in zip(first, count, strict=True)])

    def leaf_at(self, q) -> int:
        """The leaf holding the configuration ``q`` (x mm, y mm, theta deg)."""
        g = self.g
        i, j, k = g.cell_of(*q)
        dth = ((q[2] - (g.theta_lo_deg + k * g.cell_deg)) + g.period_deg / 2) % g.period_deg - g.period_deg / 2
        fa, fb, fe = (q[0] - g.x_lo) / g.cell_mm, (q[1] - g.y_lo) / g.cell_mm, k + 0.5 + dth / g.cell_deg
        lvl, lvt, ta, tb, te, tchild, nch = self.arrays[:7]
        cell = (i * g.ny + j) * g.ntheta + k
        return int(_leaf_of(fa, fb, fe, cell, self.nc, self.root, lvl, lvt, tchild, nch, ta, tb, te))

    def search(self, seed: int, *, use_hi: bool, free_only: bool, want_parents: bool, guided: bool = False):
        """:func:`cspace._energy_kernels._leaf_minimax` from the leaf ``seed``."""
        g = self.g
        lvl, lvt, ta, tb, te, tchild, nch, tcls, tlo, thi = self.arrays
        return _leaf_minimax(
            np.array([seed], dtype=np.int64),
            np.array([-np.inf]),
            use_hi,
            free_only,
            guided,
            want_parents,
            self.S,
            self.L,
            g.nx,
            g.ny,
            g.ntheta,
            self.cls0,
            self.root,
            self.glo,
            self.ghi,
            lvl,
            lvt,
            ta,
            tb,
            te,
            tchild,
            nch,
            tcls,
            tlo,
            thi,
            self.n_tree,
        )

    def unsure_chain(self, seed: int, level: float):
        """:func:`cspace._energy_kernels._fewest_unsure` from the leaf ``seed``: (count, chain of ids)."""
        g = self.g
        lvl, lvt, ta, tb, te, tchild, nch, tcls, tlo, thi = self.arrays
        count, end, parents = _fewest_unsure(
            np.int64(seed),
            float(level),
            self.S,
            self.L,
            g.nx,
            g.ny,
            g.ntheta,
            self.cls0,
            self.root,
            self.glo,
            self.ghi,
            lvl,
            lvt,
            ta,
            tb,
            te,
            tchild,
            nch,
            tcls,
            tlo,
            thi,
            self.n_tree,
        )
        if count < 0:
            return -1, np.zeros(0, dtype=np.int64)
        chain = [int(end)]
        while parents[chain[-1]] >= 0:
            chain.append(int(parents[chain[-1]]))
        return int(count), np.array(chain[::-1], dtype=np.int64)

    def meeting(self, box: np.ndarray) -> np.ndarray:
        """Ids of the leaves whose closed boxes meet ``box`` (finest units, rows lo and hi; theta periodic)."""
        g = self.g
        lvl, lvt, ta, tb, te, tchild, nch = self.arrays[:7]
        (a0, b0, e0), (a1, b1, e1) = (int(v) for v in box[0]), (int(v) for v in box[1])
        out = np.empty(4096, dtype=np.int64)
        stack = np.empty(16 * (2 * self.L + 2), dtype=np.int64)
        args = (self.S, self.L, g.nx, g.ny, g.ntheta, self.root, lvl, lvt, ta, tb, te, tchild, nch, self.nc)
        m = _leaves_meeting(a0, a1, b0, b1, e0, e1, *args, out, stack)
        if m > out.size:
            out = np.empty(m, dtype=np.int64)
            m = _leaves_meeting(a0, a1, b0, b1, e0, e1, *args, out, stack)
        return np.unique(out[:m])

    def of(self, ids: np.ndarray):
        """Class, least height, largest height and level of each node ``ids``.

        The level is the lesser of the x-y and the theta levels: below ``max_level`` the node can be split.
        """
        lvl, lvt, _, _, _, _, _, tcls, tlo, thi = self.arrays
        grid = ids < self.nc
        t = np.where(grid, 0, ids - self.nc)
        g = np.where(grid, ids, 0)
        return (
            np.where(grid, self.cls0[g], tcls[t]),
            np.where(grid, self.glo[g], tlo[t]),
            np.where(grid, self.ghi[g], thi[t]),
            np.where(grid, 0, np.minimum(lvl[t], lvt[t])),
        )

    def centres(self, ids: np.ndarray) -> np.ndarray:
        """Box centres of the nodes ``ids`` in finest units, shape (n, 3)."""
        g, S = self.g, self.S
        lvl, lvt, ta, tb, te = self.arrays[:5]
        grid = ids < self.nc
        t = np.where(grid, 0, ids - self.nc)
        c = np.where(grid, ids, 0)
        sx = np.where(grid, S, np.left_shift(1, self.L - lvl[t]))
        st = np.where(grid, S, np.left_shift(1, self.L - lvt[t]))
        a = np.where(grid, c // (g.ntheta * g.ny), ta[t])
        b = np.where(grid, (c // g.ntheta) % g.ny, tb[t])
        e = np.where(grid, c % g.ntheta, te[t])
        return np.column_stack([(a + 0.5) * sx, (b + 0.5) * sx, (e + 0.5) * st])

    def box(self, v: int) -> np.ndarray:
        """Closed box of node ``v``, finest units: rows (lo, hi) for a, b, e."""
        S, g = self.S, self.g
        if v < self.nc:
            i, j, k = v // (g.ntheta * g.ny), (v // g.ntheta) % g.ny, v % g.ntheta
            s = np.array([S, S, S])
            lo = np.array([i, j, k]) * s
        else:
            lvl, lvt, ta, tb, te = self.arrays[:5]
            n = v - self.nc
            sx, st = 1 << (self.L - int(lvl[n])), 1 << (self.L - int(lvt[n]))
            s = np.array([sx, sx, st])
            lo = np.array([ta[n], tb[n], te[n]]) * s
        return np.stack([lo, lo + s]).astype(float)

    def path_of(self, chain: list[int], q) -> np.ndarray:
        """Configurations from ``q`` through the closed boxes of ``chain`` (x mm, y mm, theta deg).

        A point shared by consecutive boxes, then the next box's centre: each segment lies inside one
        box, a box being convex.
        """
        g, S = self.g, self.S
        period = g.ntheta * S

        def to_conf(p):
            return (
                g.x_lo + p[0] / S * g.cell_mm,
                g.y_lo + p[1] / S * g.cell_mm,
                g.theta_lo_deg + (p[2] / S - 0.5) * g.cell_deg,
            )

        first = self.box(chain[0])
        # q's unwrapped theta coordinate inside the first box.
        eq = (q[2] - g.theta_lo_deg) / g.cell_deg + 0.5
        eq = eq * S
        eq += period * round((first[:, 2].mean() - eq) / period)
        offset = q[2] - (g.theta_lo_deg + (eq / S - 0.5) * g.cell_deg)
        points = [tuple(float(v) for v in q)]
        prev = first
        for v in chain[1:]:
            b = self.box(v)
            m = round((prev[:, 2].mean() - b[:, 2].mean()) / period)
            m = next(
                m + t
                for t in (0, -1, 1)
                if prev[0, 2] <= b[1, 2] + (m + t) * period and b[0, 2] + (m + t) * period <= prev[1, 2]
            )
            b[:, 2] += period * m
            shared = 0.5 * (np.maximum(prev[0], b[0]) + np.minimum(prev[1], b[1]))
            points.append(to_conf(shared))
            points.append(to_conf(b.mean(axis=0)))
            prev = b
        if len(chain) == 1:
            points.append(to_conf(first.mean(axis=0)))
        out = np.array(points, dtype=float)
        out[1:, 2] += offset
        return out


def _rim(tree: _Tree, ids: np.ndarray, value: float, use_hi: bool, gap: float, target: float, max_level: int):
    """The leaves of a search's settled ``ids`` that decide its bottleneck ``value`` (mm).

    Those whose cost (largest height with ``use_hi``, else least) lies within ``eta`` of ``value``
    (half the height range of the bottleneck's own leaves, at most a quarter of ``gap``, at least half
    the ``target``): first the MIXED ones whose height range is at least an eighth of the target, then
    any such, then the finer MIXED ones, then any.
    """
    cls, lo, hi, lvl = tree.of(ids)
    cost = hi if use_hi else lo
    at = cost >= value - 1e-12
    extent = float((hi - lo)[at].max()) if at.any() else gap
    eta = max(target / 2, min(gap / 4, extent / 2))
    rim = (cost >= value - eta) & (lvl < max_level) & (cls != BLOCKED)
    # Leaves already finer than an eighth of the target raise the bound by less; split them last.
    coarse = rim & (hi - lo >= target / 8)
    for chosen in (coarse & (cls == MIXED), coarse, rim & (cls == MIXED), rim):
        if chosen.any():
            return ids[chosen]
    return ids[:0]


def _near(tree: _Tree, ids: np.ndarray, chain: list[int], value: float, gap: float, target: float) -> np.ndarray:
    """The leaves ``ids`` within two grid cells (x, y and theta, theta periodic) of a bottleneck of ``chain``.

    The bottlenecks are the chain's leaves whose least height is within ``eta`` of ``value`` (as in
    :func:`_rim`): where the lowest possibly-free passage crosses. Leaves elsewhere at the same height
    (a basin's walls) are bypassed by lower chains, so splitting them would not raise the bound.
    """
    if ids.size == 0:
        return ids
    c = np.array(chain, dtype=np.int64)
    _, lo, hi, _ = tree.of(c)
    eta = max(target / 2, min(gap / 4, float((hi - lo).max()) / 2))
    necks = c[lo >= value - eta]
    if necks.size == 0:
        return ids
    centre = tree.centres(ids)
    period = tree.g.ntheta * tree.S
    keep = np.zeros(ids.size, dtype=bool)
    for p in tree.centres(necks):
        d = np.abs(centre - p)
        d[:, 2] = np.minimum(d[:, 2], period - d[:, 2])
        keep |= np.all(d <= 2 * tree.S, axis=1)
    return ids[keep]


def _beyond(tree: _Tree, chain: list[int], value: float, gap: float, target: float, max_level: int) -> np.ndarray:
    """The MIXED leaves within two grid cells of a bottleneck of ``chain`` whose least height is just above ``value``.

    The lower search stops at ``value``, so it never settles them; but once the bottleneck is split
    the next chain crosses beside it, through them (the passage's neighbouring angle cells, the other
    side of the finger). Bottlenecks and ``eta`` as in :func:`_near`; the leaves' least heights lie in
    ``[value, value + eta)``, and those finer than an eighth of the target are left to later rounds.
    """
    c = np.array(chain, dtype=np.int64)
    _, lo, hi, _ = tree.of(c)
    eta = max(target / 2, min(gap / 4, float((hi - lo).max()) / 2))
    necks = c[lo >= value - eta]
    found = [np.zeros(0, dtype=np.int64)]
    for v in necks[:64]:
        box = tree.box(int(v))
        box[0] -= 2 * tree.S
        box[1] += 2 * tree.S
        found.append(tree.meeting(box))
    ids = np.unique(np.concatenate(found))
    if ids.size == 0:
        return ids
    cls, lo, hi, lvl = tree.of(ids)
    keep = (cls == MIXED) & (lvl < max_level) & (lo >= value) & (lo < value + eta) & (hi - lo >= target / 8)
    return ids[keep]


def refine_height_bounds(
    classes: np.ndarray,
    grid: GridSpec,
    part: tuple,
    down,
    com,
    q,
    limits: EnergyLimits | None = None,
    *,
    upper: float = math.inf,
    progress=None,
) -> RefinedBounds:
    """Bounds on the least, over escape paths from ``q``, of the highest centre-of-mass height, refined.

    The cells that decide either bound are split (2 x 2 x 2, 2 x 2 x 1 or 1 x 1 x 2 children by each
    axis's share of the leaf's uncertainty, :func:`cspace._energy_kernels._split_kind`; each classified
    at its own bound by :func:`cspace._energy_kernels._classify_leaf`, its heights bounded exactly over
    its box) until the bounds on the
    climb above ``h(q)`` are within ``limits.target`` or a limit stops it. Each round:

    1. **lower**: the least, over chains of leaves that are not BLOCKED (closed boxes meeting: full
       connectivity across levels and the theta seam) from q's leaf to the window's x/y border, of the
       chain's highest least-height (best first on the bottleneck);
    2. **upper**: the same over FREE leaves from q's leaf (when it is FREE), each at its largest height;
       the chain is an escape path;
    3. the leaves that decide, which are split: for the lower bound the MIXED leaves the lower search
       settled (their chain from q stays at or below the bound) whose least height lies within ``eta``
       of it (:func:`_rim`), near the bottleneck leaves of its chain (:func:`_near`: where the lowest
       possibly-free passage crosses), and the MIXED leaves beside those bottlenecks whose least height
       is just above the bound (:func:`_beyond`: the search never settles them, the next chain crosses
       there); for the upper bound the unsure leaves (MIXED, or reaching
       above the level) of the chain below a level between the bounds with the fewest unsure leaves
       weighted by size (:func:`cspace._energy_kernels._fewest_unsure`), and their MIXED children once
       more; and q's leaf while it is MIXED.

    Soundness does not depend on these choices: the lower bound holds for any cover of the window by
    closed boxes whose classes are certified, and the upper bound's chain is a free path on any cover
    (:mod:`verify.kinds.polygon.energy` argues both). A FREE parent's children are FREE; every other
    child is classified at its own bound by both certified enclosures of its clearance.

    Parameters
    ----------
    classes : ndarray of int8, shape ``grid.shape``
        The grid's certified classes (FREE, MIXED, BLOCKED) of the rigid part on the whole window.
    grid : GridSpec
        A theta-periodic grid; its x/y border stands for Q_dist.
    part : tuple
        ``(centres, radii, polys, edges, part_radius, extra)`` of :func:`cspace.clearance.classifier_inputs`.
    down, com : tuple of float
        Gravity direction and the centre of mass in the object's frame (mm).
    q : tuple of float
        The start (q_obj), ``(x mm, y mm, theta deg)``: exactly free.
    limits : EnergyLimits, optional
        Default ``EnergyLimits()``.
    upper : float
        An upper bound known already (mm, absolute): the result's upper bound is never above it (its
        path is then None unless the refinement finds a better one).
    progress : callable, optional
        Called after each round as ``progress(rounds, climb_lo_mm, climb_hi_mm, split_cells)``: the
        bounds so far on the climb above ``h(q)`` (mm) and the tree's size, for a status line.

    Returns
    -------
    RefinedBounds
    """
    start = time.perf_counter()
    limits = limits or EnergyLimits()
    if classes.shape != grid.shape or not grid.periodic:
        raise ValueError(f"classes must have the periodic grid's shape {grid.shape}, got {classes.shape}")
    tree = _Tree(classes, grid, part, down, com, limits.max_level)
    h_q = float(com_height([q], down, com)[0])
    lower, best_upper, path, upper_cells = -math.inf, upper, None, 0
    extent = grid.cell_mm * 2 + math.hypot(float(com[0]), float(com[1])) * math.radians(grid.cell_deg)
    rounds, limited_by, reached = 0, "", False
    raise_by = 0.0
    while True:
        q_leaf = tree.leaf_at(q)
        q_cls, _, _, q_lvl = (int(a[0]) for a in tree.of(np.array([q_leaf])))
        # 1. The lower bound: possibly free leaves at their least heights.
        v_lo, end_lo, parents_lo, popped, n_popped, _ = tree.search(
            q_leaf, use_hi=False, free_only=False, want_parents=True
        )
        lower = max(lower, v_lo)
        if math.isinf(v_lo):
            best_upper, path, upper_cells = math.inf, None, 0
            reached = True
            break
        climb_lo = max(lower, h_q) - h_q
        target = limits.target(climb_lo)
        # 2. The upper bound: a chain below ``level`` with the fewest unsure leaves (MIXED, or FREE reaching
        # above it); none unsure: a chain of FREE leaves, and the least such chain is the upper bound.
        climb_hi = max(best_upper, h_q) - h_q
        level = h_q + climb_lo + max(target / 2, (min(climb_hi, climb_lo + extent) - climb_lo) / 2) + raise_by
        count, chain_ids = tree.unsure_chain(q_leaf, level)
        if count == 0 or rounds == 0:
            v_hi, end, parents, _, _, _ = tree.search(q_leaf, use_hi=True, free_only=True, want_parents=True)
            if v_hi < best_upper:
                chain = [int(end)]
                while parents[chain[-1]] >= 0:
                    chain.append(int(parents[chain[-1]]))
                chain.reverse()
                best_upper, path, upper_cells = float(v_hi), tree.path_of(chain, q), len(chain)
            climb_hi = max(best_upper, h_q) - h_q
        if climb_hi - climb_lo <= target:
            reached = True
            break
        if time.perf_counter() - start > limits.seconds:
            limited_by = "time limit"
            break
        # 3. The leaves that decide: the lower bound's rim, the unsure leaves of the upper's chain, q's leaf.
        gap = climb_hi - climb_lo if math.isfinite(climb_hi) else extent
        lo_chain = [int(end_lo)]
        while parents_lo[lo_chain[-1]] >= 0:
            lo_chain.append(int(parents_lo[lo_chain[-1]]))
        rim = _rim(tree, popped[:n_popped], v_lo, False, gap, target, limits.max_level)
        pick = _near(tree, rim, lo_chain, v_lo, gap, target)
        if pick.size == 0:  # the passage's leaves are at the finest level: the rest of the rim
            pick = rim
        pick = np.concatenate([pick, _beyond(tree, lo_chain, v_lo, gap, target, limits.max_level)])
        deep = np.zeros(0, dtype=np.int64)
        if count > 0:
            c_cls, _, c_hi, c_lvl = tree.of(chain_ids)
            unsure = (c_cls != FREE) | (c_hi >= level)
            split_ok = unsure & (c_lvl < limits.max_level)
            deep = chain_ids[split_ok]
            pick = np.concatenate([pick, deep])
            # Unsure leaves at the finest level block this chain: aim higher next round.
            raise_by = 2 * raise_by + target / 4 if split_ok.sum() < unsure.sum() else 0.0
        else:
            raise_by = 0.0
        if q_cls == MIXED and q_lvl < limits.max_level:
            pick = np.append(pick, q_leaf)
        pick = np.unique(pick)
        if pick.size == 0:
            limited_by = "resolution"
            break
        if tree.n_tree + 9 * pick.size > limits.max_cells:
            limited_by = "cell budget"
            break
        tree.split(pick)
        # The upper chain's MIXED children at once again (the passage's cells go down several levels).
        if deep.size:
            again = np.unique(tree.children(deep))
            cls, _, _, lvl = tree.of(again)
            again = again[(cls == MIXED) & (lvl < limits.max_level)]
            if again.size and tree.n_tree + 9 * again.size <= limits.max_cells:
                tree.split(again)
        rounds += 1
        if progress is not None:
            progress(rounds, max(lower, h_q) - h_q, max(best_upper, h_q) - h_q, tree.n_tree)
    deep_xy = int(tree.arrays[0][: tree.n_tree].max()) if tree.n_tree else 0
    deep_t = int(tree.arrays[1][: tree.n_tree].max()) if tree.n_tree else 0
    deepest = max(deep_xy, deep_t)
    return RefinedBounds(
        lower=float(max(lower, h_q)) if math.isfinite(lower) else math.inf,
        upper=float(best_upper),
        path=path,
        upper_cells=upper_cells,
        rounds=rounds,
        split_cells=tree.n_tree,
        deepest=deepest,
        finest_cell_mm=grid.cell_mm / 2**deep_xy,
        finest_cell_deg=grid.cell_deg / 2**deep_t,
        reached_tolerance=reached,
        limited_by=limited_by,
        seconds=time.perf_counter() - start,
    )
