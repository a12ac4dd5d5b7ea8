"""Sets of views the paper report measures over: angle arrays to rotations, yaw x pitch grids, halfway views."""
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from toon25d.core import Model, euler_to_matrix


def views(angles: np.ndarray) -> np.ndarray:
    """(N, 3) yaw, pitch, roll in degrees -> (N, 3, 3)."""
    a = np.asarray(angles, dtype=float).reshape(-1, 3)
    return euler_to_matrix(a[:, 0], a[:, 1], a[:, 2])


def grid(step: float, roll: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A yaw x pitch grid at cell centers.

    Returns
    -------
    angles : (N, 3) array
        Yaw, pitch, roll of every view, yaw slowest.
    yaws, pitches : 1D arrays
    """
    yaws = -180.0 + step * (np.arange(round(360 / step)) + 0.5)
    pitches = -90.0 + step * (np.arange(round(180 / step)) + 0.5)
    y, p = np.meshgrid(yaws, pitches, indexing="ij")
    return np.column_stack([y.ravel(), p.ravel(), np.full(y.size, roll)]), yaws, pitches


def midpoints(model: Model) -> list[tuple[tuple[int, int], np.ndarray]]:
    """Geodesic midpoints of every pair of the first pose's key views: list of ((j, k), (3, 3))."""
    keys = model.key_views
    out = []
    for j in range(len(keys)):
        for k in range(j + 1, len(keys)):
            r = Rotation.from_matrix(np.stack([keys[j].rotation, keys[k].rotation]))
            out.append(((j, k), Slerp([0.0, 1.0], r)([0.5]).as_matrix()[0]))
    return out


def not_key(model: Model, R: np.ndarray) -> np.ndarray:
    """Mask of rotations that are not (within 1e-6) a key view of the first pose."""
    keys = np.stack([v.rotation for v in model.key_views])
    d = np.linalg.norm((R[:, None] - keys[None]).reshape(len(R), len(keys), 9), axis=-1)
    return d.min(axis=1) > 1e-6
