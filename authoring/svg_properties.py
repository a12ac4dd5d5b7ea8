"""An element's own style properties and attributes: ``style`` entries before attributes, inherited ones,
visibility, opacity and the ``data-toon25d-*`` attributes.

These read the drawing's own tree (svgelements' copy keeps only what it reads).
"""
from typing import Optional

from lxml import etree

from .svg_vocabulary import KEY_ATTRIBUTE


def _style(element):
    out = {}
    for item in (element.get("style") or "").split(";"):
        key, _, value = item.partition(":")
        if key.strip():
            out[key.strip()] = value.strip()
    return out


def style_property(element: etree._Element, name: str) -> Optional[str]:
    style = _style(element)
    return style[name] if name in style else element.get(name)


def inherited_property(element: etree._Element, name: str) -> Optional[str]:
    """A style property of the element or, where it has none, of the nearest group that has one."""
    for e in [element, *element.iterancestors()]:
        value = style_property(e, name)
        if value is not None and str(value).strip() not in ("", "inherit"):
            return value
    return None


def is_hidden(element: etree._Element) -> bool:
    return (style_property(element, "display") or "").strip() == "none" or \
        (style_property(element, "visibility") or "").strip() in ("hidden", "collapse")


def opacity_of(element: etree._Element) -> float:
    value = style_property(element, "opacity")
    try:
        return min(1.0, max(0.0, float(value))) if value is not None else 1.0
    except ValueError:
        return 1.0


def data_attributes(element: etree._Element) -> dict[str, str]:
    return {k[len("data-toon25d-"):]: v for k, v in element.attrib.items()
            if isinstance(k, str) and k.startswith("data-toon25d-") and k != KEY_ATTRIBUTE}
