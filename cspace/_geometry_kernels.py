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
