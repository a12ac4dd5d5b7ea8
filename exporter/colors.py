"""colors: sRGB (the source's and the color table's space) to linear (glTF's color factors)."""
import numpy as np


def srgb_to_linear(rgba):
    """The sRGB transfer function undone on RGB; alpha passes through: (..., 4) -> (..., 4)."""
    c = np.asarray(rgba, dtype=float)
    out = c.copy()
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    out[..., :3] = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return out


def linear_to_srgb(rgba):
    """Inverse of `srgb_to_linear` (for readers and tests)."""
    c = np.asarray(rgba, dtype=float)
    out = c.copy()
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    out[..., :3] = np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * rgb ** (1 / 2.4) - 0.055)
    return out
