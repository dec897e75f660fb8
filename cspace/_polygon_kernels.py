"""Private numba kernels: signed clearance between a placed polygon and polygon fingers, and certified cells.

No input checks here: :mod:`cspace.clearance` (``PolygonFingers``, ``classify``, ``clearance``)
validates and converts the inputs; the classifiers of :mod:`cspace._kernels` (whole grids, on-demand
fills, refinement, energy leaves) call :func:`_polygons_class` and :func:`_polygons_clearance` for the
polygon fingers of a hand, after its disc fingers. Lengths are mm, angles radians.

Edge rows
---------
A polygon (object part or finger, holes and several parts allowed) is an array of shape
``(n_edges, 7)``: ``(x0, y0, x1, y1, mx, my, h)``, each edge's ends, its midpoint and its half
length. Inside-ness is by the even-odd rule over all rows, as in :mod:`cspace._kernels` (whose
``_signed_distance`` reads the first four columns and so takes these rows too). The object's rows are
in its own frame (reference point at the origin, every point within ``part_radius`` of it); the
fingers' rows are in the world frame, all fingers' rows one after another, finger ``f`` the rows
``offsets[f]:offsets[f + 1]``, described by ``circles[f] = (cx, cy, r, err, pad, ix, iy, ri)``: inside its
bounding circle ``(cx, cy, r)``, holding the inscribed circle ``(ix, iy, ri)``, with ``err`` its
polygonization error and ``pad`` a rounding radius (the finger is the polygon grown by ``pad``, see below).
The kernels take them as one tuple ``polys = (rows, offsets, circles, buf, tbuf, values, meta)``, with
two scratch buffers: ``buf`` of at least the most rows of one finger, ``tbuf`` of at least one more than
the most rows of a finger or of the object (each thread its own); ``values, meta`` are the part's
distance table for its disc fingers (:mod:`cspace.distance_field`; no rows: none), read by
:func:`cspace._kernels._field_class`. A finger is taken into the object's frame
(``R(-theta) (p - (x, y))``) once per configuration it is measured at.

The signed clearance ``v(A, B)``
--------------------------------
For the placed object ``A`` and a finger ``B`` (closed polygons), :func:`_pair_clearance` returns
``v = min(0 if some edge of A properly crosses an edge of B, min over candidates p of s(p))`` where
the candidates are the points of one polygon's boundary measured against the other: every vertex,
and, on an edge that properly crosses edges of the other polygon, the midpoints of the pieces into
which the crossings cut it; ``s(p)`` is the signed distance from ``p`` to the other polygon's
boundary (negative inside it). Then:

- ``v > 0`` exactly when ``A`` and ``B`` are disjoint, and then ``v = dist(A, B)``: with no proper
  crossing and no vertex on or inside the other polygon the boundaries are disjoint (a touching or
  overlapping pair of segments has an end on the other one), no ring of one lies inside the other,
  hence (each connected piece of ``int A & int B`` has a boundary point on a ring of one polygon
  inside the other) the polygons are disjoint; and the distance between two segments that do not
  cross is reached at an end of one of them.
- ``v < 0`` only when the interiors overlap: a candidate ``p`` of ``A``'s boundary strictly inside
  ``B`` has points of ``int A`` as near it as we like, inside the open ``int B`` (likewise with the
  roles swapped). Any translation ``t`` that separates them (interiors disjoint) must take ``p`` out
  of ``int B``, so ``|t| >= -v``: ``-v`` is a lower bound on the penetration depth (the least
  separating translation). Overlapping interiors always give ``v < 0`` (up to rounding): either
  some vertex is inside the other polygon, or edges cross properly and a piece of a crossing edge
  between two crossings (or a crossing and a vertex) lies inside.
- ``v = 0``: touching (or an overlap seen only at depth zero, which a proper crossing rules out).

A padded finger ``B + D(pad)`` (the polygon grown by ``pad``: a soft layer of that thickness, or a
rounded jaw) has the clearance ``v - pad``, with the same meaning: when ``v > pad`` it is the distance;
when ``0 < v <= pad`` the part is within ``pad`` of ``B`` and (distance being 1-Lipschitz under
translation) must move at least ``pad - v`` to leave the grown finger; when ``v <= 0`` a candidate at
depth ``-v`` inside ``B`` must move at least ``pad - v`` to be farther than ``pad`` from it. A disc
finger is the case of a point grown by its radius (classified by the cheaper disc code).

With a ``cap`` (> 0), only the class of ``v`` against ``+-cap`` is kept: any value whose magnitude
exceeds ``cap`` may be replaced by one of the same sign whose magnitude is between ``cap`` and the
true one (and a candidate farther than ``cap`` from the other polygon's bounding circle is not
measured), so ``v > cap``, ``v < -cap`` and ``|v| <= cap`` are decided exactly as for the unscreened
value. ``cap = inf`` measures everything.

Certified cells
---------------
Over a box ``[x, y, theta] +- [half_xy (x-y radius), half_theta]`` move linearly from its centre
``q_c`` to any of its points ``q``. Seen in the world, each point of the object (within
``part_radius`` ``R`` of its reference point) moves at most ``m_A = half_xy + R * half_theta``;
seen in the object's frame, each point of a finger whose bounding circle has centre at distance
``u`` from ``(x_c, y_c)`` and radius ``r`` moves at most ``m_B = half_xy + (u + r) * half_theta``
(``R(-theta)(p - xy) - R(-theta_c)(p - xy_c)`` is at most ``|xy - xy_c| + |p - xy_c| |theta - theta_c|``).
Along the path, each part of the motion moves the points by its share, so the shares add to at
most ``m = min(m_A, m_B)`` in the frame where the other polygon stands still. Then:

- the distance between the two sets drops by at most ``m``: so ``v(q_c) > m`` proves every ``q`` free;
- a point at depth ``d > m`` inside the standing polygon (its signed distance is 1-Lipschitz), or a
  standing point at depth ``d > m`` inside the moving polygon (whose boundary never comes nearer than
  ``d - m``, so it never crosses it), stays inside at depth ``> d - m``: ``v(q_c) < -m`` proves every
  ``q`` overlapping.

With ``extra`` added (polygonization errors of the object and the finger, each a sandwich: the true
shape contains the polygon eroded by the error and lies inside it dilated by it, which moves every
distance and depth by at most the error; plus a floating-point allowance), the per-finger bound is
``b_f = half_xy + min(R, u + r + pad) * half_theta + extra + err_f``: FREE when every finger's
``v - pad > b_f``, BLOCKED when one finger's ``v - pad < -b_f``, MIXED otherwise. A finger with
``u > R + r + pad + b_f`` is farther than ``b_f`` at the centre and is skipped. Before the pair, the
finger's bounding disc (radius ``r + pad``) and inscribed disc (``ri + pad``) are classified as disc
fingers (their own, smaller turn term): the finger lies in the first and holds the second, so the
bounding disc FREE proves the finger free and the inscribed disc BLOCKED proves it blocked.
"""

import math

import numpy as np
from numba import njit

from cspace._geometry_kernels import BLOCKED, FREE, MIXED, _signed_distance


@njit(cache=True)
def _bounded_signed_distance(px, py, rows, n, cap):
    """Signed distance (mm) from ``(px, py)`` to the boundary of ``rows[:n]``, negative inside, screened by ``cap``.

    An edge whose midpoint is farther than ``h + 2 cap`` is not measured (it is more than ``2 cap``
    away); the magnitude returned is ``min(d_near, 2 cap)``, which is at most the true distance and
    exceeds ``cap`` whenever the true distance does.
    """
    best2 = np.inf
    inside = False
    for e in range(n):
        x0 = rows[e, 0]
        y0 = rows[e, 1]
        x1 = rows[e, 2]
        y1 = rows[e, 3]
        if (y0 > py) != (y1 > py):
            if px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
        dx = px - rows[e, 4]
        dy = py - rows[e, 5]
        reach = rows[e, 6] + 2.0 * cap
        if dx * dx + dy * dy > reach * reach:
            continue
        ex = x1 - x0
        ey = y1 - y0
        qx = px - x0
        qy = py - y0
        length2 = ex * ex + ey * ey
        t = (qx * ex + qy * ey) / length2 if length2 > 0.0 else 0.0
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        qx -= t * ex
        qy -= t * ey
        d2 = qx * qx + qy * qy
        if d2 < best2:
            best2 = d2
    d = min(math.sqrt(best2), 2.0 * cap)
    return -d if inside else d


@njit(cache=True)
def _crossing_parameter(ax0, ay0, ax1, ay1, bx0, by0, bx1, by1):
    """Parameter ``t`` in (0, 1) along segment ``a`` where it properly crosses segment ``b``, else -1."""
    ex = ax1 - ax0
    ey = ay1 - ay0
    o1 = ex * (by0 - ay0) - ey * (bx0 - ax0)
    o2 = ex * (by1 - ay0) - ey * (bx1 - ax0)
    if not ((o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0)):
        return -1.0
    fx = bx1 - bx0
    fy = by1 - by0
    o3 = fx * (ay0 - by0) - fy * (ax0 - bx0)
    o4 = fx * (ay1 - by0) - fy * (ax1 - bx0)
    if not ((o3 > 0.0 and o4 < 0.0) or (o3 < 0.0 and o4 > 0.0)):
        return -1.0
    return o3 / (o3 - o4)


@njit(cache=True)
def _boundary_pass(p_rows, n_p, q_rows, n_q, qcx, qcy, qr, cap, tbuf, search):
    """Least screened signed distance to polygon ``q`` over the candidates of ``p``'s boundary.

    Candidates: every vertex of ``p`` (each edge's first end) within ``qr + cap`` of ``q``'s bounding
    circle ``(qcx, qcy, qr)`` (one farther is more than ``cap`` from ``q``), and on each edge of ``p``
    that properly crosses edges of ``q``, the midpoints of the pieces between consecutive crossings
    and ends (only when ``search``: crossings are looked for). Returns ``(least value, whether some
    edge crossed)``; ``tbuf`` holds at least ``n_q`` crossing parameters.
    """
    best = np.inf
    crossed = False
    reach = qr + cap
    for e in range(n_p):
        x0 = p_rows[e, 0]
        y0 = p_rows[e, 1]
        dx = x0 - qcx
        dy = y0 - qcy
        if dx * dx + dy * dy <= reach * reach:
            v = _bounded_signed_distance(x0, y0, q_rows, n_q, cap)
            if v < best:
                best = v
        if not search:
            continue
        mx = p_rows[e, 4]
        my = p_rows[e, 5]
        h = p_rows[e, 6]
        dx = mx - qcx
        dy = my - qcy
        rr = h + qr
        if dx * dx + dy * dy > rr * rr:
            continue
        x1 = p_rows[e, 2]
        y1 = p_rows[e, 3]
        k = 0
        for f in range(n_q):
            dx = mx - q_rows[f, 4]
            dy = my - q_rows[f, 5]
            rr = h + q_rows[f, 6]
            if dx * dx + dy * dy > rr * rr:
                continue
            t = _crossing_parameter(x0, y0, x1, y1, q_rows[f, 0], q_rows[f, 1], q_rows[f, 2], q_rows[f, 3])
            if t > 0.0:
                # insertion into the sorted tbuf[:k]
                i = k
                while i > 0 and tbuf[i - 1] > t:
                    tbuf[i] = tbuf[i - 1]
                    i -= 1
                tbuf[i] = t
                k += 1
        if k == 0:
            continue
        crossed = True
        prev = 0.0
        for i in range(k + 1):
            nxt = tbuf[i] if i < k else 1.0
            t = 0.5 * (prev + nxt)
            v = _bounded_signed_distance(x0 + t * (x1 - x0), y0 + t * (y1 - y0), q_rows, n_q, cap)
            if v < best:
                best = v
            prev = nxt
    return best, crossed


@njit(cache=True)
def _pair_clearance(a_rows, part_radius, b_rows, n_b, bcx, bcy, br, cap, tbuf):
    """Signed clearance ``v`` (mm) of the object ``a_rows`` and one finger ``b_rows[:n_b]``, both in the object's frame.

    ``(bcx, bcy, br)`` is the finger's bounding circle in the object's frame; the object lies within
    ``part_radius`` of the origin. See the module docstring for what ``v`` is and what ``cap`` keeps.
    """
    v1, c1 = _boundary_pass(a_rows, a_rows.shape[0], b_rows, n_b, bcx, bcy, br, cap, tbuf, True)
    if v1 < -cap:
        return v1
    # A proper crossing of an edge of A with an edge of B is one of B with A: the second pass looks for
    # crossings (for the depths along B's crossing edges) only when the first one found some.
    v2, c2 = _boundary_pass(b_rows, n_b, a_rows, a_rows.shape[0], 0.0, 0.0, part_radius, cap, tbuf, c1)
    v = min(v1, v2)
    if c1 and v > 0.0:
        v = 0.0
    return v


@njit(cache=True)
def _finger_into_frame(x, y, c, s, f_rows, r0, r1, buf):
    """Rows ``f_rows[r0:r1]`` (world) taken into the frame of the object at ``(x, y)`` turned by theta, in ``buf``."""
    n = r1 - r0
    for i in range(n):
        for j in range(3):
            wx = f_rows[r0 + i, 2 * j] - x
            wy = f_rows[r0 + i, 2 * j + 1] - y
            buf[i, 2 * j] = c * wx + s * wy
            buf[i, 2 * j + 1] = -s * wx + c * wy
        buf[i, 6] = f_rows[r0 + i, 6]
    return n


@njit(cache=True)
def _polygons_clearance(x, y, c, s, a_rows, part_radius, polys):
    """Least signed clearance (mm) over the polygon fingers ``polys`` at one configuration, unscreened (+inf: none)."""
    f_rows, offsets, circles, buf, tbuf = polys[0], polys[1], polys[2], polys[3], polys[4]
    best = np.inf
    for f in range(circles.shape[0]):
        n = _finger_into_frame(x, y, c, s, f_rows, offsets[f], offsets[f + 1], buf)
        ux = circles[f, 0] - x
        uy = circles[f, 1] - y
        v = (
            _pair_clearance(a_rows, part_radius, buf, n, c * ux + s * uy, -s * ux + c * uy, circles[f, 2], np.inf, tbuf)
            - circles[f, 4]
        )
        if v < best:
            best = v
    return best


@njit(cache=True)
def _polygons_class(x, y, c, s, a_rows, part_radius, polys, half_xy, half_theta, extra):
    """Certified class (FREE, MIXED, BLOCKED) of the box about ``(x, y, theta)`` against the polygon fingers.

    ``c, s`` are cos, sin of the box's centre angle; the bound per finger is the module docstring's.
    """
    f_rows, offsets, circles, buf, tbuf = polys[0], polys[1], polys[2], polys[3], polys[4]
    all_free = True
    for f in range(circles.shape[0]):
        ux = circles[f, 0] - x
        uy = circles[f, 1] - y
        u = math.sqrt(ux * ux + uy * uy)
        r = circles[f, 2]
        pad = circles[f, 4]
        b = half_xy + min(part_radius, u + r + pad) * half_theta + extra + circles[f, 3]
        if u > part_radius + r + pad + b:
            continue
        # Two disc tests first (a disc finger's bound, module docstring): the finger lies inside its
        # bounding disc and holds its inscribed disc, so the bounding disc free, or the inscribed one
        # blocked, decides it at the cost of one signed distance each.
        b_disc = half_xy + min(part_radius, u) * half_theta + extra + circles[f, 3]
        if _signed_distance(c * ux + s * uy, -s * ux + c * uy, a_rows) - r - pad > b_disc:
            continue
        ix = circles[f, 5] - x
        iy = circles[f, 6] - y
        b_in = half_xy + min(part_radius, math.sqrt(ix * ix + iy * iy)) * half_theta + extra + circles[f, 3]
        if _signed_distance(c * ix + s * iy, -s * ix + c * iy, a_rows) - circles[f, 7] - pad < -b_in:
            return BLOCKED
        n = _finger_into_frame(x, y, c, s, f_rows, offsets[f], offsets[f + 1], buf)
        v = _pair_clearance(a_rows, part_radius, buf, n, c * ux + s * uy, -s * ux + c * uy, r, b + pad, tbuf) - pad
        if v < -b:
            return BLOCKED
        if v <= b:
            all_free = False
    return FREE if all_free else MIXED
