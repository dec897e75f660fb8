"""Private numba kernels: connected components of a cell set on an (x, y, theta) grid, by runs along theta.

No input checks here: :mod:`cspace.topology` validates and calls these. The cells of the set on one
``(i, j)`` line (theta, the last and contiguous axis) form runs ``[a, b)``; components are unions of
runs, found with a union-find over runs, so the work and the memory grow with the number of runs,
not of cells. Two runs are joined when some cell of one is a neighbour of some cell of the other:

- on the same line, only across the theta seam (the line's first run starts at 0 and its last ends
  at ``nt``), when theta is periodic;
- on neighbouring lines ``(i + di, j + dj)``: with full (26-neighbour) connectivity, the eight
  neighbouring lines and theta indices that differ by at most 1 (``a' <= b`` and ``a <= b'``, and
  across the seam when periodic); with face (6-neighbour) connectivity the four face-neighbouring
  lines and overlapping runs (``a' < b`` and ``a < b'``).

Membership of a cell is ``lut[value & 0xFF]`` of its int8/uint8 value, so the same kernels label a
boolean mask, "not BLOCKED" or "FREE" of a class array without building a mask.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def runs_pair(values, lut_a, lut_b, nx, ny, nt):
    """Runs of member cells of two sets at once: ``(line_ptr, start, stop)`` of ``lut_a``'s, then of ``lut_b``'s.

    ``values`` is the flattened (C order) array of shape ``(nx, ny, nt)``; line ``l = i * ny + j``
    holds runs ``line_ptr[l] .. line_ptr[l + 1] - 1`` with theta ranges ``[start, stop)``. Two passes
    over ``values``: one counts each line's runs, one records them.
    """
    n_lines = nx * ny
    ptr_a = np.zeros(n_lines + 1, dtype=np.int64)
    ptr_b = np.zeros(n_lines + 1, dtype=np.int64)
    for line in range(n_lines):
        base = line * nt
        ca = 0
        cb = 0
        prev_a = 0
        prev_b = 0
        for k in range(nt):
            v = values[base + k]
            ma = lut_a[v]
            mb = lut_b[v]
            ca += ma > prev_a
            cb += mb > prev_b
            prev_a = ma
            prev_b = mb
        ptr_a[line + 1] = ptr_a[line] + ca
        ptr_b[line + 1] = ptr_b[line] + cb
    start_a = np.empty(ptr_a[n_lines], dtype=np.int32)
    stop_a = np.empty(ptr_a[n_lines], dtype=np.int32)
    start_b = np.empty(ptr_b[n_lines], dtype=np.int32)
    stop_b = np.empty(ptr_b[n_lines], dtype=np.int32)
    for line in range(n_lines):
        if ptr_a[line + 1] == ptr_a[line] and ptr_b[line + 1] == ptr_b[line]:
            continue
        base = line * nt
        ra = ptr_a[line]
        rb = ptr_b[line]
        prev_a = 0
        prev_b = 0
        # The two sets' bookkeeping is written out, not called: a call per cell with array arguments pays
        # numba's reference counting (measured 20-30 times slower for the whole pass).
        for k in range(nt):
            v = values[base + k]
            ma = lut_a[v]
            mb = lut_b[v]
            if ma != prev_a:
                if ma:
                    start_a[ra] = k
                else:
                    stop_a[ra] = k
                    ra += 1
                prev_a = ma
            if mb != prev_b:
                if mb:
                    start_b[rb] = k
                else:
                    stop_b[rb] = k
                    rb += 1
                prev_b = mb
        if prev_a:
            stop_a[ra] = nt
        if prev_b:
            stop_b[rb] = nt
    return ptr_a, start_a, stop_a, ptr_b, start_b, stop_b


@njit(cache=True, inline="always")
def _find(parent, r):
    root = r
    while parent[root] != root:
        root = parent[root]
    while parent[r] != root:  # path compression
        nxt = parent[r]
        parent[r] = root
        r = nxt
    return root


@njit(cache=True, inline="always")
def _union(parent, a, b):
    ra, rb = _find(parent, a), _find(parent, b)
    if ra != rb:
        if ra < rb:
            parent[rb] = ra
        else:
            parent[ra] = rb


@njit(cache=True)
def _join_lines(parent, line_ptr, start, stop, la, lb, full, periodic, nt):
    """Union the runs of line ``la`` with those of line ``lb`` that are neighbours."""
    p, p_end = line_ptr[la], line_ptr[la + 1]
    q, q_end = line_ptr[lb], line_ptr[lb + 1]
    if p == p_end or q == q_end:
        return
    if full and periodic and nt > 1:
        # theta nt - 1 of one line neighbours theta 0 of the other
        if stop[p_end - 1] == nt and start[q] == 0:
            _union(parent, p_end - 1, q)
        if start[p] == 0 and stop[q_end - 1] == nt:
            _union(parent, p, q_end - 1)
    slack = 1 if full else 0
    while p < p_end and q < q_end:
        if start[q] < stop[p] + slack and start[p] < stop[q] + slack:
            _union(parent, p, q)
        if stop[p] < stop[q]:
            p += 1
        elif stop[q] < stop[p]:
            q += 1
        else:
            p += 1
            q += 1


@njit(cache=True)
def label_runs(line_ptr, start, stop, nx, ny, nt, full, periodic):
    """Components of the runs: ``(run_label, count, touches_border)``.

    ``run_label[r]`` is the component (1 .. count) of run ``r``, numbered in the order of their first
    run (C order of the cells, as :func:`scipy.ndimage.label` numbers them); ``touches_border[n]``
    says whether component ``n`` holds a cell on the x/y border (or, when theta is not periodic, on
    the first or last theta slice); entry 0 is False.
    """
    n_runs = start.shape[0]
    parent = np.arange(n_runs).astype(np.int64)
    for i in range(nx):
        for j in range(ny):
            line = i * ny + j
            if periodic and nt > 1:
                a, b = line_ptr[line], line_ptr[line + 1]
                if b - a >= 2 and start[a] == 0 and stop[b - 1] == nt:
                    _union(parent, a, b - 1)
            if j + 1 < ny:
                _join_lines(parent, line_ptr, start, stop, line, line + 1, full, periodic, nt)
            if i + 1 < nx:
                _join_lines(parent, line_ptr, start, stop, line, line + ny, full, periodic, nt)
                if full:
                    if j + 1 < ny:
                        _join_lines(parent, line_ptr, start, stop, line, line + ny + 1, full, periodic, nt)
                    if j > 0:
                        _join_lines(parent, line_ptr, start, stop, line, line + ny - 1, full, periodic, nt)
    number = np.zeros(n_runs, dtype=np.int32)
    run_label = np.empty(n_runs, dtype=np.int32)
    count = 0
    for r in range(n_runs):
        root = _find(parent, r)
        if number[root] == 0:
            count += 1
            number[root] = count
        run_label[r] = number[root]
    border = np.zeros(count + 1, dtype=np.bool_)
    for i in range(nx):
        for j in range(ny):
            line = i * ny + j
            edge = i == 0 or j == 0 or i == nx - 1 or j == ny - 1
            for r in range(line_ptr[line], line_ptr[line + 1]):
                if edge or (not periodic and (start[r] == 0 or stop[r] == nt)):
                    border[run_label[r]] = True
    return run_label, count, border


@njit(cache=True)
def paint(line_ptr, start, stop, run_label, nt, out):
    """Write each run's label into ``out`` (flattened int32, zero outside the set)."""
    n_lines = line_ptr.shape[0] - 1
    for line in range(n_lines):
        base = line * nt
        for r in range(line_ptr[line], line_ptr[line + 1]):
            lab = run_label[r]
            for k in range(start[r], stop[r]):
                out[base + k] = lab


@njit(cache=True)
def sizes(start, stop, run_label, count):
    """Cells of each component, shape ``(count + 1,)`` (entry 0 is left 0)."""
    out = np.zeros(count + 1, dtype=np.int64)
    for r in range(start.shape[0]):
        out[run_label[r]] += stop[r] - start[r]
    return out


@njit(cache=True)
def count_in_runs(line_ptr, start, stop, run_label, keep, values, lut, nt):
    """Cells with ``lut[value] != 0`` in the runs of the components with ``keep[label]``, per component."""
    out = np.zeros(keep.shape[0], dtype=np.int64)
    n_lines = line_ptr.shape[0] - 1
    for line in range(n_lines):
        base = line * nt
        for r in range(line_ptr[line], line_ptr[line + 1]):
            lab = run_label[r]
            if keep[lab]:
                for k in range(start[r], stop[r]):
                    if lut[np.uint8(values[base + k])] != 0:
                        out[lab] += 1
    return out


@njit(cache=True)
def cells_in_runs(line_ptr, start, stop, run_label, keep, values, lut, nt, ny, limit):
    """Rows ``(i, j, k)`` of the cells with ``lut[value] != 0`` in components with ``keep[label]``.

    At most ``limit`` rows; the second value is the number of such cells (which may exceed ``limit``).
    """
    out = np.empty((max(limit, 0), 3), dtype=np.int64)
    n = 0
    n_lines = line_ptr.shape[0] - 1
    for line in range(n_lines):
        base = line * nt
        for r in range(line_ptr[line], line_ptr[line + 1]):
            if keep[run_label[r]]:
                for k in range(start[r], stop[r]):
                    if lut[np.uint8(values[base + k])] != 0:
                        if n < limit:
                            out[n, 0] = line // ny
                            out[n, 1] = line % ny
                            out[n, 2] = k
                        n += 1
    return out[: min(n, limit)], n


@njit(cache=True)
def label_at(line_ptr, start, stop, run_label, cells, ny):
    """The component of each cell of ``cells`` (rows ``(i, j, k)``), 0 where the cell is not in the set."""
    out = np.zeros(cells.shape[0], dtype=np.int32)
    for n in range(cells.shape[0]):
        line = cells[n, 0] * ny + cells[n, 1]
        k = cells[n, 2]
        for r in range(line_ptr[line], line_ptr[line + 1]):
            if start[r] <= k < stop[r]:
                out[n] = run_label[r]
                break
    return out


@njit(cache=True)
def mask_of(line_ptr, start, stop, run_label, keep, nt, out):
    """Set ``out`` (flattened bool, all False) True at the cells of the components with ``keep[label]``."""
    n_lines = line_ptr.shape[0] - 1
    for line in range(n_lines):
        base = line * nt
        for r in range(line_ptr[line], line_ptr[line + 1]):
            if keep[run_label[r]]:
                for k in range(start[r], stop[r]):
                    out[base + k] = True
