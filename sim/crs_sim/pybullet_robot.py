"""The PyBullet backend of the robot library: IK, joint commands, wrist sensor model.

:class:`ArmKinematics` solves inverse kinematics on a private DIRECT client
holding a kinematic copy of the arm, so it can check every solution by forward
kinematics (and the joint limits) without touching the simulated arm.
:class:`PyBulletRobot` is the :class:`~crs_py.interfaces.RobotLibrary` of a
:class:`~crs_sim.world.World`: it commands joint positions (the arm's motors
track them, as a position-controlled industrial arm does) and models the wrist
force/torque sensor and the pose reading, with the scenario's seeded noise.

Sensor model: the wrench on the shaft from everything but the wrist (the sum of
PyBullet's contact forces on the shaft, plus its weight), averaged over the
physics steps of one control period (the sensor's anti-alias filter), about
the sensor origin S at the flange, in S's axes (parallel to the tool's). Then
Gaussian noise (``noise_n`` per force axis, ``noise_n * 0.02 m`` per torque
axis), with probability ``spike_rate`` a spike of ``SPIKE_N`` on one random
force axis, and with probability ``dropout_rate`` no reading at all. The pose
reading is forward kinematics of the joint encoders plus Gaussian noise
``pose_noise_mm`` per axis. Every tick draws the same numbers in the same
order whatever happens, so runs with one seed see the same noise.
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data
from numpy.typing import NDArray

from crs_py.errors import UnreachablePoseError
from crs_py.frames import (
    compose_rows,
    inverse,
    pose_from_pq,
    pose_of_rows,
    pose_to_pq,
    rotation_angle,
    rows_of_pose,
    translation,
)
from crs_py.interfaces import RobotLibrary
from crs_sim.world import ARM_JOINTS, ARM_URDF, FLANGE_LINK, World

Mat = NDArray[np.float64]

#: PyBullet position gain of the joint motors (1.0: the arm lags its target by
#: under one control period; the default 0.1 lags ~3 periods and overshoots on impact).
MOTOR_POSITION_GAIN = 1.0
#: Magnitude of a force spike, N.
SPIKE_N = 15.0
#: IK acceptance: position (m) and orientation (rad) error of the checked solution.
IK_POS_TOL_M = 1e-4
IK_ROT_TOL_RAD = 2e-3
#: Differential IK (:meth:`ArmKinematics.track`): damping of the
#: damped-least-squares step (m, rad), steps per tick at most, the residual
#: that counts as converged, and the largest move it is used for.
DLS_DAMPING = 1e-3
DLS_MAX_STEPS = 3
TRACK_POS_TOL_M = 1e-6
TRACK_ROT_TOL_RAD = 1e-5
TRACK_MAX_POS_M = 2e-3
TRACK_MAX_ROT_RAD = 0.02
#: Start configurations for an unseeded solve (elbow up, wrist down first), rad.
SEEDS: tuple[tuple[float, ...], ...] = (
    (0.0, -0.5, -0.5, 0.0, 1.0, 0.0),
    (0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
    (0.0, 0.3, -1.2, 0.0, 0.3, 0.0),
    (0.0, 0.0, -1.5, 0.0, 0.0, 0.0),
    (0.0, 0.5, -0.8, 0.0, -0.5, 0.0),
    (0.0, 0.8, -1.8, 0.0, 1.0, 3.14),
)


#: A flange pose as plain floats: position (m) and the 3x3 rotation, row by row.
PoseTuple = tuple[tuple[float, float, float], tuple[float, ...]]


def _pose_tuple(X: Mat) -> PoseTuple:
    """The :data:`PoseTuple` of a 4x4 pose."""
    r = X.tolist()
    return ((r[0][3], r[1][3], r[2][3]), (*r[0][:3], *r[1][:3], *r[2][:3]))


def _rows(X: Mat) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """The rotation (9 floats, row by row) and the position (m) of a 4x4 pose."""
    r = X.tolist()
    return (*r[0][:3], *r[1][:3], *r[2][:3]), (r[0][3], r[1][3], r[2][3])


def _compose(
    a: tuple[float, ...] | list[float], pa: tuple[float, float, float] | list[float],
    b: tuple[float, ...], pb: tuple[float, float, float],
) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """``X_A X_B`` of two rigid poses given as (rotation rows, position): plain floats."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = b
    x, y, z = pb
    return ((a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
             a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
             a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8),
            (a0 * x + a1 * y + a2 * z + pa[0], a3 * x + a4 * y + a5 * z + pa[1],
             a6 * x + a7 * y + a8 * z + pa[2]))


def pose_error(target: PoseTuple, current: PoseTuple) -> tuple[float, float, float, float, float, float]:
    """The 6-vector from ``current`` to ``target``: position difference (m) and rotation (rad).

    The rotation part is the vector of the skew part of ``R_t R_c^T``
    (``sin(angle) * axis``, in the frame both poses are given in), which is
    the rotation vector to within 7e-5 relative up to 0.02 rad, the largest
    rotation :meth:`ArmKinematics.track` takes.
    """
    (tx, ty, tz), t = target
    (cx, cy, cz), c = current
    # Rows of R_t dotted with rows of R_c: (R_t R_c^T)[i][j] = t_i . c_j.
    e21 = t[6] * c[3] + t[7] * c[4] + t[8] * c[5]
    e12 = t[3] * c[6] + t[4] * c[7] + t[5] * c[8]
    e02 = t[0] * c[6] + t[1] * c[7] + t[2] * c[8]
    e20 = t[6] * c[0] + t[7] * c[1] + t[8] * c[2]
    e10 = t[3] * c[0] + t[4] * c[1] + t[5] * c[2]
    e01 = t[0] * c[3] + t[1] * c[4] + t[2] * c[5]
    return (tx - cx, ty - cy, tz - cz, 0.5 * (e21 - e12), 0.5 * (e02 - e20), 0.5 * (e10 - e01))


def kinematic_urdf() -> str:
    """The xArm6 URDF text (:data:`~crs_sim.world.ARM_URDF`) without its visual and collision meshes.

    The links, joints and inertials are the URDF's own, so forward
    kinematics, Jacobians and PyBullet's IK on it are bit for bit those of
    the full URDF (``tests/test_diff_ik.py`` checks it); it loads in about
    2 ms instead of 80-250 ms (the meshes).
    """
    text = (Path(pybullet_data.getDataPath()) / ARM_URDF).read_text()
    return re.sub(r"<(visual|collision)>.*?</\1>", "", text, flags=re.S)


class ArmKinematics:
    """Inverse and forward kinematics of the xArm6 on a private PyBullet client.

    The private arm's base is at the client's origin, so the solver works in
    the arm base frame B. It has no meshes (:func:`kinematic_urdf`): the
    client only computes kinematics, it never simulates or renders.

    Args:
        urdf: The arm's URDF file (default: :func:`kinematic_urdf`, written to
            a temporary file for the load).
    """

    def __init__(self, urdf: str | None = None) -> None:
        self.client = p.connect(p.DIRECT)
        cid = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        if urdf is None:
            fd, path = tempfile.mkstemp(suffix=".urdf", prefix="crs_xarm6_kin_")
            try:
                with os.fdopen(fd, "w") as f:
                    f.write(kinematic_urdf())
                self.arm = p.loadURDF(path, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], useFixedBase=True,
                                      physicsClientId=cid)
            finally:
                os.unlink(path)
        else:
            self.arm = p.loadURDF(urdf, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], useFixedBase=True,
                                  physicsClientId=cid)
        self.lower: list[float] = []
        self.upper: list[float] = []
        for j in ARM_JOINTS:
            info = p.getJointInfo(self.arm, j, physicsClientId=cid)
            self.lower.append(float(info[8]))
            self.upper.append(float(info[9]))
        self._joints = list(ARM_JOINTS)
        self._zeros = [0.0] * len(ARM_JOINTS)
        # The point calculateJacobian differentiates, in the link frame: the
        # flange origin (tests/test_robot.py checks the Jacobian by finite
        # differences).
        self._p_LF = [0.0, 0.0, 0.0]
        self._damping2 = DLS_DAMPING * DLS_DAMPING * np.eye(6)
        # The damped pseudo-inverse of the last Jacobian, rows as lists (see track).
        self._J_dls: list[list[float]] | None = None
        self.jacobians = 0
        self._closed = False

    def pose(self, q: list[float]) -> PoseTuple:
        """Flange pose for joint angles q (rad), as plain floats in B."""
        cid = self.client
        p.resetJointStatesMultiDof(self.arm, self._joints, [[qj] for qj in q], physicsClientId=cid)
        ls = p.getLinkState(self.arm, FLANGE_LINK, computeForwardKinematics=True, physicsClientId=cid)
        return ls[4], p.getMatrixFromQuaternion(ls[5])

    def fk(self, q: list[float]) -> Mat:
        """Flange pose ``X_BF`` for joint angles q (rad)."""
        (x, y, z), r = self.pose(q)
        return np.array([[r[0], r[1], r[2], x], [r[3], r[4], r[5], y], [r[6], r[7], r[8], z],
                         [0.0, 0.0, 0.0, 1.0]])

    def jacobian(self, q: list[float]) -> Mat:
        """The 6x6 geometric Jacobian of the flange origin at q: rows v (m/s) then w (rad/s), in B."""
        lin, ang = p.calculateJacobian(self.arm, FLANGE_LINK, self._p_LF, q, self._zeros, self._zeros,
                                       physicsClientId=self.client)
        return np.array(lin + ang)

    def dls_inverse(self, q: list[float]) -> list[list[float]]:
        """The damped pseudo-inverse ``J^T (J J^T + lambda^2 I)^-1`` of the Jacobian at q (rows)."""
        J = self.jacobian(q)
        self.jacobians += 1
        rows: list[list[float]] = (J.T @ np.linalg.inv(J @ J.T + self._damping2)).tolist()
        return rows

    def track(self, X_BF: Mat, q: list[float], pose_q: PoseTuple) -> tuple[list[float], PoseTuple] | None:
        """Differential IK: joints near ``q`` that put the flange at ``X_BF``, or None.

        Damped-least-squares steps ``dq = J^T (J J^T + lambda^2 I)^-1 e`` from
        ``q``, whose flange pose ``pose_q`` the caller knows, each followed by
        forward kinematics; stops once the residual is under
        :data:`TRACK_POS_TOL_M` and :data:`TRACK_ROT_TOL_RAD`. The first step
        reuses the damped pseudo-inverse of the last call (the joints move by
        about 1e-4 rad a tick, so it is off by about that fraction, and the
        residual of a 0.1 mm step by about 10 nm); a step that leaves more
        than the tolerance computes it anew at the new joints.

        Args:
            X_BF: Target flange pose in the base frame.
            q: Start joints, rad (the last command).
            pose_q: The flange pose at ``q`` (:meth:`pose`).

        Returns:
            The joints (within the joint limits) and their flange pose, or
            None when the move is larger than :data:`TRACK_MAX_POS_M` /
            :data:`TRACK_MAX_ROT_RAD`, or the residual is still above the
            tolerance after :data:`DLS_MAX_STEPS` steps, or a joint reached
            its limit (the caller then runs the full solver).
        """
        return self.track_pose(_pose_tuple(X_BF), q, pose_q)

    def track_pose(self, target: PoseTuple, q: list[float],
                   pose_q: PoseTuple) -> tuple[list[float], PoseTuple] | None:
        """:meth:`track` with the target flange pose as a :data:`PoseTuple` (plain floats)."""
        e = pose_error(target, pose_q)
        if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > TRACK_MAX_POS_M * TRACK_MAX_POS_M
                or e[3] * e[3] + e[4] * e[4] + e[5] * e[5] > TRACK_MAX_ROT_RAD * TRACK_MAX_ROT_RAD):
            return None
        lower, upper = self.lower, self.upper
        tol_p2, tol_r2 = TRACK_POS_TOL_M * TRACK_POS_TOL_M, TRACK_ROT_TOL_RAD * TRACK_ROT_TOL_RAD
        M = self._J_dls
        for k in range(DLS_MAX_STEPS):
            if e[0] * e[0] + e[1] * e[1] + e[2] * e[2] <= tol_p2 and e[3] * e[3] + e[4] * e[4] + e[5] * e[5] <= tol_r2:
                return q, pose_q
            if M is None or k > 0:
                M = self._J_dls = self.dls_inverse(q)
            e0, e1, e2, e3, e4, e5 = e
            q = [qj + r[0] * e0 + r[1] * e1 + r[2] * e2 + r[3] * e3 + r[4] * e4 + r[5] * e5
                 for qj, r in zip(q, M)]
            for k in range(len(q)):
                if not lower[k] <= q[k] <= upper[k]:
                    return None
            pose_q = self.pose(q)
            e = pose_error(target, pose_q)
        if e[0] * e[0] + e[1] * e[1] + e[2] * e[2] <= tol_p2 and e[3] * e[3] + e[4] * e[4] + e[5] * e[5] <= tol_r2:
            return q, pose_q
        return None

    def solve(self, X_BF: Mat, q_seed: list[float] | None) -> list[float]:
        """Joint angles that put the flange at ``X_BF``; without a seed, tries several.

        This is the full solver (PyBullet's IK, 100 iterations, checked by
        forward kinematics); :meth:`track` is the per-tick one.

        Args:
            X_BF: Target flange pose in the base frame.
            q_seed: Start of the iteration (the last command), or None to try
                the canonical seeds :data:`SEEDS` in turn.

        Returns:
            Six joint angles, rad, within the joint limits.

        Raises:
            UnreachablePoseError: No solution within 0.1 mm / 2 mrad inside the
                joint limits.
        """
        if q_seed is not None:
            return self._solve(X_BF, q_seed)
        first: UnreachablePoseError | None = None
        for seed in SEEDS:
            try:
                return self._solve(X_BF, list(seed))
            except UnreachablePoseError as exc:
                first = first or exc
        assert first is not None
        raise first

    def _solve(self, X_BF: Mat, q_seed: list[float]) -> list[float]:
        """One seeded solve, checked by forward kinematics and the joint limits."""
        cid = self.client
        pos, orn = pose_to_pq(X_BF)
        q = list(q_seed)
        err_p = err_r = math.inf
        for _ in range(4):
            p.resetJointStatesMultiDof(self.arm, self._joints, [[qj] for qj in q], physicsClientId=cid)
            sol = p.calculateInverseKinematics(
                self.arm, FLANGE_LINK, pos, orn, maxNumIterations=100, residualThreshold=1e-9,
                physicsClientId=cid,
            )
            q = [float(v) for v in sol[:6]]
            X = self.fk(q)
            err_p = float(np.linalg.norm(X[:3, 3] - X_BF[:3, 3]))
            err_r = rotation_angle(X[:3, :3].T @ X_BF[:3, :3])
            if err_p < 0.1 * IK_POS_TOL_M and err_r < 0.1 * IK_ROT_TOL_RAD:
                break
        if err_p > IK_POS_TOL_M or err_r > IK_ROT_TOL_RAD:
            raise UnreachablePoseError(
                f"no IK solution for the {self._where(X_BF)}: residual {err_p * 1e3:.2f} mm,"
                f" {math.degrees(err_r):.2f} deg"
            )
        for k, (qk, lo, hi) in enumerate(zip(q, self.lower, self.upper)):
            if not lo - 1e-6 <= qk <= hi + 1e-6:
                raise UnreachablePoseError(
                    f"IK solution for the {self._where(X_BF)} puts joint{k + 1} at {qk:.3f} rad"
                    f" outside [{lo:.3f}, {hi:.3f}]"
                )
        return q

    @staticmethod
    def _where(X_BF: Mat) -> str:
        """The target named in an error message (built only when there is an error)."""
        return f"flange at {np.round(X_BF[:3, 3] * 1e3, 1).tolist()} mm in the arm base frame"

    def close(self) -> None:
        """Disconnect the private client (idempotent)."""
        if not self._closed:
            p.disconnect(physicsClientId=self.client)
            self._closed = True


class PyBulletRobot(RobotLibrary):
    """The robot library of the simulated xArm6 with its wrist sensor.

    Args:
        world: The world whose arm this drives; its generator draws the noise.
        max_joint_step_rad: Largest joint change per control period (a speed
            limit; a larger IK jump is refused as unreachable).
        differential_ik: Solve each tick by :meth:`ArmKinematics.track` (the
            default); False runs the full solver every tick (slower; kept to
            compare the two).
        kinematics: The kinematics solver to use, for instance the one the
            world was placed with (``World(kinematics=...)``); it is closed
            with this library. By default a new one.

    Attributes:
        differential_ik: See above (may be changed between ticks).
        full_solves: How many commands went to the full solver (large moves,
            fallbacks, or every one without ``differential_ik``).
    """

    def __init__(self, world: World, *, max_joint_step_rad: float = 0.05,
                 differential_ik: bool = True, kinematics: ArmKinematics | None = None) -> None:
        self.world = world
        sc = world.scenario
        self._dt = world.steps_per_tick * world.dt_s
        self._kin = ArmKinematics() if kinematics is None else kinematics
        self._q_cmd = list(world.q_start)
        self._pose_cmd = self._kin.pose(self._q_cmd)
        self._q_prev = list(world.q_start)
        self._max_step = max_joint_step_rad
        self.differential_ik = differential_ik
        self.full_solves = 0
        self._efforts = world.joint_efforts()
        self._X_ToolS = translation((0.0, 0.0, world.spec.shaft_length_m))
        self._p_com = np.array([0.0, 0.0, 0.5 * world.spec.shaft_length_m])
        # Constants of the per-tick path, computed once: the base and flange
        # transforms, the centre of mass (homogeneous) and the shaft's weight in W.
        self._X_BW = inverse(world.X_WB)
        self._X_ToolFlange = inverse(world.X_FlangeTool)
        self._ToolFlange = rows_of_pose(self._X_ToolFlange)
        self._X_FlangeS = world.X_FlangeTool @ self._X_ToolS
        self._p_com_h = np.append(self._p_com, 1.0)
        self._p_FCom_h = world.X_FlangeTool @ self._p_com_h
        self._weight_W = np.array([0.0, 0.0, -9.81]) * world.spec.shaft_mass_kg
        self._g_W = tuple(float(v) for v in self._weight_W)
        self._joints = list(ARM_JOINTS)
        self._gains = [MOTOR_POSITION_GAIN] * len(ARM_JOINTS)
        self._g_B: NDArray[np.float64] = self._X_BW[:3, :3] @ np.array([0.0, 0.0, -9.81])
        self._noise_n = float(sc.noise_n)
        self._spike_rate = float(sc.spike_rate)
        self._dropout_rate = float(sc.dropout_rate)
        self._pose_noise_m = float(sc.pose_noise_mm) * 1e-3
        # Contact wrench (fx, fy, fz, tx, ty, tz) summed over the last period's steps.
        self._w_sum = [0.0] * 6
        self._n = 0
        # The same fixed transforms as plain floats (rotation rows, position).
        self._BW = _rows(self._X_BW)
        self._FT = _rows(world.X_FlangeTool)
        self._FS = _rows(self._X_FlangeS)
        self._p_FCom = tuple(float(v) for v in self._p_FCom_h[:3])
        # The one read of the arm per tick (see _sense), and the time it was read at.
        self._sensed_at = -1.0
        self._F_WF: tuple[tuple[float, ...], tuple[float, float, float]] = ((1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
                                                                            0.0, 0.0, 1.0), (0.0, 0.0, 0.0))
        # The next tick's wrench normals, drawn with this tick's pose normals (see _draw).
        self._next_noise: list[float] | None = None
        self._draw()

    # ------------------------------------------------------------- properties
    @property
    def dt_s(self) -> float:
        """Control period, s."""
        return self._dt

    @property
    def time_s(self) -> float:
        """Simulated time, s."""
        return self.world.time_s

    @property
    def X_ToolS(self) -> Mat:
        """Sensor frame S (at the flange, axes of the tool) in the tool frame."""
        return self._X_ToolS

    @property
    def tool_mass_kg(self) -> float:
        """Shaft mass, kg."""
        return self.world.spec.shaft_mass_kg

    @property
    def p_ToolCom_Tool(self) -> Mat:
        """Shaft centre of mass in the tool frame, m."""
        return self._p_com

    @property
    def gravity_B(self) -> Mat:
        """Gravity in base axes, m/s^2."""
        return self._g_B

    @property
    def q_cmd(self) -> list[float]:
        """The last commanded joint angles, rad."""
        return list(self._q_cmd)

    # ---------------------------------------------------------------- reading
    def _draw(self) -> None:
        """Draw this tick's noise (always the same draws, in the same order).

        A tick draws 6 normals (the wrench noise), a uniform (a spike?), an
        integer in [0, 3) (its axis), two uniforms (its sign, a dropout?) and
        3 normals (the pose noise). Draws of one kind in a row are made by
        one call, which gives the same numbers as one call each: the two
        uniforms, and this tick's 3 pose normals with the next tick's 6
        wrench normals (``tests/test_sensor.py`` checks the stream).
        """
        rng = self.world.rng
        # standard_normal(k) is normal(0.0, 1.0, k) (the same draws, 0 + 1 * x) without its
        # loc/scale broadcasting.
        if self._next_noise is None:
            self._next_noise = rng.standard_normal(6).tolist()
        self._noise = self._next_noise
        self._spike_u = rng.random()
        self._spike_axis = int(rng.integers(0, 3))
        self._spike_sign, self._drop_u = rng.random(2).tolist()
        z = rng.standard_normal(9).tolist()
        self._pose_eps = z[:3]
        self._next_noise = z[3:]

    def _sense(self) -> tuple[tuple[float, ...], tuple[float, float, float]]:
        """The flange pose ``X_WF`` (rotation rows, position in m), read from the simulated arm once per tick.

        The pose reading and the wrench model of one tick share this read
        (:meth:`World.flange_rows_W <crs_sim.world.World.flange_rows_W>`);
        the world's time says whether the arm moved since.
        """
        world = self.world
        t = world.time_s
        if t != self._sensed_at:
            self._F_WF = world.flange_rows_W()
            self._sensed_at = t
        return self._F_WF

    def _tool_rows(self) -> list[float]:
        """:meth:`read_tool_pose` as its top three rows, 12 plain floats row by row."""
        r, pos = self._sense()
        R_WT, p_WT = _compose(r, pos, *self._FT)
        (r0, r1, r2, r3, r4, r5, r6, r7, r8), (x, y, z) = _compose(*self._BW, R_WT, p_WT)
        s, e = self._pose_noise_m, self._pose_eps
        return [r0, r1, r2, x + s * e[0], r3, r4, r5, y + s * e[1], r6, r7, r8, z + s * e[2]]

    def read_tool_pose(self) -> Mat:
        """Encoder forward kinematics plus pose noise: ``X_BTool`` (``X_BW X_WF X_FlangeTool``)."""
        return pose_of_rows(self._tool_rows())

    def read_tick(self) -> tuple[list[float], list[float] | None]:
        """:meth:`read_tool_pose` (its top rows) and :meth:`read_wrench` as plain floats.

        A subclass or a test that replaces either of the two is honoured:
        the tick then reads through them (the interface's default).
        """
        cls = type(self)
        if cls.read_tool_pose is not _OWN["read_tool_pose"] or cls.read_wrench is not _OWN["read_wrench"]:
            return super().read_tick()
        return self._tool_rows(), self._wrench_list()

    def _true_wrench(self) -> list[float]:
        """:meth:`true_wrench_S` as six plain floats."""
        if self._n:
            n = self._n
            fx, fy, fz, tx, ty, tz = (v / n for v in self._w_sum)
        else:
            fx, fy, fz, tx, ty, tz = self.world.last_wrench_W
        r, pos = self._sense()
        # The shaft's centre of mass and the sensor frame S, from the flange pose.
        r0, r1, r2, r3, r4, r5, r6, r7, r8 = r  # now R_WF, for the centre of mass
        qx, qy, qz = self._p_FCom
        cx = r0 * qx + r1 * qy + r2 * qz + pos[0]
        cy = r3 * qx + r4 * qy + r5 * qz + pos[1]
        cz = r6 * qx + r7 * qy + r8 * qz + pos[2]
        (r0, r1, r2, r3, r4, r5, r6, r7, r8), (sx, sy, sz) = _compose(r, pos, *self._FS)
        gx, gy, gz = self._g_W
        # tau about S = tau_W - p_WS x f_W + (p_WCom - p_WS) x g
        dx, dy, dz = cx - sx, cy - sy, cz - sz
        ux = tx - (sy * fz - sz * fy) + (dy * gz - dz * gy)
        uy = ty - (sz * fx - sx * fz) + (dz * gx - dx * gz)
        uz = tz - (sx * fy - sy * fx) + (dx * gy - dy * gx)
        fx, fy, fz = fx + gx, fy + gy, fz + gz
        # In S's axes: R_SW = R_WS^T.
        return [r0 * fx + r3 * fy + r6 * fz, r1 * fx + r4 * fy + r7 * fz, r2 * fx + r5 * fy + r8 * fz,
                r0 * ux + r3 * uy + r6 * uz, r1 * ux + r4 * uy + r7 * uz, r2 * ux + r5 * uy + r8 * uz]

    def true_wrench_S(self) -> Mat:
        """The noiseless sensor wrench (contacts averaged over the last period, plus weight)."""
        return np.array(self._true_wrench())

    def read_wrench(self) -> Mat | None:
        """The noisy raw wrist wrench, or None on a dropout tick."""
        w = self._wrench_list()
        return None if w is None else np.array(w)

    def _wrench_list(self) -> list[float] | None:
        """:meth:`read_wrench` as six plain floats, or None on a dropout tick."""
        if self._drop_u < self._dropout_rate:
            return None
        w = self._true_wrench()
        s, e = self._noise_n, self._noise
        st = self._noise_n * 0.02
        w = [w[0] + s * e[0], w[1] + s * e[1], w[2] + s * e[2],
             w[3] + st * e[3], w[4] + st * e[4], w[5] + st * e[5]]
        if self._spike_u < self._spike_rate:
            w[self._spike_axis] += SPIKE_N if self._spike_sign < 0.5 else -SPIKE_N
        return w

    # -------------------------------------------------------------- commanding
    def move_tool(self, X_BTool: Mat) -> None:
        """IK to joint targets for the tool pose; the motors track them from the next step.

        Differential IK from the last command (:meth:`ArmKinematics.track`),
        the full solver for a large move or when that does not converge.
        """
        self._move_rows(rows_of_pose(X_BTool))

    def move_tool_rows(self, rows_BTool: Sequence[float]) -> None:
        """:meth:`move_tool` with ``X_BTool``'s top three rows as 12 plain floats.

        A replaced :meth:`move_tool` (a subclass's, a test's) is honoured:
        the command then goes through it.
        """
        if type(self).move_tool is not _OWN["move_tool"]:
            super().move_tool_rows(rows_BTool)
            return
        self._move_rows(rows_BTool)

    def _move_rows(self, rows_BTool: Sequence[float]) -> None:
        """The body of :meth:`move_tool` and :meth:`move_tool_rows`."""
        b = compose_rows(rows_BTool, self._ToolFlange)  # X_BF
        target = ((b[3], b[7], b[11]), (b[0], b[1], b[2], b[4], b[5], b[6], b[8], b[9], b[10]))
        kin = self._kin
        found = kin.track_pose(target, self._q_cmd, self._pose_cmd) if self.differential_ik else None
        if found is None:
            q = kin.solve(pose_of_rows(b), self._q_cmd)
            pose = kin.pose(q)
            self.full_solves += 1
        else:
            q, pose = found
        q_cmd = self._q_cmd
        jump = max(abs(q[0] - q_cmd[0]), abs(q[1] - q_cmd[1]), abs(q[2] - q_cmd[2]),
                   abs(q[3] - q_cmd[3]), abs(q[4] - q_cmd[4]), abs(q[5] - q_cmd[5]))
        if jump > self._max_step:
            raise UnreachablePoseError(
                f"IK solution jumps {jump:.3f} rad in one control period (max {self._max_step} rad):"
                " the pose is past a singularity or a branch change"
            )
        self._q_cmd = q
        self._pose_cmd = pose

    def advance(self) -> None:
        """Step the physics for one control period and draw the next tick's noise.

        The joint targets move linearly from the last period's command to this
        one over the period's physics steps (the servo's interpolation), so
        the arm does not jolt once per control tick.
        """
        world = self.world
        n = world.steps_per_tick
        q0, q1 = self._q_prev, self._q_cmd
        set_motors, arm, joints, mode = p.setJointMotorControlArray, world.arm, self._joints, p.POSITION_CONTROL
        efforts, gains, cid = self._efforts, self._gains, world.client
        s0 = s1 = s2 = s3 = s4 = s5 = 0.0
        dq = [y - x for x, y in zip(q0, q1)]  # the same differences, once a tick
        step = world.step
        for i in range(1, n + 1):
            a = i / n
            set_motors(arm, joints, mode, targetPositions=[x + a * d for x, d in zip(q0, dq)],
                       forces=efforts, positionGains=gains, physicsClientId=cid)
            step()
            w0, w1, w2, w3, w4, w5 = world.last_wrench_W
            s0 += w0
            s1 += w1
            s2 += w2
            s3 += w3
            s4 += w4
            s5 += w5
        self._w_sum = [s0, s1, s2, s3, s4, s5]
        self._n = n
        self._q_prev = list(q1)
        self._draw()

    def close(self) -> None:
        """Release the IK client."""
        self._kin.close()


#: PyBulletRobot's own reading and commanding methods, to tell when a subclass
#: or a test has replaced one (its per-tick fast paths then go through it).
_OWN = {name: PyBulletRobot.__dict__[name] for name in ("read_tool_pose", "read_wrench", "move_tool")}
