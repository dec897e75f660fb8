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

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["Components", "label_periodic"]

_FULL = np.ones((3, 3, 3), dtype=bool)
_FACE = ndimage.generate_binary_structure(3, 1)


@dataclass
class Components:
    """Labelled components of a cell set.

    Attributes
    ----------
    labels : ndarray of int32, shape (nx, ny, ntheta)
        0 outside the set, else the component number ``1 .. count``.
    count : int
        Number of components.
    touches_border : ndarray of bool, shape (count + 1,)
        Whether component ``n`` contains a cell on the x/y border of the window
        (the grid's ``Q_dist``); entry 0 is False.
    """

    labels: np.ndarray
    count: int
    touches_border: np.ndarray

    @cached_property
    def sizes(self) -> np.ndarray:
        """Number of cells of each component, shape ``(count + 1,)``; entry 0 counts the cells outside."""
        return np.bincount(self.labels.ravel(), minlength=self.count + 1)

    @property
    def n_enclosed(self) -> int:
        """Number of components that do not reach the border."""
        return int(np.count_nonzero(~self.touches_border[1:]))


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
    """
    labels = np.empty(mask.shape, dtype=np.int32)
    count = ndimage.label(mask, structure=_FULL if full else _FACE, output=labels)
    if periodic and count > 1 and mask.shape[2] > 1:
        labels, count = _merge_seam(labels, count, full)
    border = np.zeros(count + 1, dtype=bool)
    faces = [labels[0], labels[-1], labels[:, 0], labels[:, -1]]
    if not periodic:
        faces += [labels[:, :, 0], labels[:, :, -1]]
    for face in faces:
        border[face.ravel()] = True
    border[0] = False
    return Components(labels, count, border)


def _merge_seam(labels: np.ndarray, count: int, full: bool):
    first, last = labels[:, :, 0], labels[:, :, -1]
    nx, ny = first.shape
    pairs = []
    shifts = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)] if full else [(0, 0)]
    for di, dj in shifts:
        # Cell (i, j) of the last slice touches cell (i + di, j + dj) of the first one.
        a = last[max(0, -di):nx - max(0, di), max(0, -dj):ny - max(0, dj)]
        b = first[max(0, di):nx + min(0, di), max(0, dj):ny + min(0, dj)]
        both = (a > 0) & (b > 0)
        if np.any(both):
            pairs.append(np.column_stack([a[both], b[both]]))
    if not pairs:
        return labels, count
    edges = np.vstack(pairs)  # duplicates are summed by the sparse matrix, which is harmless
    graph = coo_matrix((np.ones(len(edges), dtype=np.int32), (edges[:, 0], edges[:, 1])),
                       shape=(count + 1, count + 1))
    n, root = connected_components(graph, directed=False)
    # Components are numbered by their lowest node; node 0 ("outside the set") is isolated, so it
    # keeps number 0 and the merged components are 1 .. n-1.
    return root.astype(np.int32)[labels], n - 1
