"""Connected components of a cell set on the four-bar loop's (x, y, theta, phi) grid, theta periodic.

The same rules as :mod:`cspace.topology`, in four dimensions: a set of cells
that may hold a configuration of some set (an over-approximation) is labelled
with full connectivity (80 neighbours), so that a continuous path through that
set stays inside one component (a path leaving a cell enters one of the cells
that share at least a corner with it). Theta (axis 2) is periodic with the
grid's period; phi (axis 3) is not.

The set is given by its cells' indices and put into its bounding box. In
theta the box is the shortest circular arc holding every occupied theta
slice: when some slice is empty, the angles are shifted so that the arc does
not wrap, and no seam is needed (nothing connects across an empty slice);
when none is, the seam between the last and the first slice is merged.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["LoopComponents", "label_loop_cells"]


@dataclass
class LoopComponents:
    """Components of a 4D cell set given by its cells' indices.

    Attributes
    ----------
    labels : ndarray of int32, shape (n,)
        The component (``1 .. count``) of each given cell.
    count : int
    """

    labels: np.ndarray
    count: int

    def sizes(self) -> np.ndarray:
        """Cells in each component, shape ``(count + 1,)`` (entry 0 is 0)."""
        return np.bincount(self.labels, minlength=self.count + 1)


def label_loop_cells(idx: np.ndarray, ntheta: int) -> LoopComponents:
    """Label the cells ``idx`` (shape ``(n, 4)``: i, j, k, m) with full connectivity, theta (k) periodic.

    ``ntheta`` is the number of theta cells of the grid (a whole period).
    """
    if len(idx) == 0:
        return LoopComponents(np.zeros(0, dtype=np.int32), 0)
    idx = np.asarray(idx, dtype=np.int64)
    occupied = np.zeros(ntheta, dtype=bool)
    occupied[idx[:, 2]] = True
    n = ntheta
    if occupied.all():
        k0, length, periodic = 0, n, n > 1
    else:
        # The longest circular run of empty slices; the arc of occupied slices starts after it.
        best_len, best_end, run = 0, 0, 0
        for k in range(2 * n):
            run = run + 1 if not occupied[k % n] else 0
            if run > best_len:
                best_len, best_end = run, k
        k0, length, periodic = (best_end + 1) % n, n - min(best_len, n), False
    lo = idx.min(axis=0)
    local = idx - lo
    local[:, 2] = (idx[:, 2] - k0) % n
    shape = (int(local[:, 0].max()) + 1, int(local[:, 1].max()) + 1, length, int(local[:, 3].max()) + 1)
    mask = np.zeros(shape, dtype=bool)
    mask[local[:, 0], local[:, 1], local[:, 2], local[:, 3]] = True
    labels = np.empty(shape, dtype=np.int32)
    count = ndimage.label(mask, structure=np.ones((3, 3, 3, 3), dtype=bool), output=labels)
    if periodic and count > 1:
        labels, count = _merge_seam(labels, count)
    return LoopComponents(labels[local[:, 0], local[:, 1], local[:, 2], local[:, 3]], int(count))


def _merge_seam(labels: np.ndarray, count: int):
    """Merge components across the theta seam: slice ``-1`` touches slice ``0`` (27 shifts in x, y, phi)."""
    first, last = labels[:, :, 0, :], labels[:, :, -1, :]
    shape = first.shape
    pairs = []
    for shift in itertools.product((-1, 0, 1), repeat=3):
        a_idx = tuple(slice(max(0, -s), n - max(0, s)) for s, n in zip(shift, shape, strict=True))
        b_idx = tuple(slice(max(0, s), n + min(0, s)) for s, n in zip(shift, shape, strict=True))
        a, b = last[a_idx], first[b_idx]
        both = (a > 0) & (b > 0)
        if np.any(both):
            pairs.append(np.column_stack([a[both], b[both]]))
    if not pairs:
        return labels, count
    edges = np.vstack(pairs)
    graph = coo_matrix((np.ones(len(edges), dtype=np.int32), (edges[:, 0], edges[:, 1])), shape=(count + 1, count + 1))
    n, root = connected_components(graph, directed=False)
    # Node 0 (outside) is isolated and numbered 0; merged components become 1 .. n - 1.
    return root.astype(np.int32)[labels], n - 1
