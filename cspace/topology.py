"""Connected components of cell sets on an (x, y, theta) grid with periodic theta.

Two connectivities are used, and the choice is what makes the verdicts sound:

- an *over-approximation* of a free space (cells that may hold a free
  configuration: free or mixed) is labelled with **full** connectivity (26
  neighbours), so that any continuous path of free configurations stays inside
  one component: a path leaving a cell enters one of its 26 neighbours;
- an *under-approximation* (cells that are free throughout) is labelled with
  **face** connectivity (6 neighbours): two face-adjacent cells that are free
  throughout contain the segment between their centres, so a chain of them
  is a free path.

Theta is periodic: slice ``ntheta - 1`` neighbours slice ``0``, and components
are merged across that seam with the same connectivity.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from cspace import _label_kernels
from cspace.clearance import FREE, MIXED

__all__ = ["Components", "label_periodic", "label_classes", "label_pair", "POSSIBLY_FREE", "SURELY_FREE"]


def _lut(*values: int) -> np.ndarray:
    out = np.zeros(256, dtype=np.uint8)
    for v in values:
        out[np.uint8(np.int8(v))] = 1
    return out


#: ``lut`` of a boolean (or 0/1) mask: value 1 is a member.
_MASK_LUT = _lut(1)
#: ``lut`` of a class array (``cspace.clearance``'s FREE / MIXED / BLOCKED): cells that may be free.
POSSIBLY_FREE = _lut(FREE, MIXED)
#: ``lut`` of a class array: cells that are free throughout.
SURELY_FREE = _lut(FREE)


@dataclass
class Components:
    """Labelled components of a cell set, held as runs of cells along theta.

    Attributes
    ----------
    count : int
        Number of components.
    touches_border : ndarray of bool, shape (count + 1,)
        Whether component ``n`` contains a cell on the x/y border of the window
        (the grid's ``Q_dist``); entry 0 is False.
    shape : tuple of int
        ``(nx, ny, ntheta)`` of the grid.

    The per-cell ``labels`` (int32, 4 bytes a cell) are painted from the runs on first use only;
    counts, sizes and the cells of chosen components come from the runs.
    """

    count: int
    touches_border: np.ndarray
    shape: tuple
    _line_ptr: np.ndarray = field(repr=False)
    _start: np.ndarray = field(repr=False)
    _stop: np.ndarray = field(repr=False)
    _run_label: np.ndarray = field(repr=False)

    @cached_property
    def labels(self) -> np.ndarray:
        """int32 array of the grid's shape: 0 outside the set, else the component number ``1 .. count``."""
        out = np.zeros(int(np.prod(self.shape)), dtype=np.int32)
        _label_kernels.paint(self._line_ptr, self._start, self._stop, self._run_label, self.shape[2], out)
        return out.reshape(self.shape)

    @cached_property
    def sizes(self) -> np.ndarray:
        """Number of cells of each component, shape ``(count + 1,)``; entry 0 counts the cells outside."""
        out = _label_kernels.sizes(self._start, self._stop, self._run_label, self.count)
        out[0] = int(np.prod(self.shape)) - int(out[1:].sum())
        return out

    @property
    def n_enclosed(self) -> int:
        """Number of components that do not reach the border."""
        return int(np.count_nonzero(~self.touches_border[1:]))

    @property
    def n_runs(self) -> int:
        """Runs of cells along theta that hold the components (what their memory grows with)."""
        return int(self._start.shape[0])

    def label_at(self, cells) -> np.ndarray:
        """The component number of each cell (rows ``(i, j, k)``); 0 where the cell is outside the set."""
        cells = np.ascontiguousarray(cells, dtype=np.int64).reshape(-1, 3)
        return _label_kernels.label_at(self._line_ptr, self._start, self._stop, self._run_label, cells, self.shape[1])

    def mask(self, keep) -> np.ndarray:
        """Boolean array of the grid's shape: the cells of the components ``n`` with ``keep[n]``."""
        out = np.zeros(int(np.prod(self.shape)), dtype=np.bool_)
        _label_kernels.mask_of(
            self._line_ptr,
            self._start,
            self._stop,
            self._run_label,
            np.ascontiguousarray(keep, dtype=np.bool_),
            self.shape[2],
            out,
        )
        return out.reshape(self.shape)

    def keep(self, numbers) -> np.ndarray:
        """``keep`` array (shape ``(count + 1,)``) selecting the components ``numbers``."""
        out = np.zeros(self.count + 1, dtype=np.bool_)
        out[np.asarray(list(numbers), dtype=np.int64)] = True
        out[0] = False
        return out

    def count_where(self, keep: np.ndarray, values: np.ndarray, lut: np.ndarray) -> np.ndarray:
        """Per component with ``keep[n]``: its cells whose ``values`` (int8 array of the grid) are in ``lut``."""
        return _label_kernels.count_in_runs(
            self._line_ptr,
            self._start,
            self._stop,
            self._run_label,
            np.ascontiguousarray(keep, dtype=np.bool_),
            _flat(values, self.shape),
            lut,
            self.shape[2],
        )

    def cells_where(self, keep: np.ndarray, values: np.ndarray, lut: np.ndarray, limit: int):
        """Cells of the components with ``keep[n]`` whose ``values`` are in ``lut``: ``(rows, how many)``.

        ``rows`` are ``(i, j, k)``, at most ``limit`` of them; the count may exceed ``limit``.
        """
        rows, n = _label_kernels.cells_in_runs(
            self._line_ptr,
            self._start,
            self._stop,
            self._run_label,
            np.ascontiguousarray(keep, dtype=np.bool_),
            _flat(values, self.shape),
            lut,
            self.shape[2],
            self.shape[1],
            int(limit),
        )
        return rows, int(n)


def _flat(values: np.ndarray, shape) -> np.ndarray:
    if values.shape != tuple(shape):
        raise ValueError(f"values must have the grid's shape {tuple(shape)}, got {values.shape}")
    flat = np.ascontiguousarray(values).reshape(-1)
    return flat.view(np.uint8) if flat.dtype in (np.bool_, np.int8) else flat.astype(np.uint8)


def label_classes(values: np.ndarray, lut: np.ndarray, *, full: bool, periodic: bool = True) -> Components:
    """Label the cells whose ``values`` are in ``lut`` (``lut[value & 0xFF] != 0``; 256 entries).

    ``values`` is an int8 (a class array) or boolean array of shape ``(nx, ny, ntheta)``; no mask of
    the set is built. ``full`` and ``periodic`` as for :func:`label_periodic`.
    """
    return _label(values, (lut,), (full,), periodic)[0]


def label_pair(values: np.ndarray, lut_a: np.ndarray, lut_b: np.ndarray, *, full: tuple, periodic: bool = True):
    """Label two sets of cells of ``values`` (see :func:`label_classes`) in one pass over the array.

    ``full`` is the connectivity of each, e.g. ``(True, False)`` for a class array's possibly-free
    cells (26 neighbours) and surely-free cells (6). Returns their two :class:`Components`.
    """
    a, b = _label(values, (lut_a, lut_b), full, periodic)
    return a, b


#: ``lut`` of no cell: the second set of a single set's pass (its runs cost nothing to record).
_NO_CELL = np.zeros(256, dtype=np.uint8)


def _label(values: np.ndarray, luts: tuple, full: tuple, periodic: bool) -> list:
    """The :class:`Components` of one or two sets (``luts``, ``full`` alike), from one pass over ``values``."""
    if values.ndim != 3:
        raise ValueError(f"expected an (nx, ny, ntheta) array, got shape {values.shape}")
    luts = tuple(np.ascontiguousarray(lut, dtype=np.uint8) for lut in luts)
    if any(lut.shape != (256,) for lut in luts):
        raise ValueError("a lut must have 256 entries")
    nx, ny, nt = (int(v) for v in values.shape)
    found = _label_kernels.runs_pair(
        _flat(values, values.shape), luts[0], luts[1] if len(luts) > 1 else _NO_CELL, nx, ny, nt
    )
    out = []
    for (line_ptr, start, stop), connected in zip((found[:3], found[3:]), full, strict=False):
        run_label, count, border = _label_kernels.label_runs(
            line_ptr, start, stop, nx, ny, nt, bool(connected), periodic
        )
        out.append(Components(int(count), border, (nx, ny, nt), line_ptr, start, stop, run_label))
    return out


def label_periodic(mask: np.ndarray, *, full: bool, periodic: bool = True) -> Components:
    """Label ``mask`` with full (26) or face (6) connectivity, theta (last axis) periodic.

    Parameters
    ----------
    mask : ndarray of bool, shape (nx, ny, ntheta)
    full : bool
        True for full connectivity (over-approximations), False for face
        connectivity (under-approximations).
    periodic : bool
        False for a grid over a theta sub-range: no seam, and its first and
        last theta slices count as border, like the x/y faces.

    Components are numbered in the C order of their first cell, as :func:`scipy.ndimage.label`
    numbers them (``tests/test_kernels.py`` checks the labels against it, seam merge included).
    """
    return label_classes(np.asarray(mask, dtype=np.bool_), _MASK_LUT, full=full, periodic=periodic)
