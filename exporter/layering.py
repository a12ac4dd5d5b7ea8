"""layering: a part's depth in a cell mapped to its node's z in a thin slab (DESIGN 7).

Mapping: rank. In every cell the parts are ranked by depth (larger is nearer), rank
0 the farthest, and ``z = rank * spacing`` with the spacing a fixed fraction of
the model's base-view height (so ``--scale`` does not change the layering's shape). Ties (depths equal to `tie` of the
model height, e.g. every part of a one-view model at depth 0) go by source order,
a later part nearer: the layered-drawing convention.

Why rank rather than an affine map of the depth: it is the exact draw order in
every cell, neighbouring layers are always `spacing` apart however close their
depths are (no z-fighting at any depth-buffer precision), and the slab is
``(P - 1) * spacing`` thick whatever the character's depth range. The cost: a
smooth-mode runtime blending z between cells swaps two parts half-way between the
cells where their order changes, not exactly where their depths cross: within a
cell of the exact answer (and limited mode is exact).
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LayeringOptions:
    """How depths become node z.

    Attributes
    ----------
    spacing : float
        Distance between neighbouring layers as a fraction of the base-view
        height (0.002: 1/500, so 27 parts make a slab 5.2% of the height thick).
    tie : float
        Depths closer than this fraction of the model height are equal.
    """

    spacing: float = 0.002
    tie: float = 1e-9

    def __post_init__(self):
        if not (isinstance(self.spacing, (int, float)) and np.isfinite(self.spacing) and self.spacing > 0):
            raise ValueError(f"layering: spacing must be a positive fraction of the height, got {self.spacing!r}")


def depth_ranks(depths, tie):
    """Rank of every part in every cell: (N, P) depths -> (N, P) int ranks, 0 the farthest.

    Parameters
    ----------
    depths : (N, P) array
        Larger is nearer.
    tie : float
        Absolute depth quantum: depths that round to the same multiple are tied,
        and ties go by part index (a later part ranks nearer).
    """
    depths = np.asarray(depths, dtype=float)
    q = np.round(depths / tie) if tie > 0 else depths
    order = np.argsort(q, axis=1, kind="stable")  # farthest first; equal keys keep index order
    ranks = np.empty_like(order)
    np.put_along_axis(ranks, order, np.arange(depths.shape[1])[None].repeat(len(depths), axis=0), axis=1)
    return ranks


def layer_z(depths, height, options=None, scale=1.0):
    """Node z of every part in every cell: (N, P) depths (model units) -> (N, P) scene z.

    Parameters
    ----------
    depths : (N, P) array
    height : float
        The model's base-view height (model units).
    options : LayeringOptions, optional
    scale : float
        Scene units per model unit.
    """
    options = LayeringOptions() if options is None else options
    return depth_ranks(depths, options.tie * height) * (options.spacing * height * scale)
