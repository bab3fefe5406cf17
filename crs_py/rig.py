"""A work cell: world, robot library, frames, Sensor and Robot processes of one run.

One control tick = Sensor read + Robot command + N physics steps::

    cell = Cell(Scenario(seed=3))
    reading, status = cell.tick({"d2": {"mode": "position", "output": "down", "speed": 0.01}})
    cell.close()
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from crs_py.frames import TaskFrames
from crs_py.interfaces import AxisCommand, SensorReading
from crs_py.robot import Robot, RobotStatus
from crs_py.scenario import Scenario
from crs_py.sensor import Sensor
from crs_sim.pybullet_robot import PyBulletRobot
from crs_sim.world import World


class Cell:
    """Everything one run needs, wired together.

    Args:
        scenario: The run's parameters.
        gui: Open a PyBullet window.
        start_p_TTool_T: Tool start position in the nominal T, m (default: the approach landmark).
        kb: The knowledge base's part facts (see :class:`crs_sim.world.World`).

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
        kb: Mapping[str, Any] | None = None,
    ) -> None:
        self.world = World(scenario, gui=gui, start_p_TTool_T=start_p_TTool_T, kb=kb)
        try:
            self.library = PyBulletRobot(self.world)
            # The Sensor and the Robot work in K: T with the directions' senses.
            self.frames = TaskFrames(self.world.X_WB.copy(), self.world.X_WK.copy())
            self.sensor = Sensor(self.library, self.frames)
            self.robot = Robot(self.library, self.frames, force_limit_n=scenario.force_limit_n)
        except BaseException:
            self.world.close()
            raise

    def tick(
        self, commands: Mapping[str, "AxisCommand | Mapping[str, Any]"]
    ) -> tuple[SensorReading, RobotStatus]:
        """One control tick: read, command, step the physics.

        Raises:
            SafetyStop, UnreachablePoseError, SensorFault, ParameterError: see the processes.
        """
        reading = self.sensor.read()
        status = self.robot.command(commands, reading)
        self.library.advance()
        return reading, status

    def settle(self, ticks: int) -> None:
        """Step the physics for ``ticks`` control periods without commanding."""
        for _ in range(ticks):
            self.library.advance()

    def close(self) -> None:
        """Release every PyBullet client."""
        self.library.close()
        self.world.close()
