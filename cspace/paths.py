"""Escape paths: a chain of face-adjacent surely-free cells from q_obj to Q_dist.

Every cell of the chain is free throughout and consecutive cells share a face,
so the polyline through their centres (theta taken the short way round the
period) is a path of free configurations: the witness of an escape.
"""

from __future__ import annotations

import numpy as np

from cspace._path_kernels import _bfs
from cspace.clearance import FREE
from cspace.grid import GridSpec

__all__ = ["escape_path"]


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
    path = np.column_stack([grid.xs[idx[:, 0]], grid.ys[idx[:, 1]], grid.thetas_deg[idx[:, 2]]])
    steps = np.diff(path[:, 2])
    steps = (steps + grid.period_deg / 2) % grid.period_deg - grid.period_deg / 2
    path[1:, 2] = path[0, 2] + np.cumsum(steps)
    return path
