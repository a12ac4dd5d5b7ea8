"""turns: each part's rigid turn per cell, and its shapes with that turn taken out.

The file puts ``roll + turn`` in a part node's rotation (every player blends it on the circle)
and only the turned-back shape in the morph targets. The bake and the grid refinement compute
both the same way, so a refined bake that reuses the refinement's node shapes is byte for byte
the bake that solves those nodes afresh.
"""
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from toon25d.core.polar_2x2 import rotation_2x2


def cell_turns(weights: np.ndarray, key_turns: Sequence[np.ndarray]) -> np.ndarray:
    """(N, P) rigid turns of every part from (N, K) view weights and each part's (K,) key turns, radians."""
    return np.stack([weights @ t for t in key_turns], axis=1)


def turned_back(shapes: np.ndarray, turns: ArrayLike) -> np.ndarray:
    """Shapes (N, n, 2) turned by -turns (N,) radians about the origin."""
    return shapes @ np.swapaxes(rotation_2x2(-np.asarray(turns, dtype=float)), -1, -2)
