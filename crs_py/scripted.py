"""The hand-written baseline controller: plain Python, no Prolog.

Touch down beside the hole (the approach landmark, on +x of T), slide along -x
while pressing (force control along d2) until the shaft drops into the chamfer,
then push in to the bottom with lateral compliance. It proves the world can be
solved and is the baseline the Prolog runtime is measured against.

Success is judged from the world's ground truth (:meth:`World.inserted`),
never from what the controller believes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from crs_py.errors import ParameterError, SafetyStop, SensorFault, UnreachablePoseError
from crs_py.outcome import Outcome
from crs_py.scenario import Scenario
from crs_py.interfaces import SensorReading
from crs_py.trace import Observer, RunResult, Step, TickRecord, observer_renders
from crs_py.rig import Cell


@dataclass(frozen=True)
class ScriptedGains:
    """Set points of the baseline controller (SI).

    Attributes:
        approach_speed_m_s: Speed toward the surface near it (and of force servoing).
        free_speed_m_s: Speed toward the surface while farther than ``free_margin_m``
            above where it could be (nominal surface plus the z error bound).
        free_margin_m: See ``free_speed_m_s``.
        contact_n: Force along d2 that counts as touching.
        press_range_n: Force range held along d2 while touching and sliding.
        slide_speed_m_s: Speed along -d1 while sliding toward the hole.
        drop_m: A fall below the touched surface by this much ends the slide.
        wall_n: A reaction along +d1 above this ends the slide (the far wall).
        insert_range_n: Force range along d2 that ends the insertion at the bottom.
        insert_speed_m_s: Largest speed into the hole.
        settle_ticks: Ticks the force must stay in range to count as settled.
    """

    approach_speed_m_s: float = 0.005
    free_speed_m_s: float = 0.02
    free_margin_m: float = 2e-3
    contact_n: float = 1.5
    press_range_n: tuple[float, float] = (4.0, 6.0)
    slide_speed_m_s: float = 0.008
    drop_m: float = 0.3e-3
    wall_n: float = 6.0
    insert_range_n: tuple[float, float] = (8.0, 12.0)
    insert_speed_m_s: float = 0.02
    settle_ticks: int = 15


class _Run:
    """One scripted run's state: the cell, the trace, the timeline."""

    def __init__(
        self, scenario: Scenario, trace: bool, observer: Observer | None, gui: bool, time_limit_s: float
    ) -> None:
        self.cell = Cell(scenario, gui=gui, visuals=gui or observer_renders(observer))
        self.trace_on = trace
        self.observer = observer
        self.time_limit_s = time_limit_s
        self.records: list[TickRecord] = []
        self.steps: list[Step] = []
        self.peak = 0.0
        self.process = ""
        self.t_start = 0.0

    def tick(self, commands: Mapping[str, Mapping[str, Any]]) -> SensorReading:
        cell = self.cell
        if cell.world.time_s >= self.time_limit_s:
            raise TimeoutError(self.process)
        reading, _ = cell.tick(commands)
        if reading.valid:
            self.peak = max(self.peak, reading.force_magnitude_n)
        if self.trace_on or self.observer is not None:
            rec = TickRecord.from_reading(cell.world.time_s, reading, commands, self.process)
            if self.trace_on:
                self.records.append(rec)
            if self.observer is not None:
                self.observer(cell.world, rec)
        return reading

    def begin(self, process: str) -> None:
        self.process = process
        self.t_start = self.cell.world.time_s

    def end(self, final: str) -> None:
        self.steps.append(Step(self.process, Outcome.word(final), self.t_start, self.cell.world.time_s))


def _force(rng: tuple[float, float], speed: float, output: str = "hold") -> dict[str, Any]:
    return {"mode": "force", "output": output, "speed": speed, "range": rng}


def _servo(rng: tuple[float, float], speed: float, r: SensorReading) -> dict[str, Any]:
    """A force command that brings the force along d2 into ``rng`` (N) and keeps it there.

    The Robot's ``hold`` keeps the side of the range the force is on (the
    contract of the automata, docs/skill-language.md), so a hand-written servo
    asks for ``up`` below the range, ``down`` above it and ``hold`` inside.
    """
    f = float(r.F_Tool_T[2]) if r.valid else 0.5 * (rng[0] + rng[1])
    output = "up" if f < rng[0] else "down" if f > rng[1] else "hold"
    return _force(rng, speed, output)


def _position(output: str, speed: float) -> dict[str, Any]:
    return {"mode": "position", "output": output, "speed": speed}


def _touch(run: _Run, g: ScriptedGains, z_slow: float) -> float:
    """Approach in position mode until contact, then servo the press force; returns z_touch.

    Above ``z_slow`` (in T) the approach runs at the free-space speed.
    """
    hold = _position("hold", 0.0)
    run.cell.sensor.set_ranges({"d2/force": g.press_range_n})
    r = run.cell.sensor.read()
    while True:
        speed = g.free_speed_m_s if r.p_TTool_T[2] > z_slow else g.approach_speed_m_s
        r = run.tick({"d1": hold, "d3": hold, "d2": _position("down", speed)})
        if r.valid and r.F_Tool_T[2] > g.contact_n:
            break
    settled = 0
    lo, hi = g.press_range_n
    while settled < g.settle_ticks:
        r = run.tick({"d1": hold, "d3": hold, "d2": _servo(g.press_range_n, g.approach_speed_m_s, r)})
        settled = settled + 1 if r.valid and lo <= r.F_Tool_T[2] <= hi else 0
    return float(r.p_TTool_T[2])


def _fit(run: _Run, g: ScriptedGains, z_touch: float, x_stop: float, drop: float) -> bool:
    """Slide along -x while pressing until the shaft starts to drop into the chamfer.

    The shaft has dropped when it is ``drop`` below the touched surface, or
    when the far side pushes back along +x on two readings in a row (it reached
    the hole's -x wall).
    """
    r = run.cell.sensor.read()
    pushed = 0  # consecutive readings of the far wall: a lone stick-slip jolt is not the wall
    while True:
        r = run.tick({"d1": _position("down", g.slide_speed_m_s),
                      "d2": _servo(g.press_range_n, g.approach_speed_m_s, r)})
        pushed = pushed + 1 if r.valid and r.F_Tool_T[0] > g.wall_n else 0
        if r.p_TTool_T[2] < z_touch - drop or pushed >= 2:
            return True
        if r.p_TTool_T[0] < x_stop:
            return False


def _insert(run: _Run, g: ScriptedGains, z_bottom: float) -> None:
    """Push along -d2 in force mode (d1, d3 compliant) until the force settles near the bottom.

    ``z_bottom`` is where the controller believes the bottom is (touched
    surface minus the hole depth); the force must settle within 1 mm of it.
    """
    run.cell.sensor.set_ranges({"d2/force": g.insert_range_n})
    lo, _ = g.insert_range_n
    settled = 0
    r = run.cell.sensor.read()
    while settled < g.settle_ticks:
        r = run.tick({"d2": _servo(g.insert_range_n, g.insert_speed_m_s, r)})
        deep = r.p_TTool_T[2] < z_bottom + 1e-3
        settled = settled + 1 if r.valid and deep and lo <= r.F_Tool_T[2] else 0


def run_scripted(
    scenario: Scenario,
    *,
    trace: bool = True,
    observer: Observer | None = None,
    gui: bool = False,
    time_limit_s: float = 20.0,
    gains: ScriptedGains = ScriptedGains(),
) -> RunResult:
    """Run the baseline peg-in-hole controller once.

    Args:
        scenario: The run's parameters (seeded).
        trace: Keep one :class:`TickRecord` per control tick.
        observer: Called after every tick with the world and the tick's record
            (e.g. to render frames).
        gui: Open a PyBullet window.
        time_limit_s: Simulated-time budget, s.
        gains: The controller's set points.

    Returns:
        The result; ``success`` and ``insertion_depth_mm`` come from the world's
        ground truth. ``reason`` is ``"inserted"``, ``"missed"`` (slid past the
        hole), ``"not_inserted"`` (stopped short of the bottom), ``"timeout"``,
        ``"force_limit"``, ``"workspace"``, ``"unreachable"`` or ``"sensor_fault"``.

    Raises:
        ParameterError: An ``approach_side`` along y (the script slides along d1).
    """
    if scenario.approach_side not in ("+x", "-x"):
        raise ParameterError(
            "approach_side", f"the scripted controller slides along d1 (+x or -x), not from "
                             f"{scenario.approach_side} (use --controller crs)")
    run = _Run(scenario, trace, observer, gui, time_limit_s)
    world = run.cell.world
    spec = world.spec
    reason = ""
    try:
        try:
            run.begin("touch")
            z_touch = _touch(run, gains, abs(scenario.pos_error_mm[2]) * 1e-3 + gains.free_margin_m)
            run.end("ok")
            run.begin("fit")
            x_stop = -(0.5 * spec.hole_side_m + spec.chamfer_m + 0.5 * spec.shaft_side_m + 2e-3
                       + abs(scenario.pos_error_mm[0]) * 1e-3)
            dropped = _fit(run, gains, z_touch, x_stop, gains.drop_m)
            run.end("ok" if dropped else "fail")
            if not dropped:
                reason = "missed"
            else:
                run.begin("insert")
                _insert(run, gains, z_touch - spec.hole_depth_m)
                run.end("ok")
        except TimeoutError:
            run.end("fail")
            reason = "timeout"
        except SafetyStop as exc:
            run.end("fail")
            reason = exc.reason
        except UnreachablePoseError:
            run.end("fail")
            reason = "unreachable"
        except SensorFault:
            run.end("fail")
            reason = "sensor_fault"
        success = world.inserted()
        if not reason:
            reason = "inserted" if success else "not_inserted"
        return RunResult(
            success=success,
            reason=Outcome.word(reason),
            sim_time_s=world.time_s,
            peak_force_n=run.peak,
            peak_true_force_n=run.cell.world.peak_contact_force_n,
            insertion_depth_mm=world.insertion_depth_m() * 1e3,
            steps=run.steps,
            trace=run.records,
            scenario=scenario,
        )
    finally:
        run.cell.close()
