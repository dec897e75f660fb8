"""Cell classes computed on demand, and flood fills from q_obj that stop as soon as the answer is known.

A verdict about q_obj's cage needs only the cells of q_obj's component and their neighbours; a
:class:`LazyClasses` classifies a block of cells (the same blocks and the same certified test as
:func:`cspace.clearance.classify`) only when a fill first reaches one of its cells, so the cost grows
with the cage, not with the grid. Lengths are mm, angles degrees.

Why a fill gives what the whole grid gives: a cell's class depends only on the cell and its block,
never on the order of classification, so each class equals the whole grid's; the fill visits exactly
the cells that labelling the whole grid puts in the sources' component (the same connectivity, the
same periodic theta), so the component, its size and whether it meets the border are the same.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from cspace import _fill_kernels
from cspace.clearance import _BLOCK, PolygonFingers, classifier_inputs
from cspace.grid import GridSpec

__all__ = ["LazyClasses", "UNSEEN"]

UNSEEN = int(_fill_kernels.UNSEEN)


class LazyClasses:
    """Certified classes (FREE / MIXED / BLOCKED) of one part on ``grid``, computed block by block on demand.

    Parameters
    ----------
    geom : Polygon or MultiPolygon
        The object part in its own frame, mm.
    centres : array_like, shape (n, 2)
        Finger centres, mm.
    radii : array_like, shape (n,)
        Finger radii, mm.
    grid : GridSpec
    polygonization_error : float
        Largest distance (mm) between ``geom`` and the curved shape it stands for.
    classes : ndarray of int8, optional
        Every cell's class already (:func:`cspace.clearance.classify` on the same grid): the fills then
        classify nothing.

    Attributes
    ----------
    cls : ndarray of int8, shape (nx, ny, ntheta)
        The classes so far; ``UNSEEN`` (-1) where no fill has reached the cell's block.
    """

    def __init__(
        self,
        geom,
        centres,
        radii,
        grid: GridSpec,
        *,
        polygonization_error: float = 0.0,
        classes: np.ndarray | None = None,
        polygons: PolygonFingers | None = None,
    ):
        self.grid = grid
        self.centres, self.radii, self.polys, self.edges, self.part_radius, self.extra = classifier_inputs(
            geom, centres, radii, polygonization_error, polygons=polygons, grid=grid
        )
        nb = [(n + _BLOCK - 1) // _BLOCK for n in grid.shape]
        if classes is None:
            self.cls = np.full(grid.shape, UNSEEN, dtype=np.int8)
            self.done = np.zeros(nb, dtype=np.bool_)
        else:
            if classes.shape != grid.shape or classes.dtype != np.int8:
                raise ValueError(
                    f"classes must be int8 of the grid's shape {grid.shape}, got {classes.dtype} {classes.shape}"
                )
            self.cls = classes
            self.done = np.ones(nb, dtype=np.bool_)
        self._thetas = np.radians(grid.thetas_deg)

    def _args(self):
        g = self.grid
        return (
            g.xs,
            g.ys,
            self._thetas,
            self.edges,
            self.part_radius,
            self.centres,
            self.radii,
            self.polys,
            g.cell_mm,
            math.radians(g.cell_deg),
            self.extra,
            _BLOCK,
        )

    @property
    def classified_cells(self) -> int:
        """Cells whose class is known (the work done: the cells of the classified blocks), of ``grid.n_cells``."""
        blocks = np.argwhere(self.done)  # the block array is small: a block holds up to _BLOCK^3 cells
        sizes = [np.minimum(_BLOCK, n - blocks[:, a] * _BLOCK) for a, n in enumerate(self.grid.shape)]
        return int(np.sum(sizes[0] * sizes[1] * sizes[2]))

    def classes_of(self, cells: np.ndarray) -> np.ndarray:
        """Classes of ``cells`` (int array of rows ``(i, j, k)``), classifying their blocks if needed."""
        cells = np.ascontiguousarray(cells, dtype=np.int64).reshape(-1, 3)
        out = np.empty(cells.shape[0], dtype=np.int8)
        kernel: Callable[..., None] = _fill_kernels.classes_of  # a numba dispatcher: its arity is the kernel's
        kernel(cells, self.cls, self.done, *self._args(), out)
        return out

    def fill(self, sources, *, full: bool, stop_at_border: bool = True):
        """The cells reached from ``sources`` (rows ``(i, j, k)``, whose classes the caller has checked).

        ``full``: cells not BLOCKED, 26 neighbours (an over-approximation of a free set); else FREE
        cells, 6 face neighbours (an under-approximation). Returns ``(closed, reached, cells,
        border_source)``: ``closed`` is False when the fill met the window's x/y border (where it stops,
        with ``stop_at_border``); ``reached`` is a bool array of the grid's shape and ``cells`` the same
        cells as rows ``(i, j, k)`` (complete when closed or when not stopping); ``border_source`` is the
        source ``(i, j, k)`` from which the first border cell met was reached, or None.
        """
        g = self.grid
        sources = np.ascontiguousarray(sources, dtype=np.int64).reshape(-1, 3)
        mark = np.zeros(g.shape, dtype=np.uint8)
        cap = max(1 << 17, sources.shape[0])  # cells the queue holds (16 bytes each); most cages fit at once
        while True:
            n = min(cap, g.n_cells)
            queue, origin = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
            status, count, touched, source = _fill_kernels.fill(
                sources,
                full,
                not full,
                g.periodic,
                stop_at_border,
                self.cls,
                self.done,
                mark,
                queue,
                origin,
                *self._args(),
            )
            if status >= 0:
                break
            mark[:] = 0  # the queue was too short: start again with a longer one (classes are kept)
            cap *= 8
        border = None if touched < 0 else tuple(int(v) for v in sources[source])
        flat = queue[:count]
        cells = np.column_stack([flat // (g.ny * g.ntheta), (flat // g.ntheta) % g.ny, flat % g.ntheta])
        return status == 1 and touched < 0, mark.view(np.bool_), cells, border
