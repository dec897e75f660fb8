"""The Python API: check and sweep an object given as shapely geometry, with the CLI's result objects.

>>> from shapely.geometry import box
>>> from cspace.hands import two_finger_hand
>>> from verify import check
>>> r = check(box(-10, -5, 10, 5), 1.0, two_finger_hand(3.0), d=30.0, resolution=1.0, angle_resolution=3.0)
>>> str(r.verdict["rigid_caging"])
'refuted'

Both functions build a :class:`~verify.scenario.Scenario` with
:meth:`~verify.scenario.Scenario.from_geometry` (validated like a file; save it with
``to_toml``) and run the verifier the command line runs. Lengths mm, angles degrees.
"""

from __future__ import annotations

from verify.interface import verifier_for
from verify.scenario import Scenario
from verify.verdicts import Budget, CheckResult

__all__ = ["check", "sweep"]


def _scenario(rigid, soft, hand, pose, polygonization_error_mm, parameter, name):
    if isinstance(rigid, Scenario):
        return rigid
    return Scenario.from_geometry(
        rigid, soft, hand, pose=pose, polygonization_error_mm=polygonization_error_mm, parameter=parameter, name=name
    )


def check(
    rigid,
    soft=None,
    hand=None,
    *,
    d: float | None = None,
    pose=(0.0, 0.0, 0.0),
    resolution: float | None = None,
    angle_resolution: float | None = None,
    polygonization_error_mm: float = 0.0,
    parameter: str | None = None,
    name: str = "object",
    budget: Budget | None = None,
) -> CheckResult:
    """Certified verdicts of an object in a hand at one setting, as ``caging-verify check`` prints them.

    Parameters
    ----------
    rigid : Polygon, MultiPolygon or Scenario
        The rigid part at the reference pose, mm; or a whole scenario (``soft`` and ``hand`` then unused).
    soft : Polygon, MultiPolygon or float, optional
        The whole undeformed object (mm), or a soft layer's thickness around the rigid part (mm).
    hand : Hand or sequence of Finger
        The disc fingers (:mod:`cspace.hands`), e.g. ``two_finger_hand(r_rigid)``.
    d : float, keyword-only
        The hand setting (d_mn, r_d, a swept radius, ...), mm; may be left out for a fixed hand.
    pose : tuple of float, keyword-only
        ``q_obj = (x mm, y mm, theta degrees)``.
    resolution, angle_resolution : float, optional, keyword-only
        Cell sizes, mm and degrees (default 0.5 and 0.5).
    polygonization_error_mm : float, keyword-only
        How far the polygons may be from the outline they stand for, mm.
    parameter, name : str, optional, keyword-only
        Names used in the result.
    budget : Budget, optional, keyword-only
        Memory and refinement limits.

    Returns
    -------
    CheckResult
        ``verdict``, ``reasons``, ``witnesses``...; ``to_json()`` gives the text of ``check --json``.
    """
    scenario = _scenario(rigid, soft, hand, pose, polygonization_error_mm, parameter, name)
    verifier = verifier_for(scenario, resolution=resolution, angle_resolution=angle_resolution, budget=budget)
    if d is None:
        d = scenario.fixed_setting
        if d is None:
            raise ValueError(f"give d: the hand moves with {scenario.parameter} (mm)")
    return verifier.check(d)


def sweep(
    rigid,
    soft=None,
    hand=None,
    *,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
    pose=(0.0, 0.0, 0.0),
    resolution: float | None = None,
    angle_resolution: float | None = None,
    tolerance: float = 0.1,
    time_limit: float = 120.0,
    polygonization_error_mm: float = 0.0,
    parameter: str | None = None,
    name: str = "object",
    budget: Budget | None = None,
    progress: bool | None = None,
):
    """Verdicts over a range of the hand setting and the bracket of every change, as ``caging-verify sweep``.

    Parameters
    ----------
    rigid, soft, hand, pose, polygonization_error_mm, parameter, name, budget
        As :func:`check`.
    start, stop, step : float, keyword-only
        The settings ``start, start + step, ..., stop``, mm (a Scenario's ``[sweep]`` when not given).
    resolution, angle_resolution : float, optional, keyword-only
        Cell sizes of the rows, mm and degrees; bisection refines them.
    tolerance : float, keyword-only
        Bisect each bracket to this width, mm.
    time_limit : float, keyword-only
        Stop bisecting this long after the rows (and covering the ranges this long after that), s.
    progress : bool, optional, keyword-only
        Progress bars on stderr; default when stderr is a terminal (False: none).

    Returns
    -------
    SweepResult
        ``rows``, ``critical`` (brackets), the closed-form comparison; ``to_json()`` gives ``sweep --json``.
    """
    from verify.sweeps import run_sweep, scenario_sweep_values

    scenario = _scenario(rigid, soft, hand, pose, polygonization_error_mm, parameter, name)
    if scenario.fixed_setting is not None:
        raise ValueError("the hand is fixed: nothing to sweep (use check)")
    verifier = verifier_for(
        scenario, for_sweep=True, resolution=resolution, angle_resolution=angle_resolution, budget=budget
    )
    values = scenario_sweep_values(scenario, start, stop, step)
    return run_sweep(verifier, values, tolerance=tolerance, time_limit=time_limit, progress=progress)
