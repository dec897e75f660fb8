"""Scenario files: an object, its soft part, a hand, the swept parameter, a pose and a grid.

A scenario is a TOML file (format in docs/scenario-files.md). The built-in scenarios are
such files in ``verify/scenarios/``; :func:`load_scenario` takes a built-in
name or a path, reads the file defensively and validates it against the
schema of :mod:`verify.schema`. Lengths are mm and angles degrees throughout.

Parsing a scenario imports no verifier module: the closed forms come from
:mod:`conditions`, the geometry from :mod:`cspace`.
"""

from __future__ import annotations

import functools
import math
import numbers
import os
import stat
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from verify.schema import (
    CLOSED_FORMS,
    FILE_SHAPES,
    LOOP_SHAPES,
    STRING_SHAPES,
    ScenarioError,
    validate_scenario,
)

if TYPE_CHECKING:
    from cspace.hands import Hand
    from cspace.shapes import ObjectModel

# cspace (numpy, shapely) is imported where a shape or a hand is built, so that reading a scenario for its
# closed form (``caging-verify conditions``) loads neither.

__all__ = [
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "read_scenario_data",
    "scenario_from_data",
    "scenario_folder",
    "builtin_scenarios",
    "first_given",
    "check_output_path",
    "SCENARIO_DIR",
    "MAX_SCENARIO_BYTES",
]

SCENARIO_DIR = Path(__file__).parent / "scenarios"
#: Largest scenario file read, bytes (1 MB).
MAX_SCENARIO_BYTES = 1_000_000


def first_given(*values):
    """The first of ``values`` that is not None (a given 0 is kept, so that it is refused as an error).

    Parameters
    ----------
    *values
        Candidates, for example a command-line option (mm) and the scenario's value (mm).

    Returns
    -------
    object or None
        The first value that is not None, else None.
    """
    return next((v for v in values if v is not None), None)


def builtin_scenarios() -> list[str]:
    """Names of the built-in scenarios (the files ``verify/scenarios/*.toml`` without suffix).

    Returns
    -------
    list of str
        Sorted names.
    """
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
        The closed form the scenario names (``"cross"``, ``"four-bar"``, ``"strap"``, ``"cuboids"``,
        ``"cylinders"``, ``"spheres"``); whether it applies to this hand and pose:
        :meth:`closed_form_applicability`.
    paper_setting : float or None
        The hand setting the paper grasped with, mm.
    object_spec, soft_spec : dict
        The ``[object]`` and ``[soft]`` tables as validated by :mod:`verify.schema`: the keys
        written, integers given for lengths turned into floats (mm, degrees).
    hand_table : pydantic model
        The validated ``[hand]`` table (:mod:`verify.schema`), which builds the hand itself;
        :attr:`hand_spec` is its keys as written.
    pose : tuple of float
        The object's configuration ``q_obj = (x mm, y mm, theta degrees)``.
    grid : dict
        The ``[grid]`` table (``resolution`` mm, ``angle_resolution`` degrees, ...).
    sweep : dict
        The ``[sweep]`` table (``from``, ``to``, ``step``, mm; optional ``resolution``
        mm and ``angle_resolution`` degrees for the sweep's rows, which bisection refines, and
        ``tolerance``, mm, the width brackets are bisected down to).
    gravity : dict or None
        The ``[gravity]`` table, normalized: ``down`` (unit vector, where things fall), ``mass_g``
        (g) and ``com`` (centre of mass in the object's frame, mm); None without gravity.
    obstacle_tables : tuple
        The validated ``[[obstacle]]`` tables (:mod:`verify.schema`): fixed polygons in the world frame
        (mm) that the hand holds besides its fingers.
    """

    name: str
    description: str
    source: str
    parameter: str
    closed_form: str | None
    paper_setting: float | None
    object_spec: dict
    soft_spec: dict
    hand_table: Any = field(repr=False)
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    grid: dict = field(default_factory=dict)
    sweep: dict = field(default_factory=dict)
    gravity: dict | None = None
    obstacle_tables: tuple = field(default=(), repr=False)
    #: The folder that file names in the scenario (outlines) are relative to; None: the source file's.
    folder: str | None = field(default=None, compare=False)

    @functools.cached_property
    def hand_spec(self) -> dict:
        """The ``[hand]`` table's keys as written (integers given for lengths as floats; mm, degrees)."""
        return self.hand_table.model_dump(exclude_unset=True)

    # ----------------------------------------------------------------- geometry
    @property
    def kind(self) -> str:
        """Which verifier the scenario needs.

        Returns
        -------
        str
            ``"string_bodies"`` when the hand is a parallel gripper (bodies on a string,
            jaw-window passage check); ``"four_bar"`` for ``[object] shape = "four_bar"``
            (grid over x, y, theta and the joint angle); ``"n_bar"`` for ``shape = "n_bar"`` or
            ``"strap"`` (branch-and-bound over loop configurations); otherwise ``"polygon"`` (one
            rigid polygon in x mm, y mm, theta degrees).
        """
        from verify.kinds import kind_of

        return kind_of(self.hand_spec.get("type"), self.object_spec.get("shape"))

    def object_model(self) -> ObjectModel:
        """The object's rigid and soft parts as an :class:`~cspace.shapes.ObjectModel` (mm).

        Raises
        ------
        ScenarioError
            The object is not a rigid polygon, or its geometry is invalid (naming the file and table).
        """
        from cspace.shapes import ObjectModel

        notes: list[str] = []
        rigid, error = _build_shape(self.object_spec, self._where("object"), self._folder(), notes)
        try:
            model = ObjectModel(rigid, rigid, error, name=self.object_spec.get("shape", "object"), notes=tuple(notes))
        except ValueError as exc:
            raise ScenarioError(f"{self._where('object')}: {exc}") from None
        spec = dict(self.soft_spec)
        if not spec:
            return model
        if "offset" in spec:
            try:
                return model.with_soft(offset=spec["offset"], quad_segs=spec.get("quad_segs", 16))
            except ValueError as exc:
                raise ScenarioError(f"{self._where('soft')}: {exc}") from None
        if spec.get("shape") == "cross":
            # The paper names the soft cross's measurements W3, W4, t3, t4.
            renames = {"W3": "W1", "W4": "W2", "t3": "t1", "t4": "t2"}
            spec = {renames.get(k, k): v for k, v in spec.items()}
        soft, soft_error = _build_shape(spec, self._where("soft"), self._folder(), notes)
        try:
            return ObjectModel(rigid, soft, max(error, soft_error), name=model.name, notes=tuple(notes))
        except ValueError as exc:
            raise ScenarioError(f"{self._where('soft')}: {exc}") from None

    def hand(self) -> Hand:
        """The hand as a :class:`~cspace.hands.Hand` (mm, degrees), built by its ``[hand]`` table.

        Its fingers are the ``[hand]`` table's (discs and polygons), then the ``[[obstacle]]`` tables'
        fixed polygons.

        Raises
        ------
        ScenarioError
            For a parallel gripper (no finger model), or an outline that cannot be read, naming the file and table.
        """
        from cspace.hands import Hand as _Hand

        where = self._where("hand")
        if self.hand_spec.get("type") == "parallel-gripper":
            raise ScenarioError(
                f"{where}: a parallel gripper has no disc-finger model in the "
                "(x, y, theta) verifier; only its closed form is available"
            )

        def shape_of(table: dict, what: str):
            return _build_shape(table, f"{self.source} {what}", self._folder())

        try:
            hand = self.hand_table.build(self.parameter, shape_of)
            if not self.obstacle_tables:
                return hand
            obstacles = tuple(t.build(shape_of, f"[[obstacle]] {n + 1}") for n, t in enumerate(self.obstacle_tables))
            return _Hand(hand.fingers + obstacles, parameter=hand.parameter, swept=hand.swept, setting=hand.setting)
        except ValueError as exc:
            if isinstance(exc, ScenarioError):
                raise
            raise ScenarioError(f"{where}: {exc}") from None

    @property
    def fixed_setting(self) -> float | None:
        """The setting (mm) of a fixed hand, whose verdicts need no ``--d``; None when the hand moves.

        A hand is fixed when it sweeps no radius and either names a ``setting`` or has fingers that do
        not move (a ``fingers`` hand whose directions are all zero; its setting is then 0).
        """
        return self.hand_table.fixed_setting

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful hand parameter, mm: 0 for a distance (an opening, a radius, a tip gap).

        Only a hand of explicit fingers (``type = "fingers"``) moves them along directions where a
        negative parameter means something.
        """
        return self.hand_table.parameter_minimum

    def with_finger_change(self, delta: float) -> Scenario:
        """The same scenario with every finger's radii (rigid and soft) changed by ``delta`` mm.

        Raises
        ------
        ValueError
            The hand has no disc fingers, sweeps a finger radius, or a rigid radius would not stay > 0.
        """
        import dataclasses

        try:
            table = self.hand_table.with_finger_change(delta)
        except ValueError as exc:
            raise ValueError(f"the hand of {self.name!r}: {exc}") from None
        return dataclasses.replace(self, hand_table=table)

    # ------------------------------------------------------------ closed forms
    def closed_form_applicability(self) -> str | None:
        """Whether the named closed form applies to this scenario's hand and pose.

        The object kind is checked when the file is loaded (a ``closed_form`` naming another
        object is an error); the hand and pose are checked by the closed form's entry of
        :data:`verify.closed_forms.CLOSED_FORM_REGISTRY`.

        Returns
        -------
        str or None
            None when the closed form applies (or none is named), else a one-line reason.
        """
        if self.closed_form is None:
            return None
        if self.obstacle_tables or any(f.is_polygon for f in getattr(self.hand_table, "finger", [])):
            return "not applicable: the paper's conditions are for disc fingers, and this hand has " + (
                "obstacles" if self.obstacle_tables else "polygon fingers"
            )
        from verify.closed_forms import closed_form_entry

        return closed_form_entry(self.closed_form).applies(self)

    def closed_form_parameters(self):
        """The closed form's parameter set for this scenario (a frozen dataclass of :mod:`conditions`, mm).

        Raises
        ------
        ScenarioError
            The scenario names no closed form, or it does not apply to the hand or pose
            (:meth:`closed_form_applicability`), or a dimension is out of the closed form's range.
        """
        from verify.closed_forms import CLOSED_FORM_REGISTRY

        if self.closed_form not in CLOSED_FORM_REGISTRY:
            raise ScenarioError(
                f"{self.source}: scenario {self.name!r} has no closed form of the paper "
                f"(closed_form is one of {', '.join(CLOSED_FORMS)})"
            )
        reason = self.closed_form_applicability()
        if reason is not None:
            raise ScenarioError(f"{self.source}: closed_form = {self.closed_form!r} does not apply: {reason}")
        return CLOSED_FORM_REGISTRY[self.closed_form].parameters(self)

    @property
    def command_argument(self) -> str:
        """How to name this scenario on the command line: its built-in name, else its file (shell-quoted)."""
        import shlex

        source = Path(self.source)
        if source.parent == SCENARIO_DIR and source.stem == self.name:
            return self.name
        return shlex.quote(self.source)

    def closed_form_ranges(self):
        """The closed-form ranges (:class:`~conditions.interval.ConditionRanges`) of this scenario, mm.

        Raises
        ------
        ScenarioError
            As :meth:`closed_form_parameters`.
        """
        from verify.closed_forms import closed_form_entry

        params = self.closed_form_parameters()
        return closed_form_entry(self.closed_form).ranges(params)

    def closed_form_study_columns(self) -> dict:
        """Extra columns of a design study's rows that the closed form gives (empty for most)."""
        from verify.closed_forms import closed_form_entry

        if self.closed_form is None:
            return {}
        entry = closed_form_entry(self.closed_form)
        return {} if entry.study_columns is None else entry.study_columns(self.closed_form_parameters())

    # ------------------------------------------------------------ from Python, to TOML
    @classmethod
    def from_geometry(
        cls,
        rigid,
        soft=None,
        hand=None,
        *,
        pose=(0.0, 0.0, 0.0),
        name: str = "object",
        description: str = "",
        parameter: str | None = None,
        polygonization_error_mm: float = 0.0,
        resolution: float | None = None,
        angle_resolution: float | None = None,
        sweep: tuple[float, float, float] | None = None,
    ) -> Scenario:
        """A scenario from shapely geometry and a hand, validated as a scenario file would be.

        Parameters
        ----------
        rigid : Polygon or MultiPolygon
            The rigid part ``A_obj`` at the reference pose, mm (its reference point is the origin).
        soft : Polygon, MultiPolygon or float, optional
            The whole object undeformed ``A'_obj`` (mm), or the thickness of a soft layer around the
            rigid part (mm); None: no soft part.
        hand : Hand or sequence of Finger
            Disc fingers (:mod:`cspace.hands`; centres ``origin + d * direction``, mm).
        pose : tuple of float, keyword-only
            ``q_obj = (x mm, y mm, theta degrees)``.
        name, description : str, keyword-only
        parameter : str, optional, keyword-only
            Name of the swept parameter (default the hand's, e.g. ``d_mn``).
        polygonization_error_mm : float, keyword-only
            How far the polygons may be from the curved outline they stand for, mm (>= 0).
        resolution, angle_resolution : float, optional, keyword-only
            Cell sizes of a check, mm and degrees (``[grid]``).
        sweep : tuple of float, optional, keyword-only
            ``(from, to, step)`` of a sweep, mm (``[sweep]``).

        Returns
        -------
        Scenario
            Its ``source`` is ``"<python>"``; :meth:`to_toml` writes it as a file.
        """
        from cspace.hands import Finger as _Finger
        from cspace.hands import Hand as _Hand
        from cspace.hands import PolygonFinger as _PolygonFinger

        kinds = (_Finger, _PolygonFinger)
        if hand is None:
            raise ScenarioError("give the hand: a cspace.hands.Hand or a list of cspace.hands fingers")
        if not isinstance(hand, _Hand) and (
            isinstance(hand, (str, bytes))
            or not all(isinstance(f, kinds) for f in (hand if isinstance(hand, (list, tuple)) else [hand]))
        ):
            raise ScenarioError(
                "hand must be a cspace.hands.Hand or a list of cspace.hands.Finger / PolygonFinger, got "
                f"{type(hand).__name__}"
            )
        h = hand if isinstance(hand, _Hand) else _Hand(tuple(hand), parameter=parameter or "d")
        fingers = [_finger_spec(f) for f in h.fingers]
        hand_spec: dict[str, Any] = {"type": "fingers", "finger": fingers}
        if h.swept is not None:
            hand_spec.update(swept=h.swept, setting=h.setting)
        obj: dict[str, Any] = {"wkt": _wkt(rigid, "rigid")}
        if polygonization_error_mm:
            obj["polygonization_error_mm"] = float(polygonization_error_mm)
        data: dict[str, Any] = {
            "name": name,
            "description": description,
            "parameter": parameter or h.parameter,
            "object": obj,
            "hand": hand_spec,
            "pose": dict(zip(("x", "y", "theta"), (float(v) for v in pose), strict=True)),
        }
        if soft is not None:
            if isinstance(soft, bool) or type(soft).__name__ == "bool_":
                raise ScenarioError(
                    f"soft must be the whole object (a polygon, mm) or a soft layer's thickness "
                    f"(a number, mm), got {soft!r}"
                )
            data["soft"] = {"offset": float(soft)} if isinstance(soft, numbers.Real) else {"wkt": _wkt(soft, "soft")}
        grid = {
            k: float(v)
            for k, v in (("resolution", resolution), ("angle_resolution", angle_resolution))
            if v is not None
        }
        if grid:
            data["grid"] = grid
        if sweep is not None:
            data["sweep"] = dict(zip(("from", "to", "step"), (float(v) for v in sweep), strict=True))
        return _from_model(validate_scenario(data, "<python>"), name, "<python>")

    def to_dict(self) -> dict:
        """The scenario as the tables of its TOML file (lengths mm, angles degrees)."""
        data: dict[str, Any] = {"name": self.name, "description": self.description, "parameter": self.parameter}
        for key, value in (("closed_form", self.closed_form), ("paper_setting", self.paper_setting)):
            if value is not None:
                data[key] = value
        data["object"] = dict(self.object_spec)
        if self.soft_spec:
            data["soft"] = dict(self.soft_spec)
        data["hand"] = dict(self.hand_spec)
        if self.obstacle_tables:
            data["obstacle"] = [t.model_dump(exclude_unset=True) for t in self.obstacle_tables]
        data["pose"] = dict(zip(("x", "y", "theta"), self.pose, strict=True))
        for key in ("grid", "sweep"):
            if getattr(self, key):
                data[key] = dict(getattr(self, key))
        return data

    def to_toml(self, path: str | os.PathLike) -> Path:
        """Write the scenario as a TOML file that :func:`load_scenario` reads back to an equal scenario.

        Returns
        -------
        Path
            The file written.
        """
        check_output_path(path, "scenario file", suffixes=(".toml",))
        p = Path(os.fspath(path))
        p.write_text(_toml(self.to_dict()), encoding="utf-8")
        return p

    def _where(self, table: str) -> str:
        return f"{self.source} [{table}]"

    def _folder(self) -> Path:
        """The folder that file names in the scenario are relative to: :attr:`folder`, else the source file's.

        A scenario that comes from no file (the Python API, a document) uses the working folder.
        """
        if self.folder is not None:
            return Path(self.folder)
        return scenario_folder(self.source)


def _finger_spec(f) -> dict:
    """A ``[[hand.finger]]`` table of a disc or polygon finger (mm, degrees)."""
    from cspace.hands import Finger as _Finger

    spec: dict[str, Any] = {"origin": list(f.origin), "direction": list(f.direction)}
    if isinstance(f, _Finger):
        spec["r_rigid"] = f.r_rigid
        if (f.r_soft or f.r_rigid) > f.r_rigid:  # r_soft is r_rigid when not given
            spec["r_soft"] = f.r_soft
        return spec
    spec["wkt"] = _wkt(f.polygon, "finger")
    if f.pad > 0:
        spec["rounding"] = f.pad
    if f.pivot != (0.0, 0.0):
        spec["pivot"] = list(f.pivot)
    if f.turn:
        spec["turn"] = f.turn
    if f.soft_polygon is not None:
        if f.soft_pad_mm != f.pad:
            raise ScenarioError(
                "a polygon finger with a soft polygon grown by its own pad has no scenario form: give the soft "
                "polygon grown instead"
            )
        spec["soft_wkt"] = _wkt(f.soft_polygon, "finger's soft")
    elif f.soft_pad_mm > f.pad:
        spec["soft_offset"] = f.soft_pad_mm - f.pad
    if f.error:
        spec["polygonization_error_mm"] = f.error
    return spec


def _wkt(geom, what: str) -> str:
    """Full-precision WKT of a validated polygon (mm)."""
    import shapely.geometry

    from cspace import shapes

    if not isinstance(geom, (shapely.geometry.Polygon, shapely.geometry.MultiPolygon)):
        raise ScenarioError(
            f"the {what} part must be a shapely Polygon or MultiPolygon (mm), got {type(geom).__name__}"
        )
    try:
        return shapes.validate_polygon(geom, f"the {what} part").wkt
    except (ValueError, AttributeError) as exc:
        raise ScenarioError(f"the {what} part: {exc}") from None


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")


def _toml(data: dict) -> str:
    """A TOML document of top-level values, tables and arrays of tables (enough for a scenario)."""

    def array_of_tables(v) -> bool:
        return isinstance(v, list) and bool(v) and isinstance(v[0], dict)

    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict) and not array_of_tables(v)]
    for table, values in data.items():
        if not isinstance(values, dict):
            continue
        lines += ["", f"[{table}]"]
        lines += [
            f"{k} = {_toml_value(v)}"
            for k, v in values.items()
            if not (isinstance(v, list) and v and isinstance(v[0], dict))
        ]
        for k, v in values.items():
            if isinstance(v, list) and v and isinstance(v[0], dict):
                for item in v:
                    lines += ["", f"[[{table}.{k}]]"] + [f"{ik} = {_toml_value(iv)}" for ik, iv in item.items()]
    for table, values in data.items():
        if array_of_tables(values):
            for item in values:
                lines += ["", f"[[{table}]]"] + [f"{ik} = {_toml_value(iv)}" for ik, iv in item.items()]
    return "\n".join(lines) + "\n"


def _only(spec: dict, allowed: set, where: str):
    unknown = set(spec) - allowed
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")


def _build_shape(spec: dict, where: str, folder: Path | None = None, notes: list | None = None):
    """Build a polygon and its polygonization error (mm) from a shape table (files relative to ``folder``).

    What an outline reader assumed or dropped is appended to ``notes``.
    """
    from cspace import shapes

    spec = dict(spec)
    if "wkt" in spec:
        _only(spec, {"wkt", "shape", "polygonization_error_mm"}, where)
        try:
            return shapes.from_wkt(spec["wkt"], where), float(spec.get("polygonization_error_mm", 0.0))
        except ValueError as exc:
            raise ScenarioError(" ".join(str(exc).split())) from None
    kind = spec.pop("shape", None)
    if kind in FILE_SHAPES:
        from cspace import outlines

        path = outlines.resolve(spec.pop("file"), folder)
        readers: dict[str, Callable[..., Any]] = {
            "png": outlines.from_png,
            "dxf": outlines.from_dxf,
            "csv": outlines.from_csv,
        }
        reader = readers[kind]
        try:
            if kind == "png":
                return reader(path, spec.pop("mm_per_pixel"), notes=notes, **spec)
            if kind == "dxf":
                return reader(path, notes=notes, **spec)
            return reader(path, **spec)
        except ValueError as exc:
            raise ScenarioError(f"{where}: {' '.join(str(exc).split())}") from None
    if kind is None:
        raise ScenarioError(f"{where}: give 'shape' (one of {', '.join(shapes.SHAPES)}) or 'wkt'")
    if kind in LOOP_SHAPES + STRING_SHAPES:
        # four_bar: verify/kinds/four_bar/; n_bar, strap: verify/kinds/n_bar/;
        # bodies on a string: verify/kinds/string_bodies/
        # A loop with joints changes shape (its configuration space has a joint angle besides x, y,
        # theta) and bodies on a string pass the jaws in 3D: neither is one rigid polygon.
        raise ScenarioError(
            f"{where}: shape {kind!r} is not a rigid polygon, so the (x, y, theta) verifier "
            "does not apply to it (`caging-verify check`, `sweep` and `conditions` use its own "
            "verifier)"
        )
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


def _is_file_argument(text: str) -> bool:
    """A path (contains a separator, or names an existing non-directory) rather than a built-in name."""
    seps = {"/", os.sep} | ({os.altsep} if os.altsep else set())
    return any(sep in text for sep in seps) or (os.path.lexists(text) and not os.path.isdir(text))


def _read_scenario_text(path: str) -> str:
    """The text of the scenario file ``path`` (named as given, for messages).

    Refuses, with a one-line :class:`ScenarioError`, what is not a regular UTF-8 file of at most
    :data:`MAX_SCENARIO_BYTES`; the file type is checked before the file is opened, so a FIFO never blocks.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ScenarioError(f"{path}: is a directory, not a scenario TOML file")
    if not stat.S_ISREG(st.st_mode):
        raise ScenarioError(f"{path}: not a regular file (a FIFO, device or socket); give a scenario TOML file")
    if st.st_size > MAX_SCENARIO_BYTES:
        raise ScenarioError(
            f"{path}: {st.st_size} bytes; a scenario file may have at most {MAX_SCENARIO_BYTES} bytes (1 MB)"
        )
    try:
        # O_NONBLOCK: should the path have been replaced by a FIFO since the stat, opening does not block.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise ScenarioError(f"{path}: not a regular file; give a scenario TOML file")
            raw = fh.read(MAX_SCENARIO_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file: {exc.strerror or exc}") from None
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{path}: a scenario file may have at most {MAX_SCENARIO_BYTES} bytes (1 MB)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (invalid byte at offset {exc.start})") from None


def read_scenario_data(name_or_path: str | Path) -> tuple[dict, str, str]:
    """The parsed TOML of a scenario file or a built-in scenario, not yet validated.

    Parameters
    ----------
    name_or_path : str or Path
        As :func:`load_scenario`.

    Returns
    -------
    data : dict
        The TOML document.
    source : str
        The file, for messages.
    stem : str
        The file name without suffix (the scenario's name when it gives none).

    Raises
    ------
    ScenarioError
        As :func:`load_scenario`, for the file and its TOML.
    """
    text = os.fspath(name_or_path)
    if _is_file_argument(text):
        path, source = Path(text), text  # the file as the user named it (``./H``, not ``H``)
    elif text in builtin_scenarios():
        path = SCENARIO_DIR / f"{text}.toml"
        source = str(path)
    else:
        raise ScenarioError(
            f"no scenario {text!r}: not a file, and not a built-in scenario ({', '.join(builtin_scenarios())})"
        )
    try:
        data = tomllib.loads(_read_scenario_text(source))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: not valid TOML: nested too deeply") from None
    return data, source, path.stem


def scenario_folder(source: str) -> Path:
    """The folder that file names in the scenario read from ``source`` are relative to (the working one for none).

    >>> str(scenario_folder("no such file.toml"))
    '.'
    """
    p = Path(source)
    return p.parent if p.is_file() else Path(".")


def scenario_from_data(
    data: dict, source: str, default_name: str = "scenario", *, folder: str | os.PathLike | None = None
) -> Scenario:
    """Validate a parsed scenario document (:mod:`verify.schema`) and build its :class:`Scenario`.

    Parameters
    ----------
    data : dict
        A scenario document, as read from TOML (lengths mm, angles degrees).
    source : str
        Where it came from, for messages.
    default_name : str
        The name when ``data`` gives none.
    folder : path, optional
        The folder file names in ``data`` are relative to (default: ``source``'s folder when it is a
        file, else the working folder). A design study's points give their base scenario's.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        One line naming the source, the table and the key.
    """
    try:
        model = validate_scenario(data, source)
    except RecursionError:
        raise ScenarioError(f"{source}: values nested too deeply") from None
    return _from_model(model, default_name, source, None if folder is None else os.fspath(folder))


def _from_model(model, default_name: str, source: str, folder: str | None = None) -> Scenario:
    """The :class:`Scenario` of a validated :class:`~verify.schema.ScenarioModel`."""
    soft = model.soft
    parameter = model.parameter
    swept = getattr(model.hand, "swept", None)
    if swept is not None and "parameter" not in model.model_fields_set:
        parameter = swept  # a radius sweep is named by the radius
    return Scenario(
        name=model.name if model.name is not None else default_name,
        description=model.description,
        source=source,
        parameter=parameter,
        closed_form=model.closed_form,
        paper_setting=model.paper_setting,
        object_spec=model.object.model_dump(exclude_unset=True),
        soft_spec={} if soft is None else soft.model_dump(exclude_unset=True),
        hand_table=model.hand,
        pose=(model.pose.x, model.pose.y, model.pose.theta),
        grid=model.grid.model_dump(exclude_unset=True),
        sweep=model.sweep.model_dump(exclude_unset=True, by_alias=True),
        gravity=_gravity(model.gravity),
        obstacle_tables=tuple(model.obstacle),
        folder=folder,
    )


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a scenario TOML file by path, or a built-in scenario by name.

    Parameters
    ----------
    name_or_path : str or Path
        A file when it contains a path separator or names an existing file (``./H`` is the file
        ``H`` in the working directory, never the built-in); otherwise a built-in name
        (:func:`builtin_scenarios`).

    Returns
    -------
    Scenario
        The validated scenario (lengths mm, angles degrees).

    Raises
    ------
    ScenarioError
        One line naming the file (and the table and key): the file is missing, unreadable, a
        directory or not a regular file, over 1 MB, not UTF-8 or not valid TOML; or a key is
        unknown or missing, or a value has the wrong type or is out of range (:mod:`verify.schema`).
    """
    data, source, stem = read_scenario_data(name_or_path)
    return scenario_from_data(data, source, stem)


def _gravity(table) -> dict | None:
    """The ``[gravity]`` table as ``down`` (unit vector), ``mass_g`` (g) and ``com`` (mm), or None."""
    if table is None:
        return None
    if table.direction is not None:
        ux, uy = table.direction
    else:
        ux, uy = math.cos(math.radians(table.angle)), math.sin(math.radians(table.angle))
    norm = math.hypot(ux, uy)
    return {"down": (ux / norm, uy / norm), "mass_g": float(table.mass), "com": tuple(float(v) for v in table.com)}


def check_output_path(path: str | os.PathLike, what: str, suffixes: tuple[str, ...] | None = None) -> None:
    """Refuse, before any computing, an output file that cannot be written.

    Parameters
    ----------
    path : str or path-like
        The file to be written (a figure, an animation, ...).
    what : str
        What the file is, for the message (``"--out"``, ``"figure file"``).
    suffixes : tuple of str, optional
        Allowed suffixes, lower case with the dot (``(".png", ".svg")``); any when None.

    Raises
    ------
    ScenarioError
        One line: the suffix is not allowed, the path is a directory, its directory is missing
        or not writable, or the file exists and is not writable.
    """
    p = Path(os.fspath(path))
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ScenarioError(
            f"{what} {str(p)!r}: suffix {p.suffix or '(none)'!r} is not supported; use one of {', '.join(suffixes)}"
        )
    if p.is_dir():
        raise ScenarioError(f"{what} {str(p)!r}: is a directory; give a file name")
    if p.is_symlink() and not p.exists():
        raise ScenarioError(
            f"{what} {str(p)!r}: is a symbolic link to nothing ({os.readlink(p)!r}); remove it or "
            "give another file name"
        )
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ScenarioError(f"{what} {str(p)!r}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ScenarioError(f"{what} {str(p)!r}: directory {str(parent)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise ScenarioError(f"{what} {str(p)!r}: the file exists and is not writable")
