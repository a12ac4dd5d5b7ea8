"""As-rigid-as-possible n-way shape blending, eq. (5), factored once per part.

Design notes
------------
* Local step (Kaji's map, Baxter's n-way blend): each key triangle's map from
  the rest triangle is split as ``M_fj = R(theta_fj) S_fj``; a view blends
  ``A_f = R(sum_j w_j theta_fj) expm(sum_j w_j logm S_fj)``. The angles are
  unwrapped over the mesh once, at precompute; the blends are two matrix
  products ``(N, K) @ (K, F)``.
* Parts that turn over: a key shape may be the part turned over (every
  triangle clockwise, as a flat part seen from behind), when the caller says
  so (``turn_over``). Its maps are split as ``M = R(theta) S diag(-1, 1)``
  (`signed_polar_2x2`: the reflection x -> -x about the model's vertical
  axis, then the usual map), and a view's maps get the factor
  ``diag(sum_j w_j side_j, 1)``: the part's width in the rest frame goes
  linearly from 1 through 0 (edge-on) to -1, as a flat part turning about
  the vertical axis does, while the angle and stretch blend as before. A
  pose with no turned-over key skips the factor, so its results are the
  same bits as without this.
* Global step: ``P = argmin sum_f area_f ||J_f(P) - A_f||_F^2``. The normal
  matrix ``L = G^T W G`` depends only on the rest mesh. With one vertex per
  connected piece pinned it is SPD: we factor it once (dense Cholesky below
  `DENSE_LIMIT` vertices, sparse LU above) and solve all views' right-hand
  sides in one call. Each piece is then moved so that its vertex mean is the
  weighted mean of the key shapes' means: at a key view that returns the key
  shape exactly, since its maps are then reproduced with zero energy.
* Timings: see benchmarks/bench_solve.py and the figures at its top.
"""
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
from numpy.typing import ArrayLike
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from .mesh_geometry import triangle_gradient_operator, vertex_components
from .polar_2x2 import signed_polar_2x2, sym_exp_2x2_planes, sym_log_2x2
from .unwrap_angles import unwrap_triangle_angles

# Above this many free vertices the dense factor (n^2 doubles) gives way to sparse LU.
DENSE_LIMIT = 3000


@dataclass
class ArapSystem:
    """The factored global step of one rest mesh (shared by every pose of a part).

    Attributes
    ----------
    rest : (n, 2) array
    triangles : (F, 3) int array
    gradient : (2F, n) sparse matrix
        Row 2f+c gives column c of J_f(P) = [p1-p0, p2-p0] E_f^-1 from P.
    weighted_gradient_t : (n, 2F) sparse matrix
        ``G^T W``, W the triangle areas.
    labels : (n,) int array
        Connected piece of each vertex.
    pinned : (C,) int array
        First vertex of each piece, held at 0 in the solve.
    free : (m,) int array
    factor : callable
        Solves ``L_free X = B`` for B of shape (m, k).
    """

    rest: np.ndarray
    triangles: np.ndarray
    gradient: object
    weighted_gradient_t: object
    labels: np.ndarray
    pinned: np.ndarray
    free: np.ndarray
    factor: Callable[[np.ndarray], np.ndarray]
    method: str

    @property
    def n_pieces(self) -> int:
        return len(self.pinned)

    def solve(self, rhs_maps: np.ndarray, piece_means: np.ndarray) -> np.ndarray:
        """Vertices whose triangle maps best fit the target maps (least squares, area weighted).

        Parameters
        ----------
        rhs_maps : (F, 2, 2, N) array
            Target maps in solve layout: ``rhs_maps[f, c, r, n] = A_f[r, c]`` of view n.
        piece_means : (N, C, 2) array
            Wanted vertex mean of each connected piece.

        Returns
        -------
        P : (N, n, 2) array
        """
        F, _, _, N = rhs_maps.shape
        n = len(self.rest)
        rhs = self.weighted_gradient_t @ rhs_maps.reshape(2 * F, 2 * N)
        X = np.zeros((n, 2 * N))
        X[self.free] = self.factor(rhs[self.free])
        P = X.reshape(n, 2, N).transpose(2, 0, 1)
        # Move each piece so its vertex mean is the target.
        counts = np.bincount(self.labels, minlength=self.n_pieces).astype(float)
        if self.n_pieces == 1:
            shift = piece_means - P.mean(axis=1, keepdims=True)
        else:
            sums = np.stack([P[:, self.labels == c].sum(axis=1) for c in range(self.n_pieces)], axis=1)
            shift = piece_means - sums / counts[None, :, None]
        return P + shift[:, self.labels]


def arap_system_precompute(rest: ArrayLike, triangles: ArrayLike, method: str = "auto") -> ArapSystem:
    """Factor the global step of eq. (5) for one rest mesh.

    Parameters
    ----------
    rest : (n, 2) array
        Rest vertices (counter-clockwise triangles).
    triangles : (F, 3) int array
    method : {"auto", "dense", "sparse"}
        Dense Cholesky or sparse LU; "auto" picks by size (`DENSE_LIMIT`).

    Returns
    -------
    system : ArapSystem
    """
    rest = np.asarray(rest, dtype=float)
    triangles = np.asarray(triangles)
    n = len(rest)
    G, area = triangle_gradient_operator(rest, triangles)
    W = scipy.sparse.diags(np.repeat(area, 2))
    GtW = (G.T @ W).tocsr()
    L = (GtW @ G).tocsc()

    labels, count = vertex_components(n, triangles)
    pinned = np.array([np.flatnonzero(labels == c)[0] for c in range(count)])
    free = np.setdiff1d(np.arange(n), pinned)
    L_free = L[free][:, free]
    if method == "auto":
        method = "dense" if len(free) <= DENSE_LIMIT else "sparse"
    if method == "dense":
        # The explicit inverse turns every solve into one GEMM, ~3x faster
        # than two triangular solves for the bake's thousands of columns; L is
        # SPD and well conditioned (a pinned mesh Laplacian), so nothing is lost.
        cho = scipy.linalg.cho_factor(L_free.toarray(), lower=True, check_finite=False)
        L_inv = scipy.linalg.cho_solve(cho, np.eye(len(free)), check_finite=False)

        def factor(b):
            return L_inv @ b
    elif method == "sparse":
        lu = scipy.sparse.linalg.splu(L_free.tocsc())
        factor = lu.solve
    else:
        raise ValueError(f"arap_system_precompute: method must be 'auto', 'dense' or 'sparse', got {method!r}")
    return ArapSystem(rest=rest, triangles=triangles, gradient=G, weighted_gradient_t=GtW,
                      labels=labels, pinned=pinned, free=free, factor=factor, method=method)


@dataclass
class ArapBlend:
    """Key shapes of one part in one pose, ready to blend for any weights.

    Attributes
    ----------
    system : ArapSystem
    key_shapes : (K, n, 2) array
    theta : (K, F) array
        Unwrapped rotation angle of each key triangle's map.
    log_stretch : (K, F, 3) array
        logm of each key triangle's stretch, as (L00, L01, L11).
    piece_means : (K, C, 2) array
        Vertex mean of each connected piece in each key shape.
    key_turns : (K,) array
        Each key shape's rigid turn from the rest shape, radians: the
        area-weighted mean of its unwrapped triangle angles. A view's turn,
        ``weights @ key_turns``, is the mean angle of its blended maps (`turns`).
    key_sides : (K,) array
        1.0 for a key shape as drawn, -1.0 for one turned over (every
        triangle clockwise). A view's side, ``weights @ key_sides``, scales
        the rest frame's x before the stretch: 0 is edge-on.
    """

    system: ArapSystem
    key_shapes: np.ndarray
    theta: np.ndarray
    log_stretch: np.ndarray
    piece_means: np.ndarray
    key_turns: np.ndarray
    key_sides: Optional[np.ndarray] = None

    @property
    def turns_over(self) -> bool:
        """Whether some key shape is the part turned over."""
        return self.key_sides is not None and bool(np.any(self.key_sides < 0))

    def sides(self, weights: ArrayLike) -> np.ndarray:
        """The signed width factor of every view: (N, K) weights -> (N,); 1 as drawn, 0 edge-on, -1 turned over."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        if self.key_sides is None:
            return np.ones(len(weights))
        return weights @ self.key_sides

    def turns(self, weights: ArrayLike) -> np.ndarray:
        """The rigid turn of the blended shape for every view: (N, K) weights -> (N,) radians.

        The local step blends each triangle's angle linearly in the weights, so
        the area-weighted mean angle of a view's maps is exactly this. Unlike a
        Procrustes fit of the solved shape it has no 180-degree ambiguity and
        follows the unwrapped angles past a half turn (a tail curling 290
        degrees between two key views).
        """
        return np.atleast_2d(np.asarray(weights, dtype=float)) @ self.key_turns

    def blend_maps(self, weights: np.ndarray) -> np.ndarray:
        """The local step: A_f for every view, in the global step's layout.

        Parameters
        ----------
        weights : (N, K) array

        Returns
        -------
        maps : (F, 2, 2, N) array
            ``maps[f, c, r, n] = A_f[r, c]`` of view n, with
            ``A_f = R(sum_j w_j theta_fj) expm(sum_j w_j logm S_fj)``, times
            ``diag(sum_j w_j side_j, 1)`` where a key is turned over.
        """
        K, F = self.theta.shape
        N = len(weights)
        # (F, K) @ (K, N): everything below is in (F, N) layout, contiguous.
        angle = self.theta.T @ weights.T
        log_s = self.log_stretch.transpose(2, 1, 0).reshape(3 * F, K) @ weights.T
        s00, s01, s11 = sym_exp_2x2_planes(log_s[:F], log_s[F:2 * F], log_s[2 * F:])
        co, si = np.cos(angle), np.sin(angle)
        maps = np.empty((F, 2, 2, N))
        # A = R(angle) @ S, written out: rows r, columns c; each a contiguous (F, N) block.
        np.subtract(co * s00, si * s01, out=maps[:, 0, 0])
        np.add(si * s00, co * s01, out=maps[:, 0, 1])
        np.subtract(co * s01, si * s11, out=maps[:, 1, 0])
        np.add(si * s01, co * s11, out=maps[:, 1, 1])
        if self.turns_over:
            # A diag(side, 1): column 0 of every map (maps[:, 0] in this layout) times the view's side.
            maps[:, 0] *= (weights @ self.key_sides)[None, None, :]
        return maps

    def solve(self, weights: ArrayLike) -> np.ndarray:
        """Blended shapes for every view.

        Parameters
        ----------
        weights : (N, K) array
            View weights, rows summing to 1.

        Returns
        -------
        P : (N, n, 2) array
        """
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        means = np.einsum("nk,kcd->ncd", weights, self.piece_means)
        return self.system.solve(self.blend_maps(weights), means)

    def solve_linear(self, weights: ArrayLike) -> np.ndarray:
        """Linear vertex blending, ``sum_j w_j P_j`` (Rivers et al., Live2D): (N, K) -> (N, n, 2)."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        return np.einsum("nk,kvd->nvd", weights, self.key_shapes)


def arap_blend_precompute(system: ArapSystem, key_shapes: ArrayLike, turn_over: bool = False) -> ArapBlend:
    """Polar-decompose every key triangle's map from the rest shape.

    Parameters
    ----------
    system : ArapSystem
        From `arap_system_precompute` on the rest shape.
    key_shapes : (K, n, 2) array
        The key shapes, in the same frame as the rest shape. One of them may
        be the rest shape itself: it contributes theta = 0 and log S = 0.
    turn_over : bool
        Take a key shape whose every triangle is clockwise as the part turned
        over (a drawing flipped left-right, see the design notes) instead of
        refusing it. A key with some triangles clockwise and some not is
        refused either way.

    Returns
    -------
    blend : ArapBlend

    Raises
    ------
    ValueError
        If a key triangle is flipped or degenerate (det M <= 0), unless
        `turn_over` and every triangle of that key has det M < 0.
    """
    key_shapes = np.asarray(key_shapes, dtype=float)
    tri = system.triangles
    rest = system.rest
    E = np.stack([rest[tri[:, 1]] - rest[tri[:, 0]], rest[tri[:, 2]] - rest[tri[:, 0]]], axis=-1)
    Q = np.stack([key_shapes[:, tri[:, 1]] - key_shapes[:, tri[:, 0]],
                  key_shapes[:, tri[:, 2]] - key_shapes[:, tri[:, 0]]], axis=-1)  # (K, F, 2, 2)
    M = Q @ np.linalg.inv(E)[None]
    det = np.linalg.det(M)
    over = np.all(det < 0, axis=1) if turn_over else np.zeros(len(key_shapes), dtype=bool)
    wrong = np.where(over[:, None], det >= 0, det <= 0)
    if np.any(wrong):
        j, f = np.argwhere(wrong)[0]
        raise ValueError(f"arap_blend_precompute: triangle {f} is flipped in key shape {j} (det {det[j, f]:.3g})")
    theta, S, _ = signed_polar_2x2(M)
    theta = unwrap_triangle_angles(theta, tri)
    log_stretch = sym_log_2x2(S)
    C = system.n_pieces
    piece_means = np.stack([key_shapes[:, system.labels == c].mean(axis=1) for c in range(C)], axis=1)
    area = 0.5 * np.abs(np.linalg.det(E))
    key_turns = theta @ area / area.sum() if area.sum() > 0 else np.zeros(len(key_shapes))
    return ArapBlend(system=system, key_shapes=key_shapes, theta=theta, log_stretch=log_stretch,
                     piece_means=piece_means, key_turns=key_turns, key_sides=np.where(over, -1.0, 1.0))
