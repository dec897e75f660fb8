"""Shapes, hands and hand-derived truths that several tests share, and seeded random polygons (mm, degrees).

The paper's measurements (Kim, Maeda, Komiyama): the cross of Fig. 10 (Eqs. 18-22), the four-bar loop
of Eq. 25 and the cuboids on a string of Eqs. 39-40. Ours: the C-ring with a slot, discs, one finger
at the origin, the three-fingered disc (``disc-3f``) by hand, a PNG mask of a disc, and star-shaped
random polygons drawn from a seed.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Point, Polygon, box

from cspace import shapes
from cspace.hands import Finger, Hand, two_finger_hand
from cspace.shapes import ObjectModel

# ------------------------------------------------------------------------------ the paper's cross
#: The rigid cross: arms W1 and W2 long, t1 and t2 wide (Fig. 10).
CROSS_RIGID = dict(W1=79.2, W2=79.2, t1=15.8, t2=15.8)
#: The soft cross around it.
CROSS_SOFT = dict(W3=99.7, W4=100.4, t3=35.6, t4=38.2)
#: The keyword arguments of ``conditions.cross.CrossParameters`` for the paper's cross and fingers (r = 7 mm).
CROSS_PARAMETERS = dict(r=7, **CROSS_RIGID, **CROSS_SOFT)


def paper_cross():
    """The paper's rigid cross, centred on the origin (a shapely polygon)."""
    return shapes.cross(*CROSS_RIGID.values())


def paper_soft_cross():
    """The paper's soft cross, centred on the origin."""
    return shapes.cross(*CROSS_SOFT.values())


# ------------------------------------------------------------------------- the paper's four-bar loop
#: Eq. 25: links a = 79.9 mm of half-thickness t = 3.7 mm, fingers r_rigid = 7, r_soft = 10.5 mm.
FOUR_BAR = dict(a=79.9, t=3.7, r_rigid=7.0, r_soft=10.5)


def four_bar_loop():
    """The paper's loop as the four-bar verifier's model (``cspace.loops.FourBarLoop``)."""
    from cspace.loops import FourBarLoop

    return FourBarLoop(FOUR_BAR["a"], FOUR_BAR["t"])


def four_bar_hand():
    """The paper's two fingers for the loop: rigid 7 mm, soft 10.5 mm."""
    return two_finger_hand(FOUR_BAR["r_rigid"], FOUR_BAR["r_soft"])


def four_bar_polygon(alpha_deg: float = 30.0):
    """The paper's loop frozen at joint angle ``alpha_deg`` as one polygon with a hole."""
    return shapes.four_bar_loop(FOUR_BAR["a"], FOUR_BAR["t"], alpha_deg)


# ------------------------------------------------------------------- the paper's cuboids on a string
#: Eqs. 39-40: cuboids a x b x c on a string of radius r_string; jaws L high, T thick; soft offset.
CUBOIDS = dict(a=25.1, b=45.1, c=55.2, r_string=2.5, L=30.7, T=20.0, soft_offset=4.8)


# ------------------------------------------------------------------------------------ our shapes
def c_ring(gap: float, outer: float = 20.0, inner: float = 14.0):
    """Annulus (radii in mm) with a straight slot of width ``gap`` cut along +x."""
    ring = Point(0, 0).buffer(outer, quad_segs=32).difference(Point(0, 0).buffer(inner, quad_segs=32))
    return ring.difference(box(0, -gap / 2, outer + 5, gap / 2))


def c_ring_model(gap: float, outer: float = 20.0, inner: float = 14.0) -> ObjectModel:
    """:func:`c_ring`, rigid throughout; its circles are inscribed, within ``outer (1 - cos(pi/128))``."""
    ring = c_ring(gap, outer, inner)
    return ObjectModel(ring, ring, polygonization_error=outer * (1 - math.cos(math.pi / 128)), name="c-ring")


def one_finger(r: float) -> Hand:
    """One rigid disc finger of radius ``r`` at the origin (it does not move with the hand parameter)."""
    return Hand((Finger((0.0, 0.0), (0.0, 0.0), r),))


def disc_model(radius: float, segments: int = 64, soft_offset: float | None = None) -> ObjectModel:
    """A polygonized disc (its error stated), rigid throughout or with a soft layer ``soft_offset`` thick."""
    poly, err = shapes.disc(radius, segments=segments)
    model = ObjectModel(poly, poly, err, name="disc")
    return model if soft_offset is None else model.with_soft(offset=soft_offset)


def write_disc_mask(path, radius_px: int = 80, n: int = 200) -> None:
    """A PNG mask ``n`` x ``n`` pixels of a disc ``radius_px`` pixels about the image's centre."""
    from skimage.io import imsave

    yy, xx = np.mgrid[0:n, 0:n]
    mask = ((xx - (n - 1) / 2) ** 2 + (yy - (n - 1) / 2) ** 2 <= radius_px**2).astype(np.uint8) * 255
    imsave(path, mask, check_contrast=False)


def random_polygon(seed, vertices: tuple[int, int] = (5, 11), radius: tuple[float, float] = (6.0, 20.0)) -> Polygon:
    """A star-shaped polygon about the origin, drawn from ``seed``: the same seed, the same polygon.

    ``vertices = (lo, hi)``: from ``lo`` to ``hi - 1`` vertices; each at a uniform angle (sorted) and a
    uniform distance from ``radius = (lo, hi)`` mm. ``seed`` is an integer, or a ``numpy.random.Generator``
    that the caller goes on drawing from (it is advanced, not copied).
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(*vertices))
    angles = np.sort(rng.uniform(0, 2 * math.pi, n))
    radii = rng.uniform(*radius, n)
    return Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))


# ------------------------------------------------------------------------------- disc-3f by hand
# The built-in scenario disc-3f: a rigid disc R = 20 mm inside a soft disc of R + SOFT = 22 mm, three
# rigid fingers r = 7 mm at radius r_d, 120 degrees apart.
DISC_3F_R, DISC_3F_SOFT, DISC_3F_r = 20.0, 2.0, 7.0
#: q_obj (the centre) is free iff r_d >= R + r.
DISC_3F_FREE_AT = DISC_3F_R + DISC_3F_r
#: The rigid disc is caged iff the gap between two fingers, sqrt(3) r_d - 2 r, is below 2 R.
DISC_3F_CAGED_BELOW = (2 * DISC_3F_R + 2 * DISC_3F_r) / math.sqrt(3)
#: The soft disc fits among the fingers (C'_free has configurations near the centre) iff r_d >= R + SOFT + r.
DISC_3F_SOFT_FITS_AT = DISC_3F_R + DISC_3F_SOFT + DISC_3F_r
#: ... and is caged there (a pocket: C'_free_ICS not empty) while sqrt(3) r_d - 2 r < 2 (R + SOFT).
DISC_3F_SOFT_CAGED_BELOW = (2 * (DISC_3F_R + DISC_3F_SOFT) + 2 * DISC_3F_r) / math.sqrt(3)
