"""colors: the sRGB transfer function (file-format.md: the color table is sRGB, materials are linear)."""
import numpy as np


def srgb_to_linear(rgba):
    """sRGB-encoded RGB to linear; alpha passes through: (..., 4) -> (..., 4) float64."""
    c = np.array(rgba, dtype=float)
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    c[..., :3] = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return c


def linear_to_srgb(rgba):
    """Inverse of `srgb_to_linear`: (..., 4) -> (..., 4) float64."""
    c = np.array(rgba, dtype=float)
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    c[..., :3] = np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * rgb ** (1 / 2.4) - 0.055)
    return c
