"""Private numba kernels: containment margin of a cross-section in the jaw window, and its search.

No input checks here: :mod:`cspace.jaws` validates and converts its inputs,
then calls these. Lengths are mm, angles radians. The window ``W`` (see
:mod:`cspace.jaws`) is described by ``L`` (height of the box between the tips
at ``y = 0`` and the upper part at ``y = L``), ``wh = T + d_tip / 2`` (half
width of the box) and ``g = d_tip / 2`` (half width of the tip gap, a slot
open downwards). Its complement is five convex obstacles: the half-planes
``y > L``, ``x > wh``, ``x < -wh`` and the quadrants under the tips
``{x > g, y < 0}`` and ``{x < -g, y < 0}``.

The margin of a placed cross-section ``S`` is ``m = min_{s in S} F(s)`` with
``F = min(L - y, wh - x, x + wh, max(g - x, y), max(x + g, y))``: ``F`` is
1-Lipschitz, positive outside the closed obstacles and negative inside the
open ones, so ``m > 0`` means ``S`` lies in the interior of ``W``, ``m < 0``
that a point of ``S`` lies outside ``W``, and ``m`` changes by at most ``delta``
when every point of ``S`` moves by at most ``delta``.
"""

import math

import numpy as np
from numba import njit

POLYGON = 0
DISC = 1


@njit(cache=True, inline="always")
def _poly_margin(x, y, c, s, vx, vy, L, wh, g):
    """Margin (mm) of the convex polygon ``(vx, vy)`` (body frame) placed at ``(x, y)``, turned by theta.

    ``c, s`` are cos(theta), sin(theta). The half-plane terms are support
    functions; each quadrant term ``min_S max(u, v)`` (``u, v`` linear) is
    attained at a vertex of ``S`` or where the crease ``u = v`` crosses an edge.
    """
    n = vx.shape[0]
    max_y = -np.inf
    min_x = np.inf
    max_x = -np.inf
    q_right = np.inf
    q_left = np.inf
    for k in range(n):
        k2 = k + 1 if k + 1 < n else 0
        X = x + c * vx[k] - s * vy[k]
        Y = y + s * vx[k] + c * vy[k]
        X2 = x + c * vx[k2] - s * vy[k2]
        Y2 = y + s * vx[k2] + c * vy[k2]
        max_y = max(max_y, Y)
        min_x = min(min_x, X)
        max_x = max(max_x, X)
        q_right = min(q_right, max(g - X, Y))
        q_left = min(q_left, max(X + g, Y))
        # right tip, crease g - X = Y
        h1 = g - X - Y
        h2 = g - X2 - Y2
        if (h1 > 0.0) != (h2 > 0.0):
            t = h1 / (h1 - h2)
            xi = X + t * (X2 - X)
            yi = Y + t * (Y2 - Y)
            q_right = min(q_right, max(g - xi, yi))
        # left tip, crease X + g = Y
        h1 = X + g - Y
        h2 = X2 + g - Y2
        if (h1 > 0.0) != (h2 > 0.0):
            t = h1 / (h1 - h2)
            xi = X + t * (X2 - X)
            yi = Y + t * (Y2 - Y)
            q_left = min(q_left, max(xi + g, yi))
    return min(L - max_y, wh - max_x, min_x + wh, q_right, q_left)


@njit(cache=True, inline="always")
def _disc_quadrant(u_c, y, R):
    """``min max(u, v)`` over the disc of radius ``R`` where ``u = u_c - dx``, ``v = y + dy``.

    ``(dx, dy)`` ranges over the disc's offsets from its centre. The minimum is
    where ``u`` is least (offset ``(R, 0)``) if ``v <= u`` there, where ``v`` is
    least (offset ``(0, -R)``) if ``u <= v`` there, else at an end of the
    crease chord ``u = v``.
    """
    if y <= u_c - R:
        return u_c - R
    if u_c <= y - R:
        return y - R
    # crease: u_c - dx = y + dy, i.e. dx + dy = u_c - y; points of the disc on it.
    r2 = 1.0 / math.sqrt(2.0)
    delta = (u_c - y) * r2  # signed distance of the crease line from the centre along (1, 1)/sqrt2
    h = math.sqrt(max(R * R - delta * delta, 0.0))
    dx = delta * r2 + h * r2  # the chord end with the largest dx, where u is least
    return u_c - dx


@njit(cache=True, inline="always")
def _disc_margin(x, y, R, L, wh, g):
    """Margin (mm) of the disc of radius ``R`` centred at ``(x, y)``."""
    m = min(L - y - R, wh - x - R, x + wh - R)
    m = min(m, _disc_quadrant(g - x, y, R))  # right tip: max(g - X, Y)
    m = min(m, _disc_quadrant(g + x, y, R))  # left tip, mirrored: max(g + X, Y)
    return m


@njit(cache=True, inline="always")
def _margin(kind, x, y, th, vx, vy, radius, L, wh, g):
    if kind == DISC:
        return _disc_margin(x, y, radius, L, wh, g)
    return _poly_margin(x, y, math.cos(th), math.sin(th), vx, vy, L, wh, g)


@njit(cache=True)
def margins(kind, poses, vx, vy, radius, L, wh, g, out):
    """Margin (mm) at each pose ``(x mm, y mm, theta rad)`` of ``poses`` (shape ``(n, 3)``), into ``out``."""
    for n in range(poses.shape[0]):
        out[n] = _margin(kind, poses[n, 0], poses[n, 1], poses[n, 2], vx, vy, radius, L, wh, g)


@njit(cache=True)
def search(kind, vx, vy, radius, rmax, L, wh, g, lo, half, counts, max_depth, extra, witness, stats):
    """Branch and bound over ``(x, y, theta)`` boxes for a pose with the cross-section inside ``W``.

    The coarse cells have centres ``lo + (2 i + 1) half`` for ``i < counts``
    per axis (``lo``, ``half``, ``counts`` of length 3; theta in radians).
    A box with centre margin ``m`` and bound ``b = sqrt(hx^2 + hy^2) + rmax *
    htheta + extra`` is FREE when ``m > b`` (every pose in it fits: stop, its
    centre is written to ``witness``), BLOCKED when ``m < -b`` (no pose in it
    fits), else split in two along each axis (theta only when ``half[2] > 0``)
    down to ``max_depth`` levels; a box still undecided there counts as unknown.

    Returns 1 (a FREE box was found), 0 (every box is BLOCKED) or -1 (no FREE
    box, some unknown). ``stats`` gets ``[boxes visited, unknown boxes, deepest level]``.
    """
    split_theta = half[2] > 0.0
    nchild = 8 if split_theta else 4
    cap = (max_depth + 1) * nchild + 1
    sx = np.empty(cap)
    sy = np.empty(cap)
    st = np.empty(cap)
    sd = np.empty(cap, dtype=np.int64)
    visited = 0
    unknown = 0
    deepest = 0
    for i in range(counts[0]):
        for j in range(counts[1]):
            for k in range(counts[2]):
                top = 0
                sx[0] = lo[0] + (2 * i + 1) * half[0]
                sy[0] = lo[1] + (2 * j + 1) * half[1]
                st[0] = lo[2] + (2 * k + 1) * half[2]
                sd[0] = 0
                top = 1
                while top > 0:
                    top -= 1
                    cx = sx[top]
                    cy = sy[top]
                    ct = st[top]
                    depth = sd[top]
                    visited += 1
                    if depth > deepest:
                        deepest = depth
                    scale = 0.5**depth
                    hx = half[0] * scale
                    hy = half[1] * scale
                    ht = half[2] * scale
                    m = _margin(kind, cx, cy, ct, vx, vy, radius, L, wh, g)
                    b = math.sqrt(hx * hx + hy * hy) + rmax * ht + extra
                    if m > b:
                        witness[0] = cx
                        witness[1] = cy
                        witness[2] = ct
                        stats[0] = visited
                        stats[1] = unknown
                        stats[2] = deepest
                        return 1
                    if m < -b:
                        continue
                    if depth >= max_depth:
                        unknown += 1
                        continue
                    qx = 0.5 * hx
                    qy = 0.5 * hy
                    qt = 0.5 * ht
                    for a in range(nchild):
                        sx[top] = cx + (qx if a & 1 else -qx)
                        sy[top] = cy + (qy if a & 2 else -qy)
                        st[top] = ct + ((qt if a & 4 else -qt) if split_theta else 0.0)
                        sd[top] = depth + 1
                        top += 1
    stats[0] = visited
    stats[1] = unknown
    stats[2] = deepest
    return 0 if unknown == 0 else -1
