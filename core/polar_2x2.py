"""Closed-form 2x2 polar decomposition and symmetric log/exp, vectorized.

Closed forms instead of scipy.linalg.logm/expm: the bake evaluates them for
every (view, triangle) pair, up to ~2e8 of them, and these are exact to
rounding for 2x2 symmetric matrices.
"""
import numpy as np
from numpy.typing import ArrayLike


def polar_2x2(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polar decomposition ``M = R(theta) @ S`` of 2x2 matrices with det > 0.

    Parameters
    ----------
    M : (..., 2, 2) array

    Returns
    -------
    theta : (...) array
        Rotation angle in radians, in [-pi, pi].
    S : (..., 3) array
        The symmetric positive-definite factor as (S00, S01, S11).
    """
    a, b, c, d = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
    # R(theta)^T M is symmetric exactly when tan(theta) = (c - b) / (a + d).
    theta = np.arctan2(c - b, a + d)
    co, si = np.cos(theta), np.sin(theta)
    s00 = co * a + si * c
    s11 = -si * b + co * d
    s01 = 0.5 * ((co * b + si * d) + (-si * a + co * c))
    return theta, np.stack([s00, s01, s11], axis=-1)


def signed_polar_2x2(M: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M = R(theta) @ S @ diag(side, 1)`` for 2x2 maps of either orientation.

    A map with det < 0 (a triangle turned over) is read as the reflection
    x -> -x first, then an orientation-preserving map: its `polar_2x2`. The
    reflection's axis is the model's vertical one, the axis a part turns
    about as the view's yaw changes. Where det > 0 the result is exactly
    `polar_2x2`'s, bit for bit.

    Parameters
    ----------
    M : (..., 2, 2) array

    Returns
    -------
    theta : (...) array
        Rotation angle in radians, in [-pi, pi].
    S : (..., 3) array
        The symmetric positive-definite factor as (S00, S01, S11).
    side : (...) array
        1.0 where det M >= 0, -1.0 where det M < 0.
    """
    M = np.asarray(M, dtype=float)
    det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    side = np.where(det < 0, -1.0, 1.0)
    # M diag(side, 1): column 0 times side (times 1.0 is exact, so det > 0 maps are untouched). The copy
    # keeps M's memory layout, and so theta's: a matrix product of theta later rounds by its layout.
    unflipped = M.copy(order="K")
    unflipped[..., :, 0] *= side[..., None]
    theta, S = polar_2x2(unflipped)
    return theta, S, side


def _eig_parts(X):
    p, q, r = X[..., 0], X[..., 1], X[..., 2]
    m = 0.5 * (p + r)
    s = np.sqrt((0.5 * (p - r)) ** 2 + q * q)
    return p, q, r, m, s


def sym_log_2x2(S: np.ndarray) -> np.ndarray:
    """Matrix logarithm of symmetric positive-definite 2x2 matrices.

    Parameters
    ----------
    S : (..., 3) array
        (S00, S01, S11), positive definite.

    Returns
    -------
    L : (..., 3) array
        log(S) as (L00, L01, L11).
    """
    p, q, r, m, s = _eig_parts(S)
    # Eigenvalues m +- s; log S = alpha I + beta (S - m I) with
    # alpha = log(det S) / 2 and beta = atanh(s/m) / s (-> 1/m as s -> 0).
    x = s / m
    small = x < 1e-6
    xs = np.where(small, 0.5, x)
    ratio = np.where(small, 1.0 + x * x / 3.0, np.arctanh(xs) / xs)
    beta = ratio / m
    alpha = 0.5 * np.log(m * m - s * s)
    return np.stack([alpha + beta * (p - m), beta * q, alpha + beta * (r - m)], axis=-1)


def sym_exp_2x2(L: np.ndarray) -> np.ndarray:
    """Matrix exponential of symmetric 2x2 matrices.

    Parameters
    ----------
    L : (..., 3) array
        (L00, L01, L11).

    Returns
    -------
    S : (..., 3) array
        exp(L) as (S00, S01, S11).
    """
    return np.stack(sym_exp_2x2_planes(L[..., 0], L[..., 1], L[..., 2]), axis=-1)


def sym_exp_2x2_planes(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`sym_exp_2x2` on separate component arrays (the bake's layout).

    Parameters
    ----------
    p, q, r : (...) arrays
        L00, L01, L11.

    Returns
    -------
    s00, s01, s11 : (...) arrays
    """
    m = 0.5 * (p + r)
    h = 0.5 * (p - r)
    s = np.sqrt(h * h + q * q)
    # Eigenvalues e^(m+s), e^(m-s): exp(L) = c I + k (L - m I) with
    # c = (l1 + l2) / 2 and k = (l1 - l2) / (2 s) = e^m sinh(s) / s.
    # Two exps instead of exp, cosh and sinh: the bake spends its time here.
    l1 = np.exp(m + s)
    l2 = np.exp(m - s)
    c = 0.5 * (l1 + l2)
    small = s < 1e-4
    # Below 1e-4 the difference cancels; the series' next term is s^4/120 < 1e-18.
    k = np.where(small, np.sqrt(l1 * l2) * (1.0 + s * s / 6.0), (l1 - l2) / (2.0 * np.where(small, 1.0, s)))
    return c + k * h, k * q, c - k * h


def rotation_2x2(theta: ArrayLike) -> np.ndarray:
    """2x2 rotation matrices for angles in radians: (...) -> (..., 2, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)
