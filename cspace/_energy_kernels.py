"""Private numba kernel of :mod:`cspace.energy`: the minimax (bottleneck) path over grid cells.

:func:`cspace.energy.minimax_path` validates and converts its inputs (a mask of allowed cells, the
separable cell costs, seed cells and their costs) and reads the chain off the returned parents. No
input checks here.
"""

import heapq

import numpy as np
from numba import njit


@njit(cache=True)
def _minimax(allowed, cost_x, cost_y, cost_t, seeds, seed_cost, full, want_parents):
    """Least, over chains of allowed cells from a seed to the x/y border, of the largest cell cost.

    A cell's cost is ``max(cost_x[i] + cost_y[j] + cost_t[k], seed_cost)`` for a seed, else
    ``cost_x[i] + cost_y[j] + cost_t[k]``. Theta (last axis) is periodic. Best-first search on the
    bottleneck value (Dijkstra with ``max`` in place of ``+``): cells leave the heap in order of
    their bottleneck, so the first border cell to leave it ends the search. Returns the
    bottleneck (inf: no border cell is reachable), the flat index of that border cell (-1) and,
    with ``want_parents``, each reached cell's parent (-1 for a seed; size 0 otherwise).
    """
    nx, ny, nt = allowed.shape
    n = nx * ny * nt
    best = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.uint8)
    parents = np.full(n if want_parents else 0, -1, dtype=np.int64)
    heap = [(np.inf, np.int64(0))]
    heap.pop()
    for s in range(seeds.shape[0]):
        i, j, k = seeds[s, 0], seeds[s, 1], seeds[s, 2]
        if not allowed[i, j, k]:
            continue
        c = max(cost_x[i] + cost_y[j] + cost_t[k], seed_cost[s])
        f = (i * ny + j) * nt + k
        if c < best[f]:
            best[f] = c
            heapq.heappush(heap, (c, np.int64(f)))
    while len(heap) > 0:
        c, f = heapq.heappop(heap)
        if done[f]:
            continue
        done[f] = 1
        k = f % nt
        j = (f // nt) % ny
        i = f // (nt * ny)
        if i == 0 or j == 0 or i == nx - 1 or j == ny - 1:
            return c, f, parents
        for di in range(-1, 2):
            a = i + di
            if a < 0 or a >= nx:
                continue
            for dj in range(-1, 2):
                b = j + dj
                if b < 0 or b >= ny:
                    continue
                for dk in range(-1, 2):
                    steps = abs(di) + abs(dj) + abs(dk)
                    if steps == 0 or (not full and steps > 1):
                        continue
                    e = (k + dk) % nt
                    if not allowed[a, b, e]:
                        continue
                    g = (a * ny + b) * nt + e
                    if done[g]:
                        continue
                    cg = max(c, cost_x[a] + cost_y[b] + cost_t[e])
                    if cg < best[g]:
                        best[g] = cg
                        if want_parents:
                            parents[g] = f
                        heapq.heappush(heap, (cg, np.int64(g)))
    return np.inf, np.int64(-1), parents
