"""Private numba kernel of :mod:`cspace.paths`: breadth-first search over face-adjacent free cells.

:func:`cspace.paths.escape_path` converts its inputs (a boolean mask of free cells, an int64 start cell)
and reads the chain off the returned parents.
"""

import numpy as np
from numba import njit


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
