"""The object kinds, one folder each, and the registry that maps a scenario to its kind.

- :mod:`verify.kinds.polygon`: rigid polygons with a soft part among fingers, (x, y, theta);
- :mod:`verify.kinds.four_bar`: the four-bar loop, (x, y, theta, phi);
- :mod:`verify.kinds.n_bar`: loops of n links and the strap, by branch-and-bound;
- :mod:`verify.kinds.string_bodies`: bodies on a string in a parallel gripper's jaw window.

Each folder owns everything about its kind (verifier, check, refinement, energy, figures...) and
fills in :class:`verify.interface.Verifier`. Nothing outside this package imports a kind: the rest
of the product asks :func:`kind_of` which kind a scenario is, and :func:`verifier_class` for its
verifier, which is imported on first use (so that reading a scenario loads no kernel).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

__all__ = ["KindEntry", "KINDS", "kind_of", "verifier_class"]


@dataclass(frozen=True)
class KindEntry:
    """One registered kind: where its verifier is and which scenarios it serves.

    Attributes
    ----------
    target : str
        ``"module:class"`` of its verifier.
    hand_types : tuple of str
        ``[hand] type`` values that select this kind whatever the object.
    object_shapes : tuple of str
        ``[object] shape`` values that select this kind.
    """

    target: str
    hand_types: tuple[str, ...] = ()
    object_shapes: tuple[str, ...] = ()


#: Object kind -> its entry, in the order a scenario is matched; the last (``polygon``) takes the rest.
KINDS = {
    "string_bodies": KindEntry("verify.kinds.string_bodies:StringBodiesVerifier", hand_types=("parallel-gripper",)),
    "four_bar": KindEntry("verify.kinds.four_bar:FourBarVerifier", object_shapes=("four_bar",)),
    "n_bar": KindEntry("verify.kinds.n_bar:NBarVerifier", object_shapes=("n_bar", "strap")),
    "polygon": KindEntry("verify.kinds.polygon:PolygonVerifier"),
}
_DEFAULT = "polygon"


def kind_of(hand_type: str | None, object_shape: str | None) -> str:
    """The kind that serves a scenario with this ``[hand] type`` and ``[object] shape``.

    >>> kind_of("two-finger", "cross"), kind_of("parallel-gripper", "cuboids"), kind_of("fingers", "strap")
    ('polygon', 'string_bodies', 'n_bar')
    """
    for name, entry in KINDS.items():
        if hand_type in entry.hand_types or object_shape in entry.object_shapes:
            return name
    return _DEFAULT


def verifier_class(kind: str):
    """The verifier class registered for ``kind`` (imported on first use)."""
    entry = KINDS.get(kind)
    if entry is None:
        raise ValueError(f"no verifier for object kind {kind!r}; known: {', '.join(KINDS)}")
    module, _, name = entry.target.partition(":")
    return getattr(importlib.import_module(module), name)
