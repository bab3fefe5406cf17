"""How fast the simulated cell runs: control ticks per second against bare physics.

A control tick is one Sensor read, one Robot command (inverse kinematics and
motor targets) and ``physics_hz / control_hz`` physics steps, as every
controller runs it (:meth:`crs_sim.cell.Cell.tick`; the bench calls the three
parts itself to time each). Two situations are
measured, each beside the bare physics step rate (``pybullet.stepSimulation``
alone) measured in the same situation and the same process:

- ``free``: the arm moves the shaft in the air above part a (d1 and d2 in
  position mode, reversing every 50 ticks), no contact;
- ``contact``: the shaft is pressed on part a's top surface in force mode
  (d2 held at 4-6 N), one contact patch.

Wall-clock times come from :func:`time.perf_counter`; they depend on the
machine and its load, so report them with the machine's description.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as p

from crs_py.errors import InputError, SimError
from crs_py.scenario import Scenario
from crs_sim.cell import Cell

#: Free-motion speed of the bench's moves, m/s, and ticks between reversals.
FREE_SPEED_M_S = 0.01
FREE_REVERSE_TICKS = 50
#: Pressing force range of the contact bench, N.
PRESS_RANGE_N = (4.0, 6.0)
#: Contact is "made" when the d2 force exceeds this, N.
TOUCH_N = 1.0


@dataclass(frozen=True)
class Rate:
    """One situation's measurement.

    Attributes:
        ticks: Control ticks timed.
        ticks_per_s: Control ticks (sensor + command + physics) per wall second.
        bare_steps_per_s: Bare physics steps per wall second, same situation.
        steps_per_tick: Physics steps per control tick.
        control_hz: The control rate, Hz (for the real-time factor).
        mean_force_n: Mean measured contact force magnitude over the timed ticks, N.
        sensor_s: Mean wall time per tick of the Sensor read, s.
        command_s: Mean wall time per tick of the Robot command (with IK), s.
        advance_s: Mean wall time per tick of the physics advance, s.
    """

    ticks: int
    ticks_per_s: float
    bare_steps_per_s: float
    steps_per_tick: int
    control_hz: float
    mean_force_n: float
    sensor_s: float
    command_s: float
    advance_s: float

    @property
    def bare_ticks_per_s(self) -> float:
        """Control ticks per second if a tick were its physics steps alone."""
        return self.bare_steps_per_s / self.steps_per_tick

    @property
    def ratio(self) -> float:
        """``ticks_per_s / bare_ticks_per_s``: the share of a tick that is physics (<= ~1)."""
        return self.ticks_per_s / self.bare_ticks_per_s

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second (``ticks_per_s / control_hz``)."""
        return self.ticks_per_s / self.control_hz

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready numbers."""
        return {
            "ticks": self.ticks,
            "ticks_per_s": round(self.ticks_per_s, 1),
            "bare_steps_per_s": round(self.bare_steps_per_s, 1),
            "bare_ticks_per_s": round(self.bare_ticks_per_s, 1),
            "ratio": round(self.ratio, 4),
            "realtime_factor": round(self.realtime_factor, 2),
            "mean_force_n": round(self.mean_force_n, 3),
            "sensor_us": round(self.sensor_s * 1e6, 1),
            "command_us": round(self.command_s * 1e6, 1),
            "advance_us": round(self.advance_s * 1e6, 1),
        }


def _bare_steps_per_s(client: int, steps: int) -> float:
    """Bare ``stepSimulation`` rate on ``client`` over ``steps`` steps."""
    step = p.stepSimulation
    t0 = time.perf_counter()
    for _ in range(steps):
        step(physicsClientId=client)
    return steps / max(time.perf_counter() - t0, 1e-9)


def _free_command(k: int) -> dict[str, dict[str, Any]]:
    out = "up" if (k // FREE_REVERSE_TICKS) % 2 == 0 else "down"
    back = "down" if out == "up" else "up"
    return {"d1": {"mode": "position", "output": back, "speed": FREE_SPEED_M_S},
            "d2": {"mode": "position", "output": out, "speed": 0.5 * FREE_SPEED_M_S},
            "d3": {"mode": "position", "output": "hold", "speed": 0.0}}


_PRESS: dict[str, dict[str, Any]] = {
    "d2": {"mode": "force", "output": "hold", "speed": FREE_SPEED_M_S, "range": PRESS_RANGE_N},
    "d1": {"mode": "position", "output": "hold", "speed": 0.0},
    "d3": {"mode": "position", "output": "hold", "speed": 0.0},
}
_DESCEND: dict[str, dict[str, Any]] = {
    "d2": {"mode": "position", "output": "down", "speed": FREE_SPEED_M_S},
    "d1": {"mode": "position", "output": "hold", "speed": 0.0},
    "d3": {"mode": "position", "output": "hold", "speed": 0.0},
}


def _timed_ticks(cell: Cell, ticks: int, command: Any) -> tuple[float, float, tuple[float, float, float]]:
    """Run ``ticks`` control ticks as :meth:`Cell.tick` does, timing each part.

    Returns:
        Ticks per second, mean |F| (N), and the mean wall time per tick of the
        sensor read, the robot command and the physics advance (s).
    """
    forces = np.empty(ticks)
    parts = np.zeros(3)
    clock = time.perf_counter
    sensor, robot, library = cell.sensor, cell.robot, cell.library
    t0 = clock()
    for k in range(ticks):
        cmd = command(k)
        a = clock()
        reading = sensor.read()
        b = clock()
        robot.command(cmd, reading)
        c = clock()
        library.advance()
        d = clock()
        parts += (b - a, c - b, d - c)
        forces[k] = reading.force_magnitude_n
    elapsed = max(clock() - t0, 1e-9)
    per = parts / ticks
    return ticks / elapsed, float(forces.mean()), (float(per[0]), float(per[1]), float(per[2]))


def bench_sim(scenario: Scenario | None = None, ticks: int = 2000) -> dict[str, Rate]:
    """Measure the ``free`` and ``contact`` control-tick rates and bare physics.

    Args:
        scenario: The scenario (the defaults when None; its rates set the tick).
        ticks: Control ticks timed per situation (bare physics times
            ``ticks * steps_per_tick`` steps).

    Returns:
        ``{"free": Rate, "contact": Rate}``.

    Raises:
        InputError: ``ticks < 1``.
        SimError: the shaft never touched the surface while descending.
    """
    if ticks < 1:
        raise InputError(f"--ticks must be >= 1, got {ticks}")
    scenario = scenario if scenario is not None else Scenario()
    n = scenario.steps_per_tick
    results: dict[str, Rate] = {}
    cell = Cell(scenario)
    try:
        client = cell.world.client
        # Free: the shaft moves in the air above the surface.
        cell.settle(10)
        free_tps, free_f, free_parts = _timed_ticks(cell, ticks, _free_command)
        free_bare = _bare_steps_per_s(client, ticks * n)
        results["free"] = Rate(ticks, free_tps, free_bare, n, scenario.control_hz, free_f,
                               *free_parts)
        # Contact: descend until the surface pushes back, settle, then press.
        descend_ticks = int(0.1 / FREE_SPEED_M_S * scenario.control_hz)  # 10 cm at most
        for _ in range(descend_ticks):
            reading, _ = cell.tick(_DESCEND)
            if reading.F_Tool_T[2] > TOUCH_N:
                break
        else:
            raise SimError("bench: the shaft never touched the surface while descending")
        for _ in range(int(0.2 * scenario.control_hz)):
            cell.tick(_PRESS)
        contact_tps, contact_f, contact_parts = _timed_ticks(cell, ticks, lambda k: _PRESS)
        contact_bare = _bare_steps_per_s(client, ticks * n)
        results["contact"] = Rate(ticks, contact_tps, contact_bare, n,
                                  scenario.control_hz, contact_f, *contact_parts)
    finally:
        cell.close()
    return results
