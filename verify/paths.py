"""Escape paths: a chain of face-adjacent surely-free cells from q_obj to Q_dist.

Every cell of the chain is free throughout and consecutive cells share a face,
so the polyline through their centres (theta taken the short way round the
period) is a path of free configurations: the witness of an escape.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from cspace.clearance import FREE
from cspace.grid import GridSpec

__all__ = ["escape_path"]


@njit(cache=True)
def _bfs(free, start):
    nx, ny, nt = free.shape
    n = nx * ny * nt
    parent = np.full(n, -2, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    s = (start[0] * ny + start[1]) * nt + start[2]
    parent[s] = -1
    queue[0] = s
    head, tail = 0, 1
    while head < tail:
        c = queue[head]
        head += 1
        k = c % nt
        j = (c // nt) % ny
        i = c // (nt * ny)
        if i == 0 or j == 0 or i == nx - 1 or j == ny - 1:
            return c, parent
        for m in range(6):
            a, b, e = i, j, k
            if m == 0:
                a = i - 1
            elif m == 1:
                a = i + 1
            elif m == 2:
                b = j - 1
            elif m == 3:
                b = j + 1
            elif m == 4:
                e = (k - 1) % nt
            else:
                e = (k + 1) % nt
            if a < 0 or b < 0 or a >= nx or b >= ny:
                continue
            if not free[a, b, e]:
                continue
            nb = (a * ny + b) * nt + e
            if parent[nb] != -2:
                continue
            parent[nb] = c
            queue[tail] = nb
            tail += 1
    return -1, parent


def escape_path(rigid_class: np.ndarray, grid: GridSpec, start_cell) -> np.ndarray | None:
    """Shortest chain of face-adjacent FREE cells from ``start_cell`` to the window border.

    Parameters
    ----------
    rigid_class : ndarray of int8, shape (nx, ny, ntheta)
        Cell classes of the rigid part.
    grid : GridSpec
    start_cell : tuple of int
        A FREE cell joined to q_obj.

    Returns
    -------
    ndarray, shape (n, 3), or None
        Configurations ``(x mm, y mm, theta deg)`` along the path, theta unwrapped
        (it may leave ``[0, period)``); None when no such chain exists.
    """
    free = rigid_class == FREE
    if not free[tuple(start_cell)]:
        return None
    end, parent = _bfs(free, np.asarray(start_cell, dtype=np.int64))
    if end < 0:
        return None
    nx, ny, nt = free.shape
    chain = []
    c = end
    while c >= 0:
        chain.append((c // (nt * ny), (c // nt) % ny, c % nt))
        c = parent[c]
    chain.reverse()
    idx = np.array(chain)
    path = np.column_stack([grid.xs[idx[:, 0]], grid.ys[idx[:, 1]], idx[:, 2] * grid.cell_deg])
    steps = np.diff(path[:, 2])
    steps = (steps + grid.period_deg / 2) % grid.period_deg - grid.period_deg / 2
    path[1:, 2] = path[0, 2] + np.cumsum(steps)
    return path
