"""The Robot process: task-frame commands to tool motion, with safety.

The Robot process takes, for each task-frame direction d1, d2, d3 (x, y, z of
T), a mode (``position`` or ``force``), an output (``up``, ``down``, ``hold``)
and a speed, and turns them into one Cartesian tool motion per control tick;
the robot library (one class per robot or simulator, see
:class:`crs_py.interfaces.RobotLibrary`)
turns that into joint commands by inverse kinematics.

Semantics (the contract with the automata, docs/skill-language.md section 2;
``up`` raises the measured quantity, ``down`` lowers it, ``hold`` keeps what
the automaton reached):

* position mode: ``up`` moves along +D at ``speed``, ``down`` along -D, ``hold`` stays.
* force mode (admittance through small position steps, as on a
  position-controlled industrial arm with a wrist sensor): the force along D is
  the contact reaction on the tool along +D, so ``up`` moves along -D (toward
  the obstacle) and ``down`` along +D, at a rate ``admittance * |mid - F|``
  clipped to ``[min_speed, speed]`` (``mid`` the middle of the range). ``up``
  goes on until the force is ``beyond_range_n`` *above* the range (so a
  ``_to_m`` primitive sees ``more`` on consecutive readings), ``down`` until it
  is ``beyond_range_n`` below it (or the contact is lost). ``hold`` keeps the
  force on the side of the range where it is: inside, servo to ``mid``; above,
  servo to ``hi + beyond_range_n``; below, servo to ``lo - beyond_range_n``
  when that is a contact force, else stay still.
* a direction nobody commands is compliant to zero force (a small
  admittance), and the tool orientation is held at its nominal orientation in T.

Safety: in contact, motion into the obstacle is capped at
``contact_speed_m_s`` (so the force climbs by at most a few newtons per tick).
Every tick the predictive force guard (:class:`crs_py.safety.ForceGuard`)
screens the reading (a spike is treated as a dropout) and predicts the
contact force at the end of the tick from the measured stiffness and the
commanded motion: in free space it slows the motion so that an obstacle met
now stays under the limit, in contact it stops before the prediction passes
``stop_fraction * force_limit_n``. On a stop, or when a commanded pose leaves
the workspace box, the robot backs off (force) or holds (workspace) and
raises :class:`~crs_py.errors.SafetyStop`; the stop is latched until
:meth:`Robot.clear_stop`. An unreachable pose raises
:class:`~crs_py.errors.UnreachablePoseError` from the library.

One control tick (with ``crs_sim``; ``N = physics_hz / control_hz``)::

    from crs_py.scenario import Scenario
    from crs_py.rig import Cell

    cell = Cell(Scenario(seed=1))
    cell.sensor.set_ranges({"d2/force": (3.0, 7.0), "d2/position": (-1e-3, 1e-3)})
    reading = cell.sensor.read()                 # Sensor process
    cell.robot.command(                           # Robot process
        {"d2": {"mode": "force", "output": "up", "speed": 0.01, "range": (3.0, 7.0)}},
        reading,
    )
    cell.library.advance()                        # N physics steps
    cell.close()

(:meth:`crs_py.rig.Cell.tick` does the three in one call.)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crs_py.errors import ParameterError, SafetyStop
from crs_py.frames import AXIS, TaskFrames
from crs_py.interfaces import AxisCommand, RobotLibrary, SensorReading
from crs_py.safety import V3, ForceGuard, GuardConfig
from crs_py.scenario import STOP_FRACTION

Mat = NDArray[np.float64]

@dataclass
class RobotStatus:
    """What the Robot process did in one tick.

    Attributes:
        v_T: Commanded tool velocity in T, m/s.
        p_cmd_T: Commanded tool position in T after the tick, m.
    """

    v_T: Mat
    p_cmd_T: Mat


class Robot:
    """The Robot process: task-frame commands to tool motion, with safety.

    Args:
        library: The backend.
        frames: The coordinate transformation state (nominal T).
        force_limit_n: Hard force limit, N (required: its one default is
            :attr:`crs_py.scenario.Scenario.force_limit_n`).
        stop_fraction: The guard stops before its predicted force passes this
            fraction of the limit (:attr:`GuardConfig.guard_fraction`).
        admittance_m_s_n: Force-mode gain, m/s per N of force error.
        compliance_m_s_n: Gain of the compliance of uncommanded directions, m/s per N.
        compliance_deadband_n: Forces below this do not move an uncommanded
            direction (sensor noise and static friction would make it creep).
        min_speed_m_s: Smallest force-mode ``up``/``down`` speed, m/s.
        beyond_range_n: How far past the range's bound force-mode ``up`` and
            ``down`` take the force (and ``hold`` keeps it), N; the target is
            kept at least this far under the safety stop.
        contact_speed_m_s: Largest speed into an obstacle once in contact, m/s.
        max_speed_m_s: Largest commanded speed of any direction, m/s (an
            impact from free space at this speed stays under the force limit).
        contact_force_n: Force magnitude above which the tool is in contact, N.
        workspace_T: Per axis of T, ``(min, max)`` of the commanded tool position, m.
        guard: The force guard's other parameters (:class:`crs_py.safety.GuardConfig`).
    """

    def __init__(
        self,
        library: RobotLibrary,
        frames: TaskFrames,
        *,
        force_limit_n: float,
        stop_fraction: float = STOP_FRACTION,
        admittance_m_s_n: float = 5e-4,
        compliance_m_s_n: float = 1.0e-3,
        compliance_deadband_n: float = 1.0,
        min_speed_m_s: float = 0.5e-3,
        beyond_range_n: float = 1.0,
        contact_speed_m_s: float = 2.5e-3,
        max_speed_m_s: float = 0.02,
        contact_force_n: float = 1.0,
        workspace_T: tuple[tuple[float, float], ...] = ((-0.08, 0.08), (-0.08, 0.08), (-0.07, 0.15)),
        guard: GuardConfig | None = None,
    ) -> None:
        if not force_limit_n > 0.0:
            raise ParameterError("force_limit_n", f"must be > 0, got {force_limit_n}")
        if not 0.0 < stop_fraction <= 1.0:
            raise ParameterError("stop_fraction", f"must be in (0, 1], got {stop_fraction}")
        self.library = library
        self.frames = frames
        self.force_limit_n = float(force_limit_n)
        self.stop_force_n = float(force_limit_n) * stop_fraction
        self.admittance = float(admittance_m_s_n)
        self.compliance = float(compliance_m_s_n)
        self.deadband = float(compliance_deadband_n)
        self.min_speed = float(min_speed_m_s)
        if not beyond_range_n >= 0.0:
            raise ParameterError("beyond_range_n", f"must be >= 0, got {beyond_range_n}")
        self.beyond = float(beyond_range_n)
        self.contact_force_n = float(contact_force_n)
        self.max_speed = float(max_speed_m_s)
        self.workspace_T = np.array(workspace_T, dtype=float)
        self._workspace = tuple((float(lo), float(hi)) for lo, hi in self.workspace_T.tolist())
        X_TTool = frames.tool_in_T(library.read_tool_pose())
        self._R_TTool = X_TTool[:3, :3].copy()
        #: The commanded tool position in T as plain floats (see :attr:`p_cmd_T`), m.
        self._p: V3 = (float(X_TTool[0, 3]), float(X_TTool[1, 3]), float(X_TTool[2, 3]))
        # The commanded tool pose in B is X_BT X_TTool with the orientation fixed:
        # its rotation R_BT R_TTool once, its position R_BT p + p_BT per tick in floats.
        X_BT = frames.X_BT
        #: That rotation as 9 plain floats, row by row (the tool's commanded orientation in B).
        self._R_BTool0: list[float] = (X_BT[:3, :3] @ self._R_TTool).ravel().tolist()
        self._R_BT_rows = tuple(tuple(float(v) for v in row) for row in X_BT[:3, :3].tolist())
        self._p_BT = (float(X_BT[0, 3]), float(X_BT[1, 3]), float(X_BT[2, 3]))
        self.contact_speed = float(contact_speed_m_s)
        self.stopped: str = ""
        cfg = dataclasses.replace(guard or GuardConfig(), guard_fraction=stop_fraction)
        #: The predictive force guard (see :mod:`crs_py.safety`).
        self.guard = ForceGuard(self.force_limit_n, library.dt_s,
                                contact_force_n=self.contact_force_n, config=cfg)
        self._screened: tuple[SensorReading, SensorReading] | None = None
        self._held = False
        #: The last commands parsed: (limits, a copy of the commands, parsed).
        self._parsed: tuple[tuple[float, float], dict[str, Any], dict[str, AxisCommand]] | None = None

    @property
    def p_cmd_T(self) -> Mat:
        """The commanded tool position in T, m (a new array)."""
        return np.array(self._p)

    @p_cmd_T.setter
    def p_cmd_T(self, p_T: Mat) -> None:
        self._p = (float(p_T[0]), float(p_T[1]), float(p_T[2]))

    def clear_stop(self) -> None:
        """Release a latched safety stop."""
        self.stopped = ""
        self.guard.reset()

    def set_noise(self, sigma_n: float, contact_force_n: float) -> None:
        """Take the tare's noise estimate: the guard's noise band and the contact threshold.

        Args:
            sigma_n: Standard deviation of the force noise per axis, N.
            contact_force_n: Force magnitude above which the tool is in contact, N.
        """
        self.contact_force_n = float(contact_force_n)
        self.guard.set_noise(sigma_n, self.contact_force_n)

    def screen(self, reading: SensorReading) -> SensorReading:
        """The reading as the force guard believes it: a refused spike is a dropout.

        Call at most once per tick, with the tick's fresh reading; pass the
        returned reading to :meth:`command` (which screens a reading it has
        not seen itself). A reading held for confirmation comes back with
        ``valid=False`` (its wrench and qualitative values are kept for the
        trace) and the robot holds still that tick.
        """
        if self._screened is not None and reading is self._screened[1]:
            return reading
        fx, fy, fz, _, _, _ = reading.F_Tool_T_floats
        ok = self.guard.screen3((fx, fy, fz), reading.valid, self._p)
        out = reading if ok == reading.valid else dataclasses.replace(reading, valid=False)
        self._screened = (reading, out)
        self._held = ok != reading.valid
        return out

    def cap_push(self, v_T: Mat, F_T: Mat) -> Mat:
        """Limit the speed into a touched obstacle to ``contact_speed``.

        In contact (|F| above ``contact_force_n``), the component of the
        velocity against the contact force (into the obstacle) is clipped, so
        the force climbs at most ``k * contact_speed * dt`` per tick and the
        stop trips before the limit.
        """
        v = (float(v_T[0]), float(v_T[1]), float(v_T[2]))
        out = self._cap_push3(v, (float(F_T[0]), float(F_T[1]), float(F_T[2])))
        return v_T if out is v else np.array(out)

    def _cap_push3(self, v_T: V3, F_T: V3) -> V3:
        """:meth:`cap_push` on plain 3-tuples (m/s, N); ``v_T`` itself when not capped."""
        fx, fy, fz = F_T
        magnitude = math.sqrt(fx * fx + fy * fy + fz * fz)
        if magnitude <= self.contact_force_n:
            return v_T
        nx, ny, nz = fx / magnitude, fy / magnitude, fz / magnitude  # points away from the obstacle
        into = -(v_T[0] * nx + v_T[1] * ny + v_T[2] * nz)
        if into <= self.contact_speed:
            return v_T
        c = into - self.contact_speed
        return (v_T[0] + c * nx, v_T[1] + c * ny, v_T[2] + c * nz)

    def comply(self, force_n: float) -> float:
        """The speed along +D of an uncommanded direction under force ``force_n``, m/s."""
        excess = abs(force_n) - self.deadband
        if excess <= 0.0:
            return 0.0
        return self.compliance * (excess if force_n > 0.0 else -excess)

    def axis_speed(self, cmd: AxisCommand, force_n: float) -> float:
        """The signed speed along +D for one direction's command, m/s.

        Raises:
            ParameterError: A force command without a range (one that did not
                come through :meth:`AxisCommand.parse`).
        """
        if cmd.mode == "position":
            out = cmd.output
            return cmd.speed if out == "up" else -cmd.speed if out == "down" else 0.0
        if cmd.range is None:
            raise ParameterError("range", "a force command needs range=(lo, hi) in N")
        lo, hi = cmd.range
        mid = 0.5 * (lo + hi)
        fastest = max(cmd.speed, 0.0)
        slowest = min(self.min_speed, fastest)
        # Past the bound by ``beyond``, but never up to the safety stop.
        above = min(hi + self.beyond, self.stop_force_n - self.beyond)
        below = lo - self.beyond
        if cmd.output == "up":
            if force_n >= above:
                return 0.0  # far enough above the range: never raise further
            return -min(max(self.admittance * (mid - force_n), slowest), fastest)
        if cmd.output == "down":
            if force_n <= below:
                return 0.0
            return min(max(self.admittance * (force_n - mid), slowest), fastest)
        if force_n > hi:
            target = max(above, hi)
        elif force_n < lo:
            if below <= 0.0:
                return 0.0  # below the range with (almost) no contact: stay
            target = below
        else:
            target = mid
        return -min(max(self.admittance * (target - force_n), -fastest), fastest)

    def command(
        self,
        commands: Mapping[str, "AxisCommand | Mapping[str, Any]"],
        reading: SensorReading,
    ) -> RobotStatus:
        """Turn one tick's per-direction commands into a tool motion.

        Args:
            commands: Per direction ``"d1"``, ``"d2"``, ``"d3"`` an
                :class:`AxisCommand` or a mapping with its fields.
            reading: This tick's sensor reading (forces in T).

        Returns:
            The commanded velocity and position in T.

        Raises:
            ParameterError: A bad direction or command.
            SafetyStop: Force limit or workspace limit (latched).
            UnreachablePoseError: Inverse kinematics failed.
        """
        parsed = self._parse_commands(commands)
        if self.stopped:
            raise SafetyStop(self.stopped, "robot is stopped; clear_stop() first")
        if self._screened is None or reading is not self._screened[1]:
            reading = self.screen(reading)
        self._screened = None
        held, self._held = self._held, False
        # Plain floats on this path: numpy costs 1-5 us an operation on 3-vectors.
        fx, fy, fz, _, _, _ = reading.F_Tool_T_floats
        F_list = [fx, fy, fz]
        dt = self.library.dt_s
        valid = reading.valid
        v3 = [0.0, 0.0, 0.0]
        for direction, i in AXIS.items():
            cmd = parsed.get(direction)
            if cmd is None:
                v3[i] = self.comply(F_list[i]) if valid else 0.0
            elif cmd.mode == "force" and not valid:
                v3[i] = 0.0  # no force reading this tick: hold
            else:
                v3[i] = self.axis_speed(cmd, F_list[i])
        v: V3 = (v3[0], v3[1], v3[2])
        if valid:
            v = self._cap_push3(v, (fx, fy, fz))
        if held:
            v = (0.0, 0.0, 0.0)  # a reading held for confirmation: hold still until it is
        v, _, stop = self.guard.govern3(v, self._p)
        if stop:
            n = self.guard.backoff_direction(self.p_cmd_T)
            back = self.guard.backoff_distance_m()
            self.p_cmd_T = self.p_cmd_T + n * back
            self._move()
            self.stopped = "force_limit"
            raise SafetyStop(
                "force_limit",
                f"{stop}; backed off {back * 1e3:.2f} mm",
            )
        px, py, pz = self._p
        p_new = (px + v[0] * dt, py + v[1] * dt, pz + v[2] * dt)
        if any(not lo <= x <= hi for x, (lo, hi) in zip(p_new, self._workspace)):
            self.stopped = "workspace"
            raise SafetyStop(
                "workspace",
                f"commanded tool position {np.round(np.array(p_new) * 1e3, 2).tolist()} mm in T"
                f" leaves the workspace {np.round(self.workspace_T * 1e3, 1).tolist()} mm",
            )
        self._p = p_new
        self._move()
        return RobotStatus(np.array(v), np.array(p_new))

    def _parse_commands(
        self, commands: Mapping[str, "AxisCommand | Mapping[str, Any]"]
    ) -> dict[str, AxisCommand]:
        """The checked commands of :meth:`command`; the last tick's when equal.

        Raises:
            ParameterError: A bad direction or command.
        """
        key = (self.max_speed, self.stop_force_n)
        cached = self._parsed
        if cached is not None and cached[0] == key and cached[1] == commands:
            return cached[2]
        parsed: dict[str, AxisCommand] = {}
        for direction, value in commands.items():
            if direction not in AXIS:
                raise ParameterError("direction", f"must be d1|d2|d3, got {direction!r}")
            parsed[direction] = AxisCommand.parse(direction, value)
            if parsed[direction].speed > self.max_speed:
                raise ParameterError(
                    direction,
                    f"speed {parsed[direction].speed} m/s exceeds the robot's {self.max_speed} m/s",
                )
            if parsed[direction].mode == "force":
                rng = parsed[direction].range
                assert rng is not None
                if rng[1] >= self.stop_force_n:
                    raise ParameterError(
                        direction,
                        f"force range {rng} N reaches the safety stop at {self.stop_force_n:.1f} N",
                    )
        # A copy, so that a caller's later change of its dicts is not missed.
        copy = {d: v if isinstance(v, AxisCommand) else dict(v) for d, v in commands.items()}
        self._parsed = (key, copy, parsed)
        return parsed

    def move_to(self, p_T: NDArray[np.float64]) -> None:
        """Set the commanded tool position in T directly (no motion limit; free space only)."""
        self.p_cmd_T = np.array(p_T, dtype=float)
        self._move()

    def _move(self) -> None:
        """Command the library to the tool pose at :attr:`p_cmd_T` (nominal orientation), in B.

        ``frames.tool_in_B(make_pose(p_cmd_T, R_TTool))`` with the fixed
        rotation taken once and the position in plain floats.
        """
        px, py, pz = self._p
        (a, b, c), (d, e, f), (g, h, i) = self._R_BT_rows
        tx, ty, tz = self._p_BT
        r = self._R_BTool0
        self.library.move_tool_rows([r[0], r[1], r[2], a * px + b * py + c * pz + tx,
                                     r[3], r[4], r[5], d * px + e * py + f * pz + ty,
                                     r[6], r[7], r[8], g * px + h * py + i * pz + tz])
