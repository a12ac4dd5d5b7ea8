"""Reading an SVG drawing into a raw record: views, parts, outlines, colors (no meshing here).

`read_svg` and `read_svg_file` are the entry; the reading's steps live in
modules of their own, each named after what it holds:

- `svg_limits`: the ``MAX_*`` limits and the checks before the work they bound;
- `svg_geometry`: svgelements' shapes, keyed back to the XML tree, after
  `svg_stylesheets` has applied the ``<style>`` sheets;
- `svg_structure`: the pose groups, views and parts, named by `svg_labels`,
  painted by `svg_paint`, outlined by `svg_outlines`, styled as
  `svg_properties` reads an element;
- `drawing_records`: what comes out (`Drawing`, `DrawnPose`, `DrawnView`,
  `DrawnPart`, `DrawnStroke`); `svg_vocabulary`: the namespaces and tags.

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
  applied (`svg_stylesheets.apply_stylesheets`): svgelements' own handling
  of those costs time that grows with their product.
* Every limit (the ``MAX_*`` constants of `svg_limits`, docs/authoring.md
  "Limits") is checked before the work it bounds, most in one pass over the
  XML tree before svgelements reads anything.
* Curves are flattened finely (a step of 1/300 of the shape's size, at least
  8 points a segment); the path's nodes are kept as marks, because outlines
  are matched node to node across views.
* Coordinates come out in the root's user units (the viewBox's numbers: what
  an editor shows and writes; a length in mm inside is converted at 96 per
  inch, as SVG says) with y up (y negated); the caller moves the origin.
"""
import os
import stat
from typing import Union

from lxml import etree

from .drawing_records import Drawing, DrawnPart, DrawnPose, DrawnStroke, DrawnView
from .errors import DrawingProblem
from .svg_geometry import read_shapes
from .svg_labels import PRESET_ANGLES, describe, group_label, parse_view_label
from .svg_limits import (MAX_ATTRIBUTES, MAX_BYTES, MAX_CLASS_NAMES, MAX_COORDINATE, MAX_DRAWING_NUMBERS,
                         MAX_DRAWING_POINTS, MAX_DRAWN_PARTS, MAX_ELEMENTS, MAX_GRADIENT_LINKS, MAX_KEY_VIEWS,
                         MAX_PART_LOOPS, MAX_PART_POINTS, MAX_PARTS, MAX_SHAPE_NUMBERS, MAX_STYLESHEET, MAX_TAGS,
                         MAX_TRANSFORM_NUMBERS, MAX_VIEWS, within_limits)
from .svg_properties import data_attributes
from .svg_structure import read_pose, read_view
from .svg_vocabulary import SHAPE_TAGS, SVG_NS

__all__ = ["MAX_ATTRIBUTES", "MAX_BYTES", "MAX_CLASS_NAMES", "MAX_COORDINATE", "MAX_DRAWING_NUMBERS", "MAX_DRAWING_POINTS",
           "MAX_DRAWN_PARTS", "MAX_ELEMENTS", "MAX_GRADIENT_LINKS", "MAX_KEY_VIEWS", "MAX_PARTS", "MAX_PART_LOOPS",
           "MAX_PART_POINTS", "MAX_SHAPE_NUMBERS", "MAX_STYLESHEET", "MAX_TAGS", "MAX_TRANSFORM_NUMBERS", "MAX_VIEWS",
           "PRESET_ANGLES", "Drawing", "DrawnPart", "DrawnPose", "DrawnStroke", "DrawnView", "parse_view_label",
           "read_svg", "read_svg_file"]


class _Reader:
    """What one reading gathers as it goes, passed as ``r`` to every step: problems, warnings, what is
    not drawn, and the counts and indexes the limits and gradient fills share."""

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

    if not within_limits(root, r):
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    shapes = read_shapes(root, r)
    if shapes is None:
        return Drawing(source, [], False, {}, r.problems, r.warnings)
    root_data = data_attributes(root)
    poses, loose, posed = [], [], False
    for child in root:
        if not isinstance(child.tag, str):
            continue
        tag = etree.QName(child).localname
        if tag != "g":
            if tag in SHAPE_TAGS:
                r.warnings.append(f"{describe(child)} (line {child.sourceline}) is outside every view layer: ignored")
            continue
        label = group_label(child)
        if label.startswith("#"):
            continue
        if label.split()[:1] == ["pose"]:
            posed = True
            pose = read_pose(child, label, r, shapes)
            if pose is not None:
                poses.append(pose)
            continue
        view = read_view(child, label, r, shapes)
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
