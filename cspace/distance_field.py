"""A part's signed distance tabulated once in its own frame, so that a disc finger's clearance costs one lookup.

Lengths are mm. The clearance of a disc finger is the signed distance from its centre (taken into the
part's frame) to the part's boundary, minus its radius (:mod:`cspace.clearance`); computing it visits
every edge of the outline, so a traced part of thousands of edges costs a thousand times the cross.
The signed distance ``sd`` is 1-Lipschitz: at any point ``p``,

    ``|sd(p) - sd(n)| <= |p - n|``

for the node ``n`` of a grid nearest to it. :class:`DistanceField` holds ``sd`` exactly at the nodes of
a square grid of spacing ``h`` over the part's bounding box grown by ``band`` (values of magnitude
``band`` or more are kept as ``+-band``, their sign exact; beyond the table ``sd >= band`` too). The
certified classifier (:mod:`cspace._kernels`) reads a finger's value there and decides the finger
FREE or BLOCKED when the value, widened by ``|p - n|``, is beyond the cell's bound; only where it is
not (the band of cells near the C-obstacle's boundary) does it measure the exact distance. The
classes are the same certified classes, decided at a cost that no longer grows with the edges except
near the boundary. Built by the kernels of :mod:`cspace._field_kernels`; tested against the exact
signed distance (``tests/cspace/test_distance_field.py``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from cspace import _field_kernels

__all__ = ["DistanceField", "distance_field", "MIN_EDGES", "MAX_NODES"]

#: Outlines with fewer edges are measured exactly (a table costs more than a dozen segment distances).
MIN_EDGES = 48
#: The most nodes a table may have (8 bytes each); a coarser spacing is taken beyond.
MAX_NODES = 4_000_000


@dataclass(frozen=True, eq=False)
class DistanceField:
    """A polygon's signed distance at the nodes ``(x0 + i h, y0 + j h)``, saturated at ``+-band`` (mm).

    Attributes
    ----------
    values : ndarray, shape (nx, ny)
        The signed distance at each node (negative inside), or ``+-band`` where it is at least that, mm.
        Shared by every classification of the part (cached): never written to. It is not flagged
        read-only, so that the kernels keep one signature with and without a table.
    x0, y0, h, band : float
        The first node, the spacing and the saturation, mm.
    """

    values: np.ndarray
    x0: float
    y0: float
    h: float
    band: float

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray]:
        """``(values, meta)`` as the kernels take them: ``meta = (x0, y0, h, band)``."""
        return self.values, np.array([self.x0, self.y0, self.h, self.band])

    @staticmethod
    def none() -> tuple[np.ndarray, np.ndarray]:
        """The kernels' arguments of no table (every finger measured exactly)."""
        return np.zeros((0, 0)), np.zeros(4)


def distance_field(rows: np.ndarray, spacing: float, band: float) -> DistanceField:
    """The :class:`DistanceField` of the polygon ``rows`` (edge rows, object frame, mm), cached.

    Parameters
    ----------
    rows : ndarray, shape (n, 4) or (n, 7)
        The part's edges (:func:`cspace.clearance.polygon_rows`), mm.
    spacing : float
        Node spacing, mm (> 0); made coarser if the table would exceed :data:`MAX_NODES`.
    band : float
        Saturation, mm (> 0): where the table must tell distances apart (the largest finger radius plus
        the largest cell bound it serves).
    """
    if not (math.isfinite(spacing) and spacing > 0 and math.isfinite(band) and band > 0):
        raise ValueError(f"spacing and band must be finite and > 0 mm, got {spacing!r}, {band!r}")
    rows = np.ascontiguousarray(rows[:, :4], dtype=np.float64)
    return _cached(rows.tobytes(), rows.shape[0], float(spacing), float(band))


@functools.lru_cache(maxsize=6)
def _cached(key: bytes, n: int, spacing: float, band: float) -> DistanceField:
    rows = np.frombuffer(key, dtype=np.float64).reshape(n, 4)
    lo = np.minimum(rows[:, :2].min(axis=0), rows[:, 2:].min(axis=0)) - band
    hi = np.maximum(rows[:, :2].max(axis=0), rows[:, 2:].max(axis=0)) + band
    h = spacing
    while math.ceil((hi[0] - lo[0]) / h + 1) * math.ceil((hi[1] - lo[1]) / h + 1) > MAX_NODES:
        h *= 1.5
    nx, ny = int(math.ceil((hi[0] - lo[0]) / h)) + 1, int(math.ceil((hi[1] - lo[1]) / h)) + 1
    s = max(band / 2.0, 4.0 * h)
    nbx, nby = int(math.ceil(nx * h / s)) + 1, int(math.ceil(ny * h / s)) + 1
    starts, ids = _field_kernels.bucket_edges(rows, lo[0], lo[1], s, nbx, nby)
    out = np.empty((nx, ny))
    _field_kernels.build_field(rows, lo[0], lo[1], h, band, lo[0], lo[1], s, nbx, nby, starts, ids, out)
    return DistanceField(out, float(lo[0]), float(lo[1]), float(h), float(band))
