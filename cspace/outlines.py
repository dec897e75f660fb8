"""Outlines of a user's own object from files: a PNG mask, a DXF drawing, a CSV of points (mm).

Each reader returns a shapely Polygon or MultiPolygon in mm, placed with the
centre of its bounding box at the origin (the reference point of a
configuration, see :mod:`cspace.shapes`), and the largest distance (mm) between
its boundary and the outline it stands for, which the verifier adds to its
error bounds (:class:`cspace.shapes.ObjectModel`), so that a verdict is a proof
about that outline:

- :func:`from_png`: the mask is traced with scikit-image (``measure.find_contours``
  at level 0.5, marching squares through the pixel centres) and simplified with
  ``measure.approximate_polygon``. The error is the simplification's exact
  Hausdorff distance from the traced contour plus one pixel: a verdict holds for
  every object whose outline lies within one pixel of the traced contour, which
  covers the mask's own pixel outline (within half a pixel diagonal, 0.71 px). It is
  the outline at pixel precision, not whatever sub-pixel detail the camera missed.
- :func:`from_dxf`: closed LWPOLYLINE / POLYLINE entities (bulges as circular arcs),
  CIRCLE entities, and closed chains of LINE and ARC entities (read with ezdxf, the
  optional extra ``dxf``); arcs become inscribed polygons whose largest sagitta is
  the error (at most ``arc_error_mm``); straight edges are exact.
- :func:`from_csv`: one closed ring of ``x, y`` rows in mm; exact (error 0).

Rings are combined even-odd (a ring inside another is a hole). Sizes are bounded
(:data:`MAX_FILE_BYTES`, :data:`MAX_PIXELS`, :data:`MAX_POINTS`), and every error is
an :class:`OutlineError` of one line naming the file.
"""

from __future__ import annotations

import csv
import io
import math
import os
import stat
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import MultiPolygon, Polygon

from cspace.errors import CagingError
from cspace.tolerances import OUTLINE_JOIN_TOLERANCE

__all__ = ["OutlineError", "from_png", "from_dxf", "from_csv", "approximation_error", "MAX_FILE_BYTES",
           "MAX_PIXELS", "MAX_POINTS", "resolve"]

#: Largest outline file read, bytes (20 MB).
MAX_FILE_BYTES = 20_000_000
#: Largest PNG mask, pixels (4096 x 4096).
MAX_PIXELS = 4096 * 4096
#: Most points of a CSV ring, or of all rings of a DXF drawing.
MAX_POINTS = 200_000


class OutlineError(CagingError, ValueError):
    """An outline file that cannot be used; the one-line message names the file."""


# ------------------------------------------------------------------------------------------ helpers
def _read_bytes(path: str | os.PathLike, what: str) -> bytes:
    p = os.fspath(path)
    try:
        st = os.stat(p)
    except OSError as exc:
        raise OutlineError(f"{p}: cannot read the {what}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise OutlineError(f"{p}: not a regular file; give a {what}")
    if st.st_size > MAX_FILE_BYTES:
        raise OutlineError(f"{p}: {st.st_size} bytes; a {what} may have at most {MAX_FILE_BYTES} bytes (20 MB)")
    with open(p, "rb") as fh:
        return fh.read(MAX_FILE_BYTES + 1)


def _even_odd(rings: list[np.ndarray], name: str):
    """Rings (each shape (n, 2), mm) combined even-odd, centred on the bounding box; validated."""
    polys = [Polygon(r) for r in rings if len(r) >= 3]
    polys = [shapely.make_valid(p) if not p.is_valid else p for p in polys]
    polys = [p for p in polys if p.area > 0]
    if not polys:
        raise OutlineError(f"{name}: no closed outline of positive area")
    geom = polys[0]
    for p in polys[1:]:
        geom = geom.symmetric_difference(p)
    if geom.geom_type == "GeometryCollection":
        geom = shapely.union_all([g for g in geom.geoms if g.geom_type in ("Polygon", "MultiPolygon")])
    if not isinstance(geom, (Polygon, MultiPolygon)) or geom.is_empty or not geom.is_valid:
        raise OutlineError(f"{name}: the outline is not a valid polygon")
    x0, y0, x1, y1 = geom.bounds
    return shapely.affinity.translate(geom, -(x0 + x1) / 2, -(y0 + y1) / 2).normalize()


def approximation_error(points: np.ndarray, simplified: np.ndarray) -> float:
    """Hausdorff distance between a closed polyline and a simplification keeping a subset of its vertices.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        The closed polyline (first point repeated last), any unit.
    simplified : ndarray, shape (m, 2)
        Its simplification (first point repeated last), whose vertices are vertices of ``points`` in order.

    Returns
    -------
    float
        The largest distance of a point of either polyline from the other (same unit). Each chord of
        ``simplified`` stands for the run of ``points`` between its ends; the distance to one segment is
        convex along a segment, so the run's vertices bound the run, and by continuity every chord point
        has a point of the run at that distance or less.
    """
    idx, j = [], 0
    for v in simplified:
        while j < len(points) and not (points[j][0] == v[0] and points[j][1] == v[1]):
            j += 1
        if j == len(points):
            raise ValueError("simplified is not an ordered subset of points")
        idx.append(j)
    worst = 0.0
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        p, q = points[a], points[b]
        run = points[a:b + 1]
        d = q - p
        L2 = float(d @ d)
        t = np.zeros(len(run)) if L2 == 0 else np.clip(((run - p) @ d) / L2, 0.0, 1.0)
        worst = max(worst, float(np.max(np.hypot(*(run - (p + t[:, None] * d)).T))))
    return worst


# ---------------------------------------------------------------------------------------------- PNG
def from_png(path: str | os.PathLike, mm_per_pixel: float, *, threshold: float = 0.5, invert: bool = False,
             tolerance_px: float = 0.5):
    """Trace a binary image (PNG mask) into a polygon, mm, with its error bound, mm.

    Parameters
    ----------
    path : str or path-like
        A PNG file of at most :data:`MAX_PIXELS` pixels. Grey values (or RGB averaged; an alpha
        channel that is not fully opaque is used alone) are scaled to [0, 1].
    mm_per_pixel : float
        Scale, mm per pixel (> 0): the pixel pitch in x and y.
    threshold : float, keyword-only
        Pixels above it (in [0, 1]) are the object; default 0.5.
    invert : bool, keyword-only
        The object is the pixels at or below ``threshold`` (a dark object on a light background).
    tolerance_px : float, keyword-only
        Tolerance of ``skimage.measure.approximate_polygon``, pixels (>= 0); 0 keeps every traced vertex.

    Returns
    -------
    geometry : Polygon or MultiPolygon
        The traced outline, mm, x to the right and y up (image rows run down), centred on its bounding box.
    error_mm : float
        The simplification's Hausdorff distance from the traced contour plus one pixel, mm
        (see the module docstring for what a verdict then says).

    Raises
    ------
    OutlineError
        The file is missing, too large, not an image, or holds no object pixels (or only object pixels).
    """
    from skimage import measure
    from skimage.io import imread

    name = os.fspath(path)
    if not (isinstance(mm_per_pixel, (int, float)) and math.isfinite(mm_per_pixel) and mm_per_pixel > 0):
        raise OutlineError(f"{name}: mm_per_pixel must be a finite number > 0, got {mm_per_pixel!r}")
    raw = _read_bytes(path, "PNG mask")
    if not raw.startswith(b"\x89PNG\r\n\x1a\n"):
        raise OutlineError(f"{name}: not a PNG file")
    if len(raw) >= 24:  # width and height from the IHDR chunk, before decoding
        w, h = int.from_bytes(raw[16:20], "big"), int.from_bytes(raw[20:24], "big")
        if w * h > MAX_PIXELS:
            raise OutlineError(f"{name}: {w} x {h} pixels; a mask may have at most {MAX_PIXELS} pixels")
    try:
        img = np.asarray(imread(io.BytesIO(raw)), dtype=float)
    except Exception as exc:  # noqa: BLE001 (any decoder failure is a bad file)
        raise OutlineError(f"{name}: cannot decode the PNG: {' '.join(str(exc).split())}") from None
    if img.ndim == 3:
        if img.shape[2] in (2, 4) and np.min(img[..., -1]) < np.max(img[..., -1]):
            img = img[..., -1]
        else:
            img = img[..., :3].mean(axis=2) if img.shape[2] >= 3 else img[..., 0]
    top = float(np.max(img)) if img.size else 0.0
    scale = 255.0 if top > 1.0 else 1.0
    scale = 65535.0 if top > 255.0 else scale
    mask = (img / scale) > threshold
    if invert:
        mask = ~mask
    if not mask.any() or mask.all():
        raise OutlineError(f"{name}: the mask has {'no' if not mask.any() else 'only'} object pixels at "
                           f"threshold {threshold:g}{' (inverted)' if invert else ''}")
    padded = np.pad(mask.astype(float), 1)
    rings, worst = [], 0.0
    for contour in measure.find_contours(padded, 0.5):
        if len(contour) < 4:
            continue
        simple = measure.approximate_polygon(contour, tolerance=tolerance_px)
        if len(simple) < 4:
            simple = contour
        worst = max(worst, approximation_error(contour, simple))
        xy = np.column_stack([simple[:, 1], -simple[:, 0]]) * mm_per_pixel
        rings.append(xy)
    geom = _even_odd(rings, name)
    return geom, (worst + 1.0) * mm_per_pixel


# ---------------------------------------------------------------------------------------------- CSV
def from_csv(path: str | os.PathLike):
    """One closed ring from a text file of ``x, y`` rows in mm (exact: error 0).

    Commas, semicolons, tabs or spaces separate the two numbers; ``#`` starts a comment; a first
    row that is not numbers is a header. At least 3 and at most :data:`MAX_POINTS` points.

    Returns
    -------
    geometry : Polygon
        The ring's polygon, mm, centred on its bounding box.
    error_mm : float
        0.0.
    """
    name = os.fspath(path)
    try:
        text = _read_bytes(path, "CSV file").decode("utf-8")
    except UnicodeDecodeError:
        raise OutlineError(f"{name}: not UTF-8 text") from None
    points: list[tuple[float, float]] = []
    for n, line in enumerate(io.StringIO(text), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c for c in next(csv.reader([line.replace(";", ",").replace("\t", ",")])) if c.strip()]
        if len(cells) == 1 and " " in cells[0].strip():
            cells = cells[0].split()
        try:
            x, y = (float(c) for c in cells)
        except ValueError:
            if not points and n == 1:
                continue  # a header
            raise OutlineError(f"{name}: line {n}: expected two numbers x, y (mm), got {line[:60]!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise OutlineError(f"{name}: line {n}: coordinates must be finite, got {line[:60]!r}")
        points.append((x, y))
        if len(points) > MAX_POINTS:
            raise OutlineError(f"{name}: more than {MAX_POINTS} points")
    if len(points) < 3:
        raise OutlineError(f"{name}: a ring needs at least 3 points, got {len(points)}")
    ring = Polygon(points)
    if not ring.is_valid:
        raise OutlineError(f"{name}: the ring is not a simple polygon: {shapely.is_valid_reason(ring)}")
    return _even_odd([np.asarray(points)], name), 0.0


# ---------------------------------------------------------------------------------------------- DXF
def _arc_points(cx, cy, r, a0, a1, max_error):
    """Points of the arc from angle a0 to a1 (radians, counter-clockwise), inscribed; and its sagitta."""
    sweep = (a1 - a0) % (2 * math.pi) or 2 * math.pi
    if r <= max_error:
        n = max(1, math.ceil(sweep / (math.pi / 2)))
    else:
        n = max(1, math.ceil(sweep / (2 * math.acos(1 - max_error / r))))
    t = a0 + sweep * np.arange(n + 1) / n
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)]), r * (1 - math.cos(sweep / n / 2))


def _bulged_ring(vertices, closed_flag: bool, max_error: float, name: str):
    """Points of a polyline whose vertices are (x, y, bulge); arcs inscribed. Returns points, error."""
    from ezdxf.math import bulge_to_arc

    pts, err = [], 0.0
    n = len(vertices)
    for i in range(n if closed_flag else n - 1):
        x0, y0, b = vertices[i]
        x1, y1, _ = vertices[(i + 1) % n]
        if b == 0 or (x0, y0) == (x1, y1):
            pts.append((x0, y0))
            continue
        centre, start, end, radius = bulge_to_arc((x0, y0), (x1, y1), b)
        arc, e = _arc_points(centre[0], centre[1], radius, start, end, max_error)
        if b < 0:  # clockwise: bulge_to_arc returns the counter-clockwise arc from end to start
            arc = arc[::-1]
        err = max(err, e)
        pts.extend(map(tuple, arc[:-1]))
    return np.asarray(pts, dtype=float), err


def from_dxf(path: str | os.PathLike, *, mm_per_unit: float = 1.0, layer: str | None = None,
             arc_error_mm: float = 0.01):
    """The outline of a DXF drawing's closed entities, mm, with its error bound, mm (needs ezdxf).

    Parameters
    ----------
    path : str or path-like
        A DXF file. Its model space's closed LWPOLYLINE and POLYLINE entities (bulges as arcs), CIRCLE
        entities and closed chains of LINE and ARC entities are the rings.
    mm_per_unit : float, keyword-only
        mm per drawing unit (> 0; default 1: the drawing is in mm).
    layer : str, optional, keyword-only
        Only entities on this layer.
    arc_error_mm : float, keyword-only
        Largest sagitta of an arc's inscribed polygon, mm (> 0); the returned error is the largest one used.

    Returns
    -------
    geometry : Polygon or MultiPolygon
        The outline (even-odd: a ring inside another is a hole), mm, centred on its bounding box.
    error_mm : float
        The largest distance between an arc and its inscribed polygon, mm (0 without arcs).
    """
    name = os.fspath(path)
    try:
        import ezdxf
    except ImportError:
        raise OutlineError(f"{name}: reading DXF needs ezdxf: pip install 'caging-verifier[dxf]'") from None
    _read_bytes(path, "DXF file")  # size and type checks before parsing
    try:
        doc = ezdxf.readfile(name)
    except (OSError, ezdxf.DXFError) as exc:
        raise OutlineError(f"{name}: cannot read the DXF drawing: {' '.join(str(exc).split())}") from None
    tol = arc_error_mm / mm_per_unit  # drawing units
    rings, err, pieces, total = [], 0.0, [], 0
    e: Any  # ezdxf's entities: the attributes read depend on dxftype()
    for e in doc.modelspace():
        if layer is not None and e.dxf.get("layer") != layer:
            continue
        kind = e.dxftype()
        if kind == "LWPOLYLINE":
            verts = [(x, y, b) for x, y, *_, b in e.get_points("xyseb")]
            if not e.closed:
                continue
            pts, er = _bulged_ring(verts, True, tol, name)
        elif kind == "POLYLINE":
            if not e.is_closed or e.is_3d_polyline or e.is_poly_face_mesh or e.is_polygon_mesh:
                continue
            verts = [(v.dxf.location.x, v.dxf.location.y, v.dxf.get("bulge", 0.0)) for v in e.vertices]
            pts, er = _bulged_ring(verts, True, tol, name)
        elif kind == "CIRCLE":
            c, r = e.dxf.center, e.dxf.radius
            pts, er = _arc_points(c.x, c.y, r, 0.0, 2 * math.pi, tol)
            pts = pts[:-1]
        elif kind == "LINE":
            s, t = e.dxf.start, e.dxf.end
            pieces.append(np.array([(s.x, s.y), (t.x, t.y)]))
            continue
        elif kind == "ARC":
            c, r = e.dxf.center, e.dxf.radius
            arc, er = _arc_points(c.x, c.y, r, math.radians(e.dxf.start_angle), math.radians(e.dxf.end_angle), tol)
            err = max(err, er)
            pieces.append(arc)
            continue
        else:
            continue
        err = max(err, er)
        total += len(pts)
        if total > MAX_POINTS:
            raise OutlineError(f"{name}: more than {MAX_POINTS} outline points")
        rings.append(pts)
    rings += _chains(pieces, name)
    if not rings:
        raise OutlineError(f"{name}: no closed LWPOLYLINE, POLYLINE, CIRCLE or closed LINE/ARC chain"
                           + (f" on layer {layer!r}" if layer is not None else ""))
    geom = _even_odd([r * mm_per_unit for r in rings], name)
    return geom, err * mm_per_unit


def _chains(pieces: list[np.ndarray], name: str) -> list[np.ndarray]:
    """Closed rings of LINE and ARC pieces joined end to end (ends within ``OUTLINE_JOIN_TOLERANCE`` of its size)."""
    if not pieces:
        return []
    size = max(float(np.ptp(np.vstack(pieces), axis=0).max()), 1.0)
    eps = OUTLINE_JOIN_TOLERANCE * size
    left, rings = list(pieces), []
    while left:
        ring = [left.pop(0)]
        while True:
            end, start = ring[-1][-1], ring[0][0]
            if len(ring) > 1 and np.hypot(*(end - start)) <= eps or (len(ring) == 1 and len(ring[0]) > 2
                                                                      and np.hypot(*(end - start)) <= eps):
                rings.append(np.vstack([p[:-1] for p in ring]))
                break
            for k, p in enumerate(left):
                if np.hypot(*(p[0] - end)) <= eps:
                    ring.append(left.pop(k))
                    break
                if np.hypot(*(p[-1] - end)) <= eps:
                    ring.append(left.pop(k)[::-1])
                    break
            else:
                raise OutlineError(f"{name}: LINE/ARC entities do not close: an end at "
                                   f"({end[0]:g}, {end[1]:g}) meets no other")
    return rings


def resolve(path: str, base: str | os.PathLike | None) -> Path:
    """``path`` relative to ``base`` (the scenario file's folder) unless it is absolute."""
    p = Path(path).expanduser()
    return p if p.is_absolute() or base is None else Path(base) / p
