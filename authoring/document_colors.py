"""Colors as the source-format document writes them."""
from collections.abc import Sequence
from typing import Union

from toon25d.core.hex_color import format_hex_color


def color_text(rgba: Sequence[float]) -> Union[str, list[float]]:
    """A part's color as the document writes it: ``#rrggbb``, or [r, g, b, a] where alpha is under 1."""
    a = float(rgba[3])
    if a >= 1.0:
        return format_hex_color(rgba, alpha=False)
    # Translucent: a list, its channels 8-bit as the hex would be, its alpha as drawn.
    return [float(int(round(float(v) * 255)) / 255) for v in rgba[:3]] + [a]


def hex_color(rgba: Sequence[float]) -> str:
    """``#rrggbb``, or ``#rrggbbaa`` where alpha is under 1 (8 bits a channel, as SVG's colors)."""
    return format_hex_color([min(1.0, max(0.0, float(v))) for v in rgba])
