"""Private numba kernels of :mod:`cspace.energy`: minimax (bottleneck) paths over grid cells and split cells.

:func:`cspace.energy.minimax_path` validates and converts its inputs (a mask of allowed cells, the
separable cell costs, seed cells and their costs) and reads the chain off the returned parents;
:func:`cspace.energy.refine_height_bounds` holds the tree of split cells these kernels grow (each child
classified by :func:`_classify_leaf`, the certified bound of :func:`cspace._kernels._classify_box`
intersected with one that holds at every angle; its heights bounded exactly) and searches. No input
checks here. Lengths mm, angles radians inside the kernels.
"""

import heapq
import math

import numpy as np
from numba import njit

from cspace._kernels import BLOCKED, FREE, MIXED, _signed_distance
from cspace._polygon_kernels import _polygons_class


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


# ---------------------------------------------------------------------------------------------------
# Refinement (:func:`cspace.energy.refine_height_bounds`). A tree of boxes over the grid's cells, as in
# :mod:`cspace._refine_kernels` but split anisotropically: a box has an x-y level lx and a theta level
# lt, and integer coordinates (a, b) at level lx and e at level lt; in "finest units" (S = 2^max_level
# per grid cell, each axis) it is the closed box [a sx, (a + 1) sx] x [b sx, (b + 1) sx] x
# [e st, (e + 1) st] with sx = 2^(max_level - lx), st = 2^(max_level - lt). A split halves x and y
# (4 children), theta (2) or all three (8); the children of node n are tchild[n] .. tchild[n] +
# nch[n] - 1. Grid cell (i, j, k) is [i S, (i + 1) S] x [j S, (j + 1) S] x [k S, (k + 1) S]; theta
# coordinate E stands for the angle theta_lo + (E / S - 1/2) cell (theta periodic). Search nodes:
# [0, nc) grid cells (leaves while unsplit, root[c] < 0); nc + n tree node n (a leaf while
# tchild[n] < 0). Classes: FREE, MIXED, BLOCKED of cspace._kernels.
# ---------------------------------------------------------------------------------------------------

_TWO_PI = 2.0 * math.pi
#: Split kinds: x and y halved, theta halved, all three.
SPLIT_XY = 1
SPLIT_THETA = 2
SPLIT_ALL = 3


@njit(cache=True, inline="always")
def _cos_range(a, b):
    """Least and largest cos over [a, b] (radians, a <= b), exactly (extremes inside included)."""
    ca, cb = math.cos(a), math.cos(b)
    lo, hi = min(ca, cb), max(ca, cb)
    if math.floor(b / _TWO_PI) >= math.ceil(a / _TWO_PI):
        hi = 1.0
    if math.floor((b - math.pi) / _TWO_PI) >= math.ceil((a - math.pi) / _TWO_PI):
        lo = -1.0
    return lo, hi


@njit(cache=True)
def _turn_range(t0, t1, rho, phase, order, period):
    """Least and largest ``-rho cos(theta + phase)`` over ``[t0, t1]`` and its images (mm, radians)."""
    if rho == 0.0:
        return 0.0, 0.0
    cmin, cmax = 2.0, -2.0
    for j in range(order):
        lo, hi = _cos_range(t0 + j * period + phase, t1 + j * period + phase)
        cmin = min(cmin, lo)
        cmax = max(cmax, hi)
    return -rho * cmax, -rho * cmin


@njit(cache=True)
def _box_heights(x0, x1, y0, y1, t0, t1, ux, uy, rho, phase, order, period, eps):
    """Least and largest ``h = -(ux x + uy y) - rho cos(theta + phase)`` over a box (mm, radians).

    The box stands for its ``order`` images a ``period`` apart in theta; ``eps`` widens both ends.
    """
    lin_lo = -(max(ux * x0, ux * x1) + max(uy * y0, uy * y1))
    lin_hi = -(min(ux * x0, ux * x1) + min(uy * y0, uy * y1))
    t_lo, t_hi = _turn_range(t0, t1, rho, phase, order, period)
    return lin_lo + t_lo - eps, lin_hi + t_hi + eps


@njit(cache=True, inline="always")
def _classify_leaf(x, y, th, edges, part_radius, centres, radii, polys, half_xy, half_theta, extra, inner):
    """Certified class of the box ``[x, y, th] +- [half_xy (x-y radius), half_theta (rad)]``.

    Two enclosures of each finger's clearance over the box, both certified, are intersected:

    1. :func:`cspace._kernels._classify_box`'s: the centre's clearance ``v`` +- ``b_f``, ``b_f =
       half_xy + min(part_radius, u) half_theta + extra`` (``u`` the finger centre's distance from
       the reference point at the box's centre);
    2. one that holds at every angle: the part lies within ``part_radius`` of its reference point and
       its signed distance at the reference point is ``-inner`` (mm), so, the signed distance being
       1-Lipschitz and the ray from a point away from the reference point leaving the part within
       ``part_radius - |w|``, the signed distance at a point ``w`` of the part's frame lies in
       ``[|w| - part_radius, |w| - inner]``; over the box ``|w|`` (the finger centre's distance from
       the reference point) is within ``u +- half_xy``. For a disc-like part the turn then costs
       nothing beyond ``part_radius - inner``.

    FREE when every finger's least clearance exceeds 0, BLOCKED when one finger's largest is below 0,
    MIXED otherwise (``extra``, the polygonization error and the floating-point allowance, widens both).
    Polygon fingers ``polys`` get the first enclosure only (:func:`cspace._polygon_kernels._polygons_class`).
    """
    c = math.cos(th)
    s = math.sin(th)
    all_free = True
    for f in range(centres.shape[0]):
        ux = centres[f, 0] - x
        uy = centres[f, 1] - y
        u = math.sqrt(ux * ux + uy * uy)
        env_lo = u - half_xy - part_radius - radii[f] - extra
        if env_lo > 0.0:
            continue
        env_hi = u + half_xy - inner - radii[f] + extra
        if env_hi < 0.0:
            return BLOCKED
        b = half_xy + min(part_radius, u) * half_theta + extra
        v = _signed_distance(c * ux + s * uy, -s * ux + c * uy, edges) - radii[f]
        if min(v + b, env_hi) < 0.0:
            return BLOCKED
        if max(v - b, env_lo) <= 0.0:
            all_free = False
    if polys[2].shape[0] > 0:
        cls = _polygons_class(x, y, c, s, edges, part_radius, polys, half_xy, half_theta, extra)
        if cls != FREE:
            return cls
    return FREE if all_free else MIXED


@njit(cache=True)
def _split_kind(lx, lt, L, cell_mm, cell_rad, ux, uy, rho, phase, order, period, t0, part_radius, spread):
    """How to split a leaf of levels ``(lx, lt)`` whose theta range starts at ``t0`` (rad): a SPLIT_* kind.

    Each axis's share of the leaf's uncertainty, mm: x-y, the classifier's translation term plus half
    the linear height's range; theta, its turning term (at most half the ``spread`` between the part's
    outer and inner radius, the angle-free enclosure of :func:`_classify_leaf`) plus half the turning
    height's range. An axis whose share is more than twice the other's is split alone.
    """
    if lx >= L:
        return SPLIT_THETA
    if lt >= L:
        return SPLIT_XY
    w = cell_mm / float(np.int64(1) << lx)
    dt = cell_rad / float(np.int64(1) << lt)
    share_xy = 0.5 * math.sqrt(2.0) * w + 0.5 * (abs(ux) + abs(uy)) * w
    h0, h1 = _turn_range(t0, t0 + dt, rho, phase, order, period)
    share_t = min(part_radius * 0.5 * dt, 0.5 * spread) + 0.5 * (h1 - h0)
    if share_t > 2.0 * share_xy:
        return SPLIT_THETA
    if share_xy > 2.0 * share_t:
        return SPLIT_XY
    return SPLIT_ALL


@njit(cache=True)
def _split_leaves(
    ids,
    n_tree,
    nc,
    nx,
    ny,
    nt,
    cls0,
    root,
    glo,
    ghi,
    lvl,
    lvt,
    ta,
    tb,
    te,
    tchild,
    nch,
    tcls,
    tlo,
    thi,
    L,
    x_lo,
    y_lo,
    cell_mm,
    theta_lo,
    cell_rad,
    edges,
    part_radius,
    centres,
    radii,
    polys,
    extra,
    inner,
    ux,
    uy,
    rho,
    phase,
    order,
    period,
    eps,
):
    """Split each leaf of ``ids`` (a grid cell or a tree leaf) into 2, 4 or 8 children; returns the new tree size.

    The kind of split is :func:`_split_kind`'s. A child is classified by :func:`_classify_leaf` at its
    own bound (its own half x-y diagonal and half theta width); a FREE parent's children are FREE (its
    closed box is free throughout). Each child's least and largest heights are exact over its box
    (:func:`_box_heights`). ``glo``, ``ghi`` are the grid cells' heights (flat).
    """
    spread = part_radius - inner
    for v in ids:
        if v < nc:
            p = n_tree
            n_tree += 1
            k = v % nt
            j = (v // nt) % ny
            i = v // (nt * ny)
            lvl[p] = 0
            lvt[p] = 0
            ta[p] = i
            tb[p] = j
            te[p] = k
            tcls[p] = cls0[v]
            tlo[p] = glo[v]
            thi[p] = ghi[v]
            root[v] = p
        else:
            p = v - nc
        t_start = theta_lo + (te[p] / float(np.int64(1) << lvt[p]) - 0.5) * cell_rad
        kind = _split_kind(
            lvl[p], lvt[p], L, cell_mm, cell_rad, ux, uy, rho, phase, order, period, t_start, part_radius, spread
        )
        sxy = 1 if kind != SPLIT_THETA else 0
        sth = 1 if kind != SPLIT_XY else 0
        count = (4 if sxy else 1) * (2 if sth else 1)
        first = n_tree
        tchild[p] = first
        nch[p] = count
        lx = lvl[p] + sxy
        lt = lvt[p] + sth
        fx = float(np.int64(1) << lx)
        ft = float(np.int64(1) << lt)
        half_xy = 0.5 * math.sqrt(2.0) * cell_mm / fx
        half_th = 0.5 * cell_rad / ft
        for c in range(count):
            n = first + c
            if sxy:
                a = 2 * ta[p] + (c & 1)
                b = 2 * tb[p] + ((c >> 1) & 1)
                e = 2 * te[p] + ((c >> 2) & 1) if sth else te[p]
            else:
                a = ta[p]
                b = tb[p]
                e = 2 * te[p] + (c & 1)
            lvl[n] = lx
            lvt[n] = lt
            ta[n] = a
            tb[n] = b
            te[n] = e
            tchild[n] = -1
            nch[n] = 0
            x0 = x_lo + a / fx * cell_mm
            y0 = y_lo + b / fx * cell_mm
            t0 = theta_lo + (e / ft - 0.5) * cell_rad
            if tcls[p] == FREE:
                tcls[n] = FREE
            else:
                tcls[n] = _classify_leaf(
                    x0 + 0.5 * cell_mm / fx,
                    y0 + 0.5 * cell_mm / fx,
                    t0 + 0.5 * cell_rad / ft,
                    edges,
                    part_radius,
                    centres,
                    radii,
                    polys,
                    half_xy,
                    half_th,
                    extra,
                    inner,
                )
            lo, hi = _box_heights(
                x0,
                x0 + cell_mm / fx,
                y0,
                y0 + cell_mm / fx,
                t0,
                t0 + cell_rad / ft,
                ux,
                uy,
                rho,
                phase,
                order,
                period,
                eps,
            )
            tlo[n] = lo
            thi[n] = hi
        n_tree += count
    return n_tree


@njit(cache=True)
def _collect_leaves(node, qa0, qa1, qb0, qb1, qe0, qe1, L, lvl, lvt, ta, tb, te, tchild, nch, base, out, nout, stack):
    """Append the leaves under ``node`` whose closed boxes meet the query box (finest units)."""
    stack[0] = node
    top = 1
    while top > 0:
        top -= 1
        n = stack[top]
        sx = np.int64(1) << (L - lvl[n])
        st = np.int64(1) << (L - lvt[n])
        a0 = ta[n] * sx
        b0 = tb[n] * sx
        e0 = te[n] * st
        if a0 > qa1 or a0 + sx < qa0 or b0 > qb1 or b0 + sx < qb0 or e0 > qe1 or e0 + st < qe0:
            continue
        if tchild[n] < 0:
            if nout < out.shape[0]:
                out[nout] = base + n
            nout += 1
        else:
            for c in range(nch[n]):
                stack[top] = tchild[n] + c
                top += 1
    return nout


@njit(cache=True)
def _box_of(v, S, L, nc, nt, ny, lvl, lvt, ta, tb, te):
    """Closed box of node ``v`` in finest units: (a0, a1, b0, b1, e0, e1)."""
    if v < nc:
        k = v % nt
        j = (v // nt) % ny
        i = v // (nt * ny)
        return i * S, (i + 1) * S, j * S, (j + 1) * S, k * S, (k + 1) * S
    n = v - nc
    sx = np.int64(1) << (L - lvl[n])
    st = np.int64(1) << (L - lvt[n])
    return ta[n] * sx, (ta[n] + 1) * sx, tb[n] * sx, (tb[n] + 1) * sx, te[n] * st, (te[n] + 1) * st


@njit(cache=True)
def _leaves_meeting(
    qa0, qa1, qb0, qb1, qe0, qe1, S, L, nx, ny, nt, root, lvl, lvt, ta, tb, te, tchild, nch, nc, out, stack
):
    """Ids of every leaf whose closed box meets the query box (theta periodic); count may exceed ``out``.

    Each theta cell is visited at every unwrapped copy ``kk`` the query meets (with few theta cells a
    leaf may meet the query on both sides of the seam), so an id may be listed more than once.
    """
    nout = 0
    i_lo = max(0, (qa0 + S - 1) // S - 1)
    i_hi = min(nx - 1, qa1 // S)
    j_lo = max(0, (qb0 + S - 1) // S - 1)
    j_hi = min(ny - 1, qb1 // S)
    k_lo = (qe0 + S - 1) // S - 1
    k_hi = qe1 // S
    for i in range(i_lo, i_hi + 1):
        for j in range(j_lo, j_hi + 1):
            for kk in range(k_lo, k_hi + 1):
                k = kk % nt
                shift = (k - kk) * S
                c = (i * ny + j) * nt + k
                r = root[c]
                if r < 0:
                    if nout < out.shape[0]:
                        out[nout] = c
                    nout += 1
                else:
                    nout = _collect_leaves(
                        r,
                        qa0,
                        qa1,
                        qb0,
                        qb1,
                        qe0 + shift,
                        qe1 + shift,
                        L,
                        lvl,
                        lvt,
                        ta,
                        tb,
                        te,
                        tchild,
                        nch,
                        nc,
                        out,
                        nout,
                        stack,
                    )
    return nout


@njit(cache=True, inline="always")
def _own_cost(v, nc, use_hi, guided, L, cls0, glo, ghi, lvl, lvt, tcls, tlo, thi):
    """A leaf's cost in :func:`_leaf_minimax` (inf: left out)."""
    if v < nc:
        lo, hi, cl, level = glo[v], ghi[v], cls0[v], 0
    else:
        lo, hi, cl, level = tlo[v - nc], thi[v - nc], tcls[v - nc], min(lvl[v - nc], lvt[v - nc])
    if guided and cl != FREE:
        return np.inf if level >= L else hi + (hi - lo)
    return hi if use_hi else lo


@njit(cache=True)
def _leaf_minimax(
    seeds,
    seed_cost,
    use_hi,
    free_only,
    guided,
    want_parents,
    S,
    L,
    nx,
    ny,
    nt,
    cls0,
    root,
    glo,
    ghi,
    lvl,
    lvt,
    ta,
    tb,
    te,
    tchild,
    nch,
    tcls,
    tlo,
    thi,
    n_tree,
):
    """Least bottleneck over chains of leaves (closed boxes meeting) from a seed to the x/y border.

    A leaf's cost is its largest height (``use_hi``) or its least one; a chain may use FREE leaves only
    (``free_only``) or every leaf that is not BLOCKED. ``guided`` (no bound, a guide to where FREE
    leaves could be made): a MIXED leaf costs its largest height plus its height range, and MIXED
    leaves at the finest level ``L`` on both axes are left out. Best-first on the bottleneck (ties:
    nearer the border first), so the first border leaf popped ends the search. Returns the bottleneck
    (inf: none), the end leaf (-1), each node's parent (size 0 without ``want_parents``), the nodes
    popped in order and their count, and each node's best bottleneck found.
    """
    nc = cls0.size
    n = nc + n_tree
    best = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.uint8)
    parents = np.full(n if want_parents else 0, -1, dtype=np.int64)
    popped = np.empty(1024, dtype=np.int64)
    n_popped = 0
    out = np.empty(4096, dtype=np.int64)
    stack = np.empty(16 * (2 * L + 2), dtype=np.int64)
    heap = [(np.inf, np.int64(0), np.int64(0))]
    heap.pop()
    wx, wy = nx * S, ny * S
    for s in range(seeds.shape[0]):
        v = seeds[s]
        cl = cls0[v] if v < nc else tcls[v - nc]
        if cl == BLOCKED or (free_only and cl != FREE):
            continue
        own = _own_cost(v, nc, use_hi, guided, L, cls0, glo, ghi, lvl, lvt, tcls, tlo, thi)
        c = max(own, seed_cost[s])
        if c < best[v]:
            best[v] = c
            a0, a1, b0, b1, e0, e1 = _box_of(v, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
            heapq.heappush(heap, (c, min(a0, b0, wx - a1, wy - b1), np.int64(v)))
    while len(heap) > 0:
        c, _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = 1
        if n_popped == popped.size:
            grown = np.empty(2 * popped.size, dtype=np.int64)
            grown[:n_popped] = popped
            popped = grown
        popped[n_popped] = u
        n_popped += 1
        a0, a1, b0, b1, e0, e1 = _box_of(u, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
        if a0 == 0 or b0 == 0 or a1 == wx or b1 == wy:
            return c, u, parents, popped, n_popped, best
        m = _leaves_meeting(
            a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, lvt, ta, tb, te, tchild, nch, nc, out, stack
        )
        if m > out.size:
            out = np.empty(2 * m, dtype=np.int64)
            m = _leaves_meeting(
                a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, lvt, ta, tb, te, tchild, nch, nc, out, stack
            )
        for q in range(m):
            w = out[q]
            if w == u or done[w]:
                continue
            cl = cls0[w] if w < nc else tcls[w - nc]
            if cl == BLOCKED or (free_only and cl != FREE):
                continue
            own = _own_cost(w, nc, use_hi, guided, L, cls0, glo, ghi, lvl, lvt, tcls, tlo, thi)
            cw = max(c, own)
            if cw < best[w]:
                best[w] = cw
                if want_parents:
                    parents[w] = u
                p0, p1, q0, q1, r0, r1 = _box_of(w, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
                heapq.heappush(heap, (cw, min(p0, q0, wx - p1, wy - q1), np.int64(w)))
    return np.inf, np.int64(-1), parents, popped, n_popped, best


@njit(cache=True)
def _leaf_of(fa, fb, fe, c, nc, root, lvl, lvt, tchild, nch, ta, tb, te):
    """Id of a leaf containing the point (fa, fb, fe) (grid-cell units) of grid cell ``c``."""
    r = root[c]
    if r < 0:
        return c
    n = r
    while tchild[n] >= 0:
        first = tchild[n]
        xy = nch[n] != 2
        th = nch[n] != 4
        fx = float(np.int64(1) << lvl[first])
        ft = float(np.int64(1) << lvt[first])
        ca = min(max(int(math.floor(fa * fx)) - 2 * ta[n], 0), 1) if xy else 0
        cb = min(max(int(math.floor(fb * fx)) - 2 * tb[n], 0), 1) if xy else 0
        ce = min(max(int(math.floor(fe * ft)) - 2 * te[n], 0), 1) if th else 0
        n = first + (ca + 2 * cb + 4 * ce if xy else ce)
    return nc + n


@njit(cache=True)
def _fewest_unsure(
    seed, level, S, L, nx, ny, nt, cls0, root, glo, ghi, lvl, lvt, ta, tb, te, tchild, nch, tcls, tlo, thi, n_tree
):
    """Fewest *unsure* leaves on a chain (closed boxes meeting) from ``seed`` to the x/y border below ``level``.

    Against the height ``level`` (mm) a leaf is *out* when BLOCKED or its least height is at least
    ``level``, *sure* when FREE with its largest height below ``level``, *unsure* otherwise. Searches
    the leaves that are not out, each unsure one costing its size (x-y side plus theta side, finest
    units; best first; ties: nearer the border first). Returns the count (-1: no chain), the end leaf
    and each node's parent: a chain with a count of 0 is one of FREE leaves wholly below ``level``.
    """
    nc = cls0.size
    n = nc + n_tree
    best = np.full(n, np.int64(1) << 40)
    done = np.zeros(n, dtype=np.uint8)
    parents = np.full(n, -1, dtype=np.int64)
    out = np.empty(4096, dtype=np.int64)
    stack = np.empty(16 * (2 * L + 2), dtype=np.int64)
    wx, wy = nx * S, ny * S
    heap = [(np.int64(0), np.int64(0), np.int64(0))]
    heap.pop()
    c0 = _unsure_cost(seed, nc, level, cls0, glo, ghi, tcls, tlo, thi)
    if c0 < 0:
        return np.int64(-1), np.int64(-1), parents
    if c0 > 0:
        c0 = _size(seed, nc, S, L, lvl, lvt)
    best[seed] = c0
    a0, a1, b0, b1, e0, e1 = _box_of(seed, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
    heapq.heappush(heap, (np.int64(c0), min(a0, b0, wx - a1, wy - b1), np.int64(seed)))
    while len(heap) > 0:
        c, _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = 1
        a0, a1, b0, b1, e0, e1 = _box_of(u, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
        if a0 == 0 or b0 == 0 or a1 == wx or b1 == wy:
            return c, u, parents
        m = _leaves_meeting(
            a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, lvt, ta, tb, te, tchild, nch, nc, out, stack
        )
        if m > out.size:
            out = np.empty(2 * m, dtype=np.int64)
            m = _leaves_meeting(
                a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, lvt, ta, tb, te, tchild, nch, nc, out, stack
            )
        for q in range(m):
            w = out[q]
            if w == u or done[w]:
                continue
            cw = _unsure_cost(w, nc, level, cls0, glo, ghi, tcls, tlo, thi)
            if cw < 0:
                continue
            if cw > 0:  # an unsure leaf costs its size: the chain keeps to the leaves split already
                cw = _size(w, nc, S, L, lvl, lvt)
            cw += c
            if cw < best[w]:
                best[w] = cw
                parents[w] = u
                p0, p1, q0, q1, r0, r1 = _box_of(w, S, L, nc, nt, ny, lvl, lvt, ta, tb, te)
                heapq.heappush(heap, (np.int64(cw), min(p0, q0, wx - p1, wy - q1), np.int64(w)))
    return np.int64(-1), np.int64(-1), parents


@njit(cache=True, inline="always")
def _size(v, nc, S, L, lvl, lvt):
    """A leaf's x-y side plus its theta side, finest units."""
    if v < nc:
        return 2 * S
    return (np.int64(1) << (L - lvl[v - nc])) + (np.int64(1) << (L - lvt[v - nc]))


@njit(cache=True, inline="always")
def _unsure_cost(v, nc, level, cls0, glo, ghi, tcls, tlo, thi):
    """0 sure, 1 unsure, -1 out (see :func:`_fewest_unsure`)."""
    if v < nc:
        lo, hi, cl = glo[v], ghi[v], cls0[v]
    else:
        lo, hi, cl = tlo[v - nc], thi[v - nc], tcls[v - nc]
    if cl == BLOCKED or lo >= level:
        return -1
    return 0 if (cl == FREE and hi < level) else 1
