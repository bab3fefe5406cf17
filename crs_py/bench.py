"""Speed measurements: the simulated cell (``bench_sim``) and the CRS loop (``bench_crs``).

``bench_sim`` -- how fast the simulated cell runs: control ticks per second
against bare physics.

A control tick is one Sensor read, one Robot command (inverse kinematics and
motor targets) and ``physics_hz / control_hz`` physics steps, as every
controller runs it (:meth:`crs_py.rig.Cell.tick`; the bench calls the three
parts itself to time each). Two situations are
measured, each beside the bare physics step rate (``pybullet.stepSimulation``
alone) measured in the same situation and the same process:

- ``free``: the arm moves the shaft in the air above part a (d1 and d2 in
  position mode, reversing every 50 ticks), no contact;
- ``contact``: the shaft is pressed on part a's top surface in force mode
  (d2 held at 4-6 N), one contact patch.

``bench_crs`` -- the CRS loop against the scripted baseline on the same
scenario and seed, in contact (see :func:`bench_crs`).

Wall-clock times come from :func:`time.perf_counter`; they depend on the
machine and its load, so report them with the machine's description.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import pybullet as p

from crs_py.errors import InputError, SimError
from crs_py.rig import Cell
from crs_py.scenario import Scenario

if TYPE_CHECKING:
    from crs_py.session import Session
    from crs_py.trace import TickRecord, WorldView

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


def _bare_steps_per_s(client: int, steps: int,
                      clock: Callable[[], float] = time.perf_counter) -> float:
    """Bare ``stepSimulation`` rate on ``client`` over ``steps`` steps (by ``clock``)."""
    step = p.stepSimulation
    t0 = clock()
    for _ in range(steps):
        step(physicsClientId=client)
    return steps / max(clock() - t0, 1e-9)


def _free_command(k: int) -> dict[str, dict[str, Any]]:
    """The free-motion command of tick ``k``: d1 and d2 move, reversing every FREE_REVERSE_TICKS."""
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
    cell = Cell(scenario, visuals=False)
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


                 # ------------------------------------------------------------
                 #  bench_crs: the CRS loop against the scripted baseline
                 # ------------------------------------------------------------

#: Goals of the CRS loop: at most this times the scripted loop's tick, and
#: at most this CRS share of a tick, us (issue 4); at most this times the
#: bare physics tick, and a CRS share of at most this fraction of it (issue 12).
GOAL_RATIO_CRS_TO_SCRIPTED = 1.5
GOAL_CRS_SHARE_US = 100.0
GOAL_RATIO_CRS_TO_PHYSICS = 1.5
GOAL_CRS_SHARE_TO_PHYSICS = 0.1
#: The clocks ``bench_crs`` can time with: the wall clock (the default) and
#: the CPU time of the calling thread (less sensitive to other processes on
#: a shared machine; a reading costs about 0.5-2 us, the wall clock's 0.1-0.3 us).
CLOCKS: tuple[str, ...] = ("wall", "cpu")


def clock_of(name: str) -> Callable[[], float]:
    """The clock function of a name of :data:`CLOCKS`, in seconds.

    Raises:
        InputError: An unknown name.
    """
    if name == "wall":
        return time.perf_counter
    if name == "cpu":
        return time.thread_time
    raise InputError(f"--clock must be one of {', '.join(CLOCKS)}, got {name!r}")
#: Runs (seeds seed, seed+1, ...) a controller may take to gather its ticks.
MAX_RUNS = 12


class _Enough(BaseException):
    """Raised by the bench's observer to end a run once its ticks are timed.

    A BaseException, like KeyboardInterrupt, so that it passes through the
    controllers' handlers of task faults (which catch Exception) and only
    their ``finally`` clauses (closing the execution, the cell) run.
    """


class _Timed:
    """A proxy of ``target`` whose methods ``methods`` add their time to ``acc[0]``.

    ``methods`` is one name or several (all into the same accumulator).
    Every other attribute is the target's. Costs about 0.4 us a call.
    """

    def __init__(self, target: Any, methods: str | tuple[str, ...], acc: list[float],
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self._target = target
        for method in (methods,) if isinstance(methods, str) else methods:
            setattr(self, method, self._timed(getattr(target, method), acc, clock))

    @staticmethod
    def _timed(fn: Callable[..., Any], acc: list[float], clock: Callable[[], float]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                acc[0] += clock() - t0

        return timed

    def __getattr__(self, name: str) -> Any:
        return getattr(self._target, name)


class _TickClock:
    """The observer both controllers run with: times the ticks it selects.

    Called at the end of every tick; the wall time from the end of its
    previous call to the start of this one is one whole tick without the
    observer itself. ``select(record)`` picks the ticks to time (in contact,
    maybe only in one phase). ``parts`` are accumulators (s) read at every
    call, to split the timed ticks into parts. It raises :class:`_Enough`
    after ``target`` timed ticks, or, with ``stop_when_left``, at the first
    unselected tick after selected ones (the phase is over). It takes no
    pictures (``renders``: the worlds are built without visual meshes).
    """

    renders = False

    def __init__(self, target: int, select: Callable[["TickRecord"], bool],
                 parts: dict[str, list[float]] | None = None, stop_when_left: bool = False,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.clock = clock
        self.target = target
        self.select = select
        self.stop_when_left = stop_when_left
        self.parts = parts or {}
        self.ticks = 0
        self.contact_ticks = 0
        self.contact_s = 0.0
        self.part_s = {name: 0.0 for name in self.parts}
        self._last: float | None = None
        self._snap = {name: 0.0 for name in self.parts}

    def __call__(self, world: "WorldView", rec: "TickRecord") -> None:
        t = self.clock()
        snap = {name: acc[0] for name, acc in self.parts.items()}
        self.ticks += 1
        if self.select(rec):
            if self._last is not None:
                self.contact_ticks += 1
                self.contact_s += t - self._last
                for name, value in snap.items():
                    self.part_s[name] += value - self._snap[name]
        elif self.stop_when_left and self.contact_ticks:
            raise _Enough
        self._snap = snap
        if self.contact_ticks >= self.target:
            raise _Enough
        self._last = self.clock()


@dataclass(frozen=True)
class BenchRun:
    """One run of one controller in ``bench_crs``.

    Attributes:
        controller: ``"crs"`` or ``"scripted"``.
        seed: The scenario seed of the run.
        ticks: Control ticks run (all, timed or not).
        contact_ticks: Ticks in contact timed.
        contact_tick_us: Mean wall time of those ticks, us.
        stopped: True when the bench stopped the run (enough ticks); False
            when the run ended by itself, with ``reason``.
        reason: The run's own reason when it ended by itself, else ``""``.
    """

    controller: str
    seed: int
    ticks: int
    contact_ticks: int
    contact_tick_us: float
    stopped: bool
    reason: str


@dataclass(frozen=True)
class CrsBench:
    """The result of :func:`bench_crs` (times in us per control tick in contact).

    Attributes:
        task: The task run (``peg_in_hole``, the one the baseline knows).
        variant: Automaton variant of the CRS run.
        phase: What was timed: ``"fit"`` or ``"contact"`` (see :func:`bench_crs`).
        ticks: Ticks timed per controller.
        rounds: Rounds (each controller in turn) the ticks were split into.
        steps_per_tick: Physics steps per control tick.
        control_hz: Control rate, Hz.
        crs_tick_us: Whole CRS loop tick (Sensor, Prolog, scheduler, Robot, physics).
        scripted_tick_us: Whole scripted baseline tick.
        physics_tick_us: Bare ``stepSimulation`` x steps per tick, in contact.
        sensor_us: Sensor read in the CRS loop.
        command_us: The Robot process in the CRS loop: the force guard's screening
            of the reading (:meth:`crs_py.robot.Robot.screen`) and the command
            (guard, IK, motor targets).
        advance_us: Physics advance in the CRS loop.
        prolog_call_us: The bridge calls (``crs_exec_step/3,5``: Prolog and
            the bridge's conversions) per tick, every tick counted (those
            that repeat a quiet tick's inputs make no call).
        runs: Every run, in order.
        clock: ``"wall"`` or ``"cpu"`` (:data:`CLOCKS`).
    """

    task: str
    variant: str
    phase: str
    ticks: int
    rounds: int
    steps_per_tick: int
    control_hz: float
    crs_tick_us: float
    scripted_tick_us: float
    physics_tick_us: float
    sensor_us: float
    command_us: float
    advance_us: float
    prolog_call_us: float
    runs: tuple[BenchRun, ...] = field(default_factory=tuple)
    clock: str = "wall"

    @property
    def crs_share_us(self) -> float:
        """CRS share measured directly: the CRS tick less the cell's parts.

        What is left is the Prolog call and everything the scheduler does
        itself (quantised inputs, decoding the reply, ranges, process
        lifecycle, robot command dicts, the trace record).
        """
        return self.crs_tick_us - self.sensor_us - self.command_us - self.advance_us

    @property
    def scheduler_us(self) -> float:
        """The scheduler's own work: the CRS share less the Prolog call."""
        return self.crs_share_us - self.prolog_call_us

    @property
    def crs_share_diff_us(self) -> float:
        """CRS share as a difference: CRS tick less scripted tick."""
        return self.crs_tick_us - self.scripted_tick_us

    @property
    def ratio_crs_to_scripted(self) -> float:
        """CRS tick over scripted tick (goal <= :data:`GOAL_RATIO_CRS_TO_SCRIPTED`)."""
        return self.crs_tick_us / self.scripted_tick_us

    @property
    def ratio_crs_to_physics(self) -> float:
        """CRS tick over bare physics tick (goal <= :data:`GOAL_RATIO_CRS_TO_PHYSICS`)."""
        return self.crs_tick_us / self.physics_tick_us

    @property
    def crs_share_to_physics(self) -> float:
        """CRS share over bare physics tick (goal <= :data:`GOAL_CRS_SHARE_TO_PHYSICS`)."""
        return self.crs_share_us / self.physics_tick_us

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per second of the CRS loop: one control period over the CRS tick.

        With ``clock="cpu"``, per second of CPU time of the loop.
        """
        return 1e6 / (self.control_hz * self.crs_tick_us)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready numbers (us rounded to 0.1, ratios to 1e-4)."""
        us = {
            "crs_tick_us": self.crs_tick_us,
            "scripted_tick_us": self.scripted_tick_us,
            "physics_tick_us": self.physics_tick_us,
            "crs_share_us": self.crs_share_us,
            "crs_share_diff_us": self.crs_share_diff_us,
            "prolog_call_us": self.prolog_call_us,
            "scheduler_us": self.scheduler_us,
            "sensor_us": self.sensor_us,
            "command_us": self.command_us,
            "advance_us": self.advance_us,
        }
        ratio = self.ratio_crs_to_scripted
        to_physics, share = self.ratio_crs_to_physics, self.crs_share_to_physics
        return {
            "clock": self.clock,
            "task": self.task,
            "variant": self.variant,
            "phase": self.phase,
            "ticks": self.ticks,
            "rounds": self.rounds,
            "steps_per_tick": self.steps_per_tick,
            "control_hz": self.control_hz,
            **{k: round(v, 1) for k, v in us.items()},
            "crs_ticks_per_s": round(1e6 / self.crs_tick_us, 1),
            "scripted_ticks_per_s": round(1e6 / self.scripted_tick_us, 1),
            "physics_ticks_per_s": round(1e6 / self.physics_tick_us, 1),
            "ratio_crs_to_scripted": round(ratio, 4),
            "ratio_crs_to_physics": round(to_physics, 4),
            "ratio_scripted_to_physics": round(self.scripted_tick_us / self.physics_tick_us, 4),
            "crs_share_to_physics": round(share, 4),
            "realtime_factor": round(self.realtime_factor, 3),
            "goals": {"ratio_crs_to_scripted_max": GOAL_RATIO_CRS_TO_SCRIPTED,
                      "crs_share_us_max": GOAL_CRS_SHARE_US,
                      "ratio_crs_to_physics_max": GOAL_RATIO_CRS_TO_PHYSICS,
                      "crs_share_to_physics_max": GOAL_CRS_SHARE_TO_PHYSICS},
            "goals_met": {"ratio_crs_to_scripted": ratio <= GOAL_RATIO_CRS_TO_SCRIPTED,
                          "crs_share_us": self.crs_share_us <= GOAL_CRS_SHARE_US,
                          "ratio_crs_to_physics": to_physics <= GOAL_RATIO_CRS_TO_PHYSICS,
                          "crs_share_to_physics": share <= GOAL_CRS_SHARE_TO_PHYSICS},
            "runs": [dataclasses.asdict(r) for r in self.runs],
        }


@dataclass
class _Totals:
    """Contact ticks and times gathered so far for one controller (s)."""

    ticks: int = 0
    tick_s: float = 0.0
    parts_s: dict[str, float] = field(default_factory=dict)

    def add(self, clock: _TickClock) -> None:
        """Add one run's timed ticks and times."""
        self.ticks += clock.contact_ticks
        self.tick_s += clock.contact_s
        for name, value in clock.part_s.items():
            self.parts_s[name] = self.parts_s.get(name, 0.0) + value


def _gather(controller: str, want: int, seed0: int, run_one: Callable[[int, _TickClock], tuple[int, str]],
            make_clock: Callable[[int], _TickClock], totals: _Totals, runs: list[BenchRun],
            next_seed: dict[str, int], what: str) -> None:
    """Run ``controller`` until ``want`` more ticks are timed.

    A run that gave ticks is run again with the same seed (the same phase
    timed again); one that gave none moves on to the next seed.
    """
    got = 0
    while got < want:
        k = next_seed[controller]
        if k >= MAX_RUNS:
            raise SimError(
                f"bench: the {controller} controller had no tick {what} in {MAX_RUNS} runs "
                f"(seeds {seed0}..{seed0 + MAX_RUNS - 1}); try --phase contact")
        clock = make_clock(want - got)
        seed = seed0 + k
        try:
            ticks, reason = run_one(seed, clock)
            stopped = False
        except _Enough:
            ticks, reason, stopped = clock.ticks, "", True
        if not clock.contact_ticks:
            next_seed[controller] = k + 1
        got += clock.contact_ticks
        totals.add(clock)
        mean_us = clock.contact_s / clock.contact_ticks * 1e6 if clock.contact_ticks else 0.0
        runs.append(BenchRun(controller, seed, ticks, clock.contact_ticks, round(mean_us, 1),
                             stopped, reason))


#: ``bench_crs`` phases: what is timed.
PHASES = ("fit", "contact")


def bench_crs(
    scenario: Scenario | None = None,
    *,
    ticks: int = 1500,
    rounds: int = 3,
    variant: str = "new",
    phase: str = "fit",
    clock: str = "wall",
) -> CrsBench:
    """Time the CRS loop and the scripted baseline on peg_in_hole, in contact.

    Both controllers run ``peg_in_hole`` from the start on the same scenario
    and seed (``seed+1``... only for a run that reached no tick to time)
    with the same observer, which times the ticks whose d2 force exceeds
    :data:`TOUCH_N` and, with ``phase="fit"``, that belong to the fit skill
    (the CRS stages of ``fit(d1,d2)``, the baseline's ``fit`` phase: sliding
    along -d1 while pressing along d2), and ends the run once enough are
    timed or the phase is over (the run is then started again). The outcome
    of a run does not matter.
    The ticks are split into ``rounds`` that alternate the controllers, so
    a change of the machine's load falls on both. The CRS loop is the real
    :class:`crs_py.scheduler.Scheduler` (``trace=False``) in a cell whose
    Sensor, Robot and robot library, and the session's ``call``, are timing
    proxies (about 0.4 us a call each, in the CRS loop only); the Robot's
    part is its ``screen`` (the force guard's look at the reading, which the
    scripted loop's command does inside) and its ``command``. Bare physics
    is ``stepSimulation`` timed in the CRS cell where its last round stopped
    (in contact).

    Every CRS run opens its own Session (the built-in skill base; the
    scenario's part dimensions go to its knowledge base, the cell is built
    from its facts) and closes it before the baseline runs, since a process
    has one Prolog engine and the baseline's world reads the knowledge base
    through a Session of its own.

    Args:
        scenario: The scenario (defaults when None).
        ticks: Contact ticks timed per controller.
        rounds: Rounds the ticks are split into.
        variant: Automaton variant of the CRS run.
        phase: ``"fit"`` (sliding while pressing) or ``"contact"`` (every
            tick in contact: touch, fit and insert).
        clock: ``"wall"`` or ``"cpu"`` (:data:`CLOCKS`): what every time is
            measured with, the bare physics too.

    Raises:
        InputError: ``ticks < 1``, ``rounds`` not in 1..ticks, or an unknown
            phase or clock.
        SimError: A controller reached no tick to time in :data:`MAX_RUNS` runs.
    """
    from crs_py.kb import part_facts
    from crs_py.scheduler import Scheduler
    from crs_py.scripted import run_scripted
    from crs_py.session import Session

    if ticks < 1:
        raise InputError(f"--ticks must be >= 1, got {ticks}")
    if rounds < 1 or rounds > ticks:
        raise InputError(f"--rounds must be between 1 and --ticks ({ticks}), got {rounds}")
    if phase not in PHASES:
        raise InputError(f"--phase must be one of {', '.join(PHASES)}, got {phase!r}")
    now = clock_of(clock)
    scenario = scenario if scenario is not None else Scenario()
    with Session() as session:
        fit_stages = frozenset(str(x) for x in session.fsa("fit(d1,d2)", variant).get("stages", ()))
    in_phase = phase == "fit"

    def crs_select(rec: "TickRecord") -> bool:
        return rec.F_Tool_T[2] > TOUCH_N and (not in_phase or rec.process in fit_stages)

    def scripted_select(rec: "TickRecord") -> bool:
        return rec.F_Tool_T[2] > TOUCH_N and (not in_phase or rec.process == "fit")

    n = scenario.steps_per_tick
    accs: dict[str, list[float]] = {k: [0.0] for k in ("sensor", "command", "advance", "prolog")}
    bare: list[float] = []

    def run_crs_once(seed: int, clock: _TickClock) -> tuple[int, str]:
        run_scenario = dataclasses.replace(scenario, seed=seed)
        with Session() as session:
            # As run_task: the knowledge base takes the scenario's part
            # parameters and the cell is built from its facts.
            facts = part_facts(run_scenario, session)
            cell = Cell(run_scenario, kb=facts, visuals=False)
            try:
                cell.sensor = cast(Any, _Timed(cell.sensor, "read", accs["sensor"], now))
                # The Robot process: the force guard's screening of the
                # reading and the command (the scripted loop screens inside
                # its command).
                cell.robot = cast(Any, _Timed(cell.robot, ("screen", "command"), accs["command"], now))
                cell.library = cast(Any, _Timed(cell.library, "advance", accs["advance"], now))
                timed_session = cast("Session", _Timed(session, "call", accs["prolog"], now))
                sched = Scheduler(timed_session, cell, variant=variant, trace=False, observer=clock)
                try:
                    result = sched.run("peg_in_hole")
                except _Enough:
                    bare.append(_bare_steps_per_s(cell.world.client,
                                                  max(clock.contact_ticks, 50) * n, now))
                    raise
                return clock.ticks, result.reason
            finally:
                cell.close()

    def run_scripted_once(seed: int, clock: _TickClock) -> tuple[int, str]:
        result = run_scripted(dataclasses.replace(scenario, seed=seed), trace=False, observer=clock)
        return clock.ticks, result.reason

    crs_totals, scripted_totals = _Totals(), _Totals()
    runs: list[BenchRun] = []
    next_seed = {"crs": 0, "scripted": 0}
    for r in range(rounds):
        want = ticks // rounds + (1 if r < ticks % rounds else 0)
        what = "in the fit phase in contact" if in_phase else "in contact"
        _gather("scripted", want, scenario.seed, run_scripted_once,
                lambda w: _TickClock(w, scripted_select, stop_when_left=in_phase, clock=now),
                scripted_totals, runs, next_seed, what)
        _gather("crs", want, scenario.seed, run_crs_once,
                lambda w: _TickClock(w, crs_select, accs, stop_when_left=in_phase, clock=now),
                crs_totals, runs, next_seed, what)
    if not bare:
        raise SimError("bench: no CRS run stopped in contact, so bare physics was not timed")
    per = {k: v / crs_totals.ticks * 1e6 for k, v in crs_totals.parts_s.items()}
    return CrsBench(
        task="peg_in_hole",
        variant=variant,
        phase=phase,
        ticks=ticks,
        rounds=rounds,
        steps_per_tick=n,
        control_hz=scenario.control_hz,
        crs_tick_us=crs_totals.tick_s / crs_totals.ticks * 1e6,
        scripted_tick_us=scripted_totals.tick_s / scripted_totals.ticks * 1e6,
        physics_tick_us=sum(n / rate for rate in bare) / len(bare) * 1e6,
        sensor_us=per["sensor"],
        command_us=per["command"],
        advance_us=per["advance"],
        prolog_call_us=per["prolog"],
        runs=tuple(runs),
        clock=clock,
    )
