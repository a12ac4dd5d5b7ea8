"""A part's paint: its fill color or gradient, its stroke, and the stroke that Stroke to Path left as a shape.

Colors are sRGB straight alpha, 0..1, with the opacities of the shape and its
groups applied where the record says so (`drawing_records.DrawnPart`).
"""
import math
import re
from typing import TYPE_CHECKING, Optional

import numpy as np
import shapely
import svgelements as se
from lxml import etree

from .drawing_records import DrawnStroke
from .svg_gradients import GradientError, PlacedGradient, gradient_id, read_gradient
from .svg_limits import MAX_GRADIENT_LINKS
from .svg_outlines import outline_loops
from .svg_properties import inherited_property, style_property
from .svg_vocabulary import SVG_NS, XLINK_NS

if TYPE_CHECKING:  # for the hints only: read_svg imports this module
    from .read_svg import _Reader


def stroke_from_outline(element: etree._Element, outline: tuple[etree._Element, float], loops: list, opacity: float,
                        where: str, line: Optional[int], r: "_Reader",
                        shapes: dict[etree._Element, Optional[se.Shape]]) -> Optional[DrawnStroke]:
    """The `DrawnStroke` that Stroke to Path turned into the filled path `outline` (see `_stroke_to_path_pair`).

    Its color is the outline's fill; its width the one Inkscape leaves in the fill's style, else the
    outline's area over the fill's perimeter (exact for a straight-sided shape but for its corners).
    """
    element_outline, outline_opacity = outline
    ring = shapes.get(element_outline)
    if ring is None:
        return None
    color, _ = fill_of(element_outline, ring, where, line, r)  # a gradient stroke plays its mean: see fill_of
    if color is None:
        return None
    matrix = (ring.transform if ring.transform is not None else se.Matrix()) * r.user_units
    width = None
    try:
        given = style_property(element, "stroke-width")
        if given is not None:
            width = float(re.sub(r"px$", "", given.strip())) * math.sqrt(abs(matrix.a * matrix.d - matrix.b * matrix.c))
    except ValueError:
        width = None
    if width is None or not (math.isfinite(width) and width > 0):
        ring_loops = outline_loops(ring, matrix, where, line, r)
        if ring_loops is None:
            return None
        area = shapely.Polygon()
        for pts, _ in ring_loops:
            area = area.symmetric_difference(shapely.make_valid(shapely.Polygon(pts)))
        perimeter = sum(float(np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1).sum()) for p, _ in loops)
        width = area.area / perimeter if perimeter > 0 else 0.0
    if not (math.isfinite(width) and width > 0):
        return None
    return DrawnStroke(width, np.asarray(color, dtype=float) * [1, 1, 1, opacity * outline_opacity])


_JOINS = ("miter", "round", "bevel")
_CAPS = ("butt", "round", "square")


def stroke_of(element: etree._Element, shape: se.Shape, matrix: se.Matrix, opacity: float, where: str,
              line: Optional[int], r: "_Reader") -> Optional[DrawnStroke]:
    """The shape's `DrawnStroke`, or None when it has none (or a zero width)."""
    value = shape.values.get("stroke")
    if value is None or str(value).strip() in ("none", "transparent", ""):
        return None
    value = str(value).strip()
    stop_opacity = 1.0
    if value.startswith("url("):
        try:
            stop = _first_gradient_stop(element, value, r)
        except _ChainTooLong:
            stop = None
        if stop is None:
            r.warnings.append(f"{where} (line {line}): stroke {value[:80]} names no gradient with stops: "
                              "the outline is left out")
            return None
        r.warnings.append(f"{where} (line {line}): gradient stroke {value[:80]}: its first stop's color is used")
        value, stop_opacity = stop[0], stop[1]
    c = _color_of(value, "stroke", where, line, r)
    if c is None:
        return None
    try:
        width = float(shape.stroke_width if shape.stroke_width is not None else 1.0)
    except (TypeError, ValueError):
        width = 1.0
    # The transforms scale the width (by the square root of their area scale).
    width *= math.sqrt(abs(matrix.a * matrix.d - matrix.b * matrix.c))
    if not (math.isfinite(width) and width > 0):
        return None
    try:
        stroke_opacity = min(1.0, max(0.0, float(shape.values.get("stroke-opacity", 1.0))))
    except (TypeError, ValueError):
        stroke_opacity = 1.0
    # svgelements' copy keeps only the properties it reads: these come from the drawing's own tree.
    join = str(inherited_property(element, "stroke-linejoin") or "miter").strip()
    cap = str(inherited_property(element, "stroke-linecap") or "butt").strip()
    try:
        limit = float(inherited_property(element, "stroke-miterlimit") or 4.0)
    except (TypeError, ValueError):
        limit = 4.0
    alpha = (c.alpha / 255.0) * stroke_opacity * stop_opacity * opacity
    color = np.array([c.red / 255.0, c.green / 255.0, c.blue / 255.0, alpha])
    return DrawnStroke(width, color, join if join in _JOINS else "miter", cap if cap in _CAPS else "butt",
                       limit if math.isfinite(limit) and limit >= 1.0 else 4.0)


def fill_of(element: etree._Element, shape: se.Shape, where: str, line: Optional[int],
            r: "_Reader") -> tuple[Optional[np.ndarray], Optional[PlacedGradient]]:
    """The part's sRGB straight-alpha color (fill-opacity included, element opacity not) and its gradient.

    Returns
    -------
    color : (4,) array or None
        None after a located problem. A gradient fill's color is white with
        the fill's opacity: the gradient's colors go on the mesh's vertices
        (`drawing_to_document`), and glTF multiplies the two.
    gradient : svg_gradients.PlacedGradient or None
    """
    value = shape.values.get("fill")
    if value is None or str(value).strip() in ("none", "transparent"):
        r.problem(where, "the shape has no fill (fill:none): parts are filled shapes (hint: give it a fill color; "
                         "hide it with display:none if it should not show in this view)", line)
        return None, None
    value = str(value).strip()
    try:
        fill_opacity = min(1.0, max(0.0, float(shape.values.get("fill-opacity", 1.0))))
    except (TypeError, ValueError):
        fill_opacity = 1.0
    if value.startswith("url("):
        gradient = _gradient_fill(element, shape, value, fill_opacity, where, line, r)
        if gradient is None:
            return None, None
        return np.array([1.0, 1.0, 1.0, fill_opacity]), gradient
    c = _color_of(value, "fill", where, line, r)
    if c is None:
        return None, None
    return np.array([c.red / 255.0, c.green / 255.0, c.blue / 255.0, (c.alpha / 255.0) * fill_opacity]), None


def _color_of(value, what, where, line, r):
    """svgelements' Color of a paint value, or None after a located problem ("fill '...' is not a color")."""
    try:
        c = se.Color(value)
        if c.value is None:
            raise ValueError
    except (ValueError, TypeError):
        r.problem(where, f"{what} {value!r} is not a color (expected #rrggbb, rgb(), or a color name)", line)
        return None
    return c


def _gradient_fill(element, shape, url, fill_opacity, where, line, r):
    """A ``url(#id)`` fill's gradient placed on its element (`svg_gradients.PlacedGradient`), or None after a
    located problem."""
    ident = gradient_id(url)
    if ident is None:
        r.problem(where, f"fill {url[:80]!r} is not a gradient reference (expected url(#id))", line)
        return None
    _index_ids(element, r)
    try:
        gradient = read_gradient(r.ids, ident, MAX_GRADIENT_LINKS, _viewport(element))
    except GradientError as e:
        r.problem(where, f"fill {url[:80]}: {e}", line)
        return None
    matrix = (shape.transform if shape.transform is not None else se.Matrix()) * r.user_units
    to_page = np.array([[matrix.a, matrix.c, matrix.e], [-matrix.b, -matrix.d, -matrix.f]])
    box = shape.bbox(transformed=False)
    bbox = np.array(box, dtype=float) if box is not None else np.zeros(4)
    return PlacedGradient(gradient, to_page, bbox, fill_opacity)


def _index_ids(element, r):
    """Build `r.ids` (id -> first element with it) once, on the first gradient fill: a search of the
    tree per link would be quadratic in long chains."""
    if r.ids is None:
        r.ids = {}
        for e in element.getroottree().getroot().iter():
            if isinstance(e.tag, str) and e.get("id") is not None:
                r.ids.setdefault(e.get("id"), e)


def _viewport(element):
    """The root's viewport size in user units (its viewBox, else its width and height), for percentages
    in a userSpaceOnUse gradient; None where neither gives one."""
    root = element.getroottree().getroot()
    box = [v for v in re.split(r"[\s,]+", (root.get("viewBox") or "").strip()) if v]
    try:
        if len(box) == 4:
            return float(box[2]), float(box[3])
        return (float(re.sub(r"[a-z%]+$", "", (root.get("width") or "").strip())),
                float(re.sub(r"[a-z%]+$", "", (root.get("height") or "").strip())))
    except ValueError:
        return None


class _ChainTooLong(ValueError):
    """A gradient href chain over `MAX_GRADIENT_LINKS` links."""


def _first_gradient_stop(element, url, r):
    """The (color, opacity) of the first stop along a gradient's href chain, or None.

    Raises
    ------
    _ChainTooLong
    """
    m = re.fullmatch(r"url\(\s*['\"]?#([^'\")]+)['\"]?\s*\)", url)
    if m is None:
        return None
    if r.ids is None:
        # One index for every fill (a search of the tree per link would be quadratic in long chains).
        r.ids = {}
        for e in element.getroottree().getroot().iter():
            if isinstance(e.tag, str) and e.get("id") is not None:
                r.ids.setdefault(e.get("id"), e)
    ident, seen = m.group(1), set()
    while ident and ident not in seen:
        if len(seen) >= MAX_GRADIENT_LINKS:
            raise _ChainTooLong(url)
        seen.add(ident)
        grad = r.ids.get(ident)
        if grad is None:
            return None
        stops = [s for s in grad if isinstance(s.tag, str) and s.tag == f"{{{SVG_NS}}}stop"]
        if stops:
            s = stops[0]
            color = style_property(s, "stop-color") or "black"
            try:
                opacity = float(style_property(s, "stop-opacity") or 1.0)
            except ValueError:
                opacity = 1.0
            return color, opacity
        href = grad.get(f"{{{XLINK_NS}}}href") or grad.get("href") or ""
        ident = href[1:] if href.startswith("#") else None
    return None
