"""between_cells: how far smooth mode is from the exact solver between the grid's cells.

A file is exact at its cells (within `fidelity.maxError`); between them a player
blends the neighbouring cells (multilinear weights, rotations on the circle), and
that blend is only as good as the exact answer is straight over one step. Where a
part changes fast (a tail curling between two key views, which eq. 3 with alpha -4
hands over within a few degrees) no blend of a 10-degree grid follows it. The bake
measures it so that the artist learns where, and what helps (a key view near
there, or a finer grid step), instead of finding out in the engine.

What is measured: seeded random views, more than `pole` degrees from the poles
(at pitch +-90 the Euler roll folds into the yaw and the exact answer of a
baked-roll file jumps), roll 0 in inPlane files; per view, the largest distance of
a visible part's vertex as the player blends it from the file's float32 values
(the runtime contract: multilinear cell weights; translation, weights and color
summed; the angle as the sum of (cos, sin): `blend_cells`) from the exact solver's,
as a fraction of the model height. Posed models: every pose at its own time.

Also measured: how wide smooth mode fades a part in or out (`fade_width`). The solver cuts a
part that a key view hides at one view (no ghost), but a player blends the alpha of the cells
around a view, so the part fades across the whole interval its visibility steps over; the widest
such interval of the grid (degrees) is reported, with its part and where.

Cost: one exact solve per view and a few small products: the bake's ``between_cells`` timing
(the figures: the README's Benchmarks section).
"""
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional

import numpy as np
from numpy.typing import ArrayLike

from toon25d.core import ModelSolver, euler_to_matrix

from .blend_cells import blend_cells, place, smooth_corners, vertex_errors
from .view_grid import ViewGrid

if TYPE_CHECKING:  # (for the annotations only: the bake module imports this one)
    from .bake import Bake


@dataclass(frozen=True)
class BetweenCellsOptions:
    """How many views to check, and where.

    Attributes
    ----------
    views : int
        Random views per file (split over the poses); 0 skips the check.
    seed : int
    pole : float
        Views stay this many degrees away from pitch +-90.
    warn : float
        Over this fraction of the height the bake logs a warning naming the part and the view.
    """

    views: int = 128
    seed: int = 0
    pole: float = 10.0
    warn: float = 0.01

    def __post_init__(self):
        if isinstance(self.views, bool) or not isinstance(self.views, int) or self.views < 0:
            raise ValueError(f"between_cells: views must be a whole number, got {self.views!r}")


def sample_views(grid: ViewGrid, count: int, seed: int, pole: float) -> np.ndarray:
    """(count, 3) seeded (yaw, pitch, roll) views: roll 0 unless the grid bakes roll."""
    rng = np.random.default_rng(seed)
    views = np.column_stack([rng.uniform(-180, 180, count), rng.uniform(-90 + pole, 90 - pole, count),
                             rng.uniform(-180, 180, count) if grid.roll_mode == "baked" else np.zeros(count)])
    return views


def smooth_cells(grid: ViewGrid, views: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smooth mode's cells and weights for every view: ((V, C) int, (V, C) float), C = 4 or 8
    (`blend_cells.smooth_corners` on the yaw, pitch and baked roll axes, as grid cells)."""
    if grid.roll_mode == "baked":
        (iy, ip, ir), weights = smooth_corners(grid.axes, views)
        return grid.index(iy, ip, ir), weights
    (iy, ip), weights = smooth_corners(grid.axes[:2], views[:, :2])
    return grid.index(iy, ip, 0), weights


def visibility_steps(shown: np.ndarray, yaw: ArrayLike, pitch: ArrayLike,
                     pole: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where a part's visibility steps between neighbouring nodes of a (yaw, pitch) grid.

    Every player blends the alpha of the cells around a view, so a part shown at one node and
    hidden at the next fades across that whole interval (the exact solver cuts it at one point):
    the interval's width is how wide the fade is. Only the band the between-cell check samples
    counts (more than `pole` degrees from pitch +-90, where yaw turns into roll).

    Parameters
    ----------
    shown : (Ny, Np, P) bool array
        Whether each part is shown at each node (yaw major).
    yaw : (Ny,) array
        The wrapping yaw nodes, degrees, increasing.
    pitch : (Np,) array
        The pitch nodes, degrees, increasing.
    pole : float

    Returns
    -------
    yaw_steps : (Ny, Np, P) bool array
        Part i steps over the yaw interval from node a to node a + 1 (the last to the first) at pitch node b.
    yaw_widths : (Ny,) array
        Those intervals' widths, degrees.
    pitch_steps : (Ny, Np - 1, P) bool array
        Part i steps over the pitch interval from node b to node b + 1 at yaw node a.
    pitch_widths : (Np - 1,) array
    """
    yaw, pitch = np.asarray(yaw, dtype=float), np.asarray(pitch, dtype=float)
    yaw_widths = np.diff(np.append(yaw, yaw[0] + 360.0))
    pitch_widths = np.diff(pitch)
    band = np.abs(pitch) <= 90.0 - pole
    yaw_steps = (shown != np.roll(shown, -1, axis=0)) & band[None, :, None]
    overlaps = (pitch[1:] > -90.0 + pole) & (pitch[:-1] < 90.0 - pole)
    pitch_steps = (shown[:, 1:] != shown[:, :-1]) & overlaps[None, :, None]
    return yaw_steps, yaw_widths, pitch_steps, pitch_widths


def fade_width(bake: "Bake", pole: float) -> tuple[float, Optional[str], Optional[list]]:
    """The widest interval of a bake's grid across which smooth mode fades a part in or out.

    Parameters
    ----------
    bake : toon25d.exporter.bake.Bake
    pole : float
        As `visibility_steps`.

    Returns
    -------
    width : float
        Degrees; 0 where no part's visibility steps between neighbouring cells.
    part : str or None
        The part of the widest.
    view : list of 3 float or None
        The middle of that interval (yaw, pitch, roll).
    """
    grid = bake.grid
    yaw, pitch, roll = grid.yaw.values, grid.pitch.values, grid.roll.values
    best, part, view = 0.0, None, None
    for pose in bake.poses:
        visible = pose.visible.reshape(grid.yaw.count, grid.pitch.count, grid.roll.count, -1)
        for r in range(grid.roll.count):
            ys, yw, ps, pw = visibility_steps(visible[:, :, r], yaw, pitch, pole)
            for steps, widths, axis in ((ys, yw, 0), (ps, pw, 1)):
                if not steps.any():
                    continue
                at = np.argwhere(steps)  # (m, 3): yaw node, pitch node, part
                w = widths[at[:, axis]]
                n = int(np.argmax(w))
                if w[n] > best:
                    a, b, i = at[n]
                    mid = [float(yaw[a]), float(pitch[b]), float(roll[r])]
                    mid[axis] += float(w[n]) / 2.0
                    best, part = float(w[n]), bake.parts[i].name
                    view = [round(float((x + 180.0) % 360.0 - 180.0), 2) if k == 0 else round(x, 2)
                            for k, x in enumerate(mid)]
    return best, part, view


def between_cell_errors(bake: "Bake", solver: ModelSolver, options: Optional[BetweenCellsOptions] = None) -> Optional[dict]:
    """Smooth mode against the exact solver at random views between cells.

    Parameters
    ----------
    bake : toon25d.exporter.bake.Bake
    solver : toon25d.core.ModelSolver
    options : BetweenCellsOptions, optional

    Returns
    -------
    report : dict or None
        ``views``, ``maxError``, ``p95Error`` (fractions of the model height), ``worstView``
        (yaw, pitch, roll), ``worstPart``, ``worstPose``; ``fadeWidth`` (degrees), ``fadePart``
        and ``fadeView``: the widest interval across which a part fades in or out (`fade_width`);
        None when `options.views` is 0.
    """
    options = BetweenCellsOptions() if options is None else options
    if options.views == 0:
        return None
    scale, height = bake.scale, bake.height / bake.scale
    per_pose = max(1, options.views // len(bake.poses))
    errors, where = [], []
    for p, pose in enumerate(bake.poses):
        views = sample_views(bake.grid, per_pose, options.seed + p, options.pole)
        exact = solver.evaluate(euler_to_matrix(views[:, 0], views[:, 1], views[:, 2]), time=pose.time)
        cells, w = smooth_cells(bake.grid, views)
        worst = np.zeros(len(views))
        worst_part = np.zeros(len(views), dtype=int)
        for i, part in enumerate(bake.parts):
            colors = pose.colors[cells, i, 3].astype(float) * pose.visible[cells, i]
            q = pose.rotation[cells, i].astype(float)
            angle = 2.0 * np.arctan2(q[..., 2], q[..., 3])
            t, a, (alpha, weights) = blend_cells(w, pose.translation[cells, i, :2].astype(float), angle,
                                                 [colors, part.weights[p][cells].astype(float)])
            shown = (alpha > bake.options.hidden_alpha) & (exact.colors[:, i, 3] > bake.options.hidden_alpha)
            local = part.rest[None].astype(float) + np.einsum("vt,tnd->vnd", weights, part.targets.astype(float))
            # Scene units -> model units, as the exact solver's shapes.
            d = vertex_errors(place(t, a, local) / scale, exact.shapes[i], height)
            d = np.where(shown, d, 0.0)
            worst_part = np.where(d > worst, i, worst_part)
            worst = np.maximum(worst, d)
        errors.append(worst)
        where += [(views[n], int(worst_part[n]), p) for n in range(len(views))]
    e = np.concatenate(errors)
    n = int(np.argmax(e))
    view, part, pose = where[n]
    fade, fade_part, fade_view = fade_width(bake, options.pole)
    return {"views": int(len(e)), "maxError": float(e.max()), "p95Error": float(np.percentile(e, 95)),
            "worstView": [round(float(x), 2) for x in view], "worstPart": bake.parts[part].name,
            "worstPose": bake.poses[pose].name, "fadeWidth": fade, "fadePart": fade_part, "fadeView": fade_view}
