"""Private numba kernels of plane geometry shared by the other kernel modules: the point-segment distance.

One implementation serves the polygon's signed distance (:mod:`cspace._kernels`), the four-bar's
rhombus (:mod:`cspace._loop_kernels`) and the n-link loops (:mod:`cspace._nbar_kernels`: the nearest
parameter, from which they take the difference in their own operand order, so that their numbers
stay bit for bit what they were). Only kernel modules import this one; it checks no input.
Lengths are mm.

numba caches each kernel with the kernels it calls compiled in, keyed on the caller's own source
file: after changing a kernel here, clear ``cspace/__pycache__`` (or touch the kernel modules that
import it) so that their cached machine code is rebuilt.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def segment_parameter(px, py, ax, ay, bx, by):
    """The parameter ``s`` in [0, 1] of the point of segment ``ab`` nearest to ``p`` (0 for a point segment).

    The nearest point is ``a + s (b - a)``.
    """
    dx = bx - ax
    dy = by - ay
    length2 = dx * dx + dy * dy
    s = ((px - ax) * dx + (py - ay) * dy) / length2 if length2 > 0.0 else 0.0
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    return s


@njit(cache=True)
def segment_distance2(px, py, ax, ay, bx, by):
    """Squared distance (mm^2) from the point ``p`` to the segment ``ab``."""
    s = segment_parameter(px, py, ax, ay, bx, by)
    qx = (px - ax) - s * (bx - ax)
    qy = (py - ay) - s * (by - ay)
    return qx * qx + qy * qy


@njit(cache=True)
def segment_distance(px, py, ax, ay, bx, by):
    """Distance (mm) from the point ``p`` to the segment ``ab``."""
    return math.sqrt(segment_distance2(px, py, ax, ay, bx, by))


#: Cell classes of the certified classifiers.
FREE = np.int8(2)
MIXED = np.int8(1)
BLOCKED = np.int8(0)


@njit(cache=True, inline="always")
def _signed_distance(px, py, edges):
    """Signed distance (mm) from ``(px, py)`` to the boundary of the polygon ``edges``, negative inside.

    ``edges`` has a row per edge whose first four columns are ``(x0, y0, x1, y1)`` (mm); further
    columns (the edge rows of :mod:`cspace._polygon_kernels`) are not read. Inside-ness is by the
    even-odd rule over all rows.
    """
    best = np.inf
    inside = False
    for e in range(edges.shape[0]):
        x0 = edges[e, 0]
        y0 = edges[e, 1]
        x1 = edges[e, 2]
        y1 = edges[e, 3]
        d2 = segment_distance2(px, py, x0, y0, x1, y1)
        if d2 < best:
            best = d2
        if (y0 > py) != (y1 > py):
            if px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
    d = math.sqrt(best)
    return -d if inside else d
