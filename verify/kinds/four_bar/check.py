"""Certified verdicts for the four-bar loop around two fingers (Eqs. 23-25), over (x, y, theta, phi).

Caging by topology
------------------
Let ``w_f(q)`` be the winding number of the loop's centre polygon (the
closed chain of joint centres, :mod:`cspace.loops`) about finger ``f``'s centre
``p_f``. Along a continuous motion of the loop, ``w_f`` is an integer that
changes only at an instant where the polygon passes through ``p_f``; there a
link's centre segment contains ``p_f``, so the link (a capsule of radius
``t``) overlaps the finger's rigid disc. Hence along every path in ``C_free``
(no link overlaps a rigid finger, Eq. 1) every ``w_f`` is constant. The
configurations of ``Q_dist`` (the loop far from the hand) have ``w_f = 0``.
So no configuration where the loop *surrounds* the fingers (``w_f != 0`` for
every finger) is joined to ``Q_dist`` inside ``C_free``: each of them is caged
(rigid-part caging, Eqs. 7-9), and each component of ``C_free`` holds only
surrounding or only non-surrounding configurations. The verifier may
therefore limit itself to the surrounding configurations ``S`` and needs no
window border: ``S`` lies inside the window of :func:`cspace.loops.loop_window`.

Verdicts (each ``proven`` / ``refuted`` / ``unknown``, never wrong)
------------------------------------------------------------------
The loop carries no distinguished ``q_obj``: it settles wherever the fingers
push it, in any component of ``S ∩ C_free``, and the paper's Eq. 23 is derived
over all of them. The verdicts are about all of ``S``:

rigid_caging
    ``S ∩ C_free`` is not empty: the loop can sit around both fingers without
    touching a rigid part, and there it is caged (above). Proven by a witness
    configuration whose exact clearance is at least 1e-7 mm and at which the
    loop surrounds both finger centres (exact winding number; the centre is
    at distance >= t + r > 0 from the polygon, so the test is robust).
    Refuted when every cell that may hold a surrounding configuration is
    rigid-BLOCKED (refined cells included).
soft_deformation
    ``S ∩ C'_free`` is empty (C'_free ⊂ C_free: the soft radii are the larger):
    wherever the loop sits around the fingers it deforms a soft layer, in
    every cage. Proven when every cell that may hold a surrounding rigid-free
    configuration is soft-BLOCKED (vacuously when there is none, as Eq. 23's
    soft condition has no upper end). Refuted by a witness where the loop
    surrounds both fingers with soft clearance at least 1e-7 mm.
grasp
    Both proven; refuted when either is refuted.

Cells are classified by :func:`cspace.loops.classify_loop`. An undecided cell
(MIXED for the verdict in question) is split into 16 children of half the
size in all four axes, recursively, up to ``refine`` levels within
``max_boxes`` boxes a level; each child is classified with its own bound, and
the exact values at the children's centres are candidate witnesses. A cell
all of whose leaves are decided is decided. Witnesses are also sought by a
local Nelder-Mead search of the largest clearance from the best cell centre;
every witness is re-evaluated exactly before it counts.

The possibly-surrounding, possibly rigid-free cells are labelled in 4D with
full connectivity, theta periodic (:mod:`cspace.loop_topology`): an upper
bound on how the caged set falls apart, reported per component.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize

from cspace import loops
from cspace.clearance import BLOCKED, FREE
from cspace.hands import Hand, finger_arrays
from cspace.loop_topology import label_loop_cells
from cspace.loops import FourBarLoop, LoopGrid
from cspace.tolerances import (
    DEFAULT_LOOP_ANGLE_RESOLUTION_DEG,
    DEFAULT_LOOP_RESOLUTION_MM,
    DEFAULT_MAX_BOXES,
    DEFAULT_MEMORY_BUDGET_GB,
    DEFAULT_REFINE_LEVELS,
    WITNESS_CLEARANCE_MM,
)
from verify.verdicts import PROVEN, REFUTED, UNKNOWN
from verify.verdicts import decide_grasp as _decide_grasp

__all__ = [
    "LoopCheckResult",
    "check_loop",
    "check_loop_scenario",
    "loop_from_scenario",
    "DEFAULT_LOOP_RESOLUTION_MM",
    "DEFAULT_LOOP_ANGLE_RESOLUTION_DEG",
    "DEFAULT_REFINE_LEVELS",
]

#: Signs of the 16 children of a 4D box.
_CHILDREN = np.array(np.meshgrid(*[(-1.0, 1.0)] * 4, indexing="ij")).reshape(4, -1).T


@dataclass
class LoopCheckResult:
    """Verdicts of the four-bar loop at one hand setting, with their witnesses.

    Attributes
    ----------
    d : float
        The hand parameter ``d_mn``, mm.
    grid : LoopGrid or None
        None when no window exists (the fingers are too far apart for the loop).
    verdict, reasons : dict of str
        ``rigid_caging``, ``soft_deformation``, ``grasp``.
    witnesses : dict
        ``rigid_caging``: the configuration proving it, or None;
        ``soft_free``: a surrounding soft-free configuration (refuting soft
        deformation), or None; each ``{"x_mm", "y_mm", "theta_deg", "phi_deg",
        "rigid_clearance_mm", "soft_clearance_mm"}``.
    cells : dict
        Counts of cells by class, and of refined boxes.
    components : dict
        The labelling of the possibly-surrounding, possibly rigid-free cells.
    seconds : float
    code : ndarray of int8, shape (nx, ny, ntheta, nphi)
        The cell codes (:func:`cspace.loops.classify_loop`).
    """

    d: float
    grid: LoopGrid | None
    verdict: dict
    reasons: dict
    witnesses: dict
    cells: dict
    components: dict
    seconds: float
    code: np.ndarray | None = field(repr=False, default=None)

    def to_dict(self) -> dict:
        """JSON form (mm and degrees)."""
        return {
            "d": self.d,
            "unit": "mm",
            "angle_unit": "deg",
            "grid": None if self.grid is None else self.grid.to_dict(),
            "verdict": dict(self.verdict),
            "reasons": dict(self.reasons),
            "witnesses": self.witnesses,
            "cells": self.cells,
            "components": self.components,
            "seconds": round(self.seconds, 3),
        }


class _Geometry:
    """The loop and the fingers at one setting, with exact evaluation in degrees."""

    def __init__(self, loop: FourBarLoop, centres, r_rigid, r_soft):
        self.loop, self.centres, self.r_rigid, self.r_soft = loop, centres, r_rigid, r_soft
        self.value_at = loops.loop_value_function(loop, centres, r_rigid, r_soft)

    def values(self, configs) -> np.ndarray:
        return loops.loop_values(self.loop, self.centres, self.r_rigid, self.r_soft, configs)

    def witness(self, config) -> dict:
        """A witness's JSON form, with theta in [-45, 135) and phi in [0, 180] degrees (the same loop)."""
        x, y, th, ph = (float(c) for c in config)
        # The vertex set depends on |cos(phi/2)|, |sin(phi/2)| only and is symmetric under a half turn.
        ph = 2 * math.degrees(math.atan2(abs(math.sin(math.radians(ph) / 2)), abs(math.cos(math.radians(ph) / 2))))
        th = (th + 45.0) % 180.0 - 45.0  # both caging branches (near 0 and 90 degrees) read whole
        v = self.values([(x, y, th, ph)])[0]
        return {
            "x_mm": x,
            "y_mm": y,
            "theta_deg": th,
            "phi_deg": ph,
            "rigid_clearance_mm": float(v[0]),
            "soft_clearance_mm": float(v[1]),
            "surrounds": bool(v[2]),
        }

    def is_witness(self, config, column: int) -> bool:
        """Whether the loop surrounds the fingers at ``config``, clearance >= 1e-7 mm (0 rigid, 1 soft)."""
        w = self.witness(config)
        return (
            w["surrounds"] and w["rigid_clearance_mm" if column == 0 else "soft_clearance_mm"] >= WITNESS_CLEARANCE_MM
        )

    def optimise(self, start, column: int, scale) -> np.ndarray | None:
        """Local search of the largest clearance (column 0 rigid, 1 soft) among surrounding configurations."""
        value_at = self.value_at

        def cost(q):
            v = value_at(q)
            return -v[column] if v[2] else 1e6

        simplex = np.vstack([start] + [start + np.eye(4)[n] * scale[n] for n in range(4)])
        res = minimize(
            cost,
            np.asarray(start, dtype=float),
            method="Nelder-Mead",
            options={"initial_simplex": simplex, "xatol": 1e-9, "fatol": 1e-12, "maxfev": 4000},
        )
        return res.x if self.is_witness(res.x, column) else None


def _refine(geo: _Geometry, boxes: np.ndarray, half: np.ndarray, column: int, *, levels: int, max_boxes: int):
    """Split undecided boxes (centres ``boxes`` in mm, mm, deg, deg; half-sizes ``half``) level by level.

    ``column`` 0: a box is undecided while it is relevant (code != 0); the
    verdict needs them all irrelevant. ``column`` 1: while it is relevant and
    not soft-BLOCKED. Returns ``(remaining, witness, boxes_classified, finest_half)``:
    ``remaining`` is 0 when every leaf is decided, a witness is a child centre
    that proves the opposite (a surrounding configuration free of the rigid,
    resp. soft, fingers), or None.
    """
    total = 0
    for _ in range(levels):
        if len(boxes) * 16 > max_boxes:
            break
        half = half / 2
        children = (boxes[:, None, :] + _CHILDREN[None, :, :] * half[None, None, :]).reshape(-1, 4)
        codes = loops.classify_loop_boxes(
            geo.loop, geo.centres, geo.r_rigid, geo.r_soft, children, half[0], half[2], half[3]
        )
        total += len(children)
        keep = codes != 0 if column == 0 else (codes != 0) & (loops.soft_class(codes) != BLOCKED)
        boxes = children[keep]
        if len(boxes) == 0:
            return 0, None, total, half
        vals = geo.values(boxes)
        ok = (vals[:, 2] > 0) & (vals[:, column] >= WITNESS_CLEARANCE_MM)
        if np.any(ok):
            return len(boxes), boxes[int(np.argmax(np.where(ok, vals[:, column], -np.inf)))], total, half
    return len(boxes), None, total, half


def _best(geo: _Geometry, grid: LoopGrid, code: np.ndarray):
    """Best surrounding cell centres: ``{column: (value mm, config)}`` for rigid (0) and soft (1)."""
    return dict(enumerate(loops.best_cell_centres(geo.loop, geo.centres, geo.r_rigid, geo.r_soft, grid, code)))


def _cell_boxes(grid: LoopGrid, idx: np.ndarray) -> np.ndarray:
    """Centres (mm, mm, deg, deg) of the cells ``idx``, shape ``(n, 4)``."""
    return np.column_stack(
        [grid.xs[idx[:, 0]], grid.ys[idx[:, 1]], grid.thetas_deg[idx[:, 2]], grid.phis_deg[idx[:, 3]]]
    )


def check_loop(
    loop: FourBarLoop,
    hand: Hand,
    d: float,
    *,
    resolution: float = DEFAULT_LOOP_RESOLUTION_MM,
    angle_resolution: float = DEFAULT_LOOP_ANGLE_RESOLUTION_DEG,
    phi_resolution: float | None = None,
    memory_budget_gb: float = DEFAULT_MEMORY_BUDGET_GB,
    refine: int = DEFAULT_REFINE_LEVELS,
    max_boxes: int = DEFAULT_MAX_BOXES,
    label: bool = True,
) -> LoopCheckResult:
    """Certified verdicts for the four-bar ``loop`` around the fingers of ``hand`` at ``d`` (mm).

    Parameters
    ----------
    loop : FourBarLoop
        Link length and half thickness, mm.
    hand : Hand
        The disc fingers (rigid and soft radii, mm); the loop must surround all of them.
    d : float
        The hand parameter ``d_mn``, mm.
    resolution : float
        Cell size in x and y, mm.
    angle_resolution : float
        Cell size in theta, degrees (and in phi unless ``phi_resolution`` is given).
    phi_resolution : float, optional
        Cell size in the joint angle phi, degrees.
    memory_budget_gb : float
        Refuse grids above this many GB.
    refine : int
        Levels of splitting undecided cells (each halves the cells in all four axes).
    max_boxes : int
        Largest number of boxes of one refinement level.
    label : bool
        Label the possibly-caged cells into components (informative; not needed by the verdicts).

    Returns
    -------
    LoopCheckResult
    """
    start = time.perf_counter()
    d = float(d)
    if not math.isfinite(d):
        raise ValueError(f"the hand parameter d must be finite (mm), got {d!r}")
    if not (isinstance(refine, int) and refine >= 0):
        raise ValueError(f"refine must be an integer >= 0 (levels), got {refine!r}")
    geo = _Geometry(loop, *finger_arrays(hand.centres(d), hand.rigid_radii, hand.soft_radii))
    verdict: dict = {}
    reasons: dict = {}
    witnesses: dict[str, Any] = {"rigid_caging": None, "soft_free": None}
    window = loops.loop_window(loop, geo.centres, geo.r_rigid)
    if window is None:
        verdict["rigid_caging"] = REFUTED
        reasons["rigid_caging"] = (
            f"no configuration surrounds the fingers without touching them: a finger centre "
            f"must lie within a - t - r_rigid of the loop's centre, and those discs do not "
            f"meet at d = {d:g} mm"
        )
        verdict["soft_deformation"] = PROVEN
        reasons["soft_deformation"] = "vacuously: no surrounding configuration avoids even the rigid fingers"
        _decide_grasp(verdict, reasons)
        return LoopCheckResult(
            d,
            None,
            verdict,
            reasons,
            witnesses,
            {"grid": 0},
            {},
            time.perf_counter() - start,
            np.zeros((0, 0, 0, 0), dtype=np.int8),
        )
    grid = loops.make_loop_grid(
        window,
        cell_mm=resolution,
        cell_deg=angle_resolution,
        cell_phi_deg=phi_resolution,
        memory_budget_gb=memory_budget_gb,
    )
    code = loops.classify_loop(loop, geo.centres, geo.r_rigid, geo.r_soft, grid)
    idx, codes = loops.relevant_cells(code)
    rigid, soft, surround = loops.rigid_class(codes), loops.soft_class(codes), loops.surround_class(codes)
    soft_open = soft != BLOCKED
    n_relevant, n_soft_open = len(codes), int(np.count_nonzero(soft_open))
    cells: dict[str, int | dict] = {
        "grid": grid.n_cells,
        "possibly_caged": n_relevant,
        "surely_caged": int(np.count_nonzero((rigid == FREE) & (surround == loops.SURE))),
        "possibly_soft_free": n_soft_open,
        "surely_soft_free": int(np.count_nonzero((soft == FREE) & (surround == loops.SURE))),
    }
    half = np.array([grid.cell_mm, grid.cell_mm, grid.cell_theta_deg, grid.cell_phi_deg]) / 2
    best = _best(geo, grid, code) if n_relevant else {0: (-math.inf, None), 1: (-math.inf, None)}

    # Rigid-part caging: a witness, or every possibly surrounding cell blocked.
    w = _find_witness(geo, best[0], 0, half)
    refined = {}
    if w is None and n_relevant:
        remaining, w, n_boxes, fine = _refine(geo, _cell_boxes(grid, idx), half, 0, levels=refine, max_boxes=max_boxes)
        refined["rigid_caging"] = {
            "boxes": n_boxes,
            "undecided": remaining if w is None else None,
            "finest_half_mm": float(fine[0]),
            "finest_half_deg": float(fine[2]),
        }
        if w is None and remaining == 0:
            n_relevant = 0
    if w is not None:
        witnesses["rigid_caging"] = geo.witness(w)
        verdict["rigid_caging"] = PROVEN
        reasons["rigid_caging"] = (
            f"the loop surrounds both fingers at {_fmt(witnesses['rigid_caging'])} with rigid clearance "
            f"{witnesses['rigid_caging']['rigid_clearance_mm']:.4f} mm: caged by topology"
        )
    elif n_relevant == 0:
        verdict["rigid_caging"] = REFUTED
        reasons["rigid_caging"] = "every cell where the loop may surround both fingers is rigid-blocked"
    else:
        verdict["rigid_caging"] = UNKNOWN
        reasons["rigid_caging"] = "possibly surrounding rigid-free cells remain undecided: refine"

    # Soft-part deformation: every possibly surrounding rigid-free cell soft-blocked, or a soft-free witness.
    w = _find_witness(geo, best[1], 1, half) if n_soft_open and verdict["rigid_caging"] != REFUTED else None
    if w is None and n_soft_open and verdict["rigid_caging"] != REFUTED:
        remaining, w, n_boxes, fine = _refine(
            geo, _cell_boxes(grid, idx[soft_open]), half, 1, levels=refine, max_boxes=max_boxes
        )
        refined["soft_deformation"] = {
            "boxes": n_boxes,
            "undecided": remaining if w is None else None,
            "finest_half_mm": float(fine[0]),
            "finest_half_deg": float(fine[2]),
        }
        if w is None and remaining == 0:
            n_soft_open = 0
    if verdict["rigid_caging"] == REFUTED:
        n_soft_open = 0
    if w is not None:
        witnesses["soft_free"] = geo.witness(w)
        if verdict["rigid_caging"] != PROVEN:  # soft-free implies rigid-free (r_soft >= r_rigid)
            witnesses["rigid_caging"] = witnesses["soft_free"]
            verdict["rigid_caging"] = PROVEN
            reasons["rigid_caging"] = (
                f"the loop surrounds both fingers at {_fmt(witnesses['soft_free'])} free even of the soft "
                "layers: caged by topology"
            )
        verdict["soft_deformation"] = REFUTED
        reasons["soft_deformation"] = (
            f"the loop surrounds both fingers at {_fmt(witnesses['soft_free'])} with soft clearance "
            f"{witnesses['soft_free']['soft_clearance_mm']:.4f} mm: it sits undeformed"
        )
    elif n_soft_open == 0:
        verdict["soft_deformation"] = PROVEN
        reasons["soft_deformation"] = (
            "every cell where the loop may surround both fingers free of the rigid ones "
            "is soft-blocked" + (" (vacuously: there is none)" if verdict["rigid_caging"] == REFUTED else "")
        )
    else:
        verdict["soft_deformation"] = UNKNOWN
        reasons["soft_deformation"] = "possibly soft-free surrounding cells remain undecided: refine"
    _decide_grasp(verdict, reasons)
    cells["refined"] = refined
    components = _components(idx, codes, grid) if label and n_relevant else {}
    return LoopCheckResult(d, grid, verdict, reasons, witnesses, cells, components, time.perf_counter() - start, code)


def _find_witness(geo: _Geometry, best, column: int, half: np.ndarray):
    """A local search of the largest clearance from the best cell centre, else that centre, else None."""
    value, config = best
    if config is None:
        return None
    polished = geo.optimise(config, column, half)  # the locally most caged (resp. soft-free) configuration
    if polished is not None:
        return polished
    return config if value >= WITNESS_CLEARANCE_MM and geo.is_witness(config, column) else None


def _components(idx: np.ndarray, codes: np.ndarray, grid: LoopGrid) -> dict:
    """Components of the possibly-caged cells (full connectivity, theta periodic), the ten largest."""
    comps = label_loop_cells(idx, grid.ntheta)
    sizes = comps.sizes()
    caged = (loops.rigid_class(codes) == FREE) & (loops.surround_class(codes) == loops.SURE)
    has_caged = np.bincount(comps.labels[caged], minlength=comps.count + 1)
    has_soft = np.bincount(comps.labels[loops.soft_class(codes) != BLOCKED], minlength=comps.count + 1)
    order = np.argsort(-sizes[1:], kind="stable")[:10] + 1
    return {
        "count": comps.count,
        "largest": [
            {
                "cells": int(sizes[n]),
                "surely_caged_cells": int(has_caged[n]),
                "possibly_soft_free_cells": int(has_soft[n]),
            }
            for n in order
        ],
    }


def _fmt(w: dict) -> str:
    return f"(x {w['x_mm']:.3f} mm, y {w['y_mm']:.3f} mm, theta {w['theta_deg']:.3f} deg, phi {w['phi_deg']:.3f} deg)"


def loop_from_scenario(scenario) -> FourBarLoop:
    """The :class:`~cspace.loops.FourBarLoop` of a scenario's ``[object]`` (``shape = "four_bar"``, mm)."""
    from verify.scenario import ScenarioError

    spec = dict(scenario.object_spec)
    where = f"{scenario.source} [object]"
    unknown = set(spec) - {"shape", "a", "t"}
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: ['a', 'shape', 't']")
    for key in ("a", "t"):
        if key not in spec:
            raise ScenarioError(f"{where}: missing key {key!r}")
    try:
        return FourBarLoop(spec["a"], spec["t"])
    except ValueError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def check_loop_scenario(
    scenario,
    d: float,
    *,
    resolution: float | None = None,
    angle_resolution: float | None = None,
    memory_budget_gb: float | None = None,
    **options,
) -> LoopCheckResult:
    """Run :func:`check_loop` on a four-bar scenario at ``d`` (mm); cells default to its ``[grid]`` table."""
    g = scenario.grid
    return check_loop(
        loop_from_scenario(scenario),
        scenario.hand(),
        d,
        resolution=g.get("resolution", DEFAULT_LOOP_RESOLUTION_MM) if resolution is None else resolution,
        angle_resolution=(
            g.get("angle_resolution", DEFAULT_LOOP_ANGLE_RESOLUTION_DEG)
            if angle_resolution is None
            else angle_resolution
        ),
        memory_budget_gb=(
            g.get("memory_budget_gb", DEFAULT_MEMORY_BUDGET_GB) if memory_budget_gb is None else memory_budget_gb
        ),
        **options,
    )
