"""blend_cells: smooth mode, the blend of the grid cells around a view, as every player does it.

The runtime contract (docs/file-format.md) blends the cells around a view with multilinear
weights: each axis's two cells around the angle linearly, the weights of the corners their
products. A part's translation and every linear value (morph weights, alpha, turned-back
shapes) are summed with those weights; its turn is blended on the circle, as the angle of the
weighted sum of (cos, sin), so that two cells either side of +-180 degrees do not average to 0.

The grid refinement blends the exact solver's node values this way to decide where the grid
needs extra nodes (`grid_refine`), and the bake blends the file's float32 values to report how
far smooth mode is from the solver between cells (`between_cells`); both call `blend_cells`, so
what they measure is one blend. `vertex_errors` is their measure, and the player's
(`toon25d.reports.smooth_mode`): the largest distance of a part's vertex from the exact one.
"""
from collections.abc import Sequence
from itertools import product

import numpy as np

from toon25d.core.polar_2x2 import rotation_2x2
from toon25d.file_format.grid_axis import ArrayAxis


def smooth_corners(axes: Sequence[ArrayAxis], angles: np.ndarray) -> tuple[list, np.ndarray]:
    """The cells around each view on every axis, and the corners' multilinear weights.

    Parameters
    ----------
    axes : sequence of A ArrayAxis
        The grid axes blended (yaw and pitch, and roll where a file bakes it), in cell order.
    angles : (V, A) array
        Each view's angle on each axis, degrees.

    Returns
    -------
    indices : list of A (V, C) int arrays
        Each corner's cell on each axis, C = 2^A corners in order (the last axis fastest, the
        cell below the angle first).
    weights : (V, C) array
        Each corner's weight, the product of its axes' linear weights (summing to one per view).
    """
    sides = [axis.neighbours(angles[:, k]) for k, axis in enumerate(axes)]  # (i0, i1, t) per axis
    indices, weights = [[] for _ in axes], []
    for corner in product((0, 1), repeat=len(axes)):
        w = None
        for k, (side, (i0, i1, t)) in enumerate(zip(corner, sides)):
            indices[k].append(i0 if side == 0 else i1)
            wk = (1 - t) if side == 0 else t
            w = wk if w is None else w * wk
        weights.append(w)
    return [np.stack(i, axis=1) for i in indices], np.stack(weights, axis=1)


def blend_cells(weights: np.ndarray, anchors: np.ndarray, turns: np.ndarray,
                linear: Sequence[np.ndarray] = ()) -> tuple[np.ndarray, np.ndarray, list]:
    """One part's values at each view, blended from the cells around it.

    Parameters
    ----------
    weights : (V, C) array
        The corners' weights (`smooth_corners`), summing to one per view.
    anchors : (V, C, 2) array
        The part's anchor (translation x, y) at each corner.
    turns : (V, C) array
        The part's turn at each corner, radians (roll plus rigid turn, or the rigid turn alone).
    linear : sequence of (V, C, ...) arrays
        Values blended linearly: morph weights (V, C, T), alpha (V, C), shapes (V, C, n, 2).

    Returns
    -------
    anchor : (V, 2) array
    turn : (V,) array
        Radians in [-pi, pi]: the angle of the weighted sum of the corners' (cos, sin).
    blended : list of arrays
        Each of `linear` blended, (V, ...).

    Notes
    -----
    The sums run over the corners in order (one product a corner), so that a view on a
    node, with weight 1 at that corner and 0 elsewhere, gets the node's values exactly.
    """
    C = weights.shape[1]

    def blend(values):
        w = weights.reshape(weights.shape + (1,) * (values.ndim - 2))
        return sum(w[:, c] * values[:, c] for c in range(C))

    cos, sin = np.cos(turns), np.sin(turns)
    turn = np.arctan2(blend(sin), blend(cos))
    return blend(anchors), turn, [blend(v) for v in linear]


def place(anchor: np.ndarray, turn: np.ndarray, local: np.ndarray) -> np.ndarray:
    """(V, n, 2): a part's local vertices (V, n, 2) turned by `turn` (V,) and moved to `anchor` (V, 2)."""
    return anchor[:, None] + local @ np.swapaxes(rotation_2x2(turn), -1, -2)


def vertex_errors(placed: np.ndarray, exact: np.ndarray, height: float) -> np.ndarray:
    """(V,): the largest distance of a part's vertex (V, n, 2) from the exact one (V, n, 2), / height."""
    return np.linalg.norm(placed - exact, axis=-1).max(axis=1) / height
