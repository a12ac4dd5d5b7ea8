"""srgb: the sRGB transfer function (file-format.md: the color table is sRGB, materials are linear).

The writer turns the source's sRGB into glTF's linear color factors with it, and the players
read the color table back with it: one implementation for both.
"""
import numpy as np
from numpy.typing import ArrayLike


def srgb_to_linear(rgba: ArrayLike) -> np.ndarray:
    """sRGB-encoded RGB to linear; alpha passes through: (..., 4) -> (..., 4) float64."""
    c = np.array(rgba, dtype=float)
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    c[..., :3] = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return c


def linear_to_srgb(rgba: ArrayLike) -> np.ndarray:
    """Inverse of `srgb_to_linear`: (..., 4) -> (..., 4) float64."""
    c = np.array(rgba, dtype=float)
    rgb = np.clip(c[..., :3], 0.0, 1.0)
    c[..., :3] = np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * rgb ** (1 / 2.4) - 0.055)
    return c
