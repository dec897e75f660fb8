"""Configuration-space geometry: object shapes, hands, and the (x, y, theta) grids built from them.

Lengths are mm, angles degrees. Importing :mod:`cspace` loads neither numpy nor shapely: the names
below are imported on first use, so that :class:`cspace.errors.CagingError` is cheap to import.
"""

# First: numba's cache folder for a read-only install (NUMBA_CACHE_DIR), before any kernel imports numba.
from cspace import config  # noqa: F401
from cspace.errors import CagingError

__all__ = ["CagingError", "Finger", "Hand", "three_finger_hand", "two_finger_hand", "GeometryError", "ObjectModel"]

_LAZY = {
    "Finger": "cspace.hands",
    "Hand": "cspace.hands",
    "three_finger_hand": "cspace.hands",
    "two_finger_hand": "cspace.hands",
    "GeometryError": "cspace.shapes",
    "ObjectModel": "cspace.shapes",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'cspace' has no attribute {name!r}")
