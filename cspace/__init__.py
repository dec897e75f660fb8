"""Configuration-space geometry: object shapes, hands, and the (x, y, theta) grids built from them.

Lengths are mm, angles degrees.
"""

# First: numba's cache folder for a read-only install (NUMBA_CACHE_DIR), before any kernel imports numba.
from cspace import config  # noqa: F401
from cspace.hands import Finger, Hand, three_finger_hand, two_finger_hand
from cspace.shapes import GeometryError, ObjectModel

__all__ = ["Finger", "Hand", "three_finger_hand", "two_finger_hand", "GeometryError", "ObjectModel"]
