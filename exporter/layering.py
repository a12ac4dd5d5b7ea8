"""layering: a part's depth in a cell mapped to its node's z in a thin slab.

Modes
-----
``"depth"`` (the default): z is an affine map of the depth, the same map for every
cell and pose of the file, so the slab is ``(P - 1) * spacing`` thick (P parts,
`spacing` a fraction of the base-view height). Then, within each cell, the parts
are put in depth order (ties by source order, a later part nearer) and each is
pushed to at least ``min_gap`` above the one under it: the order is exact in
every cell and neighbouring layers never share a z (no z-fighting at any depth
buffer's precision).

``"rank"``: ``z = rank * spacing``, rank 0 the farthest part in the cell (the
first exporter's mapping).

Why affine: an engine that blends two poses' animations (three.js's
AnimationMixer, Godot's AnimationTree) and a runtime blending neighbouring cells
interpolate z linearly. With an affine map the blended z is the map of the
blended depth, so two parts swap where their depths cross. Ranks swap where the
ranks cross instead, which can be far away: with ten parts between two that
trade places across poses, the rank blend swaps them at a twelfth of the way,
the depths at half. Measured on the robot's two poses, every cell, pose blends
at 201 steps: the largest depth gap drawn in the wrong order is 10.6% of the
height with ranks, 0.24% with this mapping (min_gap 0.02; 1.56% with 0.1: the
push, which acts only where neighbours are closer than ``min_gap`` in z, is
what is left).
"""
from dataclasses import dataclass
from typing import Iterable, Optional

import numpy as np
from numpy.typing import ArrayLike

MODES = ("depth", "rank")


@dataclass(frozen=True)
class LayeringOptions:
    """How depths become node z.

    Attributes
    ----------
    mode : {"depth", "rank"}
    spacing : float
        Fraction of the base-view height: the slab is ``(P - 1) * spacing`` thick in
        "depth" mode, the distance between neighbouring ranks in "rank" mode
        (0.002: 1/500, so 27 parts make a slab 5.2% of the height thick).
    min_gap : float
        "depth" mode: the least z between neighbouring parts of a cell, as a
        fraction of `spacing` (0.02: 4e-5 of the height, some 300 steps of a
        24-bit depth buffer over the file's camera range).
    tie : float
        Depths closer than this fraction of the model height are equal.
    """

    mode: str = "depth"
    spacing: float = 0.002
    min_gap: float = 0.02
    tie: float = 1e-9

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"layering: mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if not (isinstance(self.spacing, (int, float)) and np.isfinite(self.spacing) and self.spacing > 0):
            raise ValueError(f"layering: spacing must be a positive fraction of the height, got {self.spacing!r}")
        if not (isinstance(self.min_gap, (int, float)) and np.isfinite(self.min_gap) and 0 < self.min_gap <= 1):
            raise ValueError(f"layering: min_gap must be a fraction of the spacing in (0, 1], got {self.min_gap!r}")


def depth_ranks(depths: ArrayLike, tie: float) -> np.ndarray:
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


def depth_range(depths: Iterable[ArrayLike]) -> tuple[float, float]:
    """(lowest, highest) depth over any number of (N, P) arrays: the "depth" map's domain."""
    arrays = [np.asarray(d, dtype=float) for d in depths]
    return min(float(a.min()) for a in arrays), max(float(a.max()) for a in arrays)


def layer_z(depths: ArrayLike, height: float, options: Optional[LayeringOptions] = None, scale: float = 1.0,
            domain: Optional[tuple[float, float]] = None) -> np.ndarray:
    """Node z of every part in every cell: (N, P) depths (model units) -> (N, P) scene z.

    Parameters
    ----------
    depths : (N, P) array
    height : float
        The model's base-view height (model units).
    options : LayeringOptions, optional
    scale : float
        Scene units per model unit.
    domain : (float, float), optional
        "depth" mode: the depths mapped to the slab's bottom and top; give every
        pose's and the base view's cells the same one (`depth_range` of them all).
        Default: this array's own range.
    """
    options = LayeringOptions() if options is None else options
    depths = np.asarray(depths, dtype=float)
    step = options.spacing * height * scale
    ranks = depth_ranks(depths, options.tie * height)
    if options.mode == "rank":
        return ranks * step
    N, P = depths.shape
    lo, hi = depth_range([depths]) if domain is None else domain
    span = hi - lo
    affine = (depths - lo) * ((P - 1) * step / span) if span > options.tie * height else np.zeros_like(depths)
    # In depth order, each part at least min_gap above the one under it.
    order = np.argsort(ranks, axis=1)
    z_sorted = np.take_along_axis(affine, order, axis=1)
    gap = options.min_gap * step
    # z_j = max over i <= j of (affine_i + (j - i) gap): a running max of affine - j gap, plus j gap.
    idx = np.arange(P) * gap
    z_sorted = np.maximum.accumulate(z_sorted - idx[None], axis=1) + idx[None]
    z = np.empty_like(z_sorted)
    np.put_along_axis(z, order, z_sorted, axis=1)
    return z
