"""morph_basis: a part's morph targets and every cell's weights, all in [0, 1].

Design notes
------------
* Frame: the bake removes each cell's rigid turn first (the node's rotation
  carries it), so a cell's shape here is ``Rz(-turn) @ local_shape`` relative
  to the anchor, and key target j is key shape j turned back by its own turn,
  minus the rest shape.
* Key weights: eq. 3's view weights ``w_j`` themselves, given by the bake for
  every cell. They lie in [0, 1] and sum to one, a key view shows its own
  target at weight 1, and an artist reads a slider in Blender as "this much
  of the side view". (The first exporter took the least-squares coefficients
  of the shape in the key basis: they fit better without correctives but ran
  from -9.2 to 31.1 on the samples, and Blender clamps them to its slider
  range; measured in the closing note of the change.)
* Correctives: principal components of the remainder E (cells x 2n) of all
  cells of all poses, added one by one until every vertex of every cell is
  within `tolerance` (a fraction of the model height) or `max_correctives` are
  in. Their weights (E projected on each component) are the least-squares
  ones. Each is then scaled and offset so that its weights span exactly
  [0, 1] over the cells (0 included: a key view, whose remainder is 0, then
  sits inside the range): ``c U = a U + c' (b - a) U`` with ``c' = (c - a) /
  (b - a)``, and the rest shape absorbs ``sum_m a_m U_m`` (the mesh's
  POSITION is ``rest + rest_offset``).
* PCA: an eigen-decomposition of the Gram matrix of E's smaller side when
  that side is small, else a seeded randomized range finder with power
  iterations (deterministic; see `EXACT_SIDE`).
* Memory: E is kept in float32 for the whole grid, 8 bytes per cell and
  vertex (the full 24,624-cell grid of a 4,300-vertex model: 0.86 GB).
"""
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

# The exact Gram eigen-decomposition is used when E's smaller side is at most EXACT_SIDE (and the
# Gram product under GRAM_LIMIT multiply-adds); otherwise a seeded randomized range finder, which
# needs only the few leading directions: on the parade's default grid (21 parts with correctives,
# sides of 684 cells and up to 440 coordinates) 0.07 s against 0.31 s for the Gram path, with the
# same 32 correctives and the same 0.0818% largest error.
EXACT_SIDE = 64
GRAM_LIMIT = 4e9


@dataclass(frozen=True)
class MorphBasisOptions:
    """How to build a part's morph basis.

    Attributes
    ----------
    tolerance : float
        Target for every vertex at every cell, as a fraction of the model's
        base-view height (0.1%).
    max_correctives : int
        Cap on corrective targets per part.
    power_iterations, oversample, seed : int
        The randomized range finder, used only for large parts on large grids.
    """

    tolerance: float = 1e-3
    max_correctives: int = 8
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
        Model units, relative to the rest shape (not to ``rest + rest_offset``).
    correctives : (M, n, 2) array
        Model units, scaled so that `weights` of each span [0, 1].
    rest_offset : (n, 2) array
        What the mesh's rest shape adds so that corrective weight 0 is the
        bottom of each corrective's range.
    weights : (N, K + M) array
        Every cell's weights (cells of all poses, stacked pose by pose), in [0, 1].
    key_only_max : float
        Largest vertex error over all cells with the key targets alone (model units).
    max_error : float
        Largest vertex error with the correctives (model units, float64 basis).
    met : bool
        Whether `max_error` is within the tolerance.
    directions : (2n, M) array
        Unit corrective directions.
    low, span : (M,) arrays
        Corrective m's raw weight is ``low[m] + span[m] * weight``.
    """

    key_targets: np.ndarray
    correctives: np.ndarray
    rest_offset: np.ndarray
    weights: np.ndarray
    key_only_max: float
    max_error: float
    met: bool
    directions: np.ndarray
    low: np.ndarray
    span: np.ndarray

    @property
    def targets(self) -> np.ndarray:
        """(K + M, n, 2): the key targets, then the correctives (the file's order)."""
        return np.concatenate([self.key_targets, self.correctives])

    def coefficients(self, deltas: ArrayLike, key_weights: ArrayLike) -> np.ndarray:
        """File weights (N, K + M) of shapes given as deltas (N, n, 2) from the rest shape, with
        their key weights (N, K); the correctives' part is not clipped to [0, 1]."""
        d = np.asarray(deltas, dtype=float).reshape(len(deltas), -1)
        kw = np.asarray(key_weights, dtype=float).reshape(len(d), -1)
        residual = d - kw @ self.key_targets.reshape(len(self.key_targets), -1)
        raw = residual @ self.directions
        return np.concatenate([kw, (raw - self.low[None]) / self.span[None]], axis=1)


class PartBasisFit:
    """Collects a part's exact shapes chunk by chunk, then fits the basis.

    Parameters
    ----------
    rest : (n, 2) array
    key_targets : (K, n, 2) array
        Relative to `rest`, in the turned-back frame.
    cells : int
        Total number of cells that will be added (all poses).
    tolerance : float
        Absolute, in model units.
    options : MorphBasisOptions
    """

    def __init__(self, rest: ArrayLike, key_targets: ArrayLike, cells: int, tolerance: float,
                 options: MorphBasisOptions):
        self.rest = np.asarray(rest, dtype=float)
        self.key_targets = np.asarray(key_targets, dtype=float)
        self.tolerance = float(tolerance)
        self.options = options
        K, n = self.key_targets.shape[:2]
        self.T = self.key_targets.reshape(K, 2 * n)
        self.key_weights = np.zeros((cells, K))
        self.residual = np.zeros((cells, 2 * n), dtype=np.float32)
        self.filled = 0

    def add(self, row: int, shapes: ArrayLike, key_weights: ArrayLike) -> None:
        """Cells `row` .. `row + len(shapes)`: their shapes (N, n, 2), turned back and relative to the
        anchor, and their key weights (N, K) (eq. 3's, zero for other poses' key views)."""
        N = len(shapes)
        D = (np.asarray(shapes, dtype=float) - self.rest[None]).reshape(N, -1)
        C = np.asarray(key_weights, dtype=float)
        self.key_weights[row:row + N] = C
        self.residual[row:row + N] = D - C @ self.T
        self.filled += N

    def finish(self) -> PartBasis:
        """Fit the correctives and return the `PartBasis`."""
        if self.filled != len(self.residual):
            raise RuntimeError(f"morph_basis: {self.filled} of {len(self.residual)} cells were added")
        E = self.residual
        N, dim = E.shape
        n = dim // 2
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
        raw = (E @ components.astype(np.float32)).astype(float) if M else np.zeros((N, 0))
        # Each corrective's range over the cells, with 0 (a key view's remainder) inside it.
        low = np.minimum(raw.min(axis=0), 0.0) if M else np.zeros(0)
        high = np.maximum(raw.max(axis=0), 0.0) if M else np.zeros(0)
        span = np.where(high - low > 0, high - low, 1.0)
        correctives = (components * span[None]).T.reshape(M, n, 2)
        rest_offset = (components @ low).reshape(n, 2) if M else np.zeros((n, 2))
        # Rounding can put a weight 1e-16 outside; the range is exact by construction.
        weights = np.concatenate([self.key_weights, np.clip((raw - low[None]) / span[None], 0.0, 1.0)], axis=1)
        return PartBasis(
            key_targets=self.key_targets, correctives=correctives, rest_offset=rest_offset, weights=weights,
            key_only_max=float(key_only), max_error=float(error), met=bool(error <= self.tolerance),
            directions=components, low=low, span=span)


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
    if small <= EXACT_SIDE and float(small) * small * large <= GRAM_LIMIT:
        # Only the k leading eigenpairs (LAPACK syevx).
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
