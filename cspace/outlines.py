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
  CIRCLE, ELLIPSE and closed SPLINE entities, and closed chains of LINE, ARC and open
  polyline entities (read with ezdxf, the optional extra ``dxf``), in the drawing's
  units (``$INSUNITS``); arcs become inscribed polygons whose largest sagitta is the
  error (at most ``arc_error_mm``), ellipses and splines are flattened to it, their error
  measured against a 16 times finer flattening;
  straight edges are exact. An entity that cannot be read (a block reference, a
  hatch, a 3D solid) is refused, never dropped.
- :func:`from_csv`: one closed ring of ``x, y`` rows in mm; exact (error 0).

Rings are combined by nesting: rings that overlap are united, a ring inside another is
a hole, a ring inside a hole an island (:func:`combine_rings`). A self-intersecting
ring of a drawing or a point list is refused with its place. Sizes are bounded
(:data:`MAX_FILE_BYTES`, :data:`MAX_PIXELS`, :data:`MAX_POINTS`), and every error is
an :class:`OutlineError` of one line naming the file. What a reader assumed (a
drawing without units) is appended to its ``notes``.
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

__all__ = [
    "OutlineError",
    "from_png",
    "from_dxf",
    "from_csv",
    "approximation_error",
    "combine_rings",
    "MAX_FILE_BYTES",
    "MAX_PIXELS",
    "MAX_POINTS",
    "MAX_PARTS",
    "DXF_UNITS_MM",
    "resolve",
]

#: Largest outline file read, bytes (20 MB).
MAX_FILE_BYTES = 20_000_000
#: Largest PNG mask, pixels (4096 x 4096).
MAX_PIXELS = 4096 * 4096
#: Most points of a CSV ring, or of all rings of a DXF drawing.
MAX_POINTS = 200_000
#: Most separate parts of a PNG mask traced (``parts = "all"``).
MAX_PARTS = 1000
#: mm per drawing unit of the DXF header's ``$INSUNITS`` codes (0, unitless, is not here).
DXF_UNITS_MM = {
    1: 25.4,
    2: 304.8,
    3: 1_609_344.0,
    4: 1.0,
    5: 10.0,
    6: 1000.0,
    7: 1e6,
    8: 25.4e-6,
    9: 0.0254,
    10: 914.4,
    11: 1e-7,
    12: 1e-6,
    13: 1e-3,
    14: 100.0,
    15: 1e4,
    16: 1e5,
    21: 1200.0 / 3937.0 * 1000.0,
}
_DXF_UNIT_NAMES = {
    1: "inches",
    2: "feet",
    3: "miles",
    4: "millimetres",
    5: "centimetres",
    6: "metres",
    7: "kilometres",
    8: "microinches",
    9: "mils",
    10: "yards",
    11: "angstroms",
    12: "nanometres",
    13: "microns",
    14: "decimetres",
    15: "decametres",
    16: "hectometres",
    21: "US survey feet",
}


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


def combine_rings(rings: list[np.ndarray], name: str, *, repair: bool = False):
    """Rings (each shape (n, 2), mm) combined by nesting, centred on the bounding box; validated.

    A ring's depth is 0 when no other ring contains it, else one more than the deepest ring that
    does. Rings of even depth are filled, rings of odd depth are holes, level by level from the
    outside in: rings that overlap are united (a cross drawn as two overlapping bars is the cross),
    a ring inside an outline is a hole, a ring inside that hole an island. Rings equal to another
    are drawn once. A self-intersecting ring is refused with its place unless ``repair`` (traced
    contours, whose simplification may cross itself within its error bound).

    >>> bars = [np.array([(-30, -5), (30, -5), (30, 5), (-30, 5)]), np.array([(-5, -30), (5, -30), (5, 30), (-5, 30)])]
    >>> combine_rings(bars, "cross").area
    1100.0
    """
    polys = []
    for n, ring in enumerate(rings):
        if len(ring) < 3:
            continue
        poly = Polygon(ring)
        if not poly.is_valid:
            if not repair:
                raise OutlineError(
                    f"{name}: outline {n + 1} is not a simple polygon: "
                    f"{shapely.is_valid_reason(poly)} (mm); redraw it without crossing itself"
                )
            poly = shapely.make_valid(poly)
            poly = shapely.union_all(
                [g for g in getattr(poly, "geoms", [poly]) if g.geom_type in ("Polygon", "MultiPolygon")]
            )
        if poly.area > 0:
            polys.append(poly)
    if not polys:
        raise OutlineError(f"{name}: no closed outline of positive area")
    order = sorted(range(len(polys)), key=lambda k: -polys[k].area)  # a container is larger than what it holds
    polys = [polys[k] for k in order]
    tree = shapely.STRtree(polys)
    depth: list[int | None] = [0] * len(polys)
    for k, poly in enumerate(polys):
        containers = [int(c) for c in tree.query(poly, predicate="within") if c < k and depth[c] is not None]
        if any(poly.contains(polys[c]) for c in containers):  # the same ring again: drawn once
            depth[k] = None
            continue
        depth[k] = 1 + max(depth[c] or 0 for c in containers) if containers else 0
    levels = [v for v in depth if v is not None]
    geom = None
    for level in range(max(levels) + 1):
        layer = shapely.union_all([polys[k] for k in range(len(polys)) if depth[k] == level])
        geom = layer if geom is None else (geom.union(layer) if level % 2 == 0 else geom.difference(layer))
    if geom is not None and geom.geom_type == "GeometryCollection":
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
        run = points[a : b + 1]
        d = q - p
        L2 = float(d @ d)
        t = np.zeros(len(run)) if L2 == 0 else np.clip(((run - p) @ d) / L2, 0.0, 1.0)
        worst = max(worst, float(np.max(np.hypot(*(run - (p + t[:, None] * d)).T))))
    return worst


# ---------------------------------------------------------------------------------------------- PNG
def _grey(img: np.ndarray) -> np.ndarray:
    """An image's values scaled to [0, 1] by its type's range (8 or 16 bits, bool, float); channels merged.

    An alpha channel that is not fully opaque is the mask alone; otherwise RGB is averaged.
    """
    if img.dtype == bool:
        top = 1.0
    elif np.issubdtype(img.dtype, np.integer):
        top = float(np.iinfo(img.dtype).max)
    else:
        top = max(1.0, float(np.max(img)) if img.size else 1.0)
    img = img.astype(float) / top
    if img.ndim == 3:
        if img.shape[2] in (2, 4) and np.min(img[..., -1]) < np.max(img[..., -1]):
            return img[..., -1]
        return img[..., :3].mean(axis=2) if img.shape[2] >= 3 else img[..., 0]
    return img


def from_png(
    path: str | os.PathLike,
    mm_per_pixel: float,
    *,
    threshold: float | None = None,
    invert: bool = False,
    tolerance_px: float = 0.5,
    parts: str = "one",
    min_area_mm2: float = 0.0,
    notes: list | None = None,
):
    """Trace a binary image (PNG mask) into a polygon, mm, with its error bound, mm.

    Parameters
    ----------
    path : str or path-like
        A PNG file of at most :data:`MAX_PIXELS` pixels. Values are scaled by the image's own bit
        depth (8 or 16 bits); an alpha channel that is not fully opaque is used alone, RGB is averaged.
    mm_per_pixel : float
        Scale, mm per pixel (> 0): the pixel pitch in x and y.
    threshold : float, optional, keyword-only
        Pixels above it (in [0, 1]) are the object. Default: a two-valued mask is cut halfway; an
        image with more grey levels is refused unless a threshold is given.
    invert : bool, keyword-only
        The object is the pixels at or below ``threshold`` (a dark object on a light background).
    tolerance_px : float, keyword-only
        Tolerance of ``skimage.measure.approximate_polygon``, pixels (>= 0); 0 keeps every traced vertex.
    parts : {"one", "all"}, keyword-only
        ``"one"`` (default): the mask must hold one part (8-connected object pixels); a second one (a
        speck of dust) is refused with the parts' sizes. ``"all"``: every part is the one rigid object.
    min_area_mm2 : float, keyword-only
        Parts smaller than this (mm^2) are dropped before the count (specks); default 0 keeps all.
    notes : list, optional, keyword-only
        What the tracing dropped is appended here (one sentence each).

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
        The file is missing, too large or not an image; it holds no object pixels (or only object
        pixels); it is not two-valued without a threshold; its object pixels touch all four edges (a
        light background: give ``invert``); it has more than one part without ``parts = "all"``.
    """
    from skimage import measure
    from skimage.io import imread

    name = os.fspath(path)
    if isinstance(mm_per_pixel, bool) or not (
        isinstance(mm_per_pixel, (int, float)) and math.isfinite(mm_per_pixel) and mm_per_pixel > 0
    ):
        raise OutlineError(f"{name}: mm_per_pixel must be a finite number > 0, got {mm_per_pixel!r}")
    if parts not in ("one", "all"):
        raise OutlineError(f'{name}: parts must be "one" or "all", got {parts!r}')
    raw = _read_bytes(path, "PNG mask")
    if not raw.startswith(b"\x89PNG\r\n\x1a\n"):
        raise OutlineError(f"{name}: not a PNG file")
    if len(raw) >= 24:  # width and height from the IHDR chunk, before decoding
        w, h = int.from_bytes(raw[16:20], "big"), int.from_bytes(raw[20:24], "big")
        if w * h > MAX_PIXELS:
            raise OutlineError(f"{name}: {w} x {h} pixels; a mask may have at most {MAX_PIXELS} pixels")
    try:
        img = _grey(np.asarray(imread(io.BytesIO(raw))))
    except Exception as exc:  # noqa: BLE001 (any decoder failure is a bad file)
        raise OutlineError(f"{name}: cannot decode the PNG: {' '.join(str(exc).split())}") from None
    if threshold is None:
        levels = np.unique(img)
        if levels.size > 2:
            raise OutlineError(
                f"{name}: the image has {levels.size} grey levels, not two: a mask is black and "
                "white; give threshold (0 to 1, the object is above it) to cut it"
            )
        threshold = 0.5 * (float(levels[0]) + float(levels[-1])) if levels.size == 2 else 0.5
    mask = img > threshold
    if invert:
        mask = ~mask
    said = f"threshold {threshold:g}{' (inverted)' if invert else ''}"
    if not mask.any() or mask.all():
        raise OutlineError(f"{name}: the mask has {'no' if not mask.any() else 'only'} object pixels at {said}")
    if mask[0, :].any() and mask[-1, :].any() and mask[:, 0].any() and mask[:, -1].any():
        raise OutlineError(
            f"{name}: the object pixels at {said} touch all four edges of the image: that is the "
            f"background, not a part; give invert = {'false' if invert else 'true'}"
        )
    labels, count = measure.label(mask, connectivity=2, return_num=True)
    sizes = np.bincount(labels.ravel())[1:] * mm_per_pixel**2  # mm^2 of each part
    if min_area_mm2 > 0:
        small = np.nonzero(sizes < min_area_mm2)[0]
        if small.size:
            mask &= ~np.isin(labels, small + 1)
            if notes is not None:
                notes.append(f"{name}: {small.size} part(s) smaller than {min_area_mm2:g} mm^2 dropped")
            sizes = np.delete(sizes, small)
            count = sizes.size
        if count == 0:
            raise OutlineError(f"{name}: every part is smaller than min_area_mm2 = {min_area_mm2:g} mm^2")
    if count > 1 and parts != "all":
        shown = ", ".join(f"{a:.4g}" for a in sorted(sizes, reverse=True)[:6]) + (", ..." if count > 6 else "")
        raise OutlineError(
            f'{name}: the mask has {count} separate parts ({shown} mm^2): give parts = "all" to '
            "verify them as one rigid object, or min_area_mm2 to drop specks"
        )
    if count > MAX_PARTS:
        raise OutlineError(f"{name}: the mask has {count} separate parts; at most {MAX_PARTS} are traced")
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
    geom = combine_rings(rings, name, repair=True)
    return geom, (worst + 1.0) * mm_per_pixel


# ---------------------------------------------------------------------------------------------- CSV
def from_csv(path: str | os.PathLike):
    """One closed ring from a text file of ``x, y`` rows in mm (exact: error 0).

    Commas, semicolons, tabs or spaces separate the two numbers; ``#`` starts a comment; a first
    row of names (no digit in it) is a header; any other row that is not two numbers is an error
    naming its line. At least 3 and at most :data:`MAX_POINTS` points.

    Returns
    -------
    geometry : Polygon
        The ring's polygon, mm, centred on its bounding box.
    error_mm : float
        0.0.
    """
    name = os.fspath(path)
    try:
        text = _read_bytes(path, "CSV file").decode("utf-8-sig")  # an Excel byte-order mark is not text
    except UnicodeDecodeError:
        raise OutlineError(f"{name}: not UTF-8 text") from None
    points: list[tuple[float, float]] = []
    first = True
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
            # A header is a first row of names: no cell is a number or holds a digit (a typo such as
            # "-3O" is a number mistyped, not a name).
            if first and not any(ch.isdigit() for ch in line):
                first = False
                continue
            raise OutlineError(f"{name}: line {n}: expected two numbers x, y (mm), got {line[:60]!r}") from None
        first = False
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
    return combine_rings([np.asarray(points)], name), 0.0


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


#: DXF entities that hold no outline (annotation, views): skipped. Any other entity not read is refused.
_DXF_ANNOTATION = frozenset(
    {
        "TEXT",
        "MTEXT",
        "DIMENSION",
        "ARC_DIMENSION",
        "LARGE_RADIAL_DIMENSION",
        "POINT",
        "ATTDEF",
        "ATTRIB",
        "LEADER",
        "MLEADER",
        "MULTILEADER",
        "VIEWPORT",
        "XLINE",
        "RAY",
        "TOLERANCE",
    }
)


def _flattening_error(entity, pts: np.ndarray, tol: float) -> float:
    """The distance (drawing units) between a curve and its flattening ``pts``, as measured, not as asked.

    ezdxf's adaptive flattening checks each chord at its midpoint only, so ``tol`` is its aim, not a
    bound. The error is measured instead: the largest distance from a flattening 16 times finer to
    ``pts``, plus that finer flattening's own aim, ``tol / 16``; never less than ``tol``.
    """
    fine = np.array([(v.x, v.y) for v in entity.flattening(tol / 16)], dtype=float)
    if len(pts) < 2 or len(fine) == 0:
        return tol
    line = shapely.LineString(pts)
    gap = float(np.max(shapely.distance(shapely.points(fine), line)))
    return max(tol, gap + tol / 16)


def _dxf_units(doc, mm_per_unit: float | None, name: str, notes: list | None) -> float:
    """The drawing's scale, mm per unit: ``mm_per_unit`` if given, else ``$INSUNITS`` (none: mm, said in ``notes``)."""
    code = int(doc.header.get("$INSUNITS", 0) or 0)
    if mm_per_unit is not None:
        if code in DXF_UNITS_MM and not math.isclose(DXF_UNITS_MM[code], mm_per_unit) and notes is not None:
            notes.append(
                f"{name}: the drawing says its units are {_DXF_UNIT_NAMES[code]} ($INSUNITS = {code}); "
                f"mm_per_unit = {mm_per_unit:g} was given and is used"
            )
        return float(mm_per_unit)
    if code in DXF_UNITS_MM:
        return DXF_UNITS_MM[code]
    if code == 0:
        if notes is not None:
            notes.append(f"{name}: the drawing has no units ($INSUNITS = 0): taken as mm (give mm_per_unit otherwise)")
        return 1.0
    raise OutlineError(f"{name}: the drawing's units ($INSUNITS = {code}) are not known here: give mm_per_unit")


def from_dxf(
    path: str | os.PathLike,
    *,
    mm_per_unit: float | None = None,
    layer: str | None = None,
    arc_error_mm: float = 0.01,
    notes: list | None = None,
):
    """The outline of a DXF drawing's closed entities, mm, with its error bound, mm (needs ezdxf).

    Parameters
    ----------
    path : str or path-like
        A DXF file. Its model space's closed LWPOLYLINE and 2D POLYLINE entities (bulges as arcs),
        CIRCLE, full ELLIPSE and closed SPLINE entities, and closed chains of LINE, ARC, open
        polyline, elliptic arc and open SPLINE entities are the rings. Annotation (text, dimensions,
        points) is skipped; any other entity (a block reference INSERT, a HATCH, a 3D entity) is refused.
    mm_per_unit : float, optional, keyword-only
        mm per drawing unit (> 0). Default: from the header's ``$INSUNITS`` (inches, metres, ...); a
        drawing without units is taken as mm, and ``notes`` says so.
    layer : str, optional, keyword-only
        Only entities on this layer.
    arc_error_mm : float, keyword-only
        Largest sagitta of an arc's inscribed polygon, mm (> 0), and the flattening distance of
        ellipses and splines; the returned error is the largest one used.
    notes : list, optional, keyword-only
        What was assumed (the units) is appended here (one sentence each).

    Returns
    -------
    geometry : Polygon or MultiPolygon
        The outline (overlapping rings united, a ring inside another a hole: :func:`combine_rings`),
        mm, centred on its bounding box.
    error_mm : float
        The largest distance between a curve and its polygon, mm (0 without curves).
    """
    name = os.fspath(path)
    try:
        import ezdxf
    except ImportError:
        raise OutlineError(
            f"{name}: reading DXF needs ezdxf: pip install '.[dxf]' in the caging-verifier source folder"
        ) from None
    if mm_per_unit is not None and (
        isinstance(mm_per_unit, bool) or not math.isfinite(mm_per_unit) or mm_per_unit <= 0
    ):
        raise OutlineError(f"{name}: mm_per_unit must be a finite number > 0, got {mm_per_unit!r}")
    _read_bytes(path, "DXF file")  # size and type checks before parsing
    try:
        doc = ezdxf.readfile(name)
    except (OSError, ezdxf.DXFError) as exc:
        raise OutlineError(f"{name}: cannot read the DXF drawing: {' '.join(str(exc).split())}") from None
    mm_per_unit = _dxf_units(doc, mm_per_unit, name, notes)
    tol = arc_error_mm / mm_per_unit  # drawing units
    rings: list[np.ndarray] = []
    pieces: list[np.ndarray] = []
    err, total = 0.0, 0
    e: Any  # ezdxf's entities: the attributes read depend on dxftype()
    for e in doc.modelspace():
        if layer is not None and e.dxf.get("layer") != layer:
            continue
        kind = e.dxftype()
        closed = True
        if kind == "LWPOLYLINE":
            verts = [(x, y, b) for x, y, *_, b in e.get_points("xyseb")]
            closed = bool(e.closed)
            pts, er = _bulged_ring(verts, closed, tol, name)
            if not closed and len(verts):
                pts = np.vstack([pts, [verts[-1][:2]]])
        elif kind == "POLYLINE" and not (e.is_3d_polyline or e.is_poly_face_mesh or e.is_polygon_mesh):
            verts = [(v.dxf.location.x, v.dxf.location.y, v.dxf.get("bulge", 0.0)) for v in e.vertices]
            closed = bool(e.is_closed)
            pts, er = _bulged_ring(verts, closed, tol, name)
            if not closed and len(verts):
                pts = np.vstack([pts, [verts[-1][:2]]])
        elif kind == "CIRCLE":
            c, r = e.dxf.center, e.dxf.radius
            pts, er = _arc_points(c.x, c.y, r, 0.0, 2 * math.pi, tol)
            pts = pts[:-1]
        elif kind in ("ELLIPSE", "SPLINE"):
            pts = np.array([(v.x, v.y) for v in e.flattening(tol)], dtype=float)
            er = _flattening_error(e, pts, tol)
            ends_meet = len(pts) > 2 and np.hypot(*(pts[0] - pts[-1])) <= 1e-9 * max(1.0, float(np.ptp(pts)))
            closed = ends_meet or bool(kind == "SPLINE" and e.closed)
            if closed and ends_meet:
                pts = pts[:-1]
        elif kind == "LINE":
            s_, t = e.dxf.start, e.dxf.end
            pts, er, closed = np.array([(s_.x, s_.y), (t.x, t.y)]), 0.0, False
        elif kind == "ARC":
            c, r = e.dxf.center, e.dxf.radius
            pts, er = _arc_points(c.x, c.y, r, math.radians(e.dxf.start_angle), math.radians(e.dxf.end_angle), tol)
            closed = False
        elif kind in _DXF_ANNOTATION:
            continue
        else:
            where = f" on layer {e.dxf.get('layer')!r}" if e.dxf.hasattr("layer") else ""
            raise OutlineError(
                f"{name}: a {kind} entity{where} cannot be read as an outline: explode blocks and "
                "hatches into polylines in the CAD program, or give layer = the outline's layer"
            )
        err = max(err, er)
        total += len(pts)
        if total > MAX_POINTS:
            raise OutlineError(f"{name}: more than {MAX_POINTS} outline points")
        (rings if closed else pieces).append(pts)
    rings += _chains(pieces, name)
    if not rings:
        raise OutlineError(
            f"{name}: no closed LWPOLYLINE, POLYLINE, CIRCLE, ELLIPSE, SPLINE or closed chain of "
            "LINE/ARC/polyline pieces" + (f" on layer {layer!r}" if layer is not None else "")
        )
    geom = combine_rings([r * mm_per_unit for r in rings], name)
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
            if (
                len(ring) > 1
                and np.hypot(*(end - start)) <= eps
                or (len(ring) == 1 and len(ring[0]) > 2 and np.hypot(*(end - start)) <= eps)
            ):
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
                raise OutlineError(
                    f"{name}: LINE/ARC entities do not close: an end at ({end[0]:g}, {end[1]:g}) meets no other"
                )
    return rings


def resolve(path: str, base: str | os.PathLike | None) -> Path:
    """``path`` relative to ``base`` (the scenario file's folder) unless it is absolute."""
    p = Path(path).expanduser()
    return p if p.is_absolute() or base is None else Path(base) / p
