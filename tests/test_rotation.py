"""Rotation conventions (R = Rz(roll) Rx(pitch) Ry(yaw), model to camera; docs/file-format.md 2.1), against analytic matrices."""
import numpy as np
import pytest

from toon25d.core import NAMED_VIEWS, euler_to_matrix, matrix_to_euler, rotation_error, snap_rotation


def Ry(a):
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rx(a):
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Rz(a):
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_euler_matches_product_of_axis_rotations():
    rng = np.random.default_rng(1)
    for yaw, pitch, roll in rng.uniform(-180, 180, (50, 3)):
        # 1e-12: a few rounding steps on entries of size 1.
        np.testing.assert_allclose(euler_to_matrix(yaw, pitch, roll), Rz(roll) @ Rx(pitch) @ Ry(yaw), atol=1e-12)


def test_euler_round_trip_random():
    rng = np.random.default_rng(2)
    yaw, roll = rng.uniform(-179.9, 179.9, (2, 1000))
    pitch = rng.uniform(-89.9, 89.9, 1000)
    y, p, r = matrix_to_euler(euler_to_matrix(yaw, pitch, roll))
    # 1e-8 degrees: asin/atan2 of entries carrying 1e-16 rounding, far from gimbal lock.
    np.testing.assert_allclose(np.c_[y, p, r], np.c_[yaw, pitch, roll], atol=1e-8)


@pytest.mark.parametrize("pitch", [90.0, -90.0])
def test_gimbal_lock_folds_roll_into_yaw(pitch):
    R = euler_to_matrix(30.0, pitch, 20.0)
    y, p, r = matrix_to_euler(R)
    assert p == pytest.approx(pitch)
    assert r == 0.0
    # The folded angles rebuild the same rotation.
    np.testing.assert_allclose(euler_to_matrix(y, p, r), R, atol=1e-12)


def test_named_views_face_the_camera_as_documented():
    z = np.array([0.0, 0.0, 1.0])
    # right: the nose (+z in model space) points to screen right.
    assert (euler_to_matrix(*NAMED_VIEWS["right"]) @ z)[0] == pytest.approx(1.0)
    assert (euler_to_matrix(*NAMED_VIEWS["left"]) @ z)[0] == pytest.approx(-1.0)
    assert (euler_to_matrix(*NAMED_VIEWS["back"]) @ z)[2] == pytest.approx(-1.0)
    # top: the top of the head (+y) faces the camera (+z in camera space).
    assert (euler_to_matrix(*NAMED_VIEWS["top"]) @ np.array([0, 1.0, 0]))[2] == pytest.approx(1.0)
    assert (euler_to_matrix(*NAMED_VIEWS["bottom"]) @ np.array([0, 1.0, 0]))[2] == pytest.approx(-1.0)


def test_snap_rotation_snaps_each_angle():
    R = snap_rotation(euler_to_matrix(33.0, -17.0, 4.9), 10.0)
    np.testing.assert_allclose(matrix_to_euler(R), (30.0, -20.0, 0.0), atol=1e-9)
    R = snap_rotation(euler_to_matrix(33.0, -17.0, 4.9), 5.0)
    np.testing.assert_allclose(matrix_to_euler(R), (35.0, -15.0, 5.0), atol=1e-9)
    with pytest.raises(ValueError, match="step"):
        snap_rotation(np.eye(3), 0.0)


def test_rotation_error_flags_non_rotations():
    assert rotation_error(euler_to_matrix(10, 20, 30)) < 1e-12
    assert rotation_error(np.diag([1.0, 1.0, -1.0])) > 1.0  # a reflection: det -1
    assert rotation_error(2 * np.eye(3)) > 1.0
