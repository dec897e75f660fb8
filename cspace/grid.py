"""The discretized configuration space: an (x, y, theta) grid of cells around a hand.

Cells are boxes ``[x_i +- dx/2] x [y_j +- dy/2] x [theta_k +- dtheta/2]`` with
centres ``x_i = x_lo + (i + 1/2) dx``, ``y_j = y_lo + (j + 1/2) dy`` and
``theta_k = theta_lo + k dtheta`` (``make_grid`` shifts the cells so that q_obj is a centre);
theta is periodic with period ``360/k`` degrees for an
object with k-fold rotational symmetry (:func:`cspace.symmetry.rotational_symmetry`),
so cell ``ntheta - 1`` neighbours cell ``0``.

The x/y window is chosen so that on its border (the cells that stand for
``Q_dist``, "far enough") the object, rigid and soft, cannot touch any finger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cspace.errors import CagingError
from cspace.tolerances import CELL_COUNT_SLACK, DEFAULT_MEMORY_BUDGET_GB, THETA_ALIGNMENT

__all__ = [
    "GridSpec",
    "GridTooLargeError",
    "make_grid",
    "sub_window",
    "window_grid",
    "BYTES_PER_CELL",
    "ON_DEMAND_BYTES_PER_CELL",
]

#: Bytes a whole-grid check holds per cell at its peak: the int8 classes of both parts, a boolean mask
#: of q_obj's components (components are held as runs of cells along theta, not as label arrays:
#: :mod:`cspace.topology`); measured 3.2-4.0 (peak traced by ``tracemalloc``) on the cross, the T, U and
#: triangle at 0.25 mm / 0.5 degree (``benchmarks/bench_cost.py``).
BYTES_PER_CELL = 4
#: Bytes an on-demand check (:mod:`cspace.fill`) holds per cell of the grid: the soft part's classes
#: (int8; every cell with Eq. 10, else on demand), the rigid part's and one fill's marks over the rigid
#: window; measured 2.7-3.0 with Eq. 10 on the same shapes.
ON_DEMAND_BYTES_PER_CELL = 3


class GridTooLargeError(CagingError, MemoryError, ValueError):
    """A grid that would take more memory than the budget allows."""


@dataclass(frozen=True)
class GridSpec:
    """An (x, y, theta) grid.

    Attributes
    ----------
    x_lo, y_lo : float
        Lower corner of the x/y window, mm.
    cell_mm : float
        Cell size in x and y, mm.
    nx, ny, ntheta : int
        Numbers of cells; the grid arrays have shape ``(nx, ny, ntheta)``.
    cell_deg : float
        Cell size in theta, degrees (``period_deg / ntheta``).
    period_deg : float
        Period of theta, degrees (360 divided by the object's symmetry order).
    theta_lo_deg : float
        Centre of the first theta cell, degrees (``make_grid``: q_obj's angle modulo the cell size, so that
        q_obj is a cell centre).
    periodic : bool
        Whether the theta cells span the whole period, so that cell ``ntheta - 1``
        neighbours cell ``0``. A grid over a theta sub-range is not periodic.
    """

    x_lo: float
    y_lo: float
    cell_mm: float
    nx: int
    ny: int
    cell_deg: float
    ntheta: int
    period_deg: float
    theta_lo_deg: float = 0.0
    periodic: bool = True

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, ntheta)``."""
        return (self.nx, self.ny, self.ntheta)

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return self.nx * self.ny * self.ntheta

    @property
    def xs(self) -> np.ndarray:
        """Cell-centre x coordinates, mm, shape ``(nx,)``."""
        return self.x_lo + (np.arange(self.nx) + 0.5) * self.cell_mm

    @property
    def ys(self) -> np.ndarray:
        """Cell-centre y coordinates, mm, shape ``(ny,)``."""
        return self.y_lo + (np.arange(self.ny) + 0.5) * self.cell_mm

    @property
    def thetas_deg(self) -> np.ndarray:
        """Cell-centre angles, degrees, shape ``(ntheta,)``."""
        return self.theta_lo_deg + np.arange(self.ntheta) * self.cell_deg

    @property
    def cell_volume(self) -> float:
        """Volume of one cell, mm^2 x degrees."""
        return self.cell_mm * self.cell_mm * self.cell_deg

    def cell_of(self, x: float, y: float, theta_deg: float) -> tuple[int, int, int]:
        """Indices of the cell containing the configuration ``(x mm, y mm, theta deg)``.

        Raises ``ValueError`` when ``(x, y)`` lies outside the window.
        """
        i = math.floor((x - self.x_lo) / self.cell_mm)
        j = math.floor((y - self.y_lo) / self.cell_mm)
        if not (0 <= i < self.nx and 0 <= j < self.ny):
            raise ValueError(f"configuration ({x}, {y}) mm lies outside the grid window")
        if self.periodic:
            k = round(((theta_deg - self.theta_lo_deg) % self.period_deg) / self.cell_deg) % self.ntheta
        else:
            # The copy of the angle nearest the range's middle, then the same rounding as window_grid.
            middle = self.theta_lo_deg + 0.5 * (self.ntheta - 1) * self.cell_deg
            near = middle + (theta_deg - middle + self.period_deg / 2) % self.period_deg - self.period_deg / 2
            k = round(near / self.cell_deg) - round(self.theta_lo_deg / self.cell_deg)
            if not 0 <= k < self.ntheta:
                raise ValueError(f"configuration angle {theta_deg} degrees lies outside the grid's theta range")
        return i, j, k

    def cell_centre(self, i: int, j: int, k: int) -> tuple[float, float, float]:
        """Centre of cell ``(i, j, k)`` as ``(x mm, y mm, theta deg)``."""
        return (
            self.x_lo + (i + 0.5) * self.cell_mm,
            self.y_lo + (j + 0.5) * self.cell_mm,
            self.theta_lo_deg + k * self.cell_deg,
        )

    def window(self, i0: int, i1: int, j0: int, j1: int) -> GridSpec:
        """The sub-grid of cells ``i0 <= i < i1``, ``j0 <= j < j1`` (all of this grid's theta cells)."""
        if not (0 <= i0 < i1 <= self.nx and 0 <= j0 < j1 <= self.ny):
            raise ValueError(f"window [{i0}:{i1}, {j0}:{j1}] is not inside a grid of shape {self.shape}")
        return GridSpec(
            self.x_lo + i0 * self.cell_mm,
            self.y_lo + j0 * self.cell_mm,
            self.cell_mm,
            i1 - i0,
            j1 - j0,
            self.cell_deg,
            self.ntheta,
            self.period_deg,
            self.theta_lo_deg,
            self.periodic,
        )

    def to_dict(self) -> dict:
        """JSON form: shape, cell sizes, window and theta period."""
        return {
            "shape": list(self.shape),
            "cell_mm": self.cell_mm,
            "cell_deg": self.cell_deg,
            "theta_period_deg": self.period_deg,
            "theta_lo_deg": self.theta_lo_deg,
            "theta_periodic": self.periodic,
            "window_mm": [self.x_lo, self.y_lo, self.x_lo + self.nx * self.cell_mm, self.y_lo + self.ny * self.cell_mm],
        }


def make_grid(
    finger_centres: np.ndarray,
    finger_radii: np.ndarray,
    reach: float,
    pose_xy: tuple[float, float],
    *,
    cell_mm: float,
    cell_deg: float,
    period_deg: float = 360.0,
    extra_bound: float = 0.0,
    memory_budget_gb: float = DEFAULT_MEMORY_BUDGET_GB,
    pose_theta_deg: float = 0.0,
    bytes_per_cell: int = BYTES_PER_CELL,
    finger_boxes: np.ndarray | None = None,
) -> GridSpec:
    """Choose the x/y window and build the grid; refuse it if it exceeds the memory budget.

    Parameters
    ----------
    finger_centres : ndarray, shape (n, 2)
        Finger centres, mm.
    finger_radii : ndarray, shape (n,)
        The largest radius of each finger (its soft radius), mm.
    reach : float
        Largest distance of the object (soft part included) from its reference point, mm.
    pose_xy : tuple of float
        The object's position ``q_obj`` (mm); the window contains it.
    cell_mm, cell_deg : float
        Requested cell sizes (mm, degrees). ``cell_deg`` is shrunk (never
        grown) so that a whole number of cells spans the theta period.
    period_deg : float
        Theta period, degrees.
    extra_bound : float
        Added to the cell bound (mm): the polygonization error of a curved shape.
    memory_budget_gb : float
        Largest memory (GB, 1e9 bytes) the grid may take; see ``BYTES_PER_CELL``.
    pose_theta_deg : float
        The object's angle at ``q_obj``, degrees: the theta cells are shifted (by less than a cell) so
        that it is a cell centre.
    bytes_per_cell : int
        What the check will hold per cell (``BYTES_PER_CELL`` for a whole-grid check,
        ``ON_DEMAND_BYTES_PER_CELL`` for fills from q_obj), for the memory budget.
    finger_boxes : ndarray, shape (m, 4), optional
        Bounding boxes ``(x_min, y_min, x_max, y_max)`` (mm) of polygon fingers (pads included), kept
        ``reach`` plus the margin from the border like the discs.

    Notes
    -----
    The lower corner is moved down (by less than a cell) so that q_obj's ``(x, y)`` is a cell centre, and
    the first theta cell's centre is ``pose_theta_deg`` modulo the cell size.
    The window is the fingers' bounding box grown by ``reach + max radius +
    margin`` with a margin of two cells plus the cell's error bound, so that
    every border cell is surely free: there a finger is farther from the
    reference point than the object reaches.

    Raises
    ------
    GridTooLargeError
        Naming the grid shape and the bytes it would take.
    """
    if not (math.isfinite(cell_mm) and cell_mm > 0):
        raise ValueError(f"resolution must be finite and > 0 mm, got {cell_mm!r}")
    if not (math.isfinite(cell_deg) and cell_deg > 0):
        raise ValueError(f"angle resolution must be finite and > 0 degrees, got {cell_deg!r}")
    if not (math.isfinite(memory_budget_gb) and memory_budget_gb > 0):
        raise ValueError(f"memory budget must be finite and > 0 GB, got {memory_budget_gb!r}")
    ntheta = max(1, math.ceil(period_deg / cell_deg - CELL_COUNT_SLACK))
    dtheta = period_deg / ntheta
    lo, hi = _window_bounds(finger_centres, finger_radii, reach, pose_xy, cell_mm, dtheta, extra_bound, finger_boxes)
    # Python floats overflow to inf without a warning; 1e15 cells a side is far beyond any budget.
    counts = ((float(hi[0]) - float(lo[0])) / cell_mm, (float(hi[1]) - float(lo[1])) / cell_mm)
    if not all(math.isfinite(float(v)) for v in (*lo, *hi)) or not all(c < 1e15 for c in counts):
        raise ValueError(
            f"the configuration window ({counts[0]:.3g} x {counts[1]:.3g} cells of {cell_mm:g} mm) "
            "is far too large: a hand parameter or pose (mm) is too large"
        )
    # Align the grid so that a cell centre lies on q_obj's (x, y): the window only grows (its border stays
    # surely free), and a slot or passage centred on q_obj is sampled on its centre line.
    lo = [
        float(p) - (math.ceil((float(p) - float(v)) / cell_mm - 0.5) + 0.5) * cell_mm
        for p, v in zip(pose_xy, lo, strict=True)
    ]
    nx = int(math.ceil((hi[0] - lo[0]) / cell_mm))
    ny = int(math.ceil((hi[1] - lo[1]) / cell_mm))
    _check_budget(nx, ny, ntheta, memory_budget_gb, bytes_per_cell)
    if not math.isfinite(pose_theta_deg):
        raise ValueError(f"the pose angle must be finite (degrees), got {pose_theta_deg!r}")
    theta_lo = float(pose_theta_deg % dtheta)
    if dtheta - theta_lo < THETA_ALIGNMENT * dtheta:  # pose_theta_deg is a multiple of the cell: no shift
        theta_lo = 0.0
    return GridSpec(
        float(lo[0]), float(lo[1]), float(cell_mm), nx, ny, float(dtheta), ntheta, float(period_deg), theta_lo
    )


def _check_budget(nx: int, ny: int, ntheta: int, memory_budget_gb: float, bytes_per_cell: int = BYTES_PER_CELL) -> None:
    """Refuse a grid of shape ``(nx, ny, ntheta)`` that would take more than ``memory_budget_gb`` GB."""
    need = nx * ny * ntheta * bytes_per_cell
    if need > memory_budget_gb * 1e9:
        raise GridTooLargeError(
            f"grid of shape ({nx}, {ny}, {ntheta}) = {nx * ny * ntheta:,} cells would take about "
            f"{need:,} bytes ({need / 1e9:.3g} GB), over the memory budget of {memory_budget_gb:g} GB; use a coarser "
            f"resolution or raise the budget"
        )


def _window_bounds(finger_centres, finger_radii, reach, pose_xy, cell_mm, cell_deg, extra_bound=0.0, boxes=None):
    """Lower and upper x/y corners (mm) of a window whose border cells are surely free.

    Disc fingers (``finger_centres``, ``finger_radii``; possibly none) and polygon fingers' bounding
    ``boxes`` (``(m, 4)``, possibly None) are each kept ``reach`` plus two cells and the cell bound
    from the border, and so is the pose.
    """
    bound = math.hypot(cell_mm, cell_mm) / 2 + reach * math.radians(cell_deg) / 2 + extra_bound
    pad = reach + 2 * cell_mm + bound
    centres = np.asarray(finger_centres, dtype=float).reshape(-1, 2)
    lo = np.asarray(pose_xy, dtype=float) - (pad + (float(np.max(finger_radii)) if len(centres) else 0.0))
    hi = np.asarray(pose_xy, dtype=float) + (pad + (float(np.max(finger_radii)) if len(centres) else 0.0))
    if len(centres):
        margin = pad + float(np.max(finger_radii))
        lo = np.minimum(lo, centres.min(axis=0) - margin)
        hi = np.maximum(hi, centres.max(axis=0) + margin)
    if boxes is not None and len(boxes):
        b = np.asarray(boxes, dtype=float).reshape(-1, 4)
        lo = np.minimum(lo, b[:, :2].min(axis=0) - pad)
        hi = np.maximum(hi, b[:, 2:].max(axis=0) + pad)
    return lo, hi


def sub_window(
    grid: GridSpec,
    finger_centres: np.ndarray,
    finger_radii: np.ndarray,
    reach: float,
    pose_xy: tuple[float, float],
    extra_bound: float = 0.0,
    finger_boxes: np.ndarray | None = None,
) -> tuple[GridSpec, tuple[int, int]]:
    """The smallest window of ``grid`` whose border cells are surely free for a part of ``reach`` (mm).

    Used to label a part that reaches less far than the one ``grid`` was made
    for (the rigid part inside the soft one): every cell of ``grid`` outside the
    window is surely free for that part, and those cells form a connected frame
    that meets the window's border, so components and their reaching ``Q_dist``
    are the same in the window as in the whole grid.

    Returns
    -------
    window : GridSpec
    offset : tuple of int
        ``(i0, j0)``: cell ``(i, j)`` of the window is cell ``(i0 + i, j0 + j)`` of ``grid``.
    """
    lo, hi = _window_bounds(
        finger_centres, finger_radii, reach, pose_xy, grid.cell_mm, grid.cell_deg, extra_bound, finger_boxes
    )
    i0 = max(0, math.floor((lo[0] - grid.x_lo) / grid.cell_mm))
    j0 = max(0, math.floor((lo[1] - grid.y_lo) / grid.cell_mm))
    i1 = min(grid.nx, math.ceil((hi[0] - grid.x_lo) / grid.cell_mm))
    j1 = min(grid.ny, math.ceil((hi[1] - grid.y_lo) / grid.cell_mm))
    return grid.window(i0, i1, j0, j1), (i0, j0)


def window_grid(
    window,
    pose_xy,
    *,
    cell_mm: float,
    cell_deg: float,
    period_deg: float = 360.0,
    memory_budget_gb: float = DEFAULT_MEMORY_BUDGET_GB,
    pose_theta: float = 0.0,
) -> GridSpec:
    """A grid over a given window ``(x_lo, x_hi, y_lo, y_hi[, theta_lo, theta_hi])`` (mm, degrees).

    The window contains ``pose_xy`` (and ``pose_theta``). Without a theta range, or
    with one spanning the period, theta is whole and periodic; otherwise the grid
    covers the theta cells (of the whole period's spacing) that meet the range
    and is not periodic. Its border is not ``Q_dist``: it is for labelling a
    component that is expected to lie inside (see ``verify.kinds.polygon.check.check_setting``).
    """
    theta_range = None
    if len(window) == 6:
        theta_range = (float(window[4]), float(window[5]))
        window = window[:4]
    x0, x1, y0, y1 = (float(v) for v in window)
    if not (all(math.isfinite(v) for v in (x0, x1, y0, y1)) and x0 < pose_xy[0] < x1 and y0 < pose_xy[1] < y1):
        raise ValueError(f"window {window!r} (mm) must be finite and contain q_obj's position {pose_xy}")
    if not (math.isfinite(cell_mm) and cell_mm > 0 and math.isfinite(cell_deg) and cell_deg > 0):
        raise ValueError(f"cell sizes must be finite and > 0 (mm, degrees), got {cell_mm!r}, {cell_deg!r}")
    ntheta = max(1, math.ceil(period_deg / cell_deg - CELL_COUNT_SLACK))
    dtheta = period_deg / ntheta
    theta_lo, periodic = 0.0, True
    if theta_range is not None and theta_range[1] - theta_range[0] < period_deg - dtheta:
        t0, t1 = theta_range
        if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
            raise ValueError(f"theta range {theta_range!r} (degrees) must be finite and increasing")
        k0, k1 = math.floor((t0 + dtheta / 2) / dtheta), math.ceil((t1 - dtheta / 2) / dtheta)
        # q_obj's cell, on the copy of its angle nearest the range's middle, must be inside.
        middle = 0.5 * (t0 + t1)
        pose_near = middle + (pose_theta - middle + period_deg / 2) % period_deg - period_deg / 2
        kq = round(pose_near / dtheta)
        k0, k1 = min(k0, kq), max(k1, kq)
        if k1 - k0 + 1 < ntheta:
            theta_lo, periodic, ntheta = k0 * dtheta, False, k1 - k0 + 1
    nx = int(math.ceil((x1 - x0) / cell_mm))
    ny = int(math.ceil((y1 - y0) / cell_mm))
    _check_budget(nx, ny, ntheta, memory_budget_gb)
    return GridSpec(x0, y0, float(cell_mm), nx, ny, dtheta, ntheta, float(period_deg), theta_lo, periodic)
