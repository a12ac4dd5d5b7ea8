"""bake: every grid cell of a model solved and turned into what the file stores.

What a bake holds, per pose and cell: every part's anchor (scene units), layer z,
roll quaternion, visibility, RGBA (sRGB) and morph weights; per part: the rest
shape, the morph targets (key views, then correctives) and the fidelity figures
(vertex error of the reconstructed file values against the exact solver). All
arrays the writer packs are already float32 here, and the fidelity is measured on
those very float32 values, so the figures are the file's, not the solver's.

How, and why so:

- Everything runs on the whole grid at once, in chunks of cells
  (`BakeOptions.chunk` rows, `toon25d.core.ModelSolver.iter_evaluate`): each
  chunk's exact shapes go straight into every part's `PartBasisFit`, which keeps
  only the float32 remainder the key targets cannot explain, so memory is bounded
  by that remainder, not by every cell's shapes (`bake_limits` estimates it and
  refuses what would not fit before anything is allocated).
- Shapes are stored turned back (each part's rigid turn goes into its node's
  rotation, `turns`), so the morph targets hold only what a turn cannot.
- The fidelity is measured in each part's frame, one matrix product a chunk: the
  shape error does not change under a rotation, and the float32 rounding of the
  anchor and of the rotation quaternion are added as two bounded terms
  (`fidelity.part_errors`), instead of turning every vertex of every cell.
- With the grid refinement on (`grid_refine`, the default) the refinement's exact
  solutions at its nodes are the grid's cells when there is no roll axis, and
  `solve_grid` reuses them instead of solving the nodes again.

`bake` runs the stages in order and times each into `Bake.timings` (seconds);
benchmarks/bench_export.py reports them (the figures: the README's Benchmarks section).
"""
import logging
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Callable, Optional, Sequence

import numpy as np

from toon25d.core import Model, ModelSolver, SolveOptions, ViewSolution, model_precompute
from toon25d.core.polar_2x2 import rotation_2x2
from toon25d.file_format.key_view import KeyViewRecord
from toon25d.file_format.srgb import srgb_to_linear

from .bake_limits import check_bake, max_refine_nodes
from .between_cells import BetweenCellsOptions, between_cell_errors
from .grid_refine import RefineOptions, refine_grid
from .fidelity import part_errors, part_radius as part_radius_of
from .layering import LayeringOptions, depth_range, layer_z
from .morph_basis import MorphBasisOptions, PartBasis, PartBasisFit
from .turns import cell_turns, turned_back
from .view_grid import GridOptions, view_grid

log = logging.getLogger(__name__)

# A part whose alpha is at most this is hidden (scale 0): 8-bit targets round it to 0.
HIDDEN_ALPHA = 0.5 / 255.0
# A part's color "varies" (gets a color channel) when some cell differs from another by more
# than this in linear RGBA: under float32 and 8-bit output resolution both.
COLOR_VARIES = 1e-6


@dataclass(frozen=True)
class BakeOptions:
    """How to bake a model; every field has the documented default.

    Attributes
    ----------
    grid : GridOptions
    basis : MorphBasisOptions
    layering : LayeringOptions
    scale : float or None
        Scene units per model unit; None makes the base-view height 1.0.
    hidden_alpha : float
        At or under this alpha a part is hidden in a cell (node scale 0).
    chunk : int
        Cells solved together (bounds the solver's memory).
    hide_threshold : float or None
        Where a part's alpha is at or under this it is hidden, elsewhere it shows at
        its full alpha (the largest of its key views in the pose). The solver already
        cuts hidden parts out (`toon25d.core.solve.blend_colors`: alpha 0 or the
        drawing views' blend), so this only matters for a translucent part whose
        views draw it at different alphas. None (the default): the solver's colors.
    part_hide_thresholds : tuple of (str, float)
        The same per part name, over `hide_threshold`.
    between_cells : BetweenCellsOptions
        The check of smooth mode against the exact solver between cells.
    refine : RefineOptions
        Extra grid nodes where smooth mode needs them (`grid_refine`); limited
        mode keeps the coarse step.
    """

    grid: GridOptions = field(default_factory=GridOptions)
    basis: MorphBasisOptions = field(default_factory=MorphBasisOptions)
    layering: LayeringOptions = field(default_factory=LayeringOptions)
    scale: float = None
    hidden_alpha: float = HIDDEN_ALPHA
    chunk: int = 256
    hide_threshold: float = None
    part_hide_thresholds: tuple = ()
    between_cells: BetweenCellsOptions = field(default_factory=BetweenCellsOptions)
    refine: RefineOptions = field(default_factory=RefineOptions)

    def __post_init__(self):
        for name, t in [("*", self.hide_threshold)] + list(self.part_hide_thresholds):
            if t is None and name == "*":
                continue
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0.0 <= t < 1.0:
                what = "hide_threshold" if name == "*" else f"hide threshold of part {name!r}"
                raise ValueError(f"bake: {what} must be an alpha in [0, 1), got {t!r}")
        if self.scale is not None and not (isinstance(self.scale, (int, float)) and np.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"bake: scale must be a positive number, got {self.scale!r}")
        if isinstance(self.chunk, bool) or not isinstance(self.chunk, int) or self.chunk < 1:
            raise ValueError(f"bake: chunk must be a positive integer, got {self.chunk!r}")


@dataclass
class PoseBake:
    """One pose's cells. Scene units; float32 where the file stores it.

    Attributes
    ----------
    translation : (N, P, 3) float32
        Anchor x, y and layer z.
    rotation : (N, P, 4) float32
        Each part's turn about +Z as a quaternion (x, y, z, w): the cell's roll plus the
        rigid turn of the part's blended shape (`ViewSolution.turns`).
    visible : (N, P) bool
    colors : (N, P, 4) float32
        sRGB, straight alpha (the color table).
    view_weights : (N, K_pose) float32
    depths : (N, P) float64
        The solver's depths (model units), before layering.
    rolls : (N,) float64
        Degrees.
    turns : (N, P) float64
        Radians, the rigid turn of every part (the rotation is roll + turn).
    """

    name: str
    time: float
    translation: np.ndarray
    rotation: np.ndarray
    visible: np.ndarray
    colors: np.ndarray
    view_weights: np.ndarray
    depths: np.ndarray
    rolls: np.ndarray
    turns: np.ndarray


@dataclass
class PartBake:
    """One part's mesh, targets and per-cell weights. Scene units, float32.

    Attributes
    ----------
    name : str
        The source part's name.
    rest : (n, 2) float32
        The mesh's POSITION: the base view's shape turned back, plus the correctives' offset.
    triangles : (F, 3) int array
    targets : (T, n, 2) float32
        Key views (K of them), then correctives.
    target_names : list of str
        One per target: the key views' names, then ``corrective.M``.
    key_targets : int
        K, the key-view targets at the front of `targets`.
    correctives : int
        The corrective targets after them (T - K).
    weights : list, per pose, of (N, T) float32
        In [0, 1]: eq. 3's view weights for the key targets, then the correctives'.
    base_weights : (T,) float32
        The mesh's default weights (glTF ``mesh.weights``): the base view's shape, in [0, 1].
    color_varies : bool
        The part's color changes from cell to cell, so the file animates it.
    translucent : bool
        Where the part shows, its alpha (or a vertex color's) is under 1 somewhere: it is blended.
    depth_bias : float
        The source part's depth bias, scene units.
    anchors3d : list, per pose, of [x, y, z]
        The part's 3D anchor (eq. 1, 2), scene units.
    distortions : list, per pose then key view, of [x, y]
        Each key view's 2D distortion of the anchor (eq. 4), scene units.
    fidelity : dict
        maxError, meanError, keyOnlyMaxError (fractions of the model height), met.
    radius : float
        The largest distance of a vertex from the part's node over the cells, scene units (the
        camera frames it).
    vertex_colors : (n, 4) array or None
        sRGB, straight alpha: the source part's per-vertex colors (a gradient), or None.
    """

    name: str
    rest: np.ndarray
    triangles: np.ndarray
    targets: np.ndarray
    target_names: list
    key_targets: int
    correctives: int
    weights: list
    base_weights: np.ndarray
    color_varies: bool
    translucent: bool
    depth_bias: float
    anchors3d: list
    distortions: list
    fidelity: dict
    radius: float = 0.0
    vertex_colors: np.ndarray = None


@dataclass
class Bake:
    """Everything the writer needs; see the module notes."""

    model: object
    grid: object
    options: BakeOptions
    scale: float
    height: float
    key_views: list
    poses: list
    parts: list
    base: dict
    fidelity: dict
    timings: dict


def _quaternions(angles):
    """Turns about +Z, radians (any shape), as float32 quaternions (x, y, z, w): shape + (4,)."""
    half = np.asarray(angles, dtype=float) / 2.0
    q = np.zeros(half.shape + (4,))
    q[..., 2], q[..., 3] = np.sin(half), np.cos(half)
    return q.astype(np.float32)


def _rot_from_quaternions(q):
    """(N, 2, 2) in-plane rotations from float32 Z quaternions, as an engine would build them."""
    z, w = q[:, 2].astype(float), q[:, 3].astype(float)
    c, s = w * w - z * z, 2.0 * w * z
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)




def _hide_thresholds(model, options):
    """{part index: threshold} of the parts that cut out; unknown part names are an error."""
    names = [p.name for p in model.parts]
    out = {} if options.hide_threshold is None else {i: float(options.hide_threshold) for i in range(len(names))}
    for name, t in options.part_hide_thresholds:
        if name not in names:
            raise ValueError(f"bake: hide threshold for {name!r}, which is not a part of {model.name!r} "
                             f"(parts: {', '.join(names)})")
        out[names.index(name)] = float(t)
    return out


def _cut_out(colors, threshold, full):
    """In place, (N, 4) sRGB colors: alpha at or under `threshold` becomes 0, above it `full`."""
    colors[:, 3] = np.where(colors[:, 3] > threshold, full, 0.0)


@dataclass
class GridSolution:
    """The exact solver's answer at every cell of one pose (model units, float64).

    Attributes
    ----------
    anchors : (N, P, 2)
    depths : (N, P)
    colors : (N, P, 4)
        sRGB, straight alpha (cut out where a hide threshold says).
    rolls : (N,)
        Degrees.
    turns : (N, P)
        Radians: each part's rigid turn (its node rotation is roll + turn).
    view_weights : (N, K_pose)
        Eq. 3's weights of this pose's key views.
    """

    anchors: np.ndarray
    depths: np.ndarray
    colors: np.ndarray
    rolls: np.ndarray
    turns: np.ndarray
    view_weights: np.ndarray


def _key_views(model, solver):
    """Every pose's key views in weight-column (= morph-target) order, and each pose's column offset."""
    key_views, offsets = [], [0]
    for p, (pose, source) in enumerate(zip(solver.poses, model.poses)):
        for v in source.views:
            key_views.append(KeyViewRecord(name=v.name if not model.posed else f"{pose.name}/{v.name}", pose=p,
                                           yaw=v.yaw, pitch=v.pitch, roll=v.roll, target=len(key_views)))
        offsets.append(len(key_views))
    return key_views, offsets




def _chunks(solution, chunk):
    """(start, ViewSolution) slices of a solved grid, as `ModelSolver.iter_evaluate` yields them."""
    for s in range(0, len(solution.rolls), chunk):
        yield s, solution.take(slice(s, s + chunk))


def solve_grid(solver: ModelSolver, rotations: np.ndarray, key_turns: Sequence[np.ndarray], fits: Sequence[PartBasisFit],
               offsets: Sequence[int], progress: Optional[Callable[[float], None]] = None,
               solved: Optional[Sequence[ViewSolution]] = None) -> list[GridSolution]:
    """Stage 1: every cell of every pose, chunk by chunk; each chunk's shapes go straight into the fits.

    Parameters
    ----------
    solver : toon25d.core.ModelSolver
    rotations : (N, 3, 3) array
        The grid's cells.
    key_turns : list of P (K,) arrays
        Each part's key shapes' rigid turns (radians), as the targets use them.
    fits : list of P PartBasisFit
    offsets : list of int
        Each pose's first weight column.
    progress : callable, optional
    solved : list of ViewSolution, optional
        Per pose, the solver already run at these very cells, its `local_shapes` already turned
        back (`grid_refine` keeps its nodes so).

    Returns
    -------
    solutions : list, per pose, of GridSolution
    """
    N, P = len(rotations), len(fits)
    out = []
    for p, pose in enumerate(solver.poses):
        g = GridSolution(anchors=np.zeros((N, P, 2)), depths=np.zeros((N, P)), colors=np.zeros((N, P, 4)),
                         rolls=np.zeros(N), turns=np.zeros((N, P)), view_weights=np.zeros((N, offsets[p + 1] - offsets[p])))
        chunks = solver.iter_evaluate(rotations, time=pose.time) if solved is None else \
            _chunks(solved[p], solver.options.chunk)
        for s, sol in chunks:
            e = s + len(sol.rolls)
            g.anchors[s:e], g.depths[s:e], g.colors[s:e], g.rolls[s:e] = sol.anchors, sol.depths, sol.colors, sol.rolls
            g.turns[s:e] = cell_turns(sol.weights, key_turns)
            g.view_weights[s:e] = sol.weights[:, offsets[p]:offsets[p + 1]]
            for i, fit in enumerate(fits):
                shapes = sol.local_shapes[i] if solved is not None else turned_back(sol.local_shapes[i], g.turns[s:e, i])
                fit.add(p * N + s, shapes, sol.weights)
            if progress is not None:
                progress(e - s)
        out.append(g)
    return out


def pose_values(solver: ModelSolver, solutions: Sequence[GridSolution], options: BakeOptions, height: float, scale: float,
                domain: tuple[float, float]) -> list[PoseBake]:
    """Stage 2: what the file stores per pose and cell (float32, scene units): list of PoseBake."""
    poses = []
    for pose, g in zip(solver.poses, solutions):
        z = layer_z(g.depths, height, options.layering, scale, domain)
        translation = np.concatenate([g.anchors * scale, z[..., None]], axis=-1).astype(np.float32)
        poses.append(PoseBake(
            name=pose.name, time=float(pose.time), translation=translation,
            rotation=_quaternions(np.radians(g.rolls)[:, None] + g.turns), visible=g.colors[..., 3] > options.hidden_alpha,
            colors=g.colors.astype(np.float32), view_weights=g.view_weights.astype(np.float32), depths=g.depths,
            rolls=g.rolls, turns=g.turns))
    return poses


def part_fidelity(i: int, fit: PartBasisFit, basis: PartBasis, rest32: np.ndarray, targets32: np.ndarray,
                  weights32: Sequence[np.ndarray], poses: Sequence[PoseBake], solutions: Sequence[GridSolution],
                  scale: float) -> tuple[float, float, float]:
    """Stage 3: part i's largest and summed vertex error over every cell (model units) and its radius."""
    N = len(weights32[0])
    part_max, part_sum, radius = 0.0, 0.0, 0.0
    for p, (pose, g, w32) in enumerate(zip(poses, solutions, weights32)):
        # Float32 rounding of the anchor (model units) and of the rotation quaternion, per cell.
        anchor_err = np.linalg.norm(pose.translation[:, i, :2].astype(float) / scale - g.anchors[:, i], axis=-1)
        exact_turn = rotation_2x2(np.radians(pose.rolls) + pose.turns[:, i])
        rot_err = np.linalg.norm(_rot_from_quaternions(pose.rotation[:, i]) - exact_turn, ord=2, axis=(1, 2))
        worst, total = part_errors(fit, basis, rest32, targets32, w32, scale, anchor_err, rot_err,
                                   slice(p * N, (p + 1) * N))
        part_max, part_sum = max(part_max, worst), part_sum + total
        radius = max(radius, part_radius_of(rest32, targets32, w32))
    return part_max, part_sum, radius


def base_view_defaults(model: Model, base: ViewSolution, base_turns: np.ndarray, options: BakeOptions, height: float,
                       scale: float, domain: tuple[float, float]) -> dict:
    """Stage 4: the nodes' defaults, so a static viewer shows the base view (`Model.base_key_view`)."""
    z = layer_z(base.depths, height, options.layering, scale, domain)[0]
    return {
        "translation": np.concatenate([base.anchors[0] * scale, z[:, None]], axis=-1).astype(np.float32),
        "rotation": _quaternions(np.radians(base.rolls)[0] + base_turns[0]),
        "visible": base.colors[0, :, 3] > options.hidden_alpha,
        "colors": base.colors[0].astype(np.float32),
        "name": model.base_key_view.name,
    }


@contextmanager
def _timed(timings, name):
    """Time the block (wall clock, `time.perf_counter`) into ``timings[name]``, seconds, when it ends."""
    start = time.perf_counter()
    yield
    timings[name] = time.perf_counter() - start


def _refine_step(model, options, solver, grid, key_turns):
    """Stage 0: extra grid nodes where smooth mode needs them (`grid_refine`).

    Returns
    -------
    options : BakeOptions
        With the extra nodes in `options.grid` (checked against the limits again).
    grid : ViewGrid
        The refined grid.
    solved : list of ViewSolution or None
        Per pose, the refinement's exact solutions at the refined grid's very cells (no roll
        axis), for `solve_grid` to reuse; else None.
    """
    refined = refine_grid(solver, grid, key_turns, model.height, options.hidden_alpha, options.refine,
                          options.between_cells.pole, max_nodes=max_refine_nodes(model, options))
    if refined.extra_yaw or refined.extra_pitch:
        options = replace(options, grid=replace(options.grid, extra_yaw=options.grid.extra_yaw + refined.extra_yaw,
                                                extra_pitch=options.grid.extra_pitch + refined.extra_pitch))
        check_bake(model, options)
        grid = view_grid(model, options.grid)
    solved = None
    if refined.solutions is not None and len(refined.solutions[0].rolls) == grid.count:
        solved = refined.solutions
    return options, grid, solved


def _solve_step(model, solver, grid, key_turns, fits, offsets, progress, solved, cutouts):
    """Stage 1 and the base view: `solve_grid`, the base view solved, the hide thresholds applied.

    Returns
    -------
    solutions : list, per pose, of GridSolution
    base : ViewSolution
        The base key view (`Model.base_key_view`) in the first pose.
    base_turns : (1, P) array
        Its parts' rigid turns, radians.
    """
    solutions = solve_grid(solver, grid.rotations(), key_turns, fits, offsets, progress, solved)
    base = solver.evaluate(model.base_key_view.rotation, time=solver.poses[0].time)
    base_turns = cell_turns(base.weights, key_turns)  # (1, P)
    for i, threshold in cutouts.items():
        for p, g in enumerate(solutions):
            _cut_out(g.colors[:, i], threshold, solver.poses[p].key_colors[:, i, 3].max())
        _cut_out(base.colors[:, i], threshold, solver.poses[0].key_colors[:, i, 3].max())
    return solutions, base, base_turns


def _part_bakes(model, solver, options, fits, bases, poses, solutions, base, base_turns, key_views, scale):
    """Stage 3: every part's file arrays and fidelity, and the bake's fidelity over all parts.

    Returns
    -------
    parts : list of PartBake
    fidelity : dict
        ``tolerance``, ``maxError``, ``meanError`` (fractions of the height), ``cells``, ``met``.
    """
    height = model.height
    N = len(solutions[0].rolls)
    cells = N * len(solver.poses)
    tol_abs = options.basis.tolerance * height
    parts = []
    total_max, total_sum, total_count = 0.0, 0.0, 0
    for i, (part, fit, basis) in enumerate(zip(model.parts, fits, bases)):
        rest32 = ((fit.rest + basis.rest_offset) * scale).astype(np.float32)
        targets32 = (basis.targets * scale).astype(np.float32)
        weights32 = [basis.weights[p * N:(p + 1) * N].astype(np.float32) for p in range(len(poses))]
        part_max, part_sum, radius = part_fidelity(i, fit, basis, rest32, targets32, weights32, poses, solutions, scale)
        fit.residual = None  # the largest array of the bake: free it part by part
        if part_max > tol_abs:
            log.warning("bake: %s: part %s is %.4f%% of the height off with %d correctives (cap %d), over the %.4g%% tolerance",
                        model.name, part.name, 100 * part_max / height, len(basis.correctives),
                        options.basis.max_correctives, 100 * options.basis.tolerance)
        count = cells * len(rest32)
        total_max, total_sum, total_count = max(total_max, part_max), total_sum + part_sum, total_count + count
        base_delta = turned_back(base.local_shapes[i], base_turns[:, i]) - fit.rest[None]
        base_weights = np.clip(basis.coefficients(base_delta, base.weights)[0], 0.0, 1.0).astype(np.float32)
        lin = srgb_to_linear(np.concatenate([g.colors[:, i] for g in solutions] + [base.colors[:, i]]))
        parts.append(PartBake(
            name=part.name, rest=rest32, triangles=np.asarray(part.triangles), targets=targets32,
            target_names=[k.name for k in key_views] + [f"corrective.{m}" for m in range(len(basis.correctives))],
            key_targets=len(basis.key_targets), correctives=len(basis.correctives), weights=weights32,
            base_weights=base_weights,
            color_varies=bool(np.ptp(lin, axis=0).max() > COLOR_VARIES),
            # Where a part is shown at all (hidden cells have scale 0, whatever their alpha); a vertex
            # color's alpha under 1 (a gradient's stop-opacity) makes it translucent too.
            translucent=bool(np.any(lin[:, 3][lin[:, 3] > options.hidden_alpha] < 1.0 - COLOR_VARIES)
                             or (part.vertex_colors is not None
                                 and np.any(part.vertex_colors[:, 3] < 1.0 - COLOR_VARIES))),
            depth_bias=float(part.depth_bias) * scale,
            anchors3d=[(ps.anchors_3d[i] * scale).tolist() for ps in solver.poses],
            distortions=[(ps.distortions[j, i] * scale).tolist() for ps in solver.poses for j in range(len(ps.key_names))],
            fidelity={"maxError": part_max / height, "meanError": part_sum / count / height,
                      "keyOnlyMaxError": basis.key_only_max / height, "met": bool(part_max <= tol_abs)},
            radius=radius, vertex_colors=part.vertex_colors))
    fidelity = {"tolerance": options.basis.tolerance, "maxError": total_max / height,
                "meanError": total_sum / max(total_count, 1) / height, "cells": cells,
                "met": bool(total_max <= tol_abs)}
    return parts, fidelity


def _between_cells_step(result, solver, options):
    """Stage 5: smooth mode against the solver between cells, into ``result.fidelity["betweenCells"]``;
    a warning over `BetweenCellsOptions.warn`."""
    between = between_cell_errors(result, solver, options.between_cells)
    if between is None:
        return
    result.fidelity["betweenCells"] = between
    if between["maxError"] > options.between_cells.warn:
        y, p, r = between["worstView"]
        log.warning("bake: %s: between cells (smooth mode) part %s is %.2f%% of the height off the exact solver "
                    "near view (%g, %g, %g)%s; a key view near there, or a finer grid step, brings it down",
                    result.model.name, between["worstPart"], 100 * between["maxError"], y, p, r,
                    f" of pose {between['worstPose']}" if len(result.poses) > 1 else "")


def bake(model: Model, options: Optional[BakeOptions] = None, progress: Optional[Callable[[float], None]] = None) -> Bake:
    """Solve every cell of the view grid and fit the morph bases.

    The stages, each timed into `Bake.timings`: ``precompute`` (the grid and
    `model_precompute`), ``refine`` (`grid_refine`'s extra nodes, when on), ``solve``
    (`solve_grid`: the exact solver at every cell, feeding the morph-basis fits), ``basis``
    (the fits' `finish`: correctives), ``fidelity`` (`pose_values`, the file's tables, and
    `part_fidelity`, the file's values against the solver), ``between_cells``
    (`between_cell_errors`: smooth mode against the solver between cells), and ``total``.

    Parameters
    ----------
    model : toon25d.core.Model
    options : BakeOptions, optional
    progress : callable, optional
        Called with a number of cells each time that many are solved.

    Returns
    -------
    bake : Bake

    Raises
    ------
    BakeLimitError
        Before anything is allocated, a bake that would not fit in memory or in the file
        (`bake_limits.check_bake`).
    ValueError
        A hide threshold for a part the model does not have.
    """
    options = BakeOptions() if options is None else options
    check_bake(model, options)  # memory, float32 range and cell count: refused before anything is allocated
    cutouts = _hide_thresholds(model, options)  # before the solve: a misspelled part fails at once
    timings = {}
    with _timed(timings, "total"):
        with _timed(timings, "precompute"):
            grid = view_grid(model, options.grid)
            solver = model_precompute(model, SolveOptions(chunk=options.chunk))

        height = model.height
        scale = float(options.scale) if options.scale is not None else (1.0 / height if height > 0 else 1.0)
        # Parts that turn alike (most of a body in an oblique key view) get the same bytes, so their
        # rotation tracks are written once: the turns are rounded to 1e-9 rad (a 1e-9 of the height).
        key_turns = [np.round(solver.key_turns(i), 9) for i in range(len(model.parts))]
        solved = None
        coarse_count = grid.count
        if options.refine.enabled:
            with _timed(timings, "refine"):
                options, grid, solved = _refine_step(model, options, solver, grid, key_turns)
        N = grid.count
        if progress is not None and N != coarse_count:
            # Callers size their progress bars by the coarse grid (`view_grid(model, options.grid)`).
            report, progress = progress, lambda n: report(n * coarse_count / N)
        key_views, offsets = _key_views(model, solver)
        # Key targets in the turned-back frame: each key shape without its own rigid turn.
        fits = [PartBasisFit(rest, turned_back(solver.key_shapes(i), key_turns[i]) - rest[None], N * len(solver.poses),
                             options.basis.tolerance * height, options.basis) for i, rest in enumerate(solver.rest_shapes)]

        with _timed(timings, "solve"):
            solutions, base, base_turns = _solve_step(model, solver, grid, key_turns, fits, offsets, progress, solved,
                                                      cutouts)
        with _timed(timings, "basis"):
            bases = [fit.finish() for fit in fits]
        with _timed(timings, "fidelity"):
            # One depth-to-z map for every pose and the base view: blending poses then blends depths.
            domain = depth_range([g.depths for g in solutions] + [base.depths])
            poses = pose_values(solver, solutions, options, height, scale, domain)
            parts, fidelity = _part_bakes(model, solver, options, fits, bases, poses, solutions, base, base_turns,
                                          key_views, scale)

        result = Bake(model=model, grid=grid, options=options, scale=scale, height=height * scale, key_views=key_views,
                      poses=poses, parts=parts, base=base_view_defaults(model, base, base_turns, options, height, scale,
                                                                        domain),
                      fidelity=fidelity, timings=timings)
        with _timed(timings, "between_cells"):
            _between_cells_step(result, solver, options)
    return result
