"""What a polygon verifier keeps between hand settings, and why reusing it never changes a verdict.

A sweep checks many settings ``d`` (mm) of one scenario, most of them close to each other (its
bisection). :class:`SettingMemory` is the one place where the verifier keeps what it computed:
every entry is keyed by :func:`setting_key` (the setting in nanometres, so that two floats that
print alike are one setting) and every store keeps its most recently stored entries, up to a
capacity of its own (the one eviction rule). Results are kept as they were computed and never
changed afterwards; what is reused is one of two things:

1. **The same setting's work.** A check, a refinement or their cell classes, reused only at the
   same key: they are what a new computation at that setting would give (the same grid, the same
   certified classes), so nothing changes but the time.
2. **Candidates from nearby settings**, which only aim the work at ``d`` and are verified afresh
   there, so a verdict is exactly as sound as without them:

   - *A pocket of C'_free_ICS* (:func:`pocket_nearby`): a configuration ``p`` (mm, mm, degrees)
     found in ``C'_free_ICS`` at a setting within :data:`POCKET_NEARBY_MM`. At ``d`` its exact soft
     clearance must exceed the polygonization error (so ``p`` lies in ``C'_free`` at ``d``), and the
     fill of possibly soft-free cells from ``p``'s cell (full connectivity, theta periodic:
     :meth:`cspace.fill.LazyClasses.fill`) must close without meeting the window's border. Every
     configuration of ``p``'s component of ``C'_free`` lies in a cell that is not surely blocked,
     and a path between configurations passes through touching cells, so that component lies in
     the cells the fill reached; none touches the border, so it does not reach Q_dist: ``p`` is in
     ``C'_free_ICS`` at ``d`` and Eq. 10 is refuted there (the argument of the whole grid's point
     witness, :func:`verify.kinds.polygon.check.check_setting`). Only the candidate is reused,
     never a class: the clearance and the classes are computed at ``d``.
   - *The boxes a decided cage refinement split* (:func:`warm_start`), within
     :data:`WARM_START_MM`: where a refinement decided a bracket's end, its splits are where the
     cage's narrow passages (or the escape's) are, which move little with ``d``. They say only
     where to split: :func:`verify.kinds.polygon.refine.refine_cage` classifies every child afresh
     at ``d``.

Lengths are mm, angles degrees. numpy and the kernels are imported where a candidate is computed.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

from verify.verdicts import PROVEN, REFUTED

__all__ = [
    "SettingMemory",
    "setting_key",
    "grid_pocket",
    "pocket_nearby",
    "warm_start",
    "POCKET_NEARBY_MM",
    "POCKET_TRIES",
    "WARM_START_MM",
]

#: Farthest setting (mm) whose pocket of C'_free_ICS is tried at another.
POCKET_NEARBY_MM = 2.0
#: Most pockets found nearby tried at one setting.
POCKET_TRIES = 2
#: Farthest setting (mm) whose cage refinement warm-starts another's.
WARM_START_MM = 2.0


def setting_key(d: float) -> int:
    """The key of hand setting ``d`` (mm) in every store: the setting in nanometres.

    >>> setting_key(65.0) == setting_key(65.0000000001), setting_key(65.0) == setting_key(65.001)
    (True, False)
    """
    return round(float(d) * 1e9)


class SettingMemory:
    """Stores of per-setting results, each keeping its :attr:`CAPACITY` most recently stored entries.

    A store maps a key ``(setting_key(d), *extra)`` to a value; storing again under a key makes it
    the most recent. The stores and what they hold:

    ``"whole"``
        ``(eq10, GridCheck)``: the latest whole-grid check (with every cell class), for refinement,
        energy and uniform refinement at the same setting.
    ``"on_demand"``
        The latest on-demand check without Eq. 10: what a cage refinement at that setting starts from.
    ``"soft_whole"``
        On-demand checks with Eq. 10 (their soft part labelled on the whole grid): what Eq. 10's
        refinement needs.
    ``"refined"``
        Refinement outcomes by ``(d, "cage" | "eq10", budget)``.
    ``"cage_splits"``
        ``(rigid_caging verdict, SplitCells)`` of each cage refinement that split boxes.
    ``"pockets"``
        A configuration of ``C'_free_ICS`` found at a setting (mm, mm, degrees).
    ``"cage_window"``
        The bounding box of the latest proven cage (a hint of where uniform refinement looks).
    """

    #: Entries each store keeps (grid-sized results: few; small candidates: many).
    CAPACITY = {
        "whole": 1,
        "on_demand": 1,
        "soft_whole": 4,
        "refined": 256,
        "cage_splits": 256,
        "pockets": 256,
        "cage_window": 1,
    }

    def __init__(self):
        self._stores: dict[str, OrderedDict] = {name: OrderedDict() for name in self.CAPACITY}
        #: The refinements' reusable arrays (:class:`cspace.refine.CegarWorkspace`), made on first use.
        self._workspace = None

    @property
    def workspace(self):
        """The CEGAR searches' arrays, reused by every refinement of this verifier (one after another)."""
        if self._workspace is None:
            from cspace.refine import CegarWorkspace

            self._workspace = CegarWorkspace()
        return self._workspace

    def put(self, store: str, d: float, value: Any, *extra) -> None:
        """Keep ``value`` for setting ``d`` (mm) (and ``extra`` key parts) in ``store``, evicting the oldest."""
        entries = self._stores[store]
        key = (setting_key(d), *extra)
        entries.pop(key, None)
        entries[key] = value
        while len(entries) > self.CAPACITY[store]:
            entries.popitem(last=False)

    def get(self, store: str, d: float, *extra, default=None):
        """The value kept for setting ``d`` (mm) in ``store``, or ``default``."""
        return self._stores[store].get((setting_key(d), *extra), default)

    def latest(self, store: str, default=None):
        """The most recently stored value of ``store`` (whatever its setting), or ``default``."""
        entries = self._stores[store]
        return next(reversed(entries.values())) if entries else default

    def nearby(self, store: str, d: float, within_mm: float) -> list[tuple[float, float, Any]]:
        """``(distance mm, setting mm, value)`` of the entries of other settings within ``within_mm`` of ``d``.

        Nearest first; the setting ``d`` itself is left out.
        """
        k = setting_key(d)
        out = [
            (abs(key[0] - k) / 1e9, key[0] / 1e9, value)
            for key, value in self._stores[store].items()
            if key[0] != k and abs(key[0] - k) / 1e9 <= within_mm
        ]
        return sorted(out, key=lambda t: t[0])

    def __len__(self) -> int:
        return sum(len(s) for s in self._stores.values())


def grid_pocket(native, obj, hand):
    """A candidate pocket (mm, mm, degrees) for nearby settings: a cell centre of an enclosed component, or None.

    Of (up to 4096 evenly chosen) possibly soft-free cells in components of ``native`` that do not reach
    the border, the centre farthest from the soft fingers: the deepest in its pocket, so the likeliest
    to stay in one at a nearby setting. Only a candidate: that setting checks it afresh.
    """
    import numpy as np

    from cspace.topology import POSSIBLY_FREE

    over = native.soft_over
    enclosed = ~over.touches_border
    enclosed[0] = False
    if not over.n_enclosed:
        return None
    # The enclosed components' cells from their runs (no label array); at most 2^20 of them are listed.
    cells, _ = over.cells_where(enclosed, native.soft_class, POSSIBLY_FREE, limit=1 << 20)
    if cells.shape[0] == 0:
        return None
    cells = cells[:: max(1, cells.shape[0] // 4096)]
    pts = np.array([native.grid.cell_centre(*c) for c in cells])
    c = hand.clearance(obj.soft, native.d, pts, soft=True)
    return tuple(float(v) for v in pts[int(np.argmax(c))])


def pocket_nearby(memory: SettingMemory, d: float, obj, hand, on_demand_check, cell_mm: float, cell_deg: float):
    """Eq. 10 refuted at ``d`` (mm) by a pocket of C'_free_ICS found at a nearby setting, or None.

    ``on_demand_check()`` makes the on-demand check without Eq. 10 at ``d`` (its cage verdicts are the
    result's); ``hand`` is placed at ``d``; ``cell_mm`` and ``cell_deg`` are the check's cells. See the
    module docstring for why a pocket that passes is one at ``d``. Returns a new result (the check's,
    with Eq. 10 refuted) and the configuration that refutes it, or None when no candidate holds (the
    caller labels the whole grid).
    """
    import dataclasses

    import numpy as np

    from cspace.clearance import BLOCKED, clearance
    from cspace.fill import LazyClasses
    from verify.kinds.polygon.check import _decide_free, grid_error

    near = sorted((dist, p) for dist, _, p in memory.nearby("pockets", d, POCKET_NEARBY_MM))
    if not near:
        return None
    centres, soft_polys = hand.centres(d), hand.soft_polygons(d)
    err = grid_error(obj)
    native = soft = None
    h = np.array([cell_mm, cell_mm, cell_deg])
    steps = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * 3, indexing="ij")).reshape(3, -1).T
    for _, p in near[:POCKET_TRIES]:
        # The candidate and points around it (a pocket moves and shrinks with d): the most soft-free one.
        pts = np.concatenate([np.asarray(p)[None, :] + steps * (h / f) for f in (4.0, 32.0, 256.0)])
        c = clearance(obj.soft, centres, hand.soft_radii, pts, polygons=soft_polys)
        best = int(np.argmax(c))
        if _decide_free(float(c[best]), err) != PROVEN:
            continue
        p = tuple(float(v) for v in pts[best])
        if native is None:
            native = on_demand_check()
            if native.soft_class.shape != native.grid.shape or not native.grid.periodic:
                # q_obj is not free (nothing was classified), or theta has ends (which the fill does not
                # count as the border): label the whole grid
                return None
            soft = LazyClasses(
                obj.soft, centres, hand.soft_radii, native.grid, polygonization_error=err, polygons=soft_polys
            )
        assert soft is not None
        try:
            cell = np.array([native.grid.cell_of(*p)], dtype=np.int64)
        except ValueError:
            continue
        if soft.classes_of(cell)[0] == BLOCKED:
            continue
        closed, _, cells, _ = soft.fill(cell, full=True)
        if closed:
            key = "eq10_soft_ics_empty"
            reason = (
                "C'_free_ICS holds (%.3f mm, %.3f mm, %.3f deg): exactly soft-free beyond the polygonization "
                "error, in a component of %d possibly soft-free cells that cannot reach Q_dist (a pocket "
                "found at a nearby setting)" % (*p, cells.shape[0])
            )
            result = dataclasses.replace(
                native, verdict={**native.verdict, key: REFUTED}, reasons={**native.reasons, key: reason}
            )
            return result, p
    return None


def warm_start(memory: SettingMemory, d: float):
    """The boxes that the nearest decided cage refinements on either side of ``d`` (mm) split, or None.

    A bisection midpoint lies between two bracket ends; see the module docstring for why these boxes
    only aim the refinement. None when no decided refinement lies within :data:`WARM_START_MM`.
    """
    import numpy as np

    from verify.kinds.polygon.refine import SplitCells

    decided = [(e, s) for _, e, (v, s) in memory.nearby("cage_splits", d, WARM_START_MM) if v in (PROVEN, REFUTED)]
    below = max((x for x in decided if x[0] < d), default=None, key=lambda x: x[0])
    above = min((x for x in decided if x[0] > d), default=None, key=lambda x: x[0])
    ends = [x[1] for x in (below, above) if x is not None]
    if not ends:
        return None
    if len(ends) == 1:
        return ends[0]
    grid = ends[0].grid
    parts = [a for a in (ends[0].addresses, ends[1].on(grid)) if a is not None]
    return SplitCells(np.concatenate(parts), grid)
