"""part_table: the view tables packed for the per-frame blend, one row per (pose, cell).

A row holds every part's values side by side, ``F = 9 + T`` floats per part:

====== =====================================================
column value
====== =====================================================
0..2   translation x, y (anchor) and z (layer), scene units
3, 4   cos and sin of the part's roll (blended on the circle)
5..8   color r, g, b (sRGB) and alpha (straight); alpha 0
       where the file's scale track hides the part
9..    morph weights, T of them (zero past the part's own)
====== =====================================================

padded with zeros to a multiple of 4 (the renderer reads a part's values as
RGBA texels), so a frame is one weighted sum of a few rows (`numpy.dot`), and the result is
exactly what the renderer uploads: the vertex shader reads a part's values
from the same layout.
"""
from typing import Protocol, Sequence

import numpy as np
from numpy.typing import DTypeLike

X, Y, Z, COS, SIN, R, G, B, A, W0 = range(10)
FIXED = 9  # columns before the weights


def row_width(max_targets: int) -> int:
    """F: floats per part in a row (9 + T rounded up to a multiple of 4)."""
    return -(-(FIXED + max_targets) // 4) * 4


class PackedCharacter(Protocol):
    """What `pack_tables` reads of a character: `toon25d.runtime.Character` is one (this leaf
    names the shape it needs instead of importing the runtime)."""

    cell_count: int
    part_count: int
    max_targets: int
    poses: Sequence  # each with (C, P) tables translation, roll, colors, visible, weights


def pack_tables(character: PackedCharacter, dtype: DTypeLike = np.float32) -> np.ndarray:
    """Every pose's cells packed into one table.

    Parameters
    ----------
    character : toon25d.runtime.Character
        Read for ``cell_count``, ``part_count``, ``max_targets`` and each pose's
        tables (``translation``, ``roll``, ``colors``, ``visible``, ``weights``).
    dtype : numpy dtype

    Returns
    -------
    table : (n_poses * C, P * F) array
        Row ``p * C + k`` is cell k of pose p.
    """
    C, P, T = character.cell_count, character.part_count, character.max_targets
    F = row_width(T)
    table = np.zeros((len(character.poses), C, P, F), dtype=dtype)
    for p, pose in enumerate(character.poses):
        t = table[p]
        t[..., X:Z + 1] = pose.translation
        t[..., COS] = np.cos(pose.roll)
        t[..., SIN] = np.sin(pose.roll)
        t[..., R:A + 1] = pose.colors
        t[..., A] *= pose.visible
        t[..., W0:W0 + T] = pose.weights
    return table.reshape(len(character.poses) * C, P * F)
