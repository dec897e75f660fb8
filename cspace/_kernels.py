"""Private numba kernels: signed clearance between a placed polygon and a hand's fingers, and certified cells.

No input checks here: the public functions in :mod:`cspace.clearance` validate
and convert their inputs, then call these. Conventions: the object part is given
as edge rows of shape ``(n_edges, 7)`` (``(x0, y0, x1, y1, mx, my, h)``, see
:mod:`cspace._polygon_kernels`) in the object's frame (mm), all rings of all parts
together; inside-ness is by the even-odd rule over all edges, which is right for
polygons with holes and for disjoint multi-part polygons. A hand is its disc
fingers (``centres``, world frame, and ``radii``, mm) and its polygon fingers
(``polys``, the tuple of :mod:`cspace._polygon_kernels`; no rows when it has none), which also carries
the part's distance table that the disc fingers read first (:func:`_field_class`).
"""

import math

import numpy as np
from numba import njit, prange

from cspace._geometry_kernels import BLOCKED, FREE, MIXED, _signed_distance
from cspace._polygon_kernels import _polygons_class, _polygons_clearance

__all__ = ["FREE", "MIXED", "BLOCKED", "_signed_distance"]

#: A distance table's answer when it cannot decide a finger's class (the exact clearance is measured).
UNDECIDED = np.int8(-1)


@njit(cache=True, inline="always")
def _screened_clearance(x, y, c, s, edges, part_radius, centres, radii, bound):
    """Clearance (mm) at one configuration, or +inf when every finger is out of reach.

    ``c, s`` are cos(theta), sin(theta); a finger centre ``q`` is taken into the
    object's frame as ``R(-theta) (q - (x, y))``. A finger farther than ``part_radius + radius + bound`` from the placed
    reference point cannot bring the clearance down to ``bound``, so its
    distance is not computed.
    """
    best = np.inf
    for f in range(centres.shape[0]):
        ux = centres[f, 0] - x
        uy = centres[f, 1] - y
        reach = part_radius + radii[f] + bound
        if ux * ux + uy * uy > reach * reach:
            continue
        px = c * ux + s * uy
        py = -s * ux + c * uy
        v = _signed_distance(px, py, edges) - radii[f]
        if v < best:
            best = v
    return best


@njit(cache=True, inline="always")
def _clearance_at(x, y, c, s, edges, centres, radii, polys):
    """Smallest clearance (mm) over all fingers of the polygon placed at ``(x, y)``, turned by theta.

    ``c, s`` are cos(theta), sin(theta); no finger is screened out.
    """
    v = _screened_clearance(x, y, c, s, edges, np.inf, centres, radii, 0.0)
    if polys[2].shape[0] > 0:
        v = min(v, _polygons_clearance(x, y, c, s, edges, np.inf, polys))
    return v


@njit(parallel=True, cache=True)
def clearance_grid(xs, ys, cos_t, sin_t, edges, centres, radii, polys, out):
    """Exact clearance (mm) at every cell centre; ``out`` has shape ``(nx, ny, ntheta)``."""
    nx, ny, nt = out.shape
    for i in prange(nx):
        own = _own_buffers(polys)
        for j in range(ny):
            for k in range(nt):
                out[i, j, k] = _clearance_at(xs[i], ys[j], cos_t[k], sin_t[k], edges, centres, radii, own)


@njit(cache=True, inline="always")
def _own_buffers(polys):
    """``polys`` with scratch buffers of its own (one per thread of a parallel loop)."""
    return (polys[0], polys[1], polys[2], np.empty_like(polys[3]), np.empty_like(polys[4]), polys[5], polys[6])


@njit(cache=True, inline="always")
def _field_class(px, py, r, b, values, meta):
    """A disc finger (centre ``(px, py)`` in the part's frame, radius ``r``) against bound ``b`` from the table.

    ``values, meta`` are a :class:`cspace.distance_field.DistanceField`'s (no rows: no table). Each of
    the four nodes ``n`` around ``p`` bounds the signed distance there, the distance being 1-Lipschitz:
    ``sd(n) - |p - n| <= sd(p) <= sd(n) + |p - n|`` (a saturated node, ``|sd(n)| >= band``, bounds one
    side only); the tightest of the four give an enclosure of the finger's clearance ``v``: FREE when
    it is above ``b``, BLOCKED when below ``-b``, MIXED when inside ``[-b, b]`` (so is ``v``);
    ``UNDECIDED`` (-1) when it straddles ``+-b`` or there is no table (the caller measures exactly).
    """
    nx = values.shape[0]
    if nx == 0:
        return UNDECIDED
    ny = values.shape[1]
    x0, y0, h, band = meta[0], meta[1], meta[2], meta[3]
    fx = (px - x0) / h
    fy = (py - y0) / h
    if fx < 0.0 or fy < 0.0 or fx >= nx - 1 or fy >= ny - 1:
        # beyond the table's inner nodes: outside the table, farther than band from the part's box
        if fx < -0.5 or fy < -0.5 or fx > nx - 0.5 or fy > ny - 0.5:
            return FREE if band - r > b else UNDECIDED
        return UNDECIDED
    i0 = int(fx)
    j0 = int(fy)
    lo = -np.inf
    hi = np.inf
    for di in range(2):
        for dj in range(2):
            ex = px - (x0 + (i0 + di) * h)
            ey = py - (y0 + (j0 + dj) * h)
            e = math.sqrt(ex * ex + ey * ey)
            v = values[i0 + di, j0 + dj]
            if v < band:
                hi = min(hi, v + e)
            if v > -band:
                lo = max(lo, v - e)
    lo -= r
    hi -= r
    if lo > b:
        return FREE
    if hi < -b:
        return BLOCKED
    if lo >= -b and hi <= b:
        return MIXED
    return UNDECIDED


@njit(cache=True, inline="always")
def _classify_box(x, y, th, edges, part_radius, centres, radii, polys, half_xy, half_theta, extra):
    """Certified class of the box ``[x, y, th] +- [half_xy (x-y radius), half_theta (rad)]``.

    For each finger ``f`` with centre ``q`` and ``u = |q - (x, y)|``, the clearance
    to that finger changes over the box by at most

        ``b_f = half_xy + min(part_radius, u) * half_theta + extra``:

    turning the part by ``delta`` about its reference point moves each of its
    points at most ``part_radius * delta``, and moves the finger centre, seen
    in the part's frame, along an arc of length ``u * delta`` (either bounds
    the change of a 1-Lipschitz distance); translating by ``delta_xy`` changes
    it at most ``|delta_xy|``. FREE when every finger's centre clearance exceeds
    its ``b_f``, BLOCKED when one finger's is below ``-b_f``, MIXED otherwise.
    A finger farther than ``part_radius + radius + b_f`` cannot come within
    ``b_f``, so its distance is not computed. Polygon fingers ``polys`` are
    classified after the discs, by :func:`cspace._polygon_kernels._polygons_class`.
    """
    return _classify_box_cs(
        x, y, math.cos(th), math.sin(th), edges, part_radius, centres, radii, polys, half_xy, half_theta, extra
    )


@njit(cache=True, inline="always")
def _classify_box_cs(x, y, c, s, edges, part_radius, centres, radii, polys, half_xy, half_theta, extra):
    """:func:`_classify_box` with ``c, s`` = cos(theta), sin(theta) of the box's centre angle given."""
    all_free = True
    for f in range(centres.shape[0]):
        ux = centres[f, 0] - x
        uy = centres[f, 1] - y
        u = math.sqrt(ux * ux + uy * uy)
        b = half_xy + min(part_radius, u) * half_theta + extra
        if u > part_radius + radii[f] + b:
            continue
        px = c * ux + s * uy
        py = -s * ux + c * uy
        tabulated = _field_class(px, py, radii[f], b, polys[5], polys[6])
        if tabulated == FREE:
            continue
        if tabulated == BLOCKED:
            return BLOCKED
        if tabulated == MIXED:
            all_free = False
            continue
        v = _signed_distance(px, py, edges) - radii[f]
        if v < -b:
            return BLOCKED
        if v <= b:
            all_free = False
    if polys[2].shape[0] > 0:
        cls = _polygons_class(x, y, c, s, edges, part_radius, polys, half_xy, half_theta, extra)
        if cls != FREE:
            return cls
    return FREE if all_free else MIXED


@njit(cache=True, inline="always")
def _range_class(
    i0, i1, j0, j1, k0, k1, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra
):
    """Certified class of the box of cells ``[i0, i1) x [j0, j1) x [k0, k1)`` as a whole."""
    half_x = 0.5 * (i1 - i0) * cell_mm
    half_y = 0.5 * (j1 - j0) * cell_mm
    return _classify_box(
        0.5 * (xs[i0] + xs[i1 - 1]),
        0.5 * (ys[j0] + ys[j1 - 1]),
        0.5 * (thetas[k0] + thetas[k1 - 1]),
        edges,
        part_radius,
        centres,
        radii,
        polys,
        math.sqrt(half_x * half_x + half_y * half_y),
        0.5 * (k1 - k0) * cell_rad,
        extra,
    )


@njit(cache=True)
def classify_block(
    bi, bj, bt, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra, block, out
):
    """Certified classes of the cells of block ``(bi, bj, bt)`` (``block`` cells a side) into ``out``.

    The block is first tested as a whole (with its own, larger half-sizes): a class decided for the
    block holds for each of its cells, since every cell lies inside it. An undecided block is split
    into 2 x 2 x 2-cell sub-blocks tested alike, and only the cells of an undecided sub-block are
    classified one by one. Both :func:`classify_grid` and the on-demand fills of
    :mod:`cspace._fill_kernels` call this, so a cell gets the same class either way.
    """
    nx, ny, nt = out.shape
    i0 = bi * block
    i1 = min(i0 + block, nx)
    j0 = bj * block
    j1 = min(j0 + block, ny)
    k0 = bt * block
    k1 = min(k0 + block, nt)
    cls = _range_class(
        i0, i1, j0, j1, k0, k1, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra
    )
    if cls != MIXED:
        out[i0:i1, j0:j1, k0:k1] = cls
        return
    cell_half_xy = 0.5 * math.sqrt(2.0) * cell_mm
    cell_half_theta = 0.5 * cell_rad
    for si in range(i0, i1, 2):
        si1 = min(si + 2, i1)
        for sj in range(j0, j1, 2):
            sj1 = min(sj + 2, j1)
            for sk in range(k0, k1, 2):
                sk1 = min(sk + 2, k1)
                sub = MIXED
                if (si1 - si) * (sj1 - sj) * (sk1 - sk) > 1:
                    sub = _range_class(
                        si,
                        si1,
                        sj,
                        sj1,
                        sk,
                        sk1,
                        xs,
                        ys,
                        thetas,
                        edges,
                        part_radius,
                        centres,
                        radii,
                        polys,
                        cell_mm,
                        cell_rad,
                        extra,
                    )
                if sub != MIXED:
                    out[si:si1, sj:sj1, sk:sk1] = sub
                    continue
                for k in range(sk, sk1):
                    c = math.cos(thetas[k])
                    s = math.sin(thetas[k])
                    for i in range(si, si1):
                        for j in range(sj, sj1):
                            out[i, j, k] = _classify_box_cs(
                                xs[i],
                                ys[j],
                                c,
                                s,
                                edges,
                                part_radius,
                                centres,
                                radii,
                                polys,
                                cell_half_xy,
                                cell_half_theta,
                                extra,
                            )


@njit(parallel=True, cache=True)
def classify_grid(xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra, block, out):
    """Certified class of every cell: FREE (2), MIXED (1) or BLOCKED (0), into ``out`` (int8).

    Each cell is classified by :func:`_classify_box` with half its x-y diagonal
    and half its theta width (``thetas`` are the cell-centre angles in radians,
    evenly spaced ``cell_rad`` apart), block by block (:func:`classify_block`).
    """
    nx, ny, nt = out.shape
    nbx = (nx + block - 1) // block
    nby = (ny + block - 1) // block
    nbt = (nt + block - 1) // block
    for bi in prange(nbx):
        own = _own_buffers(polys)
        for bj in range(nby):
            for bt in range(nbt):
                classify_block(
                    bi, bj, bt, xs, ys, thetas, edges, part_radius, centres, radii, own, cell_mm, cell_rad, extra,
                    block, out
                )  # fmt: skip


@njit(parallel=True, cache=True)
def clearance_points(configs, edges, centres, radii, polys, out):
    """Exact clearance (mm) at each configuration ``(x mm, y mm, theta rad)`` of ``configs``."""
    chunk = 256
    for ci in prange((configs.shape[0] + chunk - 1) // chunk):
        own = _own_buffers(polys)
        for n in range(ci * chunk, min((ci + 1) * chunk, configs.shape[0])):
            th = configs[n, 2]
            out[n] = _clearance_at(configs[n, 0], configs[n, 1], math.cos(th), math.sin(th), edges, centres, radii, own)


@njit(cache=True)
def clearance_points_serial(configs, edges, centres, radii, polys, out):
    """:func:`clearance_points` on one thread: for a few configurations at a time (no thread start-up)."""
    for n in range(configs.shape[0]):
        out[n] = _clearance_at(
            configs[n, 0], configs[n, 1], math.cos(configs[n, 2]), math.sin(configs[n, 2]), edges, centres, radii, polys
        )
