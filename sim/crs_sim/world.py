"""The simulated world: an xArm6 holding a square shaft over a block with a chamfered hole.

PyBullet, DIRECT by default (``gui=True`` opens a window). The block (part a)
sits on a fixture whose orientation is the scenario's ``fixture_rpy_deg``,
rotated about the hole mouth, so the task-frame origin stays at one world
point for every fixture orientation; the arm's base is placed for the
fixture (:mod:`crs_sim.placement`), after a check that every landmark pose of
the task is reachable, before anything moves. The world places part a off its nominal pose by a
seeded uniform error (``pos_error_mm`` half-widths along T's axes); the robot
only knows the nominal pose ``X_WT``. Ground truth (``X_WT_true``, the shaft's
real pose, the contact wrench) is the world's alone and judges success.

Frames: W world (z up), B arm base, T task frame (nominal), K the working
frame of the Sensor and the Robot (T with the directions' senses of the
approach side), T_true the real
hole frame, Tool the shaft-bottom centre, F the arm's flange (link6). SI units.

The shaft is a link of the arm's multibody, fixed to the flange (a rigid
wrist: a constraint-attached body tilts a few milliradians under contact
torques, enough to lose a 0.1 mm clearance).
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pybullet as p
import pybullet_data
from numpy.typing import NDArray

from crs_py.errors import SimError
from crs_py.frames import (
    inverse,
    make_pose,
    pose_from_pq,
    pose_to_pq,
    rpy_to_matrix,
    translation,
)
from crs_py.interfaces import PartFacts
from crs_py.scenario import Scenario
from crs_sim.display import display_available
from crs_sim.parts import PartSpecs, approach_point_T, block_boxes, part_specs
from crs_sim.placement import CLEARANCE_M, PathPose, Placement, choose_base, task_poses

if TYPE_CHECKING:
    from crs_sim.pybullet_robot import ArmKinematics

Mat = NDArray[np.float64]

#: Arm base in W: 0.42 m along +x from the hole, turned to face it (yaw pi).
X_WB_DEFAULT: Mat = make_pose((0.42, 0.0, 0.0), rpy_to_matrix(0.0, 0.0, math.pi))
#: Hole mouth centre (T origin) in W, for every fixture orientation.
P_WT_ORIGIN: tuple[float, float, float] = (0.0, 0.0, 0.16)
#: Contact stiffness (N/m) and damping (N s/m) of shaft and block.
CONTACT_STIFFNESS_N_M = 1.0e5
CONTACT_DAMPING_N_S_M = 100.0
#: Joint indices of the six revolute joints of xarm6_robot.urdf, and its flange link.
ARM_JOINTS: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
FLANGE_LINK = 6
#: The shaft is one more link of the arm, fixed to the flange.
SHAFT_LINK = 7
ARM_URDF = "xarm/xarm6_robot.urdf"


def working_frame_T(kb: Mapping[str, Any]) -> Mat:
    """The working frame K in T, ``X_TK``, from the knowledge base's direction axes.

    K's x, y, z are the axes of d1, d3, d2 (``direction_axes_T``); without
    them (an older knowledge base) K is T.

    Raises:
        SimError: The axes are not a right-handed orthonormal frame.
    """
    axes = kb.get("direction_axes_T")
    if not axes:
        return np.eye(4)
    R = np.column_stack([np.asarray(axes[d], dtype=float) for d in ("d1", "d3", "d2")])
    if not (np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0.0):
        raise SimError(f"direction axes {axes} are not a right-handed frame")
    return make_pose((0.0, 0.0, 0.0), R)


def arm_with_shaft_urdf(spec: PartSpecs) -> str:
    """The xArm6 URDF text with the shaft added as a link fixed to the flange.

    The shaft link's frame is the flange frame; the shaft (a box) extends
    from the flange face along the flange's +z. Mesh paths are made absolute
    so the text can be loaded from any directory.
    """
    root = Path(pybullet_data.getDataPath()) / "xarm"
    text = (root / "xarm6_robot.urdf").read_text()
    text = text.replace("package://xarm_description/", f"{root / 'xarm_description'}/")
    s, L, m = spec.shaft_side_m, spec.shaft_length_m, spec.shaft_mass_kg
    ixx = m * (s * s + L * L) / 12.0
    izz = m * (2.0 * s * s) / 12.0
    box = f'<origin rpy="0 0 0" xyz="0 0 {0.5 * L:.9f}"/><geometry><box size="{s:.9f} {s:.9f} {L:.9f}"/></geometry>'
    shaft = f"""
  <link name="shaft">
    <visual>{box}<material name="Shaft"><color rgba="0.8 0.5 0.2 1"/></material></visual>
    <collision>{box}</collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 {0.5 * L:.9f}"/><mass value="{m:.9f}"/>
      <inertia ixx="{ixx:.6e}" ixy="0" ixz="0" iyy="{ixx:.6e}" iyz="0" izz="{izz:.6e}"/></inertial>
  </link>
  <joint name="shaft_joint" type="fixed">
    <parent link="link6"/><child link="shaft"/><origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
"""
    end = text.rindex("</robot>")
    return text[:end] + shaft + text[end:]


@dataclass(frozen=True)
class ContactSample:
    """The contact wrench on the shaft at one physics step, in W's axes.

    Attributes:
        f_W: Force on the shaft, N.
        tau_W: Torque on the shaft about the world origin, N m.
    """

    f_W: Mat
    tau_W: Mat


class World:
    """The PyBullet world of one run.

    Raises:
        UnreachableTaskError: A landmark pose of the task is out of the arm's
            reach (before anything moves; bad input, exit 2).

    Args:
        scenario: The run's parameters; ``seed`` seeds the run's one generator.
        gui: Open a PyBullet GUI window instead of DIRECT.
        start_p_TTool_T: Start position of the tool in the nominal T (m);
            defaults to the knowledge base's ``approach`` landmark.
        kb: The knowledge base's part facts for this scenario, plain data
            (:data:`crs_py.interfaces.PartFacts`, built by the runtime with
            :func:`crs_py.kb.part_facts`); the simulator never starts Prolog.
        visuals: Load the arm's visual meshes. They are needed to render a
            picture (:mod:`crs_sim.render`) or to show the GUI (``gui=True``
            loads them whatever this says); without them the world builds
            about 0.1 s faster and simulates exactly the same (visual shapes
            take no part in the physics).
        kinematics: The kinematics solver the arm's placement is chosen
            with (:class:`~crs_sim.pybullet_robot.ArmKinematics`; its
            caller keeps it open for the robot library, one PyBullet
            client instead of two); by default a private one, closed
            once the arm is placed.

    Attributes:
        client: PyBullet client id.
        rng: The run's random generator (pose error first, then sensor noise).
        spec: The part dimensions.
        X_WB: Arm base pose, chosen for the fixture (:mod:`crs_sim.placement`).
        placement: The chosen placement (bearing, distance, margin score).
        X_WT: Nominal task frame (what the robot knows).
        X_WT_true: Real hole frame (part a's actual pose).
        X_WK: The working frame K of the Sensor and the Robot: the nominal T
            with its axes along the knowledge base's direction axes (T itself
            for a positive approach side, T turned half a turn about z for a
            negative one), so d1, d2, d3 are K's x, z, y.
        pos_error_T: The drawn pose error of part a along T, m.
    """

    def __init__(
        self,
        scenario: Scenario,
        gui: bool = False,
        start_p_TTool_T: tuple[float, float, float] | None = None,
        *,
        kb: PartFacts,
        visuals: bool = True,
        kinematics: "ArmKinematics | None" = None,
    ) -> None:
        self.scenario = scenario
        self.kb = kb
        #: Whether the arm has its visual meshes (pictures need them).
        self.visuals = bool(visuals or gui)
        self.spec = part_specs(kb)
        # A Scenario is validated when built: physics_hz is a whole multiple of control_hz.
        self.steps_per_tick = scenario.steps_per_tick
        self.dt_s = 1.0 / scenario.physics_hz
        self.rng = np.random.default_rng(scenario.seed)
        if gui and not display_available():
            raise SimError("gui=True needs a display, and DISPLAY is not set")
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise SimError("could not connect to PyBullet (no display for gui=True?)")
        self._closed = False
        self._steps = 0
        self.peak_contact_force_n = 0.0
        #: The contact wrench of the last step: fx, fy, fz (N), tx, ty, tz (N m) in W.
        self.last_wrench_W: tuple[float, float, float, float, float, float] = (0.0,) * 6
        cid = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        p.setTimeStep(self.dt_s, physicsClientId=cid)
        p.setPhysicsEngineParameter(numSolverIterations=50, deterministicOverlappingPairs=1, physicsClientId=cid)

        self.X_WB = X_WB_DEFAULT.copy()
        r, pt, y = (math.radians(v) for v in scenario.fixture_rpy_deg)
        self.X_WT = make_pose(P_WT_ORIGIN, rpy_to_matrix(r, pt, y))
        hw = np.abs(np.asarray(scenario.pos_error_mm, dtype=float)) * 1e-3
        self.pos_error_T = self.rng.uniform(-hw, hw)
        self.X_WT_true = self.X_WT @ translation(self.pos_error_T)
        self.X_WK = self.X_WT @ working_frame_T(kb)

        self.block = self._make_block()
        self.arm = self._load_arm(cid)
        self.X_FlangeTool = make_pose((0.0, 0.0, self.spec.shaft_length_m), rpy_to_matrix(math.pi, 0.0, 0.0))
        self.start_p_TTool_T = start_p_TTool_T or approach_point_T(kb)
        try:
            self.placement = self._place_arm(kinematics)
        except BaseException:
            self.close()
            raise
        self.X_WB = self.placement.X_WB
        self.q_start = self._initial_joints(self.placement.q_start)

    # ----------------------------------------------------------------- building
    def _make_block(self) -> int:
        """Part a as one static multibody whose frame is A: every box is a link
        fixed to a shapeless base (PyBullet ignores the frame orientations of a
        compound shape from createCollisionShapeArray, so the tilted chamfer
        boxes must be links)."""
        cid = self.client
        boxes = block_boxes(self.spec)
        grey = [0.6, 0.6, 0.65, 1.0]
        cols, viss, poss, orns = [], [], [], []
        for b in boxes:
            he = list(b.half_extents_m)
            cols.append(p.createCollisionShape(p.GEOM_BOX, halfExtents=he, physicsClientId=cid))
            viss.append(p.createVisualShape(p.GEOM_BOX, halfExtents=he, rgbaColor=grey, physicsClientId=cid))
            poss.append(list(b.p_AB_A))
            euler = (b.pitch_rad, 0.0, 0.0) if b.axis == "x" else (0.0, b.pitch_rad, 0.0)
            orns.append(list(p.getQuaternionFromEuler(euler)))
        pos, orn = pose_to_pq(self.X_WT_true)
        n = len(boxes)
        body = p.createMultiBody(
            0.0, -1, -1, pos, orn,
            linkMasses=[0.0] * n, linkCollisionShapeIndices=cols, linkVisualShapeIndices=viss,
            linkPositions=poss, linkOrientations=orns, linkInertialFramePositions=[[0.0, 0.0, 0.0]] * n,
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * n, linkParentIndices=[0] * n,
            linkJointTypes=[p.JOINT_FIXED] * n, linkJointAxis=[[0.0, 0.0, 1.0]] * n,
            physicsClientId=cid,
        )
        for link in range(-1, n):
            p.changeDynamics(
                body, link, lateralFriction=self.scenario.friction, contactStiffness=CONTACT_STIFFNESS_N_M,
                contactDamping=CONTACT_DAMPING_N_S_M, physicsClientId=cid,
            )
        # The fixture: a plate under the block (visual only, so it never touches the arm).
        bs = self.spec.block_size_m
        plate = [0.5 * bs[0] + 0.02, 0.5 * bs[1] + 0.02, 0.005]
        fvis = p.createVisualShape(p.GEOM_BOX, halfExtents=plate, rgbaColor=[0.3, 0.3, 0.35, 1.0], physicsClientId=cid)
        fpos, forn = pose_to_pq(self.X_WT_true @ translation((0.0, 0.0, -bs[2] - 0.005)))
        self.fixture = p.createMultiBody(0.0, -1, fvis, fpos, forn, physicsClientId=cid)
        return int(body)

    def _load_arm(self, cid: int) -> int:
        """Load the xArm6 with its shaft link at ``X_WB`` on client ``cid``; returns its body id.

        Raises:
            SimError: The URDF loaded without the shaft link.
        """
        pos, orn = pose_to_pq(self.X_WB)
        fd, path = tempfile.mkstemp(suffix=".urdf", prefix="crs_xarm6_")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(arm_with_shaft_urdf(self.spec))
            flags = 0 if self.visuals else p.URDF_IGNORE_VISUAL_SHAPES
            arm = p.loadURDF(path, pos, orn, useFixedBase=True, flags=flags, physicsClientId=cid)
        finally:
            os.unlink(path)
        if p.getNumJoints(arm, physicsClientId=cid) != SHAFT_LINK + 1:
            raise SimError("the arm URDF did not load with its shaft link")
        # Bullet multiplies the two bodies' friction coefficients: the shaft's is 1,
        # so the pair's coefficient is the block's, the scenario's ``friction``.
        p.changeDynamics(
            arm, SHAFT_LINK, lateralFriction=1.0, contactStiffness=CONTACT_STIFFNESS_N_M,
            contactDamping=CONTACT_DAMPING_N_S_M, physicsClientId=cid,
        )
        return int(arm)

    def task_poses(self) -> list[PathPose]:
        """The tool poses the task needs, in path order (see :mod:`crs_sim.placement`).

        The start pose (when it is not a landmark), then the knowledge base's landmarks (``approach``,
        ``work``, ``hole_edge``, ``hole_bottom``), then the hole bottom at
        the corners of part a's placement tolerance; the tool along T.
        """
        order = {"approach": 0, "work": 1, "hole_edge": 2, "hole_bottom": 3}
        marks = sorted(self.kb.get("landmarks", []), key=lambda m: order.get(str(m.get("name")), 9))
        points = [(str(m["name"]), tuple(float(v) * 1e-3 for v in m["point_mm"])) for m in marks]
        start = tuple(float(v) for v in self.start_p_TTool_T)
        same = [name for name, pt in points if np.allclose(start, pt, atol=1e-9)]
        # The start first (its solution starts the arm), named after its landmark if it is one.
        points = [(same[0] if same else "start", start)] + [pt for pt in points if pt[0] not in same[:1]]
        tol = [float(v) * 1e-3 for v in self.scenario.pos_error_mm]
        return task_poses(self.X_WT, points, tol[:2])

    def _place_arm(self, kinematics: "ArmKinematics | None") -> Placement:
        """Choose the arm base for this fixture and move the arm there (nothing is simulated yet).

        Args:
            kinematics: The solver to use (kept open), or None for a private one.

        Raises:
            UnreachableTaskError: A landmark pose is out of reach from every
                candidate base placement.
        """
        from crs_sim.pybullet_robot import ArmKinematics

        kin = ArmKinematics() if kinematics is None else kinematics
        try:
            placement = choose_base(kin, self.X_WT, self.task_poses(), self.X_FlangeTool, self._clearance)
        finally:
            if kinematics is None:
                kin.close()
        pos, orn = pose_to_pq(placement.X_WB)
        p.resetBasePositionAndOrientation(self.arm, pos, orn, physicsClientId=self.client)
        return placement

    def _clearance(self, X_WB: Mat, q: list[float]) -> float:
        """Least distance (m) between part a and the arm's links but the shaft, with the base at
        ``X_WB`` and joints ``q`` (a kinematic check before the run; up to CLEARANCE_M + 1 mm)."""
        cid = self.client
        pos, orn = pose_to_pq(X_WB)
        p.resetBasePositionAndOrientation(self.arm, pos, orn, physicsClientId=cid)
        for j, qj in zip(ARM_JOINTS, q):
            p.resetJointState(self.arm, j, qj, 0.0, physicsClientId=cid)
        reach = CLEARANCE_M + 1e-3
        least = reach
        for link in range(-1, SHAFT_LINK):
            for cp in p.getClosestPoints(self.arm, self.block, reach, linkIndexA=link, physicsClientId=cid):
                least = min(least, float(cp[8]))
        return least

    def _initial_joints(self, q: list[float]) -> list[float]:
        """Place the arm (with its shaft) at the start pose ``q``; start the joint motors there."""
        cid = self.client
        for j, qj in zip(ARM_JOINTS, q):
            p.resetJointState(self.arm, j, qj, 0.0, physicsClientId=cid)
        p.setJointMotorControlArray(
            self.arm, list(ARM_JOINTS), p.POSITION_CONTROL, targetPositions=list(q),
            forces=self.joint_efforts(), positionGains=[1.0] * 6, physicsClientId=cid,
        )
        return list(q)

    def joint_efforts(self) -> list[float]:
        """The URDF effort limits of the six arm joints, N m."""
        return [float(p.getJointInfo(self.arm, j, physicsClientId=self.client)[10]) for j in ARM_JOINTS]

    # ------------------------------------------------------------------ running
    @property
    def time_s(self) -> float:
        """Simulated time since the start, s."""
        return self._steps * self.dt_s

    def step(self) -> None:
        """One physics step; records the contact wrench on the shaft."""
        p.stepSimulation(physicsClientId=self.client)
        self._steps += 1
        w = self._contact_sums()
        self.last_wrench_W = w
        f = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        if f > self.peak_contact_force_n:
            self.peak_contact_force_n = f

    @property
    def last_contact(self) -> ContactSample:
        """The contact wrench of the last step (:attr:`last_wrench_W` as arrays)."""
        w = self.last_wrench_W
        return ContactSample(np.array(w[:3]), np.array(w[3:]))

    def contact_wrench_W(self) -> ContactSample:
        """The sum of all contact forces on the shaft, about the world origin, W's axes."""
        w = self._contact_sums()
        return ContactSample(np.array(w[:3]), np.array(w[3:]))

    def _contact_sums(self) -> tuple[float, float, float, float, float, float]:
        """:meth:`contact_wrench_W` as plain floats: fx, fy, fz (N), tx, ty, tz (N m)."""
        fx = fy = fz = tx = ty = tz = 0.0
        for cp in p.getContactPoints(bodyA=self.arm, linkIndexA=SHAFT_LINK, physicsClientId=self.client):
            # Normal along contactNormalOnB (B toward A = onto the shaft); PyBullet
            # reports the friction forces with the sign of their action on B.
            # (One unpacking of the point's 14 fields instead of 13 subscripts.)
            _, _, _, _, _, (rx, ry, rz), _, (n0, n1, n2), _, fn, f1, (a0, a1, a2), f2, (b0, b1, b2) = cp
            gx = fn * n0 - f1 * a0 - f2 * b0
            gy = fn * n1 - f1 * a1 - f2 * b1
            gz = fn * n2 - f1 * a2 - f2 * b2
            fx, fy, fz = fx + gx, fy + gy, fz + gz
            tx += ry * gz - rz * gy
            ty += rz * gx - rx * gz
            tz += rx * gy - ry * gx
        return fx, fy, fz, tx, ty, tz

    def flange_rows_W(self) -> tuple[tuple[float, ...], tuple[float, float, float]]:
        """The flange (link6) pose from the arm's joint state, ``X_WF``, as plain floats:
        its rotation (9 floats, row by row) and its position (m)."""
        ls = p.getLinkState(self.arm, FLANGE_LINK, computeForwardKinematics=True, physicsClientId=self.client)
        return p.getMatrixFromQuaternion(ls[5]), ls[4]

    def flange_pose_W(self) -> Mat:
        """The flange (link6) pose from the arm's joint state, ``X_WF`` (4x4)."""
        r, (x, y, z) = self.flange_rows_W()
        return np.array([[r[0], r[1], r[2], x], [r[3], r[4], r[5], y], [r[6], r[7], r[8], z],
                         [0.0, 0.0, 0.0, 1.0]])

    def shaft_tool_pose_W(self) -> Mat:
        """Ground truth: the real pose of the shaft-bottom centre, ``X_WTool``."""
        ls = p.getLinkState(self.arm, SHAFT_LINK, computeForwardKinematics=True, physicsClientId=self.client)
        return pose_from_pq(ls[4], ls[5]) @ self.X_FlangeTool

    def tool_in_true_T(self) -> Mat:
        """Ground truth: the shaft-bottom pose in the real hole frame."""
        return inverse(self.X_WT_true) @ self.shaft_tool_pose_W()

    def insertion_depth_m(self) -> float:
        """Ground truth: depth of the shaft-bottom centre below the hole mouth, m (negative above)."""
        return -float(self.tool_in_true_T()[2, 3])

    def inserted(self) -> bool:
        """Ground truth: the shaft bottom is within tolerance of the hole bottom, inside the hole."""
        X = self.tool_in_true_T()
        lateral = max(abs(X[0, 3]), abs(X[1, 3]))
        depth = -X[2, 3]
        return bool(
            depth >= self.spec.hole_depth_m - self.spec.insert_tolerance_m
            and lateral <= 0.5 * self.spec.hole_side_m
        )

    def close(self) -> None:
        """Disconnect from PyBullet (idempotent)."""
        if not self._closed:
            p.disconnect(physicsClientId=self.client)
            self._closed = True

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
