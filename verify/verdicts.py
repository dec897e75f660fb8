"""The types every verifier shares: a verdict, a budget, a witness, a check result and a bracket.

Every object kind (:mod:`verify.kinds`) answers the same questions with these
types, so that the sweep (:mod:`verify.sweeps`), the report (:mod:`verify.report`)
and the command line never ask which kind they hold. Lengths are mm and angles
degrees throughout.

A verdict is certified: ``proven`` and ``refuted`` are proofs (never wrong at
any resolution), ``unknown`` says that the resolution or the budget could not
decide. Eq. 10 as printed has a fourth value, ``empty at this resolution``,
which is *not* a proof (see :mod:`verify.kinds.polygon`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

from cspace.tolerances import (
    DEFAULT_BUDGET_BOXES,
    DEFAULT_BUDGET_CELLS,
    DEFAULT_BUDGET_LEVELS,
    DEFAULT_BUDGET_SECONDS,
    DEFAULT_MEMORY_BUDGET_GB,
)

__all__ = [
    "Verdict",
    "PROVEN",
    "REFUTED",
    "UNKNOWN",
    "EMPTY_AT_RESOLUTION",
    "NOT_APPLICABLE",
    "conjunction",
    "decide_grasp",
    "Budget",
    "Witness",
    "CheckResult",
    "Bracket",
    "Settled",
    "Limit",
    "LIMITS",
    "COMMON_KEYS",
    "Label",
]


class Verdict(StrEnum):
    """A certified verdict; its value is the string written in text and JSON output."""

    PROVEN = "proven"
    REFUTED = "refuted"
    UNKNOWN = "unknown"
    #: Eq. 10 as printed: no enclosed component was found at this resolution. Not a proof.
    EMPTY_AT_RESOLUTION = "empty at this resolution"
    #: The statement does not apply to this scenario (a closed form on a hand it was not derived for).
    NOT_APPLICABLE = "not applicable"

    def __bool__(self) -> bool:
        """Refused: every verdict is a non-empty string, so ``if verdict:`` would hold even when refuted.

        >>> bool(Verdict.REFUTED)
        Traceback (most recent call last):
        ...
        TypeError: a Verdict is not a truth value: compare it, e.g. verdict == Verdict.PROVEN ('refuted' here)
        """
        raise TypeError(
            f"a Verdict is not a truth value: compare it, e.g. verdict == Verdict.PROVEN ({self.value!r} here)"
        )


PROVEN, REFUTED, UNKNOWN = Verdict.PROVEN, Verdict.REFUTED, Verdict.UNKNOWN
EMPTY_AT_RESOLUTION, NOT_APPLICABLE = Verdict.EMPTY_AT_RESOLUTION, Verdict.NOT_APPLICABLE

#: Verdict keys that every kind reports, in this order: the grasp and its two conditions.
COMMON_KEYS = ("rigid_caging", "soft_deformation", "grasp")


class Limit(StrEnum):
    """What stopped a refinement, or kept a bracket wider than the tolerance (:attr:`Bracket.limited_by`).

    Its value is the string written in text and JSON output.
    """

    CELL_BUDGET = "cell budget"
    TIME_LIMIT = "time limit"
    RESOLUTION = "resolution"
    BOX_BUDGET = "box budget"
    POLYGONIZATION_ERROR = "polygonization error"
    FLOATING_POINT = "floating point"
    MEMORY_BUDGET = "memory budget"


#: The values of :class:`Limit`, in its order.
LIMITS = tuple(str(m) for m in Limit)


class Label(str):
    """A verdict's label: its text (this string) and ``column``, its short name in tables.

    >>> label = Label("rigid-part caging (Eqs. 7-9)", "cage")
    >>> label, label.column
    ('rigid-part caging (Eqs. 7-9)', 'cage')
    """

    column: str

    def __new__(cls, text: str, column: str):
        """The label ``text`` whose table column is ``column``."""
        label = super().__new__(cls, text)
        label.column = column
        return label

    def __reduce__(self):
        return (Label, (str(self), self.column))


def conjunction(*verdicts: str) -> Verdict:
    """The verdict of "all of these hold".

    Refuted when one is refuted, proven when all are proven, otherwise unknown.

    >>> conjunction("proven", "unknown"), conjunction("proven", "refuted"), conjunction("proven")
    (<Verdict.UNKNOWN: 'unknown'>, <Verdict.REFUTED: 'refuted'>, <Verdict.PROVEN: 'proven'>)
    """
    if REFUTED in verdicts:
        return REFUTED
    return PROVEN if all(v == PROVEN for v in verdicts) else UNKNOWN


def decide_grasp(verdict: dict, reasons: dict) -> None:
    """Set ``verdict["grasp"]`` (in place): rigid-part caging and soft-part deformation together."""
    verdict["grasp"] = conjunction(verdict["rigid_caging"], verdict["soft_deformation"])
    reasons["grasp"] = "rigid-part caging and soft-part deformation together"


@dataclass(frozen=True)
class Budget:
    """What one check or one refinement may spend.

    Budgets count cells (or boxes), not only seconds, so that a verdict does not
    depend on how busy the machine is; ``seconds`` is a last resort.

    Attributes
    ----------
    memory_gb : float
        Largest grid a check may allocate, GB; a larger one is refused with a
        clear error (``cspace.grid.GridTooLargeError``).
    cells : int
        Cells (or boxes of poses, or branch-and-bound boxes) a refinement may
        split or visit, per settled verdict.
    levels : int
        How many times a refinement may halve a cell of the check's grid (mm and
        degrees), or how many levels of boxes a kind may descend.
    seconds : float
        Wall time a single check or refinement may take, s (``inf``: the kind's default).
    boxes : int
        Boxes a branch-and-bound search may examine (loops of n links).
    """

    memory_gb: float = DEFAULT_MEMORY_BUDGET_GB
    cells: int = DEFAULT_BUDGET_CELLS
    levels: int = DEFAULT_BUDGET_LEVELS
    seconds: float = DEFAULT_BUDGET_SECONDS
    boxes: int = DEFAULT_BUDGET_BOXES

    def __post_init__(self):
        for name in ("memory_gb", "seconds"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v) or v <= 0:
                raise ValueError(f"budget {name} must be a number > 0, got {v!r}")
        for name in ("cells", "levels", "boxes"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"budget {name} must be an integer >= 0, got {v!r}")

    def scaled(self, *, cells: float = 1.0, levels: int = 0) -> Budget:
        """The same budget with ``cells`` times the cells and ``levels`` more levels."""
        return Budget(self.memory_gb, int(self.cells * cells), self.levels + levels, self.seconds, self.boxes)


@dataclass(frozen=True)
class Witness:
    """A configuration, or a path of configurations, that proves a verdict.

    It is re-checkable exactly: each point is a configuration of the object
    (coordinates named with their units in ``axes``), and ``clearance_mm`` is the
    exact distance the verifier measured there (negative: overlap).

    Attributes
    ----------
    proves : str
        What it proves, e.g. ``"rigid_caging refuted: escape path"``.
    axes : tuple of str
        Names of the coordinates, with units: ``("x_mm", "y_mm", "theta_deg")``,
        ``("x_mm", "y_mm", "theta_deg", "phi_deg")``, ...
    points : tuple of tuple of float
        One point (a configuration) or several (a path, in order).
    clearance_mm : float or None
        The exact clearance at the configuration (the least along a path), mm.
    extra : dict
        Kind-specific values (JSON-ready).
    """

    proves: str
    axes: tuple[str, ...]
    points: tuple[tuple[float, ...], ...]
    clearance_mm: float | None = None
    extra: dict = field(default_factory=dict)

    @property
    def is_path(self) -> bool:
        """Whether this is a path (more than one configuration)."""
        return len(self.points) > 1

    def to_dict(self) -> dict:
        """JSON form: ``proves``, ``kind`` (configuration or path), ``axes``, ``points``, ``clearance_mm``."""
        doc = {
            "proves": self.proves,
            "kind": "path" if self.is_path else "configuration",
            "axes": list(self.axes),
            "points": [[float(v) for v in p] for p in self.points],
            "clearance_mm": self.clearance_mm,
        }
        doc.update(self.extra)
        return doc


@dataclass
class CheckResult:
    """The verdicts of one kind at one hand setting, in the one shape every kind shares.

    Attributes
    ----------
    scenario, kind, parameter : str
        The scenario's name, its object kind (``polygon``, ``four_bar``,
        ``n_bar``, ``string_bodies``) and the swept hand parameter's name.
    d : float
        The hand parameter, mm.
    verdict : dict of str to Verdict
        The kind's verdict keys (:attr:`verify.interface.Verifier.verdict_keys`);
        always ``rigid_caging``, ``soft_deformation`` and ``grasp``.
    reasons : dict of str to str
        One sentence per verdict saying what decided it.
    seconds : float
        Wall time, s.
    resolution : dict
        The finest cells (or boxes) behind the verdicts: ``cell_mm``, ``cell_deg``.
    witnesses : dict of str to Witness
        Configurations or paths that prove verdicts, by verdict key.
    closed_form : dict or None
        The paper's closed form at ``d``: ``applies`` (bool), ``reason`` when it
        does not, else ``rigid_caging``, ``soft_deformation``, ``grasp`` (bool:
        the sufficient condition holds) and ``grasp_range`` (text).
    details : dict
        Kind-specific values (JSON-ready), written under the key named by the
        kind in the JSON form (e.g. ``"polygon": {...}``).
    native : object
        The kind's own result with its arrays (not in the JSON form), for figures.
    """

    scenario: str
    kind: str
    parameter: str
    d: float
    verdict: dict
    reasons: dict
    seconds: float
    resolution: dict = field(default_factory=dict)
    witnesses: dict = field(default_factory=dict)
    closed_form: dict | None = None
    details: dict = field(default_factory=dict)
    native: object = field(default=None, repr=False)
    #: Keys of ``details`` that older releases wrote at the top level of the JSON; kept there too.
    legacy_keys: tuple = field(default=(), repr=False)

    def __str__(self) -> str:
        """One line: the setting and every verdict (``print(result)``; the details are in :meth:`to_dict`).

        >>> r = CheckResult("cross", "polygon", "d_mn", 65.0, {"rigid_caging": PROVEN, "grasp": REFUTED}, {}, 0.5)
        >>> print(r)
        cross at d_mn = 65 mm: rigid_caging proven, grasp refuted (0.50 s)
        """
        verdicts = ", ".join(f"{k} {Verdict(v).value if isinstance(v, str) else v}" for k, v in self.verdict.items())
        return f"{self.scenario} at {self.parameter} = {self.d:g} mm: {verdicts} ({self.seconds:.2f} s)"

    def to_dict(self) -> dict:
        """The JSON document of ``caging-verify check --json``: the same keys for every kind."""
        doc = {
            "scenario": self.scenario,
            "kind": self.kind,
            "parameter": self.parameter,
            "d": self.d,
            "unit": "mm",
            "angle_unit": "deg",
            "verdict": {k: str(v) for k, v in self.verdict.items()},
            "reasons": dict(self.reasons),
            "seconds": round(self.seconds, 4),
            "resolution": dict(self.resolution),
            "witnesses": {k: w.to_dict() for k, w in self.witnesses.items()},
            "closed_form": self.closed_form,
            self.kind: self.details,
        }
        for key in self.legacy_keys:
            doc.setdefault(key, self.details[key])
        return doc

    def to_json(self) -> str:
        """The text of ``caging-verify check --json`` (:meth:`to_dict` as indented JSON)."""
        import json

        return json.dumps(self.to_dict(), indent=2, allow_nan=False)


@dataclass(frozen=True)
class Settled:
    """What a refinement decided of one verdict at one setting (:meth:`verify.interface.Verifier.settle`).

    ``limited_by`` names what stopped it when it stays undecided (one of :data:`LIMITS`).
    """

    verdict: Verdict
    reason: str
    cell_mm: float | None = None
    cell_deg: float | None = None
    limited_by: Limit | None = None
    witness: Witness | None = None


@dataclass
class Bracket:
    """Where a verdict changes: ``v_lo`` at ``lo``, ``v_hi`` at ``hi`` (mm); the change lies inside.

    Both ends are proofs, except where one end rests on Eq. 10's "empty at this
    resolution": the bracket is then *one-sided*: the verdict is proven at its
    proven end, and not proven beyond it (``hi`` is where the evidence ran out).

    Attributes
    ----------
    key : str
        The verdict.
    kind : str
        ``"lower"`` (refuted below, proven above: the lower end of the range
        where the statement holds) or ``"upper"`` (proven below, refuted above).
    lo, hi : float
        The bracket, mm.
    v_lo, v_hi : str
        The verdicts at ``lo`` and ``hi``.
    finest_cell_mm, finest_cell_deg : float
        The finest cells (or boxes) any check of this bracket used.
    checks : int
        Checks made to reach it.
    witness : str
        What decided the end where the statement fails.
    limited_by : str or None
        Why the bracket is wider than the tolerance (one of :data:`LIMITS`), or None.
    monotone : bool
        The kind declares this verdict monotone in d: it holds on the whole
        side of the bracket where it is proven, not only at the end.
    end_witnesses : dict
        JSON-ready witnesses at ``lo`` and ``hi``, where the kind has them.
    """

    key: str
    kind: str
    lo: float
    hi: float
    v_lo: str
    v_hi: str
    finest_cell_mm: float | None = None
    finest_cell_deg: float | None = None
    checks: int = 0
    witness: str = ""
    limited_by: Limit | None = None
    monotone: bool = False
    end_witnesses: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        """``rigid_caging_upper`` and the like."""
        return f"{self.key}_{self.kind}"

    @property
    def width(self) -> float:
        """``hi - lo``, mm."""
        return self.hi - self.lo

    @property
    def one_sided(self) -> bool:
        """Whether one end is no proof (Eq. 10's "empty at this resolution")."""
        return EMPTY_AT_RESOLUTION in (self.v_lo, self.v_hi)

    @property
    def proven_end(self) -> float:
        """The end whose verdict is a proof (for a one-sided bracket), mm."""
        return self.hi if self.v_lo == EMPTY_AT_RESOLUTION else self.lo

    def to_dict(self) -> dict:
        """JSON form: ``lo``, ``hi``, ``width``, the verdicts at the ends and how the bracket was reached."""
        doc = {
            "key": self.key,
            "kind": self.kind,
            "lo": self.lo,
            "hi": self.hi,
            "width": self.width,
            "v_lo": str(self.v_lo),
            "v_hi": str(self.v_hi),
            "finest_cell_mm": self.finest_cell_mm,
            "finest_cell_deg": self.finest_cell_deg,
            "checks": self.checks,
            "witness": self.witness,
            "limited_by": self.limited_by,
            "one_sided": self.one_sided,
            "monotone": self.monotone,
        }
        if self.one_sided:
            doc["proven_end"] = self.proven_end
            doc["not_proven_beyond"] = self.proven_end
        if self.end_witnesses:
            doc["witnesses"] = self.end_witnesses
        return doc
