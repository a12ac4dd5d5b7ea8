"""morph_basis: a part's morph targets and every cell's weights (DESIGN section 6).

Design notes
------------
* Key targets: one per key view (of every pose): the key shape minus the rest
  shape, both roll-compensated and relative to the anchor (the frame of
  `ViewSolution.local_shapes`). The exact shape of a cell is generally *not*
  a linear combination of them (eq. 5 blends rotations and log-stretches, not
  vertices), so:
* Key coefficients: least squares of the cell's shape delta in the key basis,
  through a truncated pseudo-inverse of the (K, 2n) target matrix (singular
  values under `key_rcond` of the largest are dropped: targets that are zero
  or repeat another, e.g. a part unchanged in several views, get no weight
  instead of +-1e12 weights that cancel).
* Correctives: principal components of the remainder E (cells x 2n) over all
  cells of all poses, added one by one until every vertex of every cell is
  within `tolerance` (a fraction of the model height) or `max_correctives` are
  in. E is orthogonal to the key span, so the corrective weights (E projected
  on each component) are also the least-squares ones. Each corrective is
  scaled so that its weights span [-1, 1] (engines and DCC tools clamp or
  slide morph weights in that range).
* PCA: an eigen-decomposition of the Gram matrix of E's smaller side when
  that is cheap, else a seeded randomized range finder (deterministic).
* Memory: E is kept in float32 for the whole grid, 8 bytes per cell and
  vertex (the full 24,624-cell grid of a 4,300-vertex model: 0.86 GB).
"""
from dataclasses import dataclass

import numpy as np
import scipy.linalg

# Above this many multiply-adds the exact Gram matrix gives way to a randomized range finder.
GRAM_LIMIT = 4e9


@dataclass(frozen=True)
class MorphBasisOptions:
    """How to build a part's morph basis.

    Attributes
    ----------
    tolerance : float
        Target for every vertex at every cell, as a fraction of the model's
        base-view height (DESIGN 6 and 9: 0.1%).
    max_correctives : int
        Cap on corrective targets per part.
    key_rcond : float
        Relative singular-value cutoff of the key-target least squares.
    power_iterations, oversample, seed : int
        The randomized range finder, used only for large parts on large grids.
    """

    tolerance: float = 1e-3
    max_correctives: int = 8
    key_rcond: float = 1e-4
    power_iterations: int = 4
    oversample: int = 8
    seed: int = 0

    def __post_init__(self):
        if not (isinstance(self.tolerance, (int, float)) and np.isfinite(self.tolerance) and self.tolerance > 0):
            raise ValueError(f"morph_basis: tolerance must be a positive fraction of the model height, got {self.tolerance!r}")
        if isinstance(self.max_correctives, bool) or not isinstance(self.max_correctives, int) or self.max_correctives < 0:
            raise ValueError(f"morph_basis: max_correctives must be a non-negative integer, got {self.max_correctives!r}")


@dataclass
class PartBasis:
    """The fitted basis of one part.

    Attributes
    ----------
    key_targets : (K, n, 2) array
        Model units.
    correctives : (M, n, 2) array
        Model units, scaled so that `weights` of each lie in [-1, 1].
    weights : (N, K + M) array
        Every cell's coefficients (cells of all poses, stacked pose by pose).
    key_only_max : float
        Largest vertex error over all cells with the key targets alone (model units).
    max_error : float
        Largest vertex error with the correctives (model units, float64 basis).
    met : bool
        Whether `max_error` is within the tolerance.
    """

    key_targets: np.ndarray
    correctives: np.ndarray
    weights: np.ndarray
    key_only_max: float
    max_error: float
    met: bool
    key_projector: np.ndarray
    corrective_projector: np.ndarray

    @property
    def targets(self):
        return np.concatenate([self.key_targets, self.correctives])

    def coefficients(self, deltas):
        """Weights of arbitrary shape deltas (N, n, 2) in this basis: (N, K + M)."""
        d = np.asarray(deltas, dtype=float).reshape(len(deltas), -1)
        key = d @ self.key_projector
        residual = d - key @ self.key_targets.reshape(len(self.key_targets), -1)
        return np.concatenate([key, residual @ self.corrective_projector], axis=1)


class PartBasisFit:
    """Collects a part's exact shapes chunk by chunk, then fits the basis.

    Parameters
    ----------
    rest : (n, 2) array
    key_targets : (K, n, 2) array
    cells : int
        Total number of cells that will be added (all poses).
    tolerance : float
        Absolute, in model units.
    options : MorphBasisOptions
    """

    def __init__(self, rest, key_targets, cells, tolerance, options):
        self.rest = np.asarray(rest, dtype=float)
        self.key_targets = np.asarray(key_targets, dtype=float)
        self.tolerance = float(tolerance)
        self.options = options
        K, n = self.key_targets.shape[:2]
        T = self.key_targets.reshape(K, 2 * n)
        U, s, Vt = np.linalg.svd(T, full_matrices=False)
        floor = max(options.key_rcond * (s[0] if len(s) else 0.0), 1e-12 * max(self.tolerance, 1e-300))
        keep = s > floor
        # C = D @ projector, projector = V S^-1 U^T restricted to the kept singular values.
        self.key_projector = (Vt[keep].T / s[keep]) @ U[:, keep].T  # (2n, K)
        self.T = T
        self.key_weights = np.zeros((cells, K))
        self.residual = np.zeros((cells, 2 * n), dtype=np.float32)
        self.filled = 0

    def add(self, row, local_shapes):
        """Exact shapes of cells `row` .. `row + len(local_shapes)` (N, n, 2), relative to the anchor."""
        N = len(local_shapes)
        D = (np.asarray(local_shapes, dtype=float) - self.rest[None]).reshape(N, -1)
        C = D @ self.key_projector
        self.key_weights[row:row + N] = C
        self.residual[row:row + N] = D - C @ self.T
        self.filled += N

    def finish(self):
        """Fit the correctives and return the `PartBasis`."""
        if self.filled != len(self.residual):
            raise RuntimeError(f"morph_basis: {self.filled} of {len(self.residual)} cells were added")
        E = self.residual
        N, dim = E.shape
        n = dim // 2
        K = len(self.key_targets)
        key_only = _max_vertex_error(E)
        cap = min(self.options.max_correctives, dim, N)
        components = np.zeros((dim, 0))
        error = key_only
        if key_only > self.tolerance and cap > 0:
            U = _principal_directions(E, cap, self.options)
            Q = E @ U.astype(np.float32)  # (N, cap)
            R = E.copy()
            used = 0
            for m in range(U.shape[1]):
                R -= np.outer(Q[:, m], U[:, m].astype(np.float32))
                used = m + 1
                error = _max_vertex_error(R)
                if error <= self.tolerance:
                    break
            components = U[:, :used]
            del R
        M = components.shape[1]
        projections = (E @ components.astype(np.float32)).astype(float) if M else np.zeros((N, 0))
        scale = np.abs(projections).max(axis=0) if M else np.zeros(0)
        scale = np.where(scale > 0, scale, 1.0)
        correctives = (components * scale[None]).T.reshape(M, n, 2)
        weights = np.concatenate([self.key_weights, projections / scale[None]], axis=1)
        return PartBasis(
            key_targets=self.key_targets, correctives=correctives, weights=weights,
            key_only_max=float(key_only), max_error=float(error), met=bool(error <= self.tolerance),
            key_projector=self.key_projector, corrective_projector=components / scale[None])


def _max_vertex_error(E):
    """Largest per-vertex distance in a (N, 2n) array of 2D displacements (0 when empty)."""
    if E.size == 0:
        return 0.0
    out = 0.0
    for s in range(0, len(E), 4096):
        block = E[s:s + 4096].reshape(-1, E.shape[1] // 2, 2)
        # float32 is plenty to find the largest (relative rounding 1e-7 of the error itself).
        out = max(out, float(np.sqrt(np.einsum("cvk,cvk->cv", block, block).max())))
    return out


def _top_eigh(G, k):
    """The k largest eigenpairs of a symmetric matrix."""
    m = len(G)
    return scipy.linalg.eigh(G, subset_by_index=[max(0, m - k), m - 1], driver="evx", check_finite=False)


def _leading(eigenvalues, k):
    """Indices of the k largest eigenvalues, leaving out those that are rounding noise."""
    order = np.argsort(eigenvalues)[::-1][:k]
    top = eigenvalues[order[0]] if len(order) else 0.0
    # Float32 residuals: eigenvalues under 1e-10 of the largest are noise, not shape.
    return order[eigenvalues[order] > max(top, 0.0) * 1e-10]


def _principal_directions(E, k, options):
    """The k leading right singular vectors of E (N, d), as columns of a (d, k) float64 array."""
    N, d = E.shape
    small, large = min(N, d), max(N, d)
    if float(small) * small * large <= GRAM_LIMIT:
        # Only the k leading eigenpairs (LAPACK syevx): 0.04 s instead of 0.11 s for 684 x 684.
        if d <= N:
            G = (E.T @ E).astype(float)
            vals, vecs = _top_eigh(G, k)
            order = _leading(vals, k)
            U = vecs[:, order]
        else:
            G = (E @ E.T).astype(float)
            vals, vecs = _top_eigh(G, k)
            order = _leading(vals, k)
            U = E.T.astype(float) @ vecs[:, order]
            U /= np.maximum(np.linalg.norm(U, axis=0, keepdims=True), 1e-300)
    else:
        rng = np.random.default_rng(options.seed)
        width = min(k + options.oversample, d)
        Y = E.T @ (E @ rng.standard_normal((d, width)).astype(np.float32))  # (d, width)
        basis, _ = np.linalg.qr(Y.astype(float))
        for _ in range(options.power_iterations):
            Y = E.T @ (E @ basis.astype(np.float32))
            basis, _ = np.linalg.qr(Y.astype(float))
        small_b = (E @ basis.astype(np.float32)).astype(float)  # (N, width)
        _, sv, vt = np.linalg.svd(small_b, full_matrices=False)
        U = basis @ vt[_leading(sv ** 2, k)].T
    # A deterministic sign: the largest entry of each direction is positive.
    signs = np.sign(U[np.argmax(np.abs(U), axis=0), np.arange(U.shape[1])])
    return U * np.where(signs == 0, 1.0, signs)[None]
