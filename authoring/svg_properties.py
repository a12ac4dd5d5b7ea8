"""An element's own style properties and attributes: ``style`` entries before attributes, inherited ones,
visibility, opacity and the ``data-toon25d-*`` attributes.

These read the drawing's own tree (svgelements' copy keeps only what it reads).
"""
from .svg_vocabulary import _KEY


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
