"""Scenario files: an object, its soft part, a hand, the swept parameter, a pose and a grid.

A scenario is a TOML file (format in the README). The built-in scenarios are
such files in ``verify/scenarios/``; :func:`load_scenario` takes a built-in
name or a path. Lengths are mm and angles degrees throughout.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from cspace import shapes
from cspace.hands import Finger, Hand, three_finger_hand, two_finger_hand
from cspace.shapes import ObjectModel

__all__ = ["Scenario", "ScenarioError", "load_scenario", "builtin_scenarios", "first_given", "SCENARIO_DIR"]

SCENARIO_DIR = Path(__file__).parent / "scenarios"

_TOP_KEYS = {"name", "description", "closed_form", "parameter", "paper_setting",
             "object", "soft", "hand", "pose", "grid", "sweep"}
_CLOSED_FORMS = ("cross", "four-bar", "cuboids", "strap", "cylinders", "spheres")
_GRID_KEYS = {"resolution", "angle_resolution", "memory_budget_gb"}
_HAND_TYPES = ("two-finger", "three-finger", "fingers", "parallel-gripper")


def first_given(*values):
    """The first of ``values`` that is not None (a given 0 is kept, so that it is refused as an error)."""
    return next((v for v in values if v is not None), None)


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


def builtin_scenarios() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario.

    Attributes
    ----------
    name, description : str
    source : str
        The file it came from.
    parameter : str
        The swept hand parameter (``d_mn``, ``r_d``, ``d_tip``, ...), mm.
    closed_form : str or None
        Which of the paper's closed forms applies: ``"cross"``, ``"four-bar"``, ``"cuboids"``.
    paper_setting : float or None
        The hand setting the paper grasped with, mm.
    object_spec, soft_spec, hand_spec : dict
        The ``[object]``, ``[soft]`` and ``[hand]`` tables as written.
    pose : tuple of float
        The object's configuration ``q_obj = (x mm, y mm, theta degrees)``.
    grid : dict
        The ``[grid]`` table (``resolution`` mm, ``angle_resolution`` degrees, ...).
    sweep : dict
        The ``[sweep]`` table (``from``, ``to``, ``step``, mm; optional ``resolution``
        mm and ``angle_resolution`` degrees for the sweep's rows, which bisection refines).
    """

    name: str
    description: str
    source: str
    parameter: str
    closed_form: str | None
    paper_setting: float | None
    object_spec: dict
    soft_spec: dict
    hand_spec: dict
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    grid: dict = field(default_factory=dict)
    sweep: dict = field(default_factory=dict)

    # ----------------------------------------------------------------- geometry
    @property
    def is_loop(self) -> bool:
        """Whether the object is the four-bar loop (checked over x, y, theta, phi by verify.loop_check)."""
        return self.object_spec.get("shape") == "four_bar"

    def object_model(self) -> ObjectModel:
        """The object's rigid and soft parts as an :class:`~cspace.shapes.ObjectModel` (mm)."""
        rigid, error = _build_shape(self.object_spec, self._where("object"))
        model = ObjectModel(rigid, rigid, error, name=self.object_spec.get("shape", "object"))
        spec = dict(self.soft_spec)
        if not spec:
            return model
        if "offset" in spec:
            extra = set(spec) - {"offset", "quad_segs"}
            if extra:
                raise ScenarioError(f"{self._where('soft')}: with 'offset' give no other keys, got {sorted(extra)}")
            try:
                return model.with_soft(offset=spec["offset"], quad_segs=spec.get("quad_segs", 16))
            except ValueError as exc:
                raise ScenarioError(f"{self._where('soft')}: {exc}") from None
        if spec.get("shape") == "cross":
            # The paper names the soft cross's measurements W3, W4, t3, t4.
            renames = {"W3": "W1", "W4": "W2", "t3": "t1", "t4": "t2"}
            spec = {renames.get(k, k): v for k, v in spec.items()}
        soft, soft_error = _build_shape(spec, self._where("soft"))
        return ObjectModel(rigid, soft, max(error, soft_error), name=model.name)

    def hand(self) -> Hand:
        """The hand as a :class:`~cspace.hands.Hand` of disc fingers (mm)."""
        spec = self.hand_spec
        where = self._where("hand")
        kind = spec.get("type")
        try:
            if kind == "two-finger":
                _only(spec, {"type", "r_rigid", "r_soft"}, where)
                return two_finger_hand(_req(spec, "r_rigid", where), spec.get("r_soft"))
            if kind == "three-finger":
                _only(spec, {"type", "r_rigid", "r_soft", "first_angle"}, where)
                return three_finger_hand(_req(spec, "r_rigid", where), spec.get("r_soft"),
                                         first_angle_deg=float(spec.get("first_angle", 90.0)))
            if kind == "fingers":
                _only(spec, {"type", "finger", "parameter"}, where)
                fingers = []
                for i, f in enumerate(_req(spec, "finger", where)):
                    fw = f"{where}.finger[{i}]"
                    _only(f, {"origin", "direction", "r_rigid", "r_soft"}, fw)
                    fingers.append(Finger(tuple(_req(f, "origin", fw)), tuple(f.get("direction", (0.0, 0.0))),
                                          _req(f, "r_rigid", fw), f.get("r_soft")))
                return Hand(tuple(fingers), parameter=spec.get("parameter", self.parameter))
        except ValueError as exc:
            if isinstance(exc, ScenarioError):
                raise
            raise ScenarioError(f"{where}: {exc}") from None
        if kind == "parallel-gripper":
            raise ScenarioError(f"{where}: a parallel gripper has no disc-finger model in the "
                                "(x, y, theta) verifier; only its closed form is available")
        raise ScenarioError(f"{where}: type must be one of {', '.join(_HAND_TYPES)}, got {kind!r}")

    def loop(self):
        """For a loop (``[object] shape = "n_bar"`` or ``"strap"``): its
        `~verify.nbar_check.LoopSetting`, checked by branch-and-bound; else ``None``."""
        from verify.kinds.n_bar_setting import loop_setting
        return loop_setting(self)

    # ------------------------------------------------------------ closed forms
    def closed_form_parameters(self):
        """The paper's parameter set for this scenario's closed form (a frozen dataclass)."""
        o, h = self.object_spec, self.hand_spec
        if self.closed_form == "cross":
            from conditions.cross import CrossParameters
            s = self.soft_spec
            if s.get("shape") != "cross":
                raise ScenarioError(f"{self._where('soft')}: the cross closed form needs a soft "
                                    "cross (shape = \"cross\" with W3, W4, t3, t4)")
            return CrossParameters(r=_req(h, "r_rigid", self._where("hand")),
                                   W1=o["W1"], W2=o["W2"], t1=o["t1"], t2=o["t2"],
                                   W3=s["W3"], W4=s["W4"], t3=s["t3"], t4=s["t4"])
        if self.closed_form == "four-bar":
            from conditions.four_bar import FourBarParameters
            return FourBarParameters(a=o["a"], t=o["t"], r_rigid=h["r_rigid"], r_soft=h["r_soft"])
        if self.closed_form == "strap":
            from conditions.strap import StrapParameters
            return StrapParameters(l=o["l"], t=o["t"], r_rigid=h["r_rigid"], r_soft=h["r_soft"])
        if self.closed_form in ("cylinders", "spheres"):  # bodies on a string: our closed forms
            from verify.kinds.string_bodies_check import round_body_parameters
            return round_body_parameters(self)
        if self.closed_form == "cuboids":
            from conditions.string_bodies import CuboidStringParameters
            return CuboidStringParameters(a=o["a"], b=o["b"], c=o["c"], r_string=o["r_string"],
                                          L=h["L"], T=h["T"], soft_offset=h.get("soft_offset", 0.0),
                                          r_rigid=h.get("r_rigid", 7.0))
        raise ScenarioError(f"{self.source}: scenario {self.name!r} has no closed form of the paper "
                            f"(closed_form is one of {', '.join(_CLOSED_FORMS)})")

    def closed_form_ranges(self):
        """The closed-form ranges (:class:`~conditions.interval.ConditionRanges`) of this scenario."""
        params = self.closed_form_parameters()
        if self.closed_form == "cross":
            from conditions.cross import cross_conditions
            return cross_conditions(params)
        if self.closed_form == "four-bar":
            from conditions.four_bar import four_bar_conditions
            return four_bar_conditions(params)
        if self.closed_form == "strap":
            from conditions.strap import strap_conditions
            return strap_conditions(params)
        if self.closed_form in ("cylinders", "spheres"):
            from verify.kinds.string_bodies_check import round_body_conditions
            return round_body_conditions(params)
        from conditions.string_bodies import cuboid_string_conditions
        return cuboid_string_conditions(params)

    @property
    def kind(self) -> str:
        """TEMP until the schema branch lands."""
        if self.hand_spec.get("type") == "parallel-gripper":
            return "string_bodies"
        shape = self.object_spec.get("shape")
        return {"four_bar": "four_bar", "n_bar": "n_bar", "strap": "n_bar"}.get(shape, "polygon")

    def closed_form_applicability(self):
        """TEMP."""
        return None

    @property
    def is_string_bodies(self) -> bool:
        """Bodies on a string held by a parallel gripper (checked by :mod:`verify.string_check`)."""
        return self.hand_spec.get("type") == "parallel-gripper"

    def _where(self, table: str) -> str:
        return f"{self.source} [{table}]"


def _req(spec: dict, key: str, where: str):
    if key not in spec:
        raise ScenarioError(f"{where}: missing key {key!r}")
    return spec[key]


def _only(spec: dict, allowed: set, where: str):
    unknown = set(spec) - allowed
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")


def _build_shape(spec: dict, where: str):
    """Build a polygon and its polygonization error (mm) from a shape table."""
    spec = dict(spec)
    if "wkt" in spec:
        _only(spec, {"wkt", "shape"}, where)
        return shapes.from_wkt(spec["wkt"], where), 0.0
    kind = spec.pop("shape", None)
    if kind is None:
        raise ScenarioError(f"{where}: give 'shape' (one of {', '.join(shapes.SHAPES)}) or 'wkt'")
    if kind in ("four_bar", "n_bar", "strap", "cuboids", "cylinders", "spheres"):
        # four_bar: verify/loop_check.py; n_bar, strap: verify/nbar_check.py; bodies on a string: verify/string_check.py
        # A loop with joints changes shape (its configuration space has a joint angle besides x, y,
        # theta) and bodies on a string pass the jaws in 3D: neither is one rigid polygon.
        raise ScenarioError(f"{where}: shape {kind!r} is not a rigid polygon, so the (x, y, theta) verifier "
                            "does not apply to it (`caging-verify check`, `sweep` and `conditions` use its own verifier)")
    builder = shapes.SHAPES.get(kind)
    if builder is None:
        raise ScenarioError(f"{where}: unknown shape {kind!r}; known: {', '.join(shapes.SHAPES)}, wkt")
    try:
        out = builder(**spec)
    except TypeError as exc:
        raise ScenarioError(f"{where}: wrong parameters for shape {kind!r}: {exc}") from None
    except ValueError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    return out if isinstance(out, tuple) else (out, 0.0)


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a scenario TOML file by path.

    Raises
    ------
    ScenarioError
        The file does not exist or is not valid TOML, a key is unknown or missing,
        or a value is out of range; the message names the file and the key.
    """
    path = Path(name_or_path)
    if not path.suffix and (SCENARIO_DIR / f"{name_or_path}.toml").exists():
        path = SCENARIO_DIR / f"{name_or_path}.toml"
    if not path.exists():
        raise ScenarioError(f"no scenario {str(name_or_path)!r}: not a file, and not a built-in "
                            f"scenario ({', '.join(builtin_scenarios())})")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    source = str(path)
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ScenarioError(f"{source}: unknown key(s) {sorted(unknown)}; allowed: {sorted(_TOP_KEYS)}")
    closed_form = data.get("closed_form")
    if closed_form is not None and closed_form not in _CLOSED_FORMS:
        raise ScenarioError(f"{source}: closed_form must be one of {', '.join(_CLOSED_FORMS)}, got {closed_form!r}")
    pose = data.get("pose", {})
    _only(pose, {"x", "y", "theta"}, f"{source} [pose]")
    for key, value in pose.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{source} [pose]: {key} must be a number (x, y mm; theta degrees), got {value!r}")
    q = (float(pose.get("x", 0.0)), float(pose.get("y", 0.0)), float(pose.get("theta", 0.0)))
    if not all(math.isfinite(v) for v in q):
        raise ScenarioError(f"{source} [pose]: x, y (mm) and theta (degrees) must be finite, got {q}")
    _only(data.get("grid", {}), _GRID_KEYS, f"{source} [grid]")
    _only(data.get("sweep", {}), {"from", "to", "step", "resolution", "angle_resolution"}, f"{source} [sweep]")
    for table in ("grid", "sweep"):
        for key, value in data.get(table, {}).items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ScenarioError(f"{source} [{table}]: {key} must be a finite number (mm, degrees or GB), "
                                    f"got {value!r}")
    paper = data.get("paper_setting")
    for table in ("object", "hand"):
        if table not in data:
            raise ScenarioError(f"{source}: missing table [{table}]")
    return Scenario(
        name=data.get("name", path.stem),
        description=data.get("description", ""),
        source=source,
        parameter=data.get("parameter", "d"),
        closed_form=closed_form,
        paper_setting=None if paper is None else float(paper),
        object_spec=data["object"],
        soft_spec=data.get("soft", {}),
        hand_spec=data["hand"],
        pose=q,
        grid=data.get("grid", {}),
        sweep=data.get("sweep", {}),
    )


def check_output_path(path, what, suffixes=None):
    """TEMP."""
    return None
