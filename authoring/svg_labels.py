"""The labels of a drawing's groups and shapes: view labels, part names, elements named in messages.

A view label is ``NAME`` (a preset view) or ``NAME yaw=Y pitch=P roll=R``;
a group or part is named by its Inkscape label, else its ``data-name``
(Illustrator's), else its id.
"""
import math
from typing import Optional

from lxml import etree

from toon25d.core import NAMED_VIEWS
from toon25d.core.closest_name import closest_name

from .svg_vocabulary import INKSCAPE_NS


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


def inkscape_label(element: etree._Element) -> Optional[str]:
    return element.get(f"{{{INKSCAPE_NS}}}label")


def group_label(group: etree._Element) -> str:
    """A view or pose group's label: Inkscape's label, else ``data-name`` (Illustrator's; it survives
    Inkscape's plain-SVG export, which drops Inkscape's labels), else its id."""
    for value in (inkscape_label(group), group.get("data-name"), group.get("id")):
        if value is not None and value.strip():
            return value.strip()
    return ""


def part_name(element: etree._Element) -> Optional[str]:
    """A part's name: its Inkscape label, else ``data-name`` (Illustrator's), else its id."""
    for value in (inkscape_label(element), element.get("data-name"), element.get("id")):
        if value is not None and value.strip():
            return value.strip()
    return None


def describe(element: etree._Element) -> str:
    tag = etree.QName(element).localname
    ident = element.get("id")
    return f"<{tag} id={ident!r}>" if ident else f"<{tag}>"
