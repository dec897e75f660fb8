"""Private numba kernels: flood fills from q_obj that classify cells only when the fill reaches them.

No input checks here: :mod:`cspace.fill` validates and calls these. Cell classes live in an int8
array of the grid's shape whose cells are ``UNSEEN`` until their block is classified by
:func:`cspace._kernels.classify_block`, the same function the whole-grid classifier uses, so a cell
gets the same class either way. ``done`` marks classified blocks. Theta (the last axis) wraps
around when the grid is periodic. Lengths are mm, angles radians.
"""

import numpy as np
from numba import njit

from cspace._kernels import BLOCKED, FREE, classify_block

UNSEEN = np.int8(-1)


@njit(cache=True, inline="always")
def _class(
    i, j, k, cls, done, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra, block
):
    """The class of cell ``(i, j, k)``, classifying its block first if needed."""
    if cls[i, j, k] == UNSEEN:
        bi, bj, bt = i // block, j // block, k // block
        classify_block(
            bi, bj, bt, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra, block, cls
        )
        done[bi, bj, bt] = True
    return cls[i, j, k]


@njit(cache=True, inline="always")
def _on_border(i, j, k, nx, ny, nt, periodic):
    return i == 0 or j == 0 or i == nx - 1 or j == ny - 1 or (not periodic and (k == 0 or k == nt - 1))


@njit(cache=True, inline="always")
def _border_distance(i, j, nx, ny):
    return min(i, j, nx - 1 - i, ny - 1 - j)


@njit(cache=True, inline="always")
def _push(i, j, k, source, slot, nx, ny, nt, queue, origin, nxt, first):
    """Put cell ``(i, j, k)``, reached from ``source``, in queue ``slot`` and in its border-distance bucket."""
    b = _border_distance(i, j, nx, ny)
    queue[slot] = (i * ny + j) * nt + k
    origin[slot] = source
    nxt[slot] = first[b]
    first[b] = slot
    return b


@njit(cache=True)
def fill(
    sources,
    full,
    free_only,
    periodic,
    stop_at_border,
    cls,
    done,
    mark,
    queue,
    origin,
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
    block,
):
    """Best-first fill from ``sources`` (rows i, j, k) marking the cells it reaches in ``mark`` (1).

    ``full``: 26 neighbours (over-approximations: cells not BLOCKED, ``free_only`` False), else 6 face
    neighbours (under-approximations: FREE cells, ``free_only`` True). Sources are taken as given
    (the caller checks their classes). Cells are expanded nearest the window's x/y border first (a
    bucket queue on that distance), so an open component meets the border after few cells; a closed
    one is visited whole in any order. ``origin[n]`` is the source a queued cell was reached from.
    Returns ``(status, count, border_cell, border_source)``: status 1 when the fill closed without
    meeting the border (or, with ``stop_at_border`` False, whatever it met), 0 when it met the border
    and stopped there, -1 when ``queue`` overflowed; ``count`` cells are marked; ``border_cell`` is the
    flat index of the first border cell met (-1: none) and ``border_source`` the source it came from.
    """
    nx, ny, nt = cls.shape
    nb = (min(nx, ny) + 1) // 2 + 1
    first = np.full(nb, -1, dtype=np.int64)  # bucket b: a linked list of queue slots through nxt
    nxt = np.empty(queue.shape[0], dtype=np.int64)
    tail = 0
    touched, touched_source = -1, -1
    for s in range(sources.shape[0]):
        i, j, k = sources[s, 0], sources[s, 1], sources[s, 2]
        if mark[i, j, k]:
            continue
        mark[i, j, k] = 1
        if tail >= queue.shape[0]:
            return -1, tail, touched, touched_source
        _push(i, j, k, s, tail, nx, ny, nt, queue, origin, nxt, first)
        tail += 1
    b = 0
    while True:
        while b < nb and first[b] < 0:
            b += 1
        if b >= nb:
            break
        slot = first[b]
        first[b] = nxt[slot]
        c = queue[slot]
        src = origin[slot]
        i = c // (ny * nt)
        j = (c // nt) % ny
        k = c % nt
        if _on_border(i, j, k, nx, ny, nt, periodic):
            if touched < 0:
                touched, touched_source = c, src
            if stop_at_border:
                return 0, tail, touched, touched_source
        for di in range(-1, 2):
            ni = i + di
            if ni < 0 or ni >= nx:
                continue
            for dj in range(-1, 2):
                nj = j + dj
                if nj < 0 or nj >= ny:
                    continue
                for dk in range(-1, 2):
                    if not full and abs(di) + abs(dj) + abs(dk) != 1:
                        continue
                    nk = k + dk
                    if periodic:
                        nk = nk % nt
                    elif nk < 0 or nk >= nt:
                        continue
                    if mark[ni, nj, nk]:
                        continue
                    v = _class(
                        ni,
                        nj,
                        nk,
                        cls,
                        done,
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
                        block,
                    )
                    if v == BLOCKED or (free_only and v != FREE):
                        continue
                    mark[ni, nj, nk] = 1
                    if tail >= queue.shape[0]:
                        return -1, tail, touched, touched_source
                    b = min(b, _push(ni, nj, nk, src, tail, nx, ny, nt, queue, origin, nxt, first))
                    tail += 1
    return (1 if touched < 0 or not stop_at_border else 0), tail, touched, touched_source


@njit(cache=True)
def classes_of(
    cells, cls, done, xs, ys, thetas, edges, part_radius, centres, radii, polys, cell_mm, cell_rad, extra, block, out
):
    """The classes of ``cells`` (rows i, j, k) into ``out``, classifying their blocks on demand."""
    for n in range(cells.shape[0]):
        out[n] = _class(
            cells[n, 0],
            cells[n, 1],
            cells[n, 2],
            cls,
            done,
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
            block,
        )
