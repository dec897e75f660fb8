"""Closed loops of n equal links around two disc fingers: geometry and certified box bounds.

A loop has ``n >= 4`` rigid links of length ``a`` between joint centres (mm) and
thickness ``2t`` (mm): each link is a capsule, the segment between its joints
inflated by ``t``. The fingers are discs at ``c_+- = (+-d_mn/2, 0)`` (mm). A
link clears a finger of radius ``r`` iff the distance from the finger centre to
the link's segment is at least ``rho = r + t``, so every question below is about
the loop's centre-line polygon and discs of radius ``rho``.

Configurations and the parametrization
--------------------------------------
A configuration is given by the centroid ``c = (cx, cy)`` of the joints (mm)
and the directions ``phi_0 .. phi_{n-2}`` (radians inside the code; degrees at
interfaces) of the first ``n - 1`` links; joint ``k`` is

    p_k = c + a * sum_j W[k, j] u(phi_j),   W[k, j] = [j < k] - (n - 1 - j) / n,

with ``u(phi) = (cos phi, sin phi)``, so that ``p_{k+1} - p_k = a u(phi_k)``
and the joints' mean is ``c``. The last link runs from ``p_{n-1}`` back to
``p_0``; the loop closes (that link has length ``a``) iff

    |S| = 1,   S = sum_{j <= n-2} u(phi_j)                        (closure).

Closure is kept as a constraint, never solved inside a bound: closing a loop
through circle intersections has unbounded derivatives at singular shapes,
whereas everything here is Lipschitz with explicit constants.

Soundness of the box bounds
---------------------------
Let a box have centre ``(c^0, phi^0)`` and half-widths ``(h_x, h_y, h_j)``.
For any configuration in it:

1. ``|u(phi_j) - u(phi_j^0)| = 2 sin(|phi_j - phi_j^0| / 2) <= chord_j``,
   ``chord_j = 2 sin(min(h_j, pi) / 2)`` (the chord of the angle).
2. Joint ``k`` lies within ``e_k = sqrt(h_x^2 + h_y^2) + a sum_j |W[k, j]| chord_j``
   of its position at the centre (triangle inequality on the formula above).
3. The distance from a fixed point to a segment changes by at most
   ``max(|dp|, |dq|)`` when its endpoints move by ``dp``, ``dq`` (every point
   ``(1-s) p + s q`` of the segment moves by at most that much). So link ``i``
   (joints ``i``, ``i+1 mod n``) has, for each finger, a distance within
   ``E_i = max(e_i, e_{i+1})`` of its value at the centre: a box where
   ``dist_centre + E_i + 1e-7 < rho`` holds for some link and finger contains
   no configuration where that link clears that finger (1e-7 mm covers rounding).
   Tighter, first order with an exact remainder: the distance is at most that from
   ``c_f`` to the link's point ``x_s`` at the parameter ``s`` closest at the centre,
   ``x_s = c + a sum_j w_j u(phi_j)``, ``w_j = (1-s) W[i, j] + s W[i+1, j]``, and exactly
   ``u(phi^0 + delta) - u(phi^0) = u'(phi^0) sin(delta) + u(phi^0) (cos(delta) - 1)`` with
   ``|sin delta| <= sin(min(h, pi/2))``, ``cos(delta) - 1`` in ``[cos(min(h, pi)) - 1, 0]``.
   Summing the intervals of each term along the unit vector ``n`` from ``x_s^0`` to
   ``c_f`` and along ``n``'s normal bounds ``|c_f - x_s|`` from above (its two
   components); a box where that bound plus 1e-7 is below ``rho`` is removed.
4. ``|S - S^0| <= sum_j chord_j``, and the same term-wise intervals in the frame of ``S^0``
   bound ``|S|`` from both sides; a box with ``| |S^0| - 1 | > sum_j chord_j + 1e-12``
   contains no closed configuration.
5. A finger's disc inside the loop (winding number of the polygon about its centre
   nonzero, and no edge within ``rho`` of the centre) lies in the convex hull of the
   joints: every point of the open disc has the same nonzero winding number. So
   for every unit vector ``w``, ``max_k p_k . w >= c_f . w + rho``; a box where
   ``max_k (p_k^0 . w + e_k) < c_f . w + rho`` for some direction ``w`` fixed for the box
   contains no surrounding configuration. The directions tried are 16 fixed ones and,
   for each finger, the two unit normals of every link of the box centre's polygon
   (chosen from the centre, so fixed over the box). Where the centre itself has
   ``max_k p_k^0 . w < c_f . w + rho``, the tighter first-order bound is tried too:
   ``p_k . w - p_k^0 . w = dc . w + a sum_j W[k, j] (u(phi_j) - u(phi_j^0)) . w``, each
   term bounded above by the exact identity of rule 3 (``|dc . w| <= h_x |w_x| + h_y |w_y|``).
6. A polygon whose winding number about ``c_f`` is nonzero crosses every ray from
   ``c_f``; a link within ``E_i`` of its centre position can meet the ray's segment
   from ``c_f + rho w`` to ``c_f + (n a / 2 + 1) w`` (beyond it no joint reaches, rule 7)
   only if the centre link is within ``E_i`` of that segment. A box where no link
   can meet one of 8 fixed rays from a finger contains no surrounding configuration.
   With the orientation reduction below, the winding number about ``c_+ = (d/2, 0)`` is
   positive, and is the sum of the signed crossings of any ray from ``c_+``: some link
   crosses it counterclockwise, ``w x u_i > 0`` (a ray through a joint: a slightly turned
   ray crosses positively a link that meets the ray in the limit, with ``w x u_i >= 0``).
   So for ``c_+`` a link counts as meeting the ray only if also ``w x u_i >= 0`` is possible
   in the box: ``w x u(phi_i) <= w x u(phi_i^0) + h_i`` (Lipschitz 1 in ``phi_i``) for
   ``i < n - 1``, and for the last link ``u_{n-1} = -S`` in a closed configuration, with
   ``w x (-S) <= -(w x S^0) + sum_j chord_j``.
7. Every joint of a closed curve of length ``L = n a`` surrounding a disc of
   radius ``rho`` around ``c_f`` that it does not enter lies within
   ``L/2 - rho`` of ``c_f`` (the ray from ``c_f`` away from the joint meets the
   curve at distance >= rho; both arcs between the two points are at least as
   long as their distance), and so does the centroid ``c``: the search domain.

Symmetry reductions (each maps the set of surrounding, clearing, closed
configurations onto itself, so a representative in the reduced domain exists for
each): relabel the links cyclically so that link 0 has the smallest direction
angle in ``[0, 2 pi)`` (then ``phi_0 < pi``: directions summing to zero do not all
lie in ``[pi, 2 pi)``, and ``phi_j >= phi_0``), and reflect in the y and x axes
(the fingers are symmetric; the centroid's signs flip), so ``cx >= 0``, ``cy >= 0``;
and reverse the order of the links (each direction turns by ``pi``; the joints, hence the
centroid, stay), so that the winding number about ``c_+`` is positive (a reflection
negates it, so the reversal comes after the reflections; the cyclic relabelling, last,
changes neither). Relabelling and reversal do not move the centroid.

A box that none of 3-6 removes is split in the dimension with the largest
share of the bounds, or, when some link overlaps a disc at the box centre, in the
dimension with the largest first-order term of that link's distance to that disc
(unless the largest share is over three times larger); the choice of the split
changes which boxes are examined, never what a removed box proves. A refutation (no box left) is a proof that no closed,
surrounding, clearing configuration exists, links allowed to cross each other
(a superset of the physical loops). A witness is a closed configuration
computed exactly (the last direction by circle intersection) whose clearance,
winding numbers and simplicity (links do not cross) are evaluated in float64
at the configuration itself: clearance >= 1e-7 mm, link lengths within 1e-9 mm.

Examples
--------
>>> import numpy as np
>>> p = LoopParameters(n=4, a=10.0, t=1.0)
>>> v = loop_vertices(p, (0.0, 0.0), np.radians([0.0, 90.0, 180.0]))
>>> np.round(v, 6).tolist()
[[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
>>> round(loop_clearance(v, [(-2.0, 0.0), (2.0, 0.0)], rho=2.0), 6)
1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cspace._nbar_kernels import (
    _angle_terms,
    _closure_range,
    _dist_upper,
    _segdist,
    _simple,
    _walk,
    _walk_gap,
    _winding,
)
from cspace.tolerances import STADIUM_RADIUS_NUDGE

__all__ = [
    "LoopParameters",
    "weights",
    "loop_vertices",
    "link_distances",
    "loop_clearance",
    "winding_number",
    "is_simple",
    "box_bounds",
    "box_bounds_affine",
    "finger_centres",
    "stadium_loop",
    "N_HULL_DIRECTIONS",
]

N_HULL_DIRECTIONS = 16


@dataclass(frozen=True)
class LoopParameters:
    """A closed loop of ``n`` equal links.

    Parameters
    ----------
    n : int
        Number of links, ``>= 4``.
    a : float
        Link length between joint centres, mm, ``> 0``.
    t : float
        Half the link thickness, mm, ``> 0``.

    Raises
    ------
    ValueError
        Naming the parameter, for ``n < 4`` (or not an integer), ``a <= 0``, ``t <= 0``
        or a value that is not finite.
    """

    n: int
    a: float
    t: float

    def __post_init__(self):
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 4:
            raise ValueError(f"n (number of links) must be an integer >= 4, got {self.n!r}")
        object.__setattr__(self, "n", int(self.n))
        for name in ("a", "t"):
            v = getattr(self, name)
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be a number in mm, got {getattr(self, name)!r}") from None
            if not math.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be finite and > 0 (mm), got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)

    @property
    def perimeter(self) -> float:
        """Length of the centre-line polygon, ``n a`` (mm)."""
        return self.n * self.a


def weights(n: int) -> np.ndarray:
    """The matrix ``W`` (n x (n-1)) of the joint formula ``p_k = c + a sum_j W[k, j] u(phi_j)``."""
    k = np.arange(n)[:, None]
    j = np.arange(n - 1)[None, :]
    return (j < k).astype(float) - (n - 1 - j) / n


def finger_centres(d: float) -> np.ndarray:
    """Finger centres ``(+-d/2, 0)`` for the opening ``d`` (mm), as a (2, 2) array."""
    return np.array([[-d / 2, 0.0], [d / 2, 0.0]])


def loop_vertices(p: LoopParameters, centroid, phis) -> np.ndarray:
    """Joint positions (n x 2, mm) from the centroid (mm) and the first ``n-1`` directions (radians).

    The loop is closed only when ``|sum_j u(phi_j)| = 1``; this function does not check it.
    """
    phis = np.asarray(phis, dtype=float)
    if phis.shape != (p.n - 1,):
        raise ValueError(f"give n - 1 = {p.n - 1} link directions, got shape {phis.shape}")
    u = np.stack([np.cos(phis), np.sin(phis)], axis=1)
    return np.asarray(centroid, dtype=float)[None, :] + p.a * weights(p.n) @ u


def link_distances(vertices, centres) -> np.ndarray:
    """Distances (mm) from each centre to each link's segment, shape (len(centres), n)."""
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(centres, dtype=float)
    out = np.empty((len(c), len(v)))
    for f in range(len(c)):
        for i in range(len(v)):
            q = v[(i + 1) % len(v)]
            out[f, i] = _segdist(c[f, 0], c[f, 1], v[i, 0], v[i, 1], q[0], q[1])
    return out


def loop_clearance(vertices, centres, rho: float) -> float:
    """Smallest distance (mm) from a centre to a link segment, minus ``rho = r + t`` (mm).

    It is the clearance between the links (capsules of radius ``t``) and discs of
    radius ``r`` at the centres: >= 0 iff no link overlaps a finger.
    """
    return float(link_distances(vertices, centres).min() - rho)


def winding_number(vertices, point) -> int:
    """Winding number of the closed polygon ``vertices`` about ``point`` (0 if it lies on an edge)."""
    v = np.ascontiguousarray(vertices, dtype=float)
    return int(_winding(v, float(point[0]), float(point[1])))


def is_simple(vertices) -> bool:
    """Whether no two non-adjacent links of the closed polygon touch or cross."""
    return bool(_simple(np.ascontiguousarray(vertices, dtype=float)))


def box_bounds(p: LoopParameters, lo, hi, centres):
    """Certified bounds over the box ``lo <= (cx, cy, phi_0..phi_{n-2}) <= hi`` (mm, radians).

    Returns
    -------
    dist_lo, dist_hi : ndarray, shape (len(centres), n)
        For every configuration in the box, the distance from centre ``f`` to link ``i``
        lies in ``[dist_lo[f, i], dist_hi[f, i]]`` (mm, rounding margin excluded).
    s_lo, s_hi : float
        Bounds of ``|sum_j u(phi_j)|`` (closure needs 1).
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    mid = (lo + hi) / 2
    half = (hi - lo) / 2
    v = loop_vertices(p, mid[:2], mid[2:])
    chord = 2 * np.sin(np.minimum(half[2:], math.pi) / 2)
    e = math.hypot(half[0], half[1]) + p.a * np.abs(weights(p.n)) @ chord
    link_e = np.maximum(e, np.roll(e, -1))
    dist = link_distances(v, centres)
    s = math.hypot(np.cos(mid[2:]).sum(), np.sin(mid[2:]).sum())
    return dist - link_e, dist + link_e, s - chord.sum(), s + chord.sum()


# ----------------------------------------------------------------------------- stadium construction
def stadium_loop(p: LoopParameters, d: float, rho: float):
    """An explicit candidate loop: joints on a stadium around both centres, all links of length ``a``.

    The stadium is the boundary of the convex hull of two discs of radius ``R`` about
    ``(+-d/2, 0)`` (mm). Joints are placed from its top point onward, each at chord
    distance ``a`` from the previous one along the stadium; ``R >= sqrt(rho^2 + a^2/4)``
    (a chord of a circle of that radius stays ``rho`` from its centre) is chosen by
    bisection so that the ``n``-th chord returns to the start. Returns the joints
    (n x 2, mm), or ``None`` when even the smallest such stadium is too long for the
    loop. The caller must still evaluate the candidate exactly (clearance, lengths,
    winding, simplicity); this is a construction, not a proof.
    """
    r_min = math.sqrt(rho * rho + p.a * p.a / 4) * (1 + STADIUM_RADIUS_NUDGE)
    g_min = _walk_gap(p.n, p.a, d, r_min)
    if g_min < 0:
        return None
    lo, hi = r_min, r_min
    while _walk_gap(p.n, p.a, d, hi) > 0:
        hi = hi * 2 + p.a
        if hi > 1e7:
            return None
    for _ in range(200):
        mid = (lo + hi) / 2
        if mid in (lo, hi):
            break
        if _walk_gap(p.n, p.a, d, mid) > 0:
            lo = mid
        else:
            hi = mid
    out = np.empty((p.n, 2))
    _walk(p.n, p.a, d, hi, out)
    return out


# ----------------------------------------------------------------------------- affine bounds
def box_bounds_affine(p: LoopParameters, lo, hi, centres):
    """Tighter certified bounds over a box (kernels ``_dist_upper``, ``_closure_range`` of ``cspace._nbar_kernels``).

    Returns ``(dist_hi, s_lo, s_hi)``: an upper bound of each centre-to-link distance (mm,
    shape (len(centres), n)) and bounds of ``|sum_j u(phi_j)|``.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    mid = (lo + hi) / 2
    half = (hi - lo) / 2
    v = loop_vertices(p, mid[:2], mid[2:])
    W = weights(p.n)
    cen = np.asarray(centres, dtype=float)
    m = p.n - 1
    coef, cosv, sinv, snv, cmv = (np.empty(m) for _ in range(5))
    _angle_terms(mid, half, m, cosv, sinv, snv, cmv)
    out = np.empty((len(cen), p.n))
    for f in range(len(cen)):
        for i in range(p.n):
            i2 = (i + 1) % p.n
            out[f, i] = _dist_upper(
                cen[f, 0],
                cen[f, 1],
                v[i, 0],
                v[i, 1],
                v[i2, 0],
                v[i2, 1],
                i,
                i2,
                W,
                p.a,
                half[0],
                half[1],
                coef,
                cosv,
                sinv,
                snv,
                cmv,
            )
    s_lo, s_hi = _closure_range(coef, cosv, sinv, snv, cmv)
    return out, s_lo, s_hi
