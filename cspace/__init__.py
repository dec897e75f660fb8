"""Configuration-space geometry: object shapes, hands, and the (x, y, theta) grids built from them.

Lengths are mm, angles degrees.
"""

from cspace.hands import Finger, Hand, three_finger_hand, two_finger_hand
from cspace.shapes import GeometryError, ObjectModel

__all__ = ["Finger", "Hand", "three_finger_hand", "two_finger_hand", "GeometryError", "ObjectModel"]
