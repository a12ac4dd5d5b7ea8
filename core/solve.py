"""The whole view-dependent model for many views at once (the paper's section 4, with the choices in docs/paper-reproduction.md).

`model_precompute` does everything that does not depend on the view: eq. (1)
and (2), the roll-compensated key shapes, their polar decompositions, and the
factored ARAP system of every part. `ModelSolver.evaluate` then takes an array
of view rotations (thousands for a bake) and returns every part's anchor,
depth, color and shape, in chunks so memory stays bounded.
"""
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from toon25d.file_format.pose_timeline import pose_shares

from .anchors import anchor_depths, anchor_distortions, blend_anchors, estimate_anchors_3d
from .arap_blend import ArapBlend, ArapSystem, arap_blend_precompute, arap_system_precompute
from .comparison_weights import koyama_weights, rademacher_weights, rivers_weights
from .model import Model
from .polar_2x2 import rotation_2x2
from .rotation import matrix_to_euler
from .view_weights import view_weights

WEIGHT_METHODS = ("frobenius", "rivers", "rademacher", "koyama")
ANCHOR_METHODS = ("distorted", "3d", "2d")
SHAPE_METHODS = ("arap", "linear")
VISIBILITY_METHODS = ("cut", "fade")

# A part shows where the key views that draw it hold at least this share of the weight: the
# views that draw it then outweigh the views that hide it (or leave it out).
SHOWN_SHARE = 0.5
# A view halfway between a view that draws a part and one that hides it sums to one half only
# within rounding (a few 1e-16): such a tie shows the part, whichever way the sum rounded.
SHARE_TIE = 1e-12


@dataclass(frozen=True)
class SolveOptions:
    """How to evaluate the model; the defaults are the paper's method.

    Attributes
    ----------
    weights : {"frobenius", "rivers", "rademacher", "koyama"}
        Eq. (3) or one of the schemes the paper compares against.
    anchors : {"distorted", "3d", "2d"}
        Eq. (4), 3D anchors without distortion, or eq. (8).
    shapes : {"arap", "linear"}
        Eq. (5) or linear vertex blending.
    arap_method : {"auto", "dense", "sparse"}
        How the ARAP global step is factored.
    visibility : {"cut", "fade"}
        How colors blend (`blend_colors`): "cut" shows a part where the key views that draw it
        hold at least half the weight, in the blend of those views' colors only, so a part drawn
        opaque is never see-through; "fade" is eq. (7) as written, every color (alpha too)
        blended over every key view, so a hidden part fades through what covers it.
    chunk : int
        Views evaluated together; bounds memory at about
        ``chunk * triangles * 200`` bytes.
    """

    weights: str = "frobenius"
    anchors: str = "distorted"
    shapes: str = "arap"
    arap_method: str = "auto"
    chunk: int = 256
    visibility: str = "cut"

    def __post_init__(self):
        for name, allowed in (("weights", WEIGHT_METHODS), ("anchors", ANCHOR_METHODS),
                              ("shapes", SHAPE_METHODS), ("arap_method", ("auto", "dense", "sparse")),
                              ("visibility", VISIBILITY_METHODS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"SolveOptions: {name} must be one of {', '.join(allowed)}; got {getattr(self, name)!r}")
        if not (isinstance(self.chunk, int) and self.chunk >= 1):
            raise ValueError(f"SolveOptions: chunk must be a positive integer, got {self.chunk!r}")


@dataclass
class PoseSolver:
    """Everything view-independent about one pose.

    Attributes
    ----------
    name : str
    time : float
    key_names : list of str
    key_rotations : (K, 3, 3) array
    key_rolls : (K,) array
        Degrees.
    key_anchors : (K, P, 2) array
    key_colors : (K, P, 4) array
    key_depths : (K, P) array
        NaN where a part gives no per-view depth.
    key_depth_offsets : (K, P) array or None
        Added to the 3D anchor's depth, blended with the view weights (the
        importer's drawn stacking); None for none.
    anchors_3d : (P, 3) array
        Eq. (1).
    distortions : (K, P, 2) array
        Eq. (2).
    blends : list of P ArapBlend
        Roll-compensated key shapes relative to their anchors, decomposed.
    """

    name: str
    time: float
    key_names: list
    key_rotations: np.ndarray
    key_rolls: np.ndarray
    key_anchors: np.ndarray
    key_colors: np.ndarray
    key_depths: np.ndarray
    anchors_3d: np.ndarray
    distortions: np.ndarray
    blends: list
    key_depth_offsets: Optional[np.ndarray] = None


@dataclass
class ViewSolution:
    """The model in N views.

    Attributes
    ----------
    rotations : (N, 3, 3) array
    weights : (N, K) array
        Weights of every key view of every pose, in model order (pose by
        pose); a time between two poses scales each pose's by its share.
    anchors : (N, P, 2) array
    depths : (N, P) array
        Larger is nearer the viewer (drawn on top). Includes depth_bias.
    colors : (N, P, 4) array
        sRGB, straight alpha.
    rolls : (N,) array
        The current view's roll in degrees: the in-plane rotation applied to
        every blended shape.
    local_shapes : list of P (N, n_i, 2) arrays
        Blended shapes relative to their anchors, before the roll.
    turns : (N, P) array
        Each blended shape's rigid turn from the rest shape, radians (the
        mean angle of its ARAP maps, `ArapBlend.turns`). Between two poses it
        blends on the circle (the short way) while the turned-back shapes
        blend linearly. The exporter puts ``roll + turn`` in the node's
        rotation and only ``Rz(-turn) @ local_shapes`` in the morph targets.
    """

    rotations: np.ndarray
    weights: np.ndarray
    anchors: np.ndarray
    depths: np.ndarray
    colors: np.ndarray
    rolls: np.ndarray
    local_shapes: list
    turns: Optional[np.ndarray] = None

    @cached_property
    def shapes(self) -> list[np.ndarray]:
        """Every part's vertices in model units, placed: list of P (N, n_i, 2) arrays."""
        rot = rotation_2x2(np.radians(self.rolls))  # (N, 2, 2)
        return [self.anchors[:, i, None, :] + local @ np.swapaxes(rot, -1, -2)
                for i, local in enumerate(self.local_shapes)]

    @classmethod
    def concat(cls, solutions: Sequence["ViewSolution"]) -> "ViewSolution":
        """The solutions of several sets of views as one, in order (their views stacked).

        Parameters
        ----------
        solutions : sequence of ViewSolution
            At least one, of the same model (the same parts); `turns` is kept only
            when every one has it.

        Returns
        -------
        solution : ViewSolution
            New arrays; the inputs are left as they are.
        """
        if not solutions:
            raise ValueError("ViewSolution.concat: no solutions to join")

        def cat(name):
            return np.concatenate([getattr(s, name) for s in solutions])

        turns = cat("turns") if all(s.turns is not None for s in solutions) else None
        return cls(rotations=cat("rotations"), weights=cat("weights"), anchors=cat("anchors"), depths=cat("depths"),
                   colors=cat("colors"), rolls=cat("rolls"), turns=turns,
                   local_shapes=[np.concatenate([s.local_shapes[i] for s in solutions])
                                 for i in range(len(solutions[0].local_shapes))])

    def take(self, rows: np.ndarray | slice) -> "ViewSolution":
        """Some of the views: `rows` is an index array or a slice (a slice's arrays are views of these).

        Returns
        -------
        solution : ViewSolution
            A new solution; this one is left as it is.
        """
        return type(self)(rotations=self.rotations[rows], weights=self.weights[rows], anchors=self.anchors[rows],
                            depths=self.depths[rows], colors=self.colors[rows], rolls=self.rolls[rows],
                            turns=None if self.turns is None else self.turns[rows],
                            local_shapes=[s[rows] for s in self.local_shapes])


@dataclass
class ModelSolver:
    """A model with its view-independent work done; see `model_precompute`."""

    model: Model
    options: SolveOptions
    poses: list
    rest_shapes: list = field(repr=False)
    systems: list = field(default=None, repr=False)  # per part, the factored ARAP global step

    @property
    def key_names(self) -> list[str]:
        """Names of every key view, pose by pose, in weight-column order."""
        return [name for pose in self.poses for name in pose.key_names]

    @cached_property
    def key_colors(self) -> np.ndarray:
        """Every key view's part colors, pose by pose, in weight-column order: (K_total, P, 4), sRGB,
        straight alpha (0 where the view hides or leaves out the part)."""
        return np.concatenate([pose.key_colors for pose in self.poses])

    def key_shapes(self, part: int) -> np.ndarray:
        """Part `part`'s key shapes of every pose, in weight-column order: (K_total, n, 2), the
        roll-compensated frame of `ViewSolution.local_shapes`."""
        return np.concatenate([pose.blends[part].key_shapes for pose in self.poses])

    def key_turns(self, part: int) -> np.ndarray:
        """Part `part`'s rigid turn in each key shape, in weight-column order: (K_total,) radians."""
        return np.concatenate([pose.blends[part].key_turns for pose in self.poses])

    def pose_shares(self, time: float) -> list[tuple[int, float]]:
        """Which poses a time blends, and how much: list of (pose index, share).

        The file's rule (`toon25d.file_format.pose_timeline.pose_shares`), so the solver and
        every player read a time alike.
        """
        m = self.model
        return pose_shares(float(time), [p.time for p in self.poses], m.loop, m.duration)

    def evaluate(self, R: ArrayLike, time: float = 0.0) -> ViewSolution:
        """Evaluate the model in many views.

        Parameters
        ----------
        R : (N, 3, 3) or (3, 3) array
            View rotations, model to camera.
        time : float
            For posed models; ignored otherwise.

        Returns
        -------
        solution : ViewSolution
        """
        R = self._check_rotations(R)
        chunks = [sol for _, sol in self.iter_evaluate(R, time)]
        if len(chunks) == 1:
            return chunks[0]
        return ViewSolution.concat(chunks)

    def iter_evaluate(self, R: ArrayLike, time: float = 0.0) -> Iterator[tuple[int, ViewSolution]]:
        """Evaluate the model chunk by chunk, for consumers that stream (the bake).

        A full three-axis grid of a large model is over a gigabyte of shapes;
        streaming keeps memory at one chunk (`SolveOptions.chunk` views).

        Parameters
        ----------
        R : (N, 3, 3) array
        time : float

        Yields
        ------
        start : int
            Index of the chunk's first view in `R`.
        solution : ViewSolution
            For views ``start : start + len(solution.rotations)``.
        """
        R = self._check_rotations(R)
        shares = self.pose_shares(time)
        for start in range(0, len(R), self.options.chunk):
            yield start, self._evaluate_chunk(R[start:start + self.options.chunk], shares)

    @staticmethod
    def _check_rotations(R):
        R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
        if not np.all(np.isfinite(R)):
            raise ValueError("evaluate: rotations must be finite")
        return R

    def _evaluate_chunk(self, R, shares):
        N = len(R)
        P = len(self.rest_shapes)
        K_total = sum(len(p.key_names) for p in self.poses)
        weights = np.zeros((N, K_total))
        anchors = np.zeros((N, P, 2))
        depths = np.zeros((N, P))
        turns = np.zeros((N, P))
        turn_cos, turn_sin = np.zeros((N, P)), np.zeros((N, P))
        blending = sum(1 for _, share in shares if share != 0.0) > 1  # at a pose's own time: no blend
        local = [np.zeros((N,) + rest.shape) if len(shares) > 1 else None for rest in self.rest_shapes]
        offsets = np.cumsum([0] + [len(p.key_names) for p in self.poses])
        for k, share in shares:
            if share == 0.0:
                continue
            pose = self.poses[k]
            w = self._weights(R, pose)
            weights[:, offsets[k]:offsets[k + 1]] += share * w
            anchors += share * blend_anchors(R, w, pose.anchors_3d, pose.distortions, pose.key_rotations,
                                             pose.key_anchors, method=self.options.anchors)
            # Per-view depths where a part gives them, else the 3D anchor's depth.
            given = ~np.isnan(pose.key_depths[0])
            d = anchor_depths(R, pose.anchors_3d)
            if pose.key_depth_offsets is not None:
                d = stacked_depths(d, w, pose.key_rotations, pose.anchors_3d, pose.key_depth_offsets)
            if given.any():
                d[:, given] = w @ pose.key_depths[:, given]
            depths += share * d
            for i, blend in enumerate(pose.blends):
                shape = blend.solve(w) if self.options.shapes == "arap" else blend.solve_linear(w)
                turn = blend.turns(w)
                if not blending:
                    local[i] = shape  # one pose: no blend, no copy
                    turns[:, i] = turn
                else:
                    # Between poses the rigid turn blends on the circle and the rest linearly: a part
                    # that swings between two poses follows the arc (as every player's rotation does).
                    local[i] += share * (shape @ np.swapaxes(rotation_2x2(-turn), -1, -2))
                    turn_cos[:, i] += share * np.cos(turn)
                    turn_sin[:, i] += share * np.sin(turn)
        if blending:
            turns = np.arctan2(turn_sin, turn_cos)
            for i in range(P):
                local[i] = local[i] @ np.swapaxes(rotation_2x2(turns[:, i]), -1, -2)
        depths += np.array([p.depth_bias for p in self.model.parts])[None]
        # Over every pose's key views at once: between two poses a part shows where the views
        # that draw it, in both poses together, hold half the weight.
        colors = blend_colors(weights, self.key_colors, self.options.visibility)
        _, _, rolls = matrix_to_euler(R)
        return ViewSolution(rotations=R, weights=weights, anchors=anchors, depths=depths, colors=colors,
                            rolls=np.atleast_1d(rolls), local_shapes=local, turns=turns)

    def _weights(self, R, pose):
        method = self.options.weights
        if method == "frobenius":
            return view_weights(R, pose.key_rotations, self.model.alpha)
        if method == "rivers":
            return rivers_weights(R, pose.key_rotations)
        if method == "rademacher":
            return rademacher_weights(R, pose.key_rotations)
        return koyama_weights(R, pose.key_rotations, self.model.alpha)


def blend_colors(weights: ArrayLike, key_colors: ArrayLike, visibility: str = "cut") -> np.ndarray:
    """Every part's color in many views from the key views' colors (eq. (7), or its cut form).

    With ``"cut"`` a key view *draws* a part where its alpha there is over 0 (a view that hides
    the part, or leaves it out, has alpha 0). The part shows where the views that draw it hold at
    least `SHOWN_SHARE` of the weight, in the weight-normalized blend of their colors only; it is
    hidden (alpha 0) elsewhere. So a part drawn opaque has alpha exactly 1 wherever it shows, a
    translucent one its drawn alpha, and at a key view the color is that view's. The RGB of a
    hidden part is still the drawing views' blend (so a player blending a hidden and a shown cell
    does not shift its hue), or, where no weighted view draws it, eq. (7)'s.

    Parameters
    ----------
    weights : (N, K) array
        Convex view weights (rows sum to 1).
    key_colors : (K, P, 4) array
        sRGB, straight alpha, per key view and part.
    visibility : {"cut", "fade"}
        ``"fade"``: eq. (7) as written, every channel blended linearly over every key view.

    Returns
    -------
    colors : (N, P, 4) array
        sRGB, straight alpha, in 0..1.
    """
    weights = np.asarray(weights, dtype=float)
    key_colors = np.asarray(key_colors, dtype=float)
    if visibility not in VISIBILITY_METHODS:
        raise ValueError(f"blend_colors: visibility must be one of {', '.join(VISIBILITY_METHODS)}; got {visibility!r}")
    K, P = key_colors.shape[:2]
    N = len(weights)
    faded = (weights @ key_colors.reshape(K, -1)).reshape(N, P, 4)
    if visibility == "fade":
        colors = faded
    else:
        alpha = key_colors[..., 3]
        drawn = alpha > 0.0  # (K, P)
        share = weights @ drawn.astype(float)  # (N, P): the weight of the views that draw each part
        drawn_sum = (weights @ (key_colors * drawn[..., None]).reshape(K, -1)).reshape(N, P, 4)
        anywhere = share > 0.0
        colors = np.where(anywhere[..., None], drawn_sum / np.where(anywhere, share, 1.0)[..., None], faded)
        # The normalized alpha lies between the drawing views' alphas; held there exactly, so that a
        # part drawn at one alpha (1 for opaque) has exactly that alpha, not 1 - 1e-16.
        lowest = np.where(drawn, alpha, np.inf).min(axis=0)
        highest = np.where(drawn, alpha, -np.inf).max(axis=0)
        held = np.clip(colors[..., 3], np.minimum(lowest, highest), highest)  # parts drawn nowhere: any, hidden below
        colors[..., 3] = np.where((share >= SHOWN_SHARE - SHARE_TIE) & anywhere, held, 0.0)
    # Convex weights keep colors in 0..1 but for rounding (~2e-16): clip it away.
    return np.clip(colors, 0.0, 1.0)


def _unroll(points, center, roll_degrees):
    """Rotate points by -roll about center, returning them relative to center."""
    rot = rotation_2x2(np.radians(-roll_degrees))
    return (points - center) @ rot.T


def model_precompute(model: Model, options: Optional[SolveOptions] = None,
                     systems: Optional[Sequence[Optional[ArapSystem]]] = None,
                     blends: Optional[Sequence[Sequence[Optional[ArapBlend]]]] = None) -> ModelSolver:
    """Do all view-independent work of the method for a model.

    Parameters
    ----------
    model : Model
    options : SolveOptions, optional
    systems : list of ArapSystem or None, optional
        Per part, an already factored system of the same rest shape (as
        `ModelSolver.systems` holds), or None to factor it here. An editor
        re-solving after an edit passes the systems of the parts whose base
        view did not change: factoring is most of this function's time.
    blends : list (per pose) of lists (per part) of ArapBlend or None, optional
        Already decomposed key shapes of parts whose key drawings (in that
        pose) and system did not change; the rest is done here.

    Returns
    -------
    solver : ModelSolver
    """
    options = SolveOptions() if options is None else options
    base = model.base_key_view
    # Rest shapes: the base view's drawing, roll-compensated, relative to its anchor.
    rest_shapes = [_unroll(part.vertices, base.anchors[i], base.roll) for i, part in enumerate(model.parts)]
    given = [None] * len(model.parts) if systems is None else list(systems)
    systems = [given[i] if given[i] is not None else arap_system_precompute(rest, part.triangles,
                                                                          method=options.arap_method)
               for i, (rest, part) in enumerate(zip(rest_shapes, model.parts))]
    poses = []
    for pose in model.poses:
        views = pose.views
        key_rotations = np.stack([v.rotation for v in views])
        key_anchors = np.stack([v.anchors for v in views])
        anchors_3d = estimate_anchors_3d(key_rotations, key_anchors)
        pose_blends = []
        given_blends = blends[len(poses)] if blends is not None else [None] * len(model.parts)
        for i, _part in enumerate(model.parts):
            if given_blends[i] is not None:
                pose_blends.append(given_blends[i])
                continue
            key_local = np.stack([_unroll(v.shapes[i], v.anchors[i], v.roll) for v in views])
            # A key shape with every triangle clockwise was validated as drawn mirrored (entry "mirrored").
            pose_blends.append(arap_blend_precompute(systems[i], key_local, turn_over=True))
        poses.append(PoseSolver(
            name=pose.name, time=pose.time, key_names=[v.name for v in views],
            key_rotations=key_rotations, key_rolls=np.array([v.roll for v in views]),
            key_anchors=key_anchors, key_colors=np.stack([v.colors for v in views]),
            key_depths=np.stack([v.depths for v in views]), anchors_3d=anchors_3d,
            key_depth_offsets=_depth_offsets(views),
            distortions=anchor_distortions(key_rotations, key_anchors, anchors_3d), blends=pose_blends))
    return ModelSolver(model=model, options=options, poses=poses, rest_shapes=rest_shapes, systems=systems)


def _depth_offsets(views):
    """(K, P) per-view depth offsets, or None where no view has any (the solver then does no sum)."""
    offsets = [v.depth_offsets for v in views]
    if all(o is None or not np.any(o) for o in offsets):
        return None
    P = len(views[0].shapes)
    return np.stack([np.zeros(P) if o is None else o for o in offsets])


def stacked_depths(anchor_depth: np.ndarray, weights: np.ndarray, key_rotations: np.ndarray, anchors_3d: np.ndarray,
                   key_offsets: np.ndarray) -> np.ndarray:
    """Depths of a model with per-view depth offsets (the importer's stacking as drawn).

    Near a key view the stacking is that view's: the key views' depths (anchor
    depth plus offset) blended with the weights, which snap to the nearest key
    view, so a part drawn on another stays on it as the view turns. Far from
    every key view (where the weighted key directions cancel: the top of a
    character drawn from the sides) the 3D anchors' depth at the view, plus the
    blended offsets. Between, a mix by ``lam = 1 - |sum_j w_j d_j|^2`` (``d_j``
    key view j's viewing direction): 0 at a key view, 1/2 half way between two
    views 90 degrees apart, 1 where the directions cancel.

    Parameters
    ----------
    anchor_depth : (N, P) array
        `anchor_depths` at the views.
    weights : (N, K) array
    key_rotations : (K, 3, 3) array
    anchors_3d : (P, 3) array
    key_offsets : (K, P) array

    Returns
    -------
    depths : (N, P) array
    """
    key_depths = anchor_depths(key_rotations, anchors_3d) + key_offsets  # (K, P)
    blended = weights @ key_depths
    direction = weights @ key_rotations[:, 2, :]  # (N, 3)
    lam = np.clip(1.0 - np.einsum("nk,nk->n", direction, direction), 0.0, 1.0)[:, None]
    residual = anchor_depth - weights @ anchor_depths(key_rotations, anchors_3d)
    return blended + lam * residual
