"""Adaptive refinement of mixed cells where a uniform grid cannot decide (issue 4, item 2).

A check on a uniform grid (:func:`verify.check.check_setting`) leaves a verdict
``unknown`` when mixed cells (neither surely free nor surely blocked) decide
it: a narrow passage of q_obj's cage, or a small pocket of ``C'_free``. This
module refines only those cells, octree-like: a MIXED cell is split into
2 x 2 x 2 children (halving x, y and theta), each classified by the same
certified kernel (:func:`cspace._kernels._classify_box`) with its own, halved
bound; MIXED children are split again, down to ``max_level`` halvings
(cells ``2^-max_level`` times the grid's, mm and degrees).

Rigid caging: a CEGAR loop
--------------------------
The *leaves* are the grid's cells that were never split and the children
that were not split again. Their closed boxes cover the window. Two leaves
are *adjacent* when their closed boxes meet (a face, an edge or a corner, at
any levels; theta is periodic, so leaves meet across the seam). Each round:

1. A 0-1 breadth-first search from q_obj's leaf over the non-BLOCKED leaves
   (cost 1 for entering a MIXED leaf, 0 for a FREE one) finds the fewest MIXED
   leaves on any chain from q_obj to the window border (``Q_dist``).
2. No chain at all: **caging is proven.** Every free configuration lies in a
   non-BLOCKED leaf (a BLOCKED leaf holds none), and a continuous path that
   leaves a closed box enters a box meeting it, so any path of free
   configurations from q_obj stays among the leaves the search reached
   (full, 26-like connectivity across levels and the theta seam: the
   over-approximation). None touches the border, so no path reaches Q_dist.
3. A chain of FREE leaves only: **an escape is proven.** A FREE leaf is free
   throughout its closed box (the certified bound holds on the closed box), so
   two FREE leaves whose closed boxes share a point are joined by the straight
   segments from their centres to that point, inside their union; q_obj lies in
   the first leaf (a box is convex) and the last touches Q_dist. This is the
   under-approximation; it is sound with corner contacts, so it needs no face
   connectivity (face-adjacent chains, as on the uniform grid, are a special
   case).
4. Otherwise a second search from the border gives each leaf the fewest MIXED
   leaves on a chain through it; every MIXED leaf on a cheapest chain (within
   ``slack``) is split, and the round repeats, until a budget of leaves or
   seconds is spent (``unknown``).

A coarse FREE cell is free throughout, so the grid's FREE cells are merged
into components (full connectivity) once: each component is one node of the
search, whatever its size. Splitting only ever shrinks the over-approximation
and grows the under-approximation, so a verdict proven at any round is the
verdict of the exact configuration space.

Soft deformation follows: once the cage is proven, it is proven when every
leaf the first search reached lies in a grid cell that is surely soft-blocked
(``C'_free``, Eq. 2); an escape refutes it (Q_dist is soft-free).

Eq. 10 pockets
--------------
A component of possibly soft-free cells that does not reach the border
(an *enclosed* component, full connectivity) made of MIXED cells only leaves
Eq. 10 ``unknown``. Splitting its cells recursively either finds a FREE leaf,
a **witness** that ``C'_free_ICS`` is not empty (the leaf's own component is
part of the enclosed one, which nothing outside it touches: splitting cannot
join components), or proves every leaf BLOCKED: the pocket holds no soft-free
configuration. When every enclosed component is so removed, every remaining
component reaches the border, which is what ``"empty at this resolution"``
says on the uniform grid.

``"empty at this resolution"`` is no proof: a pocket may be joined to Q_dist
through mixed cells only. The CEGAR loop above, run on the soft part against
the soft fingers from a surely soft-free cell (in a component of surely
soft-free cells that does not touch the border), refutes it when it proves
that cell's possibly soft-free component closed: the cell is then in
``C'_free_ICS``.

Units: mm and degrees at every interface.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from cspace._kernels import _classify_box
from cspace.clearance import BLOCKED, FLOAT_ALLOWANCE_MM, FREE, MIXED, polygon_edges
from cspace.grid import make_grid
from cspace.symmetry import SYMMETRY_TOLERANCE_MM, rotational_symmetry
from cspace.topology import label_periodic
from verify.check import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN, CheckResult

__all__ = ["RefineBudget", "RefinedCage", "refine_cage", "refine_pockets", "DEFAULT_MAX_LEVEL"]

#: Default number of halvings of the grid's cells (1 mm -> 1/64 mm, 1 degree -> 1/64 degree).
DEFAULT_MAX_LEVEL = 6

_INF = np.int64(1 << 40)
_B_FREE, _B_MIXED, _B_BLOCKED = np.int8(FREE), np.int8(MIXED), np.int8(BLOCKED)


@dataclass(frozen=True)
class RefineBudget:
    """Limits of one refinement.

    Attributes
    ----------
    max_level : int
        Most halvings of a grid cell (its children are ``2^-max_level`` of its size, mm and degrees).
    max_leaves : int
        Most cells created by splitting; beyond it the verdict stays ``unknown``.
    seconds : float
        Wall-time limit, s.
    max_rounds : int
        Most rounds of search and splitting.
    slack : int
        Split the MIXED cells of every chain with at most this many more MIXED cells than the cheapest.
    """

    max_level: int = DEFAULT_MAX_LEVEL
    max_leaves: int = 4_000_000
    seconds: float = 60.0
    max_rounds: int = 400
    slack: int = 0

    def __post_init__(self):
        if not (isinstance(self.max_level, int) and 1 <= self.max_level <= 12):
            raise ValueError(f"max_level must be an integer from 1 to 12, got {self.max_level!r}")
        if not (self.max_leaves > 0 and self.seconds > 0 and self.max_rounds > 0):
            raise ValueError("refinement budget (leaves, seconds, rounds) must be > 0")


@dataclass
class RefinedCage:
    """Outcome of :func:`refine_cage`: verdicts and how they were reached."""

    verdict: dict
    reasons: dict
    rounds: int
    leaves: int
    finest_cell_mm: float
    finest_cell_deg: float
    seconds: float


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
def _neighbours(qa0, qa1, qb0, qb1, qe0, qe1, S, L, nx, ny, nt, periodic, cls0, root, flab, nc, nlab,
                lvl, ta, tb, te, tcls, tchild, out, stack):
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
                    nout = _collect(r, qa0, qa1, qb0, qb1, qe0 + shift, qe1 + shift, L, lvl, ta, tb, te, tcls,
                                    tchild, base_tree, out, nout, stack)
    return nout


@njit(cache=True)
def _scan_free_pairs(cls0, flab, nx, ny, nt, periodic, fill, lab, fi, fj, fk, mc):
    """Count the (FREE cell, MIXED neighbour) pairs; with ``fill``, also write them into the arrays."""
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
                            if cls0[f] != _B_FREE:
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
def _free_pairs(cls0, flab, nx, ny, nt, periodic):
    """Every (FREE cell, MIXED neighbour) pair of the grid: label, free cell (i, j, unwrapped k), mixed cell."""
    none = np.empty(0, dtype=np.int64)
    n = _scan_free_pairs(cls0, flab, nx, ny, nt, periodic, False, none, none, none, none, none)
    lab = np.empty(n, dtype=np.int64)
    fi = np.empty(n, dtype=np.int64)
    fj = np.empty(n, dtype=np.int64)
    fk = np.empty(n, dtype=np.int64)
    mc = np.empty(n, dtype=np.int64)
    _scan_free_pairs(cls0, flab, nx, ny, nt, periodic, True, lab, fi, fj, fk, mc)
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
def _relax(out, nout, u, layer, within, limit, nc, nlab, base_tree, ftouch, backward, near, tcls, dist,
           cur, n_cur, nxt, n_nxt):
    """Relax the edges from ``u`` to the ``nout`` collected neighbours of the 0-1 search (MIXED leaves cost 1,
    onto the next layer ``nxt``; the others 0, onto ``cur``); returns the new ``(n_cur, n_nxt)``. Marks ``u``
    in ``near`` when a neighbour is a FREE component on the border (skipped when searching ``backward``)."""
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
            dist[v] = layer + w
            if w == 0:
                cur[n_cur] = v
                n_cur += 1
            else:
                nxt[n_nxt] = v
                n_nxt += 1
    return n_cur, n_nxt


@njit(cache=True)
def _search(sources, dist, S, L, nx, ny, nt, periodic, cls0, root, flab, ftouch, nc, nlab,
            p_ptr, p_fi, p_fj, p_fk, p_mc, lvl, ta, tb, te, tcls, tchild, slack, buf_a, buf_b, out, stack,
            within, limit, backward, near):
    """0-1 breadth-first search over the leaves from ``sources``; fills ``dist``; returns the fewest MIXED
    leaves on a chain to the border (``_INF`` when none), searching ``slack`` layers beyond it; -1 when
    the neighbour buffer ``out`` overflowed (then nothing may be concluded).

    The search only enters nodes whose ``within`` entry is at most ``limit``. The first search (from
    q_obj) ends a chain at its first node on the border (it does not go on into Q_dist) and marks in
    ``near`` the nodes next to a FREE component on the border. The second search (``backward``, from
    the border, which only aims the splitting) starts from those nodes instead of expanding the large
    FREE components on the border, and enters only nodes of the first one's cheapest chains."""
    base_tree = nc + nlab
    cur, nxt = buf_a, buf_b
    n_cur = 0
    n_nxt = 0
    for s in sources:
        if within[s] > limit or (backward and nc <= s < base_tree and ftouch[s - nc + 1]):
            continue
        w = _cost(s, nc, nlab, tcls)
        if w < dist[s]:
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
                nout = _neighbours(i * S, (i + 1) * S, j * S, (j + 1) * S, k * S, (k + 1) * S, S, L, nx, ny, nt,
                                   periodic, cls0, root, flab, nc, nlab, lvl, ta, tb, te, tcls, tchild, out, stack)
            elif u < base_tree:
                lab = u - nc + 1
                for p in range(p_ptr[lab], p_ptr[lab + 1]):
                    c = p_mc[p]
                    if root[c] < 0:
                        if nout < out.shape[0]:
                            out[nout] = c
                        nout += 1
                    else:
                        nout = _collect(root[c], p_fi[p] * S, (p_fi[p] + 1) * S, p_fj[p] * S, (p_fj[p] + 1) * S,
                                        p_fk[p] * S, (p_fk[p] + 1) * S, L, lvl, ta, tb, te, tcls, tchild,
                                        base_tree, out, nout, stack)
                    if nout > out.shape[0]:
                        return np.int64(-1)
                    if nout > out.shape[0] - 65536:  # flush: relax what is collected so far
                        n_cur, n_nxt = _relax(out, nout, u, layer, within, limit, nc, nlab, base_tree, ftouch,
                                              backward, near, tcls, dist, cur, n_cur, nxt, n_nxt)
                        nout = 0
            else:
                n = u - base_tree
                s = np.int64(1) << (L - lvl[n])
                nout = _neighbours(ta[n] * s, (ta[n] + 1) * s, tb[n] * s, (tb[n] + 1) * s, te[n] * s,
                                   (te[n] + 1) * s, S, L, nx, ny, nt, periodic, cls0, root, flab, nc, nlab,
                                   lvl, ta, tb, te, tcls, tchild, out, stack)
            if nout > out.shape[0]:
                return np.int64(-1)  # more neighbours than the buffer holds: no verdict
            n_cur, n_nxt = _relax(out, nout, u, layer, within, limit, nc, nlab, base_tree, ftouch, backward, near,
                                  tcls, dist, cur, n_cur, nxt, n_nxt)
        if n_nxt == 0 or (best != _INF and layer >= best + slack):
            break
        cur, nxt = nxt, cur
        n_cur = n_nxt
        n_nxt = 0
        layer += 1
    return best


@njit(cache=True)
def _border_sources(S, L, nx, ny, nt, periodic, cls0, root, nc, nlab, ftouch, lvl, ta, tb, te, tcls, tchild,
                    n_tree):
    """Ids of every leaf (or FREE component) that touches the window border."""
    out = []
    for lab in range(1, nlab + 1):
        if ftouch[lab]:
            out.append(nc + lab - 1)
    for c in range(nc):
        if cls0[c] == _B_MIXED and root[c] < 0 and _on_border(c, S, L, nx, ny, nt, periodic, nc, nlab, ftouch,
                                                               lvl, ta, tb, te):
            out.append(c)
    for n in range(n_tree):
        if tchild[n] < 0 and tcls[n] != _B_BLOCKED and _on_border(nc + nlab + n, S, L, nx, ny, nt, periodic, nc,
                                                                   nlab, ftouch, lvl, ta, tb, te):
            out.append(nc + nlab + n)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res


@njit(cache=True)
def _tree_border(S, L, nx, ny, nt, periodic, nc, nlab, ftouch, lvl, ta, tb, te, tcls, tchild, n_tree):
    """Ids of the non-BLOCKED tree leaves that touch the window border."""
    out = []
    for n in range(n_tree):
        if tchild[n] < 0 and tcls[n] != _B_BLOCKED and _on_border(nc + nlab + n, S, L, nx, ny, nt, periodic, nc,
                                                                   nlab, ftouch, lvl, ta, tb, te):
            out.append(nc + nlab + n)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res


@njit(cache=True)
def _select(dq, db, m_slack, nc, nlab, n_tree, L, cls0, root, lvl, tcls, tchild):
    """MIXED leaves that can still be split and lie on a chain of at most ``m_slack`` MIXED leaves."""
    out = []
    for c in range(nc):
        if cls0[c] == _B_MIXED and root[c] < 0 and dq[c] < _INF and db[c] < _INF and dq[c] + db[c] - 1 <= m_slack:
            out.append(c)
    base = nc + nlab
    for n in range(n_tree):
        v = base + n
        if tchild[n] < 0 and tcls[n] == _B_MIXED and lvl[n] < L and dq[v] < _INF and db[v] < _INF \
                and dq[v] + db[v] - 1 <= m_slack:
            out.append(v)
    res = np.empty(len(out), dtype=np.int64)
    for q in range(len(out)):
        res[q] = out[q]
    return res


@njit(cache=True)
def _split(ids, n_tree, nc, nlab, nx, ny, nt, root, lvl, ta, tb, te, tcls, tchild, tcell, x_lo, y_lo, cell_mm,
           theta_lo, cell_rad, edges, part_radius, centres, radii, extra):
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
            tcls[n] = _classify_box(x, y, th, edges, part_radius, centres, radii, half_xy, half_th, extra)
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


# ---------------------------------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------------------------------


def _error_bound(obj, hand, result: CheckResult) -> float:
    """The cells' extra bound (mm) as :func:`verify.check.check_setting` uses it, after checking that
    ``result`` is a whole-window check of ``obj`` in ``hand``: its border must be Q_dist.

    Raises ``ValueError`` for a sub-window check (its border is not Q_dist, so no escape could be
    concluded) or a result of another object or hand.
    """
    order = rotational_symmetry(obj.rigid, obj.soft)
    err = obj.polygonization_error + (SYMMETRY_TOLERANCE_MM if order > 1 else 0.0)
    g = result.grid
    whole = make_grid(hand.centres(result.d), hand.soft_radii, obj.soft_radius, result.q_obj[:2], cell_mm=g.cell_mm,
                      cell_deg=g.cell_deg, period_deg=360.0 / order, extra_bound=err, memory_budget_gb=1e12)
    if whole != g:
        raise ValueError("adaptive refinement needs a whole-window check of this object and hand (its border is "
                         f"Q_dist); got a check on the grid {g.to_dict()}")
    return err + FLOAT_ALLOWANCE_MM


def _part(geom):
    import shapely
    coords = shapely.get_coordinates(geom)
    return polygon_edges(geom), float(np.max(np.hypot(coords[:, 0], coords[:, 1])))


def _fingers(centres, radii):
    return (np.ascontiguousarray(np.asarray(centres, dtype=np.float64).reshape(-1, 2)),
            np.ascontiguousarray(np.asarray(radii, dtype=np.float64).reshape(-1)))


@dataclass
class _Search:
    """What one CEGAR run leaves: its verdict and the leaves its last search from the source reached."""

    status: str
    rounds: int
    n_tree: int
    deepest: int
    leaves: int
    dq: np.ndarray
    nc: int
    nlab: int
    flab: np.ndarray
    tree: tuple


class _Cegar:
    """The CEGAR loop of the module docstring for one part against its fingers, on the grid ``g``'s cell
    classes ``cls3`` (a whole window: its border is Q_dist). The split cells are kept between runs from
    different configurations: splitting is sound whatever aimed it."""

    def __init__(self, cls3: np.ndarray, g, edges, part_radius, centres, radii, extra, budget: RefineBudget,
                 free=None):
        self.g, self.budget = g, budget
        self.kernel_args = (edges, part_radius, centres, radii, extra)
        nx, ny, nt = g.shape
        self.cls0 = np.ascontiguousarray(cls3.ravel())
        # The FREE cells' components (full connectivity), unless given.
        self.free = free or label_periodic(cls3 == FREE, full=True, periodic=g.periodic)
        self.flab = np.ascontiguousarray(self.free.labels.ravel().astype(np.int64))
        self.nlab = self.free.count
        self.ftouch = self.free.touches_border.copy()
        self.nc = self.cls0.size
        p_lab, p_fi, p_fj, p_fk, p_mc = _free_pairs(self.cls0, self.flab, nx, ny, nt, g.periodic)
        order = np.argsort(p_lab, kind="stable")
        self.pairs = (np.searchsorted(p_lab[order], np.arange(self.nlab + 2)).astype(np.int64),
                      *(np.ascontiguousarray(a[order]) for a in (p_fi, p_fj, p_fk, p_mc)))
        self.tree = _new_tree(1 << 16)
        self.root = np.full(self.nc, -1, dtype=np.int64)
        self.n_tree = 0
        self.out = np.empty(1 << 20, dtype=np.int64)
        self.stack = np.empty(16 * (budget.max_level + 2), dtype=np.int64)

    def run(self, point, start: float) -> _Search:
        """From the configuration ``point`` (x mm, y mm, theta degrees): proven (its possibly-free component
        is closed), refuted (a surely free chain reaches Q_dist) or unknown."""
        g, budget, nc, nlab, cls0, flab, root = self.g, self.budget, self.nc, self.nlab, self.cls0, self.flab, self.root
        L = budget.max_level
        S = np.int64(1) << L
        nx, ny, nt = g.shape
        x, y, th = point
        i, j, k = g.cell_of(x, y, th)
        dth = ((th - (g.theta_lo_deg + k * g.cell_deg)) + g.period_deg / 2) % g.period_deg - g.period_deg / 2
        q_f = ((x - g.x_lo) / g.cell_mm, (y - g.y_lo) / g.cell_mm, k + 0.5 + dth / g.cell_deg)
        q_cell = (i * ny + j) * nt + k
        rounds, slack, status = 0, budget.slack, UNKNOWN
        coarse_border = _border_sources(S, L, nx, ny, nt, g.periodic, cls0, root, nc, nlab, self.ftouch,
                                        *self.tree[:6], 0)
        size = 0
        while True:
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            if size != nc + nlab + lvl.size:
                size = nc + nlab + lvl.size
                dq, db = np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64)
                near = np.empty(size, dtype=np.int8)
                bufs = (np.empty(size + 8, dtype=np.int64), np.empty(size + 8, dtype=np.int64))
            dq.fill(_INF)
            near.fill(0)
            src = np.array([_leaf_at(*q_f, q_cell, nc, nlab, cls0, flab, root, tchild, ta, tb, te)], dtype=np.int64)
            args = (S, L, nx, ny, nt, g.periodic, cls0, root, flab, self.ftouch, nc, nlab, *self.pairs,
                    lvl, ta, tb, te, tcls, tchild)
            m = _search(src, dq, *args, slack, *bufs, self.out, self.stack, dq, _INF, False, near)
            if m < 0:
                break
            if m == _INF:
                status = PROVEN
                break
            if m == 0:
                status = REFUTED
                break
            if rounds >= budget.max_rounds or time.perf_counter() - start > budget.seconds:
                break
            db.fill(_INF)
            border = np.concatenate([coarse_border[(coarse_border < nc) & (root[np.minimum(coarse_border, nc - 1)] < 0)],
                                     _tree_border(S, L, nx, ny, nt, g.periodic, nc, nlab, self.ftouch, lvl, ta, tb, te,
                                                  tcls, tchild, self.n_tree), np.flatnonzero(near)])
            if _search(border, db, *args, m + slack, *bufs, self.out, self.stack, dq, m + slack, True, near) < 0:
                break
            ids = _select(dq, db, m + slack, nc, nlab, self.n_tree, L, cls0, root, lvl, tcls, tchild)
            if ids.size == 0:
                slack += 1
                if slack > budget.slack + 8:
                    break
                continue
            need = self.n_tree + 9 * ids.size
            if need > budget.max_leaves:
                break
            if need > lvl.size:
                self.tree = _grow(self.tree, max(need, 2 * lvl.size))
            lvl, ta, tb, te, tcls, tchild, tcell = self.tree
            self.n_tree = _split(ids, self.n_tree, nc, nlab, nx, ny, nt, root, lvl, ta, tb, te, tcls, tchild, tcell,
                                 g.x_lo, g.y_lo, g.cell_mm, math.radians(g.theta_lo_deg), math.radians(g.cell_deg),
                                 *self.kernel_args)
            rounds += 1
            slack = budget.slack
        lvl, tchild = self.tree[0], self.tree[5]
        deepest = int(lvl[:self.n_tree].max()) if self.n_tree else 0
        leaves = int(np.count_nonzero(tchild[:self.n_tree] < 0))
        return _Search(status, rounds, self.n_tree, deepest, leaves, dq, nc, nlab, flab, self.tree)


def _how(run: _Search, g) -> str:
    f = 2.0 ** run.deepest
    return (f"after {run.rounds} rounds of splitting mixed cells ({run.n_tree} split cells, down to "
            f"{g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg)")


def refine_cage(obj, hand, result: CheckResult, budget: RefineBudget = RefineBudget()) -> RefinedCage:
    """Settle ``rigid_caging`` (and ``soft_deformation``, ``grasp``) by splitting the mixed cells that decide.

    Parameters
    ----------
    obj : ObjectModel
        The object (mm) that ``result`` was checked for.
    hand : Hand
        The hand (mm).
    result : CheckResult
        A whole-window check (not a sub-window one) at hand parameter ``result.d`` (mm), with its
        cell classes.
    budget : RefineBudget

    Returns
    -------
    RefinedCage
        Verdicts ``rigid_caging``, ``soft_deformation``, ``grasp`` (``proven`` / ``refuted`` /
        ``unknown``), never contradicting the exact configuration space (see the module docstring).
    """
    start = time.perf_counter()
    g = result.grid
    v = dict(result.verdict)
    why = {k: result.reasons[k] for k in ("rigid_caging", "soft_deformation", "grasp")}
    if v["q_obj_free"] != PROVEN or v["rigid_caging"] != UNKNOWN or result.rigid_class.size == 0:
        return RefinedCage({k: v[k] for k in why}, why, 0, 0, g.cell_mm, g.cell_deg, 0.0)
    extra = _error_bound(obj, hand, result)
    edges, part_radius = _part(obj.rigid)
    centres, radii = _fingers(hand.centres(result.d), hand.rigid_radii)
    run = _Cegar(result.rigid_class, g, edges, part_radius, centres, radii, extra, budget).run(result.q_obj, start)
    status, how = run.status, _how(run, g)
    verdict = {"rigid_caging": status, "soft_deformation": v["soft_deformation"], "grasp": v["grasp"]}
    if status == PROVEN:
        why["rigid_caging"] = "q_obj's possibly-free component of refined cells does not reach Q_dist " + how
        soft0 = np.ascontiguousarray(result.soft_class.ravel())
        cls0 = result.rigid_class.ravel()
        # Which FREE components are surely soft-blocked throughout.
        bad = np.bincount(run.flab[(cls0 == FREE) & (soft0 != BLOCKED)], minlength=run.nlab + 1)
        tcls, tchild, tcell = run.tree[4], run.tree[5], run.tree[6]
        if _soft_blocked_reached(run.dq, run.nc, run.nlab, run.n_tree, soft0, bad == 0, tcell, tchild, tcls):
            verdict["soft_deformation"] = PROVEN
            why["soft_deformation"] = "every refined cell of q_obj's possibly-free component is surely soft-blocked"
    elif status == REFUTED:
        why["rigid_caging"] = "a chain of surely free refined cells joins q_obj to Q_dist: an escape path " + how
        verdict["soft_deformation"] = REFUTED
        why["soft_deformation"] = "q_obj's component reaches Q_dist, where the object sits undeformed"
    else:
        why["rigid_caging"] += f"; still undecided {how}"
    if verdict["rigid_caging"] == PROVEN and verdict["soft_deformation"] == PROVEN:
        verdict["grasp"] = PROVEN
    elif REFUTED in (verdict["rigid_caging"], verdict["soft_deformation"]):
        verdict["grasp"] = REFUTED
    f = 2.0 ** run.deepest
    return RefinedCage(verdict, why, run.rounds, run.leaves, g.cell_mm / f, g.cell_deg / f,
                       time.perf_counter() - start)


def _new_tree(cap):
    return (np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int64),
            np.zeros(cap, dtype=np.int64), np.zeros(cap, dtype=np.int8), np.full(cap, -1, dtype=np.int64),
            np.zeros(cap, dtype=np.int64))


def _grow(tree, cap):
    new = _new_tree(cap)
    for a, b in zip(new, tree):
        a[:b.size] = b
    return new


@njit(cache=True)
def _pocket(cells, max_level, max_leaves, x_lo, y_lo, cell_mm, theta_lo, cell_rad, edges, part_radius,
            centres, radii, extra):
    """Split the MIXED grid cells of one pocket (rows i, j, k) recursively, depth first.

    Returns ``(status, x, y, theta)``: 1 with the centre of a FREE leaf (mm, mm, rad); 0 when every
    leaf is BLOCKED; -1 when undecided within ``max_level`` halvings or ``max_leaves`` cells.
    """
    cap = 8 * max_level + cells.shape[0] + 8
    sl = np.empty(cap, dtype=np.int64)
    sa = np.empty(cap, dtype=np.int64)
    sb = np.empty(cap, dtype=np.int64)
    se = np.empty(cap, dtype=np.int64)
    top = 0
    for q in range(cells.shape[0]):
        sl[top] = 0
        sa[top] = cells[q, 0]
        sb[top] = cells[q, 1]
        se[top] = cells[q, 2]
        top += 1
    undecided = False
    made = 0
    while top > 0:
        top -= 1
        l1 = sl[top] + 1
        a0, b0, e0 = sa[top], sb[top], se[top]
        f = float(np.int64(1) << l1)
        half_xy = 0.5 * math.sqrt(2.0) * cell_mm / f
        half_th = 0.5 * cell_rad / f
        made += 8
        if made > max_leaves:
            return -1, 0.0, 0.0, 0.0
        for c in range(8):
            a = 2 * a0 + (c & 1)
            b = 2 * b0 + ((c >> 1) & 1)
            e = 2 * e0 + ((c >> 2) & 1)
            x = x_lo + (a + 0.5) / f * cell_mm
            y = y_lo + (b + 0.5) / f * cell_mm
            th = theta_lo + ((e + 0.5) / f - 0.5) * cell_rad
            cls = _classify_box(x, y, th, edges, part_radius, centres, radii, half_xy, half_th, extra)
            if cls == _B_FREE:
                return 1, x, y, th
            if cls == _B_MIXED:
                if l1 < max_level:
                    sl[top] = l1
                    sa[top] = a
                    sb[top] = b
                    se[top] = e
                    top += 1
                else:
                    undecided = True
    return (-1 if undecided else 0), 0.0, 0.0, 0.0


def refine_pockets(obj, hand, result: CheckResult, budget: RefineBudget = RefineBudget(),
                   cage_budget: RefineBudget | None = None) -> tuple[str, str]:
    """Settle ``eq10_soft_ics_empty``: split enclosed components of possibly soft-free cells that are all
    MIXED, and (with ``cage_budget``) try to close the component of surely soft-free cells that the grid
    joins to Q_dist only through mixed cells.

    Parameters
    ----------
    obj, hand
        As checked in ``result`` (mm).
    result : CheckResult
        A whole-window check with Eq. 10 decided ``unknown`` or ``empty at this resolution``.
    budget : RefineBudget
        For splitting enclosed components.
    cage_budget : RefineBudget, optional
        For the CEGAR loop of the module docstring run on the soft part (``C'_free``) from a surely
        soft-free cell in a component of surely soft-free cells that does not touch the border
        (at most :data:`MAX_SOFT_CANDIDATES` of them, largest first): when it proves that cell's
        possibly soft-free component closed, the cell is in ``C'_free_ICS``.

    Returns
    -------
    (verdict, reason) : tuple of str
        ``refuted`` with a witness configuration (mm, mm, degrees) in a pocket; ``empty at this
        resolution`` when every enclosed component is proven to hold no soft-free configuration (and
        no pocket was found behind mixed cells); else ``unknown``.
    """
    verdict = result.verdict["eq10_soft_ics_empty"]
    why = result.reasons["eq10_soft_ics_empty"]
    if verdict not in (UNKNOWN, EMPTY_AT_RESOLUTION) or result.soft_class.size == 0:
        return verdict, why
    start = time.perf_counter()
    g = result.grid
    extra = _error_bound(obj, hand, result)
    edges, part_radius = _part(obj.soft)
    centres, radii = _fingers(hand.centres(result.d), hand.soft_radii)
    if verdict == UNKNOWN:
        verdict, why = _split_pockets(result, budget, edges, part_radius, centres, radii, extra, start)
    if verdict != REFUTED and cage_budget is not None:
        witness = _closed_soft_component(result, cage_budget, edges, part_radius, centres, radii, extra)
        if witness is not None:
            return REFUTED, witness
    return verdict, why


#: Most components of surely soft-free cells from which :func:`refine_pockets` runs the CEGAR loop.
MAX_SOFT_CANDIDATES = 3


def _closed_soft_component(result, budget, edges, part_radius, centres, radii, extra) -> str | None:
    """A witness of C'_free_ICS found by proving a surely soft-free cell's component closed, or None."""
    g = result.grid
    free = label_periodic(result.soft_class == FREE, full=True, periodic=g.periodic)
    inner = [n for n in range(1, free.count + 1) if not free.touches_border[n]]
    if not inner:
        return None
    cegar = _Cegar(result.soft_class, g, edges, part_radius, centres, radii, extra, budget, free)
    start = time.perf_counter()
    for n in sorted(inner, key=lambda n: -free.sizes[n])[:MAX_SOFT_CANDIDATES]:
        cell = tuple(np.argwhere(free.labels == n)[0])
        point = g.cell_centre(*cell)
        run = cegar.run(point, start)
        if run.status == PROVEN:
            return ("C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free cell whose component of "
                    "possibly soft-free refined cells cannot reach Q_dist %s" % (*point, _how(run, g)))
    return None


def _split_pockets(result, budget, edges, part_radius, centres, radii, extra, start):
    """Split every enclosed component of possibly soft-free cells (all MIXED): a witness, or all blocked."""
    g = result.grid
    verdict, why = result.verdict["eq10_soft_ics_empty"], result.reasons["eq10_soft_ics_empty"]
    over = result.soft_over or label_periodic(result.soft_class != BLOCKED, full=True, periodic=g.periodic)
    enclosed = [n for n in range(1, over.count + 1) if not over.touches_border[n]]
    f = 2.0 ** budget.max_level
    open_pockets = 0
    per_pocket = max(1, budget.max_leaves // max(1, len(enclosed)))
    for n in sorted(enclosed, key=lambda n: over.sizes[n]):
        cells = np.argwhere(over.labels == n).astype(np.int64)
        if np.any(result.soft_class[tuple(cells.T)] == FREE):   # decided by the grid already
            return verdict, why
        status, x, y, th = _pocket(cells, budget.max_level, per_pocket, g.x_lo, g.y_lo, g.cell_mm,
                                   math.radians(g.theta_lo_deg), math.radians(g.cell_deg), edges, part_radius,
                                   centres, radii, extra)
        if status == 1:
            return REFUTED, ("C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): a surely soft-free refined cell in "
                             "a component of possibly soft-free cells that cannot reach Q_dist"
                             % (x, y, math.degrees(th)))
        if status == -1:
            open_pockets += 1
        if time.perf_counter() - start > budget.seconds:
            open_pockets += 1
            break
    if open_pockets == 0:
        return EMPTY_AT_RESOLUTION, (f"every enclosed component of possibly soft-free cells ({len(enclosed)}) is "
                                     f"surely soft-blocked after splitting down to {g.cell_mm / f:g} mm x "
                                     f"{g.cell_deg / f:g} deg; the others reach Q_dist")
    return UNKNOWN, (f"{open_pockets} of {len(enclosed)} enclosed component(s) of possibly soft-free cells stay "
                     f"undecided down to {g.cell_mm / f:g} mm x {g.cell_deg / f:g} deg")
