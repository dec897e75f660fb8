"""Private numba kernels: a polygon's signed distance sampled exactly at the nodes of a square grid.

No input checks here: :mod:`cspace.distance_field` validates and calls these. Lengths are mm.

The table
---------
Node ``(i, j)`` is the point ``(x0 + i h, y0 + j h)``. Its value is the signed distance to the
polygon's boundary (negative inside, the even-odd rule of :func:`cspace._geometry_kernels._signed_distance`)
when that is less than ``band`` in magnitude, and ``+-band`` otherwise (the sign still exact): a
saturated value says only ``|sd| >= band``.

- The sign, row by row: the edges crossing the row's line (the same half-open rule as the point test)
  give their crossing abscissae, sorted once; a node is inside when an odd number of them lie strictly
  to its right.
- The distance, by buckets of side ``s``: every edge is listed in each bucket its bounding box meets.
  A point within ``k s`` of a node lies in a bucket at most ``k`` buckets away from the node's (in
  either axis), so once the rings ``0 .. k`` of buckets around the node have been searched, an edge
  nearer than ``k s`` has been seen: the least distance found is exact when it is at most ``k s``, and
  the search stops there, or at the first ring with ``k s >= band`` (saturated).
"""

import math

import numpy as np
from numba import njit, prange

from cspace._geometry_kernels import segment_distance2


@njit(cache=True, inline="always")
def _buckets_of(rows, e, bx0, by0, s, nbx, nby):
    """The buckets ``[a0, a1] x [b0, b1]`` that edge ``e``'s bounding box meets."""
    a0 = max(0, int(math.floor((min(rows[e, 0], rows[e, 2]) - bx0) / s)))
    a1 = min(nbx - 1, int(math.floor((max(rows[e, 0], rows[e, 2]) - bx0) / s)))
    b0 = max(0, int(math.floor((min(rows[e, 1], rows[e, 3]) - by0) / s)))
    b1 = min(nby - 1, int(math.floor((max(rows[e, 1], rows[e, 3]) - by0) / s)))
    return a0, a1, b0, b1


@njit(cache=True)
def bucket_edges(rows, bx0, by0, s, nbx, nby):
    """Edges listed per bucket (CSR): ``(starts, ids)``; bucket ``(a, b)`` is ``a * nby + b``."""
    n = rows.shape[0]
    counts = np.zeros(nbx * nby + 1, dtype=np.int64)
    for e in range(n):
        a0, a1, b0, b1 = _buckets_of(rows, e, bx0, by0, s, nbx, nby)
        for a in range(a0, a1 + 1):
            for b in range(b0, b1 + 1):
                counts[a * nby + b + 1] += 1
    starts = np.cumsum(counts)
    ids = np.empty(starts[-1], dtype=np.int64)
    fill = starts[:-1].copy()
    for e in range(n):
        a0, a1, b0, b1 = _buckets_of(rows, e, bx0, by0, s, nbx, nby)
        for a in range(a0, a1 + 1):
            for b in range(b0, b1 + 1):
                k = a * nby + b
                ids[fill[k]] = e
                fill[k] += 1
    return starts, ids


@njit(parallel=True, cache=True)
def build_field(rows, x0, y0, h, band, bx0, by0, s, nbx, nby, starts, ids, out):
    """The table of the module docstring into ``out`` (shape ``(nx, ny)``), rows of nodes in parallel."""
    nx, ny = out.shape
    n = rows.shape[0]
    rings = int(math.ceil(band / s)) + 1
    for j in prange(ny):
        py = y0 + j * h
        xs = np.empty(n)
        k = 0
        for e in range(n):
            ya = rows[e, 1]
            yb = rows[e, 3]
            if (ya > py) != (yb > py):
                xs[k] = rows[e, 0] + (py - ya) * (rows[e, 2] - rows[e, 0]) / (yb - ya)
                k += 1
        xs = np.sort(xs[:k])
        left = 0  # crossings at or left of the node: those not strictly to its right
        for i in range(nx):
            px = x0 + i * h
            while left < k and xs[left] <= px:
                left += 1
            inside = (k - left) % 2 == 1
            ca = int(math.floor((px - bx0) / s))
            cb = int(math.floor((py - by0) / s))
            best2 = np.inf
            for r in range(rings + 1):
                for a in range(ca - r, ca + r + 1):
                    if a < 0 or a >= nbx:
                        continue
                    step = 1 if (a == ca - r or a == ca + r) else 2 * r
                    b = cb - r
                    while b <= cb + r:
                        if 0 <= b < nby:
                            q = a * nby + b
                            for t in range(starts[q], starts[q + 1]):
                                e = ids[t]
                                d2 = segment_distance2(px, py, rows[e, 0], rows[e, 1], rows[e, 2], rows[e, 3])
                                if d2 < best2:
                                    best2 = d2
                        b += step if step > 0 else 1
                reach = r * s
                if best2 <= reach * reach or reach >= band:
                    break
            d = min(math.sqrt(best2), band)
            out[i, j] = -d if inside else d
