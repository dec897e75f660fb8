"""The paper's rhombic four-bar loop over (x, y, theta, phi), and its certified cell classes.

Geometry (Figs. 11-14 of the paper)
-----------------------------------
Four rigid links of length ``a`` (mm) between joint centres form a rhombus; each
link is a capsule, the segment between its joint centres inflated by ``t``
(thickness ``2t``). A configuration is ``q = (x, y, theta, phi)``: the rhombus's
centre (mm), its orientation (degrees) and the joint angle ``phi`` (degrees),
the interior angle at the two joints on the loop's own x-axis. In the loop's
frame the joint centres (the vertices of the *centre polygon*) are::

    v0 = (hx, 0),  v1 = (0, hy),  v2 = (-hx, 0),  v3 = (0, -hy),
    hx = a cos(phi/2),  hy = a sin(phi/2),

counter-clockwise, and in the world ``V_k = (x, y) + R(theta) v_k``. (The code
takes ``|cos|`` and ``|sin|``: the same for phi in [0, 180]; outside, it is the same
loop as at ``-phi`` or ``360 - phi``, so a local search may leave the range.) The link
from ``v0`` to ``v1`` makes the angle ``alpha = phi/2`` with the x-axis: the
paper's stretched state (Eq. 44) is ``(0, 0, 0, 2 alpha)``.

Every non-degenerate configuration of the four labelled links is such a
rhombus with ``0 < phi < 180`` degrees (an equilateral quadrilateral whose
opposite joints differ is a rhombus; the other branch, opposite joints
coinciding, has no inside). Turning by 180 degrees maps ``v_k`` to
``v_{k+2}``: the same links and the same closed centre polygon, so clearance
and winding numbers are 180-degree periodic in theta (the period used here).

Clearance
---------
For a finger of centre ``p`` and radius ``r``, ``g(q) = min_k dist(p, V_k V_{k+1})``
is the distance from ``p`` to the centre polygon and ``g(q) - t - r`` the
clearance: negative exactly when a link overlaps the disc; touching is free.
The loop's clearance is the smallest over its fingers.

Certified bound
---------------
Over a cell with half-sizes ``h`` (x and y, mm), ``h_theta`` and ``h_phi``
(radians) around its centre ``(x0, y0, theta0, phi0)``, every joint centre
moves at most

    ``|V_k(q) - V_k(q0)| <= sqrt(2) h + arm h_theta + (a/2) h_phi``,

``arm = max(hx, hy)`` at ``phi0``: write the change as a translation (at most
the half diagonal ``sqrt(2) h``), a turn at ``phi0`` (``|R(theta) - R(theta0)| v``
is a chord, ``2 |v| sin(|dtheta|/2) <= |v| |dtheta|``) and a change of
``phi`` at ``theta`` (``|d v_k / d phi| = (a/2) sin(phi/2)`` or ``(a/2) cos(phi/2)``,
at most ``a/2``). When both joint centres of a segment move at most ``m``, each
of its points (a convex combination) moves at most ``m``, so the distance from
a fixed point to the segment, hence ``g`` and every clearance, changes at most
``m``. Seen from the loop instead, the finger centre ``R(-theta)(p - (x, y))``
turns on a circle of radius ``u = |p - (x0, y0)|`` (first turn at ``(x0, y0)``,
then translate): the turn's share is also at most ``u h_theta``. Per finger

    ``b = sqrt(2) h + min(arm, u) h_theta + (a/2) h_phi + 1e-7 mm``

bounds ``|g(q) - g(q0)|`` over the cell (1e-7 mm covers floating-point
rounding). A cell is rigid FREE when every finger's centre clearance exceeds
its ``b``, BLOCKED when one is below ``-b``, MIXED otherwise; likewise soft with
the soft radii (FREE = 2, MIXED = 1, BLOCKED = 0 as in :mod:`cspace.clearance`).

Surrounding
-----------
The loop surrounds a finger when the winding number of the centre polygon
about the finger's centre is nonzero (for the counter-clockwise rhombus: 1,
the centre lies inside). The winding number changes along a motion only where
the polygon passes through the point, i.e. where ``g = 0``. When ``g(q0) > b``,
``g > 0`` throughout the cell (which is connected), so the winding number is
the same everywhere in it as at its centre: evaluating it at the centre is
sound. Such a cell surely surrounds (or surely misses) that finger; the cells
with ``g(q0) <= b`` are UNCERTAIN. These have rigid clearance at most
``b - t - r`` at the centre, so they are BLOCKED whenever ``2 b < t + r``
(every cell of a 1 mm x 1 degree grid of the paper's loop): the uncertainty
never survives where it could matter.

Window
------
A configuration where the loop surrounds a finger of rigid radius ``r``
without touching it has the finger centre ``p`` inside the rhombus with the
disc of radius ``t + r`` about it inside too, so ``p + (t + r) e`` is in the
rhombus for the unit vector ``e`` from the rhombus centre ``c`` towards ``p``;
every point of the rhombus is within ``max(hx, hy) <= a`` of ``c``, hence
``|p - c| <= a - t - r``. The grid's x/y window is the bounding box of the
intersection of the discs of radius ``a - t - r_f`` about the finger centres:
it holds every such configuration, and when that intersection is empty there
is none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from conditions.interval import check_length
from cspace import _loop_kernels
from cspace.clearance import BLOCKED, FREE, MIXED
from cspace.grid import GridTooLargeError
from cspace.hands import finger_arrays
from cspace.tolerances import CELL_COUNT_SLACK, DEFAULT_MEMORY_BUDGET_GB, FLOAT_ALLOWANCE_MM, LOOP_WINDOW_SLACK

__all__ = [
    "FourBarLoop",
    "LoopGrid",
    "make_loop_grid",
    "loop_window",
    "vertices",
    "loop_values",
    "loop_value_function",
    "best_cell_centres",
    "relevant_cells",
    "classify_loop",
    "classify_loop_boxes",
    "box_bound",
    "rigid_class",
    "soft_class",
    "surround_class",
    "FREE",
    "MIXED",
    "BLOCKED",
    "SURE",
    "UNCERTAIN",
    "THETA_PERIOD_DEG",
    "LOOP_BYTES_PER_CELL",
]

SURE, UNCERTAIN = _loop_kernels.SURE, _loop_kernels.UNCERTAIN

#: Theta period of the rhombus, degrees (turning by 180 degrees maps the loop onto itself).
THETA_PERIOD_DEG = 180.0

#: Bytes held per cell: the int8 code array and the boolean masks and labels derived from it.
LOOP_BYTES_PER_CELL = 8

#: Cells per axis of the blocks (then sub-blocks) that the kernel tries to decide whole.
_BLOCK, _SUB = 6, 2


@dataclass(frozen=True)
class FourBarLoop:
    """The rhombic four-bar loop (Fig. 11): four links of length ``a``, thickness ``2t`` (mm).

    Parameters
    ----------
    a : float
        Link length between joint centres, mm (> 0).
    t : float
        Half the link thickness, mm (>= 0).

    Raises
    ------
    ValueError
        Naming the parameter, when ``a`` is not finite and > 0 or ``t`` not finite and >= 0.
    """

    a: float
    t: float

    def __post_init__(self):
        object.__setattr__(self, "a", check_length("a", self.a))
        object.__setattr__(self, "t", check_length("t", self.t, allow_zero=True))


def vertices(loop: FourBarLoop, config) -> np.ndarray:
    """Joint centres ``V_0 .. V_3`` (mm, shape ``(4, 2)``) at ``config = (x mm, y mm, theta deg, phi deg)``.

    >>> vertices(FourBarLoop(10.0, 1.0), (0, 0, 0, 90)).round(4).tolist()
    [[7.0711, 0.0], [0.0, 7.0711], [-7.0711, 0.0], [0.0, -7.0711]]
    """
    x, y, th, ph = (float(v) for v in config)
    hx, hy = loop.a * abs(math.cos(math.radians(ph) / 2)), loop.a * abs(math.sin(math.radians(ph) / 2))
    c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
    body = np.array([[hx, 0.0], [0.0, hy], [-hx, 0.0], [0.0, -hy]])
    return body @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def loop_values(loop: FourBarLoop, centres, r_rigid, r_soft, configs) -> np.ndarray:
    """Exact values at configurations ``configs``, shape ``(n, 4)``: x mm, y mm, theta deg, phi deg.

    Returns
    -------
    ndarray, shape (n, 3)
        Column 0: rigid clearance (mm), the smallest over the fingers of the
        distance from the finger centre to the centre polygon minus ``t + r_rigid``;
        column 1: the same with ``r_soft``; column 2: 1.0 when the loop
        surrounds every finger (winding number 1 about each centre), else 0.0.
    """
    centres, r_rigid, r_soft = finger_arrays(centres, r_rigid, r_rigid if r_soft is None else r_soft)
    q = np.array(configs, dtype=np.float64).reshape(-1, 4)
    if not np.all(np.isfinite(q)):
        raise ValueError("configurations (x mm, y mm, theta deg, phi deg) must be finite")
    q[:, 2:] = np.radians(q[:, 2:])
    out = np.empty((q.shape[0], 3))
    _loop_kernels.exact_points(q, loop.a, loop.t, centres, r_rigid, r_soft, out)
    return out


def loop_value_function(loop: FourBarLoop, centres, r_rigid, r_soft):
    """A fast exact value of one configuration, for local searches (many calls, one configuration each).

    The fingers are checked once (:func:`cspace.hands.finger_arrays`); the returned function takes
    ``config = (x mm, y mm, theta deg, phi deg)`` and returns ``(rigid_mm, soft_mm, surrounds)`` as a
    row of :func:`loop_values` would (``surrounds`` 1.0 or 0.0), without launching a parallel kernel.
    """
    centres, r_rigid, r_soft = finger_arrays(centres, r_rigid, r_rigid if r_soft is None else r_soft)
    a, t = loop.a, loop.t

    def value(config) -> tuple[float, float, float]:
        return _loop_kernels.exact_one(
            config[0], config[1], math.radians(config[2]), math.radians(config[3]), a, t, centres, r_rigid, r_soft
        )

    return value


def best_cell_centres(loop: FourBarLoop, centres, r_rigid, r_soft, grid: LoopGrid, code: np.ndarray):
    """The relevant cell centres of largest exact rigid and of largest exact soft clearance, surrounding.

    Parameters
    ----------
    loop : FourBarLoop
    centres, r_rigid, r_soft : array_like
        Finger centres (shape ``(n, 2)``) and radii (shape ``(n,)``), mm.
    grid : LoopGrid
    code : ndarray of int8, shape ``grid.shape``
        The cells' codes (:func:`classify_loop`); only cells of nonzero code are read.

    Returns
    -------
    ((rigid_mm, rigid_config), (soft_mm, soft_config))
        For the rigid and the soft radii: the largest exact clearance (mm) at the centre of a relevant
        cell where the loop surrounds every finger, and that centre ``(x mm, y mm, theta deg, phi deg)``
        as an array; ``(-inf, None)`` when no such centre exists.
    """
    centres, r_rigid, r_soft = finger_arrays(centres, r_rigid, r_rigid if r_soft is None else r_soft)
    best_val = np.empty((grid.nx, 2))
    best_idx = np.empty((grid.nx, 2), dtype=np.int64)
    _loop_kernels.best_centres(
        code,
        grid.xs,
        grid.ys,
        np.radians(grid.thetas_deg),
        np.radians(grid.phis_deg),
        loop.a,
        loop.t,
        centres,
        r_rigid,
        r_soft,
        best_val,
        best_idx,
    )
    out: list[tuple[float, np.ndarray | None]] = []
    for col in (0, 1):
        i = int(np.argmax(best_val[:, col]))
        if best_idx[i, col] < 0:
            out.append((-math.inf, None))
            continue
        j, k, m = np.unravel_index(best_idx[i, col], grid.shape[1:])
        out.append((float(best_val[i, col]), np.array(grid.cell_centre(i, j, k, m))))
    return out[0], out[1]


def relevant_cells(code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cells of nonzero code (:func:`classify_loop`): their indices and codes, in C order.

    Returns
    -------
    idx : ndarray of int32, shape (n, 4)
        Cell indices ``(i, j, k, m)`` along x, y, theta and phi.
    codes : ndarray of int8, shape (n,)
        Their codes.
    """
    counts = np.empty(code.shape[0], dtype=np.int64)
    _loop_kernels._count_relevant(code, counts)
    starts = np.zeros(code.shape[0], dtype=np.int64)
    starts[1:] = np.cumsum(counts)[:-1]
    total = int(counts.sum())
    idx = np.empty((total, 4), dtype=np.int32)
    codes = np.empty(total, dtype=np.int8)
    _loop_kernels._fill_relevant(code, starts, idx, codes)
    return idx, codes


def box_bound(loop: FourBarLoop, config, half_mm: float, half_theta_deg: float, half_phi_deg: float, finger) -> float:
    """The kernel's bound (mm) on the change of a finger's clearance over a box; see the module docstring.

    Parameters
    ----------
    config : tuple of float
        Box centre ``(x mm, y mm, theta deg, phi deg)``.
    half_mm, half_theta_deg, half_phi_deg : float
        Half-sizes of the box in x and y (mm), theta and phi (degrees).
    finger : tuple of float
        The finger centre, mm.
    """
    x, y, _, ph = config
    arm = loop.a * max(math.cos(math.radians(ph) / 2), math.sin(math.radians(ph) / 2))
    u = math.hypot(finger[0] - x, finger[1] - y)
    return (
        math.sqrt(2.0) * half_mm
        + min(arm, u) * math.radians(half_theta_deg)
        + 0.5 * loop.a * math.radians(half_phi_deg)
        + FLOAT_ALLOWANCE_MM
    )


def loop_window(loop: FourBarLoop, centres, r_rigid):
    """The x/y window ``(x_lo, x_hi, y_lo, y_hi)`` (mm) holding every surrounding rigid-free configuration.

    The bounding box of the intersection of the discs of radius ``a - t - r_f``
    about the finger centres (module docstring), or ``None`` when it is empty.
    """
    centres, r_rigid = finger_arrays(centres, r_rigid)
    radii = loop.a - loop.t - r_rigid
    if np.any(radii <= 0):
        return None
    # The intersection is convex; its extreme point in an axis direction is a disc's own extreme point
    # or a corner where two circles cross, whichever lies in every disc.
    axes = np.array([(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)])
    candidates = [c + rad * e for c, rad in zip(centres, radii, strict=True) for e in axes]
    for (p, rp), (q, rq) in combinations(zip(centres, radii, strict=True), 2):
        dist = math.dist(p, q)
        if dist == 0 or dist > rp + rq or dist < abs(rp - rq):
            continue
        along = (rp * rp - rq * rq + dist * dist) / (2 * dist)
        across = math.sqrt(max(0.0, rp * rp - along * along))
        e = (q - p) / dist
        n = np.array([-e[1], e[0]])
        candidates += [p + along * e + across * n, p + along * e - across * n]
    pts = np.array(candidates)
    tol = LOOP_WINDOW_SLACK * (1.0 + float(np.max(radii)))
    inside = np.all(
        np.hypot(pts[:, None, 0] - centres[None, :, 0], pts[:, None, 1] - centres[None, :, 1]) <= radii[None, :] + tol,
        axis=1,
    )
    if not np.any(inside):
        return None
    pts = pts[inside]
    return (
        float(pts[:, 0].min()) - tol,
        float(pts[:, 0].max()) + tol,
        float(pts[:, 1].min()) - tol,
        float(pts[:, 1].max()) + tol,
    )


@dataclass(frozen=True)
class LoopGrid:
    """A grid of cells over (x, y, theta, phi), ``cell_mm`` in x and y, degrees in theta and phi.

    Cell centres: ``x_i = x_lo + (i + 1/2) cell_mm`` (likewise y),
    ``theta_k = k cell_theta_deg`` over the period of 180 degrees (periodic:
    cell ``ntheta - 1`` neighbours cell 0), ``phi_l = (l + 1/2) cell_phi_deg``
    over ``[0, 180]`` degrees (not periodic). Arrays have shape ``(nx, ny, ntheta, nphi)``.
    """

    x_lo: float
    y_lo: float
    cell_mm: float
    nx: int
    ny: int
    cell_theta_deg: float
    ntheta: int
    cell_phi_deg: float
    nphi: int

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """``(nx, ny, ntheta, nphi)``."""
        return (self.nx, self.ny, self.ntheta, self.nphi)

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return self.nx * self.ny * self.ntheta * self.nphi

    @property
    def xs(self) -> np.ndarray:
        """Cell-centre x, mm, shape ``(nx,)``."""
        return self.x_lo + (np.arange(self.nx) + 0.5) * self.cell_mm

    @property
    def ys(self) -> np.ndarray:
        """Cell-centre y, mm, shape ``(ny,)``."""
        return self.y_lo + (np.arange(self.ny) + 0.5) * self.cell_mm

    @property
    def thetas_deg(self) -> np.ndarray:
        """Cell-centre theta, degrees, shape ``(ntheta,)``."""
        return np.arange(self.ntheta) * self.cell_theta_deg

    @property
    def phis_deg(self) -> np.ndarray:
        """Cell-centre phi, degrees, shape ``(nphi,)``."""
        return (np.arange(self.nphi) + 0.5) * self.cell_phi_deg

    def cell_centre(self, i: int, j: int, k: int, m: int) -> tuple[float, float, float, float]:
        """Centre of cell ``(i, j, k, m)`` as ``(x mm, y mm, theta deg, phi deg)``."""
        return (
            self.x_lo + (i + 0.5) * self.cell_mm,
            self.y_lo + (j + 0.5) * self.cell_mm,
            k * self.cell_theta_deg,
            (m + 0.5) * self.cell_phi_deg,
        )

    def to_dict(self) -> dict:
        """JSON form: shape, cell sizes, window, periods."""
        return {
            "shape": list(self.shape),
            "cells": self.n_cells,
            "cell_mm": self.cell_mm,
            "cell_theta_deg": self.cell_theta_deg,
            "cell_phi_deg": self.cell_phi_deg,
            "theta_period_deg": THETA_PERIOD_DEG,
            "phi_range_deg": [0.0, 180.0],
            "window_mm": [
                self.x_lo,
                self.y_lo,
                self.x_lo + self.nx * self.cell_mm,
                self.y_lo + self.ny * self.cell_mm,
            ],
        }


def make_loop_grid(
    window,
    *,
    cell_mm: float,
    cell_deg: float,
    cell_phi_deg: float | None = None,
    memory_budget_gb: float = DEFAULT_MEMORY_BUDGET_GB,
) -> LoopGrid:
    """A grid over ``window = (x_lo, x_hi, y_lo, y_hi)`` (mm), theta over 180 degrees and phi over [0, 180].

    ``cell_deg`` (theta) and ``cell_phi_deg`` (phi, default ``cell_deg``) are
    shrunk, never grown, so that whole numbers of cells span 180 degrees.

    Raises
    ------
    ValueError
        A cell size that is not finite and > 0.
    GridTooLargeError
        When the grid would take more than ``memory_budget_gb`` GB (``LOOP_BYTES_PER_CELL`` bytes a cell).
    """
    cell_phi_deg = cell_deg if cell_phi_deg is None else cell_phi_deg
    for name, v, unit in (
        ("resolution", cell_mm, "mm"),
        ("angle resolution", cell_deg, "degrees"),
        ("joint-angle resolution", cell_phi_deg, "degrees"),
        ("memory budget", memory_budget_gb, "GB"),
    ):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0 {unit}, got {v!r}")
    x0, x1, y0, y1 = window
    nx = max(1, math.ceil((x1 - x0) / cell_mm - CELL_COUNT_SLACK))
    ny = max(1, math.ceil((y1 - y0) / cell_mm - CELL_COUNT_SLACK))
    nt = max(1, math.ceil(THETA_PERIOD_DEG / cell_deg - CELL_COUNT_SLACK))
    npf = max(1, math.ceil(180.0 / cell_phi_deg - CELL_COUNT_SLACK))
    n = nx * ny * nt * npf
    need = n * LOOP_BYTES_PER_CELL
    if need > memory_budget_gb * 1e9:
        raise GridTooLargeError(
            f"loop grid of shape ({nx}, {ny}, {nt}, {npf}) = {n:,} cells would take about {need:,} bytes "
            f"({need / 1e9:.3g} GB), over the memory budget of {memory_budget_gb:g} GB; use coarser cells "
            "or raise the budget"
        )
    # Centre the cells on the window.
    cx = 0.5 * (x0 + x1) - 0.5 * nx * cell_mm
    cy = 0.5 * (y0 + y1) - 0.5 * ny * cell_mm
    return LoopGrid(float(cx), float(cy), float(cell_mm), nx, ny, THETA_PERIOD_DEG / nt, nt, 180.0 / npf, npf)


def classify_loop(loop: FourBarLoop, centres, r_rigid, r_soft, grid: LoopGrid) -> np.ndarray:
    """Certified code of every cell of ``grid``, shape ``(nx, ny, ntheta, nphi)``, int8.

    The code packs the rigid class, the soft class and the surrounding class
    (:func:`rigid_class`, :func:`soft_class`, :func:`surround_class`); 0 means
    irrelevant: rigid-BLOCKED, or surely not surrounding every finger.
    """
    centres, r_rigid, r_soft = finger_arrays(centres, r_rigid, r_rigid if r_soft is None else r_soft)
    out = np.empty(grid.shape, dtype=np.int8)
    _loop_kernels.classify_loop_grid(
        grid.xs,
        grid.ys,
        np.radians(grid.thetas_deg),
        np.radians(grid.phis_deg),
        grid.cell_mm,
        math.radians(grid.cell_theta_deg),
        math.radians(grid.cell_phi_deg),
        loop.a,
        loop.t,
        centres,
        r_rigid,
        r_soft,
        FLOAT_ALLOWANCE_MM,
        _BLOCK,
        _SUB,
        out,
    )
    return out


def classify_loop_boxes(
    loop: FourBarLoop,
    centres,
    r_rigid,
    r_soft,
    boxes,
    half_mm: float,
    half_theta_deg: float,
    half_phi_deg: float,
) -> np.ndarray:
    """Certified code of equal boxes centred at ``boxes`` (shape ``(n, 4)``: mm, mm, deg, deg).

    ``half_mm`` is the half-size in x and in y (mm); the angles' half-sizes are degrees.
    """
    centres, r_rigid, r_soft = finger_arrays(centres, r_rigid, r_rigid if r_soft is None else r_soft)
    b = np.array(boxes, dtype=np.float64).reshape(-1, 4)
    b[:, 2:] = np.radians(b[:, 2:])
    out = np.empty(b.shape[0], dtype=np.int8)
    _loop_kernels.classify_boxes(
        b,
        math.sqrt(2.0) * half_mm,
        math.radians(half_theta_deg),
        math.radians(half_phi_deg),
        loop.a,
        loop.t,
        centres,
        r_rigid,
        r_soft,
        FLOAT_ALLOWANCE_MM,
        out,
    )
    return out


def rigid_class(code) -> np.ndarray:
    """Rigid class (FREE / MIXED / BLOCKED) of codes from :func:`classify_loop`."""
    return np.asarray(code) & 3


def soft_class(code) -> np.ndarray:
    """Soft class (FREE / MIXED / BLOCKED) of codes; irrelevant cells (code 0) read BLOCKED."""
    return (np.asarray(code) >> 2) & 3


def surround_class(code) -> np.ndarray:
    """SURE (2), UNCERTAIN (1), or 0 for irrelevant cells (code 0)."""
    return np.asarray(code) >> 4
