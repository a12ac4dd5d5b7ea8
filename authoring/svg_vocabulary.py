"""The SVG names the drawing reader looks for: namespaces, the tags of shapes and of what is not drawn.

A shape tag in any namespace (or none) is a shape, as lxml's ``{*}`` patterns
match them; `KEY_ATTRIBUTE` is the attribute that keys svgelements' copy of the tree
back to the drawing's own elements (`svg_geometry`).
"""
SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
XLINK_NS = "http://www.w3.org/1999/xlink"
SHAPE_TAGS = {"path", "rect", "circle", "ellipse", "polygon", "polyline", "line"}
NOT_DRAWN_TAGS = {"text", "image", "use", "foreignObject"}
KEY_ATTRIBUTE = "data-toon25d-key"

# Shapes in any namespace, as `svg_structure._part_elements` takes them (lxml's "{*}" also matches no namespace).
SHAPE_PATTERNS = tuple(f"{{*}}{tag}" for tag in sorted(SHAPE_TAGS))
NOT_DRAWN_PATTERNS = tuple(f"{{*}}{tag}" for tag in sorted(NOT_DRAWN_TAGS))
