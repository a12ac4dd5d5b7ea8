"""The rotation conventions (yaw, pitch and roll of a view), vectorized.

``R(yaw, pitch, roll) = Rz(roll) @ Rx(pitch) @ Ry(yaw)``, angles in degrees.
A view rotation maps model coordinates to camera coordinates; the camera looks
down -z, so larger camera z is nearer the viewer. The same convention for one
view at a time, in pure Python, is `toon25d.file_format.angles`; the named
views are `toon25d.file_format.named_views`.
"""
import numpy as np
from numpy.typing import ArrayLike

from .tol import tol


def euler_to_matrix(yaw: ArrayLike, pitch: ArrayLike, roll: ArrayLike) -> np.ndarray:
    """Rotation matrices from Euler angles in degrees.

    Parameters
    ----------
    yaw, pitch, roll : float or (N,) array
        Angles in degrees; they broadcast against each other.

    Returns
    -------
    R : (3, 3) or (N, 3, 3) array
        ``Rz(roll) @ Rx(pitch) @ Ry(yaw)``.
    """
    y, p, r = np.broadcast_arrays(*(np.radians(np.asarray(a, dtype=float)) for a in (yaw, pitch, roll)))
    cy, sy, cp, sp, cr, sr = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    # Rz(r) @ Rx(p) @ Ry(y), multiplied out.
    R = np.empty(y.shape + (3, 3))
    R[..., 0, 0] = cr * cy - sr * sp * sy
    R[..., 0, 1] = -sr * cp
    R[..., 0, 2] = cr * sy + sr * sp * cy
    R[..., 1, 0] = sr * cy + cr * sp * sy
    R[..., 1, 1] = cr * cp
    R[..., 1, 2] = sr * sy - cr * sp * cy
    R[..., 2, 0] = -cp * sy
    R[..., 2, 1] = sp
    R[..., 2, 2] = cp * cy
    return R


def matrix_to_euler(R: ArrayLike) -> tuple[float, float, float] | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Euler angles in degrees from rotation matrices (inverse of `euler_to_matrix`).

    Parameters
    ----------
    R : (3, 3) or (N, 3, 3) array

    Returns
    -------
    yaw, pitch, roll : float or (N,) arrays, degrees
        yaw and roll in (-180, 180], pitch in [-90, 90]. At pitch = +-90 the
        roll is folded into the yaw and set to 0.
    """
    R = np.asarray(R, dtype=float)
    s = np.clip(R[..., 2, 1], -1.0, 1.0)
    pitch = np.arcsin(s)
    locked = np.abs(np.abs(s) - 1.0) < tol.gimbal
    yaw = np.arctan2(-R[..., 2, 0], R[..., 2, 2])
    roll = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    # Gimbal lock: R = Rz(r) Rx(+-90) Ry(y) depends only on y -+ r. With
    # roll := 0 the yaw is read off the first row: R[0,0] = cos y, R[0,2] = sin y.
    yaw_locked = np.arctan2(R[..., 0, 2], R[..., 0, 0])
    yaw = np.where(locked, yaw_locked, yaw)
    roll = np.where(locked, 0.0, roll)
    out = tuple(np.degrees(a) for a in (yaw, pitch, roll))
    if np.ndim(out[0]) == 0:
        return tuple(float(a) for a in out)
    return out


def wrap_degrees(a: ArrayLike) -> np.ndarray:
    """Angles wrapped into [-180, 180)."""
    return (np.asarray(a, dtype=float) + 180.0) % 360.0 - 180.0


def snap_rotation(R: ArrayLike, step: float = 10.0) -> np.ndarray:
    """The paper's limited-style camera: snap yaw, pitch and roll to multiples of `step`.

    Parameters
    ----------
    R : (3, 3) or (N, 3, 3) array
    step : float
        Degrees; the paper uses 10.

    Returns
    -------
    R_snapped : same shape as `R`
    """
    if not step > 0:
        raise ValueError(f"snap_rotation: step must be > 0 degrees, got {step!r}")
    yaw, pitch, roll = matrix_to_euler(R)

    def snap(a):
        return np.round(np.asarray(a) / step) * step

    return euler_to_matrix(snap(yaw), np.clip(snap(pitch), -90.0, 90.0), snap(roll))


def rotation_error(R: ArrayLike) -> np.ndarray:
    """How far matrices are from a proper rotation: max(||R^T R - I||_F, |det R - 1|).

    Parameters
    ----------
    R : (..., 3, 3) array

    Returns
    -------
    error : (...) array
    """
    R = np.asarray(R, dtype=float)
    orth = np.linalg.norm(np.swapaxes(R, -1, -2) @ R - np.eye(3), axis=(-2, -1))
    return np.maximum(orth, np.abs(np.linalg.det(R) - 1.0))
