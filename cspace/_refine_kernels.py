"""Private numba kernels of :mod:`cspace.refine`: leaves' adjacency, 0-1 searches, splitting, soft-free suspects.

No input checks here: :class:`cspace.refine.CegarSearch` and :func:`cspace.refine.split_soft_cells` take
the grid's classes, build the FREE components and the tree arrays, then call these. Every cell is
classified by the certified kernel :func:`cspace._kernels._classify_box`; the soundness of what these
searches find is argued in :mod:`cspace.refine`. Lengths are mm, angles radians inside the kernels.
"""

import math

import numpy as np
from numba import njit

from cspace._kernels import BLOCKED, FREE, MIXED, _classify_box

#: "No chain": larger than any count of MIXED leaves.
_INF = np.int64(1 << 40)
_B_FREE, _B_MIXED, _B_BLOCKED = np.int8(FREE), np.int8(MIXED), np.int8(BLOCKED)


# ---------------------------------------------------------------------------------------------------
# numba kernels. Coordinates: a leaf of level l has integer coordinates (a, b, e) at its level; in
# "finest units" (S = 2^max_level per grid cell) it is the closed box [a s, (a + 1) s] x ... with
# s = 2^(max_level - l). Grid cell (i, j, k) is [i S, (i + 1) S] x [j S, (j + 1) S] x [k S, (k + 1) S];
# theta coordinate E stands for the angle theta_lo + (E / S - 1/2) cell_deg.
# Node ids of the search: [0, nc) grid cells (never split, MIXED); [nc, nc + nlab) components of
# FREE grid cells; [nc + nlab, ...) tree nodes (leaves only).
# ---------------------------------------------------------------------------------------------------


@njit(cache=True)
def _collect(node, qa0, qa1, qb0, qb1, qe0, qe1, L, lvl, ta, tb, te, tcls, tchild, base, out, nout, stack):
    """Append the non-BLOCKED leaves under ``node`` whose closed boxes meet the query box."""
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
            if tcls[n] != _B_BLOCKED:
                if nout < out.shape[0]:
                    out[nout] = base + n
                nout += 1  # counted past the end: the caller reports the overflow
        else:
            for c in range(8):
                stack[top] = tchild[n] + c
                top += 1
    return nout


@njit(cache=True)
def _neighbours(
    qa0,
    qa1,
    qb0,
    qb1,
    qe0,
    qe1,
    S,
    L,
    nx,
    ny,
    nt,
    periodic,
    cls0,
    root,
    flab,
    nc,
    nlab,
    lvl,
    ta,
    tb,
    te,
    tcls,
    tchild,
    out,
    stack,
):
    """Ids of every non-BLOCKED leaf (or FREE component) whose closed box meets the query box."""
    nout = 0
    base_tree = nc + nlab
    i_lo = max(0, (qa0 + S - 1) // S - 1)
    i_hi = min(nx - 1, qa1 // S)
    j_lo = max(0, (qb0 + S - 1) // S - 1)
    j_hi = min(ny - 1, qb1 // S)
    k_lo = (qe0 + S - 1) // S - 1
    k_hi = qe1 // S
    for i in range(i_lo, i_hi + 1):
        for j in range(j_lo, j_hi + 1):
            for kk in range(k_lo, k_hi + 1):
                if periodic:
                    k = kk % nt
                elif kk < 0 or kk >= nt:
                    continue
                else:
                    k = kk
                shift = (k - kk) * S
                c = (i * ny + j) * nt + k
                r = root[c]
                if r < 0:
                    cl = cls0[c]
                    if cl == _B_FREE:
                        v = nc + flab[c] - 1
                    elif cl == _B_MIXED:
                        v = c
                    else:
                        continue
                    if nout < out.shape[0]:
                        out[nout] = v
                    nout += 1
                else:
                    nout = _collect(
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
                        tcls,
                        tchild,
                        base_tree,
                        out,
                        nout,
                        stack,
                    )
    return nout


@njit(cache=True)
def _scan_free_pairs(cls0, flab, ftouch, nx, ny, nt, periodic, fill, lab, fi, fj, fk, mc):
    """Count the (FREE cell, MIXED neighbour) pairs; with ``fill``, also write them into the arrays.

    FREE cells of components on the border (``ftouch``) are left out: the searches never expand such
    a component (a chain from q_obj ends at its first border node, and the search from the border
    neither starts from nor enters one), so their neighbours are never read.
    """
    m = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nt):
                c = (i * ny + j) * nt + k
                if cls0[c] != _B_MIXED:
                    continue
                for di in range(-1, 2):
                    for dj in range(-1, 2):
                        for dk in range(-1, 2):
                            a, b, kk = i + di, j + dj, k + dk
                            if a < 0 or b < 0 or a >= nx or b >= ny:
                                continue
                            if periodic:
                                e = kk % nt
                            elif kk < 0 or kk >= nt:
                                continue
                            else:
                                e = kk
                            f = (a * ny + b) * nt + e
                            if cls0[f] != _B_FREE or ftouch[flab[f]]:
                                continue
                            if fill:
                                lab[m] = flab[f]
                                fi[m] = a
                                fj[m] = b
                                fk[m] = kk
                                mc[m] = c
                            m += 1
    return m


@njit(cache=True)
def _free_pairs(cls0, flab, ftouch, nx, ny, nt, periodic):
    """Every (FREE cell, MIXED neighbour) pair of the grid: label, free cell (i, j, unwrapped k), mixed cell.

    Only FREE components that do not touch the border (see :func:`_scan_free_pairs`).
    """
    none = np.empty(0, dtype=np.int64)
    n = _scan_free_pairs(cls0, flab, ftouch, nx, ny, nt, periodic, False, none, none, none, none, none)
    lab = np.empty(n, dtype=np.int64)
    fi = np.empty(n, dtype=np.int64)
    fj = np.empty(n, dtype=np.int64)
    fk = np.empty(n, dtype=np.int64)
    mc = np.empty(n, dtype=np.int64)
    _scan_free_pairs(cls0, flab, ftouch, nx, ny, nt, periodic, True, lab, fi, fj, fk, mc)
    return lab, fi, fj, fk, mc


@njit(cache=True)
def _cost(v, nc, nlab, tcls):
    if v < nc:
        return 1
    if v < nc + nlab:
        return 0
    return 0 if tcls[v - nc - nlab] == _B_FREE else 1


@njit(cache=True)
def _on_border(v, S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te):
    if v < nc:
        k = v % nt
        j = (v // nt) % ny
        i = v // (nt * ny)
        return i == 0 or j == 0 or i == nx - 1 or j == ny - 1 or (not periodic and (k == 0 or k == nt - 1))
    if v < nc + nlab:
        return ftouch[v - nc + 1]
    n = v - nc - nlab
    s = np.int64(1) << (L - lvl[n])
    if ta[n] * s == 0 or tb[n] * s == 0 or (ta[n] + 1) * s == nx * S or (tb[n] + 1) * s == ny * S:
        return True
    return not periodic and (te[n] * s == 0 or (te[n] + 1) * s == nt * S)


@njit(cache=True)
def _relax(
    out,
    nout,
    u,
    layer,
    within,
    limit,
    nc,
    nlab,
    base_tree,
    ftouch,
    backward,
    near,
    tcls,
    dist,
    cur,
    n_cur,
    nxt,
    n_nxt,
    touched,
    n_touched,
):
    """Relax the edges from ``u`` to the ``nout`` collected neighbours of the 0-1 search.

    MIXED leaves cost 1, onto the next layer ``nxt``; the others 0, onto ``cur``. Returns the new
    ``(n_cur, n_nxt, n_touched)``. Marks ``u`` in ``near`` when a neighbour is a FREE component on the
    border (skipped when searching ``backward``). A node whose ``dist`` leaves ``_INF`` is appended to
    ``touched`` (each node once), so that the caller can reset ``dist`` where it changed only.
    """
    for q in range(nout):
        v = out[q]
        if within[v] > limit:
            continue
        if nc <= v < base_tree and ftouch[v - nc + 1]:
            if backward:
                continue
            near[u] = 1
        w = _cost(v, nc, nlab, tcls)
        if layer + w < dist[v]:
            if dist[v] == _INF:
                touched[n_touched] = v
                n_touched += 1
            dist[v] = layer + w
            if w == 0:
                cur[n_cur] = v
                n_cur += 1
            else:
                nxt[n_nxt] = v
                n_nxt += 1
    return n_cur, n_nxt, n_touched


@njit(cache=True)
def _search(
    sources,
    dist,
    S,
    L,
    nx,
    ny,
    nt,
    periodic,
    cls0,
    root,
    flab,
    ftouch,
    nc,
    nlab,
    p_ptr,
    p_fi,
    p_fj,
    p_fk,
    p_mc,
    lvl,
    ta,
    tb,
    te,
    tcls,
    tchild,
    slack,
    buf_a,
    buf_b,
    out,
    stack,
    within,
    limit,
    backward,
    near,
    touched,
    n_touched,
):
    """0-1 breadth-first search over the leaves from ``sources``.

    Fills ``dist``; returns the fewest MIXED leaves on a chain to the border (``_INF`` when none),
    searching ``slack`` layers beyond it; -1 when the neighbour buffer ``out`` overflowed (then nothing
    may be concluded).

    The search only enters nodes whose ``within`` entry is at most ``limit``. The first search (from
    q_obj) ends a chain at its first node on the border (it does not go on into Q_dist) and marks in
    ``near`` the nodes next to a FREE component on the border. The second search (``backward``, from
    the border, which only aims the splitting) starts from those nodes instead of expanding the large
    FREE components on the border, and enters only nodes of the first one's cheapest chains.

    Every node whose ``dist`` leaves ``_INF`` is appended once to ``touched``; ``n_touched[0]`` counts
    them (``dist`` must be ``_INF`` wherever ``touched`` does not list it on entry). The caller resets
    ``dist`` (and ``near``) at those nodes only, so that a round costs what it reaches, not the grid.
    """
    base_tree = nc + nlab
    nt_ = n_touched[0]
    cur, nxt = buf_a, buf_b
    n_cur = 0
    n_nxt = 0
    for s in sources:
        if within[s] > limit or (backward and nc <= s < base_tree and ftouch[s - nc + 1]):
            continue
        w = _cost(s, nc, nlab, tcls)
        if w < dist[s]:
            if dist[s] == _INF:
                touched[nt_] = s
                nt_ += 1
            dist[s] = w
            if w == 0:
                cur[n_cur] = s
                n_cur += 1
            else:
                nxt[n_nxt] = s
                n_nxt += 1
    layer = 0
    best = _INF
    while True:
        h = 0
        while h < n_cur:
            u = cur[h]
            h += 1
            if dist[u] != layer:
                continue
            if _on_border(u, S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te):
                if best == _INF:
                    best = layer
                if not backward:
                    continue
            nout = 0
            if u < nc:
                k = u % nt
                j = (u // nt) % ny
                i = u // (nt * ny)
                nout = _neighbours(
                    i * S,
                    (i + 1) * S,
                    j * S,
                    (j + 1) * S,
                    k * S,
                    (k + 1) * S,
                    S,
                    L,
                    nx,
                    ny,
                    nt,
                    periodic,
                    cls0,
                    root,
                    flab,
                    nc,
                    nlab,
                    lvl,
                    ta,
                    tb,
                    te,
                    tcls,
                    tchild,
                    out,
                    stack,
                )
            elif u < base_tree:
                lab = u - nc + 1
                for p in range(p_ptr[lab], p_ptr[lab + 1]):
                    c = p_mc[p]
                    if root[c] < 0:
                        if nout < out.shape[0]:
                            out[nout] = c
                        nout += 1
                    else:
                        nout = _collect(
                            root[c],
                            p_fi[p] * S,
                            (p_fi[p] + 1) * S,
                            p_fj[p] * S,
                            (p_fj[p] + 1) * S,
                            p_fk[p] * S,
                            (p_fk[p] + 1) * S,
                            L,
                            lvl,
                            ta,
                            tb,
                            te,
                            tcls,
                            tchild,
                            base_tree,
                            out,
                            nout,
                            stack,
                        )
                    if nout > out.shape[0]:
                        n_touched[0] = nt_
                        return np.int64(-1)
                    if nout > out.shape[0] - 65536:  # flush: relax what is collected so far
                        n_cur, n_nxt, nt_ = _relax(
                            out,
                            nout,
                            u,
                            layer,
                            within,
                            limit,
                            nc,
                            nlab,
                            base_tree,
                            ftouch,
                            backward,
                            near,
                            tcls,
                            dist,
                            cur,
                            n_cur,
                            nxt,
                            n_nxt,
                            touched,
                            nt_,
                        )
                        nout = 0
            else:
                n = u - base_tree
                s = np.int64(1) << (L - lvl[n])
                nout = _neighbours(
                    ta[n] * s,
                    (ta[n] + 1) * s,
                    tb[n] * s,
                    (tb[n] + 1) * s,
                    te[n] * s,
                    (te[n] + 1) * s,
                    S,
                    L,
                    nx,
                    ny,
                    nt,
                    periodic,
                    cls0,
                    root,
                    flab,
                    nc,
                    nlab,
                    lvl,
                    ta,
                    tb,
                    te,
                    tcls,
                    tchild,
                    out,
                    stack,
                )
            if nout > out.shape[0]:
                n_touched[0] = nt_
                return np.int64(-1)  # more neighbours than the buffer holds: no verdict
            n_cur, n_nxt, nt_ = _relax(
                out,
                nout,
                u,
                layer,
                within,
                limit,
                nc,
                nlab,
                base_tree,
                ftouch,
                backward,
                near,
                tcls,
                dist,
                cur,
                n_cur,
                nxt,
                n_nxt,
                touched,
                nt_,
            )
        if n_nxt == 0 or (best != _INF and layer >= best + slack):
            break
        cur, nxt = nxt, cur
        n_cur = n_nxt
        n_nxt = 0
        layer += 1
    n_touched[0] = nt_
    return best


@njit(cache=True)
def _border_sources(S, L, nx, ny, nt, periodic, cls0, root, nc, nlab, ftouch, lvl, ta, tb, te, tcls, tchild, n_tree):
    """Ids of every leaf (or FREE component) that touches the window border."""
    out = []
    for lab in range(1, nlab + 1):
        if ftouch[lab]:
            out.append(nc + lab - 1)
    for c in range(nc):
        if (
            cls0[c] == _B_MIXED
            and root[c] < 0
            and _on_border(c, S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te)
        ):
            out.append(c)
    for v in _tree_border(S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te, tcls, tchild, n_tree):
        out.append(v)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res


@njit(cache=True)
def _tree_border(S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te, tcls, tchild, n_tree):
    """Ids of the non-BLOCKED tree leaves that touch the window border."""
    out = []
    for n in range(n_tree):
        if (
            tchild[n] < 0
            and tcls[n] != _B_BLOCKED
            and _on_border(nc + nlab + n, S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te)
        ):
            out.append(nc + nlab + n)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res


@njit(cache=True)
def _select(dq, db, m_slack, nc, nlab, n_tree, L, cls0, root, lvl, tcls, tchild, reached, n_reached):
    """MIXED leaves that can still be split and lie on a chain of at most ``m_slack`` MIXED leaves, ascending.

    Only nodes with ``db < _INF`` qualify, and ``reached[:n_reached]`` lists every such node (the second
    search's ``touched``), so only those are looked at.
    """
    out = []
    base = nc + nlab
    for q in range(n_reached):
        v = reached[q]
        if dq[v] >= _INF or db[v] >= _INF or dq[v] + db[v] - 1 > m_slack:
            continue
        if v < nc:
            if cls0[v] == _B_MIXED and root[v] < 0:
                out.append(v)
        elif v >= base:
            n = v - base
            if n < n_tree and tchild[n] < 0 and tcls[n] == _B_MIXED and lvl[n] < L:
                out.append(v)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    res.sort()
    return res


@njit(cache=True)
def _split(
    ids,
    n_tree,
    nc,
    nlab,
    nx,
    ny,
    nt,
    root,
    lvl,
    ta,
    tb,
    te,
    tcls,
    tchild,
    tcell,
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
):
    """Split each leaf of ``ids`` (a grid cell or a tree leaf) into 8 classified children; new tree size."""
    base = nc + nlab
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
            tcls[p] = _B_MIXED
            tcell[p] = v
            root[v] = p
        else:
            p = v - base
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
            tcell[n] = tcell[p]
            x = x_lo + (a + 0.5) / f * cell_mm
            y = y_lo + (b + 0.5) / f * cell_mm
            th = theta_lo + ((e + 0.5) / f - 0.5) * cell_rad
            tcls[n] = _classify_box(x, y, th, edges, part_radius, centres, radii, polys, half_xy, half_th, extra)
        n_tree += 8
    return n_tree


@njit(cache=True)
def _leaf_at(fa, fb, fe, c, nc, nlab, cls0, flab, root, tchild, ta, tb, te):
    """Id of a leaf containing the point (fa, fb, fe) (grid-cell units) of grid cell ``c``."""
    r = root[c]
    if r < 0:
        return nc + flab[c] - 1 if cls0[c] == _B_FREE else c
    n = r
    level = 0
    while tchild[n] >= 0:
        level += 1
        f = float(np.int64(1) << level)
        ca = min(max(int(math.floor(fa * f)) - 2 * ta[n], 0), 1)
        cb = min(max(int(math.floor(fb * f)) - 2 * tb[n], 0), 1)
        ce = min(max(int(math.floor(fe * f)) - 2 * te[n], 0), 1)
        n = tchild[n] + ca + 2 * cb + 4 * ce
    return nc + nlab + n


@njit(cache=True)
def _soft_blocked_reached(dq, nc, nlab, n_tree, soft0, label_soft_ok, tcell, tchild, tcls):
    """Whether every leaf the search reached lies in a grid cell that is surely soft-blocked."""
    for c in range(nc):
        if dq[c] < _INF and soft0[c] != _B_BLOCKED:
            return False
    for lab in range(1, nlab + 1):
        if dq[nc + lab - 1] < _INF and not label_soft_ok[lab]:
            return False
    base = nc + nlab
    for n in range(n_tree):
        if tchild[n] < 0 and tcls[n] != _B_BLOCKED and dq[base + n] < _INF and soft0[tcell[n]] != _B_BLOCKED:
            return False
    return True


@njit(cache=True)
def _soft_cells(
    cells,
    linked,
    max_level,
    max_leaves,
    x_lo,
    y_lo,
    cell_mm,
    theta_lo,
    cell_rad,
    r_edges,
    r_radius,
    r_centres,
    r_radii,
    r_polys,
    s_edges,
    s_radius,
    s_centres,
    s_radii,
    s_polys,
    extra,
):
    """Split the grid cells ``cells`` (rows i, j, k) that may be soft-free, depth first.

    Used for a closed cage (:func:`cspace.refine.split_soft_cells` with a rigid part) and, with no rigid part
    (``r_edges`` of no rows: every child is rigid-free) and every cell ``linked``, for an enclosed pocket
    of possibly soft-free cells (Eq. 10). A child is settled when it is rigid-BLOCKED (it holds no
    configuration of C_free) or soft-BLOCKED (none of C'_free). In a cell of ``linked`` (surely
    rigid-free and joined to q_obj, or in the pocket), a soft-FREE child, or a child centre that is
    exactly soft-free beyond ``extra``, is a witness. Returns ``(status, x, y, theta)``: 1 with the
    witness (mm, mm, rad); 0 when every child is settled; -1 when some child is still MIXED at
    ``max_level``; -2 when ``max_leaves`` children were made.
    """
    cap = 8 * max_level + cells.shape[0] + 8
    sl = np.empty(cap, dtype=np.int64)
    sa = np.empty(cap, dtype=np.int64)
    sb = np.empty(cap, dtype=np.int64)
    se = np.empty(cap, dtype=np.int64)
    sk = np.empty(cap, dtype=np.bool_)
    top = 0
    for q in range(cells.shape[0]):
        sl[top] = 0
        sa[top] = cells[q, 0]
        sb[top] = cells[q, 1]
        se[top] = cells[q, 2]
        sk[top] = linked[q]
        top += 1
    undecided = False
    made = 0
    while top > 0:
        top -= 1
        l1 = sl[top] + 1
        a0, b0, e0, lk = sa[top], sb[top], se[top], sk[top]
        f = float(np.int64(1) << l1)
        half_xy = 0.5 * math.sqrt(2.0) * cell_mm / f
        half_th = 0.5 * cell_rad / f
        made += 8
        if made > max_leaves:
            return -2, 0.0, 0.0, 0.0
        for c in range(8):
            a = 2 * a0 + (c & 1)
            b = 2 * b0 + ((c >> 1) & 1)
            e = 2 * e0 + ((c >> 2) & 1)
            x = x_lo + (a + 0.5) / f * cell_mm
            y = y_lo + (b + 0.5) / f * cell_mm
            th = theta_lo + ((e + 0.5) / f - 0.5) * cell_rad
            cr = _classify_box(x, y, th, r_edges, r_radius, r_centres, r_radii, r_polys, half_xy, half_th, extra)
            if cr == _B_BLOCKED:
                continue
            cs = _classify_box(x, y, th, s_edges, s_radius, s_centres, s_radii, s_polys, half_xy, half_th, extra)
            if cs == _B_BLOCKED:
                continue
            if lk and (
                cs == _B_FREE
                or _classify_box(x, y, th, s_edges, s_radius, s_centres, s_radii, s_polys, 0.0, 0.0, extra) == _B_FREE
            ):
                return 1, x, y, th
            if l1 < max_level:
                sl[top] = l1
                sa[top] = a
                sb[top] = b
                se[top] = e
                sk[top] = lk
                top += 1
            else:
                undecided = True
    return (-1 if undecided else 0), 0.0, 0.0, 0.0


@njit(cache=True)
def _reached_cells(dq, nc, nlab, n_tree, flab, tcell, tchild, tcls, out):
    """Mark in ``out`` (bool, one per grid cell) every grid cell holding a leaf the search reached.

    Unsplit cells by their own node, FREE cells by their component's node, split cells by their
    reached non-BLOCKED leaves. A cell marked without need only makes a later proof harder.
    """
    reached_label = np.zeros(nlab + 1, dtype=np.bool_)
    for lab in range(1, nlab + 1):
        reached_label[lab] = dq[nc + lab - 1] < _INF
    for c in range(nc):
        if dq[c] < _INF or (flab[c] > 0 and reached_label[flab[c]]):
            out[c] = True
    base = nc + nlab
    for n in range(n_tree):
        if tchild[n] < 0 and tcls[n] != _B_BLOCKED and dq[base + n] < _INF:
            out[tcell[n]] = True


@njit(cache=True)
def _replay_ids(addr, level, nx, ny, nt, nc, nlab, L, cls0, root, lvl, ta, tb, te, tcls, tchild):
    """Ids of the leaves at ``addr`` (rows level, a, b, e in this grid's coordinates) of ``level`` to split.

    Only a MIXED leaf below ``L`` is returned (a grid cell: MIXED and not split; a tree node: a MIXED
    leaf); an address outside the grid, or whose box is not a leaf here, is skipped.
    """
    out = []
    base = nc + nlab
    for q in range(addr.shape[0]):
        if addr[q, 0] != level:
            continue
        a, b, e = addr[q, 1], addr[q, 2], addr[q, 3]
        i, j, k = a >> level, b >> level, e >> level
        if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nt:
            continue
        c = (i * ny + j) * nt + k
        if level == 0:
            if cls0[c] == _B_MIXED and root[c] < 0:
                out.append(c)
            continue
        n = root[c]
        if n < 0:
            continue
        found = True
        for lv in range(1, level + 1):
            if tchild[n] < 0:
                found = False
                break
            sh = level - lv
            n = tchild[n] + ((a >> sh) & 1) + 2 * ((b >> sh) & 1) + 4 * ((e >> sh) & 1)
        if found and tchild[n] < 0 and tcls[n] == _B_MIXED and lvl[n] < L:
            out.append(base + n)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res
