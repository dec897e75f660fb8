"""Private numba kernels: the rhombic four-bar loop against disc fingers over (x, y, theta, phi).

No input checks here: :mod:`cspace.loops` validates and converts, then calls
these. Conventions (derived in :mod:`cspace.loops`): the loop's centre polygon
has the vertices ``(hx, 0), (0, hy), (-hx, 0), (0, -hy)`` in its own frame,
``hx = a |cos(phi/2)|``, ``hy = a |sin(phi/2)|`` (for phi in [0, 180] degrees the
absolute values change nothing; outside, as a local search may wander, they keep
the vertex set, hence distances and inside-ness, right); a finger centre ``p`` is taken into
that frame as ``R(-theta) (p - (x, y))``. Angles are radians here, lengths mm.

A cell's code (int8) packs three certified classes::

    code = rigid | soft << 2 | surround << 4

``rigid`` and ``soft`` are FREE (2) / MIXED (1) / BLOCKED (0) against the rigid
and the soft finger radii; ``surround`` is SURE (2: the loop surrounds every
finger throughout the cell) or UNCERTAIN (1). Code 0 means *irrelevant*: the
cell is rigid-BLOCKED, or the loop surely fails to surround some finger
throughout the cell.
"""

import math

import numpy as np
from numba import njit, prange

from cspace._geometry_kernels import segment_distance

FREE = np.int8(2)
MIXED = np.int8(1)
BLOCKED = np.int8(0)
SURE = 2
UNCERTAIN = 1


@njit(cache=True, inline="always")
def _rhombus_distance(px, py, hx, hy):
    """Distance (mm) from ``(px, py)`` (loop frame) to the centre polygon, and whether it lies inside.

    The polygon is symmetric in both axes, so the distance from ``(px, py)``
    equals that from ``(|px|, |py|)``, whose nearest edge is the first
    quadrant's, from ``(hx, 0)`` to ``(0, hy)``. Inside (winding number 1 of the
    counter-clockwise rhombus) iff ``|px| hy + |py| hx < hx hy``; a degenerate
    rhombus (``hx`` or ``hy`` = 0) has no inside.
    """
    qx = abs(px)
    qy = abs(py)
    return segment_distance(qx, qy, hx, 0.0, 0.0, hy), qx * hy + qy * hx < hx * hy


@njit(cache=True, inline="always")
def _box_code(x, y, th, ph, half_xy, half_th, half_ph, a, t, centres, r_rigid, r_soft, extra):
    """Certified code of the box ``(x, y, th, ph) +- (half_xy (x-y radius), half_th, half_ph (rad))``.

    Per finger ``f`` at distance ``u`` from ``(x, y)``, the centre-line distance
    ``g_f`` (and so each clearance ``g_f - t - r``) changes over the box by at
    most ``b_f = half_xy + min(arm, u) half_th + (a/2) half_ph + extra`` with
    ``arm = max(hx, hy)`` at the box's centre angle (see :mod:`cspace.loops`).
    """
    c = math.cos(th)
    s = math.sin(th)
    hx = a * abs(math.cos(0.5 * ph))
    hy = a * abs(math.sin(0.5 * ph))
    arm = max(hx, hy)
    rigid = 2
    soft = 2
    sure = True
    for f in range(centres.shape[0]):
        ux = centres[f, 0] - x
        uy = centres[f, 1] - y
        u = math.sqrt(ux * ux + uy * uy)
        b = half_xy + min(arm, u) * half_th + 0.5 * a * half_ph + extra
        g, inside = _rhombus_distance(c * ux + s * uy, -s * ux + c * uy, hx, hy)
        if g > b:
            if not inside:  # no link crosses this finger's centre in the box: surely outside throughout
                return np.int8(0)
        else:
            sure = False
        v = g - t - r_rigid[f]
        if v < -b:
            return np.int8(0)
        if v <= b:
            rigid = 1
        w = g - t - r_soft[f]
        if w < -b:
            soft = 0
        elif w <= b and soft == 2:
            soft = 1
    return np.int8(rigid | (soft << 2) | ((SURE if sure else UNCERTAIN) << 4))


@njit(cache=True, inline="always")
def _decided(code):
    """Whether every cell inside a box of this code has the same code (nothing to refine)."""
    return code == 0 or ((code & 3) == 2 and ((code >> 2) & 3) != 1 and (code >> 4) == SURE)


@njit(cache=True)
def _fill(out, i0, i1, j0, j1, k0, k1, l0, l1, code):
    for i in range(i0, i1):
        for j in range(j0, j1):
            for k in range(k0, k1):
                for m in range(l0, l1):
                    out[i, j, k, m] = code


@njit(cache=True)
def _classify_range(
    xs,
    ys,
    ths,
    phs,
    cell_mm,
    cell_th,
    cell_ph,
    a,
    t,
    centres,
    r_rigid,
    r_soft,
    extra,
    i0,
    i1,
    j0,
    j1,
    k0,
    k1,
    l0,
    l1,
):
    """Certified code of the box made of the cells ``[i0, i1) x ... x [l0, l1)``."""
    hxh = 0.5 * (i1 - i0) * cell_mm
    hyh = 0.5 * (j1 - j0) * cell_mm
    return _box_code(
        0.5 * (xs[i0] + xs[i1 - 1]),
        0.5 * (ys[j0] + ys[j1 - 1]),
        0.5 * (ths[k0] + ths[k1 - 1]),
        0.5 * (phs[l0] + phs[l1 - 1]),
        math.sqrt(hxh * hxh + hyh * hyh),
        0.5 * (k1 - k0) * cell_th,
        0.5 * (l1 - l0) * cell_ph,
        a,
        t,
        centres,
        r_rigid,
        r_soft,
        extra,
    )


@njit(parallel=True, cache=True)
def classify_loop_grid(
    xs, ys, ths, phs, cell_mm, cell_th, cell_ph, a, t, centres, r_rigid, r_soft, extra, block, sub, out
):
    """Certified code of every cell of the 4D grid into ``out``, shape ``(nx, ny, ntheta, nphi)`` (int8).

    Cells are visited in blocks of ``block`` cells per axis, undecided blocks
    in sub-blocks of ``sub``, undecided sub-blocks cell by cell. A box decided
    as a whole (code 0, or rigid FREE, soft FREE or BLOCKED and surely
    surrounding) gives its code to all its cells: each cell lies inside it, so
    what holds throughout the box holds throughout the cell.
    """
    nx, ny, nt, npf = out.shape
    nbx = (nx + block - 1) // block
    nby = (ny + block - 1) // block
    nbt = (nt + block - 1) // block
    nbp = (npf + block - 1) // block
    cell_half_xy = 0.5 * math.sqrt(2.0) * cell_mm
    for n in prange(nbx * nby * nbt * nbp):
        bi = n // (nby * nbt * nbp)
        rest = n % (nby * nbt * nbp)
        bj = rest // (nbt * nbp)
        rest = rest % (nbt * nbp)
        bk = rest // nbp
        bl = rest % nbp
        i0 = bi * block
        i1 = min(i0 + block, nx)
        j0 = bj * block
        j1 = min(j0 + block, ny)
        k0 = bk * block
        k1 = min(k0 + block, nt)
        l0 = bl * block
        l1 = min(l0 + block, npf)
        code = _classify_range(
            xs,
            ys,
            ths,
            phs,
            cell_mm,
            cell_th,
            cell_ph,
            a,
            t,
            centres,
            r_rigid,
            r_soft,
            extra,
            i0,
            i1,
            j0,
            j1,
            k0,
            k1,
            l0,
            l1,
        )
        if _decided(code):
            _fill(out, i0, i1, j0, j1, k0, k1, l0, l1, code)
            continue
        for si in range(i0, i1, sub):
            for sj in range(j0, j1, sub):
                for sk in range(k0, k1, sub):
                    for sl in range(l0, l1, sub):
                        si1 = min(si + sub, i1)
                        sj1 = min(sj + sub, j1)
                        sk1 = min(sk + sub, k1)
                        sl1 = min(sl + sub, l1)
                        code = _classify_range(
                            xs,
                            ys,
                            ths,
                            phs,
                            cell_mm,
                            cell_th,
                            cell_ph,
                            a,
                            t,
                            centres,
                            r_rigid,
                            r_soft,
                            extra,
                            si,
                            si1,
                            sj,
                            sj1,
                            sk,
                            sk1,
                            sl,
                            sl1,
                        )
                        if _decided(code):
                            _fill(out, si, si1, sj, sj1, sk, sk1, sl, sl1, code)
                            continue
                        for i in range(si, si1):
                            for j in range(sj, sj1):
                                for k in range(sk, sk1):
                                    for m in range(sl, sl1):
                                        out[i, j, k, m] = _box_code(
                                            xs[i],
                                            ys[j],
                                            ths[k],
                                            phs[m],
                                            cell_half_xy,
                                            0.5 * cell_th,
                                            0.5 * cell_ph,
                                            a,
                                            t,
                                            centres,
                                            r_rigid,
                                            r_soft,
                                            extra,
                                        )


@njit(parallel=True, cache=True)
def classify_boxes(boxes, half_xy, half_th, half_ph, a, t, centres, r_rigid, r_soft, extra, out):
    """Certified code of boxes centred at ``boxes[n] = (x, y, theta, phi)`` (mm, mm, rad, rad).

    All boxes have the same half-sizes.
    """
    for n in prange(boxes.shape[0]):
        out[n] = _box_code(
            boxes[n, 0],
            boxes[n, 1],
            boxes[n, 2],
            boxes[n, 3],
            half_xy,
            half_th,
            half_ph,
            a,
            t,
            centres,
            r_rigid,
            r_soft,
            extra,
        )


@njit(cache=True, inline="always")
def _exact(x, y, th, ph, a, t, centres, r_rigid, r_soft):
    """Exact ``(rigid clearance, soft clearance, surrounds every finger)`` at one configuration (mm)."""
    c = math.cos(th)
    s = math.sin(th)
    hx = a * abs(math.cos(0.5 * ph))
    hy = a * abs(math.sin(0.5 * ph))
    vr = np.inf
    vs = np.inf
    surrounds = True
    for f in range(centres.shape[0]):
        ux = centres[f, 0] - x
        uy = centres[f, 1] - y
        g, inside = _rhombus_distance(c * ux + s * uy, -s * ux + c * uy, hx, hy)
        surrounds = surrounds and inside
        vr = min(vr, g - t - r_rigid[f])
        vs = min(vs, g - t - r_soft[f])
    return vr, vs, surrounds


@njit(parallel=True, cache=True)
def exact_points(configs, a, t, centres, r_rigid, r_soft, out):
    """Exact values at ``configs[n] = (x, y, theta, phi)`` (mm, mm, rad, rad).

    Into ``out[n] = (rigid clearance, soft clearance, surrounds)``.
    """
    for n in prange(configs.shape[0]):
        vr, vs, inside = _exact(
            configs[n, 0], configs[n, 1], configs[n, 2], configs[n, 3], a, t, centres, r_rigid, r_soft
        )
        out[n, 0] = vr
        out[n, 1] = vs
        out[n, 2] = 1.0 if inside else 0.0


@njit(parallel=True, cache=True)
def best_centres(code, xs, ys, ths, phs, a, t, centres, r_rigid, r_soft, best_val, best_idx):
    """Per x-slice, the relevant cell centre of largest exact rigid and soft clearance among surrounding ones.

    ``best_val[i] = (rigid, soft)`` (mm, ``-inf`` when none), ``best_idx[i]`` their flat
    indices in the slice ``code[i]`` (-1 when none).
    """
    nx, ny, nt, npf = code.shape
    for i in prange(nx):
        br = -np.inf
        bs = -np.inf
        ir = -1
        js = -1
        for j in range(ny):
            for k in range(nt):
                for m in range(npf):
                    if code[i, j, k, m] == 0:
                        continue
                    vr, vs, inside = _exact(xs[i], ys[j], ths[k], phs[m], a, t, centres, r_rigid, r_soft)
                    if not inside:
                        continue
                    flat = (j * nt + k) * npf + m
                    if vr > br:
                        br = vr
                        ir = flat
                    if vs > bs:
                        bs = vs
                        js = flat
        best_val[i, 0] = br
        best_val[i, 1] = bs
        best_idx[i, 0] = ir
        best_idx[i, 1] = js


@njit(parallel=True, cache=True)
def _count_relevant(code, counts):
    nx, ny, nt, npf = code.shape
    for i in prange(nx):
        n = 0
        for j in range(ny):
            for k in range(nt):
                for m in range(npf):
                    if code[i, j, k, m] != 0:
                        n += 1
        counts[i] = n


@njit(parallel=True, cache=True)
def _fill_relevant(code, starts, idx, codes):
    nx, ny, nt, npf = code.shape
    for i in prange(nx):
        n = starts[i]
        for j in range(ny):
            for k in range(nt):
                for m in range(npf):
                    c = code[i, j, k, m]
                    if c != 0:
                        idx[n, 0] = i
                        idx[n, 1] = j
                        idx[n, 2] = k
                        idx[n, 3] = m
                        codes[n] = c
                        n += 1


@njit(cache=True)
def exact_one(x, y, th, ph, a, t, centres, r_rigid, r_soft):
    """:func:`_exact` for one configuration (mm, mm, rad, rad), without a parallel launch (local searches)."""
    return _exact(x, y, th, ph, a, t, centres, r_rigid, r_soft)
