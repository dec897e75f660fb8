"""Slow, obviously-correct references for the numba kernels and the periodic labelling (tests only).

Nothing here is fast or clever: geometry is placed with shapely and measured
with shapely; components are found by breadth-first search over explicit
neighbour lists. Lengths are mm, angles degrees.
"""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np
import shapely.affinity
from shapely.geometry import Point

__all__ = ["place", "naive_clearance", "naive_clearance_grid", "naive_components", "naive_minimax"]


def place(geom, x: float, y: float, theta_deg: float):
    """``geom`` turned by ``theta_deg`` degrees about the origin, then moved by ``(x, y)`` mm."""
    turned = shapely.affinity.rotate(geom, theta_deg, origin=(0.0, 0.0))
    return shapely.affinity.translate(turned, x, y)


def _clearance_of_placed(placed, centres, radii) -> float:
    boundary = placed.boundary
    best = np.inf
    for (cx, cy), r in zip(
        np.asarray(centres, dtype=float).reshape(-1, 2), np.asarray(radii, dtype=float).reshape(-1), strict=False
    ):
        p = Point(cx, cy)
        d = boundary.distance(p)
        signed = -d if placed.covers(p) else d
        best = min(best, signed - r)
    return float(best)


def naive_clearance(geom, centres, radii, x: float, y: float, theta_deg: float) -> float:
    """Smallest signed clearance (mm) between ``geom`` placed at ``(x, y, theta_deg)`` and the discs.

    For each disc: the distance from its centre to the placed polygon's
    boundary, negated when the centre lies in the polygon, minus its radius.
    """
    return _clearance_of_placed(place(geom, x, y, theta_deg), centres, radii)


def naive_clearance_grid(geom, centres, radii, grid) -> np.ndarray:
    """:func:`naive_clearance` at every cell centre of ``grid``, shape ``(nx, ny, ntheta)``."""
    out = np.empty(grid.shape)
    for k, th in enumerate(grid.thetas_deg):
        turned = shapely.affinity.rotate(geom, float(th), origin=(0.0, 0.0))
        for i, x in enumerate(grid.xs):
            for j, y in enumerate(grid.ys):
                out[i, j, k] = _clearance_of_placed(
                    shapely.affinity.translate(turned, float(x), float(y)), centres, radii
                )
    return out


def naive_components(mask: np.ndarray, full: bool):
    """Label ``mask`` by breadth-first search; the last axis (theta) wraps around.

    ``full`` selects the 26 neighbours (offsets in {-1, 0, 1}^3 but 0), else the
    6 face neighbours. Returns ``(labels, count)`` with labels 0 outside the mask
    and 1..count inside, numbered in no particular order.
    """
    mask = np.asarray(mask, dtype=bool)
    nx, ny, nt = mask.shape
    if full:
        offsets = [o for o in itertools.product((-1, 0, 1), repeat=3) if o != (0, 0, 0)]
    else:
        offsets = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    labels = np.zeros(mask.shape, dtype=np.int64)
    count = 0
    for start in zip(*np.nonzero(mask), strict=True):
        if labels[start]:
            continue
        count += 1
        labels[start] = count
        queue = deque([start])
        while queue:
            i, j, k = queue.popleft()
            for di, dj, dk in offsets:
                a, b, c = i + di, j + dj, (k + dk) % nt
                if 0 <= a < nx and 0 <= b < ny and mask[a, b, c] and not labels[a, b, c]:
                    labels[a, b, c] = count
                    queue.append((a, b, c))
    return labels, count


def naive_minimax(allowed: np.ndarray, cost: np.ndarray, seed, full: bool) -> float:
    """Least threshold ``T`` such that the allowed cells of cost <= T join ``seed`` to the x/y border.

    Tries every distinct cost in increasing order and floods from the seed by breadth-first
    search over explicit neighbour lists (theta periodic); inf when no threshold joins them.
    """
    nx, ny, nt = allowed.shape
    steps = [s for s in itertools.product((-1, 0, 1), repeat=3) if any(s) and (full or sum(map(abs, s)) == 1)]
    for t in np.unique(cost[allowed]):
        ok = allowed & (cost <= t)
        if not ok[tuple(seed)]:
            continue
        seen = {tuple(seed)}
        queue = deque([tuple(seed)])
        while queue:
            i, j, k = queue.popleft()
            if i in (0, nx - 1) or j in (0, ny - 1):
                return float(t)
            for di, dj, dk in steps:
                c = (i + di, j + dj, (k + dk) % nt)
                if 0 <= c[0] < nx and 0 <= c[1] < ny and c not in seen and ok[c]:
                    seen.add(c)
                    queue.append(c)
    return float("inf")
