"""Reading an SVG drawing into a raw record: views, parts, outlines, colors (no meshing here).

Design notes
------------
* Structure comes from the XML tree (lxml, with line numbers, no entities,
  no network): the top-level groups are views (Inkscape layers) or poses; the
  filled shapes inside a view are its parts.
* Geometry and colors come from svgelements, which knows SVG's semantics:
  transforms, arcs and curves, units, ``viewBox``, CSS styles and inherited
  fills. Hidden elements are made visible in the copy svgelements reads (it
  skips them otherwise) and each shape is keyed back to its XML element.
  That copy holds no clones (``<use>`` is never expanded: a clone is not a
  part), only the attributes svgelements reads, and the stylesheets already
  applied (`_apply_stylesheets`): svgelements' own handling of those costs
  time that grows with their product.
* Every limit (the ``MAX_*`` constants below, docs/authoring.md "Limits") is
  checked before the work it bounds, most in one pass over the XML tree
  before svgelements reads anything.
* Curves are flattened finely (a step of 1/300 of the shape's size, at least
  8 points a segment); the path's nodes are kept as marks, because outlines
  are matched node to node across views.
* Coordinates come out in the root's user units (the viewBox's numbers: what
  an editor shows and writes; a length in mm inside is converted at 96 per
  inch, as SVG says) with y up (y negated); the caller moves the origin.
"""
import copy
import io
import itertools
import math
import os
import re
import stat
from dataclasses import dataclass, field
from typing import Optional, Union

import numpy as np
import shapely
import svgelements as se
from lxml import etree

from toon25d.core import NAMED_VIEWS
from toon25d.core.closest_name import closest_name

from .boundary_loops import MAX_LOOPS
from .errors import DrawingProblem
from .svg_gradients import GradientError, PlacedGradient, gradient_id, read_gradient

SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
XLINK_NS = "http://www.w3.org/1999/xlink"
SHAPE_TAGS = {"path", "rect", "circle", "ellipse", "polygon", "polyline", "line"}
NOT_DRAWN_TAGS = {"text", "image", "use", "foreignObject"}
# Drawings bigger than this are refused before parsing (a character is kilobytes to a few megabytes).
MAX_BYTES = 64 * 1024 * 1024
_KEY = "data-toon25d-key"
# Page coordinates past this cannot be meshed at any useful edge length (and the model format refuses them).
MAX_COORDINATE = 1e9

# Limits on what a drawing may hold, checked before anything costly: each bounds time or memory that
# grows with it, and each is far above a real character (the largest sample, parade, is 27 parts in
# 8 views: 1.2 MB, 225 elements, 118 path numbers in its longest path). See docs/authoring.md, "Limits".
#
# Markup tags ('<' in the file), counted before parsing: libxml2 keeps about 130 bytes an element.
MAX_TAGS = 200_000
# Elements once parsed: svgelements reads every one, at about 0.1 ms each.
MAX_ELEMENTS = 50_000
# Attributes on one element (an Inkscape page has about 25): lxml lists them in quadratic time.
MAX_ATTRIBUTES = 256
# Numbers in one shape's path data or points (about 5,000 curves or 15,000 straight segments):
# svgelements parses, bounds and flattens every segment in Python, about 0.5 ms a curve.
MAX_SHAPE_NUMBERS = 30_000
# Numbers in every shape's path data and points together (the same cost, summed over the file).
MAX_DRAWING_NUMBERS = 150_000
# Numbers in the transforms from the root down to one element: svgelements joins and parses them
# again for every element below (a transform has 1 to 6).
MAX_TRANSFORM_NUMBERS = 600
# Class names in all class attributes together: each one looks up the element's style rules.
MAX_CLASS_NAMES = 100_000
# Characters in all <style> sheets together (Illustrator writes a few kilobytes): each selector of
# each rule is merged into that selector's properties.
MAX_STYLESHEET = 256 * 1024
# Key views in one pose (each pair is compared for the same rotation) and in all poses.
MAX_VIEWS = 100
MAX_KEY_VIEWS = 1_000
# Shapes (parts) in one view, and in all views and poses together: each is meshed or matched, at
# about 10 to 40 ms for even the smallest.
MAX_PARTS = 256
MAX_DRAWN_PARTS = 2_048
# Links in a gradient's href chain (editors write one or two: stops, and a gradient that uses them).
MAX_GRADIENT_LINKS = 64
# Subpaths (outlines and holes) of one part: the nesting's own limit (`boundary_loops.MAX_LOOPS`),
# checked here before any curve is flattened, so that it is located.
MAX_PART_LOOPS = MAX_LOOPS
# Points of one part's outlines once its curves are flattened (a smooth outline is about 1,000),
# and of every part in every view together: the meshing and matching work on these points, and
# the import's outline distance compares every drawn point with every boundary edge.
MAX_PART_POINTS = 20_000
MAX_DRAWING_POINTS = 1_000_000


@dataclass
class DrawnPart:
    """One part as drawn in one view.

    Attributes
    ----------
    name : str
    element : str
        The element's id (or tag) for messages.
    line : int or None
    loops : list of ((m, 2) array, (m,) bool array)
        Every closed subpath: dense points (page units, y up) and node marks.
    color : (4,) array
        sRGB straight alpha, 0..1.
    hidden : bool
    data : dict
        The element's ``data-toon25d-*`` attributes (name without the prefix),
        with `matrix`, the element's 2x3 transform to page units (y up).
    order : int
        Stacking index in its view (0 is the back).
    model_loops : list or None
        `loops` moved to the model's origin (set by `drawing_to_document`).
    mirrored : bool
        Made by ``--mirror`` from another view's part.
    fill_rule : {"nonzero", "evenodd"}
    stroke : DrawnStroke or None
        The shape's stroke (its outline), if it has one.
    closed : list of bool or None
        A line part (a stroke without a fill): per entry of `loops`, whether
        that subpath is closed; None for a filled part.
    gradient : svg_gradients.PlacedGradient or None
        A gradient fill (then `color` is white with the fill's opacity).
    """

    name: str
    element: str
    line: int
    loops: list
    color: np.ndarray
    hidden: bool
    data: dict
    order: int
    model_loops: list = None
    mirrored: bool = False
    fill_rule: str = "nonzero"
    stroke: "DrawnStroke" = None
    closed: list = None
    gradient: object = None

    @property
    def is_line(self) -> bool:
        """A stroke without a fill: the part is its line."""
        return self.closed is not None


@dataclass(frozen=True)
class DrawnStroke:
    """A shape's stroke as drawn in one view.

    Attributes
    ----------
    width : float
        User units (the shape's transforms applied).
    color : (4,) array
        sRGB straight alpha: stroke color times stroke-opacity times the
        opacities of the shape and its groups.
    join : {"miter", "round", "bevel"}
    cap : {"butt", "round", "square"}
    miter_limit : float
    """

    width: float
    color: np.ndarray
    join: str = "miter"
    cap: str = "butt"
    miter_limit: float = 4.0


@dataclass
class DrawnView:
    """One view: its label, rotation and parts in document (back to front) order."""

    name: str
    angles: tuple
    preset: str
    element: str
    line: int
    parts: list = field(default_factory=list)
    mirror_of: str = None  # made by mirroring this view (--mirror, or a missing side view)


@dataclass
class DrawnPose:
    """A pose group (``pose NAME t=T``) or the whole drawing when it has no poses."""

    name: str
    time: float
    views: list
    element: str = ""
    line: int = None


@dataclass
class Drawing:
    """The raw record of an SVG drawing.

    Attributes
    ----------
    source : str
    poses : list of DrawnPose
    posed : bool
        Whether the drawing used pose groups.
    root : dict
        The root's ``data-toon25d-*`` attributes (name without the prefix).
    problems : list of DrawingProblem
        Errors found while reading.
    warnings : list of str
    inferred : list of (view name, part name)
        Parts a view leaves out (filled in by `drawing_to_document`).
    """

    source: str
    poses: list
    posed: bool
    root: dict
    problems: list
    warnings: list
    inferred: list = field(default_factory=list)


class _Reader:
    def __init__(self, source):
        self.source = source
        self.problems = []
        self.warnings = []
        self.not_drawn = []
        self.clones = False  # a <use> is among the not drawn
        self.user_units = None  # page units -> the root's user units (set with the geometry)
        self.ids = None  # id -> first element with it (built on the first gradient fill)
        self.points = 0  # flattened outline points so far, of every part

    def problem(self, where, message, line=None):
        self.problems.append(DrawingProblem(self.source, where, message, line))


def read_svg(data: bytes, source: str = "<drawing>") -> Drawing:
    """Read an SVG drawing's views and parts.

    Parameters
    ----------
    data : bytes
        The file's contents.
    source : str
        Its name, for messages.

    Returns
    -------
    drawing : Drawing
        `problems` lists what is wrong; the caller stops when it is not empty.
    """
    r = _Reader(source)
    if len(data) > MAX_BYTES:
        r.problem("", f"file too large for a drawing ({len(data)} bytes, the limit is {MAX_BYTES})")
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    tags = data.count(b"<")
    if tags > MAX_TAGS:
        r.problem("", f"too much markup for a drawing: {tags:,} tags ('<'), the limit is {MAX_TAGS:,} (a character "
                      "has hundreds; hint: delete what the drawing does not need, such as traced or hidden layers)")
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    # Internal entities only (old Illustrator files declare their namespaces as entities); libxml2 caps
    # their expansion, and nothing external is ever loaded.
    parser = etree.XMLParser(resolve_entities="internal", no_network=True, huge_tree=False, remove_comments=True)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as e:
        line = e.position[0] if getattr(e, "position", None) else None
        r.problem("", f"not an SVG file: the XML does not parse ({e.msg})", line)
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    if root.tag != f"{{{SVG_NS}}}svg":
        r.problem("", f"not an SVG file: the root element is <{etree.QName(root).localname}>, expected <svg> "
                      f"in the SVG namespace")
        return Drawing(source, [], False, {}, r.problems, r.warnings)

    if not _within_limits(root, r):
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    shapes = _geometry(root, r)
    if shapes is None:
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    root_data = _data_attributes(root)
    poses, loose, posed = [], [], False
    for child in root:
        if not isinstance(child.tag, str):
            continue
        tag = etree.QName(child).localname
        if tag != "g":
            if tag in SHAPE_TAGS:
                r.warnings.append(f"{_describe(child)} (line {child.sourceline}) is outside every view layer: ignored")
            continue
        label = _group_label(child)
        if label.startswith("#"):
            continue
        if label.split()[:1] == ["pose"]:
            posed = True
            pose = _pose(child, label, r, shapes)
            if pose is not None:
                poses.append(pose)
            continue
        view = _view(child, label, r, shapes)
        if view is not None:
            loose.append(view)
    if posed and loose:
        r.problem("", f"the drawing mixes pose groups with views outside them ({', '.join(v.name for v in loose)}): "
                      "put every view inside a 'pose NAME t=T' group, or use no pose groups")
    if not posed:
        poses = [DrawnPose("default", 0.0, loose)]
    if not any(p.views for p in poses):
        r.problem("", "no views: a view is a top-level group (an Inkscape layer) labelled like 'front' or "
                      "'side yaw=90', holding the parts as filled shapes")
    if r.not_drawn:
        r.warnings.append("not drawn (only filled shapes become parts): " + ", ".join(r.not_drawn[:8])
                          + (f" and {len(r.not_drawn) - 8} more" if len(r.not_drawn) > 8 else "")
                          + (" (hint: a clone is not a part, and never moves the shape it shows; Inkscape's "
                             "Edit > Clone > Unlink Clone makes it a path, to label as a part of its own)"
                             if r.clones else ""))
    return Drawing(source, poses, posed, root_data, r.problems, r.warnings)


def read_svg_file(path: Union[str, os.PathLike]) -> Drawing:
    """`read_svg` of a file (only regular files are read).

    The file is opened without blocking and checked once open, so a FIFO, a
    device or a link to one is refused without waiting on it, even if the path
    changes between a check and the open.
    """
    path = os.fspath(path)

    def refused(message):
        return Drawing(path, [], False, {}, [DrawingProblem(path, "", message)], [])

    if not os.path.isfile(path):
        return refused("no such file (or not a regular file)")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as e:
        return refused(f"cannot open the file: {e.strerror}")
    with open(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            return refused("no such file (or not a regular file)")
        try:
            data = f.read(MAX_BYTES + 1)
        except OSError as e:
            return refused(f"cannot read the file: {e.strerror}")
    return read_svg(data, path)


# -- labels ----------------------------------------------------------------

# The six named views (the paper's buttons), as core defines them.
PRESET_ANGLES = {name: tuple(float(a) for a in angles) for name, angles in NAMED_VIEWS.items()}
_ANGLE_KEYS = ("yaw", "pitch", "roll")


def parse_view_label(label: str) -> tuple[str, tuple[float, float, float], Optional[str]]:
    """A view label into its name, angles and preset.

    ``NAME`` (a preset: front, right, left, back, top, bottom) or
    ``NAME yaw=Y pitch=P roll=R`` (degrees; missing angles are 0).

    Returns
    -------
    name : str
    angles : (yaw, pitch, roll)
    preset : str or None

    Raises
    ------
    ValueError
        With a message that says what is wrong and what would parse.
    """
    words = label.split()
    if not words:
        raise ValueError("empty view label (expected 'NAME' or 'NAME yaw=Y pitch=P roll=R')")
    name, rest = words[0], words[1:]
    if "=" in name:
        raise ValueError(f"view label {label!r} starts with an angle: the name comes first, e.g. 'side {name}'")
    angles = {}
    for word in rest:
        key, eq, value = word.partition("=")
        if not eq:
            raise ValueError(f"view label {label!r}: {word!r} is not KEY=VALUE (a view name has no spaces; "
                             "expected 'NAME yaw=Y pitch=P roll=R')")
        if key not in _ANGLE_KEYS:
            hint = _did_you_mean(key, _ANGLE_KEYS)
            raise ValueError(f"view label {label!r}: unknown key {key!r}{hint} (expected yaw, pitch, roll)")
        if key in angles:
            raise ValueError(f"view label {label!r}: {key} is given twice")
        try:
            number = float(value.rstrip("°"))
        except ValueError:
            raise ValueError(f"view label {label!r}: {key}={value!r} is not a number of degrees") from None
        if not math.isfinite(number):
            raise ValueError(f"view label {label!r}: {key} must be finite")
        angles[key] = number
    if not angles:
        if name not in PRESET_ANGLES:
            hint = _did_you_mean(name, PRESET_ANGLES)
            raise ValueError(f"view label {label!r}: {name!r} is not a preset view{hint}, so it needs its angles, "
                             f"e.g. '{name} yaw=45' (presets: {', '.join(PRESET_ANGLES)})")
        return name, PRESET_ANGLES[name], name
    return name, tuple(angles.get(k, 0.0) for k in _ANGLE_KEYS), None


def _did_you_mean(word, options):
    close = closest_name(word, options)
    return f" (did you mean {close!r}?)" if close is not None else ""


def _label(element):
    return element.get(f"{{{INKSCAPE_NS}}}label")


def _group_label(group):
    """A view or pose group's label: Inkscape's label, else ``data-name`` (Illustrator's; it survives
    Inkscape's plain-SVG export, which drops Inkscape's labels), else its id."""
    for value in (_label(group), group.get("data-name"), group.get("id")):
        if value is not None and value.strip():
            return value.strip()
    return ""


def _part_name(element):
    """A part's name: its Inkscape label, else ``data-name`` (Illustrator's), else its id."""
    for value in (_label(element), element.get("data-name"), element.get("id")):
        if value is not None and value.strip():
            return value.strip()
    return None


def _describe(element):
    tag = etree.QName(element).localname
    ident = element.get("id")
    return f"<{tag} id={ident!r}>" if ident else f"<{tag}>"


# -- limits -----------------------------------------------------------------

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
# Shapes in any namespace, as `_part_elements` takes them (lxml's "{*}" also matches no namespace).
_SHAPE_PATTERNS = tuple(f"{{*}}{tag}" for tag in sorted(SHAPE_TAGS))
_NOT_DRAWN_PATTERNS = tuple(f"{{*}}{tag}" for tag in sorted(NOT_DRAWN_TAGS))


def _count_at_most(items, limit):
    """How many `items` there are, counted no further than ``limit + 1`` (a huge input costs no more)."""
    return sum(1 for _ in itertools.islice(items, limit + 1))


def _within_limits(root, r):
    """Whether the drawing is within the limits on elements, attributes, class names, stylesheets, path
    numbers (then `_within_view_limits`' on views and parts).

    One pass over the XML tree, before svgelements reads anything: what is
    over a limit becomes one located problem (the first found), and the
    reading stops there.
    """
    numbers = classes = sheets = 0
    for count, element in enumerate(root.iter(), 1):
        if count > MAX_ELEMENTS:
            r.problem("", f"too many elements: over {MAX_ELEMENTS:,}, the limit (a character has hundreds; hint: "
                          "delete what the drawing does not need, such as traced or hidden layers)")
            return False
        if not isinstance(element.tag, str):
            continue
        line = element.sourceline
        attributes = len(element.attrib)
        if attributes > MAX_ATTRIBUTES:
            r.problem(_describe(element), f"{attributes:,} attributes, over the limit of {MAX_ATTRIBUTES} on one "
                                          "element (hint: delete the ones the drawing does not need)", line)
            return False
        names = element.get("class")
        if names is not None:
            classes += names.count(" ") + 1  # svgelements splits at every space
            if classes > MAX_CLASS_NAMES:
                r.problem(_describe(element), f"over {MAX_CLASS_NAMES:,} class names in the drawing's class "
                                              "attributes together, the limit (editors write one or two an element)",
                          line)
                return False
        if _svgelements_tag(element) == "style" and element.text:
            sheets += len(element.text)
            if sheets > MAX_STYLESHEET:
                r.problem(_describe(element), f"over {MAX_STYLESHEET:,} characters in the drawing's <style> sheets "
                                              "together, the limit (editors write a few thousand)", line)
                return False
        tag = etree.QName(element).localname
        geometry = element.get("d") if tag == "path" else element.get("points") if tag in ("polygon", "polyline") \
            else None
        if tag in SHAPE_TAGS and geometry:
            found = _count_at_most(_NUMBER.finditer(geometry), MAX_SHAPE_NUMBERS)
            if found > MAX_SHAPE_NUMBERS:
                r.problem(_describe(element), f"over {MAX_SHAPE_NUMBERS:,} numbers in its "
                                              f"{'path data' if tag == 'path' else 'points'}, the limit for one shape "
                                              "(hint: Inkscape's Path > Simplify, or split the shape)", line)
                return False
            numbers += found
            if numbers > MAX_DRAWING_NUMBERS:
                r.problem(_describe(element), f"over {MAX_DRAWING_NUMBERS:,} numbers in the path data and points of "
                                              "every shape up to here, the limit for a drawing (hint: Path > "
                                              "Simplify, or delete shapes the drawing does not need)", line)
                return False
    return _within_view_limits(root, r)


def _within_view_limits(root, r):
    """Whether the views and their shapes are within `MAX_VIEWS`, `MAX_KEY_VIEWS`, `MAX_PARTS`, `MAX_DRAWN_PARTS`.

    The groups are found as `read_svg` finds them; every shape under a view
    counts (an upper bound on its parts).
    """
    poses, loose = [], []
    for child in root:
        if not isinstance(child.tag, str) or etree.QName(child).localname != "g":
            continue
        label = _group_label(child)
        if label.startswith("#"):
            continue
        if label.split()[:1] == ["pose"]:
            poses.append((child, [g for g in child if isinstance(g.tag, str) and g.tag == f"{{{SVG_NS}}}g"
                                  and not _group_label(g).startswith("#")]))
        else:
            loose.append(child)
    key_views = 0
    for group, views in ([(None, loose)] if loose else []) + poses:
        where = f"pose group {_group_label(group)!r}" if group is not None else ""
        if len(views) > MAX_VIEWS:
            r.problem(where, f"{len(views):,} views, over the limit of {MAX_VIEWS} in one pose (a turnaround has "
                             "up to about 16)", group.sourceline if group is not None else None)
            return False
        key_views += len(views)
        if key_views > MAX_KEY_VIEWS:
            r.problem(where, f"over {MAX_KEY_VIEWS:,} views in all poses together, the limit",
                      group.sourceline if group is not None else None)
            return False
    drawn = 0
    for view in loose + [v for _, views in poses for v in views]:
        shapes = _count_at_most(view.iter(*_SHAPE_PATTERNS), MAX_PARTS)
        if shapes > MAX_PARTS:
            r.problem(f"layer {_describe(view)}", f"over {MAX_PARTS:,} shapes in one view, the limit for its parts "
                                                  "(hint: join the shapes of one part into one path with Path > "
                                                  "Combine)", view.sourceline)
            return False
        drawn += shapes
        if drawn > MAX_DRAWN_PARTS:
            r.problem(f"layer {_describe(view)}", f"over {MAX_DRAWN_PARTS:,} shapes in the views up to here, the limit "
                                                  "for the parts of every view and pose together", view.sourceline)
            return False
    return True


# -- structure --------------------------------------------------------------

def _pose(group, label, r, shapes):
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
            child_label = _group_label(child)
            if child_label.startswith("#"):
                continue
            view = _view(child, child_label, r, shapes, pose=m.group(1))
            if view is not None:
                views.append(view)
    return DrawnPose(m.group(1), time, views, group.get("id", ""), group.sourceline)


def _view(group, label, r, shapes, pose=None):
    prefix = f"pose {pose!r} > " if pose else ""
    try:
        name, angles, preset = parse_view_label(label)
    except ValueError as e:
        r.problem(f"{prefix}layer {_describe(group)}", str(e), group.sourceline)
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
        child_hidden = hidden or _is_hidden(child)
        child_opacity = opacity * _opacity(child)
        if tag in SHAPE_TAGS:
            yield child, child, child_hidden, child_opacity, None
        elif tag == "g":
            # Three shapes are enough to know (lxml's filter runs in C: nested groups cost no Python loop).
            inner = list(itertools.islice(child.iter(*_SHAPE_PATTERNS), 3))
            pair = _stroke_to_path_pair(child, inner)
            if pair is not None:
                fill, outline = pair
                yield (fill, child, child_hidden or _is_hidden(fill), child_opacity * _opacity(fill),
                       (outline, _opacity(outline)))
            elif (_label(child) or child.get("data-name")) and len(inner) == 1:
                # A labelled group around one shape is that part (Inkscape's groups keep their label).
                shape = inner[0]
                for other in child.iter(*_NOT_DRAWN_PATTERNS):
                    _not_drawn(other, r)
                chain_hidden, chain_opacity = child_hidden, child_opacity
                for e in shape.iterancestors():
                    if e is child:
                        break
                    chain_hidden = chain_hidden or _is_hidden(e)
                    chain_opacity *= _opacity(e)
                yield shape, child, chain_hidden or _is_hidden(shape), chain_opacity * _opacity(shape), None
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
    if not (_label(group) or group.get("data-name")) or len(inner) != 2:
        return None
    fill, outline = inner
    if any(e.getparent() is not group or _label(e) or e.get("data-name") for e in inner):
        return None
    if etree.QName(outline).localname != "path" or len(re.findall(r"[Mm]", outline.get("d") or "")) < 2:
        return None
    if (_property(outline, "fill") or "none").strip() in ("none", "transparent"):
        return None
    return fill, outline


def _not_drawn(element, r):
    entry = f"{_describe(element)} (line {element.sourceline}"
    if etree.QName(element).localname == "use":
        r.clones = True
        href = element.get(f"{{{XLINK_NS}}}href") or element.get("href")
        if href:
            entry += f", a clone of {href[:80]!r}"
    r.not_drawn.append(entry + ")")


def _style(element):
    out = {}
    for item in (element.get("style") or "").split(";"):
        key, _, value = item.partition(":")
        if key.strip():
            out[key.strip()] = value.strip()
    return out


def _property(element, name):
    style = _style(element)
    return style[name] if name in style else element.get(name)


def _inherited(element, name):
    """A style property of the element or, where it has none, of the nearest group that has one."""
    for e in [element, *element.iterancestors()]:
        value = _property(e, name)
        if value is not None and str(value).strip() not in ("", "inherit"):
            return value
    return None


def _is_hidden(element):
    return (_property(element, "display") or "").strip() == "none" or \
        (_property(element, "visibility") or "").strip() in ("hidden", "collapse")


def _opacity(element):
    value = _property(element, "opacity")
    try:
        return min(1.0, max(0.0, float(value))) if value is not None else 1.0
    except ValueError:
        return 1.0


def _data_attributes(element):
    return {k[len("data-toon25d-"):]: v for k, v in element.attrib.items()
            if isinstance(k, str) and k.startswith("data-toon25d-") and k != _KEY}


# -- stylesheets -------------------------------------------------------------

def _strip_css_comments(text):
    """``re.sub(svgelements.REGEX_CSS_COMMENT, "", text)`` in linear time (the pattern is quadratic on an
    unclosed ``/*``): ``/* ... */``, and ``//`` to the end of its line."""
    out, i, n = [], 0, len(text)
    unclosed = False  # no '*/' after some '/*': every later '/*' is no comment either
    while True:
        j = text.find("/", i)
        if j < 0 or j + 1 >= n:
            out.append(text[i:])
            return "".join(out)
        after = text[j + 1]
        if after == "*" and not unclosed:
            end = text.find("*/", j + 2)
            if end >= 0:
                out.append(text[i:j])
                i = end + 2
                continue
            unclosed = True
        if after == "/":
            end = text.find("\n", j + 2)
            out.append(text[i:j])
            i = n if end < 0 else end
            continue
        out.append(text[i:j + 1])
        i = j + 1


def _css_rules(text):
    """``re.findall(svgelements.REGEX_CSS_STYLE, text)`` in linear time (the pattern is quadratic on text
    without braces): (selectors, declarations) pairs, as ``SELECTORS { DECLARATIONS }`` matches."""
    rules, p, n = [], 0, len(text)
    while p < n:
        q = text.find("{", p)
        if q < 0:
            break
        if q == p:
            p += 1
            continue
        r = text.find("}", q + 1)
        if r < 0:
            break
        if r == q + 1:
            p = q + 1
            continue
        body = text[q + 1:r]
        lead = len(body) - len(body.lstrip())
        rules.append((text[p:q], body[min(lead, len(body) - 1):]))
        p = r + 1
    return rules


def _declaration(item, names):
    """What one ';'-separated style item sets, as svgelements reads it: ``KEY:VALUE`` (exactly one ':')."""
    parts = item.split(":")
    if len(parts) == 2:
        key = parts[0].strip()
        if key in names:
            return {key: parts[1].strip()}
    return {}


class _Rules:
    """One selector's declarations, as svgelements keeps them: the text of its rules joined by ';'.

    The text may be as long as the sheet, so it is kept as what matters of
    it: its ';'-separated items' count, the first and last items verbatim
    (svgelements runs the ``*`` rules' last item into the tag rules' first),
    and what the items between set (`middle`, the last of each property wins).
    """

    __slots__ = ("count", "first", "middle", "last")

    def __init__(self, count, first, middle, last):
        self.count, self.first, self.middle, self.last = count, first, middle, last

    @classmethod
    def of(cls, text, names):
        items = text.split(";")
        middle = {}
        for item in items[1:-1]:
            middle.update(_declaration(item, names))
        return cls(len(items), items[0], middle, items[-1])

    def every(self, names):
        """What all the items set."""
        if self.count == 1:
            return _declaration(self.first, names)
        return {**_declaration(self.first, names), **self.middle, **_declaration(self.last, names)}

    def but_last(self, names):
        return {} if self.count == 1 else {**_declaration(self.first, names), **self.middle}

    def but_first(self, names):
        return {} if self.count == 1 else {**self.middle, **_declaration(self.last, names)}

    def then(self, other, names):
        """This text with `other` appended as svgelements appends a rule: a ';' between, unless it ends with one."""
        if self.count >= 2 and self.last == "":
            return _Rules(self.count - 1 + other.count, self.first, {**self.middle, **other.but_last(names)}, other.last)
        return _Rules(self.count + other.count, self.first, {**self.but_first(names), **other.but_last(names)},
                      other.last)

    def run_into(self, other, names):
        """What this text followed directly by `other` sets (svgelements' ``*`` rules, then the tag's)."""
        return {**self.but_last(names), **_declaration(self.last + other.first, names), **other.but_first(names)}


def _apply_stylesheets(doc, names):
    """Give every element of svgelements' copy its stylesheet properties inline, then empty the sheets.

    svgelements joins the text of every rule that matches an element into its
    style and parses that text again for each element: a long sheet times many
    elements takes hours, and its patterns take quadratic time on some text.
    Here each rule is parsed once (`_css_rules`), and each element gets, as
    its inline style, the properties svgelements would have given it (among
    `names`, the ones it reads): the rules of the sheets before it in the
    document, in svgelements' order (``*``, its tag, ``#id``, then for each
    class ``.class`` and ``tag.class``, then its own style), the last of each
    property winning; nothing for an element under ``display:none`` (nor for
    the sheets there). The class attributes go too.
    """
    rules = {}
    joined = {}  # (the * rules, a tag's rules) -> what they set run together
    hidden = set()  # elements svgelements does not look into (display:none)
    display = {None: None}
    for event, element in etree.iterwalk(doc, events=("start", "end")):
        if not isinstance(element.tag, str):
            continue
        parent = element.getparent()
        if event == "end":
            if element not in hidden and _svgelements_tag(element) == "style":
                text = _strip_css_comments(element.text or "").strip()
                for selectors, body in _css_rules(text):
                    parsed = _Rules.of(body.strip(), names)
                    for selector in selectors.strip().split(","):
                        selector = selector.strip()
                        rules[selector] = rules[selector].then(parsed, names) if selector in rules else parsed
            continue
        if parent in hidden:
            hidden.add(element)
            continue
        if rules:
            tag = _svgelements_tag(element)
            star, own = rules.get("*"), rules.get(tag)
            if star is not None and own is not None:
                if (star, own) not in joined:
                    joined[(star, own)] = star.run_into(own, names)
                css = dict(joined[(star, own)])
            elif star is not None or own is not None:
                css = (star if star is not None else own).every(names)
            else:
                css = {}
            matched = [rules.get("#" + element.get("id"))] if element.get("id") is not None else []
            for name in (element.get("class") or "").split(" ") if element.get("class") is not None else ():
                matched += [rules.get("." + name), rules.get(f"{tag}.{name}")]
            for selected in matched:
                if selected is not None:
                    css.update(selected.every(names))
            if css:
                inline = element.get("style")
                text = ";".join(f"{key}:{value}" for key, value in css.items())
                element.set("style", text + (";" + inline if inline else "") if inline is not None else text)
        if element.get("class") is not None:
            del element.attrib["class"]
        own_display = _declarations_of(element.get("style"), names).get("display", element.get("display"))
        display[element] = own_display if own_display is not None else display.get(parent)
        if display[element] is not None and display[element].lower() == "none":
            hidden.add(element)
    for element in doc.iter():
        if isinstance(element.tag, str) and _svgelements_tag(element) == "style":
            element.text = None


def _declarations_of(style, names):
    out = {}
    for item in (style or "").split(";"):
        out.update(_declaration(item, names))
    return out


def _svgelements_tag(element):
    """An element's tag as svgelements names it (it cuts 28 characters off what starts like the SVG namespace)."""
    tag = element.tag
    return tag[28:] if tag.startswith("{http://www.w3.org/2000/svg") else tag


# -- geometry ---------------------------------------------------------------

def _svgelements_names():
    """The attribute (and style property) names svgelements reads, and the ones read here from its shapes."""
    names = {value for name, value in vars(se).items() if name.startswith("SVG_ATTR_") and isinstance(value, str)}
    return frozenset(names | {se.SVG_HREF, se.XLINK_HREF, "fill-rule", _KEY})


def _geometry(root, r):
    """svgelements' shapes for every shape element, by key (hidden ones included).

    svgelements reads a copy of the tree without what it must not see:
    ``<use>`` elements (clones are not parts, and svgelements would expand
    them, exponentially for nested ones, giving each copy the key of the shape
    it clones); the attributes and style properties it does not read (every
    element inherits its groups' attributes there, so unread ones would only
    cost time); and the stylesheets, applied here once (`_apply_stylesheets`)
    instead of there for every element.
    """
    names = _svgelements_names()
    doc = copy.deepcopy(root)
    clones = []
    for k, element in enumerate(doc.iter()):
        if not isinstance(element.tag, str):
            continue
        if _svgelements_tag(element) == "use":  # what svgelements would expand (no namespace too)
            clones.append(element)
        for name in [name for name in element.attrib.keys() if name not in names]:
            del element.attrib[name]
        element.set(_KEY, str(k))
        # svgelements skips what is not rendered; hidden parts still have shapes.
        style = element.get("style")
        if style is not None:
            style = re.sub(r"(display\s*:\s*none|visibility\s*:\s*(hidden|collapse))\s*;?", "", style)
            element.set("style", ";".join(item for item in style.split(";") if item.split(":")[0].strip() in names))
        if element.get("display") == "none":
            del element.attrib["display"]
        if element.get("visibility") in ("hidden", "collapse"):
            del element.attrib["visibility"]
    for element in clones:
        element.getparent().remove(element)
    _apply_stylesheets(doc, names)
    if not _within_transform_limit(doc, names, r):
        return None
    keyed = {}
    for k, element in enumerate(root.iter()):
        if isinstance(element.tag, str):
            keyed[element] = str(k)
    try:
        svg = se.SVG.parse(io.BytesIO(etree.tostring(doc)), reify=False)
        # Shapes come with the root's viewBox-to-viewport scaling; the model is in user units (the
        # numbers an editor shows and writes), so that scaling is taken back out.
        viewport = se.Matrix(svg.viewbox_transform) if getattr(svg, "viewbox_transform", None) else se.Matrix()
        r.user_units = ~viewport
        parsed = {}
        for e in svg.elements():
            key = e.values.get(_KEY) if isinstance(e, se.Shape) else None
            # `values` inherit from groups, so only the shape's own key counts.
            if key is not None and e.values.get("tag") in SHAPE_TAGS:
                parsed[key] = e
    except Exception as e:  # noqa: BLE001  svgelements raises plain ValueError, IndexError... on malformed geometry
        r.problem("", f"the SVG's geometry does not parse: {type(e).__name__}: {e}")
        return None
    return {element: parsed.get(key) for element, key in keyed.items()}


def _within_transform_limit(doc, names, r):
    """Whether no element of svgelements' copy has over `MAX_TRANSFORM_NUMBERS` numbers in its transforms
    and its groups' (svgelements joins them into one text for each element, and parses it there).

    An element's transform is its style's (stylesheets applied) or else its
    attribute, as svgelements takes it.
    """
    chains = {None: 0}  # element -> numbers in the transforms from the root down to it
    for element in doc.iter():
        if not isinstance(element.tag, str):
            continue
        transform = _declarations_of(element.get("style"), names).get("transform", element.get("transform"))
        chain = chains.get(element.getparent(), 0)
        if transform:
            chain += _count_at_most(_NUMBER.finditer(transform), MAX_TRANSFORM_NUMBERS)
        if chain > MAX_TRANSFORM_NUMBERS:
            r.problem(_describe(element), f"its transforms and its groups' hold over {MAX_TRANSFORM_NUMBERS} numbers "
                                          "together, the limit (hint: Inkscape's Object > Transform, or ungrouping, "
                                          "joins transforms)", element.sourceline)
            return False
        if chain and len(element):
            chains[element] = chain
    return True


def _part(element, name_from, hidden, opacity, order, where, r, shapes, outline=None):
    name = _part_name(name_from)
    line = element.sourceline
    label = f"{where}{_describe(element)}"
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
    stroke = _stroke(element, shape, matrix, opacity, where, line, r)
    fill_value = shape.values.get("fill")
    line_part = stroke is not None and (fill_value is None or str(fill_value).strip() in ("none", "transparent"))
    if line_part:
        fill, gradient = np.ones(4), None  # a line part's color is its stroke's
    else:
        fill, gradient = _fill(element, shape, where, line, r)
        if fill is None:
            return None
    for effect in ("filter", "clip-path", "mask"):
        if any(_property(e, effect) not in (None, "none") for e in [element, *element.iterancestors()]):
            r.not_drawn.append(f"the {effect} of {name!r} (line {line})")
    loops = _loops(shape, matrix, where, line, r, allow_open=line_part)
    if loops is None:
        return None
    if outline is not None and stroke is None:
        stroke = _stroke_from_outline(element, outline, loops, opacity, where, line, r, shapes)
    closed = None
    if line_part:
        closed = [c for _, _, c in loops]
        loops = [(p, n) for p, n, _ in loops]
        stroke = DrawnStroke(stroke.width, stroke.color, stroke.join, stroke.cap, stroke.miter_limit)
    data = _data_attributes(element)
    if name_from is not element:
        data = {**_data_attributes(name_from), **data}
    data["matrix"] = np.array([[matrix.a, matrix.c, matrix.e], [-matrix.b, -matrix.d, -matrix.f]])
    rule = str(shape.values.get("fill-rule", "nonzero")).strip()
    color = stroke.color if line_part else fill * [1, 1, 1, opacity]
    return DrawnPart(name, element.get("id") or "", line, loops, color, hidden, data, order,
                     fill_rule=rule if rule in ("evenodd", "nonzero") else "nonzero", stroke=stroke, closed=closed,
                     gradient=gradient)


def _stroke_from_outline(element, outline, loops, opacity, where, line, r, shapes):
    """The `DrawnStroke` that Stroke to Path turned into the filled path `outline` (see `_stroke_to_path_pair`).

    Its color is the outline's fill; its width the one Inkscape leaves in the fill's style, else the
    outline's area over the fill's perimeter (exact for a straight-sided shape but for its corners).
    """
    element_outline, outline_opacity = outline
    ring = shapes.get(element_outline)
    if ring is None:
        return None
    color, _ = _fill(element_outline, ring, where, line, r)  # a gradient stroke plays its mean: see _fill
    if color is None:
        return None
    matrix = (ring.transform if ring.transform is not None else se.Matrix()) * r.user_units
    width = None
    try:
        given = _property(element, "stroke-width")
        if given is not None:
            width = float(re.sub(r"px$", "", given.strip())) * math.sqrt(abs(matrix.a * matrix.d - matrix.b * matrix.c))
    except ValueError:
        width = None
    if width is None or not (math.isfinite(width) and width > 0):
        ring_loops = _loops(ring, matrix, where, line, r)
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


def _stroke(element, shape, matrix, opacity, where, line, r):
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
    join = str(_inherited(element, "stroke-linejoin") or "miter").strip()
    cap = str(_inherited(element, "stroke-linecap") or "butt").strip()
    try:
        limit = float(_inherited(element, "stroke-miterlimit") or 4.0)
    except (TypeError, ValueError):
        limit = 4.0
    alpha = (c.alpha / 255.0) * stroke_opacity * stop_opacity * opacity
    color = np.array([c.red / 255.0, c.green / 255.0, c.blue / 255.0, alpha])
    return DrawnStroke(width, color, join if join in _JOINS else "miter", cap if cap in _CAPS else "butt",
                       limit if math.isfinite(limit) and limit >= 1.0 else 4.0)


def _fill(element, shape, where, line, r):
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
            color = _property(s, "stop-color") or "black"
            try:
                opacity = float(_property(s, "stop-opacity") or 1.0)
            except ValueError:
                opacity = 1.0
            return color, opacity
        href = grad.get(f"{{{XLINK_NS}}}href") or grad.get("href") or ""
        ident = href[1:] if href.startswith("#") else None
    return None


def _loops(shape, matrix, where, line, r, allow_open=False):
    """Closed subpaths as dense y-up points (user units) with node marks.

    With `allow_open` (a line part), open subpaths too, each entry then
    ``(points, nodes, closed)``.
    """
    path = se.Path(shape)
    path.transform = se.Matrix(matrix)
    path = abs(path)  # abs() applies the transform
    segments = list(path)
    if not segments:
        r.problem(where, "the shape has no outline", line)
        return None
    box = path.bbox()
    size = max(box[2] - box[0], box[3] - box[1]) if box else 0.0
    if box and not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in box):
        r.problem(where, f"coordinates out of range (over {MAX_COORDINATE:g} page units, or not finite)", line)
        return None
    if not size > 0:
        r.problem(where, "the shape has no area (zero size)", line)
        return None
    moves = sum(1 for seg in segments if isinstance(seg, se.Move))
    if moves > MAX_PART_LOOPS:
        r.problem(where, f"{moves:,} subpaths (outlines and holes) in one part, over the limit of "
                         f"{MAX_PART_LOOPS:,} (hint: split the part, or join its pieces, e.g. Inkscape's "
                         "Path > Union)", line)
        return None
    step = size / 300.0
    # How many points each curve flattens to, all counted before any is made (a path of many
    # curves, or of curves much longer than the shape is wide, asks for millions).
    counts = []
    for seg in segments:
        if isinstance(seg, (se.Move, se.Close, se.Line)):
            counts.append(1)
            continue
        est = _rough_length(seg)
        if not math.isfinite(est):
            r.problem(where, "a curve or arc of the outline has no finite points (an arc radius or a control point "
                             "too large?): redraw it", line)
            return None
        counts.append(max(8, min(2000, int(math.ceil(est / step)))))
    total = sum(counts)
    if total > MAX_PART_POINTS:
        r.problem(where, f"the outline's curves flatten to {total:,} points, over the limit of {MAX_PART_POINTS:,} "
                         "for one part (hint: Inkscape's Path > Simplify)", line)
        return None
    r.points += total
    if r.points > MAX_DRAWING_POINTS:
        r.problem(where, f"the outlines of the parts up to here flatten to over {MAX_DRAWING_POINTS:,} points, the "
                         "limit for a drawing (hint: Path > Simplify, or fewer views or parts)", line)
        return None
    loops, points, nodes, start = [], [], [], None
    closed_flags = []

    def finish(closed):
        if not points:
            return
        p = np.array(points)
        n = np.array(nodes)
        # A closing point on top of the first is the same node.
        if len(p) > 1 and np.linalg.norm(p[-1] - p[0]) <= 1e-9 * size:
            p, n = p[:-1], n[:-1]
            closed = True
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * size
        loops.append((p[keep], n[keep]))
        closed_flags.append(closed)

    for seg, count in zip(segments, counts):
        if isinstance(seg, se.Move):
            finish(False)
            points, nodes = [], []
            start = seg.end
            points.append((start.x, -start.y))
            nodes.append(True)
        elif isinstance(seg, se.Close):
            finish(True)
            points, nodes = [], []
        elif isinstance(seg, se.Line):
            points.append((seg.end.x, -seg.end.y))
            nodes.append(True)
        else:
            t = np.linspace(0.0, 1.0, count + 1)[1:]
            pts = np.asarray(seg.npoint(t), dtype=float)
            if not np.all(np.isfinite(pts)):
                r.problem(where, "a curve or arc of the outline has no finite points (an arc radius or a control "
                                 "point too large?): redraw it", line)
                return None
            for k, (x, y) in enumerate(pts):
                points.append((x, -y))
                nodes.append(k == len(pts) - 1)
    finish(False)
    good = []
    for (p, n), closed in zip(loops, closed_flags):
        if allow_open:
            if len(p) >= (3 if closed else 2):
                n = n.copy()
                n[0] = True
                if not closed:
                    n[-1] = True
                good.append((p, n, closed))
            continue
        if not closed:
            r.problem(where, "an open path: every outline of a part must be closed (hint: close it with 'z', "
                             "Inkscape: Path > Join, or draw the last node on the first)", line)
            return None
        if len(p) < 3:
            continue
        good.append((p, n))
    if not good:
        r.problem(where, "the line has no length" if allow_open else "the shape has no closed outline with an area",
                  line)
        return None
    return good


def _rough_length(seg):
    t = np.linspace(0.0, 1.0, 9)
    pts = np.asarray(seg.npoint(t), dtype=float)
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
