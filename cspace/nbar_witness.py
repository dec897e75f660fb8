"""Candidate witness loops by local optimization: a heuristic whose every output is re-checked exactly.

Near a transition the closed loops that surround both fingers and clear them form a tiny set, which
the branch-and-bound of :mod:`cspace.nbar_search` reaches only after many boxes. A loop that is a
witness at a nearby opening, or the explicit stadium loop, is usually close to one: this module moves
such a seed to a configuration of (locally) largest clearance by sequential quadratic programming
(``scipy.optimize.minimize``, SLSQP) over the centroid (mm) and the first ``n - 2`` link directions,
the last two closing the loop exactly by a circle intersection. Nothing here is a proof: the caller
(:func:`cspace.nbar_search.checked_witness`) evaluates the candidate exactly, and a candidate that
fails is discarded. Lengths are mm, angles radians inside.
"""

from __future__ import annotations

import math

import numpy as np

from cspace.nbar import LoopParameters, finger_centres, is_simple, loop_vertices, winding_number
from cspace.tolerances import CLOSURE_MIN_NORM

__all__ = ["closed_vertices", "seed_parameters", "optimize_clearance"]


def closed_vertices(p: LoopParameters, x, sign: float):
    """Joints (n x 2, mm) of the loop with centroid ``x[:2]`` (mm) and directions ``x[2:]`` of links 0..n-3.

    Links ``n-2`` and ``n-1`` close the loop: ``u(phi_{n-2}) = -S'/2 + sign * sqrt(1 - |S'|^2/4) rot90(S'/|S'|)``
    with ``S' = sum_{j <= n-3} u(phi_j)``. Returns None when ``|S'|`` is not in ``(0, 2]`` (no closure).
    """
    phis = np.asarray(x[2:], dtype=float)
    sx, sy = np.cos(phis).sum(), np.sin(phis).sum()
    s = math.hypot(sx, sy)
    if not CLOSURE_MIN_NORM < s <= 2.0:
        return None
    gamma = math.atan2(sy, sx)
    beta = math.acos(-s / 2.0)
    return loop_vertices(p, x[:2], np.append(phis, gamma + sign * beta))


def seed_parameters(v):
    """``(x, sign)`` of :func:`closed_vertices` that reproduce the joints ``v`` (n x 2, mm) of a closed loop."""
    v = np.asarray(v, dtype=float)
    n = len(v)
    edges = np.roll(v, -1, axis=0) - v
    phis = np.arctan2(edges[:, 1], edges[:, 0])
    sx, sy = np.cos(phis[: n - 2]).sum(), np.sin(phis[: n - 2]).sum()
    # the branch whose u(phi_{n-2}) lies on the side of S' that the seed's link n-2 does
    sign = 1.0 if (sx * math.sin(phis[n - 2]) - sy * math.cos(phis[n - 2])) >= 0 else -1.0
    return np.concatenate([v.mean(axis=0), phis[: n - 2]]), sign


def _distances(v, cen):
    """Distances (mm) from each centre to each link, flattened (vectorized segment distance)."""
    a = v
    b = np.roll(v, -1, axis=0)
    ab = b - a
    ll = np.maximum((ab * ab).sum(axis=1), 1e-300)
    out = []
    for c in cen:
        s = np.clip(((c - a) * ab).sum(axis=1) / ll, 0.0, 1.0)
        q = a + s[:, None] * ab - c
        out.append(np.hypot(q[:, 0], q[:, 1]))
    return np.concatenate(out)


def _surrounds(v, cen) -> bool:
    return (
        v is not None and bool(np.all(np.isfinite(v))) and is_simple(v) and all(winding_number(v, c) != 0 for c in cen)
    )


def optimize_clearance(
    p: LoopParameters,
    seed,
    d: float,
    rho: float,
    *,
    rounds: int = 12,
    step_mm: float = 4.0,
    step_deg: float = 8.0,
    max_iter: int = 40,
):
    """A closed loop near ``seed`` (joints, mm) of locally larger clearance at opening ``d`` (mm).

    Maximizes ``t`` subject to ``dist(c_f, link_i) - rho >= t`` for both fingers and every link
    (SLSQP), within ``step_mm`` of the centroid and ``step_deg`` of each direction per round (so the
    loop cannot jump off the fingers), recentred for up to ``rounds`` rounds while a round improves
    and the loop stays simple and around both fingers. Returns the joints (n x 2, mm) of the best
    such configuration met (the closed seed itself when nothing improves), or None when the seed
    does not close. A heuristic: the caller must check the result exactly.
    """
    from scipy.optimize import minimize

    cen = finger_centres(d)
    x, sign = seed_parameters(seed)
    best = closed_vertices(p, x, sign)
    if best is None:
        return None
    best_t = float(_distances(best, cen).min() - rho)
    scale = np.concatenate([[p.a, p.a], np.ones(len(x) - 2)])  # mm against radians
    step = np.concatenate([[step_mm / p.a] * 2, [math.radians(step_deg)] * (len(x) - 2)])

    def cons(z):
        v = closed_vertices(p, z[:-1] * scale, sign)
        if v is None:
            return np.full(2 * p.n, -1e3)
        return _distances(v, cen) - rho - z[-1]

    jac = np.append(np.zeros(len(x)), -1.0)
    for _ in range(rounds):
        z0 = np.append(x / scale, best_t)
        bounds = [(z - s, z + s) for z, s in zip(z0[:-1], step, strict=True)] + [(None, None)]
        try:
            res = minimize(
                lambda z: -z[-1],
                z0,
                jac=lambda z: jac,
                bounds=bounds,
                constraints=[{"type": "ineq", "fun": cons}],
                method="SLSQP",
                options={"maxiter": max_iter, "ftol": 1e-12},
            )
        except (ValueError, ArithmeticError):
            break
        xn = res.x[:-1] * scale
        v = closed_vertices(p, xn, sign)
        if not _surrounds(v, cen):
            break
        t = float(_distances(v, cen).min() - rho)
        if t <= best_t + 1e-9:
            break
        x, best, best_t = xn, v, t
    return best
