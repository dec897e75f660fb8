"""Private numba kernels of :mod:`cspace.energy`: minimax (bottleneck) paths over grid cells and split cells.

:func:`cspace.energy.minimax_path` validates and converts its inputs (a mask of allowed cells, the
separable cell costs, seed cells and their costs) and reads the chain off the returned parents;
:class:`cspace.energy.EnergyRefinement` holds the tree of split cells these kernels grow (each child
classified by the certified kernel :func:`cspace._kernels._classify_box`, its heights bounded exactly)
and searches. No input checks here. Lengths mm, angles radians inside the kernels.
"""

import heapq
import math

import numpy as np
from numba import njit

from cspace._kernels import BLOCKED, FREE, _classify_box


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
# Refinement (:class:`cspace.energy.EnergyRefinement`). A tree of boxes over the grid's cells, as in
# :mod:`cspace._refine_kernels`: a box of level l has integer coordinates (a, b, e) at its level; in
# "finest units" (S = 2^max_level per grid cell) it is the closed box [a s, (a + 1) s] x ... with
# s = 2^(max_level - l). Grid cell (i, j, k) is [i S, (i + 1) S] x [j S, (j + 1) S] x [k S, (k + 1) S];
# theta coordinate E stands for the angle theta_lo + (E / S - 1/2) cell (theta periodic).
# Search nodes: [0, nc) grid cells (leaves while unsplit, root[c] < 0); nc + n tree node n (a leaf
# while tchild[n] < 0). Classes: FREE, MIXED, BLOCKED of cspace._kernels.
# ---------------------------------------------------------------------------------------------------

_TWO_PI = 2.0 * math.pi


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
def _box_heights(x0, x1, y0, y1, t0, t1, ux, uy, rho, phase, order, period, eps):
    """Least and largest ``h = -(ux x + uy y) - rho cos(theta + phase)`` over a box (mm, radians).

    The box stands for its ``order`` images a ``period`` apart in theta; ``eps`` widens both ends.
    """
    lin_lo = -(max(ux * x0, ux * x1) + max(uy * y0, uy * y1))
    lin_hi = -(min(ux * x0, ux * x1) + min(uy * y0, uy * y1))
    if rho == 0.0:
        return lin_lo - eps, lin_hi + eps
    cmin, cmax = 2.0, -2.0
    for j in range(order):
        lo, hi = _cos_range(t0 + j * period + phase, t1 + j * period + phase)
        cmin = min(cmin, lo)
        cmax = max(cmax, hi)
    return lin_lo - rho * cmax - eps, lin_hi - rho * cmin + eps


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
    ta,
    tb,
    te,
    tchild,
    tcls,
    tlo,
    thi,
    x_lo,
    y_lo,
    cell_mm,
    theta_lo,
    cell_rad,
    edges,
    part_radius,
    centres,
    radii,
    extra,
    ux,
    uy,
    rho,
    phase,
    order,
    period,
    eps,
):
    """Split each leaf of ``ids`` (a grid cell or a tree leaf) into 8 children; returns the new tree size.

    A child is classified by the certified kernel at its own (halved) bound; a FREE parent's children are
    FREE (its closed box is free throughout). Each child's least and largest heights are exact over its
    box (:func:`_box_heights`). ``glo``, ``ghi`` are the grid cells' heights (flat).
    """
    for v in ids:
        if v < nc:
            p = n_tree
            n_tree += 1
            k = v % nt
            j = (v // nt) % ny
            i = v // (nt * ny)
            lvl[p] = 0
            ta[p] = i
            tb[p] = j
            te[p] = k
            tcls[p] = cls0[v]
            tlo[p] = glo[v]
            thi[p] = ghi[v]
            root[v] = p
        else:
            p = v - nc
        first = n_tree
        tchild[p] = first
        l1 = lvl[p] + 1
        f = float(np.int64(1) << l1)
        half_xy = 0.5 * math.sqrt(2.0) * cell_mm / f
        half_th = 0.5 * cell_rad / f
        for c in range(8):
            n = first + c
            a = 2 * ta[p] + (c & 1)
            b = 2 * tb[p] + ((c >> 1) & 1)
            e = 2 * te[p] + ((c >> 2) & 1)
            lvl[n] = l1
            ta[n] = a
            tb[n] = b
            te[n] = e
            tchild[n] = -1
            x0 = x_lo + a / f * cell_mm
            y0 = y_lo + b / f * cell_mm
            t0 = theta_lo + (e / f - 0.5) * cell_rad
            if tcls[p] == FREE:
                tcls[n] = FREE
            else:
                tcls[n] = _classify_box(
                    x0 + 0.5 * cell_mm / f,
                    y0 + 0.5 * cell_mm / f,
                    t0 + 0.5 * cell_rad / f,
                    edges,
                    part_radius,
                    centres,
                    radii,
                    half_xy,
                    half_th,
                    extra,
                )
            lo, hi = _box_heights(
                x0,
                x0 + cell_mm / f,
                y0,
                y0 + cell_mm / f,
                t0,
                t0 + cell_rad / f,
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
        n_tree += 8
    return n_tree


@njit(cache=True)
def _collect_leaves(node, qa0, qa1, qb0, qb1, qe0, qe1, L, lvl, ta, tb, te, tchild, base, out, nout, stack):
    """Append the leaves under ``node`` whose closed boxes meet the query box (finest units)."""
    stack[0] = node
    top = 1
    while top > 0:
        top -= 1
        n = stack[top]
        s = np.int64(1) << (L - lvl[n])
        a0 = ta[n] * s
        b0 = tb[n] * s
        e0 = te[n] * s
        if a0 > qa1 or a0 + s < qa0 or b0 > qb1 or b0 + s < qb0 or e0 > qe1 or e0 + s < qe0:
            continue
        if tchild[n] < 0:
            if nout < out.shape[0]:
                out[nout] = base + n
            nout += 1
        else:
            for c in range(8):
                stack[top] = tchild[n] + c
                top += 1
    return nout


@njit(cache=True)
def _box_of(v, S, L, nc, nt, ny, lvl, ta, tb, te):
    """Closed box of node ``v`` in finest units: (a0, a1, b0, b1, e0, e1)."""
    if v < nc:
        k = v % nt
        j = (v // nt) % ny
        i = v // (nt * ny)
        return i * S, (i + 1) * S, j * S, (j + 1) * S, k * S, (k + 1) * S
    n = v - nc
    s = np.int64(1) << (L - lvl[n])
    return ta[n] * s, (ta[n] + 1) * s, tb[n] * s, (tb[n] + 1) * s, te[n] * s, (te[n] + 1) * s


@njit(cache=True)
def _leaves_meeting(qa0, qa1, qb0, qb1, qe0, qe1, S, L, nx, ny, nt, root, lvl, ta, tb, te, tchild, nc, out, stack):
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
                        ta,
                        tb,
                        te,
                        tchild,
                        nc,
                        out,
                        nout,
                        stack,
                    )
    return nout


@njit(cache=True, inline="always")
def _own_cost(v, nc, use_hi, guided, L, cls0, glo, ghi, lvl, tcls, tlo, thi):
    """A leaf's cost in :func:`_leaf_minimax` (inf: left out)."""
    if v < nc:
        lo, hi, cl, level = glo[v], ghi[v], cls0[v], 0
    else:
        lo, hi, cl, level = tlo[v - nc], thi[v - nc], tcls[v - nc], lvl[v - nc]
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
    ta,
    tb,
    te,
    tchild,
    tcls,
    tlo,
    thi,
    n_tree,
):
    """Least bottleneck over chains of leaves (closed boxes meeting) from a seed to the x/y border.

    A leaf's cost is its largest height (``use_hi``) or its least one; a chain may use FREE leaves only
    (``free_only``) or every leaf that is not BLOCKED. ``guided`` (no bound, a guide to where FREE
    leaves could be made): a MIXED leaf costs its largest height plus its height range, and MIXED
    leaves at the finest level ``L`` are left out. Best-first on the bottleneck (ties: nearer the
    border first), so the first border leaf popped ends the search. Returns the bottleneck (inf: none),
    the end leaf (-1), each node's parent (size 0 without ``want_parents``), the nodes popped in order
    and their count, and each node's best bottleneck found.
    """
    nc = cls0.size
    n = nc + n_tree
    best = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.uint8)
    parents = np.full(n if want_parents else 0, -1, dtype=np.int64)
    popped = np.empty(1024, dtype=np.int64)
    n_popped = 0
    out = np.empty(4096, dtype=np.int64)
    stack = np.empty(16 * (L + 2), dtype=np.int64)
    heap = [(np.inf, np.int64(0), np.int64(0))]
    heap.pop()
    wx, wy = nx * S, ny * S
    for s in range(seeds.shape[0]):
        v = seeds[s]
        cl = cls0[v] if v < nc else tcls[v - nc]
        if cl == BLOCKED or (free_only and cl != FREE):
            continue
        own = _own_cost(v, nc, use_hi, guided, L, cls0, glo, ghi, lvl, tcls, tlo, thi)
        c = max(own, seed_cost[s])
        if c < best[v]:
            best[v] = c
            a0, a1, b0, b1, e0, e1 = _box_of(v, S, L, nc, nt, ny, lvl, ta, tb, te)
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
        a0, a1, b0, b1, e0, e1 = _box_of(u, S, L, nc, nt, ny, lvl, ta, tb, te)
        if a0 == 0 or b0 == 0 or a1 == wx or b1 == wy:
            return c, u, parents, popped, n_popped, best
        m = _leaves_meeting(a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, ta, tb, te, tchild, nc, out, stack)
        if m > out.size:
            out = np.empty(2 * m, dtype=np.int64)
            m = _leaves_meeting(a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, ta, tb, te, tchild, nc, out, stack)
        for q in range(m):
            w = out[q]
            if w == u or done[w]:
                continue
            cl = cls0[w] if w < nc else tcls[w - nc]
            if cl == BLOCKED or (free_only and cl != FREE):
                continue
            own = _own_cost(w, nc, use_hi, guided, L, cls0, glo, ghi, lvl, tcls, tlo, thi)
            cw = max(c, own)
            if cw < best[w]:
                best[w] = cw
                if want_parents:
                    parents[w] = u
                p0, p1, q0, q1, r0, r1 = _box_of(w, S, L, nc, nt, ny, lvl, ta, tb, te)
                heapq.heappush(heap, (cw, min(p0, q0, wx - p1, wy - q1), np.int64(w)))
    return np.inf, np.int64(-1), parents, popped, n_popped, best


@njit(cache=True)
def _leaf_of(fa, fb, fe, c, nc, root, tchild, ta, tb, te):
    """Id of a leaf containing the point (fa, fb, fe) (grid-cell units) of grid cell ``c``."""
    r = root[c]
    if r < 0:
        return c
    n = r
    level = 0
    while tchild[n] >= 0:
        level += 1
        f = float(np.int64(1) << level)
        ca = min(max(int(math.floor(fa * f)) - 2 * ta[n], 0), 1)
        cb = min(max(int(math.floor(fb * f)) - 2 * tb[n], 0), 1)
        ce = min(max(int(math.floor(fe * f)) - 2 * te[n], 0), 1)
        n = tchild[n] + ca + 2 * cb + 4 * ce
    return nc + n


@njit(cache=True)
def _fewest_unsure(
    seed, level, S, L, nx, ny, nt, cls0, root, glo, ghi, lvl, ta, tb, te, tchild, tcls, tlo, thi, n_tree
):
    """Fewest *unsure* leaves on a chain (closed boxes meeting) from ``seed`` to the x/y border below ``level``.

    Against the height ``level`` (mm) a leaf is *out* when BLOCKED or its least height is at least
    ``level``, *sure* when FREE with its largest height below ``level``, *unsure* otherwise. Searches
    the leaves that are not out, each unsure one costing 1 (best first; ties: nearer the border first).
    Returns the count (-1: no chain), the end leaf and each node's parent: a chain with a count of 0 is
    one of FREE leaves wholly below ``level``.
    """
    nc = cls0.size
    n = nc + n_tree
    best = np.full(n, np.int64(1) << 40)
    done = np.zeros(n, dtype=np.uint8)
    parents = np.full(n, -1, dtype=np.int64)
    out = np.empty(4096, dtype=np.int64)
    stack = np.empty(16 * (L + 2), dtype=np.int64)
    wx, wy = nx * S, ny * S
    heap = [(np.int64(0), np.int64(0), np.int64(0))]
    heap.pop()
    c0 = _unsure_cost(seed, nc, level, cls0, glo, ghi, tcls, tlo, thi)
    if c0 < 0:
        return np.int64(-1), np.int64(-1), parents
    if c0 > 0:
        c0 = S if seed < nc else np.int64(1) << (L - lvl[seed - nc])
    best[seed] = c0
    a0, a1, b0, b1, e0, e1 = _box_of(seed, S, L, nc, nt, ny, lvl, ta, tb, te)
    heapq.heappush(heap, (np.int64(c0), min(a0, b0, wx - a1, wy - b1), np.int64(seed)))
    while len(heap) > 0:
        c, _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = 1
        a0, a1, b0, b1, e0, e1 = _box_of(u, S, L, nc, nt, ny, lvl, ta, tb, te)
        if a0 == 0 or b0 == 0 or a1 == wx or b1 == wy:
            return c, u, parents
        m = _leaves_meeting(a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, ta, tb, te, tchild, nc, out, stack)
        if m > out.size:
            out = np.empty(2 * m, dtype=np.int64)
            m = _leaves_meeting(a0, a1, b0, b1, e0, e1, S, L, nx, ny, nt, root, lvl, ta, tb, te, tchild, nc, out, stack)
        for q in range(m):
            w = out[q]
            if w == u or done[w]:
                continue
            cw = _unsure_cost(w, nc, level, cls0, glo, ghi, tcls, tlo, thi)
            if cw < 0:
                continue
            if cw > 0:  # an unsure leaf costs its size: the chain keeps to the leaves split already
                cw = S if w < nc else np.int64(1) << (L - lvl[w - nc])
            cw += c
            if cw < best[w]:
                best[w] = cw
                parents[w] = u
                p0, p1, q0, q1, r0, r1 = _box_of(w, S, L, nc, nt, ny, lvl, ta, tb, te)
                heapq.heappush(heap, (np.int64(cw), min(p0, q0, wx - p1, wy - q1), np.int64(w)))
    return np.int64(-1), np.int64(-1), parents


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
