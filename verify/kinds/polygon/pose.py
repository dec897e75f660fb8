"""The pose tolerance of a rigid polygon's grasp: the largest box of initial poses around q_obj in its cage.

A box ``[x +- a] x [y +- a] x [theta +- a / R]`` around q_obj (``R`` the rigid
part's radius about its origin, so that no point of the object moves by more
than about ``(1 + sqrt 2) a`` mm inside the box) is inside q_obj's cage when
every configuration in it is free: the box is convex and holds q_obj, so it
lies in q_obj's component of ``C_free``, and an object placed anywhere in it
is caged exactly as at q_obj (same component, same soft-deformation verdict).
Two certified ways to see a box free: every cell it meets is surely free
(FREE), or it lies in q_obj's exact free ball (the clearance changes by at
most ``hypot(dx, dy) + R |dtheta|``). The larger is reported. Lengths mm, angles degrees.
"""

from __future__ import annotations

import math

import numpy as np

from cspace.clearance import FREE
from cspace.tolerances import CLEARANCE_SLACK_MM
from verify.kinds.polygon.check import grid_error
from verify.verdicts import PROVEN

__all__ = ["pose_box"]


def _box_free(cls: np.ndarray, grid, q, a: float, b_deg: float) -> bool:
    """Whether every cell that the open box ``q +- (a, a, b_deg)`` meets is FREE."""
    eps = 1e-12
    i0 = math.floor((q[0] - a - grid.x_lo) / grid.cell_mm + eps)
    i1 = math.ceil((q[0] + a - grid.x_lo) / grid.cell_mm - eps) - 1
    j0 = math.floor((q[1] - a - grid.y_lo) / grid.cell_mm + eps)
    j1 = math.ceil((q[1] + a - grid.y_lo) / grid.cell_mm - eps) - 1
    if i0 < 0 or j0 < 0 or i1 >= grid.nx or j1 >= grid.ny:
        return False
    # theta cell k spans theta_lo + (k -+ 1/2) cell_deg.
    u0 = (q[2] - b_deg - grid.theta_lo_deg) / grid.cell_deg + 0.5
    u1 = (q[2] + b_deg - grid.theta_lo_deg) / grid.cell_deg + 0.5
    k0, k1 = math.floor(u0 + eps), math.ceil(u1 - eps) - 1
    if k1 - k0 + 1 >= grid.ntheta:
        ks = np.arange(grid.ntheta)
    else:
        ks = np.arange(k0, k1 + 1) % grid.ntheta
    return bool(np.all(cls[i0 : i1 + 1, j0 : j1 + 1][:, :, ks] == FREE))


def pose_box(result, obj, q) -> dict:
    """The pose tolerance at a check (a :class:`~verify.verdicts.CheckResult` of the polygon kind).

    Returns
    -------
    dict
        ``xy_mm`` (a, mm), ``theta_deg`` (a / R in degrees), ``by`` (``"cells"`` or ``"free ball"``)
        and ``reason``; 0 when the grasp is not proven.
    """
    native = result.native
    if result.verdict["grasp"] != PROVEN or native is None:
        return {"xy_mm": 0.0, "theta_deg": 0.0, "by": None, "reason": f"the grasp is {result.verdict['grasp']}"}
    R = obj.radius
    grid = native.grid
    err = grid_error(obj, max(1, round(360.0 / grid.period_deg))) + CLEARANCE_SLACK_MM
    ball = max(0.0, (native.q_clearance["rigid"] - err) / (1.0 + math.sqrt(2.0)))
    lo, hi = 0.0, 0.5 * grid.cell_mm * max(grid.nx, grid.ny)
    if _box_free(native.rigid_class, grid, q, 1e-9, math.degrees(1e-9 / R)):
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if _box_free(native.rigid_class, grid, q, mid, math.degrees(mid / R)):
                lo = mid
            else:
                hi = mid
    a, by = (lo, "cells") if lo >= ball else (ball, "free ball")
    return {
        "xy_mm": a,
        "theta_deg": math.degrees(a / R),
        "by": by,
        "reason": (
            "every cell the box meets is surely free"
            if by == "cells"
            else f"inside q_obj's exact free ball (clearance {native.q_clearance['rigid']:.4f} mm)"
        ),
    }
