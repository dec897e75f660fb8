"""Certified bounds on a rigid polygon's escape energy under gravity, from one check's cell classes.

Lower bound (a proof). Every continuous path of free configurations from
q_obj to ``Q_dist`` passes through a chain of possibly free cells (FREE or
MIXED), consecutive cells sharing at least a corner (full, 26-connectivity;
theta periodic), ending in a border cell. On each cell the centre of mass is
no lower than the cell's least height (:func:`cspace.energy.height_bounds`,
exact over the x, y, theta box: the centre of mass's offset turns with theta).
So the least, over such chains, of their highest least-height bounds the
path's highest point from below: ``h_lo = max(minimax, h(q_obj)) - h(q_obj)``.
No chain at all: q_obj is caged (Eqs. 7-9) and the escape energy is infinite.

Upper bound (a witness). A chain of surely free cells (FREE), consecutive
cells sharing a face, from a cell that a free straight segment joins to q_obj
(:func:`verify.kinds.polygon.check.linked_cells`) to the border is a free path
(the polyline through the cell centres); on it the centre of mass is no higher
than the largest height over its cells (the first segment: over the box
spanning q_obj's cell and the first cell). The least such chain gives
``h_hi``; the chain is returned as the witness path.

Energies are ``m g0 h`` (:func:`cspace.energy.energy_mj`); lengths mm, angles degrees.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cspace.clearance import BLOCKED, FREE, clearance
from cspace.energy import com_height, height_bounds, minimax_path
from verify.energy import EscapeEnergy
from verify.kinds.polygon.check import grid_error, linked_cells
from verify.verdicts import PROVEN, Witness

__all__ = ["escape_energy"]

_AXES = ("x_mm", "y_mm", "theta_deg")


def _box_max(hi, i0, i1, j0, j1, ks) -> float:
    """Largest height over the box of cells ``[i0, i1] x [j0, j1] x ks`` (mm)."""
    hx, hy, ht = hi
    return float(hx[min(i0, i1) : max(i0, i1) + 1].max() + hy[min(j0, j1) : max(j0, j1) + 1].max() + ht[list(ks)].max())


def escape_energy(obj, hand, native, q, gravity: dict, *, scenario: str = "") -> EscapeEnergy:
    """Bounds on the escape energy at the setting of the check ``native`` (a ``GridCheck``).

    Parameters
    ----------
    obj : ObjectModel
    hand : Hand
    native : GridCheck
        A whole-window check (its ``rigid_class`` over ``grid``, theta periodic).
    q : tuple of float
        q_obj, ``(x mm, y mm, theta deg)``.
    gravity : dict
        ``down`` (unit vector), ``mass_g`` (g), ``com`` (mm, object frame), as in ``Scenario.gravity``.

    Returns
    -------
    EscapeEnergy
    """
    start = time.perf_counter()
    grid = native.grid
    down, com, mass = gravity["down"], gravity["com"], gravity["mass_g"]
    h_q = float(com_height([q], down, com)[0]) + 0.0  # no -0.0
    resolution = {"cell_mm": grid.cell_mm, "cell_deg": grid.cell_deg}
    inf = math.inf

    def result(lo, hi, why_lo, why_hi, witness=None):
        return EscapeEnergy(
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
        )

    if native.verdict["q_obj_free"] != PROVEN or native.rigid_class.size == 0:
        raise ValueError(
            f"no escape energy at d = {native.d:g} mm: q_obj is not proven free ({native.reasons['q_obj_free']})"
        )
    if not grid.periodic:
        raise ValueError("the escape energy needs a whole-window check (theta periodic)")
    cls = native.rigid_class
    lo, hi = height_bounds(grid, down, com)
    i0, j0, k0 = grid.cell_of(*q)
    # Lower bound: possibly free cells at their least height, full connectivity.
    value_lo, _ = minimax_path(cls != BLOCKED, lo, [(i0, j0, k0)], full=True)
    if math.isinf(value_lo):
        why = "no chain of possibly free cells joins q_obj to Q_dist: a cage"
        return result(inf, inf, why, why)
    h_lo = max(value_lo, h_q) - h_q
    why_lo = (
        "the least, over chains of possibly free cells (26-connected) from q_obj to Q_dist, of the "
        "highest least-height of a cell"
    )
    # Upper bound: surely free cells at their largest height, face connectivity, from the cells linked to q_obj.
    err = grid_error(obj, max(1, round(360.0 / grid.period_deg)))
    seeds = linked_cells(cls, grid, q, native.q_clearance["rigid"] - err, obj.radius)
    if not seeds:
        return result(h_lo, inf, why_lo, "no surely free cell is joined to q_obj by a free segment: refine")
    seed_costs = []
    for i, j, k in seeds:
        dk = (k - k0 + grid.ntheta // 2) % grid.ntheta - grid.ntheta // 2
        seed_costs.append(_box_max(hi, i0, i, j0, j, {k0, (k0 + dk) % grid.ntheta}))
    value_hi, chain = minimax_path(cls == FREE, hi, seeds, seed_costs, full=False, want_path=True)
    if math.isinf(value_hi):
        return result(h_lo, inf, why_lo, "no chain of surely free cells joins q_obj to Q_dist: refine")
    assert chain is not None  # a finite cost comes with its chain
    h_hi = max(value_hi, h_q) - h_q
    points = np.column_stack([grid.xs[chain[:, 0]], grid.ys[chain[:, 1]], grid.thetas_deg[chain[:, 2]]])
    steps = np.diff(np.concatenate([[q[2]], points[:, 2]]))
    steps = (steps + grid.period_deg / 2) % grid.period_deg - grid.period_deg / 2
    points[:, 2] = q[2] + np.cumsum(steps)
    path = np.vstack([np.asarray(q, dtype=float), points])
    exact = clearance(obj.rigid, hand.centres(native.d), hand.rigid_radii, path)
    heights = com_height(path, down, com)
    witness = Witness(
        "escape path: every cell surely free, the centre of mass at most h_hi above q_obj",
        _AXES,
        tuple(tuple(float(v) for v in p) for p in path),
        float(exact.min()),
        {"highest_vertex_height_mm": float(heights.max() - h_q)},
    )
    why_hi = f"a chain of {len(chain)} face-adjacent surely free cells from q_obj to Q_dist, each at its largest height"
    return result(h_lo, h_hi, why_lo, why_hi, witness)
