"""fidelity: how far the file's values are from the exact solver, vertex by vertex, over all cells.

What is measured: a part's vertex as an engine draws it from the file,
``t32 + R(q32) (rest32 + W32 T32)`` (float32 values, scene units), against the
solver's ``a + R(roll) L`` (L the exact local shape), in model units.

How, cheaply: rotations preserve lengths, so
``|drawn - exact| <= |local32 / s - L| + |t32 / s - a| + |R(q32) - R(roll)|_2 |local32 / s|``.
The first term is computed exactly for every vertex of every cell (one GEMM per
chunk: ``[W32 | C] @ [T32 / s ; -T_key]`` plus the rest-shape rounding, minus the
remainder E the fit kept); the other two are float32 rounding of the anchor and
the quaternion (~1e-8 of the height) and enter as per-cell bounds, with
``|local32| <= |rest32| + sum_t max|w_t| |T_t|`` per vertex. So the reported
maximum is an upper bound that is tight to ~1e-7 of the height.
"""
import numpy as np

from .morph_basis import PartBasis, PartBasisFit

CHUNK = 4096


def part_errors(fit: PartBasisFit, basis: PartBasis, rest32: np.ndarray, targets32: np.ndarray, weights32: np.ndarray,
                scale: float, anchor_err: np.ndarray, rot_err: np.ndarray, rows: slice) -> tuple[float, float]:
    """Largest and summed vertex error of one part over some cells (model units).

    Parameters
    ----------
    fit : PartBasisFit
        Holds the exact shapes as rest + key weights @ key targets + float32 remainder.
    basis : PartBasis
    rest32 : (n, 2) float32
        Scene units.
    targets32 : (T, n, 2) float32
        Scene units.
    weights32 : (N, T) float32
        The file's weights for these cells.
    scale : float
        Scene units per model unit.
    anchor_err, rot_err : (N,) arrays
        |t32 / s - a| (model units) and |R(q32) - R(roll)|_2 per cell.
    rows : slice
        These cells' rows in the fit (pose-major).

    Returns
    -------
    max_error, sum_error : float
    """
    n = len(rest32)
    T = len(targets32)
    K = fit.T.shape[0]
    combined = np.concatenate([targets32.reshape(T, -1).astype(float) / scale, -fit.T], axis=0)  # (T + K, 2n)
    rest_err = rest32.astype(float).ravel() / scale - fit.rest.ravel()
    w_max = np.abs(weights32).max(axis=0).astype(float) if len(weights32) else np.zeros(T)
    radius = (np.linalg.norm(rest32.astype(float), axis=1)
              + np.tensordot(w_max, np.linalg.norm(targets32.astype(float), axis=2), axes=1)) / scale
    bound = anchor_err + rot_err * float(radius.max())
    worst, total = 0.0, 0.0
    start = rows.start
    N = len(weights32)
    coeffs = np.empty((min(CHUNK, N), T + K))
    for s in range(0, N, CHUNK):
        e = min(N, s + CHUNK)
        c = coeffs[: e - s]
        c[:, :T] = weights32[s:e]
        c[:, T:] = fit.key_weights[start + s:start + e]
        diff = c @ combined
        diff += rest_err
        diff -= fit.residual[start + s:start + e]
        d = diff.reshape(e - s, n, 2)
        dist = np.sqrt(np.einsum("cvk,cvk->cv", d, d))
        worst = max(worst, float(dist.max()) + float(bound[s:e].max()))
        total += float(dist.sum()) + n * float(bound[s:e].sum())
    return worst, total


def part_radius(rest32: np.ndarray, targets32: np.ndarray, weights32: np.ndarray, samples: int = 1024) -> float:
    """Largest |vertex| of a part's local shape (scene units) over an even sample of the cells (camera framing)."""
    N = len(weights32)
    step = max(1, N // samples)
    local = rest32[None].astype(float) + np.einsum("ct,tvd->cvd", weights32[::step].astype(float), targets32.astype(float))
    return float(np.linalg.norm(local, axis=-1).max())
