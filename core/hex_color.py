"""hex_color: ``#rrggbb`` / ``#rrggbbaa`` text <-> sRGB straight-alpha colors in 0..1, 8 bits a channel.

The source format writes colors as hex text (docs/source-format.md), and so do SVG files, the
editor's color prompt and the ``--background`` option. Every reader and writer of such text goes
through these two functions, so they agree on the digits accepted and on the rounding: a channel
``v`` is written as ``round(v * 255)`` (Python's round, half to even) and read back as ``k / 255``.

What differs between callers stays with them and is explicit there: a leading ``#`` that may be
left out, surrounding spaces, names such as ``transparent``, clamping, and the error each raises.
"""
from collections.abc import Sequence

import numpy as np

HEX_DIGITS = frozenset("0123456789abcdefABCDEF")


def parse_hex_color(text: str) -> np.ndarray:
    """The color of ``#rrggbb`` or ``#rrggbbaa`` (upper or lower case; alpha 1 where not given).

    Parameters
    ----------
    text : str
        Exactly ``#`` and 6 or 8 hex digits: no spaces, no missing ``#`` (callers that allow
        them strip or add them first).

    Returns
    -------
    rgba : (4,) float array
        Straight-alpha sRGB, each channel ``k / 255``.

    Raises
    ------
    ValueError
        The text is not of that form; the message says what was expected.
    """
    digits = text[1:] if text.startswith("#") else None
    if digits is None or len(digits) not in (6, 8) or any(ch not in HEX_DIGITS for ch in digits):
        raise ValueError(f"expected '#rrggbb' or '#rrggbbaa', got {text!r}")
    rgba = [int(digits[k:k + 2], 16) / 255.0 for k in range(0, len(digits), 2)]
    return np.array(rgba + [1.0] * (4 - len(rgba)))


def format_hex_color(rgba: Sequence[float], alpha: bool | None = None) -> str:
    """``#rrggbb`` or ``#rrggbbaa`` of a color, each channel ``round(v * 255)``.

    Parameters
    ----------
    rgba : sequence of 3 or 4 floats
        sRGB straight alpha. Values are not clamped: a caller whose colors may leave 0..1
        clamps them first (else a channel past 1 writes three digits).
    alpha : bool or None
        True: the alpha digits are always written (where the color has an alpha); False:
        never (``#rrggbb``, for formats that carry the opacity apart, as SVG's
        ``fill-opacity``); None: only where the alpha does not round to 255.

    Returns
    -------
    str
    """
    channels = rgba[:3] if alpha is False else rgba[:4]
    q = [int(round(float(v) * 255)) for v in channels]
    if alpha is None and len(q) == 4 and q[3] == 255:
        q = q[:3]
    return "#" + "".join(f"{v:02x}" for v in q)
