"""3D anchors, eq. (1); distortions, eq. (2); anchor blending, eq. (4) and the baselines."""
import numpy as np
from numpy.typing import ArrayLike

from .tol import tol


def estimate_anchors_3d(key_rotations: ArrayLike, key_anchors: np.ndarray) -> np.ndarray:
    """Eq. (1): ``v = argmin sum_j ||v_j - Pi(R_j v)||^2``, minimum-norm.

    Directions no key view observes get 0: one key view, or key views that
    differ only by roll, leave the depth at 0.

    Parameters
    ----------
    key_rotations : (K, 3, 3) array
    key_anchors : (K, P, 2) array
        2D anchors v_j of every part in every key view.

    Returns
    -------
    anchors : (P, 3) array
    """
    key_rotations = np.asarray(key_rotations, dtype=float)
    K, P = key_anchors.shape[:2]
    A = key_rotations[:, :2, :].reshape(2 * K, 3)  # stacked Pi R_j
    b = np.asarray(key_anchors, dtype=float).transpose(0, 2, 1).reshape(2 * K, P)
    v, *_ = np.linalg.lstsq(A, b, rcond=tol.anchor_rank)
    return v.T


def anchor_distortions(key_rotations: np.ndarray, key_anchors: np.ndarray, anchors_3d: np.ndarray) -> np.ndarray:
    """Eq. (2): ``d_j = v_j - Pi(R_j v)``.

    Parameters
    ----------
    key_rotations : (K, 3, 3) array
    key_anchors : (K, P, 2) array
    anchors_3d : (P, 3) array

    Returns
    -------
    distortions : (K, P, 2) array
    """
    projected = np.einsum("kab,pb->kpa", key_rotations[:, :2, :], anchors_3d)
    return key_anchors - projected


def blend_anchors(R: np.ndarray, weights: np.ndarray, anchors_3d: np.ndarray, distortions: np.ndarray,
                  key_rotations: np.ndarray, key_anchors: np.ndarray, method: str = "distorted") -> np.ndarray:
    """2D anchors in many views.

    Parameters
    ----------
    R : (N, 3, 3) array
    weights : (N, K) array
    anchors_3d : (P, 3) array
    distortions : (K, P, 2) array
    key_rotations : (K, 3, 3) array
    key_anchors : (K, P, 2) array
    method : {"distorted", "3d", "2d"}
        "distorted" is eq. (4), ``Pi(R v + sum_j w_j R R_j^T [d_j, 0])``;
        "3d" the baseline without distortion, ``Pi(R v)``; "2d" pure 2D
        interpolation, eq. (8), ``sum_j w_j v_j``.

    Returns
    -------
    anchors : (N, P, 2) array
    """
    if method == "2d":
        return np.einsum("nk,kpd->npd", weights, key_anchors)
    if method == "3d":
        return np.einsum("nab,pb->npa", R[:, :2, :], anchors_3d)
    if method != "distorted":
        raise ValueError(f"blend_anchors: method must be 'distorted', '3d' or '2d', got {method!r}")
    # Lift d_j to 3D at z = 0 in view j's camera frame, back to model space: R_j^T [d_j, 0].
    lifted = np.einsum("kba,kpb->kpa", key_rotations[:, :2, :], distortions)  # (K, P, 3)
    offset = np.einsum("nk,kpa->npa", weights, lifted)
    return np.einsum("nab,npb->npa", R[:, :2, :], anchors_3d[None] + offset)


def anchor_depths(R: np.ndarray, anchors_3d: np.ndarray) -> np.ndarray:
    """Depth of every anchor, ``(R v)_z``: (N, 3, 3), (P, 3) -> (N, P)."""
    return np.einsum("nb,pb->np", R[:, 2, :], anchors_3d)
