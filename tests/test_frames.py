"""Pure-function tests of the Coordinate transformation process (crs_py.frames)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crs_py.frames import (
    TaskFrames,
    cross3,
    inverse,
    make_pose,
    matrix_to_quat,
    pose_from_pq,
    pose_to_pq,
    quat_to_matrix,
    rotation_angle,
    rpy_to_matrix,
    shift_wrench,
    translation,
)


def test_quaternion_round_trip_over_random_rotations() -> None:
    rng = np.random.default_rng(1)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = quat_to_matrix(q)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(R), 1.0)
        q2 = matrix_to_quat(R)
        assert np.allclose(quat_to_matrix(q2), R, atol=1e-12)
        assert q2[3] >= 0.0


def test_quaternion_matches_pybullet_convention() -> None:
    import pybullet as p

    for rpy in [(0.1, 0.2, 0.3), (math.pi, 0.0, 0.0), (0.0, math.pi / 2, 0.0), (-1.0, 0.4, 2.5)]:
        q = p.getQuaternionFromEuler(rpy)
        R_pb = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        assert np.allclose(quat_to_matrix(q), R_pb, atol=1e-7)
        assert np.allclose(rpy_to_matrix(*rpy), R_pb, atol=1e-7)


def test_inverse_and_composition() -> None:
    X_AB = make_pose((0.1, -0.2, 0.3), rpy_to_matrix(0.3, -0.5, 1.2))
    assert np.allclose(X_AB @ inverse(X_AB), np.eye(4), atol=1e-12)
    p, q = pose_to_pq(X_AB)
    assert np.allclose(pose_from_pq(p, q), X_AB, atol=1e-12)
    X = translation((1.0, 2.0, 3.0))
    assert np.allclose(X[:3, 3], (1.0, 2.0, 3.0))


def test_rotation_angle() -> None:
    assert rotation_angle(np.eye(3)) == pytest.approx(0.0)
    assert rotation_angle(rpy_to_matrix(0.0, 0.0, 0.7)) == pytest.approx(0.7)
    assert rotation_angle(rpy_to_matrix(math.pi, 0.0, 0.0)) == pytest.approx(math.pi)


def test_cross_and_wrench_shift() -> None:
    a, b = np.array([1.0, 2.0, 3.0]), np.array([-2.0, 0.5, 4.0])
    assert np.allclose(cross3(a, b), np.cross(a, b))
    # A pure force through P has zero torque about P; about Q = P + r: tau = -r x f.
    F = np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0])
    shifted = shift_wrench(F, (0.1, 0.0, 0.0))
    assert np.allclose(shifted, [0.0, 0.0, 10.0, 0.0, 1.0, 0.0])


def test_task_frames_round_trip() -> None:
    X_WB = make_pose((0.42, 0.0, 0.0), rpy_to_matrix(0.0, 0.0, math.pi))
    X_WT = make_pose((0.0, 0.0, 0.16), rpy_to_matrix(0.0, math.radians(90), 0.0))
    frames = TaskFrames(X_WB, X_WT)
    X_TTool = make_pose((0.01, 0.0, 0.005))
    X_BTool = frames.tool_in_B(X_TTool)
    assert np.allclose(frames.tool_in_T(X_BTool), X_TTool, atol=1e-12)
    frames.update(X_BTool)
    assert np.allclose(frames.X_TTool, X_TTool, atol=1e-12)
    # Wall mount: T's z (the hole axis) points along +x of W, i.e. toward the arm.
    v_T = frames.vector_B_to_T(inverse(X_WB)[:3, :3] @ np.array([1.0, 0.0, 0.0]))
    assert np.allclose(v_T, [0.0, 0.0, 1.0], atol=1e-12)


def test_zero_quaternion_is_a_parameter_error() -> None:
    from crs_py.errors import ParameterError

    with pytest.raises(ParameterError, match="q_xyzw: zero quaternion"):
        quat_to_matrix((0.0, 0.0, 0.0, 0.0))
