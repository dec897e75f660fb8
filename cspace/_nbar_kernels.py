"""Private numba kernels of the n-link loops: the loop's geometry and bounds, and the box search.

The geometry kernels (distance from a point to a link, winding number, simplicity, joints from the
link directions, the stadium construction and the affine bounds) serve :mod:`cspace.nbar`, whose
public functions check their inputs and call them; the search kernels (box evaluation, witness
closing, depth-first search) serve :mod:`cspace.nbar_search`: :func:`cspace.nbar_search.search`
validates its inputs, builds the initial box, the weights and scratch arrays, then calls
:func:`_eval_box` and :func:`_run`. No input checks here. The soundness of every
pruning rule is argued in :mod:`cspace.nbar` (the bounds) and :mod:`cspace.nbar_search` (the search).
Lengths are mm, angles radians.
"""

import math

import numpy as np
from numba import njit

from cspace._geometry_kernels import segment_parameter
from cspace.tolerances import CLOSURE_MARGIN, CLOSURE_MIN_NORM, FLOAT_ALLOWANCE_MM, WITNESS_CLEARANCE_MM

# The removal rules' slack (FLOAT_ALLOWANCE_MM, mm), the closure rules' (CLOSURE_MARGIN) and a witness's
# least clearance (WITNESS_CLEARANCE_MM, mm) are cspace.tolerances'.


# ----------------------------------------------------------------------------- geometry of the loop
# (winding number, simplicity, joints from directions; point-segment distance: cspace._geometry_kernels)


@njit(cache=True)
def _segdist(px, py, ax, ay, bx, by):
    """Distance (mm) from ``p`` to the segment ``ab``: ``|a + s (b - a) - p|`` at the nearest parameter ``s``.

    The parameter is the shared :func:`cspace._geometry_kernels.segment_parameter`; the difference is
    taken in this operand order (not :func:`~cspace._geometry_kernels.segment_distance2`'s), which rounds
    differently in the last bit, so that the n-link loops' boxes and witnesses stay as they were.
    """
    s = segment_parameter(px, py, ax, ay, bx, by)
    qx = ax + s * (bx - ax) - px
    qy = ay + s * (by - ay) - py
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True)
def _winding(v, px, py):
    n = v.shape[0]
    w = 0
    for i in range(n):
        ax, ay = v[i, 0], v[i, 1]
        bx, by = v[(i + 1) % n, 0], v[(i + 1) % n, 1]
        cross = (bx - ax) * (py - ay) - (px - ax) * (by - ay)
        if cross == 0.0 and min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by):
            return 0
        if ay <= py:
            if by > py and cross > 0.0:
                w += 1
        elif by <= py and cross < 0.0:
            w -= 1
    return w


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    # Conservative: collinear or touching configurations count as meeting.
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    return (
        o1 * o2 <= 0.0
        and o3 * o4 <= 0.0
        and max(min(ax, bx), min(cx, dx)) <= min(max(ax, bx), max(cx, dx))
        and max(min(ay, by), min(cy, dy)) <= min(max(ay, by), max(cy, dy))
    )


@njit(cache=True)
def _simple(v):
    n = v.shape[0]
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_meet(
                v[i, 0],
                v[i, 1],
                v[(i + 1) % n, 0],
                v[(i + 1) % n, 1],
                v[j, 0],
                v[j, 1],
                v[(j + 1) % n, 0],
                v[(j + 1) % n, 1],
            ):
                return False
    return True


@njit(cache=True)
def _vertices(cx, cy, phis, W, a, out):
    n = W.shape[0]
    cosv = np.empty(n - 1)
    sinv = np.empty(n - 1)
    for j in range(n - 1):
        cosv[j] = math.cos(phis[j])
        sinv[j] = math.sin(phis[j])
    _vertices_cs(cx, cy, cosv, sinv, W, a, out)


@njit(cache=True)
def _vertices_cs(cx, cy, cosv, sinv, W, a, out):
    n = W.shape[0]
    for k in range(n):
        x = cx
        y = cy
        for j in range(n - 1):
            x += a * W[k, j] * cosv[j]
            y += a * W[k, j] * sinv[j]
        out[k, 0] = x
        out[k, 1] = y


@njit(cache=True)
def _stadium_point(s, d, R):
    """Point at arc length s (mm) along the stadium, from the top point (0, R) clockwise."""
    b = d / 2
    P = 2 * d + 2 * math.pi * R
    s = s % P
    if s < b:
        return s, R
    s -= b
    if s < math.pi * R:
        ang = math.pi / 2 - s / R
        return b + R * math.cos(ang), R * math.sin(ang)
    s -= math.pi * R
    if s < d:
        return b - s, -R
    s -= d
    if s < math.pi * R:
        ang = -math.pi / 2 - s / R
        return -b + R * math.cos(ang), R * math.sin(ang)
    s -= math.pi * R
    return -b + s, R


@njit(cache=True)
def _next_s(s, a, d, R):
    x0, y0 = _stadium_point(s, d, R)
    lo = s
    hi = s + a * 1.6  # arc <= (pi/2) chord on a convex curve
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        x, y = _stadium_point(mid, d, R)
        if math.hypot(x - x0, y - y0) < a:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True)
def _walk_gap(n, a, d, R):
    """Arc length covered by n - 1 chords of length a plus the chord back, minus the perimeter."""
    s = 0.0
    for _ in range(n):
        s = _next_s(s, a, d, R)
    return s - (2 * d + 2 * math.pi * R)


@njit(cache=True)
def _walk(n, a, d, R, out):
    s = 0.0
    for k in range(n):
        x, y = _stadium_point(s, d, R)
        out[k, 0] = x
        out[k, 1] = y
        s = _next_s(s, a, d, R)


@njit(cache=True)
def _angle_terms(mid, half, m, cosv, sinv, snv, cmv):
    """cos, sin of the box centre's directions; ``sin(min(h, pi/2))``, ``cos(min(h, pi)) - 1``."""
    for j in range(m):
        h = half[2 + j]
        cosv[j] = math.cos(mid[2 + j])
        sinv[j] = math.sin(mid[2 + j])
        snv[j] = math.sin(min(h, math.pi / 2))
        cmv[j] = math.cos(min(h, math.pi)) - 1.0


@njit(cache=True)
def _frame_ranges(nx, ny, hx, hy, coef, translate, cosv, sinv, snv, cmv):
    """Ranges of ``sum_j coef_j (u(phi_j) - u(phi_j^0)) (+ dc)`` along ``n`` and ``t = rot90(n)``.

    Exact identity: ``u(phi0 + delta) - u(phi0) = u'(phi0) sin(delta) + u(phi0) (cos(delta) - 1)``,
    with ``|sin delta| <= sin(min(h, pi/2))`` and ``cos(delta) - 1`` in ``[cos(min(h, pi)) - 1, 0]``
    for ``|delta| <= h`` (:func:`_angle_terms`). Returns ``(lo_n, hi_n, lo_t, hi_t)``.
    """
    tx = -ny
    ty = nx
    lo_n = 0.0
    hi_n = 0.0
    lo_t = 0.0
    hi_t = 0.0
    if translate:
        rn = abs(nx) * hx + abs(ny) * hy
        rt = abs(tx) * hx + abs(ty) * hy
        lo_n -= rn
        hi_n += rn
        lo_t -= rt
        hi_t += rt
    for j in range(coef.shape[0]):
        k = coef[j]
        if k == 0.0:
            continue
        sn = snv[j]
        cm = cmv[j]
        c = cosv[j]
        s = sinv[j]
        # u = (c, s), u' = (-s, c)
        an = k * (-s * nx + c * ny)
        bn = k * (c * nx + s * ny) * cm
        at = k * (-s * tx + c * ty)
        bt = k * (c * tx + s * ty) * cm
        lo_n += -abs(an) * sn + min(0.0, bn)
        hi_n += abs(an) * sn + max(0.0, bn)
        lo_t += -abs(at) * sn + min(0.0, bt)
        hi_t += abs(at) * sn + max(0.0, bt)
    return lo_n, hi_n, lo_t, hi_t


@njit(cache=True)
def _dist_upper(cfx, cfy, ax, ay, bx, by, i, i2, W, a, hx, hy, coef, cosv, sinv, snv, cmv):
    """Upper bound (mm) over the box of the distance from ``c_f`` to link (i, i2).

    The distance is at most that to the link's point at the parameter ``s`` closest at the
    box centre; that point is ``c + a sum_j ((1-s) W[i, j] + s W[i2, j]) u(phi_j)``, bounded
    term by term in the frame of ``c_f - x_s`` (:func:`_frame_ranges`). ``coef`` is scratch.
    """
    dx = bx - ax
    dy = by - ay
    s = segment_parameter(cfx, cfy, ax, ay, bx, by)
    x0 = ax + s * dx
    y0 = ay + s * dy
    D = math.hypot(cfx - x0, cfy - y0)
    if D > 0.0:
        nx = (cfx - x0) / D
        ny = (cfy - y0) / D
    else:
        nx = 1.0
        ny = 0.0
    for j in range(coef.shape[0]):
        coef[j] = a * ((1.0 - s) * W[i, j] + s * W[i2, j])
    lo_n, hi_n, lo_t, hi_t = _frame_ranges(nx, ny, hx, hy, coef, True, cosv, sinv, snv, cmv)
    along = max(abs(D - hi_n), abs(D - lo_n))
    perp = max(abs(lo_t), abs(hi_t))
    return math.sqrt(along * along + perp * perp)


@njit(cache=True)
def _closure_range(coef, cosv, sinv, snv, cmv):
    """Bounds of ``|sum_j u(phi_j)|`` over the box (``coef`` scratch of length n - 1)."""
    sx = 0.0
    sy = 0.0
    for j in range(coef.shape[0]):
        sx += cosv[j]
        sy += sinv[j]
        coef[j] = 1.0
    s0 = math.hypot(sx, sy)
    if s0 > 0.0:
        nx = sx / s0
        ny = sy / s0
    else:
        nx = 1.0
        ny = 0.0
    lo_n, hi_n, lo_t, hi_t = _frame_ranges(nx, ny, 0.0, 0.0, coef, False, cosv, sinv, snv, cmv)
    lower = max(0.0, s0 + lo_n)
    along = max(abs(s0 + hi_n), abs(s0 + lo_n))
    perp = max(abs(lo_t), abs(hi_t))
    return lower, math.sqrt(along * along + perp * perp)


# ----------------------------------------------------------------------------- box search


@njit(cache=True)
def _eval_box(lo, hi, n, a, W, absW, cen, rho, dirs, rays, ray_len, work, ordered):
    """(alive, score): alive unless a certified rule removes the box; score = centre clearance.

    ``work`` is scratch space, shape (9, 2 n + 2).
    """
    if ordered:  # link 0 has the smallest direction (symmetry reduction)
        for j in range(1, n - 1):
            if hi[2 + j] < lo[2]:
                return False, 0.0
    mid = work[0, : n + 1]
    half = work[1, : n + 1]
    for k in range(n + 1):
        mid[k] = (lo[k] + hi[k]) * 0.5
        half[k] = (hi[k] - lo[k]) * 0.5
    m = n - 1
    chord = work[2, :m]
    cosv = work[5, :m]
    sinv = work[6, :m]
    snv = work[7, :m]
    cmv = work[8, :m]
    _angle_terms(mid, half, m, cosv, sinv, snv, cmv)
    csum = 0.0
    sx = 0.0
    sy = 0.0
    for j in range(m):
        h = half[2 + j]
        if h > math.pi:
            h = math.pi
        chord[j] = 2.0 * math.sin(h * 0.5)
        csum += chord[j]
        sx += cosv[j]
        sy += sinv[j]
    s = math.sqrt(sx * sx + sy * sy)
    if abs(s - 1.0) > csum + CLOSURE_MARGIN:
        return False, 0.0
    coef = work[4, n : 2 * n - 1]
    s_lo, s_hi = _closure_range(coef, cosv, sinv, snv, cmv)
    if s_hi < 1.0 - CLOSURE_MARGIN or s_lo > 1.0 + CLOSURE_MARGIN:
        return False, 0.0
    v = work[3, : 2 * n].reshape((n, 2))
    _vertices_cs(mid[0], mid[1], cosv, sinv, W, a, v)
    hc = math.sqrt(half[0] * half[0] + half[1] * half[1])
    e = work[4, :n]
    for k in range(n):
        acc = hc
        for j in range(m):
            acc += a * absW[k, j] * chord[j]
        e[k] = acc
    score = 1e300
    for i in range(n):
        i2 = (i + 1) % n
        E = max(e[i], e[i2])
        for f in range(cen.shape[0]):
            dist = _segdist(cen[f, 0], cen[f, 1], v[i, 0], v[i, 1], v[i2, 0], v[i2, 1])
            if dist + E + FLOAT_ALLOWANCE_MM < rho:
                return False, 0.0
            if (
                dist < rho
                and _dist_upper(
                    cen[f, 0],
                    cen[f, 1],
                    v[i, 0],
                    v[i, 1],
                    v[i2, 0],
                    v[i2, 1],
                    i,
                    i2,
                    W,
                    a,
                    half[0],
                    half[1],
                    coef,
                    cosv,
                    sinv,
                    snv,
                    cmv,
                )
                + FLOAT_ALLOWANCE_MM
                < rho
            ):
                return False, 0.0
            if dist - rho < score:
                score = dist - rho
    # Rule 5: the 16 fixed directions, then per finger the outward normals of the centre's links (the
    # direction where the centre's hull comes closest to the disc); a direction the Lipschitz bound
    # cannot decide, where the centre itself misses the disc, gets the first-order bound.
    for w in range(dirs.shape[0] + 2 * n * cen.shape[0]):
        if w < dirs.shape[0]:
            wx = dirs[w, 0]
            wy = dirs[w, 1]
        else:
            q = w - dirs.shape[0]
            i = q % n
            i2 = (i + 1) % n
            lx = v[i2, 0] - v[i, 0]
            ly = v[i2, 1] - v[i, 1]
            ll = math.sqrt(lx * lx + ly * ly)
            if ll == 0.0:
                continue
            sg = 1.0 if (q // n) % 2 == 0 else -1.0
            wx = sg * ly / ll
            wy = -sg * lx / ll
        mx = -1e300
        m0 = -1e300
        for k in range(n):
            c0 = v[k, 0] * wx + v[k, 1] * wy
            val = c0 + e[k]
            if val > mx:
                mx = val
            if c0 > m0:
                m0 = c0
        for f in range(cen.shape[0]):
            if w >= dirs.shape[0] and f != (w - dirs.shape[0]) // (2 * n):
                continue
            target = cen[f, 0] * wx + cen[f, 1] * wy + rho
            if mx + FLOAT_ALLOWANCE_MM < target:
                return False, 0.0
            if (
                m0 < target
                and _support_upper(v, wx, wy, n, W, a, half[0], half[1], cosv, sinv, snv, cmv) + FLOAT_ALLOWANCE_MM
                < target
            ):
                return False, 0.0
    # Rule 6: a ray from a finger centre that no link can reach shows a winding number 0.
    for f in range(cen.shape[0]):
        for w in range(rays.shape[0]):
            ax = cen[f, 0] + rho * rays[w, 0]
            ay = cen[f, 1] + rho * rays[w, 1]
            bx = cen[f, 0] + ray_len * rays[w, 0]
            by = cen[f, 1] + ray_len * rays[w, 1]
            crossed = False
            for i in range(n):
                i2 = (i + 1) % n
                E = max(e[i], e[i2])
                if ordered and f == cen.shape[0] - 1:
                    # Rule 6' (orientation reduction): winding about c_+ positive, so some link
                    # crosses the ray counterclockwise: cross(w, u_i) >= 0 must be possible.
                    if i < m:
                        up = rays[w, 0] * sinv[i] - rays[w, 1] * cosv[i] + half[2 + i]
                    else:  # the last link's direction is -S when the loop closes; |S - S^0| <= csum
                        up = -(rays[w, 0] * sy - rays[w, 1] * sx) + csum
                    if up < -CLOSURE_MARGIN:
                        continue
                if _segseg(ax, ay, bx, by, v[i, 0], v[i, 1], v[i2, 0], v[i2, 1]) <= E + FLOAT_ALLOWANCE_MM:
                    crossed = True
                    break
            if not crossed:
                return False, 0.0
    return True, score


@njit(cache=True)
def _support_upper(v, wx, wy, n, W, a, hx, hy, cosv, sinv, snv, cmv):
    """Upper bound (mm) over the box of ``max_k p_k . w``, first order with exact remainder.

    ``p_k . w - p_k^0 . w = dc . w + a sum_j W[k, j] (u(phi_j) - u(phi_j^0)) . w``, each term bounded by
    the identity of :func:`_frame_ranges`; ``v`` holds the centre's joints.
    """
    best = -1e300
    base = abs(wx) * hx + abs(wy) * hy
    for k in range(n):
        acc = v[k, 0] * wx + v[k, 1] * wy + base
        for j in range(n - 1):
            c = a * W[k, j]
            if c == 0.0:
                continue
            acc += abs(c * (-sinv[j] * wx + cosv[j] * wy)) * snv[j]
            acc += max(0.0, c * (cosv[j] * wx + sinv[j] * wy) * cmv[j])
        if acc > best:
            best = acc
    return best


@njit(cache=True)
def _segseg(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance (mm) between segments ab and cd."""
    if _segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        _segdist(ax, ay, cx, cy, dx, dy),
        _segdist(bx, by, cx, cy, dx, dy),
        _segdist(cx, cy, ax, ay, bx, by),
        _segdist(dx, dy, ax, ay, bx, by),
    )


@njit(cache=True)
def _try_witness(mid, n, a, W, cen, rho, out, v, phis):
    """Close the loop at the box centre (last free direction by circle intersection); clearance or -1e300.

    ``v`` (n x 2) and ``phis`` (n - 1) are scratch space.
    """
    for j in range(n - 1):
        phis[j] = mid[2 + j]
    sx = 0.0
    sy = 0.0
    for j in range(n - 2):
        sx += math.cos(phis[j])
        sy += math.sin(phis[j])
    s = math.sqrt(sx * sx + sy * sy)
    if s > 2.0 or s < CLOSURE_MIN_NORM:
        return -1e300
    gamma = math.atan2(sy, sx)
    beta = math.acos(-s / 2.0)
    for sign in (1.0, -1.0):
        phis[n - 2] = gamma + sign * beta
        _vertices(mid[0], mid[1], phis, W, a, v)
        clear = 1e300
        for i in range(n):
            i2 = (i + 1) % n
            for f in range(cen.shape[0]):
                dist = _segdist(cen[f, 0], cen[f, 1], v[i, 0], v[i, 1], v[i2, 0], v[i2, 1])
                if dist - rho < clear:
                    clear = dist - rho
        if clear < WITNESS_CLEARANCE_MM:
            continue
        ok = True
        for f in range(cen.shape[0]):
            if _winding(v, cen[f, 0], cen[f, 1]) == 0:
                ok = False
        if ok and _simple(v):
            out[:, :] = v
            return clear
    return -1e300


@njit(cache=True)
def _split_dim(lo, hi, n, a, absW):
    best = 0
    best_score = -1.0
    for k in range(n + 1):
        h = (hi[k] - lo[k]) * 0.5
        if k >= 2:
            m = 0.0
            for i in range(n):
                if absW[i, k - 2] > m:
                    m = absW[i, k - 2]
            h *= a * m
        if h > best_score:
            best_score = h
            best = k
    return best


@njit(cache=True)
def _split_dim_smear(lo, hi, n, a, W, absW, cen, rho, v, cosv, sinv):
    """The dimension to halve: the largest first-order term of the link-disc pair most violated at the centre.

    For that pair (link ``i``, finger ``f``), the terms of the distance's change along the unit vector
    ``n`` from the link's closest point to ``c_f`` (:func:`_dist_upper`): ``|n_x| h_x``,
    ``|n_y| h_y`` and ``|c_j u'(phi_j) . n| h_j + |c_j| h_j^2 / 2``. When no pair is violated at the
    centre, or the generic share (:func:`_split_dim`) is over three times larger, :func:`_split_dim`.
    The choice changes the boxes examined, never what a box proves. ``v``, ``cosv``, ``sinv`` are scratch.
    """
    g = _split_dim(lo, hi, n, a, absW)
    m = n - 1
    for j in range(m):
        c = 0.5 * (lo[2 + j] + hi[2 + j])
        cosv[j] = math.cos(c)
        sinv[j] = math.sin(c)
    _vertices_cs(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), cosv, sinv, W, a, v)
    best = 1e300
    bi = 0
    bf = 0
    for i in range(n):
        i2 = (i + 1) % n
        for f in range(cen.shape[0]):
            dd = _segdist(cen[f, 0], cen[f, 1], v[i, 0], v[i, 1], v[i2, 0], v[i2, 1]) - rho
            if dd < best:
                best = dd
                bi = i
                bf = f
    if best > 0.0:
        return g
    i = bi
    i2 = (i + 1) % n
    dx = v[i2, 0] - v[i, 0]
    dy = v[i2, 1] - v[i, 1]
    s = segment_parameter(cen[bf, 0], cen[bf, 1], v[i, 0], v[i, 1], v[i2, 0], v[i2, 1])
    nx = cen[bf, 0] - (v[i, 0] + s * dx)
    ny = cen[bf, 1] - (v[i, 1] + s * dy)
    dn = math.hypot(nx, ny)
    if dn == 0.0:
        return g
    nx /= dn
    ny /= dn
    kbest = 0
    sbest = abs(nx) * (hi[0] - lo[0]) * 0.5
    sc = abs(ny) * (hi[1] - lo[1]) * 0.5
    if sc > sbest:
        sbest = sc
        kbest = 1
    for j in range(m):
        c = a * ((1.0 - s) * W[i, j] + s * W[i2, j])
        h = (hi[2 + j] - lo[2 + j]) * 0.5
        sc = abs(c * (-sinv[j] * nx + cosv[j] * ny)) * h + 0.5 * abs(c) * h * h
        if sc > sbest:
            sbest = sc
            kbest = 2 + j
    gh = (hi[g] - lo[g]) * 0.5
    if g >= 2:
        mw = 0.0
        for q in range(n):
            if absW[q, g - 2] > mw:
                mw = absW[q, g - 2]
        gh *= a * mw
    return g if gh > 3.0 * sbest else kbest


@njit(cache=True, nogil=True)
def _run(stack_lo, stack_hi, top, max_pops, n, a, W, absW, cen, rho, dirs, rays, ray_len, wit, ordered):
    """Depth-first search over the stack; status 0 empty, 1 witness, 2 chunk spent, 3 stack full."""
    pops = 0
    cap = stack_lo.shape[0]
    D = n + 1
    lo = np.empty(D)
    hi = np.empty(D)
    lo_b = np.empty(D)
    hi_a = np.empty(D)
    mid = np.empty(D)
    work = np.empty((9, 2 * n + 2))
    wv = np.empty((n, 2))
    wphi = np.empty(n - 1)
    sv = np.empty((n, 2))
    scos = np.empty(n - 1)
    ssin = np.empty(n - 1)
    while top > 0:
        if pops >= max_pops:
            return 2, top, pops, 0.0
        top -= 1
        for q in range(D):
            lo[q] = stack_lo[top, q]
            hi[q] = stack_hi[top, q]
            lo_b[q] = lo[q]
            hi_a[q] = hi[q]
            mid[q] = (lo[q] + hi[q]) * 0.5
        pops += 1
        clear = _try_witness(mid, n, a, W, cen, rho, wit, wv, wphi)
        if clear > -1e299:
            return 1, top, pops, clear
        k = _split_dim_smear(lo, hi, n, a, W, absW, cen, rho, sv, scos, ssin)
        m = mid[k]
        hi_a[k] = m
        lo_b[k] = m
        alive_a, score_a = _eval_box(lo, hi_a, n, a, W, absW, cen, rho, dirs, rays, ray_len, work, ordered)
        alive_b, score_b = _eval_box(lo_b, hi, n, a, W, absW, cen, rho, dirs, rays, ray_len, work, ordered)
        if top + 2 > cap:
            return 3, top, pops, 0.0
        # Push the more promising child last: it is examined first.
        if alive_a and alive_b:
            if score_a > score_b:
                stack_lo[top] = lo_b
                stack_hi[top] = hi
                stack_lo[top + 1] = lo
                stack_hi[top + 1] = hi_a
            else:
                stack_lo[top] = lo
                stack_hi[top] = hi_a
                stack_lo[top + 1] = lo_b
                stack_hi[top + 1] = hi
            top += 2
        elif alive_a:
            stack_lo[top] = lo
            stack_hi[top] = hi_a
            top += 1
        elif alive_b:
            stack_lo[top] = lo_b
            stack_hi[top] = hi
            top += 1
    return 0, top, pops, 0.0
