"""View weights, eq. (3): ``phi_j = ||R - R_j||_F ^ alpha``, normalised."""
import numpy as np
from numpy.typing import ArrayLike

from .tol import tol


def view_weights(R: ArrayLike, key_rotations: ArrayLike, alpha: float = -4.0) -> np.ndarray:
    """The paper's view weights for many views at once.

    Parameters
    ----------
    R : (N, 3, 3) or (3, 3) array
        Current view rotations.
    key_rotations : (K, 3, 3) array
    alpha : float
        Negative exponent (the paper's -4).

    Returns
    -------
    w : (N, K) or (K,) array
        Rows sum to 1; one-hot on j where ``||R - R_j||_F < tol.key_view``.
    """
    R = np.asarray(R, dtype=float)
    single = R.ndim == 2
    R = R.reshape(-1, 3, 3)
    key_rotations = np.asarray(key_rotations, dtype=float)
    # Differences taken directly (not 6 - 2 tr(R R_j^T)): that form cancels
    # catastrophically just where the one-hot threshold has to be judged.
    dist = np.linalg.norm((R[:, None] - key_rotations[None]).reshape(len(R), len(key_rotations), 9), axis=-1)
    at_key = dist < tol.key_view
    hit = at_key.any(axis=1)
    phi = np.where(at_key, 1.0, dist) ** alpha
    phi = np.where(hit[:, None], 0.0, phi)
    first = np.argmax(at_key, axis=1)
    phi[hit, first[hit]] = 1.0
    w = phi / phi.sum(axis=1, keepdims=True)
    return w[0] if single else w
