"""The scenario file's schema: strict pydantic models of every table, and one-line errors.

A scenario file (TOML; format in docs/scenario-files.md) is validated here, in one place,
before anything is built from it: every table rejects unknown keys (naming the
nearest valid one), numbers are numbers (a boolean or a string never is; a TOML
integer is taken where a float is expected), lengths are finite and positive,
sizes that drive an allocation (``segments``, ``n``, ``links``, ``quad_segs``,
the number of fingers) are bounded, and a ``closed_form`` must name the kind of
object the scenario has. Lengths are mm and angles degrees throughout.

:func:`validate_scenario` turns the parsed TOML into a :class:`ScenarioModel`;
a pydantic ``ValidationError`` becomes one line, ``"<file> [table]: key: what is
wrong, what is allowed"`` (see :func:`format_validation_error`).

This module imports no verifier: only pydantic and the standard library.
"""

from __future__ import annotations

import difflib
import math
import reprlib
import typing
from collections.abc import Mapping
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, model_validator

from cspace.errors import CagingError

__all__ = [
    "MAX_SEGMENTS",
    "MAX_QUAD_SEGS",
    "MAX_N_BAR_LINKS",
    "MAX_STRAP_LINKS",
    "MAX_FINGERS",
    "CLOSED_FORMS",
    "POLYGON_SHAPES",
    "FILE_SHAPES",
    "LOOP_SHAPES",
    "STRING_SHAPES",
    "HAND_TYPES",
    "ScenarioError",
    "ScenarioModel",
    "validate_scenario",
    "format_validation_error",
]

#: Most vertices of a polygonized disc or ellipse.
MAX_SEGMENTS = 4096
#: Most segments per quarter circle of a soft offset's rounded corners.
MAX_QUAD_SEGS = 1024
#: Links of an ``n_bar`` loop (its branch-and-bound searches n - 1 link directions).
MIN_N_BAR_LINKS, MAX_N_BAR_LINKS = 4, 12
#: Links of the many-link loop that gives the strap's witnesses.
MIN_STRAP_LINKS, MAX_STRAP_LINKS = 4, 4096
#: Most fingers of a ``type = "fingers"`` hand.
MAX_FINGERS = 64
_MAX_TEXT = 10_000

#: The closed forms a scenario may name, and the object shapes each was derived for.
CLOSED_FORMS = {
    "cross": ("cross",),
    "four-bar": ("four_bar", "n_bar"),  # n_bar only with n = 4
    "strap": ("strap",),
    "cuboids": ("cuboids",),
    "cylinders": ("cylinders",),
    "spheres": ("spheres",),
}
#: Rigid polygon shapes by name (``cspace.shapes.SHAPES``), and ``wkt``.
POLYGON_SHAPES = ("cross", "H", "U", "L", "T", "rectangle", "triangle", "disc", "ellipse", "cuboid_section")
#: Outlines read from files (:mod:`cspace.outlines`).
FILE_SHAPES = ("png", "dxf", "csv")
#: Loops checked over their joint configurations.
LOOP_SHAPES = ("four_bar", "n_bar", "strap")
#: Bodies on a string, held by a parallel gripper.
STRING_SHAPES = ("cuboids", "cylinders", "spheres")
#: Hand types.
HAND_TYPES = ("two-finger", "three-finger", "fingers", "parallel-gripper")

_CONFIG = ConfigDict(strict=True, extra="forbid", frozen=True)


class ScenarioError(CagingError, ValueError):
    """A scenario file that cannot be used; the one-line message names the file, the table and the key."""


# ------------------------------------------------------------------------------------ value types
_LEN = "a finite number > 0 (mm)"
Length = Annotated[float, Field(gt=0, allow_inf_nan=False, description=_LEN)]
Offset = Annotated[float, Field(ge=0, allow_inf_nan=False, description="a finite number >= 0 (mm)")]
Coordinate = Annotated[float, Field(allow_inf_nan=False, description="a finite number (mm)")]
Angle = Annotated[float, Field(allow_inf_nan=False, description="a finite number (degrees)")]
Text = Annotated[str, Field(max_length=_MAX_TEXT, description=f"a string (at most {_MAX_TEXT} characters)")]
Point = Annotated[
    list[Coordinate], Field(min_length=2, max_length=2, description="an array of two finite numbers [x, y] (mm)")
]
Segments = Annotated[
    int, Field(ge=8, le=MAX_SEGMENTS, description=f"an integer from 8 to {MAX_SEGMENTS} (polygon vertices)")
]


class _Table(BaseModel):
    """Base of every table: strict types, no unknown keys, immutable."""

    model_config = _CONFIG


# ----------------------------------------------------------------------------------- rigid polygons
class CrossShape(_Table):
    """The cross of the paper's Fig. 6: bars ``W1`` (along x, y-thickness ``t2``) and ``W2`` (``t1``), mm."""

    shape: Literal["cross"]
    W1: Length
    W2: Length
    t1: Length
    t2: Length


class SoftCrossShape(_Table):
    """The soft cross of Fig. 6: bars ``W3`` (along x, y-thickness ``t4``) and ``W4`` (``t3``), mm."""

    shape: Literal["cross"]
    W3: Length
    W4: Length
    t3: Length
    t4: Length


class _Bars(_Table):
    width: Length
    height: Length
    thickness: Length


class HShape(_Bars):
    """H of overall ``width`` x ``height`` and bar ``thickness`` (mm)."""

    shape: Literal["H"]


class UShape(_Bars):
    """U of overall ``width`` x ``height`` and bar ``thickness`` (mm)."""

    shape: Literal["U"]


class LShape(_Bars):
    """L of overall ``width`` x ``height`` and bar ``thickness`` (mm)."""

    shape: Literal["L"]


class TShape(_Bars):
    """T of overall ``width`` x ``height`` and bar ``thickness`` (mm)."""

    shape: Literal["T"]


class RectangleShape(_Table):
    """Rectangle ``width`` x ``height`` (mm), corners rounded to ``corner_radius`` (mm)."""

    shape: Literal["rectangle"]
    width: Length
    height: Length
    corner_radius: Offset = 0.0
    quad_segs: Annotated[
        int,
        Field(
            ge=1,
            le=MAX_QUAD_SEGS,
            description=(f"an integer >= 1 (segments per quarter circle of a rounded corner), at most {MAX_QUAD_SEGS}"),
        ),
    ] = 16


class TriangleShape(_Table):
    """Equilateral triangle of ``side`` (mm)."""

    shape: Literal["triangle"]
    side: Length


class DiscShape(_Table):
    """Disc of ``radius`` (mm) as a regular polygon of ``segments`` vertices (8 to :data:`MAX_SEGMENTS`)."""

    shape: Literal["disc"]
    radius: Length
    segments: Segments = 128


class EllipseShape(_Table):
    """Ellipse with semi-axes ``a`` (x) and ``b`` (y), mm, as a polygon of ``segments`` vertices."""

    shape: Literal["ellipse"]
    a: Length
    b: Length
    segments: Segments = 128


class CuboidSectionShape(_Table):
    """The ``a x b`` face of a cuboid (mm)."""

    shape: Literal["cuboid_section"]
    a: Length
    b: Length


class WktShape(_Table):
    """A Polygon or MultiPolygon in WKT, coordinates in mm (parsed when the object is built)."""

    shape: Annotated[Literal["wkt"], Field(description='"wkt" (or leave shape out)')] = "wkt"
    wkt: Annotated[
        str, Field(min_length=1, max_length=1_000_000, description="a WKT string (POLYGON or MULTIPOLYGON, mm)")
    ]
    polygonization_error_mm: Annotated[
        Offset,
        Field(
            description=("a finite number >= 0 (mm): how far the polygon may be from the curved outline it stands for")
        ),
    ] = 0.0


_FILE = Annotated[
    str, Field(min_length=1, max_length=4096, description=("a file name (relative to the scenario file's folder)"))
]


class PngShape(_Table):
    """A PNG mask traced with scikit-image: ``file``, ``mm_per_pixel`` (mm), ``threshold``, ``parts``, ``invert``."""

    shape: Literal["png"]
    file: _FILE
    mm_per_pixel: Length
    threshold: Annotated[
        float | None,
        Field(
            ge=0,
            le=1,
            allow_inf_nan=False,
            description=("a number in [0, 1] (object pixels are above it); needed for an image that is not two-valued"),
        ),
    ] = None
    invert: Annotated[bool, Field(description="true or false (true: the object is the dark pixels)")] = False
    tolerance_px: Annotated[
        float,
        Field(
            ge=0,
            le=100,
            allow_inf_nan=False,
            description=("a number from 0 to 100 (pixels): the polygon approximation's tolerance"),
        ),
    ] = 0.5
    parts: Annotated[
        Literal["one", "all"],
        Field(description=('"one" (the mask holds one part) or "all" (every part is the one rigid object)')),
    ] = "one"
    min_area_mm2: Annotated[
        float,
        Field(
            ge=0,
            allow_inf_nan=False,
            description=("a number >= 0 (mm^2): parts smaller than this are dropped (specks)"),
        ),
    ] = 0.0


class DxfShape(_Table):
    """A DXF drawing's closed outline (needs the extra ``dxf``): ``file``, ``mm_per_unit``, ``layer``."""

    shape: Literal["dxf"]
    file: _FILE
    mm_per_unit: Annotated[
        Length | None,
        Field(description=("a finite number > 0 (mm per drawing unit); default: the drawing's $INSUNITS")),
    ] = None
    layer: Text | None = None
    arc_error_mm: Annotated[
        float,
        Field(
            gt=0,
            le=10,
            allow_inf_nan=False,
            description=("a number > 0 and <= 10 (mm): the largest sagitta of an arc's polygon"),
        ),
    ] = 0.01


class CsvShape(_Table):
    """A ring of ``x, y`` rows in mm (``file``)."""

    shape: Literal["csv"]
    file: _FILE


# ----------------------------------------------------------------------------------------- loops
class FourBarShape(_Table):
    """Rhombic four-bar loop (Fig. 11): links ``a`` between joint centres, half-thickness ``t`` (mm)."""

    shape: Literal["four_bar"]
    a: Length
    t: Length


class NBarShape(_Table):
    """Closed loop of ``n`` equal links of length ``a`` and half-thickness ``t`` (mm)."""

    shape: Literal["n_bar"]
    n: Annotated[
        int,
        Field(
            ge=MIN_N_BAR_LINKS,
            le=MAX_N_BAR_LINKS,
            description=(
                f"an integer >= {MIN_N_BAR_LINKS} (links), limited to n <= {MAX_N_BAR_LINKS} (the branch-and-bound "
                "searches n - 1 link directions; model a longer loop as a strap)"
            ),
        ),
    ]
    a: Length
    t: Length


class StrapShape(_Table):
    """Inextensible band: centre line ``l``, half-thickness ``t`` (mm), ``links`` of its witness loop."""

    shape: Literal["strap"]
    l: Length  # noqa: E741 (the paper's name)
    t: Length
    links: Annotated[
        int,
        Field(
            ge=MIN_STRAP_LINKS,
            le=MAX_STRAP_LINKS,
            description=(
                f"an integer from {MIN_STRAP_LINKS} to {MAX_STRAP_LINKS} (links of the many-link loop for the "
                "strap's witnesses)"
            ),
        ),
    ] = 256


# -------------------------------------------------------------------------------- bodies on a string
class CuboidsShape(_Table):
    """Two ``a x b x c`` cuboids on a string of radius ``r_string`` and length ``l`` (Fig. 15), mm."""

    shape: Literal["cuboids"]
    a: Length
    b: Length
    c: Length
    r_string: Length
    l: Length | None = None  # noqa: E741


class CylindersShape(_Table):
    """Two cylinders (diameter ``D``, ``length``) on a string of radius ``r_string``, mm."""

    shape: Literal["cylinders"]
    D: Length
    length: Length
    r_string: Length
    l: Length | None = None  # noqa: E741


class SpheresShape(_Table):
    """Two spheres of diameter ``D`` on a string of radius ``r_string``, mm."""

    shape: Literal["spheres"]
    D: Length
    r_string: Length
    l: Length | None = None  # noqa: E741


_OBJECT_MODELS: dict[str, type[_Table]] = {
    "cross": CrossShape,
    "H": HShape,
    "U": UShape,
    "L": LShape,
    "T": TShape,
    "rectangle": RectangleShape,
    "triangle": TriangleShape,
    "disc": DiscShape,
    "ellipse": EllipseShape,
    "cuboid_section": CuboidSectionShape,
    "wkt": WktShape,
    "png": PngShape,
    "dxf": DxfShape,
    "csv": CsvShape,
    "four_bar": FourBarShape,
    "n_bar": NBarShape,
    "strap": StrapShape,
    "cuboids": CuboidsShape,
    "cylinders": CylindersShape,
    "spheres": SpheresShape,
}


def _shape_tag(value: Any) -> str | None:
    if not isinstance(value, dict):
        return None
    if "shape" in value:
        shape = value["shape"]
        return shape if isinstance(shape, str) else None
    return "wkt" if "wkt" in value else None


if typing.TYPE_CHECKING:  # mypy cannot build a Union from the models' dict: to it, a table of one of them
    ObjectTable = _Table
else:
    ObjectTable = Annotated[
        Union[tuple(Annotated[m, Tag(k)] for k, m in _OBJECT_MODELS.items())],  # noqa: UP007
        Discriminator(_shape_tag),
    ]


# ------------------------------------------------------------------------------------------- soft
class SoftOffset(_Table):
    """A soft layer of thickness ``offset`` (mm) around the rigid part; ``quad_segs`` per quarter circle."""

    offset: Offset
    quad_segs: Annotated[
        int,
        Field(
            ge=1,
            le=MAX_QUAD_SEGS,
            description=(
                f"an integer >= 1 (segments per quarter circle of the offset's arcs), at most {MAX_QUAD_SEGS}"
            ),
        ),
    ] = 16


class NoSoft(_Table):
    """An empty ``[soft]`` table: no soft part."""


_SOFT_MODELS: dict[str, type[_Table]] = dict(_OBJECT_MODELS, cross=SoftCrossShape, offset=SoftOffset, empty=NoSoft)
for _k in LOOP_SHAPES + STRING_SHAPES:
    del _SOFT_MODELS[_k]


def _soft_tag(value: Any) -> str | None:
    if not isinstance(value, dict):
        return None
    if not value:
        return "empty"
    if "offset" in value or ("quad_segs" in value and "shape" not in value):
        return "offset"
    return _shape_tag(value)


if typing.TYPE_CHECKING:  # as ObjectTable
    SoftTable = _Table
else:
    SoftTable = Annotated[
        Union[tuple(Annotated[m, Tag(k)] for k, m in _SOFT_MODELS.items())],  # noqa: UP007
        Discriminator(_soft_tag),
    ]


# ------------------------------------------------------------------------------------------ hands
def _check_soft_radius(r_rigid: float, r_soft: float | None, key: str = "r_soft") -> None:
    if r_soft is not None and r_soft < r_rigid:
        raise ValueError(
            f"{key}: must be >= r_rigid (the soft layer surrounds the rigid disc), got "
            f"r_soft={r_soft}, r_rigid={r_rigid} mm"
        )


_SWEPT = Annotated[
    Literal["r_rigid", "r_soft"] | None,
    Field(description=('"r_rigid" or "r_soft": the swept parameter is every finger\'s rigid (soft) radius, mm')),
]
_SETTING = Annotated[
    float | None,
    Field(
        allow_inf_nan=False,
        description=(
            "a finite number (mm): the fixed hand setting (d_mn, r_d, ...) of a fixed hand or of a radius sweep"
        ),
    ),
]


class _HandTableBase(_Table):
    """What every hand table answers: the hand it builds, whether it is fixed, how its fingers change (mm)."""

    def build(self, parameter: str, shape_of=None):
        """The hand (:class:`cspace.hands.Hand`, mm) whose swept parameter is named ``parameter``.

        Raises a ValueError for a hand that has no disc-finger model.
        """
        raise ValueError(f"a {getattr(self, 'type', 'hand')} hand has no disc-finger model")

    @property
    def fixed_setting(self) -> float | None:
        """The setting (mm) of a fixed hand, whose verdicts need no ``--d``; None when the hand moves."""
        return None

    @property
    def parameter_minimum(self) -> float:
        """The least meaningful hand parameter, mm: 0 for a distance (an opening, a radius, a tip gap)."""
        return 0.0

    def with_finger_change(self, delta: float):
        """The same table with every finger's radii (rigid and soft) changed by ``delta`` mm."""
        raise ValueError(f"a {getattr(self, 'type', 'hand')} hand has no disc fingers to grow or shrink")


def _changed_radii(table, delta: float) -> dict:
    """The radii of a finger table changed by ``delta`` mm (a ValueError when a rigid radius would not stay > 0)."""
    if table.r_rigid + delta <= 0:
        raise ValueError(f"fingers of radius {table.r_rigid:g} mm cannot shrink by {-delta:g} mm")
    update = {"r_rigid": table.r_rigid + delta}
    if table.r_soft is not None:
        update["r_soft"] = table.r_soft + delta
    return update


class _MovingHand(_HandTableBase):
    """A hand of disc fingers that may sweep a finger radius or be fixed at a setting (mm)."""

    swept: _SWEPT = None
    setting: _SETTING = None

    @model_validator(mode="after")
    def _a_radius_sweep_has_a_setting(self):
        if self.swept is not None and self.setting is None:
            raise ValueError(
                f"setting: a sweep of the finger radius (swept = {self.swept!r}) needs the hand "
                "setting it is swept at (setting = the opening or distance, mm); without it every "
                "finger would sit at the centre"
            )
        return self

    def _fingers(self, parameter: str, shape_of=None):
        raise NotImplementedError

    def build(self, parameter: str, shape_of=None):
        """The hand (mm, degrees), with its swept radius or fixed setting applied.

        ``shape_of(table, where) -> (polygon, error_mm)`` builds a polygon finger's outline (needed for them).
        """
        from cspace.hands import Hand

        hand = self._fingers(parameter, shape_of)
        if self.swept is not None:
            return Hand(
                hand.fingers,
                parameter=parameter,
                swept=self.swept,
                setting=0.0 if self.setting is None else self.setting,
            )
        if self.setting is not None:
            return Hand(hand.placed(self.setting).fingers, parameter=parameter)
        return hand

    @property
    def fixed_setting(self) -> float | None:
        """The ``setting`` of a hand that sweeps no radius (mm), else None."""
        if self.swept is not None or self.setting is None:
            return None
        return float(self.setting)

    def _check_changeable(self) -> None:
        if self.swept is not None:
            raise ValueError(
                "the hand sweeps a finger radius: a change of the fingers is a change of the swept parameter itself"
            )


class _DiscFingers(_MovingHand):
    """Fields of the hands of identical disc fingers: radii (mm), a swept radius, a fixed setting (mm)."""

    r_rigid: Length
    r_soft: Annotated[Length | None, Field(description="a finite number >= r_rigid (mm)")] = None

    @model_validator(mode="after")
    def _soft_contains_rigid(self):
        _check_soft_radius(self.r_rigid, self.r_soft)
        return self

    def with_finger_change(self, delta: float):
        """The same hand with both radii of every finger changed by ``delta`` mm."""
        self._check_changeable()
        return self.model_copy(update=_changed_radii(self, delta))


class TwoFingerHand(_DiscFingers):
    """Two disc fingers at ``(+-d/2, 0)``: rigid radius ``r_rigid``, soft radius ``r_soft`` (mm)."""

    type: Literal["two-finger"]

    def _fingers(self, parameter: str, shape_of=None):
        from cspace.hands import two_finger_hand

        return two_finger_hand(self.r_rigid, self.r_soft)


class ThreeFingerHand(_DiscFingers):
    """Three disc fingers at distance ``r_d``, 120 degrees apart from ``first_angle`` (degrees); radii mm."""

    type: Literal["three-finger"]
    first_angle: Angle = 90.0

    def _fingers(self, parameter: str, shape_of=None):
        from cspace.hands import three_finger_hand

        return three_finger_hand(self.r_rigid, self.r_soft, first_angle_deg=float(self.first_angle))


_WKT = Annotated[
    str, Field(min_length=1, max_length=1_000_000, description="a WKT string (POLYGON or MULTIPOLYGON, mm)")
]
#: Keys of a polygon read from a file, by the file's extension (the object's readers and units).
_FILE_OPTIONS = {"png": ("mm_per_pixel", "threshold", "invert"), "dxf": ("mm_per_unit", "layer"), "csv": ()}


class _PolygonKeys(_Table):
    """Keys of a polygon finger or obstacle: its outline (``wkt`` or ``file``), pads, error (mm)."""

    wkt: _WKT | None = None
    file: _FILE | None = None
    mm_per_pixel: Length | None = None
    mm_per_unit: Length | None = None
    layer: Text | None = None
    threshold: Annotated[
        float | None, Field(ge=0, le=1, allow_inf_nan=False, description="a number in [0, 1] (a PNG's threshold)")
    ] = None
    invert: Annotated[bool | None, Field(description="true or false (a PNG: the finger is the dark pixels)")] = None
    polygonization_error_mm: Annotated[
        Offset, Field(description="a finite number >= 0 (mm): how far the polygon may be from the true outline")
    ] = 0.0
    rounding: Annotated[
        Offset, Field(description="a finite number >= 0 (mm): the rigid polygon grown by this radius (rounded edges)")
    ] = 0.0
    soft_offset: Annotated[
        Offset | None, Field(description="a finite number >= 0 (mm): a soft pad of this thickness around the polygon")
    ] = None
    soft_wkt: Annotated[
        str | None,
        Field(min_length=1, max_length=1_000_000, description="a WKT string (mm): the finger with its soft pad"),
    ] = None

    @property
    def is_polygon(self) -> bool:
        return self.wkt is not None or self.file is not None

    def _file_kind(self) -> str | None:
        if self.file is None:
            return None
        ext = self.file.rsplit(".", 1)[-1].lower() if "." in self.file else ""
        if ext not in _FILE_OPTIONS:
            raise ValueError(f"file: a finger's outline file must be .png, .dxf or .csv, got {self.file!r}")
        return ext

    def _check_polygon_keys(self, *, polygon: bool) -> None:
        kind = self._file_kind()
        if self.wkt is not None and self.file is not None:
            raise ValueError("give the polygon as wkt or as file, not both")
        if kind == "png" and self.mm_per_pixel is None:
            raise ValueError("mm_per_pixel: a PNG outline needs its scale (mm per pixel)")
        allowed = _FILE_OPTIONS.get(kind or "", ())
        for key in ("mm_per_pixel", "threshold", "invert", "mm_per_unit", "layer"):
            if getattr(self, key) is not None and key not in allowed:
                where = f"a .{kind} file" if kind else "a polygon given as wkt" if polygon else "a disc finger"
                raise ValueError(f"{key}: not a key of {where}")
        if not polygon:
            if self.rounding:
                raise ValueError("rounding: a key of a polygon finger (give wkt or file); a disc is round already")
            for key in ("soft_offset", "soft_wkt"):
                if getattr(self, key) is not None:
                    raise ValueError(f"{key}: a key of a polygon finger (give wkt or file); a disc finger has r_soft")
        if self.soft_offset is not None and self.soft_wkt is not None:
            raise ValueError("give the soft pad as soft_offset or as soft_wkt, not both")

    def shape_table(self) -> dict:
        """The outline as an object shape table (``{"wkt": ...}`` or ``{"shape": "png", "file": ...}``), mm."""
        if self.wkt is not None:
            return {"wkt": self.wkt, "polygonization_error_mm": self.polygonization_error_mm}
        kind = self._file_kind()
        assert kind is not None and self.file is not None
        table: dict = {"shape": kind, "file": self.file}
        table.update({k: getattr(self, k) for k in _FILE_OPTIONS[kind] if getattr(self, k) is not None})
        return table

    def polygon_finger(
        self, shape_of, where: str, *, origin=(0.0, 0.0), direction=(0.0, 0.0), pivot=(0.0, 0.0), turn=0.0
    ):
        """The :class:`cspace.hands.PolygonFinger` (mm, degrees); ``shape_of(table, where)`` builds an outline."""
        from cspace.hands import PolygonFinger

        polygon, error = shape_of(self.shape_table(), where)
        error = max(float(error), self.polygonization_error_mm)
        soft = None
        if self.soft_wkt is not None:
            soft, _ = shape_of({"wkt": self.soft_wkt}, where + " soft_wkt")
        rounding = float(self.rounding)
        soft_pad = rounding + (0.0 if self.soft_offset is None else float(self.soft_offset))
        if soft is not None:
            soft_pad = rounding  # the soft polygon is given whole, grown by the same rounding
        return PolygonFinger(
            polygon,
            origin=tuple(origin),
            direction=tuple(direction),
            pivot=tuple(pivot),
            turn=float(turn),
            pad=rounding,
            soft_pad=soft_pad,
            soft_polygon=soft,
            error=error,
        )


class FingerSpec(_PolygonKeys):
    """One finger of a ``fingers`` hand: a disc (``r_rigid``) or a polygon (``wkt`` or ``file``), mm, degrees.

    A disc's centre is ``origin + d * direction``; a polygon is given in its own frame, placed by ``origin +
    d * direction`` and turned about ``pivot`` (its own frame) by ``turn * d`` degrees.
    """

    origin: Point
    direction: Annotated[
        list[Coordinate],
        Field(
            min_length=2,
            max_length=2,
            description=("an array of two finite numbers [dx, dy] (mm per mm of the parameter)"),
        ),
    ] = [0.0, 0.0]
    r_rigid: Length | None = None
    r_soft: Annotated[Length | None, Field(description="a finite number >= r_rigid (mm)")] = None
    pivot: Point | None = None
    turn: Annotated[
        float | None, Field(allow_inf_nan=False, description="a finite number (degrees of turn per mm of d)")
    ] = None

    @model_validator(mode="after")
    def _a_disc_or_a_polygon(self):
        given = [k for k in ("r_rigid", "wkt", "file") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                'a finger is a disc (r_rigid = radius) or a polygon (wkt = "POLYGON ((...))" or file = ...): '
                + (f"got {' and '.join(given)}" if given else "give one of them")
            )
        polygon = self.r_rigid is None
        self._check_polygon_keys(polygon=polygon)
        if polygon:
            if self.r_soft is not None:
                raise ValueError(
                    "r_soft: a key of a disc finger; a polygon finger's soft pad is soft_offset or soft_wkt"
                )
        else:
            _check_soft_radius(self.r_rigid, self.r_soft)
            for key in ("pivot", "turn"):
                if getattr(self, key) is not None:
                    raise ValueError(f"{key}: a turning finger is a polygon (give wkt or file); a disc slides only")
        return self

    def build(self, shape_of, where: str):
        """The finger (:class:`cspace.hands.Finger` or :class:`cspace.hands.PolygonFinger`), mm, degrees."""
        from cspace.hands import Finger

        origin, direction = (self.origin[0], self.origin[1]), (self.direction[0], self.direction[1])
        if self.r_rigid is not None:
            return Finger(origin, direction, self.r_rigid, self.r_soft)
        if shape_of is None:
            raise ValueError("a polygon finger is built from its scenario (its files are relative to it)")
        pivot = (0.0, 0.0) if self.pivot is None else (self.pivot[0], self.pivot[1])
        return self.polygon_finger(
            shape_of, where, origin=origin, direction=direction, pivot=pivot, turn=self.turn or 0.0
        )


class ObstacleSpec(_PolygonKeys):
    """A fixed obstacle (a table, a wall, a bin): a polygon (``wkt`` or ``file``) in the world frame, mm."""

    origin: Point = [0.0, 0.0]

    @model_validator(mode="after")
    def _a_polygon(self):
        if not self.is_polygon:
            raise ValueError('an obstacle is a polygon: give wkt = "POLYGON ((...))" or file = ...')
        self._check_polygon_keys(polygon=True)
        return self

    def build(self, shape_of, where: str):
        """The obstacle as a fixed :class:`cspace.hands.PolygonFinger` (mm)."""
        return self.polygon_finger(shape_of, where, origin=(self.origin[0], self.origin[1]))


class FingersHand(_MovingHand):
    """Explicit disc fingers (at most :data:`MAX_FINGERS`), and the name of the swept parameter."""

    type: Literal["fingers"]
    finger: Annotated[
        list[FingerSpec],
        Field(
            min_length=1,
            max_length=MAX_FINGERS,
            description=(
                f"an array of 1 to {MAX_FINGERS} finger tables: a disc {{ origin = [x, y], direction = [dx, dy], "
                'r_rigid = r, r_soft = s }} or a polygon {{ wkt = "POLYGON ((...))" (or file), origin, direction, '
                "pivot, turn, soft_offset }}"
            ),
        ),
    ]
    parameter: Text | None = None

    def _fingers(self, parameter: str, shape_of=None):
        from cspace.hands import Hand

        fingers = tuple(f.build(shape_of, f"[[hand.finger]] {n + 1}") for n, f in enumerate(self.finger))
        return Hand(fingers, parameter=self.parameter or parameter)

    @property
    def fixed_setting(self) -> float | None:
        """The ``setting`` (mm), or 0 when no finger moves (every direction zero); None when the hand moves."""
        if (
            self.swept is None
            and self.setting is None
            and all(tuple(f.direction) == (0.0, 0.0) and not f.turn for f in self.finger)
        ):
            return 0.0
        return super().fixed_setting

    @property
    def parameter_minimum(self) -> float:
        """No least parameter: explicit fingers move along directions where a negative parameter means something."""
        return -math.inf

    def with_finger_change(self, delta: float):
        """The same hand with both radii of every finger changed by ``delta`` mm."""
        self._check_changeable()
        if any(f.r_rigid is None for f in self.finger):
            raise ValueError("a hand with polygon fingers changes them by growing the polygons (the polygon kind)")
        return self.model_copy(update={"finger": [f.model_copy(update=_changed_radii(f, delta)) for f in self.finger]})


class ParallelGripper(_HandTableBase):
    """Parallel gripper (Fig. 15): jaw side ``L``, tip ``T``, link radius ``r_rigid``, ``soft_offset`` (mm)."""

    type: Literal["parallel-gripper"]
    L: Length
    T: Length
    r_rigid: Length | None = None
    soft_offset: Offset | None = None


_HAND_MODELS: dict[str, type[_Table]] = {
    "two-finger": TwoFingerHand,
    "three-finger": ThreeFingerHand,
    "fingers": FingersHand,
    "parallel-gripper": ParallelGripper,
}


def _type_tag(value: Any) -> str | None:
    if not isinstance(value, dict):
        return None
    kind = value.get("type")
    return kind if isinstance(kind, str) else None


if typing.TYPE_CHECKING:  # as ObjectTable
    HandTable = _Table
else:
    HandTable = Annotated[
        Union[tuple(Annotated[m, Tag(k)] for k, m in _HAND_MODELS.items())],  # noqa: UP007
        Discriminator(_type_tag),
    ]


# ------------------------------------------------------------------------------ pose, grid, sweep
class PoseTable(_Table):
    """The object's configuration ``q_obj = (x mm, y mm, theta degrees)``."""

    x: Coordinate = 0.0
    y: Coordinate = 0.0
    theta: Angle = 0.0


class GravityTable(_Table):
    """Gravity in the plane: its direction, the object's mass (g) and centre of mass (object frame, mm).

    The direction (where things fall) is given once: ``direction = [ux, uy]``, a unit vector
    (within 1e-3; it is normalized), or ``angle`` in degrees from the x-axis (``-90``: along -y).
    """

    direction: (
        Annotated[
            list[Coordinate],
            Field(
                min_length=2,
                max_length=2,
                description=("an array of two finite numbers [ux, uy], a unit vector (the direction things fall)"),
            ),
        ]
        | None
    ) = None
    angle: Annotated[Angle | None, Field(description="a finite number (degrees from the x-axis)")] = None
    mass: Annotated[float, Field(gt=0, allow_inf_nan=False, description="a finite number > 0 (g)")]
    com: Point = [0.0, 0.0]

    @model_validator(mode="after")
    def _one_direction(self):
        if (self.direction is None) == (self.angle is None):
            raise ValueError(
                "give the gravity direction once: direction = [ux, uy] (a unit vector) or angle "
                "(degrees)" + (", not both" if self.direction is not None else "")
            )
        if self.direction is not None:
            norm = (self.direction[0] ** 2 + self.direction[1] ** 2) ** 0.5
            if abs(norm - 1.0) > 1e-3:
                raise ValueError(f"direction: must be a unit vector (length 1 within 1e-3), got length {norm:.6g}")
        return self


_CELL = "a number from 0.001 to 1000 (mm)"
_ACELL = "a number from 0.001 to 90 (degrees)"
#: A cell size (mm) and an angle cell (degrees): bounded so that a grid's size stays finite.
_Cell = Annotated[float, Field(ge=1e-3, le=1e3, allow_inf_nan=False, description=_CELL)]
_AngleCell = Annotated[float, Field(ge=1e-3, le=90.0, allow_inf_nan=False, description=_ACELL)]


class GridTable(_Table):
    """Cell sizes of a check: ``resolution`` (mm), ``angle_resolution`` (degrees); ``memory_budget_gb``."""

    resolution: _Cell | None = None
    angle_resolution: _AngleCell | None = None
    memory_budget_gb: (
        Annotated[float, Field(ge=1e-3, le=1024, allow_inf_nan=False, description="a number from 0.001 to 1024 (GB)")]
        | None
    ) = None


class SweepTable(_Table):
    """The sweep's range ``from``, ``to``, ``step`` (mm), the cells of its rows (mm, degrees), its tolerance (mm)."""

    start: Annotated[Coordinate | None, Field(alias="from")] = None
    stop: Annotated[Coordinate | None, Field(alias="to")] = None
    step: (
        Annotated[float, Field(ge=1e-6, le=1e6, allow_inf_nan=False, description="a number from 1e-06 to 1e+06 (mm)")]
        | None
    ) = None
    resolution: _Cell | None = None
    angle_resolution: _AngleCell | None = None
    tolerance: (
        Annotated[float, Field(ge=1e-6, le=1e3, allow_inf_nan=False, description="a number from 1e-06 to 1000 (mm)")]
        | None
    ) = None


# ------------------------------------------------------------------------------------- the file
class ScenarioModel(_Table):
    """A whole scenario file: top-level keys and the tables ``[object]``, ``[soft]``, ``[hand]``, ...

    Lengths are mm and angles degrees. A ``closed_form`` must name the object kind it was derived
    for (``CLOSED_FORMS``); whether the hand and pose fit it is asked by
    ``verify.scenario.Scenario.closed_form_applicability``, not here.
    """

    name: Text | None = None
    description: Text = ""
    closed_form: Annotated[
        Literal[tuple(CLOSED_FORMS)] | None,  # type: ignore[valid-type]
        Field(description="one of " + ", ".join(CLOSED_FORMS)),
    ] = None
    parameter: Text = "d"
    paper_setting: Annotated[float | None, Field(allow_inf_nan=False, description="a finite number (mm)")] = None
    object: ObjectTable
    soft: SoftTable | None = None
    hand: HandTable
    pose: PoseTable = PoseTable()
    grid: GridTable = GridTable()
    sweep: SweepTable = SweepTable()
    gravity: GravityTable | None = None
    obstacle: Annotated[
        list[ObstacleSpec],
        Field(
            max_length=MAX_FINGERS,
            description=(
                f'an array of at most {MAX_FINGERS} obstacle tables ({{ wkt = "POLYGON ((...))" }} or '
                "{ file = ... }): fixed polygons in the world frame, mm"
            ),
        ),
    ] = []

    @model_validator(mode="after")
    def _obstacles_and_polygon_fingers_are_for_polygons(self):
        polygon_fingers = any(f.is_polygon for f in getattr(self.hand, "finger", []))
        if (self.obstacle or polygon_fingers) and (
            self.object.shape in LOOP_SHAPES + STRING_SHAPES or self.hand.type == "parallel-gripper"
        ):
            what = "[[obstacle]]" if self.obstacle else "a polygon finger"
            raise ValueError(
                f"{what}: obstacles and polygon fingers are verified around a rigid polygon object (the "
                f"(x, y, theta) verifier), not [object] shape = {self.object.shape!r}"
            )
        return self

    @model_validator(mode="after")
    def _radius_sweeps_are_polygons(self):
        if getattr(self.hand, "swept", None) is not None and self.object.shape in LOOP_SHAPES:
            raise ValueError(
                f"hand: swept: a finger radius is swept only around a rigid polygon, not a loop "
                f"([object] shape = {self.object.shape!r})"
            )
        return self

    @model_validator(mode="after")
    def _loops_need_two_fingers(self):
        if self.object.shape in ("four_bar", "n_bar", "strap") and self.hand.type != "two-finger":
            raise ValueError(
                f"hand: type: a loop ([object] shape = {self.object.shape!r}) is verified around two "
                f'fingers at (+-d_mn/2, 0): type must be "two-finger", got {self.hand.type!r}'
            )
        return self

    @model_validator(mode="after")
    def _closed_form_names_the_object(self):
        if self.closed_form is None:
            return self
        shape = self.object.shape
        allowed = CLOSED_FORMS[self.closed_form]
        if shape not in allowed or (shape == "n_bar" and self.object.n != 4):
            derived = " or ".join(f'shape = "{s}"' for s in allowed)
            if self.closed_form == "four-bar":
                derived += " with n = 4"
            got = f"shape {shape!r}" + (f" with n = {self.object.n}" if shape == "n_bar" else "")
            raise ValueError(f"closed_form: {self.closed_form!r} was derived for [object] {derived}, got {got}")
        return self


_TABLES: dict[str, type[BaseModel]] = {
    "object": ObjectTable,
    "soft": SoftTable,
    "hand": HandTable,
    "pose": PoseTable,
    "grid": GridTable,
    "sweep": SweepTable,
    "gravity": GravityTable,
}
_UNIONS = {
    "object": (_OBJECT_MODELS, "shape", _shape_tag),
    "soft": (_SOFT_MODELS, "shape", _soft_tag),
    "hand": (_HAND_MODELS, "type", _type_tag),
}


# ------------------------------------------------------------------------------------- messages
_REPR = reprlib.Repr()
_REPR.maxstring, _REPR.maxother, _REPR.maxlong, _REPR.maxlist, _REPR.maxdict = 60, 60, 40, 6, 6


def _short(value: Any) -> str:
    return _REPR.repr(value)


def _keys(model: type[BaseModel]) -> list[str]:
    own = set(vars(model).get("__annotations__", {}))  # the model's own keys first, then its base's
    items = sorted(model.model_fields.items(), key=lambda kv: kv[0] not in own)
    return [f.alias or name for name, f in items]


def _field(model: type[BaseModel], key: str):
    for name, f in model.model_fields.items():
        if (f.alias or name) == key:
            return f
    return None


def _what(model: type[BaseModel] | None, key: str) -> str:
    """What ``key`` of ``model`` allows, for a message."""
    f = None if model is None else _field(model, key)
    if f is not None and f.description:
        return f.description
    described = None if f is None else _inner_description(f.annotation)
    if described:
        return described
    if f is not None and isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel):
        return f"a table ([{key}] with {', '.join(_keys(f.annotation))})"
    return "a valid value"


def _inner_description(annotation: Any) -> str | None:
    """The description of a ``Field`` inside an ``Annotated`` in ``annotation`` (e.g. ``Length | None``)."""
    for meta in getattr(annotation, "__metadata__", ()):
        if getattr(meta, "description", None):
            return meta.description
    for arg in typing.get_args(annotation):
        found = _inner_description(arg)
        if found:
            return found
    return None


def _table_description(table: str) -> str:
    if table in _UNIONS:
        models, tag, _ = _UNIONS[table]
        names = ", ".join(k for k in models if k not in ("empty", "offset"))
        return f"a table ([{table}] with {tag} = one of {names})"
    return f"a table ([{table}] with {', '.join(_keys(_TABLES[table]))})"


def _union_message(table: str, value: Any) -> str:
    """Why the ``[object]``/``[soft]``/``[hand]`` value selects none of its models."""
    models, tag, _ = _UNIONS[table]
    if not isinstance(value, dict):
        return f"{table}: must be {_table_description(table)}, got {_short(value)}"
    names = [k for k in models if k not in ("empty", "offset")]
    if table == "soft":
        names.append("or offset = thickness (mm)")
    if tag in value:
        return f"{tag}: must be one of {', '.join(names)}, got {_short(value[tag])}"
    if table == "hand":
        return f"missing key 'type': one of {', '.join(names)}"
    return f"give 'shape' (one of {', '.join(names)}) or 'wkt'"


def _one_error(source: str, err: Mapping[str, Any]) -> str:
    loc, etype = tuple(err["loc"]), err["type"]
    if not loc:  # the whole file (a model-level check)
        return f"{source}: {_error_text(err)}"
    top = loc[0]
    if top == "obstacle" and len(loc) >= 2 and isinstance(loc[1], int):  # an [[obstacle]] table
        where, rest = f"{source} [[obstacle]] {loc[1] + 1}", loc[2:]
        if not rest:
            if etype in ("model_type", "model_attributes_type", "dict_type"):
                keys = ", ".join(_keys(ObstacleSpec))
                return f"{where}: must be a table (with {keys}), got {_short(err.get('input'))}"
            return f"{where}: {_error_text(err)}"
        key = str(rest[0])
        if etype == "extra_forbidden":
            return f"{where}: {_unknown(key, ObstacleSpec, '[[obstacle]]')}"
        return f"{where}: {key}: must be {_what(ObstacleSpec, key)}, got {_short(err.get('input'))}"
    if top not in _TABLES:  # a top-level key
        if etype == "extra_forbidden":
            return f"{source}: {_unknown(top, ScenarioModel, 'the top level')}"
        if etype == "missing":
            return f"{source}: missing table [{top}]"
        return f"{source}: {top}: must be {_what(ScenarioModel, top)}, got {_short(err.get('input'))}"
    where = f"{source} [{top}]"
    rest = loc[1:]
    if not rest and etype == "missing":
        return f"{source}: missing table [{top}]"
    model: type[BaseModel] | None = None
    if top in _UNIONS:
        models = _UNIONS[top][0]
        if not rest or etype.startswith("union_tag"):
            if not isinstance(err.get("input"), dict):
                return f"{source}: {_union_message(top, err.get('input'))}"
            return f"{where}: {_union_message(top, err.get('input'))}"
        model, rest = models.get(rest[0]), rest[1:]
    else:
        model = _TABLES[top]
    if not rest and etype in ("model_type", "model_attributes_type", "dict_type"):
        return f"{source}: {top}: must be {_table_description(top)}, got {_short(err.get('input'))}"
    # Walk nested tables (the fingers of a hand: finger[i].key).
    path = []
    while len(rest) > 1 and model is not None:
        f = _field(model, rest[0])
        inner = _list_item_model(f)
        if inner is None or not isinstance(rest[1], int):
            break
        path.append(f"{rest[0]}[{rest[1]}]")
        model, rest = inner, rest[2:]
    prefix = ".".join(path)
    if not rest:  # an error about a whole nested table (finger[i] not a table, or a model check)
        if etype in ("model_type", "model_attributes_type", "dict_type"):
            keys = ", ".join(_keys(model)) if model is not None else ""
            return f"{where}: {prefix}: must be a table (with {keys}), got {_short(err.get('input'))}"
        text = _error_text(err)
        return f"{where}: {prefix + '.' if prefix else ''}{text}"
    key = str(rest[0])
    name = f"{prefix}.{key}" if prefix else key
    if etype == "extra_forbidden":
        return f"{where}: {_unknown(key, model, f'[{top}]', prefix)}"
    if etype == "missing":
        return f"{where}: missing key {name!r}: {_what(model, key)}"
    if len(rest) > 1 and isinstance(rest[1], int):  # an element of an array such as origin = [x, y]
        return f"{where}: {name}: must be {_what(model, key)}, got element {rest[1]} = {_short(err.get('input'))}"
    return f"{where}: {name}: must be {_what(model, key)}, got {_short(err.get('input'))}"


def _list_item_model(f) -> type[BaseModel] | None:
    if f is None:
        return None
    args = getattr(f.annotation, "__args__", ())
    for a in args:
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
    return None


def _unknown(key: str, model: type[BaseModel] | None, where: str, prefix: str = "") -> str:
    allowed = _keys(model) if model is not None else []
    name = f"{prefix}.{key}" if prefix else key
    close = difflib.get_close_matches(key, allowed, n=1)
    if close:
        return f"unknown key {name!r}; did you mean {close[0]!r}?"
    return f"unknown key {name!r}; allowed: {', '.join(allowed)}"


def _error_text(err: Mapping[str, Any]) -> str:
    ctx = err.get("ctx") or {}
    if "error" in ctx:
        return str(ctx["error"])
    return err["msg"]


def format_validation_error(source: str, exc: ValidationError) -> str:
    """One line for a scenario file's validation error: ``"<file> [table]: key: what is wrong, allowed"``.

    Parameters
    ----------
    source : str
        The file, for the message.
    exc : pydantic.ValidationError
        The error of :meth:`ScenarioModel.model_validate`.

    Returns
    -------
    str
        The first error's message, then the number of further errors, on one line.
    """
    # An unknown key first: a misspelt key also makes the key it stands for missing.
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    first = _one_error(source, errors[0]) if errors else f"{source}: invalid scenario"
    first = " ".join(first.split())  # one line, whatever the input held
    more = len(errors) - 1
    return first + (f" (and {more} more error{'s' if more > 1 else ''})" if more > 0 else "")


def validate_scenario(data: dict, source: str) -> ScenarioModel:
    """Validate a parsed scenario file.

    Parameters
    ----------
    data : dict
        The TOML document (``tomllib.loads``).
    source : str
        The file it came from, for messages.

    Returns
    -------
    ScenarioModel
        The validated, immutable scenario (lengths mm, angles degrees).

    Raises
    ------
    ScenarioError
        One line naming the file, the table and the key.

    Examples
    --------
    >>> validate_scenario({"object": {"shape": "disc", "radius": 5}, "hand": {"type": "two-finger",
    ...                    "r_rigid": 1, "r_sof": 2}}, "s.toml")
    Traceback (most recent call last):
    ...
    verify.schema.ScenarioError: s.toml [hand]: unknown key 'r_sof'; did you mean 'r_soft'?
    """
    try:
        return ScenarioModel.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_validation_error(source, exc)) from None
