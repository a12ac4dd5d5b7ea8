"""angles: the rotation conventions of the file format (docs/file-format.md, 2.1), scalar and fast.

``R(yaw, pitch, roll) = Rz(roll) @ Rx(pitch) @ Ry(yaw)``, degrees. A rotation
maps character (model) coordinates to camera coordinates. Pure Python over
floats, for one view a frame: the players call these without numpy's per-call
overhead (the solver's vectorized form is `toon25d.core.rotation`).
"""
import math
from typing import Sequence

import numpy as np

GIMBAL = 1e-9  # |sin(pitch)| this close to 1 is gimbal lock: the roll folds into the yaw


def euler_to_matrix(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """(3, 3) array ``Rz(roll) @ Rx(pitch) @ Ry(yaw)`` from degrees."""
    y, p, r = math.radians(yaw), math.radians(pitch), math.radians(roll)
    cy, sy, cp, sp, cr, sr = math.cos(y), math.sin(y), math.cos(p), math.sin(p), math.cos(r), math.sin(r)
    return np.array([
        [cr * cy - sr * sp * sy, -sr * cp, cr * sy + sr * sp * cy],
        [sr * cy + cr * sp * sy, cr * cp, sr * sy - cr * sp * cy],
        [-cp * sy, sp, cp * cy],
    ])


def matrix_angles(R: np.ndarray | Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """Canonical (yaw, pitch, roll) in degrees of a (3, 3) rotation.

    yaw and roll in (-180, 180], pitch in [-90, 90]; at pitch +-90 (gimbal
    lock) the roll is folded into the yaw and set to 0.
    """
    s = max(-1.0, min(1.0, float(R[2][1])))
    pitch = math.degrees(math.asin(s))
    if abs(abs(s) - 1.0) < GIMBAL:
        return math.degrees(math.atan2(R[0][2], R[0][0])), pitch, 0.0
    return (math.degrees(math.atan2(-R[2][0], R[2][2])), pitch, math.degrees(math.atan2(-R[0][1], R[1][1])))


def canonical_angles(yaw: float, pitch: float, roll: float) -> tuple[float, float, float]:
    """Any (yaw, pitch, roll) brought to the canonical angles of the same rotation.

    Same result as ``matrix_angles(euler_to_matrix(yaw, pitch, roll))``, without
    building the matrix: a pitch past +-90 flips yaw and roll by 180.

    Returns
    -------
    yaw, pitch, roll : float
        Degrees, yaw and roll in (-180, 180], pitch in [-90, 90].
    """
    p = math.radians(pitch)
    s, c = math.sin(p), math.cos(p)
    if abs(abs(s) - 1.0) < GIMBAL:
        return matrix_angles(euler_to_matrix(yaw, pitch, roll))
    if c < 0.0:  # pitch beyond the pole: the same rotation has pitch 180 - p and yaw, roll turned by 180
        pitch, yaw, roll = 180.0 - pitch, yaw + 180.0, roll + 180.0
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, s))))
    return wrap180(yaw), pitch, wrap180(roll)


def wrap180(a: float) -> float:
    """An angle in degrees wrapped into (-180, 180]."""
    a = math.fmod(a, 360.0)
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def quat_z(roll_degrees: float) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of a rotation by `roll_degrees` about +Z."""
    h = math.radians(roll_degrees) / 2.0
    return (0.0, 0.0, math.sin(h), math.cos(h))
