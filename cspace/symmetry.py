"""Rotational symmetry of an object about its reference point, detected and checked.

An object that coincides with itself after a turn of ``360/k`` degrees about
its reference point occupies the same region at ``theta`` and ``theta + 360/k``,
so its configuration space is periodic in theta with period ``360/k``. The
order ``k`` is found by trying the candidates that the vertex count allows and
checking each by geometry; nothing is assumed.
"""

from __future__ import annotations

import shapely
import shapely.affinity

from cspace.tolerances import SYMMETRY_TOLERANCE_MM

__all__ = ["rotational_symmetry", "is_invariant"]


def is_invariant(geom, angle_deg: float) -> bool:
    """Whether ``geom`` turned by ``angle_deg`` degrees about the origin coincides with itself.

    Coinciding means lying within :data:`cspace.tolerances.SYMMETRY_TOLERANCE_MM` of each other both
    ways: a distance test, so a thin feature of no area that breaks the
    symmetry is not overlooked.
    """
    turned = shapely.affinity.rotate(geom, angle_deg, origin=(0.0, 0.0))
    eps = SYMMETRY_TOLERANCE_MM
    return bool(geom.buffer(eps, quad_segs=2).covers(turned) and turned.buffer(eps, quad_segs=2).covers(geom))


def rotational_symmetry(*geoms, max_order: int = 360) -> int:
    """Largest ``k <= max_order`` such that every geometry is invariant under a ``360/k`` degree turn.

    Parameters
    ----------
    *geoms : Polygon or MultiPolygon
        The object's parts (rigid and soft), in the object's frame (mm).
    max_order : int
        Largest order tried.

    Returns
    -------
    int
        The symmetry order; 1 when the object has no rotational symmetry.

    Examples
    --------
    >>> from cspace.shapes import cross, rectangle
    >>> rotational_symmetry(cross(80, 80, 16, 16)), rotational_symmetry(rectangle(30, 20))
    (4, 2)
    >>> rotational_symmetry(cross(80, 80, 16, 16), cross(100, 100.4, 35.6, 38.2))
    2
    """
    counts = []
    for g in geoms:
        simple = g.simplify(0.0)
        rings = shapely.get_rings(shapely.get_parts(simple))
        counts.append(sum(len(shapely.get_coordinates(r)) - 1 for r in rings))
    for k in range(min(max_order, max(counts)), 1, -1):
        if any(n % k for n in counts):
            continue
        if all(is_invariant(g, 360.0 / k) for g in geoms):
            return k
    return 1
