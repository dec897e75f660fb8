"""Every tolerance and default of the project, in one module: what each bounds, and in which unit.

The first section holds the *tolerances*: the margins that keep a certified verdict or a witness
sound (floating-point allowances, coincidence and alignment tolerances). The second holds the
*defaults*: cell sizes, refinement depths and budgets a check or a sweep uses when it is given none.
:mod:`cspace`, :mod:`verify` and :mod:`conditions` import them from here; no other module defines
its own copy. Lengths are mm, angles degrees, memory GB (10^9 bytes), times seconds; a value marked
*dimensionless* is a count of cells or a relative factor.

This module imports nothing, so any module may import it first. The numba kernels
(``cspace/_*_kernels.py``) read some of these values as compile-time constants, and numba's
on-disk cache is keyed on each kernel module's own source: after changing a value read by a
kernel, clear ``cspace/__pycache__`` (or touch the kernel modules) so that the kernels are rebuilt.
"""

from __future__ import annotations

import math

__all__ = [
    # tolerances
    "FLOAT_ALLOWANCE_MM",
    "WITNESS_CLEARANCE_MM",
    "CLEARANCE_SLACK_MM",
    "SYMMETRY_TOLERANCE_MM",
    "SOFT_COVER_TOLERANCE_MM",
    "POSE_TOLERANCE",
    "HEIGHT_ALLOWANCE_MM",
    "CLOSURE_MARGIN",
    "CLOSURE_MIN_NORM",
    "LENGTH_TOLERANCE",
    "STADIUM_RADIUS_NUDGE",
    "CELL_COUNT_SLACK",
    "THETA_ALIGNMENT",
    "CELL_ALIGNMENT",
    "LOOP_WINDOW_SLACK",
    "OUTLINE_JOIN_TOLERANCE",
    "OMPL_GOAL_TOLERANCE",
    # defaults
    "DEFAULT_MEMORY_BUDGET_GB",
    "DEFAULT_RESOLUTION_MM",
    "DEFAULT_ANGLE_RESOLUTION_DEG",
    "DEFAULT_LOOP_RESOLUTION_MM",
    "DEFAULT_LOOP_ANGLE_RESOLUTION_DEG",
    "DEFAULT_STRING_RESOLUTION_MM",
    "DEFAULT_STRING_ANGLE_RESOLUTION_DEG",
    "DEFAULT_MAX_LEVEL",
    "DEFAULT_MAX_LEAVES",
    "DEFAULT_REFINE_SECONDS",
    "DEFAULT_MAX_ROUNDS",
    "DEFAULT_REFINE_SLACK",
    "DEFAULT_REFINE_LEVELS",
    "DEFAULT_MAX_BOXES",
    "DEFAULT_DEPTH",
    "DEFAULT_BUDGET_CELLS",
    "MAX_BUDGET_CELLS",
    "DEFAULT_BUDGET_LEVELS",
    "DEFAULT_BUDGET_SECONDS",
    "DEFAULT_BUDGET_BOXES",
    "SEARCH_SECONDS",
    "DEFAULT_TOLERANCE_MM",
    "EXACT_TOLERANCE_MM",
]

# ===================================================================================================
# Tolerances: margins that keep a certified verdict or a witness sound
# ===================================================================================================

#: mm. Added to every certified bound of a cell or box (the polygon's clearance, the jaws' margin,
#: the four-bar loop's and the n-link loops' distance bounds) to cover the floating-point rounding
#: of the kernels: a cell is FREE / BLOCKED only when its centre value clears the bound by more.
FLOAT_ALLOWANCE_MM = 1e-7

#: mm. The least exact clearance of a witness configuration (a loop that surrounds the fingers
#: without touching them, an n-link loop closed around them): rounding cannot make it touch.
WITNESS_CLEARANCE_MM = FLOAT_ALLOWANCE_MM

#: mm. How far an exact clearance at one configuration must exceed a bound, beyond the
#: polygonization error, to prove the configuration free of it (the finger margin's check of
#: q_obj, the pose tolerance's free ball about q_obj): covers the rounding of the exact clearance.
CLEARANCE_SLACK_MM = 1e-6

#: mm. Largest distance between a geometry and its turned copy for the two to count as the same
#: (rotational symmetry); a check whose grid uses the symmetry's period adds it to its error bound.
#: 0.5 micrometre: a hexagon written with 4-decimal coordinates (rounded by 0.05 um) keeps its 6 folds.
SYMMETRY_TOLERANCE_MM = 5e-4

#: mm. The soft part of an object must cover its rigid part within this distance.
SOFT_COVER_TOLERANCE_MM = 1e-9

#: mm in x and y, degrees in theta. A scenario's pose matches the pose a closed form is derived at
#: when it lies within this of it.
POSE_TOLERANCE = 1e-6

#: mm. Widens the bounds of the centre-of-mass heights of the escape energy for floating-point
#: rounding (lower bounds are lowered, upper bounds raised by it).
HEIGHT_ALLOWANCE_MM = 1e-9

#: Dimensionless. Slack of the n-link loops' closure rules (``|S| = 1``, :mod:`cspace.nbar`): a box is
#: removed only when a closure bound misses 1 by more than this.
CLOSURE_MARGIN = 1e-12

#: Dimensionless. A witness n-link loop is closed by a circle only when ``|S'|`` (the sum of the unit
#: directions of all links but the last two) is above this (and at most 2).
CLOSURE_MIN_NORM = 1e-12

#: Dimensionless, times ``max(1, a)`` mm. A witness n-link loop's link lengths must equal ``a``
#: within this relative tolerance.
LENGTH_TOLERANCE = 1e-9

#: Dimensionless. The smallest stadium of :func:`cspace.nbar.stadium_loop` has its radius raised by
#: this relative factor, so that its chords stay clear of the discs despite rounding.
STADIUM_RADIUS_NUDGE = 1e-12

#: Dimensionless (cells). Subtracted before rounding a window's length in cells up: a window that is
#: a whole number of cells up to rounding gets no extra cell (the polygon's theta axis, the four-bar
#: loop's four axes).
CELL_COUNT_SLACK = 1e-9

#: Dimensionless, relative to the theta cell (or to ``max(1, theta)`` degrees). Two theta origins
#: closer than this are the same: a pose angle that is a multiple of the theta cell shifts no cell
#: (:func:`cspace.grid.make_grid`), and two refinements' grids are aligned in theta
#: (:meth:`cspace.refine.SplitCells.on`).
THETA_ALIGNMENT = 1e-9

#: Dimensionless (cells). Two grids' windows are shifted by a whole number of cells when the shift
#: is within this of an integer (:meth:`cspace.refine.SplitCells.on`).
CELL_ALIGNMENT = 1e-6

#: Dimensionless, times ``1 + r`` mm (``r`` the largest disc radius). The four-bar loop's window: a
#: crossing point of two discs counts as inside a third within this, and the window is widened by it.
LOOP_WINDOW_SLACK = 1e-9

#: Dimensionless, times a drawing's size (at least 1 drawing unit). The LINE and ARC pieces of a DXF
#: outline are joined into rings where their ends lie within this of each other.
OUTLINE_JOIN_TOLERANCE = 1e-6

#: OMPL's goal threshold (its state space's distance: mm and radians) of an escape search's goal.
OMPL_GOAL_TOLERANCE = 1e-6

# ===================================================================================================
# Defaults: what a check, a refinement or a sweep uses when it is given none
# ===================================================================================================

#: GB. The largest grid (or refinement's arrays) a check may allocate; larger ones are refused with
#: :class:`cspace.grid.GridTooLargeError`.
DEFAULT_MEMORY_BUDGET_GB = 4.0

#: mm. The polygons' cell size in x and y.
DEFAULT_RESOLUTION_MM = 0.5
#: Degrees. The polygons' cell size in theta.
DEFAULT_ANGLE_RESOLUTION_DEG = 0.5

#: mm. The four-bar loop's cell size in x and y.
DEFAULT_LOOP_RESOLUTION_MM = 1.0
#: Degrees. The four-bar loop's cell size in theta and in its joint angle phi.
DEFAULT_LOOP_ANGLE_RESOLUTION_DEG = 1.0

#: mm. The bodies on a string: the size of a box of poses in x and y.
DEFAULT_STRING_RESOLUTION_MM = 1.0
#: Degrees. The bodies on a string: the size of a box of poses in angle.
DEFAULT_STRING_ANGLE_RESOLUTION_DEG = 2.0

#: Dimensionless. The polygons' adaptive refinement: most halvings of a grid cell (1 mm -> 1/64 mm,
#: 1 degree -> 1/64 degree).
DEFAULT_MAX_LEVEL = 6
#: Dimensionless. The polygons' adaptive refinement: most cells created by splitting.
DEFAULT_MAX_LEAVES = 4_000_000
#: Seconds. The polygons' adaptive refinement: wall-time limit of one refinement.
DEFAULT_REFINE_SECONDS = 60.0
#: Dimensionless. The polygons' adaptive refinement: most rounds of search and splitting.
DEFAULT_MAX_ROUNDS = 400
#: Dimensionless. The polygons' adaptive refinement: the MIXED cells of every chain with at most this
#: many more MIXED cells than the cheapest are split.
DEFAULT_REFINE_SLACK = 0

#: Dimensionless. The four-bar loop: levels of splitting undecided cells (each halves all four axes).
DEFAULT_REFINE_LEVELS = 3
#: Dimensionless. The four-bar loop: most boxes of one refinement level.
DEFAULT_MAX_BOXES = 4_000_000

#: Dimensionless. The bodies on a string: halvings of an undecided box of poses in a check.
DEFAULT_DEPTH = 12

#: Dimensionless. A verifier's budget (:class:`verify.verdicts.Budget`): cells (or boxes) a
#: refinement may split or visit per settled verdict.
DEFAULT_BUDGET_CELLS = 200_000
#: Dimensionless. The most cells a raised budget (``--max-refine``) lets a refinement split.
MAX_BUDGET_CELLS = 50_000_000
#: Dimensionless. A verifier's budget: halvings of a check's cell a refinement may make.
DEFAULT_BUDGET_LEVELS = 6
#: Seconds. A verifier's budget: wall time of one check or refinement (``inf``: the kind's own default).
DEFAULT_BUDGET_SECONDS = math.inf
#: Dimensionless. A verifier's budget: boxes a branch-and-bound search (loops of n links) may examine.
DEFAULT_BUDGET_BOXES = 50_000_000

#: Seconds. The n-link loops: wall time of each branch-and-bound search of a check (a settle gets
#: three times as long).
SEARCH_SECONDS = 20.0

#: mm. A sweep bisects each bracket down to this width.
DEFAULT_TOLERANCE_MM = 0.1
#: mm. A sweep bisects a bracket of a verdict that its kind decides exactly (no grid) down to this width.
EXACT_TOLERANCE_MM = 1e-3
