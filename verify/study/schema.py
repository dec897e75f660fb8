"""The study file's schema: strict pydantic models, axis expressions, and one-line errors.

A study file (TOML; format in ``docs/studies.md``) names a base scenario and
parameter axes; its points are every combination of the axes' values. Each
point sets keys of the base scenario (``"object.t1"``, ``"soft.W3"``,
``"hand.r_rigid"``, ``"pose.theta"``, ...) to numbers or to arithmetic
expressions of the axes, and computes either a sweep (critical brackets and
the closed-form comparison) or one check. Lengths are mm and angles degrees.

Validated here, in one place, with the same library and the same message style
as scenario files (:mod:`verify.schema`): ``"<file> [table]: key: what is wrong,
what is allowed"``. Each point's scenario is validated by :mod:`verify.schema`
itself, in :mod:`verify.study`.

This module imports no verifier: only pydantic and the standard library.
"""

from __future__ import annotations

import ast
import difflib
import math
import operator
import re
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, model_validator

from verify.schema import ScenarioError

__all__ = ["StudyError", "StudyModel", "validate_study", "evaluate", "MAX_POINTS", "SETTABLE_TABLES"]

#: Most points of one study.
MAX_POINTS = 100_000
#: Most values of one axis.
MAX_AXIS_VALUES = 10_000
#: Scenario tables whose keys a study may set.
SETTABLE_TABLES = ("object", "soft", "hand", "pose", "grid")
_KEY = re.compile(r"^(object|soft|hand|pose|grid)\.[A-Za-z_][A-Za-z0-9_]*$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_FUNCTIONS = {"min": min, "max": max, "sqrt": math.sqrt, "abs": abs}
_CONFIG = ConfigDict(strict=True, extra="forbid", frozen=True)
_OPERATORS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}


class StudyError(ScenarioError):
    """A study file, or a study's results directory, that cannot be used; the message is one line."""


Number = Annotated[float, Field(allow_inf_nan=False, description="a finite number (mm or degrees)")]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False, description="a finite number > 0")]


class _Table(BaseModel):
    model_config = _CONFIG


class RangeAxis(_Table):
    """Values ``from, from + step, ..., <= to`` (mm or degrees)."""

    start: Annotated[Number, Field(alias="from")]
    stop: Annotated[Number, Field(alias="to")]
    step: Positive

    @model_validator(mode="after")
    def _ordered(self):
        if self.stop < self.start:
            raise ValueError(f"'to' ({self.stop:g}) must not be below 'from' ({self.start:g})")
        if (self.stop - self.start) / self.step + 1 > MAX_AXIS_VALUES:
            raise ValueError(f"more than {MAX_AXIS_VALUES} values; use a larger step")
        return self

    def values(self) -> list[float]:
        """The axis values."""
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9)) + 1
        return [round(self.start + i * self.step, 10) for i in range(n)]


Window = Annotated[
    list[Number], Field(min_length=2, max_length=2, description="an array [below, above] of two finite numbers (mm)")
]
AxisValues = Annotated[
    list[Number],
    Field(
        min_length=1, max_length=MAX_AXIS_VALUES, description="an array of finite numbers, or a table {from, to, step}"
    ),
]


def _axis_tag(value) -> str:
    """A table is a range (its own errors are reported: 'to' below 'from', a step of 0); else a list."""
    return "range" if isinstance(value, (dict, RangeAxis)) else "values"


#: An axis: a list of values, or a range table; each validated as what it is, so its errors say why.
_Axis = Annotated[Annotated[AxisValues, Tag("values")] | Annotated[RangeAxis, Tag("range")], Discriminator(_axis_tag)]


class SweepSpec(_Table):
    """What a point of ``compute = "sweep"`` computes: rows, cells, bisection (mm, degrees, s).

    The rows lie in windows around the closed form's upper ends (of rigid-part
    caging and of the grasp: ``upper = [below, above]`` mm, relative) and its
    grasp lower end (``lower``), or from ``from`` to ``to`` (mm, absolute), in
    steps of ``step`` mm. ``brackets``: the verdicts whose changes are bisected
    (default all; e.g. ``["q_obj_free", "rigid_caging", "grasp"]``).
    """

    start: Annotated[Number | None, Field(alias="from")] = None
    stop: Annotated[Number | None, Field(alias="to")] = None
    upper: Window | None = None
    lower: Window | None = None
    step: Positive = 1.0
    resolution: Positive | None = None
    angle_resolution: Positive | None = None
    tolerance: Positive = 0.1
    time_limit: Positive = 120.0
    max_refine: Annotated[int, Field(ge=0, le=8, description="an integer from 0 to 8")] = 2
    brackets: (
        Annotated[
            list[Annotated[str, Field(min_length=1, max_length=100)]],
            Field(min_length=1, max_length=32, description="an array of verdict keys"),
        ]
        | None
    ) = None

    @model_validator(mode="after")
    def _one_way(self):
        absolute = self.start is not None or self.stop is not None
        if absolute and (self.start is None or self.stop is None):
            raise ValueError("give both 'from' and 'to' (mm), or windows 'upper'/'lower' around the closed form")
        if absolute and (self.upper is not None or self.lower is not None):
            raise ValueError("give either 'from'/'to' or windows 'upper'/'lower', not both")
        if not absolute and self.upper is None and self.lower is None:
            raise ValueError(
                "give 'from' and 'to' (mm), or windows 'upper' and/or 'lower' (mm, relative to the closed form's ends)"
            )
        for name in ("upper", "lower"):
            w = getattr(self, name)
            if w is not None and w[1] < w[0]:
                raise ValueError(f"{name}: [below, above] must be ordered, got {w}")
        return self


class CheckSpec(_Table):
    """What a point of ``compute = "check"`` computes: the verdicts at ``d`` (mm, or an expression)."""

    d: Number | str
    resolution: Positive | None = None
    angle_resolution: Positive | None = None


class StudyModel(_Table):
    """A whole study file (lengths mm, angles degrees)."""

    name: Annotated[str, Field(min_length=1, max_length=200, description="a non-empty string")]
    description: Annotated[str, Field(max_length=10_000)] = ""
    scenario: Annotated[
        str, Field(min_length=1, description="a built-in scenario or a file (relative to the study file)")
    ]
    compute: Annotated[Literal["sweep", "check"], Field(description='"sweep" or "check"')] = "sweep"
    axes: Annotated[dict[str, _Axis], Field(min_length=1, max_length=16)]
    set: dict[str, Number | str] = {}
    sweep: SweepSpec | None = None
    check: CheckSpec | None = None

    @property
    def sweep_spec(self) -> SweepSpec:
        """The ``[sweep]`` table of a study that computes sweeps (the validator ensures it)."""
        assert self.sweep is not None, "compute = 'sweep' has a [sweep] table"
        return self.sweep

    @property
    def check_spec(self) -> CheckSpec:
        """The ``[check]`` table of a study that computes checks (the validator ensures it)."""
        assert self.check is not None, "compute = 'check' has a [check] table"
        return self.check

    @model_validator(mode="after")
    def _consistent(self):
        for name in self.axes:
            if not (_NAME.match(name) or _KEY.match(name)):
                raise ValueError(
                    f"axes: {name!r}: an axis is a name (letters, digits, _) or a scenario key "
                    f"<table>.<key> with table one of {', '.join(SETTABLE_TABLES)}"
                )
        names = {n for n in self.axes if _NAME.match(n)}
        for key, value in self.set.items():
            if not _KEY.match(key):
                raise ValueError(
                    f"set: {key!r}: a scenario key is <table>.<key>, table one of "
                    f'{", ".join(SETTABLE_TABLES)} (e.g. "object.t1")'
                )
            if key in self.axes:
                raise ValueError(f"set: {key!r} is also an axis")
            if isinstance(value, str):
                _check_expression(value, names, f"set: {key!r}")
        if self.compute == "sweep" and self.sweep is None:
            raise ValueError('compute = "sweep" needs a [sweep] table')
        if self.compute == "check" and self.check is None:
            raise ValueError('compute = "check" needs a [check] table (d = ... mm)')
        if self.check is not None and isinstance(self.check.d, str):
            _check_expression(self.check.d, names, "check: d")
        n = math.prod(len(axis_values(v)) for v in self.axes.values())
        if n > MAX_POINTS:
            raise ValueError(f"axes: {n} points, more than {MAX_POINTS}")
        return self

    def axis_values(self) -> dict[str, list[float]]:
        """Axis name -> its values (mm or degrees), in file order."""
        return {name: axis_values(v) for name, v in self.axes.items()}


def axis_values(axis) -> list[float]:
    """The values of one axis (a list, or a :class:`RangeAxis`)."""
    return axis.values() if isinstance(axis, RangeAxis) else [float(v) for v in axis]


def _check_expression(text: str, names: set, where: str) -> None:
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise ValueError(f"{where}: {text!r} is not an arithmetic expression") from None
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id not in names and node.id not in _FUNCTIONS:
            close = difflib.get_close_matches(node.id, sorted(names), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; axes: {', '.join(sorted(names)) or 'none'}"
            raise ValueError(f"{where}: {text!r} names {node.id!r}, which is not an axis{hint}")
        if not isinstance(
            node,
            (
                ast.Expression,
                ast.BinOp,
                ast.UnaryOp,
                ast.Constant,
                ast.Name,
                ast.Load,
                ast.Call,
                ast.Add,
                ast.Sub,
                ast.Mult,
                ast.Div,
                ast.Pow,
                ast.USub,
                ast.UAdd,
            ),
        ):
            raise ValueError(f"{where}: {text!r}: only numbers, axes, + - * / **, min, max, sqrt and abs")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS):
            raise ValueError(f"{where}: {text!r}: only the functions {', '.join(_FUNCTIONS)}")
        if isinstance(node, ast.Constant) and (
            isinstance(node.value, bool) or not isinstance(node.value, (int, float))
        ):
            raise ValueError(f"{where}: {text!r}: constants must be numbers")


def evaluate(text: str | float, values: dict[str, float], *, where: str = "expression") -> float:
    """The value of a number or an arithmetic expression of the axes (validated by the schema).

    Parameters
    ----------
    text : str or float
        A number, or an expression such as ``"t + 2*h"`` (mm or degrees).
    values : dict of str to float
        The point's axis values.
    where : str, keyword-only
        What the expression is, for messages (``"[set] object.W1"``).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        The expression divides by zero, leaves a function's domain, overflows or is not finite at
        these values (the message names the expression and the values).

    Examples
    --------
    >>> evaluate("t + 2*h", {"t": 10.0, "h": 3.5})
    17.0
    >>> evaluate("1 / (t - 10)", {"t": 10.0}, where="[set] object.W1")
    Traceback (most recent call last):
    ...
    ValueError: [set] object.W1 = '1 / (t - 10)' at t = 10: float division by zero
    """
    if not isinstance(text, str):
        return float(text)
    try:
        value = _evaluate(text, values)
    except TypeError:  # a complex number: a negative base to a fractional power
        at = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        raise ValueError(f"{where} = {text!r} at {at}: not a real number") from None
    except (ArithmeticError, ValueError) as exc:
        at = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        raise ValueError(f"{where} = {text!r} at {at}: {exc}") from None
    if not math.isfinite(value):
        at = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        raise ValueError(f"{where} = {text!r} at {at}: not a finite number ({value})")
    return value


def _evaluate(text: str, values: dict[str, float]) -> float:

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            return float(values[node.id])
        if isinstance(node, ast.UnaryOp):
            return -ev(node.operand) if isinstance(node.op, ast.USub) else ev(node.operand)
        if isinstance(node, ast.Call):
            return float(_FUNCTIONS[node.func.id](*(ev(a) for a in node.args)))
        return _OPERATORS[type(node.op)](ev(node.left), ev(node.right))

    return float(ev(ast.parse(text, mode="eval")))


_TABLES: dict[str, type[BaseModel]] = {"sweep": SweepSpec, "check": CheckSpec}


def _one_error(source: str, err: Mapping[str, Any]) -> str:
    loc, etype = tuple(str(x) for x in err["loc"]), err["type"]
    ctx = err.get("ctx") or {}
    text = str(ctx["error"]) if "error" in ctx else err["msg"]
    if not loc:
        return f"{source}: {text}"
    top, rest = loc[0], loc[1:]
    model = _TABLES.get(top)
    if etype == "extra_forbidden":
        keys = [f.alias or n for n, f in (model or StudyModel).model_fields.items()]
        key = rest[-1] if rest else top
        close = difflib.get_close_matches(key, keys, n=1)
        where = f"{source} [{top}]" if rest else source
        return f"{where}: unknown key {key!r}; " + (
            f"did you mean {close[0]!r}?" if close else f"allowed: {', '.join(keys)}"
        )
    if etype == "missing":
        return f"{source}{f' [{top}]' if rest else ''}: missing key {(rest or loc)[-1]!r}"
    got = err.get("input")
    got = "" if isinstance(got, dict) else f", got {got!r}"[:80]
    if top == "axes" and rest:
        if len(rest) > 1 and rest[1] == "range":  # a range table: say what is wrong with it
            field = {"start": "from", "stop": "to"}.get(rest[2], rest[2]) + ": " if len(rest) > 2 else ""
            return f"{source} [axes]: {rest[0]}: {field}{text.removeprefix('Value error, ')}{got}"
        return f"{source} [axes]: {rest[0]}: must be an array of finite numbers or a table {{from, to, step}}{got}"
    where = f"{source} [{top}]" if top in _TABLES or top in ("set",) else source
    key = ".".join(rest) if top in _TABLES or top == "set" else ".".join(loc)
    return f"{where}: {key + ': ' if key else ''}{text}{got}"


def validate_study(data: dict, source: str) -> StudyModel:
    """Validate a parsed study file.

    Parameters
    ----------
    data : dict
        The TOML document.
    source : str
        The file, for messages.

    Returns
    -------
    StudyModel

    Raises
    ------
    StudyError
        One line naming the file, the table and the key.

    Examples
    --------
    >>> validate_study({"name": "s", "scenario": "cross", "axes": {"t": [1.0]}, "compute": "check",
    ...                 "check": {"dd": 1.0}}, "s.toml")
    Traceback (most recent call last):
    ...
    verify.study.schema.StudyError: s.toml [check]: unknown key 'dd'; did you mean 'd'? (and 1 more error)
    """
    try:
        return StudyModel.model_validate(data)
    except ValidationError as exc:
        errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
        first = " ".join(_one_error(source, errors[0]).split())
        more = len(errors) - 1
        raise StudyError(first + (f" (and {more} more error{'s' if more > 1 else ''})" if more else "")) from None
