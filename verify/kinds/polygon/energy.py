"""Certified bounds on a rigid polygon's escape energy under gravity, refined where they are decided.

The escape energy (energy-bounded caging, Mahler et al., RA-L 2016) is ``m g0`` times the least, over
continuous paths of free configurations from q_obj to ``Q_dist`` (the window's border, Eqs. 3-9), of the
highest height ``h`` of the centre of mass on the path, minus ``h(q_obj)``. Heights are bounded exactly
over each box of configurations (:func:`cspace.energy.height_bounds`; the centre of mass's offset turns
with theta). Classes are certified (FREE: every configuration of the closed box is free; BLOCKED: none
is), at every level of splitting: a split child's class is the intersection of two certified enclosures
of each finger's clearance over its box (:func:`cspace._energy_kernels._classify_leaf`): the certified
kernel's (the centre's clearance +- half its x-y diagonal + ``min(R, u)`` times half its angle width +
the polygonization error), and one that holds at every angle (the part lies within ``R`` of its
reference point and has signed distance ``-inner`` there, the signed distance is 1-Lipschitz, so at a
point at distance ``|w|`` from the reference point it lies in ``[|w| - R, |w| - inner]``). Where both
are sound, so is their intersection; for a disc-like part the second makes a box's class independent of
its angle width.

Lower bound (a proof). Take any cover of the window by closed boxes (the grid's cells, some split
into 2 x 2 x 2, 2 x 2 x 1 or 1 x 1 x 2 children, recursively: the *leaves*). A free path from q_obj
to ``Q_dist`` visits a sequence of leaves, consecutive ones meeting (the path is continuous and the boxes
closed; theta periodic), none BLOCKED (each holds a free point of the path), the first holding q_obj and
the last touching the border. On each the path's highest point is at least the leaf's least height. So
``h_lo = min over such chains of (the chain's highest least-height)`` is at most the path's highest
height, for every path: ``max(h_lo, h(q_obj)) - h(q_obj)`` bounds the climb from below. This holds for
any cover, so splitting (whatever aimed it) keeps it a proof. No chain at all: a cage (Eqs. 7-9),
infinite energy.

Upper bound (a witness). A chain of FREE leaves, consecutive ones meeting, from the leaf holding q_obj
(or, on the unsplit grid, from a cell a free straight segment joins to q_obj,
:func:`verify.kinds.polygon.check.linked_cells`) to the border is a free path: from q_obj to a point
shared by the first two boxes, to the second's centre, to a point shared with the third, ..., each
segment inside one box (a box is convex). On it the centre of mass is no higher than the largest height
over its leaves. The least such chain gives ``h_hi``; the path is the witness.

Refinement (:func:`cspace.energy.refine_height_bounds`). Both bounds are computed on the leaves; the
leaves that decide the lower bound (the MIXED leaves where the lowest possibly-free passage crosses,
whose least height is near the bottleneck, settled by the search or just above it beside the bottleneck,
and q_obj's leaf while it is not FREE) are split and the bounds recomputed, until they are within
``--tolerance`` (0.1 mm of climb, or 1 % of it, whichever is larger) or the cell budget, the time limit
or the finest level stops it (the result names it). The same splitting brings FREE leaves close to that
passage, so the upper bound's chain runs near it. Only *where* and *how* to split is a choice (a leaf is
halved in x and y, in theta or in all three, by each axis's share of its uncertainty: the split need not
be 2 x 2 x 2, the children still cover the parent's closed box); every bound is one of the two
statements above on the current cover.

Symmetry: a check of a k-fold symmetric object has theta period 360/k, each cell standing for its k
images. With the centre of mass off the reference point the height is not symmetric, so the classes are
repeated over the whole turn first (each image has its image's classes: the object is symmetric) and
each cell is bounded at its own angles; a split child is classified at its own angle.

Energies are ``m g0 h`` (:func:`cspace.energy.energy_mj`); lengths mm, angles degrees.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from cspace.clearance import BLOCKED, FREE, classifier_inputs
from cspace.energy import EnergyLimits, com_height, height_bounds, minimax_path, refine_height_bounds
from cspace.symmetry import rotational_symmetry
from verify.energy import EscapeEnergy
from verify.kinds.polygon.check import grid_error, linked_cells
from verify.verdicts import PROVEN, Witness

__all__ = ["escape_energy"]

_AXES = ("x_mm", "y_mm", "theta_deg")
#: The refinement's tolerance and budget when none is given (frozen: one instance serves every call).
_DEFAULT_LIMITS = EnergyLimits()
#: Bytes a cell of the energy's grid takes in its searches (classes, heights, search arrays).
_BYTES_PER_CELL = 40


def _box_max(hi, i0, i1, j0, j1, ks) -> float:
    """Largest height over the box of cells ``[i0, i1] x [j0, j1] x ks`` (mm)."""
    hx, hy, ht = hi
    return float(hx[min(i0, i1) : max(i0, i1) + 1].max() + hy[min(j0, j1) : max(j0, j1) + 1].max() + ht[list(ks)].max())


def _unfolded(cls: np.ndarray, grid, com, memory_gb: float, angle_cell_deg: float):
    """The classes and grid over the whole turn when the centre of mass is off the reference point.

    Each image of a cell has the cell's class (the object is symmetric). Consecutive cells are merged
    ``m`` at a time (``m`` dividing the whole turn's cells, the merged cell at most ``angle_cell_deg``)
    when they have the same class, which is then the merged box's class; a grid of one cell per
    period (a disc) is so merged into cells of about ``angle_cell_deg``. Returns ``(cls, grid,
    unfolded)``; unchanged when the centre of mass is on the reference point (the height does not
    depend on theta), the grid spans 360 degrees already, or the whole turn would exceed ``memory_gb``.
    """
    order = max(1, round(360.0 / grid.period_deg))
    if order == 1 or math.hypot(float(com[0]), float(com[1])) == 0.0:
        return cls, grid, False
    n = grid.ntheta * order
    m = max(d for d in range(1, n + 1) if n % d == 0 and (d == 1 or d * grid.cell_deg <= angle_cell_deg + 1e-9))
    if grid.n_cells * order // m * _BYTES_PER_CELL > memory_gb * 1e9:
        return cls, grid, False
    whole = np.tile(cls, (1, 1, order))
    if m > 1:
        # The merged cell is centred on the middle of its m cells: theta_lo moves by (m - 1)/2 cells.
        blocks = whole.reshape(grid.nx, grid.ny, n // m, m)
        if np.all(blocks == blocks[..., :1]):
            whole = np.ascontiguousarray(blocks[..., 0])
        else:
            m = 1
    theta_lo = grid.theta_lo_deg + (m - 1) / 2 * grid.cell_deg
    spec = dataclasses.replace(grid, ntheta=n // m, cell_deg=grid.cell_deg * m, period_deg=360.0, theta_lo_deg=theta_lo)
    return whole, spec, True


def _coarse(cls, grid, q, lo, hi, margin, part_radius):
    """The grid's own bounds (absolute heights, mm) and the upper chain: (value_lo, value_hi, chain)."""
    i0, j0, k0 = grid.cell_of(*q)
    value_lo, _ = minimax_path(cls != BLOCKED, lo, [(i0, j0, k0)], full=True)
    if math.isinf(value_lo):
        return value_lo, math.inf, None
    seeds = linked_cells(cls, grid, q, margin, part_radius)
    if not seeds:
        return value_lo, math.inf, None
    seed_costs = []
    for i, j, k in seeds:
        dk = (k - k0 + grid.ntheta // 2) % grid.ntheta - grid.ntheta // 2
        seed_costs.append(_box_max(hi, i0, i, j0, j, {k0, (k0 + dk) % grid.ntheta}))
    value_hi, chain = minimax_path(cls == FREE, hi, seeds, seed_costs, full=False, want_path=True)
    return value_lo, value_hi, chain


def _coarse_path(grid, q, chain) -> np.ndarray:
    """The polyline from q through the centres of a face-adjacent chain of cells, theta unwrapped."""
    points = np.column_stack([grid.xs[chain[:, 0]], grid.ys[chain[:, 1]], grid.thetas_deg[chain[:, 2]]])
    steps = np.diff(np.concatenate([[q[2]], points[:, 2]]))
    steps = (steps + grid.period_deg / 2) % grid.period_deg - grid.period_deg / 2
    points[:, 2] = q[2] + np.cumsum(steps)
    return np.vstack([np.asarray(q, dtype=float), points])


def escape_energy(
    obj,
    hand,
    native,
    q,
    gravity: dict,
    *,
    scenario: str = "",
    limits: EnergyLimits | None = _DEFAULT_LIMITS,
    memory_gb: float = 4.0,
    angle_cell_deg: float = 0.0,
    progress=None,
) -> EscapeEnergy:
    """Bounds on the escape energy at the setting of the check ``native`` (a ``GridCheck``), refined.

    Parameters
    ----------
    obj : ObjectModel
    hand : Hand
        The hand at ``native.d``.
    native : GridCheck
        A whole-window check (its ``rigid_class`` over ``grid``, theta periodic).
    q : tuple of float
        q_obj, ``(x mm, y mm, theta deg)``.
    gravity : dict
        ``down`` (unit vector), ``mass_g`` (g), ``com`` (mm, object frame), as in ``Scenario.gravity``.
    limits : EnergyLimits or None
        Tolerance and budget of the refinement (:class:`cspace.energy.EnergyLimits`); None: the grid's
        bounds alone, unrefined.
    memory_gb : float
        The whole turn's classes (an off-centre centre of mass on a symmetric object) are built only
        within this budget.
    angle_cell_deg : float
        The whole turn's cells are merged up to this size, degrees (0: not merged).

    Returns
    -------
    EscapeEnergy
    """
    start = time.perf_counter()
    down, com, mass = gravity["down"], gravity["com"], gravity["mass_g"]
    h_q = float(com_height([q], down, com)[0]) + 0.0  # no -0.0
    inf = math.inf
    if native.verdict["q_obj_free"] != PROVEN or native.rigid_class.size == 0:
        raise ValueError(
            f"no escape energy at d = {native.d:g} mm: q_obj is not proven free ({native.reasons['q_obj_free']})"
        )
    if not native.grid.periodic:
        raise ValueError("the escape energy needs a whole-window check (theta periodic)")
    cls, grid, unfolded = _unfolded(native.rigid_class, native.grid, com, memory_gb, angle_cell_deg)
    resolution = {"cell_mm": grid.cell_mm, "cell_deg": grid.cell_deg}

    def result(lo, hi, why_lo, why_hi, witness=None, refinement=None, target=math.nan, limited_by=""):
        e = EscapeEnergy(
            scenario,
            native.d,
            lo,
            hi,
            mass,
            tuple(down),
            tuple(com),
            h_q,
            resolution,
            {"lower": why_lo, "upper": why_hi},
            witness,
            time.perf_counter() - start,
            target_mm=target,
            limited_by=limited_by,
            refinement=refinement or {},
        )
        return e

    lo, hi = height_bounds(grid, down, com)
    order = rotational_symmetry(obj.rigid, obj.soft)
    err = grid_error(obj, order)
    value_lo, value_hi, chain = _coarse(cls, grid, q, lo, hi, native.q_clearance["rigid"] - err, obj.radius)
    if math.isinf(value_lo):
        why = "no chain of possibly free cells joins q_obj to Q_dist: a cage"
        return result(inf, inf, why, why)
    why_lo = (
        "the least, over chains of possibly free cells (26-connected) from q_obj to Q_dist, of the "
        "highest least-height of a cell"
    )
    path = None if chain is None else _coarse_path(grid, q, chain)
    why_hi = (
        "no chain of surely free cells joins q_obj to Q_dist: refine"
        if chain is None
        else f"a chain of {len(chain)} face-adjacent surely free cells from q_obj to Q_dist, each at its largest height"
    )
    refinement: dict = {}
    target, limited_by = math.nan, ""
    if limits is not None:
        part = classifier_inputs(
            obj.rigid, hand.centres(native.d), hand.rigid_radii, err, polygons=hand.rigid_polygons(native.d)
        )
        r = refine_height_bounds(cls, grid, part, down, com, q, limits, upper=value_hi, progress=progress)
        value_lo = max(value_lo, r.lower)
        how = (
            f"after {r.rounds} rounds of splitting the deciding cells ({r.split_cells} split cells, down to "
            f"{r.finest_cell_mm:.4g} mm x {r.finest_cell_deg:.4g} deg)"
        )
        if math.isinf(r.lower):  # splitting closed every chain: a cage after all
            why = "no chain of possibly free refined cells joins q_obj to Q_dist: a cage " + how
            return result(inf, inf, why, why)
        why_lo = (
            "the least, over chains of possibly free refined cells (closed boxes meeting) from q_obj to "
            "Q_dist, of the highest least-height of a cell " + how
        )
        if r.path is not None and r.upper <= value_hi:
            value_hi, path = r.upper, r.path
            why_hi = (
                f"a chain of {r.upper_cells} surely free refined cells (closed boxes meeting) from q_obj to "
                f"Q_dist, each at its largest height {how}"
            )
        climb_lo = max(value_lo, h_q) - h_q
        target = limits.target(climb_lo)
        limited_by = "" if r.reached_tolerance else r.limited_by
        refinement = {
            "rounds": r.rounds,
            "split_cells": r.split_cells,
            "finest_cell_mm": r.finest_cell_mm,
            "finest_cell_deg": r.finest_cell_deg,
            "seconds": round(r.seconds, 4),
            "whole_turn": unfolded,
        }
    h_lo = max(value_lo, h_q) - h_q + 0.0  # no -0.0
    if path is None:
        return result(h_lo, inf, why_lo, why_hi, None, refinement, target, limited_by)
    h_hi = max(value_hi, h_q) - h_q + 0.0
    exact = hand.clearance(obj.rigid, native.d, path)
    heights = com_height(path, down, com)
    witness = Witness(
        "escape path: every cell surely free, the centre of mass at most h_hi above q_obj",
        _AXES,
        tuple(tuple(float(v) for v in p) for p in path),
        float(exact.min()),
        {"highest_vertex_height_mm": float(heights.max() - h_q)},
    )
    return result(h_lo, h_hi, why_lo, why_hi, witness, refinement, target, limited_by)
