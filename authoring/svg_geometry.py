"""svgelements' shapes for a drawing's shape elements, keyed back to the drawing's own tree.

svgelements knows SVG's semantics (transforms, arcs and curves, units,
``viewBox``, CSS styles and inherited fills); it reads a trimmed copy of the
tree, with the hidden elements made visible, the clones removed and the
stylesheets applied, and each of its shapes is found again by its element's key.
"""
import copy
import io
import re
from typing import TYPE_CHECKING, Optional

import svgelements as se
from lxml import etree

from .svg_limits import within_transform_limit
from .svg_stylesheets import apply_stylesheets, svgelements_tag
from .svg_vocabulary import KEY_ATTRIBUTE, SHAPE_TAGS

if TYPE_CHECKING:  # for the hints only: read_svg imports this module
    from .read_svg import _Reader


def _svgelements_names():
    """The attribute (and style property) names svgelements reads, and the ones read here from its shapes."""
    names = {value for name, value in vars(se).items() if name.startswith("SVG_ATTR_") and isinstance(value, str)}
    return frozenset(names | {se.SVG_HREF, se.XLINK_HREF, "fill-rule", KEY_ATTRIBUTE})


def read_shapes(root: etree._Element, r: "_Reader") -> Optional[dict[etree._Element, Optional[se.Shape]]]:
    """svgelements' shapes for every shape element, by key (hidden ones included).

    svgelements reads a copy of the tree without what it must not see:
    ``<use>`` elements (clones are not parts, and svgelements would expand
    them, exponentially for nested ones, giving each copy the key of the shape
    it clones); the attributes and style properties it does not read (every
    element inherits its groups' attributes there, so unread ones would only
    cost time); and the stylesheets, applied here once (`apply_stylesheets`)
    instead of there for every element.
    """
    names = _svgelements_names()
    doc = copy.deepcopy(root)
    clones = []
    for k, element in enumerate(doc.iter()):
        if not isinstance(element.tag, str):
            continue
        if svgelements_tag(element) == "use":  # what svgelements would expand (no namespace too)
            clones.append(element)
        for name in [name for name in element.attrib.keys() if name not in names]:
            del element.attrib[name]
        element.set(KEY_ATTRIBUTE, str(k))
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
    apply_stylesheets(doc, names)
    if not within_transform_limit(doc, names, r):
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
            key = e.values.get(KEY_ATTRIBUTE) if isinstance(e, se.Shape) else None
            # `values` inherit from groups, so only the shape's own key counts.
            if key is not None and e.values.get("tag") in SHAPE_TAGS:
                parsed[key] = e
    except Exception as e:  # noqa: BLE001  svgelements raises plain ValueError, IndexError... on malformed geometry
        r.problem("", f"the SVG's geometry does not parse: {type(e).__name__}: {e}")
        return None
    return {element: parsed.get(key) for element, key in keyed.items()}
