"""colors: sRGB (the source's and the color table's space) to linear (glTF's color factors).

One implementation for the writer and the player: the runtime's (the exporter may import the
runtime; the runtime never imports the exporter or core).
"""
from toon25d.runtime.colors import linear_to_srgb, srgb_to_linear

__all__ = ["linear_to_srgb", "srgb_to_linear"]
