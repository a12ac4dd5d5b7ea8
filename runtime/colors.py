"""colors: the loader's name for the sRGB transfer function, which lives in `toon25d.file_format.srgb`.

Kept only while `runtime/load.py` imports ``linear_to_srgb`` from here.
"""
from toon25d.file_format.srgb import linear_to_srgb, srgb_to_linear

__all__ = ["linear_to_srgb", "srgb_to_linear"]
