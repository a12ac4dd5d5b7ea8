"""The limits on what a drawing may hold, and the checks that keep a drawing within them.

Each ``MAX_*`` constant bounds time or memory that grows with it, far above
a real character (docs/authoring.md, "Limits"); each is checked before the
work it bounds: the tags before parsing (`read_svg`), the elements,
attributes, class names, stylesheets, path numbers, views and shapes in one
pass over the XML tree before svgelements reads anything (`within_limits`),
the transforms once the stylesheets are applied (`within_transform_limit`),
and the flattened points as each outline is flattened (`svg_outlines`).
What is over a limit becomes one located problem.
"""
import itertools
import re
from typing import TYPE_CHECKING

from lxml import etree

from .boundary_loops import MAX_LOOPS
from .svg_labels import describe, group_label
from .svg_stylesheets import declarations_of, svgelements_tag
from .svg_vocabulary import SHAPE_PATTERNS, SHAPE_TAGS, SVG_NS

if TYPE_CHECKING:  # for the hints only: read_svg imports this module
    from .read_svg import _Reader


# Drawings bigger than this are refused before parsing (a character is kilobytes to a few megabytes).
MAX_BYTES = 64 * 1024 * 1024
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

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _count_at_most(items, limit):
    """How many `items` there are, counted no further than ``limit + 1`` (a huge input costs no more)."""
    return sum(1 for _ in itertools.islice(items, limit + 1))


def within_limits(root: etree._Element, r: "_Reader") -> bool:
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
            r.problem(describe(element), f"{attributes:,} attributes, over the limit of {MAX_ATTRIBUTES} on one "
                                          "element (hint: delete the ones the drawing does not need)", line)
            return False
        names = element.get("class")
        if names is not None:
            classes += names.count(" ") + 1  # svgelements splits at every space
            if classes > MAX_CLASS_NAMES:
                r.problem(describe(element), f"over {MAX_CLASS_NAMES:,} class names in the drawing's class "
                                              "attributes together, the limit (editors write one or two an element)",
                          line)
                return False
        if svgelements_tag(element) == "style" and element.text:
            sheets += len(element.text)
            if sheets > MAX_STYLESHEET:
                r.problem(describe(element), f"over {MAX_STYLESHEET:,} characters in the drawing's <style> sheets "
                                              "together, the limit (editors write a few thousand)", line)
                return False
        tag = etree.QName(element).localname
        geometry = element.get("d") if tag == "path" else element.get("points") if tag in ("polygon", "polyline") \
            else None
        if tag in SHAPE_TAGS and geometry:
            found = _count_at_most(_NUMBER.finditer(geometry), MAX_SHAPE_NUMBERS)
            if found > MAX_SHAPE_NUMBERS:
                r.problem(describe(element), f"over {MAX_SHAPE_NUMBERS:,} numbers in its "
                                              f"{'path data' if tag == 'path' else 'points'}, the limit for one shape "
                                              "(hint: Inkscape's Path > Simplify, or split the shape)", line)
                return False
            numbers += found
            if numbers > MAX_DRAWING_NUMBERS:
                r.problem(describe(element), f"over {MAX_DRAWING_NUMBERS:,} numbers in the path data and points of "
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
        label = group_label(child)
        if label.startswith("#"):
            continue
        if label.split()[:1] == ["pose"]:
            poses.append((child, [g for g in child if isinstance(g.tag, str) and g.tag == f"{{{SVG_NS}}}g"
                                  and not group_label(g).startswith("#")]))
        else:
            loose.append(child)
    key_views = 0
    for group, views in ([(None, loose)] if loose else []) + poses:
        where = f"pose group {group_label(group)!r}" if group is not None else ""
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
        shapes = _count_at_most(view.iter(*SHAPE_PATTERNS), MAX_PARTS)
        if shapes > MAX_PARTS:
            r.problem(f"layer {describe(view)}", f"over {MAX_PARTS:,} shapes in one view, the limit for its parts "
                                                  "(hint: join the shapes of one part into one path with Path > "
                                                  "Combine)", view.sourceline)
            return False
        drawn += shapes
        if drawn > MAX_DRAWN_PARTS:
            r.problem(f"layer {describe(view)}", f"over {MAX_DRAWN_PARTS:,} shapes in the views up to here, the limit "
                                                  "for the parts of every view and pose together", view.sourceline)
            return False
    return True


def within_transform_limit(doc: etree._Element, names: frozenset[str], r: "_Reader") -> bool:
    """Whether no element of svgelements' copy has over `MAX_TRANSFORM_NUMBERS` numbers in its transforms
    and its groups' (svgelements joins them into one text for each element, and parses it there).

    An element's transform is its style's (stylesheets applied) or else its
    attribute, as svgelements takes it.
    """
    chains = {None: 0}  # element -> numbers in the transforms from the root down to it
    for element in doc.iter():
        if not isinstance(element.tag, str):
            continue
        transform = declarations_of(element.get("style"), names).get("transform", element.get("transform"))
        chain = chains.get(element.getparent(), 0)
        if transform:
            chain += _count_at_most(_NUMBER.finditer(transform), MAX_TRANSFORM_NUMBERS)
        if chain > MAX_TRANSFORM_NUMBERS:
            r.problem(describe(element), f"its transforms and its groups' hold over {MAX_TRANSFORM_NUMBERS} numbers "
                                          "together, the limit (hint: Inkscape's Object > Transform, or ungrouping, "
                                          "joins transforms)", element.sourceline)
            return False
        if chain and len(element):
            chains[element] = chain
    return True
