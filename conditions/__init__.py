"""Closed-form sufficient conditions of Kim, Maeda and Komiyama for caging-based grasping.

Pure Python. Every function returns, for the swept hand parameter (``d_mn`` or
``d_tip``, mm), the interval where the rigid-part caging condition holds, the
interval where the soft-part deformation condition holds, and their
intersection (the grasp range), each end with the equation that binds it.

Modules
-------
cross
    Cross-shaped object covered with a soft part, two-fingered rigid hand (Eqs. 11-22).
four_bar
    Four-bar closed loop, fingers with soft layers (Eqs. 23-25, 44-49).
string_bodies
    Two cuboids connected by a string, parallel gripper with soft parts (Eqs. 26-40).
strap
    A strap (infinite-bar loop) around two soft-layered fingers: our closed form, not the paper's.
"""

from conditions.cross import CrossParameters, cross_conditions
from conditions.four_bar import FourBarParameters, four_bar_conditions
from conditions.interval import ConditionRanges, Interval
from conditions.strap import StrapParameters, strap_conditions
from conditions.string_bodies import CuboidStringParameters, cuboid_string_conditions

__all__ = [
    "ConditionRanges",
    "Interval",
    "CrossParameters",
    "cross_conditions",
    "FourBarParameters",
    "four_bar_conditions",
    "CuboidStringParameters",
    "cuboid_string_conditions",
    "StrapParameters",
    "strap_conditions",
]
