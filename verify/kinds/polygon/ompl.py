"""An independent escape search with OMPL (the optional extra ``[ompl]``): a second opinion on every cage.

OMPL (the Open Motion Planning Library) searches a path in SE(2), its own
space with theta periodic over a whole turn (no symmetry is used), from q_obj
to a configuration beyond the verifier's window (``Q_dist``: there the object
touches no finger). A state is valid when the exact clearance of the rigid part
against the rigid fingers (:func:`cspace.clearance.clearance`) exceeds the
polygonization error. OMPL checks motions at a finite resolution, so a path it
returns is re-checked exactly (:func:`recheck_path`): each segment is split until
the clearance at its ends covers its length (the clearance changes by at most
``hypot(dx, dy) + R |dtheta|``), which proves the segment free. A re-checked path
is an escape; a contradiction with a proven cage would be a bug of one side.

The core never needs OMPL; :func:`ompl_available` says whether it is installed.
Lengths mm, angles degrees (OMPL's yaw is radians inside this module only).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from cspace.clearance import clearance_function
from cspace.grid import make_grid
from cspace.tolerances import FLOAT_ALLOWANCE_MM, OMPL_GOAL_TOLERANCE

__all__ = ["PLANNERS", "OmplEscape", "ompl_available", "search_escape", "recheck_path", "state_validity"]

#: OMPL planners that accept a goal state, by name.
PLANNERS = ("RRTConnect", "RRT", "KPIECE1", "BKPIECE1", "PRM")
#: Spacing of the states at which OMPL checks a motion, in OMPL's SE(2) distance (mm and radians).
MOTION_STEP_MM = 0.5
#: Most subdivisions of one path segment in the exact re-check.
MAX_SPLITS = 1 << 16


def ompl_available() -> bool:
    """Whether the ``ompl`` Python package imports here."""
    try:
        import ompl.base  # noqa: F401
        import ompl.geometric  # noqa: F401
    except ImportError:
        return False
    return True


def _require_ompl():
    if not ompl_available():
        raise ValueError(
            "OMPL is not installed: install the optional extra, pip install '.[ompl]' in the caging-verifier "
            "source folder"
        )
    from ompl import base, geometric, util

    util.setLogLevel(util.LogLevel.LOG_NONE)
    return base, geometric


@dataclass
class OmplEscape:
    """What OMPL found at one setting (mm, degrees, s).

    Attributes
    ----------
    d : float
    found : bool
        OMPL returned an exact solution within the time limit.
    certified : bool
        The path passed the exact re-check (:func:`recheck_path`): a proven escape.
    seconds : float
        Time OMPL took (to the solution, or the whole limit).
    path : ndarray, shape (n, 3), or None
        ``(x mm, y mm, theta deg)``, theta unwrapped.
    min_clearance_mm : float or None
        Least exact clearance at the re-check's points.
    planner : str
    time_limit : float
    """

    d: float
    found: bool
    certified: bool
    seconds: float
    path: np.ndarray | None
    min_clearance_mm: float | None
    planner: str
    time_limit: float

    def to_dict(self) -> dict:
        """JSON form."""
        return {
            "d": self.d,
            "unit": "mm",
            "angle_unit": "deg",
            "planner": self.planner,
            "time_limit_s": self.time_limit,
            "found": self.found,
            "certified": self.certified,
            "seconds": round(self.seconds, 4),
            "min_clearance_mm": self.min_clearance_mm,
            "path": None if self.path is None else [[float(v) for v in p] for p in self.path],
        }

    def text(self) -> str:
        """One or two lines for the terminal."""
        if not self.found:
            return (
                f"OMPL ({self.planner}) found no escape at d = {self.d:g} mm within {self.time_limit:g} s "
                "(not a proof of a cage)"
            )
        assert self.path is not None  # a found escape has its path
        verdict = "re-checked exactly: a proven escape" if self.certified else "NOT confirmed by the exact re-check"
        return (
            f"OMPL ({self.planner}) found an escape at d = {self.d:g} mm in {self.seconds:.3f} s, "
            f"{len(self.path)} states; {verdict} (least clearance {self.min_clearance_mm:.4f} mm)"
        )


def state_validity(obj, hand, d: float):
    """OMPL's validity function at ``d`` (mm): the exact rigid clearance beyond the polygonization error."""
    measure = clearance_function(obj.rigid, hand.centres(d), hand.rigid_radii, polygons=hand.rigid_polygons(d))
    margin = obj.polygonization_error + FLOAT_ALLOWANCE_MM

    def valid(x: float, y: float, theta_deg: float) -> bool:
        return float(measure((x, y, theta_deg))[0]) >= margin

    return valid


def recheck_path(obj, hand, d: float, path) -> tuple[bool, float]:
    """Whether the polyline ``path`` (``(n, 3)``: mm, mm, degrees) is free throughout, proven exactly.

    Returns ``(free, least clearance at the points checked, mm)``.
    """
    path = np.asarray(path, dtype=float)
    measure = clearance_function(obj.rigid, hand.centres(d), hand.rigid_radii, polygons=hand.rigid_polygons(d))
    err = obj.polygonization_error + FLOAT_ALLOWANCE_MM
    R = obj.radius
    least = math.inf
    for a, b in zip(path[:-1], path[1:], strict=True):
        pending = [(a, b)]
        splits = 0
        while pending:
            p, q = pending.pop()
            c = measure([p, q]) - err
            least = min(least, float(c.min()) + err)
            if c.min() < 0:
                return False, least
            length = math.hypot(q[0] - p[0], q[1] - p[1]) + R * math.radians(abs(q[2] - p[2]))
            if c[0] + c[1] > length:
                continue
            splits += 1
            if splits > MAX_SPLITS:
                return False, least
            m = 0.5 * (p + q)
            pending += [(p, m), (m, q)]
    return True, least


def search_escape(
    obj, hand, d: float, q_obj, *, time_limit: float = 5.0, planner: str = "RRTConnect", seed: int | None = None
) -> OmplEscape:
    """Search an escape from ``q_obj`` to beyond the verifier's window with OMPL within ``time_limit`` s.

    Parameters
    ----------
    obj : ObjectModel
    hand : Hand
    d : float
        The hand parameter, mm.
    q_obj : tuple of float
        ``(x mm, y mm, theta deg)``.
    time_limit : float
        Seconds OMPL may plan.
    planner : str
        One of :data:`PLANNERS`.
    seed : int, optional
        OMPL's random seed (reproducible runs).
    """
    if planner not in PLANNERS:
        raise ValueError(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    if not (math.isfinite(time_limit) and time_limit > 0):
        raise ValueError(f"time limit must be a finite number > 0 (s), got {time_limit!r}")
    ob, og = _require_ompl()
    if seed is not None:
        from ompl import util

        util.RNG.setSeed(int(seed))
    centres = hand.centres(d)
    grid = make_grid(
        centres,
        hand.rigid_radii,
        obj.radius,
        q_obj[:2],
        cell_mm=1.0,
        cell_deg=10.0,
        memory_budget_gb=64.0,
        finger_boxes=hand.boxes(d),
    )
    x0, y0 = grid.x_lo, grid.y_lo
    x1, y1 = x0 + grid.nx * grid.cell_mm, y0 + grid.ny * grid.cell_mm
    pad = 2.0 * obj.radius
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0 - pad)
    bounds.setHigh(0, x1 + pad)
    bounds.setLow(1, y0 - pad)
    bounds.setHigh(1, y1 + pad)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    valid = state_validity(obj, hand, d)
    si.setStateValidityChecker(lambda s: valid(s.getX(), s.getY(), math.degrees(s.getYaw())))
    # OMPL checks motions at states MOTION_STEP_MM apart (of its SE(2) distance); the exact re-check follows.
    si.setStateValidityCheckingResolution(min(0.05, MOTION_STEP_MM / space.getMaximumExtent()))
    si.setup()
    start, goal = space.allocState(), space.allocState()
    start.setX(float(q_obj[0]))
    start.setY(float(q_obj[1]))
    start.setYaw(math.radians(float(q_obj[2])))
    goal.setX(x0 - pad / 2)  # beyond the window: the object touches no finger there (Q_dist)
    goal.setY(0.5 * (y0 + y1))
    goal.setYaw(0.0)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal, OMPL_GOAL_TOLERANCE)
    p = getattr(og, planner)(si)
    p.setProblemDefinition(pdef)
    p.setup()
    t = time.perf_counter()
    status = p.solve(float(time_limit))
    seconds = time.perf_counter() - t
    found = pdef.hasExactSolution() and status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    if not found:
        return OmplEscape(float(d), False, False, seconds, None, None, planner, float(time_limit))
    sol = pdef.getSolutionPath()
    pts = np.array(
        [
            (sol.getState(i).getX(), sol.getState(i).getY(), math.degrees(sol.getState(i).getYaw()))
            for i in range(sol.getStateCount())
        ]
    )
    steps = (np.diff(pts[:, 2]) + 180.0) % 360.0 - 180.0  # OMPL's SO(2) goes the short way round
    pts[1:, 2] = pts[0, 2] + np.cumsum(steps)
    ok, least = recheck_path(obj, hand, d, pts)
    return OmplEscape(float(d), True, ok, seconds, pts, least, planner, float(time_limit))
