"""Certified verdicts of the paper's definition (Eqs. 1-10) at one hand setting.

Each verdict is ``"proven"``, ``"refuted"`` or ``"unknown"`` and is never
wrong at any resolution; resolution only decides how often it is ``unknown``.
Cells are classified FREE / MIXED / BLOCKED with a certified bound
(:mod:`cspace.clearance`) and labelled with periodic theta
(:mod:`cspace.topology`):

``O``  = cells that may hold a free configuration (FREE or MIXED), full connectivity;
``U``  = cells free throughout (FREE), face connectivity;

for the rigid part against the rigid fingers (``C_free``, Eq. 1) and for the
soft part against the soft fingers (``C'_free``, Eq. 2, primed below).

Verdicts
--------
q_obj_free (Eq. 9)
    The exact clearance at ``q_obj`` itself, beyond the polygonization error.
rigid_caging (Eqs. 7-9)
    Proven when ``q_obj`` is free and its ``O`` component does not reach the
    window border (``Q_dist``): every continuous path of free configurations
    from ``q_obj`` stays in that component. Refuted when ``q_obj`` is not free,
    or when a chain of face-adjacent FREE cells joins ``q_obj`` to the border:
    an escape path.
soft_deformation (what the grasp needs of Eq. 10)
    No configuration of q_obj's component of ``C_free`` is in ``C'_free``: the
    object cannot sit anywhere in its cage without deforming a soft part.
    Proven when no cell of q_obj's ``O`` component may be soft-free (all are
    soft-BLOCKED); refuted by a soft-FREE cell in q_obj's ``U`` component.
eq10_soft_ics_empty (Eq. 10 as printed)
    ``C'_free_ICS`` is empty. Refuted by a witness: a soft-FREE cell whose
    ``O'`` component does not reach the border. ``"empty at this resolution"``
    when no ``O'`` component avoids the border: any pocket of ``C'_free_ICS``
    would then hide behind a wall thinner than the cell bound, which cell
    classes cannot exclude. ``"unknown"`` otherwise.
grasp
    Proven when rigid_caging and soft_deformation are proven; refuted when
    either is refuted.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from cspace.clearance import BLOCKED, FREE, PolygonFingers, classify, clearance
from cspace.grid import (
    BYTES_PER_CELL,
    ON_DEMAND_BYTES_PER_CELL,
    GridSpec,
    make_grid,
    sub_window,
    window_grid,
)
from cspace.hands import Hand
from cspace.shapes import ObjectModel
from cspace.symmetry import rotational_symmetry
from cspace.tolerances import (
    DEFAULT_ANGLE_RESOLUTION_DEG,
    DEFAULT_MEMORY_BUDGET_GB,
    DEFAULT_RESOLUTION_MM,
    FLOAT_ALLOWANCE_MM,
    SYMMETRY_TOLERANCE_MM,
)
from cspace.topology import POSSIBLY_FREE, SURELY_FREE, Components, label_classes, label_pair
from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN
from verify.verdicts import decide_grasp as _decide_grasp

__all__ = [
    "GridCheck",
    "Setting",
    "check_setting",
    "check_whole_grid",
    "check_window",
    "check_on_demand",
    "check_scenario",
    "PROVEN",
    "REFUTED",
    "UNKNOWN",
    "EMPTY_AT_RESOLUTION",
    "DEFAULT_RESOLUTION_MM",
    "DEFAULT_ANGLE_RESOLUTION_DEG",
]


@dataclass(frozen=True)
class Embedded:
    """An array over a window of a grid: the window starts at cell ``offset = (i, j)`` of the grid (all theta).

    Either ``window`` holds the window's array, or (a boolean set) ``cells`` holds the rows ``(i, j, k)``
    of its True cells in the window and ``window_shape`` the window's shape. Cells outside hold
    ``outside``. :meth:`on` builds the grid-sized array, on demand only, so that a check holds no more
    than its windows (or its cell lists). ``offset`` None: ``window`` is the whole array.
    """

    window_array: Any  # ndarray, or None with ``cells``
    offset: tuple | None
    outside: int | bool = 0
    cells: Any = None  # ndarray of int64, shape (n, 3), or None
    window_shape: Any = None  # tuple of int, with ``cells``

    @classmethod
    def of_cells(cls, cells: np.ndarray, window_shape, offset) -> Embedded:
        """The boolean set of ``cells`` (rows ``(i, j, k)`` on a window of ``window_shape`` at ``offset``)."""
        return cls(None, tuple(offset), False, np.asarray(cells, dtype=np.int64).reshape(-1, 3), tuple(window_shape))

    @property
    def window(self) -> np.ndarray:
        """The window's array (built from ``cells`` when the set is held as a list)."""
        if self.window_array is not None:
            return self.window_array
        out = np.zeros(self.window_shape, dtype=bool)
        out[tuple(self.cells.T)] = True
        return out

    def count(self) -> int:
        """True (nonzero) cells."""
        return int(self.cells.shape[0]) if self.cells is not None else int(np.count_nonzero(self.window_array))

    def columns(self) -> tuple[Any, Any]:
        """The grid's ``(i, j)`` columns holding a True cell: rows of ``(i, j)``, and the theta cells occupied."""
        i0, j0 = self.offset or (0, 0)
        if self.cells is not None:
            ij = self.cells[:, :2] + np.array([i0, j0])
            occupied = np.zeros(self.window_shape[2], dtype=bool)
            occupied[self.cells[:, 2]] = True
            return ij, occupied
        over = self.window_array
        ii, jj = np.nonzero(over.any(axis=2))
        return np.column_stack([ii + i0, jj + j0]), over.any(axis=(0, 1))

    def on(self, shape) -> np.ndarray:
        """The array of the grid's ``shape``."""
        shape = tuple(shape)
        window = self.window
        if self.offset is None or (window.shape == shape and tuple(self.offset) == (0, 0)):
            return window
        out = np.full(shape, self.outside, dtype=window.dtype)
        i0, j0 = self.offset
        out[i0 : i0 + window.shape[0], j0 : j0 + window.shape[1]] = window
        return out


@dataclass
class GridCheck:
    """Verdicts, bounds and the grids behind them for one hand setting.

    Attributes
    ----------
    d : float
        The hand parameter, mm.
    grid : GridSpec
    verdict : dict of str
        ``q_obj_free``, ``rigid_caging``, ``soft_deformation``, ``grasp``,
        ``eq10_soft_ics_empty``.
    reasons : dict of str
        One sentence per verdict saying what decided it.
    volumes : dict
        Bounds (mm^2 x degrees) on the volume of q_obj's component of ``C_free``
        and of ``C'_free_ICS`` within the grid window.
    components : dict
        Numbers of components of each labelled set.
    q_obj : tuple of float
        ``(x mm, y mm, theta degrees)``.
    q_clearance : dict
        Exact clearance (mm) at ``q_obj``: rigid and soft.
    seconds : float
        Wall time of the check.
    rigid_class, soft_class : ndarray of int8, shape (nx, ny, ntheta)
        Cell classes (``cspace.clearance.FREE / MIXED / BLOCKED``).
    q_component_over : ndarray of bool
        Cells of q_obj's ``O`` component (empty when q_obj is not free).
    escape_start : tuple of int or None
        When an escape is proven, a surely free cell joined to q_obj from which
        surely free cells lead to Q_dist (for :func:`cspace.paths.escape_path`).
    """

    d: float
    grid: GridSpec
    verdict: dict
    reasons: dict
    volumes: dict
    components: dict
    q_obj: tuple
    q_clearance: dict
    seconds: float
    rigid: Embedded = field(repr=False)
    soft_class: np.ndarray = field(repr=False)
    q_over: Embedded = field(repr=False)
    escape_start: tuple | None = None
    # (grid, Components) of the surely free cells (face-connected) of a whole-window check that found no
    # cage: those of components touching the border are joined to Q_dist (an escape map for a finer check).
    q_dist_reach: tuple | None = field(default=None, repr=False)
    soft_over: Components | None = field(default=None, repr=False)  # C'_free's O labels, when Eq. 10 is decided
    # Cells of q_obj's U components that a free segment joins to q_obj (surely free, joined to it).
    q_under: Embedded | None = field(default=None, repr=False)
    #: Cells classified (rigid and soft): the whole grid's cells, or fewer for an on-demand check.
    classified_cells: int | None = None

    @cached_property
    def rigid_class(self) -> np.ndarray:
        """The rigid part's cell classes on ``grid`` (int8; surely free outside the rigid part's window)."""
        return self.rigid.on(self.grid.shape)

    @cached_property
    def q_component_over(self) -> np.ndarray:
        """Cells of q_obj's ``O`` component on ``grid`` (bool; empty when q_obj is not free)."""
        return self.q_over.on(self.grid.shape)

    @cached_property
    def q_component_under(self) -> np.ndarray | None:
        """Cells of q_obj's ``U`` components that a free segment joins to q_obj, on ``grid`` (bool), or None."""
        return None if self.q_under is None else self.q_under.on(self.grid.shape)

    def q_component_window(self):
        """Bounding box of q_obj's possibly-free component: ``(x_lo, x_hi, y_lo, y_hi, theta_lo, theta_hi)``.

        mm and degrees; the theta range is the shortest arc holding all the
        component's angles (it may start below 0), or ``None, None`` when the
        component meets every theta cell.
        """
        if self.q_over.count() == 0:
            return None
        ij, occupied = self.q_over.columns()
        ii, jj = ij[:, 0], ij[:, 1]
        g = self.grid
        box = (
            g.x_lo + ii.min() * g.cell_mm,
            g.x_lo + (ii.max() + 1) * g.cell_mm,
            g.y_lo + jj.min() * g.cell_mm,
            g.y_lo + (jj.max() + 1) * g.cell_mm,
        )
        if occupied.all() or not g.periodic:
            if occupied.all():
                return box + (None, None)
            ks = np.nonzero(occupied)[0]
            return box + (
                g.theta_lo_deg + (ks.min() - 0.5) * g.cell_deg,
                g.theta_lo_deg + (ks.max() + 0.5) * g.cell_deg,
            )
        # The longest circular run of empty theta cells; the arc is its complement.
        n = occupied.size
        best_len, best_end, run = 0, 0, 0
        for k in range(2 * n):
            if not occupied[k % n]:
                run += 1
                if run > best_len:
                    best_len, best_end = run, k
            else:
                run = 0
        first = (best_end + 1) % n  # first occupied cell after the gap
        length = n - min(best_len, n)
        return box + (g.theta_lo_deg + (first - 0.5) * g.cell_deg, g.theta_lo_deg + (first + length - 0.5) * g.cell_deg)

    def to_dict(self) -> dict:
        """The JSON form of ``caging-verify check --json`` (without the scenario keys)."""
        return {
            "d": self.d,
            "unit": "mm",
            "grid": self.grid.to_dict(),
            "verdict": dict(self.verdict),
            "reasons": dict(self.reasons),
            "volumes": self.volumes,
            "components": self.components,
            "q_obj": {"x_mm": self.q_obj[0], "y_mm": self.q_obj[1], "theta_deg": self.q_obj[2]},
            "q_obj_clearance_mm": self.q_clearance,
            "seconds": self.seconds,
        }


def grid_error(obj: ObjectModel, order: int | None = None) -> float:
    """The error (mm) a check's cells allow for: the polygonization error, plus the symmetry's tolerance.

    A k-fold symmetry (``order`` k > 1; found by :func:`cspace.symmetry.rotational_symmetry` when not
    given) is accepted within SYMMETRY_TOLERANCE_MM: configurations a period apart differ by that much.
    """
    if order is None:
        order = rotational_symmetry(obj.rigid, obj.soft)
    return obj.polygonization_error + (SYMMETRY_TOLERANCE_MM if order > 1 else 0.0)


def _decide_free(value: float, error: float) -> str:
    """Free (contact allowed) beyond the polygonization error and floating-point rounding."""
    if value >= error + FLOAT_ALLOWANCE_MM:
        return PROVEN
    if value < -error - FLOAT_ALLOWANCE_MM:
        return REFUTED
    return UNKNOWN


def _linked_cells(class_of, grid: GridSpec, q, q_free_margin: float, part_radius: float) -> list:
    """FREE cells that a straight free segment joins to ``q``, as ``(i, j, k)``; ``class_of(cells)`` gives classes.

    The cell holding ``q`` counts when it is FREE (a cell is convex). A FREE
    neighbour counts when some point of it lies within q's free ball: moving by
    ``(dx, dy, dtheta)`` changes the clearance by at most
    ``hypot(dx, dy) + R |dtheta|``, so the segment from ``q`` to the cell's
    nearest point is free when that stays below q's clearance
    (``q_free_margin``, mm; ``part_radius`` R, mm). Returns index triples.
    """
    i0, j0, k0 = grid.cell_of(*q)
    near = []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                i, j, k = i0 + di, j0 + dj, k0 + dk
                if grid.periodic:
                    k %= grid.ntheta
                if not (0 <= i < grid.nx and 0 <= j < grid.ny and 0 <= k < grid.ntheta):
                    continue
                if (di, dj, dk) != (0, 0, 0):
                    x, y, th = grid.cell_centre(i, j, k)
                    h = grid.cell_mm / 2
                    gap_x = max(0.0, abs(x - q[0]) - h)
                    gap_y = max(0.0, abs(y - q[1]) - h)
                    dth = abs((th - q[2] + grid.period_deg / 2) % grid.period_deg - grid.period_deg / 2)
                    gap_th = max(0.0, dth - grid.cell_deg / 2)
                    if math.hypot(gap_x, gap_y) + part_radius * math.radians(gap_th) >= q_free_margin:
                        continue
                near.append((i, j, k))
    if not near:
        return []
    classes = class_of(np.array(near, dtype=np.int64))
    return [c for c, v in zip(near, classes, strict=True) if v == FREE]


def _linked_labels(
    comps: Components, cls: np.ndarray, grid: GridSpec, q, q_free_margin: float, part_radius: float
) -> dict:
    """``U`` components that a straight free segment joins to ``q`` (:func:`_linked_cells`): label -> one such cell."""
    labels: dict[int, tuple[int, int, int]] = {}
    cells = _linked_cells(lambda cells: cls[tuple(cells.T)], grid, q, q_free_margin, part_radius)
    for c, n in zip(cells, comps.label_at(cells) if cells else [], strict=True):
        labels.setdefault(int(n), c)
    labels.pop(0, None)
    return labels


def linked_cells(cls: np.ndarray, grid: GridSpec, q, q_free_margin: float, part_radius: float) -> list:
    """FREE cells of ``cls`` among ``q``'s cell and its 26 neighbours that a straight free segment joins to ``q``."""
    return _linked_cells(lambda cells: cls[tuple(cells.T)], grid, q, q_free_margin, part_radius)


def _label_soft(soft_cls: np.ndarray, periodic: bool):
    """Label C'_free's over- and under-approximation; count surely soft-free cells joined to Q_dist.

    Those cells are not in C'_free_ICS; every other possibly soft-free cell may be. The labels are runs
    of cells along theta (:func:`cspace.topology.label_pair`): no mask and no label array is built.
    """
    over_s, under_s = label_pair(soft_cls, POSSIBLY_FREE, SURELY_FREE, full=(True, False), periodic=periodic)
    n_reached = int(np.sum(under_s.sizes[1:][under_s.touches_border[1:]]))
    return over_s, under_s, n_reached


def _nearest_cell(idx: np.ndarray, grid: GridSpec, q) -> tuple[float, float, float]:
    """Centre ``(x mm, y mm, theta deg)`` of the cell among rows ``idx`` ``(i, j, k)`` nearest to ``q`` in x and y."""
    xs, ys = grid.xs[idx[:, 0]], grid.ys[idx[:, 1]]
    return grid.cell_centre(*idx[int(np.argmin(np.hypot(xs - q[0], ys - q[1])))])


#: Most cell centres whose exact clearance is computed in search of a point witness.
MAX_POINT_WITNESSES = 50_000


def _soft_free_centre(obj: ObjectModel, centres, soft_radii, grid: GridSpec, idx: np.ndarray, err: float, soft_polys):
    """The cell centre among rows ``idx`` ``(i, j, k)`` whose exact soft clearance most exceeds ``err``, or None.

    The centre is ``(x mm, y mm, theta deg)``; None also when there are more than MAX_POINT_WITNESSES rows.
    """
    if idx.shape[0] == 0 or idx.shape[0] > MAX_POINT_WITNESSES:
        return None
    pts = np.column_stack(
        [
            grid.x_lo + (idx[:, 0] + 0.5) * grid.cell_mm,
            grid.y_lo + (idx[:, 1] + 0.5) * grid.cell_mm,
            grid.theta_lo_deg + idx[:, 2] * grid.cell_deg,
        ]
    )
    c = clearance(obj.soft, centres, soft_radii, pts, polygons=soft_polys)
    ok = np.flatnonzero(c >= err + FLOAT_ALLOWANCE_MM)
    if ok.size == 0:
        return None
    best = ok[int(np.argmax(c[ok]))]
    return tuple(float(v) for v in pts[best])


def check_setting(
    obj: ObjectModel,
    hand: Hand,
    d: float,
    pose=(0.0, 0.0, 0.0),
    *,
    resolution: float = DEFAULT_RESOLUTION_MM,
    angle_resolution: float = DEFAULT_ANGLE_RESOLUTION_DEG,
    memory_budget_gb: float = DEFAULT_MEMORY_BUDGET_GB,
    window=None,
    eq10: bool = True,
    escape_map=None,
    on_demand: bool = False,
) -> GridCheck:
    """Certified verdicts of Eqs. 1-10 for ``obj`` in ``hand`` at hand parameter ``d``.

    Parameters
    ----------
    obj : ObjectModel
        Rigid and soft parts in the object's frame, mm.
    hand : Hand
        Disc fingers, mm.
    d : float
        The swept hand parameter (``d_mn``, ``r_d``, ...), mm.
    pose : tuple of float
        The object's configuration ``q_obj = (x mm, y mm, theta degrees)``.
    resolution : float
        Cell size in x and y, mm.
    angle_resolution : float
        Cell size in theta, degrees (rounded down to divide the theta period).
    memory_budget_gb : float
        The grid is refused (``GridTooLargeError``) above this many GB.
    window : tuple of float, optional
        ``(x_lo, x_hi, y_lo, y_hi)`` in mm, optionally followed by ``theta_lo,
        theta_hi`` in degrees: label only this part of configuration space. A
        component that does not reach the window's border is closed in the
        whole space, so ``rigid_caging`` can still be proven and
        ``soft_deformation`` proven or refuted; an escape needs ``escape_map``,
        and Eq. 10 is reported ``unknown``. This is the local refinement used to
        settle a cage near its critical setting on a fine grid.
    escape_map : tuple, optional
        ``(grid, reach)`` from a coarser whole-window check at the same ``d``
        (its ``q_dist_reach``): the surely free cells' components, those touching
        the border joined to Q_dist. On a
        sub-window, a chain of fine surely free cells from q_obj into one of
        those cells proves an escape.
    eq10 : bool
        Decide Eq. 10 as printed (labels C'_free over the whole window). With
        False it is reported ``unknown`` and, when q_obj is not free, nothing
        is labelled at all: for sweeps that bracket the other verdicts.
    on_demand : bool
        On the whole window: classify rigid cells only where the fills from
        q_obj reach them (:func:`check_on_demand`; with ``eq10`` the soft part
        is still classified and labelled everywhere); the verdicts, the
        component sizes and the volumes are those of the whole grid, and the
        result's rigid classes hold ``cspace.fill.UNSEEN`` (-1) where nothing
        reached. The JSON's ``components`` then count the soft part's only. Not
        for refinement, which needs every class.

    Returns
    -------
    GridCheck
    """
    start = time.perf_counter()
    d = float(d)
    if not math.isfinite(d):
        raise ValueError(f"the hand parameter d must be finite (mm), got {d!r}")
    q = tuple(float(v) for v in pose)
    if len(q) != 3 or not all(math.isfinite(v) for v in q):
        raise ValueError(f"pose must be three finite numbers (x mm, y mm, theta degrees), got {pose!r}")
    s = _prepare(
        obj,
        hand,
        d,
        q,
        start,
        resolution=resolution,
        angle_resolution=angle_resolution,
        memory_budget_gb=memory_budget_gb,
        window=window,
        on_demand=on_demand,
    )
    if s.verdict["q_obj_free"] == REFUTED and not eq10:
        return _q_obj_blocked(s)
    if window is not None:
        return check_window(s, window, escape_map)
    if on_demand:
        return check_on_demand(s, eq10)
    return check_whole_grid(s, eq10)


@dataclass(frozen=True)
class Setting:
    """One hand setting prepared for a check: the grids, the fingers, q_obj's exact clearances (mm, degrees).

    Attributes
    ----------
    obj, hand, d, q
        The object, the hand, the hand parameter (mm) and ``q_obj`` (mm, mm, degrees).
    centres : ndarray, shape (n, 2)
        The disc finger centres at ``d``, mm.
    rigid_polys, soft_polys : PolygonFingers
        The polygon fingers at ``d`` (rigid, and with their soft pads).
    err : float
        The error the cells allow for (:func:`grid_error`), mm.
    grid, rgrid : GridSpec
        The soft part's grid (the whole window) and the rigid part's (a sub-window of it).
    offset : tuple of int
        ``(i0, j0)``: where ``rgrid`` starts in ``grid``.
    q_rigid, q_soft : float
        The exact clearances at q_obj, mm.
    verdict, reasons : dict
        ``q_obj_free`` decided (Eq. 9); the mode fills in the others.
    start : float
        ``time.perf_counter()`` when the check began.
    """

    obj: ObjectModel
    hand: Hand
    d: float
    q: tuple
    centres: np.ndarray
    rigid_polys: PolygonFingers
    soft_polys: PolygonFingers
    err: float
    grid: GridSpec
    rgrid: GridSpec
    offset: tuple[int, int]
    q_rigid: float
    q_soft: float
    verdict: dict
    reasons: dict
    start: float

    @property
    def q_free(self) -> bool:
        """Whether q_obj is proven free (Eq. 9)."""
        return self.verdict["q_obj_free"] == PROVEN

    @property
    def clearances(self) -> dict:
        """The exact clearances at q_obj, mm, as a result reports them."""
        return {"rigid": self.q_rigid, "soft": self.q_soft}


def _prepare(obj, hand, d, q, start, *, resolution, angle_resolution, memory_budget_gb, window, on_demand) -> Setting:
    """The grids of a check at ``d`` (mm) and q_obj's exact clearances, with ``q_obj_free`` decided (Eq. 9)."""
    centres = hand.centres(d)
    rigid_polys, soft_polys = hand.rigid_polygons(d), hand.soft_polygons(d)
    order = rotational_symmetry(obj.rigid, obj.soft)
    period = 360.0 / order
    # The soft part reaches farthest: its window's border is free for both parts. The rigid part is
    # labelled on the smaller window that suffices for it (cspace.grid.sub_window).
    err = grid_error(obj, order)
    if window is None:
        grid = make_grid(
            centres,
            hand.soft_radii,
            obj.soft_radius,
            q[:2],
            pose_theta_deg=q[2],
            cell_mm=resolution,
            cell_deg=angle_resolution,
            period_deg=period,
            extra_bound=err,
            memory_budget_gb=memory_budget_gb,
            bytes_per_cell=ON_DEMAND_BYTES_PER_CELL if on_demand else BYTES_PER_CELL,
            finger_boxes=hand.boxes(d, soft=True),
        )
        rgrid, offset = sub_window(grid, centres, hand.rigid_radii, obj.radius, q[:2], err, finger_boxes=hand.boxes(d))
    else:
        grid = window_grid(
            window,
            q[:2],
            cell_mm=resolution,
            cell_deg=angle_resolution,
            period_deg=period,
            memory_budget_gb=memory_budget_gb,
            pose_theta=q[2],
        )
        rgrid, offset = grid, (0, 0)
    q_rigid = float(clearance(obj.rigid, centres, hand.rigid_radii, [q], polygons=rigid_polys)[0])
    q_soft = float(clearance(obj.soft, centres, hand.soft_radii, [q], polygons=soft_polys)[0])
    verdict = {"q_obj_free": _decide_free(q_rigid, err)}
    reasons = {
        "q_obj_free": f"rigid clearance at q_obj is {q_rigid:.4f} mm "
        f"(error bound {err:.2g} mm: the outline's, and the symmetry's where the grid uses it)"
    }
    if verdict["q_obj_free"] == UNKNOWN:
        reasons["q_obj_free"] += (
            "; q_obj is within that error of contact: the outline's error, not the cells, decides it (finer "
            "cells cannot); a finer outline settles it (more segments, a finer DXF flattening, a PNG of more "
            "pixels or a smaller tolerance_px), or a pose clear of the fingers by more than the error"
            if obj.polygonization_error > 0
            else "; q_obj touches a finger (its clearance is within rounding and the symmetry's tolerance): "
            "finer cells cannot decide it; a pose clear of the fingers can"
        )
    return Setting(
        obj,
        hand,
        d,
        q,
        centres,
        rigid_polys,
        soft_polys,
        err,
        grid,
        rgrid,
        (int(offset[0]), int(offset[1])),
        q_rigid,
        q_soft,
        verdict,
        reasons,
        start,
    )


def _q_obj_blocked(s: Setting) -> GridCheck:
    """The result when q_obj overlaps a rigid finger and Eq. 10 is not asked for: nothing is classified."""
    verdict, reasons = dict(s.verdict), dict(s.reasons)
    for key in ("rigid_caging", "soft_deformation", "grasp"):
        verdict[key], reasons[key] = REFUTED, "q_obj overlaps a rigid finger (Eq. 9 fails)"
    verdict["eq10_soft_ics_empty"], reasons["eq10_soft_ics_empty"] = UNKNOWN, "not computed"
    empty = np.zeros((0, 0, 0), dtype=np.int8)
    return GridCheck(
        s.d,
        s.grid,
        verdict,
        reasons,
        {},
        {},
        s.q,
        s.clearances,
        time.perf_counter() - s.start,
        Embedded(empty, None),
        empty,
        Embedded(empty.astype(bool), None),
    )


@dataclass(frozen=True)
class _RigidPart:
    """What the rigid part's labelling on a grid decides: q_obj's cage or escape, and the cells behind it."""

    caged: bool
    escapes: bool
    escape_start: tuple | None
    over: Components | None
    under: Components | None
    q_over: Embedded
    in_u: Embedded
    q_dist_reach: tuple | None


def _rigid_part(
    s: Setting, rigid_cls: np.ndarray, soft_cls: np.ndarray, *, window, escape_map, verdict: dict, reasons: dict
) -> _RigidPart:
    """Label the rigid part's classes and decide rigid caging and soft deformation (Eqs. 7-10) into ``verdict``.

    ``O`` (possibly free, full connectivity) gives q_obj's cage; ``U`` (surely free, face connectivity)
    the surely free cells joined to q_obj, an escape and the soft witnesses. On a sub-window
    (``window``) an escape needs ``escape_map`` (see :func:`check_setting`).
    """
    obj, rgrid, q, err = s.obj, s.rgrid, s.q, s.err
    i0, j0 = s.offset
    # Labels are runs of cells (cspace.topology): a cell's label and a component's mask are read from
    # them, so no label array is built.
    over = label_classes(rigid_cls, POSSIBLY_FREE, full=True, periodic=rgrid.periodic)
    comp = int(over.label_at([rgrid.cell_of(*q)])[0]) if s.q_free else 0
    caged = bool(comp) and not over.touches_border[comp]
    q_over = over.mask(over.keep([comp])) if comp else np.zeros(rgrid.shape, dtype=bool)
    # Under-approximation U (face connectivity). When the cage is proven, q_obj's U component lies
    # inside q_obj's O component, so labelling the O component's bounding box gives it exactly.
    if caged:
        ii, jj = np.nonzero(q_over.any(axis=2))
        ui0, ui1 = max(0, ii.min() - 1), min(rgrid.nx, ii.max() + 2)
        uj0, uj1 = max(0, jj.min() - 1), min(rgrid.ny, jj.max() + 2)
    else:
        ui0, ui1, uj0, uj1 = 0, rgrid.nx, 0, rgrid.ny
    ugrid = rgrid.window(ui0, ui1, uj0, uj1)
    under = label_classes(rigid_cls[ui0:ui1, uj0:uj1], SURELY_FREE, full=False, periodic=rgrid.periodic)
    linked = (
        _linked_labels(under, rigid_cls[ui0:ui1, uj0:uj1], ugrid, q, s.q_rigid - err, obj.radius) if s.q_free else {}
    )
    escapes = any(under.touches_border[n] for n in linked) and not caged and window is None
    escape_start = (
        next(((i0 + ui0 + c[0], j0 + uj0 + c[1], c[2]) for n, c in linked.items() if under.touches_border[n]), None)
        if escapes
        else None
    )
    in_u = under.mask(under.keep(linked)) if linked else np.zeros(ugrid.shape, dtype=bool)
    soft_in_rigid = soft_cls[i0 : i0 + rgrid.nx, j0 : j0 + rgrid.ny]
    if window is not None and escape_map is not None and not caged and linked:
        escapes = _reaches_coarse_escape(in_u, ugrid, *escape_map)
    # Where no cage was proven on the whole window: the surely free cells joined to Q_dist, which a
    # finer check on a sub-window may reach (see ``escape_map``).
    q_dist_reach = (ugrid, under) if window is None and not caged else None

    q_refuted = verdict["q_obj_free"] == REFUTED
    _decide_cage(
        verdict,
        reasons,
        q_refuted=q_refuted,
        caged=caged,
        cage_cells=int(np.count_nonzero(q_over)),
        escapes=escapes,
        window=window,
    )
    soft_u = soft_in_rigid[ui0:ui1, uj0:uj1]
    _decide_soft(
        verdict,
        reasons,
        q_refuted=q_refuted,
        cage_soft_blocked=caged and not np.any(q_over & (soft_in_rigid != BLOCKED)),
        escapes=escapes,
        cell_witness=lambda: (
            _nearest_cell(witness, ugrid, q) if (witness := np.argwhere(in_u & (soft_u == FREE))).size else None
        ),
        q_soft=s.q_soft if s.q_free else None,
        err=err,
        point_witness=lambda: _soft_free_centre(
            obj, s.centres, s.hand.soft_radii, ugrid, np.argwhere(in_u & (soft_u != BLOCKED)), err, s.soft_polys
        ),
    )
    _explain_undecided_pose(verdict, reasons)
    # The rigid arrays cover the rigid window; the result's arrays cover ``grid`` (outside: surely free).
    return _RigidPart(
        caged,
        escapes,
        escape_start,
        over,
        under,
        Embedded(q_over, (i0, j0), False),
        Embedded(in_u, (i0 + ui0, j0 + uj0), False),
        q_dist_reach,
    )


def check_whole_grid(s: Setting, eq10: bool) -> GridCheck:
    """Every verdict from both parts classified and labelled on the whole window (Eqs. 1-10).

    With ``eq10``, the soft part's labelling (Eq. 10 as printed) runs in a second thread beside the
    rigid part's, on which it does not depend.
    """
    verdict, reasons = dict(s.verdict), dict(s.reasons)
    rigid_cls = classify(
        s.obj.rigid, s.centres, s.hand.rigid_radii, s.rgrid, polygonization_error=s.err, polygons=s.rigid_polys
    )
    soft_cls = classify(
        s.obj.soft, s.centres, s.hand.soft_radii, s.grid, polygonization_error=s.err, polygons=s.soft_polys
    )
    rigid_full = Embedded(rigid_cls, s.offset, FREE)
    if not eq10:
        r = _rigid_part(s, rigid_cls, soft_cls, window=None, escape_map=None, verdict=verdict, reasons=reasons)
        return _result_without_eq10(
            s, verdict, reasons, rigid_full, soft_cls, r, "not computed", escape_start=r.escape_start
        )
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="soft-labelling") as pool:
        soft_job = pool.submit(_label_soft, soft_cls, s.grid.periodic)
        r = _rigid_part(s, rigid_cls, soft_cls, window=None, escape_map=None, verdict=verdict, reasons=reasons)
        over_s, under_s, n_reached = soft_job.result()
    n_soft_ics = _decide_eq10(
        s.obj, s.centres, s.hand.soft_radii, s.grid, soft_cls, over_s, s.err, s.q, verdict, reasons, s.soft_polys
    )
    assert r.over is not None and r.under is not None  # labelled by _rigid_part
    _decide_grasp(verdict, reasons)
    volumes, soft_components = _eq10_summary(
        s.grid, r.caged, r.escapes, r.in_u.count(), r.q_over.count(), over_s, under_s, n_reached, n_soft_ics
    )
    components = {
        "rigid_possibly_free": r.over.count,
        "rigid_possibly_free_enclosed": r.over.n_enclosed,
        **soft_components,
    }
    if not r.caged:  # labelled over the whole window only when the cage is not proven
        components.update(rigid_surely_free=r.under.count, rigid_surely_free_enclosed=r.under.n_enclosed)
    return GridCheck(
        s.d,
        s.grid,
        verdict,
        reasons,
        volumes,
        components,
        s.q,
        s.clearances,
        time.perf_counter() - s.start,
        rigid_full,
        soft_cls,
        r.q_over,
        r.escape_start,
        q_dist_reach=r.q_dist_reach,
        soft_over=over_s,
        q_under=r.in_u,
    )


def check_window(s: Setting, window, escape_map) -> GridCheck:
    """The cage verdicts from both parts labelled on a sub-window only (Eq. 10 is left undecided).

    A component that does not reach the window's border is closed in the whole space; an escape
    needs ``escape_map`` (see :func:`check_setting`). The local refinement of a cage near its
    critical setting on a fine grid.
    """
    verdict, reasons = dict(s.verdict), dict(s.reasons)
    rigid_cls = classify(
        s.obj.rigid, s.centres, s.hand.rigid_radii, s.rgrid, polygonization_error=s.err, polygons=s.rigid_polys
    )
    soft_cls = classify(
        s.obj.soft, s.centres, s.hand.soft_radii, s.grid, polygonization_error=s.err, polygons=s.soft_polys
    )
    r = _rigid_part(s, rigid_cls, soft_cls, window=window, escape_map=escape_map, verdict=verdict, reasons=reasons)
    return _result_without_eq10(
        s, verdict, reasons, Embedded(rigid_cls, s.offset, FREE), soft_cls, r, "not decided on a sub-window"
    )


def _eq10_summary(
    grid: GridSpec,
    caged: bool,
    escapes: bool,
    n_under: int,
    n_over: int,
    over_s: Components,
    under_s: Components,
    n_reached: int,
    n_soft_ics: int,
) -> tuple[dict, dict]:
    """The ``volumes`` (mm^2 x degrees) and the soft part's ``components`` of a check that decided Eq. 10.

    ``n_under`` / ``n_over``: cells of q_obj's U and O components; ``n_reached``: surely soft-free cells
    joined to Q_dist; ``n_soft_ics``: the surely soft-free cells of C'_free_ICS.
    """
    vol = grid.cell_volume
    volumes = {
        "unit": "mm^2 deg",
        "q_component": {
            "lower": None if escapes else float(n_under) * vol,
            "upper": float(n_over) * vol if caged else None,
            "reaches_q_dist": None if not (caged or escapes) else bool(escapes),
        },
        "soft_ics": {"lower": float(n_soft_ics) * vol, "upper": float(over_s.sizes[1:].sum() - n_reached) * vol},
    }
    components = {
        "soft_possibly_free": over_s.count,
        "soft_possibly_free_enclosed": over_s.n_enclosed,
        "soft_surely_free": under_s.count,
        "soft_surely_free_enclosed": under_s.n_enclosed,
    }
    return volumes, components


def _decide_eq10(
    obj,
    centres,
    soft_radii,
    grid: GridSpec,
    soft_cls: np.ndarray,
    over_s: Components,
    err: float,
    q,
    verdict: dict,
    reasons: dict,
    soft_polys: PolygonFingers,
) -> int:
    """Eq. 10 as printed (``C'_free_ICS`` empty), in place, from the labelled soft part; returns its sure cells' number.

    Refuted by a surely soft-free cell, or by a point witness (a cell centre whose exact soft clearance exceeds
    the polygonization error: it lies in C'_free, and its component of C'_free lies inside the enclosed
    component), of an enclosed component of possibly soft-free cells; "empty at this resolution" (no proof)
    when no component avoids the border; unknown otherwise.
    """
    enclosed = ~over_s.touches_border
    enclosed[0] = False
    n_sure = int(over_s.count_where(enclosed, soft_cls, SURELY_FREE).sum()) if over_s.n_enclosed else 0
    pocket_point = None
    if n_sure:
        cells, _ = over_s.cells_where(enclosed, soft_cls, SURELY_FREE, limit=n_sure)
        verdict["eq10_soft_ics_empty"] = REFUTED
        reasons["eq10_soft_ics_empty"] = (
            "C'_free_ICS holds (%.2f mm, %.2f mm, %.2f deg): soft-free and "
            "its component cannot reach Q_dist" % _nearest_cell(cells, grid, q)
        )
        return n_sure
    if over_s.n_enclosed:  # at most one row more than MAX_POINT_WITNESSES: then no point is looked for
        cells, _ = over_s.cells_where(enclosed, soft_cls, POSSIBLY_FREE, limit=MAX_POINT_WITNESSES + 1)
        pocket_point = _soft_free_centre(obj, centres, soft_radii, grid, cells, err, soft_polys)
    if pocket_point is not None:
        verdict["eq10_soft_ics_empty"] = REFUTED
        reasons["eq10_soft_ics_empty"] = (
            "C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a cell centre whose exact "
            "soft clearance exceeds the polygonization error, in a component of "
            "possibly soft-free cells that cannot reach Q_dist" % pocket_point
        )
    elif over_s.n_enclosed == 0:
        verdict["eq10_soft_ics_empty"] = EMPTY_AT_RESOLUTION
        reasons["eq10_soft_ics_empty"] = "every component of possibly soft-free cells reaches Q_dist"
    else:
        verdict["eq10_soft_ics_empty"] = UNKNOWN
        reasons["eq10_soft_ics_empty"] = (
            f"{over_s.n_enclosed} enclosed component(s) of possibly soft-free "
            "cells, none with a surely soft-free cell: refine"
        )
    return 0


def _decide_cage(
    verdict: dict, reasons: dict, *, q_refuted: bool, caged: bool, cage_cells: int, escapes: bool, window
) -> None:
    """Rigid-part caging (Eqs. 7-9), in place, from what the labelling or the fills found."""
    if q_refuted:
        verdict["rigid_caging"] = REFUTED
        reasons["rigid_caging"] = "q_obj overlaps a rigid finger (Eq. 9 fails)"
    elif caged:
        verdict["rigid_caging"] = PROVEN
        reasons["rigid_caging"] = f"q_obj's component of possibly-free cells ({cage_cells} cells) does not reach Q_dist"
    elif escapes:
        verdict["rigid_caging"] = REFUTED
        reasons["rigid_caging"] = "a chain of surely free cells joins q_obj to Q_dist: an escape path" + (
            " (fine cells in the sub-window, then coarse cells)" if window is not None else ""
        )
    elif window is not None:
        verdict["rigid_caging"] = UNKNOWN
        reasons["rigid_caging"] = "q_obj's possibly-free component reaches the border of the sub-window"
    else:
        verdict["rigid_caging"] = UNKNOWN
        reasons["rigid_caging"] = (
            "q_obj's possibly-free component reaches Q_dist, but no surely free path was found: refine the resolution"
        )


def _explain_undecided_pose(verdict: dict, reasons: dict) -> None:
    """Where q_obj is within the error bound of contact, say that the error, not the cells, leaves the rest unknown."""
    if verdict["q_obj_free"] != UNKNOWN:
        return
    why = (
        "not decided: q_obj is within the error bound of contact (q_obj_free unknown) and the cage is traced "
        "from q_obj; that bound decides it, not the cells (see q_obj_free)"
    )
    for key in ("rigid_caging", "soft_deformation"):
        if verdict[key] == UNKNOWN:
            reasons[key] = why


def _decide_soft(
    verdict: dict,
    reasons: dict,
    *,
    q_refuted: bool,
    cage_soft_blocked: bool,
    escapes: bool,
    cell_witness,
    q_soft: float | None,
    err: float,
    point_witness,
) -> None:
    """What the grasp needs of Eq. 10 (soft-part deformation), in place.

    ``cage_soft_blocked``: the cage is closed and every cell of it surely soft-blocked. Only a closed
    component is whole: the rigid part is labelled on its own (smaller) window, or on a sub-window,
    whose border cuts a component that reaches it; an open component reaches Q_dist anyway, where the
    object is free of the soft parts. ``cell_witness()`` is the centre of a surely soft-free cell joined
    to q_obj through surely free cells, or None; ``q_soft`` q_obj's exact soft clearance (None when
    q_obj is not proven free); ``point_witness()`` the centre of a surely free cell joined to q_obj whose
    exact soft clearance exceeds the polygonization error ``err``, or None: a real configuration of
    C'_free joined to q_obj inside surely free cells. The witnesses are asked for only when needed.
    """
    if q_refuted:
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = "q_obj is not in C_free, so there is no cage to fill"
    elif cage_soft_blocked:
        verdict["soft_deformation"] = PROVEN
        reasons["soft_deformation"] = "every cell of q_obj's possibly-free component is surely soft-blocked"
    elif escapes:  # the escape path reaches Q_dist, whose configurations are free of the soft parts too
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = "q_obj's component reaches Q_dist, where the object sits undeformed"
    elif (cell := cell_witness()) is not None:
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = (
            "the object can sit undeformed at (%.2f mm, %.2f mm, %.2f deg), "
            "joined to q_obj through surely free cells" % cell
        )
    elif q_soft is not None and _decide_free(q_soft, err) == PROVEN:  # a point witness: q_obj itself
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = (
            f"the object sits undeformed at q_obj itself (soft clearance {q_soft:.4f} mm "
            f"exceeds the error bound {err:.2g} mm)"
        )
    elif (point := point_witness()) is not None:
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = (
            "the object can sit undeformed at (%.3f mm, %.3f mm, %.3f deg) (exact soft "
            "clearance beyond the polygonization error), joined to q_obj through surely "
            "free cells" % point
        )
    else:
        verdict["soft_deformation"] = UNKNOWN
        reasons["soft_deformation"] = "possibly soft-free cells lie in q_obj's component, none surely: refine"


def check_on_demand(s: Setting, eq10: bool = False) -> GridCheck:
    """The verdicts about q_obj's cage (Eqs. 7-9 and what the grasp needs of Eq. 10) from fills that stop early.

    Why it equals the whole-grid check: cell classes are computed by the same blocks and the same certified
    test (:class:`cspace.fill.LazyClasses`), whatever the order; q_obj's component of possibly-free cells is
    found by a fill with the whole grid's connectivity (26 neighbours, theta periodic), so it is closed
    exactly when the labelled component does not touch the border, with the same cells. The surely free
    cells joined to q_obj (face neighbours from the same linked cells) are the union of the same ``U``
    components, so an escape, the soft witnesses and the volumes are found alike. The fill of ``O`` stops at
    the first border cell (no cage), and the fill of ``U`` at the first border cell (an escape): then nothing
    more is needed. Only Eq. 10 as printed needs every cell: with ``eq10`` the soft part is classified and
    labelled over the whole grid (the rigid part still only where the fills reach), and the JSON's
    ``components`` count the soft part's components only.
    """
    from cspace.fill import LazyClasses

    obj, hand, grid, rgrid, q, err, centres = s.obj, s.hand, s.grid, s.rgrid, s.q, s.err, s.centres
    verdict, reasons = dict(s.verdict), dict(s.reasons)
    i0, j0 = s.offset
    rigid = LazyClasses(obj.rigid, centres, hand.rigid_radii, rgrid, polygonization_error=err, polygons=s.rigid_polys)
    soft_cls = (
        classify(obj.soft, centres, hand.soft_radii, grid, polygonization_error=err, polygons=s.soft_polys)
        if eq10
        else None
    )
    soft = LazyClasses(
        obj.soft, centres, hand.soft_radii, grid, polygonization_error=err, classes=soft_cls, polygons=s.soft_polys
    )
    none = np.zeros((0, 3), dtype=np.int64)
    # The fills' components are kept as cell lists (their size), not as arrays of the grid's.
    caged, over_cells = False, none
    if s.q_free:
        qc = rgrid.cell_of(*q)
        if rigid.classes_of(np.array([qc]))[0] != BLOCKED:
            caged, _, over_cells, _ = rigid.fill([qc], full=True)
            if not caged:  # cut short at the border: not the whole component
                over_cells = none
    linked = _linked_cells(rigid.classes_of, rgrid, q, s.q_rigid - err, obj.radius) if s.q_free else []
    u_window, escapes, escape_start = none, False, None
    if linked:
        closed_u, mark, u_window, source = rigid.fill(linked, full=False)
        del mark  # the fill's marks (the rigid window's size) are not kept
        escapes = not closed_u and not caged
        if escapes:  # the linked cell whose surely free cells reach Q_dist starts the escape path
            escape_start = (i0 + source[0], j0 + source[1], source[2])
            u_window = none  # cut short at the border
    q_over = Embedded.of_cells(over_cells, rgrid.shape, (i0, j0))
    in_u = Embedded.of_cells(u_window, rgrid.shape, (i0, j0))

    def soft_classes(cells):
        """The soft classes of rigid-window cells (rows i, j, k), and those cells on the soft grid."""
        cells = cells + np.array([i0, j0, 0])
        return cells, soft.classes_of(cells)

    q_refuted = verdict["q_obj_free"] == REFUTED
    _decide_cage(
        verdict,
        reasons,
        q_refuted=q_refuted,
        caged=caged,
        cage_cells=int(over_cells.shape[0]),
        escapes=escapes,
        window=None,
    )
    u_cells, u_soft = soft_classes(u_window)

    def cell_witness():  # from the fill's rows: no array of the grid's size
        free = u_cells[u_soft == FREE]
        return _nearest_cell(free, grid, q) if free.shape[0] else None

    def point_witness():
        return _soft_free_centre(obj, centres, hand.soft_radii, grid, u_cells[u_soft != BLOCKED], err, s.soft_polys)

    _decide_soft(
        verdict,
        reasons,
        q_refuted=q_refuted,
        cage_soft_blocked=caged and not np.any(soft_classes(over_cells)[1] != BLOCKED),
        escapes=escapes,
        cell_witness=cell_witness,
        q_soft=s.q_soft if s.q_free else None,
        err=err,
        point_witness=point_witness,
    )
    _explain_undecided_pose(verdict, reasons)
    rigid_full = Embedded(rigid.cls, (i0, j0), FREE)
    classified = rigid.classified_cells + soft.classified_cells
    if not eq10:
        part = _RigidPart(caged, escapes, escape_start, None, None, q_over, in_u, None)
        return _result_without_eq10(
            s,
            verdict,
            reasons,
            rigid_full,
            soft.cls,
            part,
            "not computed",
            escape_start=escape_start,
            classified_cells=classified,
        )
    over_s, under_s, n_reached = _label_soft(soft.cls, grid.periodic)
    n_soft_ics = _decide_eq10(
        obj, centres, hand.soft_radii, grid, soft.cls, over_s, err, q, verdict, reasons, s.soft_polys
    )
    _decide_grasp(verdict, reasons)
    volumes, components = _eq10_summary(
        grid, caged, escapes, in_u.count(), q_over.count(), over_s, under_s, n_reached, n_soft_ics
    )
    return GridCheck(
        s.d,
        grid,
        verdict,
        reasons,
        volumes,
        components,
        q,
        s.clearances,
        time.perf_counter() - s.start,
        rigid_full,
        soft.cls,
        q_over,
        escape_start,
        soft_over=over_s,
        q_under=in_u,
        classified_cells=classified,
    )


def _reaches_coarse_escape(cells: np.ndarray, grid: GridSpec, coarse: GridSpec, reach: Components) -> bool:
    """Whether some cell of ``cells`` (on ``grid``) lies inside a coarse cell joined to Q_dist.

    ``reach`` are the coarse grid's surely free cells, face-connected; those of a component that touches
    the border are joined to Q_dist. Such a fine cell is surely free, joined to q_obj by fine surely free cells,
    and inside a coarse cell that is surely free throughout and joined to
    Q_dist by coarse surely free cells: together, an escape path.
    """
    idx = np.argwhere(cells)
    if idx.size == 0:
        return False
    eps = 1e-9
    lo_x = grid.x_lo + idx[:, 0] * grid.cell_mm
    lo_y = grid.y_lo + idx[:, 1] * grid.cell_mm
    ci = np.floor((lo_x - coarse.x_lo) / coarse.cell_mm + eps).astype(np.int64)
    cj = np.floor((lo_y - coarse.y_lo) / coarse.cell_mm + eps).astype(np.int64)
    ci_hi = np.floor((lo_x + grid.cell_mm - coarse.x_lo) / coarse.cell_mm - eps).astype(np.int64)
    cj_hi = np.floor((lo_y + grid.cell_mm - coarse.y_lo) / coarse.cell_mm - eps).astype(np.int64)
    th_lo = grid.theta_lo_deg + idx[:, 2] * grid.cell_deg - grid.cell_deg / 2
    th_lo = th_lo - coarse.theta_lo_deg  # angles from the coarse grid's first cell centre
    ck = np.floor((th_lo + coarse.cell_deg / 2) / coarse.cell_deg + eps).astype(np.int64)
    ck_hi = np.floor((th_lo + grid.cell_deg + coarse.cell_deg / 2) / coarse.cell_deg - eps).astype(np.int64)
    inside = (ci == ci_hi) & (cj == cj_hi) & (ck == ck_hi) & (ci >= 0) & (cj >= 0) & (ci < coarse.nx) & (cj < coarse.ny)
    if not np.any(inside):
        return False
    rows = np.column_stack([ci[inside], cj[inside], ck[inside] % coarse.ntheta])
    return bool(np.any(reach.touches_border[reach.label_at(rows)]))


def _result_without_eq10(
    s: Setting,
    verdict: dict,
    reasons: dict,
    rigid: Embedded,
    soft_cls,
    part: _RigidPart,
    why: str,
    *,
    escape_start=None,
    classified_cells: int | None = None,
) -> GridCheck:
    """The result of a check that leaves Eq. 10 undecided (``why``: on a sub-window, or not asked for)."""
    verdict["eq10_soft_ics_empty"] = UNKNOWN
    reasons["eq10_soft_ics_empty"] = why
    _decide_grasp(verdict, reasons)
    vol = s.grid.cell_volume
    caged = part.caged
    volumes = {
        "unit": "mm^2 deg",
        "q_component": {
            "lower": float(part.in_u.count()) * vol if caged else None,
            "upper": float(part.q_over.count()) * vol if caged else None,
            "reaches_q_dist": None,
        },
        "soft_ics": {"lower": None, "upper": None},
    }
    return GridCheck(
        s.d,
        s.grid,
        verdict,
        reasons,
        volumes,
        {},
        s.q,
        s.clearances,
        time.perf_counter() - s.start,
        rigid,
        soft_cls,
        part.q_over,
        escape_start,
        q_dist_reach=part.q_dist_reach,
        q_under=part.in_u,
        classified_cells=classified_cells,
    )


def check_scenario(
    scenario,
    d: float,
    *,
    resolution: float | None = None,
    angle_resolution: float | None = None,
    memory_budget_gb: float | None = None,
) -> GridCheck:
    """Run :func:`check_setting` on a :class:`~verify.scenario.Scenario` at hand parameter ``d`` (mm).

    Resolutions default to the scenario's ``[grid]`` table, then to 0.5 mm and 0.5 degrees.
    """
    g = scenario.grid

    def given(*values):
        return next(v for v in values if v is not None)

    return check_setting(
        scenario.object_model(),
        scenario.hand(),
        d,
        scenario.pose,
        resolution=given(resolution, g.get("resolution"), DEFAULT_RESOLUTION_MM),
        angle_resolution=given(angle_resolution, g.get("angle_resolution"), DEFAULT_ANGLE_RESOLUTION_DEG),
        memory_budget_gb=given(memory_budget_gb, g.get("memory_budget_gb"), DEFAULT_MEMORY_BUDGET_GB),
    )
