"""The closed forms a scenario may name, as one registry: name -> where it applies, its parameters, its ranges.

Each :class:`ClosedForm` says, of a validated scenario, whether the paper's (or our) closed form
was derived for its hand and pose (:attr:`ClosedForm.applies`: None, or the reason it does not
apply), builds the closed form's parameter set from the scenario's tables (a frozen dataclass of
:mod:`conditions`), and computes its ranges (:class:`conditions.interval.ConditionRanges`). A
closed form may add columns to a design study's rows (:attr:`ClosedForm.study_columns`: which
case branch the measurements select, say). :mod:`conditions` itself reads no scenario: it is the
formulas on their parameter sets. Lengths are mm, angles degrees.

The object shapes each closed form was derived for are checked when a file is loaded
(:data:`verify.schema.CLOSED_FORMS`); the hand and the pose here.
"""

from __future__ import annotations

import importlib
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from cspace.tolerances import POSE_TOLERANCE

__all__ = ["ClosedForm", "CLOSED_FORM_REGISTRY", "closed_form_entry"]


@dataclass(frozen=True)
class ClosedForm:
    """One closed form: where it applies, its parameter set and its ranges (mm).

    Attributes
    ----------
    name : str
        The name a scenario gives (``closed_form = "cross"``).
    applies : callable
        ``applies(scenario) -> str | None``: None where the closed form was derived for the
        scenario's hand and pose, else a one-line reason.
    parameters : callable
        ``parameters(scenario)``: the parameter set of :mod:`conditions` (mm).
    conditions : str
        ``"module:function"`` of :mod:`conditions` computing the ranges from the parameter set
        (imported on first use: reading a scenario loads no closed form).
    study_columns : callable or None
        ``study_columns(parameters) -> dict``: extra columns of a design study's rows.
    """

    name: str
    applies: Callable[[Any], str | None]
    parameters: Callable[[Any], Any]
    conditions: str
    study_columns: Callable[[Any], dict] | None = None

    def ranges(self, parameters):
        """The closed-form ranges (:class:`conditions.interval.ConditionRanges`, mm) of ``parameters``."""
        module, _, function = self.conditions.partition(":")
        return getattr(importlib.import_module(module), function)(parameters)


def _angle_distance(a: float, b: float, period: float) -> float:
    d = (a - b) % period
    return min(d, period - d)


def _moves_the_opening(scenario) -> str | None:
    h = scenario.hand_spec
    if h.get("swept") is not None:
        return (
            f"the {scenario.closed_form} closed form is written in the hand opening, not in a swept finger "
            f"radius ({h['swept']})"
        )
    return None


def _two_finger(scenario) -> str | None:
    kind = scenario.hand_spec.get("type")
    if kind != "two-finger":
        return f"the {scenario.closed_form} closed form was derived for a two-finger hand, not a {kind} hand"
    return None


# ------------------------------------------------------------------------------------------- cross
def _cross_applies(scenario) -> str | None:
    """The cross (Eqs. 11-22): two rigid fingers, a soft cross, the object at x = y = 0 in opposite corners.

    The pose: theta = 45 degrees modulo 90 when ``t1 = t2``; in general ``+-atan2(t2/2 + r, t1/2 + r)``
    modulo 180 degrees, the direction of the finger centre of Eq. 20.
    """
    why = _moves_the_opening(scenario) or _two_finger(scenario)
    if why:
        return why
    h, o = scenario.hand_spec, scenario.object_spec
    if h.get("r_soft") is not None and h["r_soft"] != h["r_rigid"]:
        return "the cross closed form was derived for rigid fingers (no r_soft > r_rigid)"
    if scenario.soft_spec.get("shape") != "cross":
        return 'the cross closed form needs a soft cross ([soft] shape = "cross" with W3, W4, t3, t4)'
    x, y, theta = scenario.pose
    if abs(x) > POSE_TOLERANCE or abs(y) > POSE_TOLERANCE:
        return f"the cross closed form was derived for the pose x = y = 0 mm, got x = {x:g}, y = {y:g} mm"
    corner = math.degrees(math.atan2(o["t2"] / 2 + h["r_rigid"], o["t1"] / 2 + h["r_rigid"]))
    if not any(_angle_distance(theta, s * corner, 180.0) <= POSE_TOLERANCE for s in (1, -1)):
        return (
            f"the cross closed form was derived for the fingers in opposite concave corners, theta = "
            f"+-{corner:g} degrees modulo 180 (45 modulo 90 when t1 = t2), got theta = {theta:g} degrees"
        )
    return None


def _cross_parameters(scenario):
    from conditions.cross import CrossParameters

    o, h, s = scenario.object_spec, scenario.hand_spec, scenario.soft_spec
    return CrossParameters(
        r=h["r_rigid"], W1=o["W1"], W2=o["W2"], t1=o["t1"], t2=o["t2"], W3=s["W3"], W4=s["W4"], t3=s["t3"], t4=s["t4"]
    )


def _cross_study_columns(p) -> dict:
    """Which case branch of Eqs. 11-17 the measurements select, and the terms of the closed region's bound."""
    from conditions.cross import closed_region_bound, closed_region_case, soft_deformation_case

    _, _, terms = closed_region_bound(p)
    return {
        "cf_closed_region_case": closed_region_case(p),
        "cf_soft_case": soft_deformation_case(p),
        "cf_terms": json.dumps({k: round(v, 6) for k, v in terms.items()}),
    }


# ------------------------------------------------------------------------------- loops around two fingers
def _loop_applies(scenario) -> str | None:
    """The four-bar (Eqs. 23-25) and the strap (ours): two fingers with a soft layer."""
    why = _moves_the_opening(scenario) or _two_finger(scenario)
    if why:
        return why
    if scenario.hand_spec.get("r_soft") is None:
        return f"the {scenario.closed_form} closed form needs fingers with a soft layer: give r_soft (mm) in [hand]"
    return None


def _four_bar_parameters(scenario):
    from conditions.four_bar import FourBarParameters

    o, h = scenario.object_spec, scenario.hand_spec
    return FourBarParameters(a=o["a"], t=o["t"], r_rigid=h["r_rigid"], r_soft=h["r_soft"])


def _strap_parameters(scenario):
    from conditions.strap import StrapParameters

    o, h = scenario.object_spec, scenario.hand_spec
    return StrapParameters(l=o["l"], t=o["t"], r_rigid=h["r_rigid"], r_soft=h["r_soft"])


# ------------------------------------------------------------------------------------ bodies on a string
def _string_applies(scenario) -> str | None:
    """Bodies on a string (Eqs. 26-40 for cuboids; ours for cylinders and spheres): a parallel gripper."""
    why = _moves_the_opening(scenario)
    if why:
        return why
    kind = scenario.hand_spec.get("type")
    if kind != "parallel-gripper":
        return f"the {scenario.closed_form} closed form was derived for a parallel gripper, not a {kind} hand"
    return None


def _gripper(scenario) -> dict:
    h = scenario.hand_spec
    return {"L": h["L"], "T": h["T"], "soft_offset": h.get("soft_offset", 0.0), "r_rigid": h.get("r_rigid", 7.0)}


def _cuboid_parameters(scenario):
    from conditions.string_bodies import CuboidStringParameters

    o = scenario.object_spec
    return CuboidStringParameters(a=o["a"], b=o["b"], c=o["c"], r_string=o["r_string"], **_gripper(scenario))


def _cylinder_parameters(scenario):
    from conditions.round_bodies import CylinderStringParameters

    o = scenario.object_spec
    return CylinderStringParameters(D=o["D"], length=o["length"], r_string=o["r_string"], **_gripper(scenario))


def _sphere_parameters(scenario):
    from conditions.round_bodies import SphereStringParameters

    o = scenario.object_spec
    return SphereStringParameters(D=o["D"], r_string=o["r_string"], **_gripper(scenario))


#: Every closed form a scenario may name.
CLOSED_FORM_REGISTRY = {
    "cross": ClosedForm(
        "cross", _cross_applies, _cross_parameters, "conditions.cross:cross_conditions", _cross_study_columns
    ),
    "four-bar": ClosedForm("four-bar", _loop_applies, _four_bar_parameters, "conditions.four_bar:four_bar_conditions"),
    "strap": ClosedForm("strap", _loop_applies, _strap_parameters, "conditions.strap:strap_conditions"),
    "cuboids": ClosedForm(
        "cuboids", _string_applies, _cuboid_parameters, "conditions.string_bodies:cuboid_string_conditions"
    ),
    "cylinders": ClosedForm(
        "cylinders", _string_applies, _cylinder_parameters, "conditions.round_bodies:round_body_conditions"
    ),
    "spheres": ClosedForm(
        "spheres", _string_applies, _sphere_parameters, "conditions.round_bodies:round_body_conditions"
    ),
}


def closed_form_entry(name: str) -> ClosedForm:
    """The registered closed form ``name`` (a ValueError naming the known ones otherwise)."""
    entry = CLOSED_FORM_REGISTRY.get(name)
    if entry is None:
        raise ValueError(f"no closed form {name!r}; known: {', '.join(CLOSED_FORM_REGISTRY)}")
    return entry
