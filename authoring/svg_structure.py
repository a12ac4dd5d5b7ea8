"""A drawing's structure: its pose groups, their views, and the parts under each view.

The top-level groups are views (Inkscape layers) or poses; the filled shapes
inside a view are its parts: a shape, a labelled group around one shape, or
what Inkscape's Stroke to Path makes of a stroked shape.
"""
import itertools
import math
import re
from typing import TYPE_CHECKING, Optional

import numpy as np
import svgelements as se
from lxml import etree

from .drawing_records import DrawnPart, DrawnPose, DrawnStroke, DrawnView
from .svg_labels import describe, group_label, inkscape_label, part_name, parse_view_label
from .svg_outlines import outline_loops
from .svg_paint import fill_of, stroke_of, stroke_from_outline
from .svg_properties import data_attributes, is_hidden, opacity_of, style_property
from .svg_vocabulary import NOT_DRAWN_PATTERNS, NOT_DRAWN_TAGS, SHAPE_PATTERNS, SHAPE_TAGS, SVG_NS, XLINK_NS

if TYPE_CHECKING:  # for the hints only: read_svg imports this module
    from .read_svg import _Reader


def read_pose(group: etree._Element, label: str, r: "_Reader",
              shapes: dict[etree._Element, Optional[se.Shape]]) -> Optional[DrawnPose]:
    m = re.fullmatch(r"\s*pose\s+(\S+)\s+t=(\S+)\s*", label)
    where = f"pose group {label!r}"
    if m is None:
        r.problem(where, "a pose group's label is 'pose NAME t=TIME' (e.g. 'pose contact t=0')", group.sourceline)
        return None
    try:
        time = float(m.group(2))
        if not math.isfinite(time):
            raise ValueError
    except ValueError:
        r.problem(where, f"t={m.group(2)!r} is not a number", group.sourceline)
        return None
    views = []
    for child in group:
        if isinstance(child.tag, str) and child.tag == f"{{{SVG_NS}}}g":
            child_label = group_label(child)
            if child_label.startswith("#"):
                continue
            view = read_view(child, child_label, r, shapes, pose=m.group(1))
            if view is not None:
                views.append(view)
    return DrawnPose(m.group(1), time, views, group.get("id", ""), group.sourceline)


def read_view(group: etree._Element, label: str, r: "_Reader", shapes: dict[etree._Element, Optional[se.Shape]],
              pose: Optional[str] = None) -> Optional[DrawnView]:
    prefix = f"pose {pose!r} > " if pose else ""
    try:
        name, angles, preset = parse_view_label(label)
    except ValueError as e:
        r.problem(f"{prefix}layer {describe(group)}", str(e), group.sourceline)
        return None
    view = DrawnView(name, angles, preset, group.get("id", ""), group.sourceline)
    where = f"{prefix}view {name!r}"
    for element, name_from, hidden, opacity, outline in _part_elements(group, r):
        part = _part(element, name_from, hidden, opacity, len(view.parts), f"{where} > ", r, shapes, outline)
        if part is not None:
            view.parts.append(part)
    return view


def _part_elements(group, r, hidden=False, opacity=1.0):
    """(shape element, element that names it, hidden, opacity, outline) for every part under a group, in order.

    `outline` is the stroke-shaped path of Inkscape's Stroke to Path (`_stroke_to_path_pair`), or None.
    """
    for child in group:
        if not isinstance(child.tag, str):
            continue
        tag = etree.QName(child).localname
        child_hidden = hidden or is_hidden(child)
        child_opacity = opacity * opacity_of(child)
        if tag in SHAPE_TAGS:
            yield child, child, child_hidden, child_opacity, None
        elif tag == "g":
            # Three shapes are enough to know (lxml's filter runs in C: nested groups cost no Python loop).
            inner = list(itertools.islice(child.iter(*SHAPE_PATTERNS), 3))
            pair = _stroke_to_path_pair(child, inner)
            if pair is not None:
                fill, outline = pair
                yield (fill, child, child_hidden or is_hidden(fill), child_opacity * opacity_of(fill),
                       (outline, opacity_of(outline)))
            elif (inkscape_label(child) or child.get("data-name")) and len(inner) == 1:
                # A labelled group around one shape is that part (Inkscape's groups keep their label).
                shape = inner[0]
                for other in child.iter(*NOT_DRAWN_PATTERNS):
                    _not_drawn(other, r)
                chain_hidden, chain_opacity = child_hidden, child_opacity
                for e in shape.iterancestors():
                    if e is child:
                        break
                    chain_hidden = chain_hidden or is_hidden(e)
                    chain_opacity *= opacity_of(e)
                yield shape, child, chain_hidden or is_hidden(shape), chain_opacity * opacity_of(shape), None
            else:
                yield from _part_elements(child, r, child_hidden, child_opacity)
        elif tag in NOT_DRAWN_TAGS:
            _not_drawn(child, r)


def _stroke_to_path_pair(group, inner):
    """(fill, outline) where `group` is what Inkscape's Path > Stroke to Path makes of a stroked shape, else None.

    Stroke to Path turns a filled, stroked shape into a group that keeps the shape's label, holding
    two unlabelled paths: the fill, then the stroke's area as a filled path of two or more subpaths
    (outside and inside edges). Read back as one part with its outline.
    """
    if not (inkscape_label(group) or group.get("data-name")) or len(inner) != 2:
        return None
    fill, outline = inner
    if any(e.getparent() is not group or inkscape_label(e) or e.get("data-name") for e in inner):
        return None
    if etree.QName(outline).localname != "path" or len(re.findall(r"[Mm]", outline.get("d") or "")) < 2:
        return None
    if (style_property(outline, "fill") or "none").strip() in ("none", "transparent"):
        return None
    return fill, outline


def _not_drawn(element, r):
    entry = f"{describe(element)} (line {element.sourceline}"
    if etree.QName(element).localname == "use":
        r.clones = True
        href = element.get(f"{{{XLINK_NS}}}href") or element.get("href")
        if href:
            entry += f", a clone of {href[:80]!r}"
    r.not_drawn.append(entry + ")")


def _part(element, name_from, hidden, opacity, order, where, r, shapes, outline=None):
    name = part_name(name_from)
    line = element.sourceline
    label = f"{where}{describe(element)}"
    if name is None:
        r.problem(label, "a part needs a name: give the shape a label (Inkscape: Object > Object Properties > "
                         "Label) or an id", line)
        return None
    where = f"{where}part {name!r}" + (f" (#{element.get('id')})" if element.get("id") not in (None, name) else "")
    shape = shapes.get(element)
    if shape is None:
        r.problem(where, "the shape has no geometry (an empty path, or a zero-size rect/circle)", line)
        return None
    matrix = (shape.transform if shape.transform is not None else se.Matrix()) * r.user_units
    stroke = stroke_of(element, shape, matrix, opacity, where, line, r)
    fill_value = shape.values.get("fill")
    line_part = stroke is not None and (fill_value is None or str(fill_value).strip() in ("none", "transparent"))
    if line_part:
        fill, gradient = np.ones(4), None  # a line part's color is its stroke's
    else:
        fill, gradient = fill_of(element, shape, where, line, r)
        if fill is None:
            return None
    for effect in ("filter", "clip-path", "mask"):
        if any(style_property(e, effect) not in (None, "none") for e in [element, *element.iterancestors()]):
            r.not_drawn.append(f"the {effect} of {name!r} (line {line})")
    loops = outline_loops(shape, matrix, where, line, r, allow_open=line_part)
    if loops is None:
        return None
    if outline is not None and stroke is None:
        stroke = stroke_from_outline(element, outline, loops, opacity, where, line, r, shapes)
    closed = None
    if line_part:
        closed = [c for _, _, c in loops]
        loops = [(p, n) for p, n, _ in loops]
        stroke = DrawnStroke(stroke.width, stroke.color, stroke.join, stroke.cap, stroke.miter_limit)
    data = data_attributes(element)
    if name_from is not element:
        data = {**data_attributes(name_from), **data}
    data["matrix"] = np.array([[matrix.a, matrix.c, matrix.e], [-matrix.b, -matrix.d, -matrix.f]])
    rule = str(shape.values.get("fill-rule", "nonzero")).strip()
    color = stroke.color if line_part else fill * [1, 1, 1, opacity]
    return DrawnPart(name, element.get("id") or "", line, loops, color, hidden, data, order,
                     fill_rule=rule if rule in ("evenodd", "nonzero") else "nonzero", stroke=stroke, closed=closed,
                     gradient=gradient)
