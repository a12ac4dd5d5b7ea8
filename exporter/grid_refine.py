"""grid_refine: extra grid nodes where smooth mode would cut a fast-bending part's arc.

Smooth mode blends the cells around a view: anchors and shapes on straight lines,
each part's rigid turn on the circle. That is only as good as the exact answer is
straight over one step. A part that bends fast (the cat's tail curls 341 degrees
between its front and right key views, and eq. 3 with alpha -4 hands over within
about 30 degrees of yaw) is then off by up to 10% of the height on a 10-degree
grid. No interpolation of per-part values on that grid follows it (measured on
the cat: per-part turns in the node rotation 10.6%, Catmull-Rom blending 7.3%, the
exact eq. 3 weights at run time with the turn exact 10.2%: the residual is bending).

So the exporter halves the grid intervals where needed (5, 2.5, 1.25 degrees): the
yaw and pitch axes get extra nodes, the grid stays a tensor grid, and limited mode
still snaps to the coarse `step` (the paper's limited-style camera).

Which intervals: at every node, divided second differences of what a player
interpolates (anchor, turned-back vertices, and the turn times the part's reach)
along yaw and along pitch estimate each cell's midpoint error, ``f'' h^2 / 8``.
When to stop: the blend of the exact node values is measured against the exact
solver at seeded random views (the same measure as the bake's between-cell check,
without the file's float32 rounding, which is within 0.1% of the height); the
loop stops once the largest error and the 95th percentile meet `RefineOptions`'s
bars, or after `rounds` rounds, or at `max_factor` times the coarse cells.
Each round marks the cells whose estimate is over the max bar, and then, from the
largest estimate down, enough cells to bring the area estimated over the p95 bar
under `area` (the estimates scaled down first where the test views' measured 95th
percentile is under their estimate's); a marked cell asks to split along the axis
whose estimate is larger, no interval is halved more than `levels` times, and the
round splits the worse half of the intervals asked for. Splitting all of them
overshot: the turtle went to 9.3x the coarse cells (0.33% / 0.19% against the 1% /
0.3% bar) where half-rounds stop at 7.4x (0.42% / 0.25% on the test views).

What this buys per sample (the errors at other seeded random views, the cells and the file
sizes, with and without it): the table under the README's Known limitations, which
benchmarks/bench_between_cells.py writes.

Visibility steps. The solver shows a part where the key views that draw it hold half the
weight (`toon25d.core.solve.blend_colors`), so its alpha steps from drawn to 0 at one view; a
player blends the alpha of the two nodes around a view, so the part fades across the whole
interval the step falls in. Every such interval (in the sampled band away from the poles) is
halved until it is at most `RefineOptions.fade` wide, whatever the error bars say. The step is a
curve in (yaw, pitch), so a halving adds whole rows and columns; measured with the default
options otherwise (cells with fade 10 / 5 / 2.5 degrees): chick 779 / 798 / 855, cat 3,300 /
3,366 / 4,880, mouse 2,059 / 2,590 / 4,042, pebble 912 / 1,275 / 2,457, parade 684 / 2,278 (5.27
MB against 1.96; splitting yaw only: 1,159). So the default is 10 (the default step: no node is
added for a fade, which stays within one cell, 10 degrees at most); 5 is there for those who pay.

The node solutions are kept, so a bake without a roll axis solves no node twice.
"""
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from toon25d.core import ModelSolver, euler_to_matrix
from toon25d.core.solve import ViewSolution
from toon25d.file_format.grid_axis import ArrayAxis

from .between_cells import visibility_steps
from .blend_cells import blend_cells, place, smooth_corners, vertex_errors
from .turns import cell_turns, turned_back
from .view_grid import ViewGrid


# The widest a part's fade in or out may be in smooth mode, degrees: the default step, so by
# default no node is added for it. The visibility boundary is a curve in (yaw, pitch), so each
# halving adds whole rows and columns of the tensor grid: 5 degrees costs +2% (cat) to +233%
# (parade) cells on the samples, 2.5 degrees +10% to +170% on the four measured.
FADE_DEGREES = 10.0


@dataclass(frozen=True)
class RefineOptions:
    """When and how far the exporter refines the grid for smooth mode.

    Attributes
    ----------
    enabled : bool
        False keeps the coarse grid (every interval `GridOptions.step`).
    max_error : float
        Bar for the largest between-cell error, a fraction of the model height.
    p95_error : float
        Bar for the 95th percentile of it.
    area : float
        Share of the (yaw, pitch) area that may stay estimated over `p95_error`.
    levels : int
        At most this many halvings of an interval (3: 10 -> 1.25 degrees).
    rounds : int
        At most this many rounds of splits; each splits the worse half of the intervals
        the estimates call for, so that the grid grows no more than the bars need.
    max_factor : float
        At most this many times the coarse grid's cells.
    views : int
        Seeded random views of the stopping test (split over the poses).
    seed : int
    fade : float
        Degrees. A part shown at one node and hidden at the next fades across that interval in
        every player (they blend the alpha of the cells around a view); such intervals are halved
        until they are at most this wide, within `levels`, whatever the error bars say.
    """

    enabled: bool = True
    max_error: float = 0.008
    p95_error: float = 0.0025
    area: float = 0.04
    levels: int = 3
    rounds: int = 10
    max_factor: float = 12.0
    views: int = 256
    seed: int = 1
    fade: float = FADE_DEGREES

    def __post_init__(self):
        for name in ("max_error", "p95_error", "area"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 < v < 1.0:
                raise ValueError(f"grid_refine: {name} must be a fraction in (0, 1), got {v!r}")
        for name in ("levels", "rounds", "views"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"grid_refine: {name} must be a whole number, got {v!r}")
        if isinstance(self.max_factor, bool) or not isinstance(self.max_factor, (int, float)) or self.max_factor < 1:
            raise ValueError(f"grid_refine: max_factor must be at least 1, got {self.max_factor!r}")
        if isinstance(self.fade, bool) or not isinstance(self.fade, (int, float)) or not self.fade > 0:
            raise ValueError(f"grid_refine: fade must be a positive number of degrees, got {self.fade!r}")


@dataclass
class RefineResult:
    """What `refine_grid` found.

    Attributes
    ----------
    extra_yaw, extra_pitch : tuple of float
        The extra nodes (degrees), for `GridOptions`.
    rounds : int
        Rounds of splits made.
    max_error, p95_error : float
        The final stopping test (fractions of the height).
    solutions : list of ViewSolution or None
        Per pose, the exact solver at every node of the refined (yaw, pitch) grid in cell order
        (roll 0), `turns` the parts' rigid turns and `local_shapes` turned back by them; None when
        the grid has a roll axis (its cells are not these).
    """

    extra_yaw: tuple
    extra_pitch: tuple
    rounds: int
    max_error: float
    p95_error: float
    solutions: list = None


class _Nodes:
    """The exact solver at the nodes of a (yaw, pitch) grid, per pose, grown as nodes are added."""

    def __init__(self, solver, key_turns, hidden_alpha):
        self.solver, self.key_turns, self.hidden_alpha = solver, key_turns, hidden_alpha
        self.rows = {}  # (yaw, pitch) -> row
        self.sols = [[] for _ in solver.poses]

    def ensure(self, yaw, pitch):
        """Solve the grid's nodes not solved yet; keep their shapes turned back (what a player blends)."""
        need = [(y, p) for y in yaw for p in pitch if (y, p) not in self.rows]
        if not need:
            return
        a = np.array(need, dtype=float)
        R = euler_to_matrix(a[:, 0], a[:, 1], np.zeros(len(a)))
        for k, pose in enumerate(self.solver.poses):
            for _, sol in self.solver.iter_evaluate(R, time=pose.time):  # chunk by chunk: one copy of the shapes
                turns = cell_turns(sol.weights, self.key_turns)
                self.sols[k].append(replace(sol, turns=turns, local_shapes=[
                    turned_back(s, turns[:, i]) for i, s in enumerate(sol.local_shapes)]))
        base = len(self.rows)
        for n, key in enumerate(need):
            self.rows[key] = base + n

    def table(self, k):
        """Pose k's node values stacked over every solve so far (row order of `rows`)."""
        if len(self.sols[k]) > 1:
            self.sols[k] = [ViewSolution.concat(self.sols[k])]  # keep one copy
        return self.sols[k][0]

    def index(self, yaw, pitch):
        """(Ny, Np) rows of the grid's nodes."""
        return np.array([[self.rows[(y, p)] for p in pitch] for y in yaw])


def _node_axes(grid, yaw, pitch):
    """The (yaw, pitch) axes of the nodes solved so far: the coarse grid's, with these node angles."""
    return (ArrayAxis("yaw", grid.yaw.start, grid.yaw.step, len(yaw), True, tuple(yaw)),
            ArrayAxis("pitch", grid.pitch.start, grid.pitch.step, len(pitch), False, tuple(pitch)))


def _player_values(sol):
    """What a player interpolates at the nodes: anchors (N, P, 2), turns (N, P), turned-back shapes."""
    return sol.anchors, sol.turns, sol.local_shapes


def _second_differences(values, x, axis, wrap):
    """Divided second differences of `values` along `axis` at nodes `x` (0 at a non-wrapping end)."""
    v = np.moveaxis(values, axis, 0)
    x = np.asarray(x, dtype=float)
    if wrap:
        xm, xp = np.roll(x, 1), np.roll(x, -1)
        xm[0] -= 360.0
        xp[-1] += 360.0
        vm, vp = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
    else:
        xm, xp = np.concatenate([x[:1], x[:-1]]), np.concatenate([x[1:], x[-1:]])
        vm, vp = np.concatenate([v[:1], v[:-1]]), np.concatenate([v[1:], v[-1:]])
    shape = (-1,) + (1,) * (v.ndim - 1)
    ends = (xp - x == 0) | (x - xm == 0)

    def safe(d):
        return np.where(d == 0, 1.0, d).reshape(shape)

    out = 2.0 * ((vp - v) / safe(xp - x) - (v - vm) / safe(x - xm)) / safe(xp - xm)
    out[ends] = 0.0
    return np.moveaxis(out, 0, axis)


def _node_curvature(nodes, yaw, pitch, axis):
    """(Ny, Np): the largest over parts and poses of |anchor''| + reach |turn''| + max |vertex''| along an axis."""
    idx = nodes.index(yaw, pitch)
    x, wrap = (yaw, True) if axis == 0 else (pitch, False)
    out = np.zeros(idx.shape)
    for k in range(len(nodes.sols)):
        sol = nodes.table(k)
        anchors, turns, shapes = _player_values(sol)
        shown = sol.colors[idx, :, 3] > nodes.hidden_alpha  # (Ny, Np, P)
        c = np.linalg.norm(_second_differences(anchors[idx], x, axis, wrap), axis=-1)
        for i, s in enumerate(shapes):
            s = s[idx]  # (Ny, Np, n, 2)
            reach = np.linalg.norm(s, axis=-1).max()
            c[..., i] += reach * np.abs(_second_differences(turns[idx, i], x, axis, wrap))
            c[..., i] += np.linalg.norm(_second_differences(s, x, axis, wrap), axis=-1).max(axis=-1)
        out = np.maximum(out, np.where(shown, c, 0.0).max(axis=-1))
    return out


def _interval_estimates(curvature, x, wrap):
    """(intervals, m): midpoint error estimates ``mean(f'') h^2 / 8`` from node curvatures (nodes, m)."""
    ends = list(x) + ([x[0] + 360.0] if wrap else [])
    h = np.diff(ends)
    a = curvature if wrap else curvature[:-1]
    b = np.roll(curvature, -1, axis=0) if wrap else curvature[1:]
    return 0.5 * (a + b) * (h ** 2 / 8.0)[:, None]


def smooth_errors(nodes: _Nodes, axes: Sequence[ArrayAxis], views: Sequence[tuple[int, np.ndarray]],
                  height: float) -> np.ndarray:
    """(V,) largest shown vertex error of the blend of the exact node values, / height.

    `axes` are the nodes' yaw and pitch axes (`_node_axes`); `views` is a list of (pose index,
    (n, 2) yaw and pitch) pairs; the errors come in that order.
    """
    out = []
    idx = nodes.index(axes[0].nodes, axes[1].nodes)
    for k, v in views:
        sol = nodes.table(k)
        anchors, turns, shapes = _player_values(sol)
        (a, b), w = smooth_corners(axes, v)
        rows = idx[a, b]  # (V, 4): the node table's row of each corner
        exact = nodes.solver.evaluate(euler_to_matrix(v[:, 0], v[:, 1], np.zeros(len(v))),
                                      time=nodes.solver.poses[k].time)
        worst = np.zeros(len(v))
        for i in range(len(shapes)):
            anchor, turn, (local,) = blend_cells(w, anchors[rows, i], turns[rows, i], [shapes[i][rows]])
            d = vertex_errors(place(anchor, turn, local), exact.shapes[i], height)
            shown = exact.colors[:, i, 3] > nodes.hidden_alpha
            worst = np.maximum(worst, np.where(shown, d, 0.0))
        out.append(worst)
    return np.concatenate(out)


def refine_grid(solver: ModelSolver, grid: ViewGrid, key_turns: Sequence[np.ndarray], height: float, hidden_alpha: float,
                options: Optional[RefineOptions] = None, pole: float = 10.0,
                max_nodes: Optional[int] = None) -> RefineResult:
    """Extra yaw and pitch nodes so that smooth mode meets the between-cell bars.

    Parameters
    ----------
    solver : toon25d.core.ModelSolver
    grid : toon25d.exporter.view_grid.ViewGrid
        The coarse grid.
    key_turns : list of P (K,) arrays
        Each part's key turns (radians), as the bake's targets use them.
    height : float
        The model height (model units).
    hidden_alpha : float
    options : RefineOptions, optional
    pole : float
        The stopping test's views stay this far from the poles (degrees).
    max_nodes : int, optional
        At most this many (yaw, pitch) nodes (the memory limit's share, `bake_limits.max_refine_nodes`).

    Returns
    -------
    result : RefineResult
    """
    options = RefineOptions() if options is None else options
    yaw, pitch = [float(v) for v in grid.yaw.values], [float(v) for v in grid.pitch.values]
    nodes = _Nodes(solver, key_turns, hidden_alpha)
    rng = np.random.default_rng(options.seed)
    S = len(solver.poses)
    per_pose = max(1, options.views // S)
    views = [(k, np.column_stack([rng.uniform(-180, 180, per_pose), rng.uniform(-90 + pole, 90 - pole, per_pose)]))
             for k in range(S)]
    coarse_cells = len(yaw) * len(pitch)
    finest = grid.yaw.step / 2 ** options.levels
    rounds, e = 0, np.zeros(1)
    while True:
        nodes.ensure(yaw, pitch)
        axes = _node_axes(grid, yaw, pitch)
        e = smooth_errors(nodes, axes, views, height) if options.views else np.zeros(1)
        met = e.max() <= options.max_error and np.percentile(e, 95) <= options.p95_error
        fade_yaw, fade_pitch = _fade_splits(nodes, yaw, pitch, pole, options, finest) if options.enabled else ([], [])
        if (met and not (fade_yaw or fade_pitch)) or rounds >= options.rounds or not options.enabled:
            break
        new_yaw, new_pitch = ([], []) if met else _splits(nodes, axes, height, pole, options, views, e, finest)
        new_yaw = sorted(set(new_yaw) | set(fade_yaw))
        new_pitch = sorted(set(new_pitch) | set(fade_pitch))
        cells = (len(yaw) + len(new_yaw)) * (len(pitch) + len(new_pitch))
        if not (new_yaw or new_pitch) or cells > options.max_factor * coarse_cells \
                or (max_nodes is not None and cells > max_nodes):
            break
        yaw, pitch = sorted(yaw + new_yaw), sorted(pitch + new_pitch)
        rounds += 1
    coarse_yaw, coarse_pitch = set(float(v) for v in grid.yaw.values), set(float(v) for v in grid.pitch.values)
    result = RefineResult(extra_yaw=tuple(y for y in yaw if y not in coarse_yaw),
                          extra_pitch=tuple(p for p in pitch if p not in coarse_pitch), rounds=rounds,
                          max_error=float(e.max()), p95_error=float(np.percentile(e, 95)))
    if grid.roll.count == 1:
        order = nodes.index(yaw, pitch).ravel()  # cell order: yaw major, pitch minor
        result.solutions = [nodes.table(k).take(order) for k in range(S)]
    return result


def _splits(nodes, axes, height, pole, options, views, measured, finest):
    """The new yaw and pitch nodes (midpoints of the intervals to split)."""
    yaw, pitch = list(axes[0].nodes), list(axes[1].nodes)
    Ey = _interval_estimates(_node_curvature(nodes, yaw, pitch, 0), yaw, True) / height  # (yaw intervals, Np)
    Ep = _interval_estimates(_node_curvature(nodes, yaw, pitch, 1).T, pitch, False).T / height  # (Ny, pitch intervals)
    Ey = np.maximum(Ey[:, :-1], Ey[:, 1:])  # per cell (yaw interval, pitch interval)
    Ep = np.maximum(Ep, np.roll(Ep, -1, axis=0))
    E = np.maximum(Ey, Ep)
    # The estimate's scale against the measured errors of the test views' cells (f'' h^2 / 8 is
    # the midpoint error of a straight blend; a view's worst vertex is rarely at that bound).
    at = np.concatenate([np.stack([axis.neighbours(v[:, k])[0] for k, axis in enumerate(axes)]) for _, v in views],
                        axis=1)
    est = E[at[0], at[1]]
    if np.percentile(est, 95) > 0:
        E = E * min(1.0, max(0.25, np.percentile(measured, 95) / np.percentile(est, 95)))
    Y = np.array(yaw + [yaw[0] + 360.0])
    Pt = np.array(pitch)
    lo, hi = np.clip(Pt[:-1], -90 + pole, 90 - pole), np.clip(Pt[1:], -90 + pole, 90 - pole)
    area = np.diff(Y)[:, None] * (hi - lo)[None]
    area = area / area.sum()
    order = np.argsort(-E.ravel(), kind="stable")
    Ef, Af = E.ravel()[order], area.ravel()[order]
    mark = np.zeros(E.size, dtype=bool)
    mark[order[Ef > options.max_error]] = True
    over = np.where(Ef > options.p95_error, Af, 0.0)
    excess = over.sum() - options.area
    if excess > 0:
        k = int(np.searchsorted(np.cumsum(over), excess)) + 1
        mark[order[:k]] = True
    mark = mark.reshape(E.shape)
    # Each marked cell asks for its worse axis; an interval at the finest width is not split again.
    wide_yaw, wide_pitch = np.diff(Y) > finest * 1.5, np.diff(Pt) > finest * 1.5
    want_yaw = np.where(mark & (Ey >= Ep) & wide_yaw[:, None], E, 0.0).max(axis=1)
    want_pitch = np.where(mark & (Ep > Ey) & wide_pitch[None, :], E, 0.0).max(axis=0)
    # Split the worse half of what is asked for (by estimate), then measure again: a round
    # that split everything asked for overshot the bars by 2x in cells (turtle, cat).
    asked = np.concatenate([want_yaw, want_pitch])
    n = int(np.count_nonzero(asked))
    if n == 0:
        return [], []
    cut = np.sort(asked[asked > 0])[::-1][(n - 1) // 2]
    new_yaw = [float((Y[a] + Y[a + 1]) / 2) for a in np.flatnonzero(want_yaw >= cut)]
    new_yaw = [y - 360.0 if y >= 180.0 else y for y in new_yaw]
    new_pitch = [float((Pt[b] + Pt[b + 1]) / 2) for b in np.flatnonzero(want_pitch >= cut)]
    return new_yaw, new_pitch


def _fade_splits(nodes, yaw, pitch, pole, options, finest):
    """The new yaw and pitch nodes (midpoints) that narrow every interval a part fades across
    (`between_cells.visibility_steps`) towards `RefineOptions.fade`, one halving a round."""
    idx = nodes.index(yaw, pitch)
    want_yaw, want_pitch = np.zeros(len(yaw), dtype=bool), np.zeros(len(pitch) - 1, dtype=bool)
    for k in range(len(nodes.sols)):
        shown = nodes.table(k).colors[idx, :, 3] > nodes.hidden_alpha  # (Ny, Np, P)
        yaw_steps, yaw_widths, pitch_steps, pitch_widths = visibility_steps(shown, yaw, pitch, pole)
        want_yaw |= yaw_steps.any(axis=(1, 2))
        want_pitch |= pitch_steps.any(axis=(0, 2))
    # Halving stops at the finest interval (`levels`), as the error splits do.
    def wide(widths):
        return (widths > options.fade * (1.0 + 1e-9)) & (widths > finest * 1.5)

    Y = np.array(yaw + [yaw[0] + 360.0])
    new_yaw = [float((Y[a] + Y[a + 1]) / 2) for a in np.flatnonzero(want_yaw & wide(np.diff(Y)))]
    new_yaw = [y - 360.0 if y >= 180.0 else y for y in new_yaw]
    Pt = np.array(pitch)
    new_pitch = [float((Pt[b] + Pt[b + 1]) / 2) for b in np.flatnonzero(want_pitch & wide(np.diff(Pt)))]
    return new_yaw, new_pitch
