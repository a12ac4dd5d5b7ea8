"""Colors as the source-format document writes them."""


def color_text(rgba):
    """A part's color as the document writes it: ``#rrggbb``, or [r, g, b, a] where alpha is under 1."""
    rgb = "".join(f"{int(round(float(v) * 255)):02x}" for v in rgba[:3])
    a = float(rgba[3])
    return f"#{rgb}" if a >= 1.0 else [float(int(round(float(v) * 255)) / 255) for v in rgba[:3]] + [a]


def hex_color(rgba):
    """``#rrggbb``, or ``#rrggbbaa`` where alpha is under 1 (8 bits a channel, as SVG's colors)."""
    q = [int(round(min(1.0, max(0.0, float(v))) * 255)) for v in rgba]
    return "#" + "".join(f"{v:02x}" for v in (q if q[3] < 255 else q[:3]))
