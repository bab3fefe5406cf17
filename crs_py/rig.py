"""The rig: a robot library wired to the Sensor and Robot processes for one run.

:class:`Rig` is generic: it takes any :class:`~crs_py.interfaces.RobotLibrary`
(a simulator, a real robot's driver) and the task frames, and builds the
Sensor and Robot processes on it. :class:`Cell` is the rig of the simulated
work cell: a :class:`crs_sim.world.World` and its
:class:`crs_sim.pybullet_robot.PyBulletRobot`, built from the knowledge base's
part facts (read by the runtime, so the simulator never starts Prolog).

One control tick = Sensor read + Robot command + one control period of the
library (N physics steps in the simulator)::

    cell = Cell(Scenario(seed=3))
    reading, status = cell.tick({"d2": {"mode": "position", "output": "down", "speed": 0.01}})
    cell.close()
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from crs_py.frames import TaskFrames
from crs_py.interfaces import AxisCommand, PartFacts, RobotLibrary, SensorReading
from crs_py.robot import Robot, RobotStatus
from crs_py.scenario import Scenario
from crs_py.sensor import Sensor

if TYPE_CHECKING:
    from crs_sim.world import World


class Rig:
    """A robot library and the Sensor and Robot processes driving it.

    Args:
        library: The robot library (backend).
        frames: Coordinate transformation state (the task frame, turned to
            the directions' senses).
        force_limit_n: The Robot process's hard force limit, N.
        on_close: Called by :meth:`close` after the library is closed
            (e.g. to close a simulated world).

    Attributes:
        library: The robot library.
        frames: The coordinate transformation state.
        sensor: The Sensor process.
        robot: The Robot process.
    """

    def __init__(
        self,
        library: RobotLibrary,
        frames: TaskFrames,
        *,
        force_limit_n: float,
        on_close: Callable[[], None] | None = None,
    ) -> None:
        self.library = library
        self.frames = frames
        self._on_close = on_close
        self.sensor = Sensor(self.library, self.frames)
        self.robot = Robot(self.library, self.frames, force_limit_n=force_limit_n)

    def tick(
        self, commands: Mapping[str, "AxisCommand | Mapping[str, Any]"]
    ) -> tuple[SensorReading, RobotStatus]:
        """One control tick: read, command, let the control period pass.

        Raises:
            SafetyStop, UnreachablePoseError, SensorFault, ParameterError: see the processes.
        """
        reading = self.sensor.read()
        status = self.robot.command(commands, reading)
        self.library.advance()
        return reading, status

    def settle(self, ticks: int) -> None:
        """Let ``ticks`` control periods pass without commanding."""
        for _ in range(ticks):
            self.library.advance()

    def close(self) -> None:
        """Release the library (and whatever ``on_close`` releases)."""
        self.library.close()
        if self._on_close is not None:
            self._on_close()


class Cell(Rig):
    """The simulated work cell: world, PyBullet robot library, frames and processes.

    Args:
        scenario: The run's parameters.
        gui: Open a PyBullet window.
        start_p_TTool_T: Tool start position in the nominal T, m (default: the approach landmark).
        kb: The knowledge base's part facts (:func:`crs_py.kb.part_facts`);
            read from a Session of its own when not given (pass them when a
            Session is open).
        visuals: Load the arm's visual meshes, which pictures of the run
            need (``World(visuals=...)``); False builds the cell faster.

    Attributes:
        world: The simulated world (ground truth).
        library: The robot library (PyBullet backend).
        frames: Coordinate transformation state (the nominal task frame,
            turned to the directions' senses: ``World.X_WK``).
        sensor: The Sensor process.
        robot: The Robot process.
    """

    def __init__(
        self,
        scenario: Scenario,
        gui: bool = False,
        start_p_TTool_T: tuple[float, float, float] | None = None,
        kb: PartFacts | None = None,
        visuals: bool = True,
    ) -> None:
        from crs_sim.pybullet_robot import ArmKinematics, PyBulletRobot
        from crs_sim.world import World

        if kb is None:
            from crs_py.kb import part_facts

            kb = part_facts(scenario)
        # One kinematics client places the arm and then serves the robot library.
        kin = ArmKinematics()
        try:
            self.world: World = World(scenario, gui=gui, start_p_TTool_T=start_p_TTool_T, kb=kb,
                                      visuals=visuals, kinematics=kin)
        except BaseException:
            kin.close()
            raise
        try:
            library = PyBulletRobot(self.world, kinematics=kin)
            # The Sensor and the Robot work in K: T with the directions' senses.
            frames = TaskFrames(self.world.X_WB.copy(), self.world.X_WK.copy())
            super().__init__(library, frames, force_limit_n=scenario.force_limit_n,
                             on_close=self.world.close)
        except BaseException:
            kin.close()
            self.world.close()
            raise
        self.library: PyBulletRobot = library
