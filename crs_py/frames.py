"""The Coordinate transformation process: poses, the task frame T and its transforms.

Poses are 4x4 homogeneous matrices ``X_AB`` (the pose of frame B in frame A, as
in Drake's monogram notation), or ``(p, q)`` pairs with ``q`` a unit quaternion
in PyBullet's ``(x, y, z, w)`` order. Every function here is pure numpy.

Frames: W world, B robot base, T task frame (origin at the hole centre on
part a's top surface, z = d2 out of the hole, x = d1 and y = d3 along the
block's edges; the Sensor and Robot work in T, or in T turned half a turn
about z for a negative approach side, see ``crs_sim.world.World.X_WK``),
Tool the shaft-bottom centre (z along the shaft toward the wrist), S the
wrist force/torque sensor.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from crs_py.errors import ParameterError

Mat = NDArray[np.float64]
#: A 3- or 6-vector given as a sequence or an array.
Vec = Sequence[float] | NDArray[np.float64]

#: Task-frame direction names in axis order (x, y, z of T).
DIRECTIONS: tuple[str, str, str] = ("d1", "d3", "d2")
#: Axis index of each direction in T.
AXIS: dict[str, int] = {"d1": 0, "d3": 1, "d2": 2}


def quat_to_matrix(q_xyzw: Vec) -> Mat:
    """The 3x3 rotation of a quaternion (x, y, z, w); normalises it first.

    Raises:
        ParameterError: The quaternion is zero.
    """
    x, y, z, w = (float(v) for v in q_xyzw)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n == 0.0:
        raise ParameterError("q_xyzw", "zero quaternion: no rotation to normalise")
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(R: Mat) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w, with w >= 0) of a 3x3 rotation matrix."""
    m = np.asarray(R, dtype=float)[:3, :3]
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / n, y / n, z / n, w / n)


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> Mat:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (PyBullet's Euler convention), radians."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    R: NDArray[np.float64] = Rz @ Ry @ Rx
    return R


def make_pose(p: Vec, R: Mat | None = None) -> Mat:
    """A 4x4 pose from a position (m) and a 3x3 rotation (identity when None)."""
    X = np.eye(4)
    if R is not None:
        X[:3, :3] = np.asarray(R, dtype=float)[:3, :3]
    X[:3, 3] = np.asarray(p, dtype=float)
    return X


def pose_from_pq(p: Vec, q_xyzw: Vec) -> Mat:
    """A 4x4 pose from a position (m) and a quaternion (x, y, z, w)."""
    return make_pose(p, quat_to_matrix(q_xyzw))


def pose_to_pq(X: Mat) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    """The position (m) and quaternion (x, y, z, w) of a 4x4 pose."""
    p = X[:3, 3]
    return (float(p[0]), float(p[1]), float(p[2])), matrix_to_quat(X[:3, :3])


def inverse(X_AB: Mat) -> Mat:
    """``X_BA`` from ``X_AB`` (rigid inverse, no general matrix inversion)."""
    R = X_AB[:3, :3]
    X = np.eye(4)
    X[:3, :3] = R.T
    X[:3, 3] = -R.T @ X_AB[:3, 3]
    return X


def translation(p: Vec) -> Mat:
    """A pure translation pose, m."""
    return make_pose(p)


def cross3(a: Vec, b: Vec) -> NDArray[np.float64]:
    """The cross product of two 3-vectors (faster than ``numpy.cross`` for one pair)."""
    ax, ay, az = float(a[0]), float(a[1]), float(a[2])
    bx, by, bz = float(b[0]), float(b[1]), float(b[2])
    return np.array([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])


def rotate_wrench(R_AB: Mat, F_B: Vec) -> NDArray[np.float64]:
    """Re-express a wrench (fx, fy, fz, tx, ty, tz) from frame B's axes in frame A's axes.

    The reference point is unchanged; only the axes rotate.
    """
    F = np.asarray(F_B, dtype=float)
    return np.concatenate([R_AB @ F[:3], R_AB @ F[3:]])


def shift_wrench(F: Vec, p_PQ: Vec) -> NDArray[np.float64]:
    """Move a wrench's reference point from P to Q (same axes): ``tau_Q = tau_P - p_PQ x f``."""
    w = np.asarray(F, dtype=float)
    f = w[:3]
    tau = w[3:] - cross3(p_PQ, f)
    return np.concatenate([f, tau])


def rows_of_pose(X: Mat) -> list[float]:
    """The top three rows of a 4x4 pose as 12 plain floats, row by row (rotation, then position in m)."""
    rows: list[float] = np.asarray(X, dtype=float)[:3].ravel().tolist()
    return rows


def pose_of_rows(rows: Sequence[float]) -> Mat:
    """The 4x4 pose whose top three rows are ``rows`` (12 floats, :func:`rows_of_pose`)."""
    r = list(rows)
    return np.array([r[0:4], r[4:8], r[8:12], [0.0, 0.0, 0.0, 1.0]])


def compose_rows(a: Sequence[float], b: Sequence[float]) -> list[float]:
    """``X_A X_B`` of two rigid poses given as their top three rows (12 plain floats each,
    row by row: rotation then position in m), as the same 12 floats."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = b
    return [a0 * b0 + a1 * b4 + a2 * b8, a0 * b1 + a1 * b5 + a2 * b9, a0 * b2 + a1 * b6 + a2 * b10,
            a0 * b3 + a1 * b7 + a2 * b11 + a3,
            a4 * b0 + a5 * b4 + a6 * b8, a4 * b1 + a5 * b5 + a6 * b9, a4 * b2 + a5 * b6 + a6 * b10,
            a4 * b3 + a5 * b7 + a6 * b11 + a7,
            a8 * b0 + a9 * b4 + a10 * b8, a8 * b1 + a9 * b5 + a10 * b9, a8 * b2 + a9 * b6 + a10 * b10,
            a8 * b3 + a9 * b7 + a10 * b11 + a11]


def _read_only(X: Mat) -> Mat:
    """A float copy of ``X`` that cannot be written in place."""
    out = np.array(X, dtype=float)
    out.setflags(write=False)
    return out


def rotation_angle(R_AB: Mat) -> float:
    """The angle of a rotation matrix, radians in [0, pi]."""
    c = 0.5 * (float(np.trace(np.asarray(R_AB)[:3, :3])) - 1.0)
    return math.acos(max(-1.0, min(1.0, c)))


class TaskFrames:
    """The transforms between T, Tool and robot base B, as the robot believes them.

    ``X_WT`` is the *nominal* task frame (from part a's nominal pose, never the
    world's true pose). ``X_WB`` and ``X_WT`` are fixed for the life of the
    object (read-only copies), so ``X_BT`` and ``X_TB`` are derived once here
    rather than on every control tick. ``X_BTool`` is updated from every pose
    reading.

    Args:
        X_WB: Robot base in the world.
        X_WT: Nominal task frame in the world.
        X_BTool: Initial tool pose in the base frame (identity by default).

    Attributes:
        X_BTool: Last known tool pose in the base frame.
    """

    def __init__(self, X_WB: Mat, X_WT: Mat, X_BTool: Mat | None = None) -> None:
        self._X_WB = _read_only(X_WB)
        self._X_WT = _read_only(X_WT)
        self._X_BT = _read_only(inverse(self._X_WB) @ self._X_WT)
        self._X_TB = _read_only(inverse(self._X_BT))
        # X_TB as 12 plain floats, for update_rows.
        self._TB = rows_of_pose(self._X_TB)
        self._X_BTool: Mat = np.eye(4) if X_BTool is None else np.array(X_BTool, dtype=float)
        # The last reading as 12 floats (update_rows), made an array only when asked for.
        self._rows_BTool: Sequence[float] | None = None

    @property
    def X_BTool(self) -> Mat:
        """The last known tool pose in the base frame."""
        rows = self._rows_BTool
        if rows is not None:
            self._X_BTool = pose_of_rows(rows)
            self._rows_BTool = None
        return self._X_BTool

    @X_BTool.setter
    def X_BTool(self, X_BTool: Mat) -> None:
        self._X_BTool = np.array(X_BTool, dtype=float)
        self._rows_BTool = None

    @property
    def X_WB(self) -> Mat:
        """Robot base in the world (read-only)."""
        return self._X_WB

    @property
    def X_WT(self) -> Mat:
        """Nominal task frame in the world (read-only)."""
        return self._X_WT

    @property
    def X_BT(self) -> Mat:
        """Task frame in the robot base (read-only)."""
        return self._X_BT

    @property
    def X_TB(self) -> Mat:
        """Robot base in the task frame (read-only)."""
        return self._X_TB

    @property
    def X_TTool(self) -> Mat:
        """Tool pose in the task frame (from the last update)."""
        return self._X_TB @ self.X_BTool

    def update(self, X_BTool: Mat) -> None:
        """Record a new tool pose reading (the robot moved)."""
        self.X_BTool = X_BTool

    def update_rows(self, rows_BTool: Sequence[float]) -> list[float]:
        """:meth:`update` with the reading as ``X_BTool``'s top three rows (12 plain floats).

        Returns:
            ``X_TTool`` (:attr:`X_TTool`) as the same 12 floats.
        """
        self._rows_BTool = rows_BTool
        return compose_rows(self._TB, rows_BTool)

    def tool_in_T(self, X_BTool: Mat) -> Mat:
        """A tool pose in B re-expressed in T."""
        return self._X_TB @ X_BTool

    def tool_in_B(self, X_TTool: Mat) -> Mat:
        """A tool pose in T re-expressed in B (what the robot library is commanded)."""
        return self._X_BT @ X_TTool

    def vector_B_to_T(self, v_B: Vec) -> NDArray[np.float64]:
        """A free vector (force, velocity) from B's axes into T's axes."""
        v_T: NDArray[np.float64] = self._X_TB[:3, :3] @ np.asarray(v_B, dtype=float)
        return v_T
