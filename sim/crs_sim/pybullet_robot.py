"""The PyBullet backend of the robot library: IK, joint commands, wrist sensor model.

:class:`ArmKinematics` solves inverse kinematics on a private DIRECT client
holding a kinematic copy of the arm, so it can check every solution by forward
kinematics (and the joint limits) without touching the simulated arm.
:class:`PyBulletRobot` is the :class:`~crs_py.robot.RobotLibrary` of a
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

import numpy as np
import pybullet as p
import pybullet_data
from numpy.typing import NDArray

from crs_py.errors import UnreachablePoseError
from crs_py.frames import cross3, inverse, pose_from_pq, pose_to_pq, rotation_angle, translation
from crs_py.robot import RobotLibrary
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
#: Start configurations for an unseeded solve (elbow up, wrist down first), rad.
SEEDS: tuple[tuple[float, ...], ...] = (
    (0.0, -0.5, -0.5, 0.0, 1.0, 0.0),
    (0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
    (0.0, 0.3, -1.2, 0.0, 0.3, 0.0),
    (0.0, 0.0, -1.5, 0.0, 0.0, 0.0),
    (0.0, 0.5, -0.8, 0.0, -0.5, 0.0),
    (0.0, 0.8, -1.8, 0.0, 1.0, 3.14),
)


class ArmKinematics:
    """Inverse and forward kinematics of the xArm6 on a private PyBullet client.

    The private arm's base is at the client's origin, so the solver works in
    the arm base frame B.
    """

    def __init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        cid = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        self.arm = p.loadURDF(ARM_URDF, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], useFixedBase=True, physicsClientId=cid)
        self.lower: list[float] = []
        self.upper: list[float] = []
        for j in ARM_JOINTS:
            info = p.getJointInfo(self.arm, j, physicsClientId=cid)
            self.lower.append(float(info[8]))
            self.upper.append(float(info[9]))
        self._closed = False

    def fk(self, q: list[float]) -> Mat:
        """Flange pose ``X_BF`` for joint angles q (rad)."""
        cid = self.client
        for j, qj in zip(ARM_JOINTS, q):
            p.resetJointState(self.arm, j, qj, physicsClientId=cid)
        ls = p.getLinkState(self.arm, FLANGE_LINK, computeForwardKinematics=True, physicsClientId=cid)
        return pose_from_pq(ls[4], ls[5])

    def solve(self, X_BF: Mat, q_seed: list[float] | None) -> list[float]:
        """Joint angles that put the flange at ``X_BF``; without a seed, tries several.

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
            for j, qj in zip(ARM_JOINTS, q):
                p.resetJointState(self.arm, j, qj, physicsClientId=cid)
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
        where = f"flange at {np.round(X_BF[:3, 3] * 1e3, 1).tolist()} mm in the arm base frame"
        if err_p > IK_POS_TOL_M or err_r > IK_ROT_TOL_RAD:
            raise UnreachablePoseError(
                f"no IK solution for the {where}: residual {err_p * 1e3:.2f} mm, {math.degrees(err_r):.2f} deg"
            )
        for k, (qk, lo, hi) in enumerate(zip(q, self.lower, self.upper)):
            if not lo - 1e-6 <= qk <= hi + 1e-6:
                raise UnreachablePoseError(
                    f"IK solution for the {where} puts joint{k + 1} at {qk:.3f} rad outside [{lo:.3f}, {hi:.3f}]"
                )
        return q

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
    """

    def __init__(self, world: World, *, max_joint_step_rad: float = 0.05) -> None:
        self.world = world
        sc = world.scenario
        self._dt = world.steps_per_tick * world.dt_s
        self._kin = ArmKinematics()
        self._q_cmd = list(world.q_start)
        self._q_prev = list(world.q_start)
        self._max_step = max_joint_step_rad
        self._efforts = world.joint_efforts()
        self._X_ToolS = translation((0.0, 0.0, world.spec.shaft_length_m))
        self._p_com = np.array([0.0, 0.0, 0.5 * world.spec.shaft_length_m])
        # Constants of the per-tick path, computed once: the base and flange
        # transforms, the centre of mass (homogeneous) and the shaft's weight in W.
        self._X_BW = inverse(world.X_WB)
        self._X_ToolFlange = inverse(world.X_FlangeTool)
        self._p_com_h = np.append(self._p_com, 1.0)
        self._weight_W = np.array([0.0, 0.0, -9.81]) * world.spec.shaft_mass_kg
        self._joints = list(ARM_JOINTS)
        self._gains = [MOTOR_POSITION_GAIN] * len(ARM_JOINTS)
        self._g_B: NDArray[np.float64] = self._X_BW[:3, :3] @ np.array([0.0, 0.0, -9.81])
        self._noise_n = float(sc.noise_n)
        self._spike_rate = float(sc.spike_rate)
        self._dropout_rate = float(sc.dropout_rate)
        self._pose_noise_m = float(sc.pose_noise_mm) * 1e-3
        self._f_sum = np.zeros(3)
        self._tau_sum = np.zeros(3)
        self._n = 0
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
        """Draw this tick's noise (always the same count of draws)."""
        rng = self.world.rng
        self._noise = rng.normal(0.0, 1.0, 6)
        self._spike_u, self._spike_axis, self._spike_sign = rng.random(), int(rng.integers(0, 3)), rng.random()
        self._drop_u = rng.random()
        self._pose_eps = rng.normal(0.0, 1.0, 3)

    def read_tool_pose(self) -> Mat:
        """Encoder forward kinematics plus pose noise: ``X_BTool``."""
        X_BTool = self._X_BW @ self.world.flange_pose_W() @ self.world.X_FlangeTool
        X_BTool[:3, 3] += self._pose_noise_m * self._pose_eps
        return X_BTool

    def true_wrench_S(self) -> Mat:
        """The noiseless sensor wrench (contacts averaged over the last period, plus weight)."""
        if self._n:
            f_W, tau_W = self._f_sum / self._n, self._tau_sum / self._n
        else:
            c = self.world.last_contact
            f_W, tau_W = c.f_W, c.tau_W
        X_WTool = self.world.flange_pose_W() @ self.world.X_FlangeTool
        X_WS = X_WTool @ self._X_ToolS
        p_WCom = (X_WTool @ self._p_com_h)[:3]
        g = self._weight_W
        f = f_W + g
        p_WS = X_WS[:3, 3]
        tau_about_S = tau_W - cross3(p_WS, f_W) + cross3(p_WCom - p_WS, g)
        R_SW = X_WS[:3, :3].T
        return np.concatenate([R_SW @ f, R_SW @ tau_about_S])

    def read_wrench(self) -> Mat | None:
        """The noisy raw wrist wrench, or None on a dropout tick."""
        if self._drop_u < self._dropout_rate:
            return None
        w = self.true_wrench_S()
        w[:3] += self._noise_n * self._noise[:3]
        w[3:] += self._noise_n * 0.02 * self._noise[3:]
        if self._spike_u < self._spike_rate:
            w[self._spike_axis] += SPIKE_N if self._spike_sign < 0.5 else -SPIKE_N
        return w

    # -------------------------------------------------------------- commanding
    def move_tool(self, X_BTool: Mat) -> None:
        """IK to joint targets for the tool pose; the motors track them from the next step."""
        X_BF = X_BTool @ self._X_ToolFlange
        q = self._kin.solve(X_BF, self._q_cmd)
        jump = max(abs(a - b) for a, b in zip(q, self._q_cmd))
        if jump > self._max_step:
            raise UnreachablePoseError(
                f"IK solution jumps {jump:.3f} rad in one control period (max {self._max_step} rad):"
                " the pose is past a singularity or a branch change"
            )
        self._q_cmd = q

    def advance(self) -> None:
        """Step the physics for one control period and draw the next tick's noise.

        The joint targets move linearly from the last period's command to this
        one over the period's physics steps (the servo's interpolation), so
        the arm does not jolt once per control tick.
        """
        self._f_sum[:] = 0.0
        self._tau_sum[:] = 0.0
        self._n = 0
        n = self.world.steps_per_tick
        q0, q1 = self._q_prev, self._q_cmd
        for i in range(1, n + 1):
            a = i / n
            p.setJointMotorControlArray(
                self.world.arm, self._joints, p.POSITION_CONTROL,
                targetPositions=[x + a * (y - x) for x, y in zip(q0, q1)],
                forces=self._efforts, positionGains=self._gains,
                physicsClientId=self.world.client,
            )
            self.world.step()
            self._f_sum += self.world.last_contact.f_W
            self._tau_sum += self.world.last_contact.tau_W
            self._n += 1
        self._q_prev = list(q1)
        self._draw()

    def close(self) -> None:
        """Release the IK client."""
        self._kin.close()
