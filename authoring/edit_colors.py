"""edit_colors: the editor's colors as an artist types them, as an edit takes them and as the JSON holds them.

The hex text itself is `toon25d.core.hex_color`'s; what is the editor's own is said here: its
prompt takes a color with or without the ``#`` and with spaces around it, and the document
keeps a color that is not exactly 8 bits a channel as a list, so saving loses no precision.
"""
from collections.abc import Sequence

import numpy as np

from toon25d.core.hex_color import format_hex_color, parse_hex_color

from .edit_error import EditError


def checked_color(color: Sequence[float]) -> np.ndarray:
    """An edit's color, ``[r, g, b]`` or ``[r, g, b, a]`` in 0..1, as a (4,) array (alpha 1 where not given).

    Raises
    ------
    EditError
        Another shape, a value that is not finite or one outside 0..1.
    """
    c = np.array(color, dtype=float)
    if c.shape == (3,):
        c = np.append(c, 1.0)
    if c.shape != (4,) or not np.all(np.isfinite(c)) or c.min() < 0 or c.max() > 1:
        raise EditError(f"color: expected [r, g, b] or [r, g, b, a] in 0..1, got {color}")
    return c


def parse_color(text: str) -> np.ndarray:
    """'#rrggbb' or '#rrggbbaa' into an sRGB straight-alpha (4,) array; raises EditError.

    The prompt's text: spaces around it are ignored and the ``#`` may be left out (or doubled).
    """
    try:
        return parse_hex_color("#" + text.strip().lstrip("#"))
    except ValueError:
        raise EditError(f"color: expected #rrggbb or #rrggbbaa, got {text!r}") from None


def json_color(c: Sequence[float]) -> str | list:
    """Hex where the color is exactly 8-bit, else a list (no precision lost)."""
    q = np.round(np.asarray(c) * 255.0)
    if np.allclose(q / 255.0, c, atol=1e-12):
        return format_hex_color(c)
    return [float(v) for v in c]


def entry_color(value: str | list) -> np.ndarray:
    """A color as a document entry holds it (hex text or a list), as a float array."""
    if isinstance(value, str):
        return parse_color(value)
    return np.array(value, dtype=float)
