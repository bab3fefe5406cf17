"""The CRS scheduler: runs a reduced task against a work cell, one control tick at a time.

The semantics live in Prolog (``prolog/executor.pl``): the automata, the
products, mode switching by set inclusion and adjustment, the same code the
dry run uses. This module owns what Prolog does not: process lifecycle,
message routing and time.

One control tick (the paper's Fig. 11 loop):

1. Sensor: read the wrist wrench and tool pose, express both in the task frame
   T and quantise each active (direction, quantity) against its current range.
2. Coordinate transformation: updated by the Sensor with the new tool pose.
3. FSA: every live automaton steps in Prolog, in ONE bridge call
   (``crs_exec_step/3``): the parallel processes of a product step in the same
   tick; when a stage reaches its Final, Prolog routes that Out message to the
   next serial process (or to an adjustment) within the same call.
4. Robot: the per-direction outputs (mode, up/down/hold, range) become a tool
   motion, then joint commands; 5. the world steps.

Python mirrors the process tree: each control-skill stage is a
:class:`~crs_py.trace.Step` with its start time, end time and Final state (the
Out message). Every process has a time limit (default
:attr:`SchedulerConfig.default_time_limit_s`, overridable per control skill or
skill name). A time-out, a force-limit stop, a sensor fault, an unreachable pose
or a Python exception ends the task cleanly as a failure with its reason, the
robot holding, and the trace kept.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from crs_py.errors import (
    CrsError,
    InputError,
    ParameterError,
    PrologError,
    SafetyStop,
    SensorFault,
    UnreachablePoseError,
)
from crs_py.exec_handle import DirCommand, ExecHandle, TickInfo
from crs_py.frames import DIRECTIONS
from crs_py.outcome import Outcome
from crs_py.interfaces import SensorReading
from crs_py.sensor import Tare
from crs_py.session import Session
from crs_py.trace import STATE_PAIRS, Observer, RunResult, Step, TickRecord, observer_renders

if TYPE_CHECKING:  # crs_sim is imported lazily by run_task
    from crs_py.rig import Cell
    from crs_py.scenario import Scenario


@dataclass(frozen=True)
class SchedulerConfig:
    """Speeds and time limits of the scheduler (SI).

    Attributes:
        position_speed_m_s: Tool speed of position-mode ``up``/``down``, per
            direction; directions not listed use ``default_position_speed_m_s``.
        default_position_speed_m_s: Position-mode speed of unlisted directions.
        force_speed_m_s: Largest tool speed in force mode.
        default_time_limit_s: Time limit of every control-skill process
            (a stage) that declares none.
        default_skill_time_limit_s: Time limit of every skill that declares none.
        time_limits_s: Per process name (``"touch_to"``, ``"fit"``,
            ``"approach_to(d1)"``...), a time limit that overrides both the
            default and a ``time_limit/2`` declaration of the skill files; a
            skill name limits the whole skill.
        task_time_limit_s: Time limit of the whole task.
        tare_ticks: Control ticks the Sensor is tared for at rest before the
            task (bias and noise; 0: no tare, fixed thresholds).
        threshold_sigma: Every force level's lower bound is raised to at least
            this many noise standard deviations of the tare (keeping its
            width), so noise does not read as contact; 0 keeps the levels.
        skip_quiet_ticks: A tick whose inputs repeat those of a quiet tick
            (one Prolog said is a fixpoint for them) is answered without a
            bridge call (:class:`~crs_py.exec_handle.ExecHandle`); False
            calls Prolog every tick. The run is the same either way.
    """

    position_speed_m_s: Mapping[str, float] = field(
        default_factory=lambda: {"d2": 0.01, "d1": 0.006, "d3": 0.006}
    )
    default_position_speed_m_s: float = 0.006
    force_speed_m_s: float = 0.01
    default_time_limit_s: float = 8.0
    default_skill_time_limit_s: float = 20.0
    time_limits_s: Mapping[str, float] = field(default_factory=dict)
    task_time_limit_s: float = 30.0
    tare_ticks: int = 50
    threshold_sigma: float = 4.0
    skip_quiet_ticks: bool = True


#: The knowledge base's force levels (``[lo, hi]`` in N each).
FORCE_LEVELS: tuple[str, ...] = (
    "contact_force_n", "pressing_force_n", "butting_force_n", "seating_force_n")

class ProcessTimeout(CrsError):
    """A process ran past its time limit."""

    def __init__(self, process: str, limit_s: float) -> None:
        self.process = process
        super().__init__(f"{process} ran past its time limit of {limit_s:g} s")


@dataclass
class _Live:
    """A live process mirrored in Python: a skill or a control-skill stage."""

    name: str
    t_start_s: float
    limit_s: float


class Scheduler:
    """Runs one task in one cell with the skill base of one Session.

    Args:
        session: The Prolog session (skill base and user files loaded).
        cell: The work cell (world, robot library, Sensor, Robot processes).
        variant: Automaton variant, ``"new"`` or ``"legacy"``.
        config: Speeds and time limits.
        trace: Keep a :class:`TickRecord` per tick.
        observer: Called with the world and the tick record every tick.
    """

    def __init__(
        self,
        session: Session,
        cell: "Cell",
        *,
        variant: str = "new",
        config: SchedulerConfig | None = None,
        trace: bool = True,
        observer: Observer | None = None,
    ) -> None:
        self.session = session
        self.cell = cell
        self.variant = variant
        self.config = config or SchedulerConfig()
        self.trace_on = trace
        self.observer = observer
        self.records: list[TickRecord] = []
        self.steps: list[Step] = []
        self.events: list[tuple[float, str]] = []
        #: Whether the task started an ``insert`` skill (from the events' data).
        self.ran_insert = False
        self.peak_force_n = 0.0
        #: The Sensor's tare of this run (None without one).
        self.tare: Tare | None = None
        self._ranges: dict[str, tuple[float, float, float, float]] = {}
        # The Sensor's keys of each direction, built once for the per-tick loop.
        self._force_key = {d: f"{d}/force" for d in DIRECTIONS}
        self._pos_key = {d: f"{d}/position" for d in DIRECTIONS}
        # The last record and the dicts its commands and states were copied from.
        self._last_rec: TickRecord | None = None
        self._rec_src: tuple[object, object] = (None, None)

    # ----------------------------------------------------------------- run

    def run(self, task: str, *, checked: bool = False) -> RunResult:
        """Run ``task`` to its end; never raises for a failure of the task itself.

        Args:
            task: The task as text.
            checked: The caller has reduced ``task`` already (bad input is
                ruled out); skip that reduction.

        Returns:
            The result. A task that ran an ``insert`` skill is judged from the
            world's ground truth (:meth:`crs_sim.world.World.inserted`), any
            other by the executor's verdict; ``reason`` is ``"inserted"``,
            ``"success"``, or why it failed (the executor's reason term,
            ``timeout(Process)``, ``force_limit``, ``sensor_fault``...).

        Raises:
            UnknownSkillError, ParameterError: The task is not in the skill base
                or is malformed (bad input, before anything moves).
        """
        if not checked:
            self.session.reduce(task)  # bad input before anything happens in the cell
        try:
            levels: dict[str, list[float]] | None = self._tare(task)
        except SensorFault as exc:  # no reading to tare with: the run ends there, robot at rest
            self.events.append((self.cell.world.time_s, f"sensor_fault: {exc}"))
            levels = None
        if levels is None:
            reason = Outcome.word("sensor_fault")
        else:
            try:
                handle = ExecHandle(self.session, task, self.variant,
                                    skip_quiet=self.config.skip_quiet_ticks)
                try:
                    reason = self._loop(handle)
                finally:
                    handle.close()
            finally:
                for key, value in levels.items():  # the derived thresholds were this run's only
                    self.session.kb_set_param(key, value)
        world = self.cell.world
        # Ground truth, never belief: a task that ran an insert skill succeeds
        # only if the shaft is really at the bottom of the hole.
        inserts = self.ran_insert
        inserted = bool(world.inserted())
        success = reason == "success" and (inserted or not inserts)
        if reason == "success" and not success:
            reason = Outcome.word("believed_success_not_inserted")
        return RunResult(
            success=success,
            reason=Outcome.word("inserted") if success and inserts else reason,
            sim_time_s=world.time_s,
            peak_force_n=self.peak_force_n,
            peak_true_force_n=world.peak_contact_force_n,
            insertion_depth_mm=world.insertion_depth_m() * 1e3,
            steps=self.steps,
            trace=self.records,
        )

    # ------------------------------------------------------------ internals

    def _tare(self, task: str) -> dict[str, list[float]]:
        """Tare the Sensor at rest; derive the contact thresholds from its noise.

        The guard takes the noise (:meth:`crs_py.robot.Robot.set_noise`); each
        force level's range ``[lo, hi]`` becomes ``[lo', hi + lo' - lo]`` with
        ``lo' = max(lo, threshold_sigma * sigma)``. The derived ranges are
        checked against the force limit like the scenario's.

        Returns:
            The force levels as they were before (to restore after the run).

        Raises:
            ParameterError: A derived range reaches the safety stop (too much
                noise for the limit), naming ``noise_n``.
        """
        cfg = self.config
        cell = self.cell
        if cfg.tare_ticks <= 0:
            return {}
        tare = cell.sensor.tare(cfg.tare_ticks, cell.library.advance)
        robot = cell.robot
        robot.set_noise(tare.sigma_n, max(robot.contact_force_n, robot.guard.config.noise_z
                                          * tare.sigma_n * 3.0 ** 0.5))
        self.tare = tare
        if cfg.threshold_sigma <= 0.0:
            return {}
        floor = cfg.threshold_sigma * tare.sigma_n
        params = self.session.kb().get("params", {})
        before: dict[str, list[float]] = {}
        for key in FORCE_LEVELS:
            lo, hi = (float(v) for v in params[key])
            if floor > lo:
                before[key] = [lo, hi]
                self.session.kb_set_param(key, [floor, hi + floor - lo])
        if before:
            try:
                cell.world.scenario.check_force_ranges(task_force_ranges(self.session, task))
            except ParameterError as exc:
                for key, value in before.items():
                    self.session.kb_set_param(key, value)
                raise ParameterError(
                    "noise_n", f"the tare measured {tare.sigma_n:.2f} N of noise; the contact"
                    f" thresholds it needs ({cfg.threshold_sigma:g} sigma) reach the safety stop:"
                    f" {exc}") from None
        return before

    def _apply_ranges(self, commands: Mapping[str, DirCommand]) -> None:
        """Give the Sensor the ranges of the directions the stage controls."""
        changed: dict[str, tuple[float, float]] = {}
        for d, cmd in commands.items():
            rng = cmd.range
            if self._ranges.get(d) != rng:
                self._ranges[d] = rng
                changed[f"{d}/position"] = (rng[0], rng[1])
                changed[f"{d}/force"] = (rng[2], rng[3])
        if changed:
            self.cell.sensor.set_ranges(changed)

    def _robot_commands(
        self, commands: Mapping[str, DirCommand], hold: bool
    ) -> dict[str, dict[str, Any]]:
        cfg = self.config
        robot: dict[str, dict[str, Any]] = {}
        for d, cmd in commands.items():
            mode = cmd.mode
            output = "hold" if hold else cmd.output
            rng = cmd.range
            if mode == "position":
                speed = cfg.position_speed_m_s.get(d, cfg.default_position_speed_m_s)
                robot[d] = {"mode": "position", "output": output, "speed": speed}
            else:
                if hold:
                    robot[d] = {"mode": "position", "output": "hold", "speed": 0.0}
                else:
                    robot[d] = {
                        "mode": "force",
                        "output": output,
                        "speed": cfg.force_speed_m_s,
                        "range": (float(rng[2]), float(rng[3])),
                    }
        return robot

    def _process_changes(self, info: TickInfo, t_s: float, live: dict[str, _Live]) -> None:
        """Mirror skill and stage lifecycle from the executor's view of this tick.

        A stage whose phase is replaced has ended. Its Final (the Out message
        handed to the next serial process) is the one this tick's events
        carry (:attr:`~crs_py.exec_handle.Event.final`: Prolog says which
        events carry one).
        """
        if not info.events:
            stage, skill_live = live.get("stage"), live.get("skill")
            if (stage is not None and stage.name == info.phase
                    and skill_live is not None and skill_live.name == info.skill):
                return  # a quiet tick: nothing started or ended
        final = ""
        for ev in info.event_data:
            self.events.append((t_s, ev.text))
            if ev.final:
                final = ev.final
            if ev.kind == "skill_start" and ev.subject == "insert":
                self.ran_insert = True
        skill = info.skill if info.skill != "none" else ""  # "none": the task has ended
        phase = info.phase if info.phase != "none" else ""
        for kind, name in (("skill", skill), ("stage", phase)):
            cur = live.get(kind)
            if cur is not None and cur.name != name:
                if kind == "stage":
                    outcome = self._outcome(final) if final else _states_outcome(info.states)
                    self.steps.append(Step(cur.name, outcome, cur.t_start_s, t_s))
                del live[kind]
            if name and kind not in live:
                live[kind] = _Live(name, t_s, self._limit_for(kind, name))

    def _outcome(self, text: str) -> Outcome:
        """The outcome of the executor's reason or Final term ``text``, its parts from
        Prolog (``crs_outcome_fields/2``): one call per run or stage, never per tick."""
        found = self.session.call("crs", "crs_outcome_fields", [text], 1)
        if found is None or not isinstance(found[0], list):
            raise CrsError(f"crs_outcome_fields failed for {text!r}")
        return Outcome.from_fields(text, found[0])

    @staticmethod
    def _live_names(live: Mapping[str, _Live]) -> tuple[str | None, str | None]:
        """The names of the live stage and skill, None for none."""
        stage, skill = live.get("stage"), live.get("skill")
        return (stage.name if stage is not None else None, skill.name if skill is not None else None)

    def _limit_for(self, kind: str, name: str) -> float:
        """The time limit of a process: the config's by full name or functor
        (``touch_to``), else the skill files' ``time_limit/2``, else the default."""
        limits = self.config.time_limits_s
        found = self.session.call("crs", "crs_process_limit", [name], 2)
        if found is None:
            raise CrsError(f"crs_process_limit failed for {name}")
        functor, declared = found
        for key in (name, functor):
            if key in limits:
                return limits[str(key)]
        if isinstance(declared, (int, float)):
            return float(declared)
        if kind == "skill":
            return self.config.default_skill_time_limit_s
        return self.config.default_time_limit_s

    def _check_time(self, t_s: float, live: Mapping[str, _Live]) -> None:
        if t_s >= self.config.task_time_limit_s:
            raise ProcessTimeout("task", self.config.task_time_limit_s)
        for proc in live.values():
            if t_s - proc.t_start_s > proc.limit_s:
                raise ProcessTimeout(proc.name, proc.limit_s)

    def _hold(self) -> None:
        """Bring the robot to rest: hold position in every direction, let physics settle."""
        try:
            robot = self.cell.robot
            if robot.stopped:
                self.cell.settle(5)
                return
            reading = self.cell.sensor.read()
            self.cell.robot.command(
                {d: {"mode": "position", "output": "hold", "speed": 0.0} for d in DIRECTIONS}, reading
            )
            self.cell.library.advance()
        except CrsError:
            self.cell.settle(5)

    def _loop(self, handle: ExecHandle) -> Outcome:
        cell = self.cell
        live: dict[str, _Live] = {}
        info = handle.info()
        self._process_changes(info, cell.world.time_s, live)
        # The names of the live stage and skill (None when none): a tick with
        # no events and the same names has nothing to mirror.
        phase, skill = self._live_names(live)
        commands = info.commands
        self._apply_ranges(commands)
        status = info.status
        force_key, pos_key = self._force_key, self._pos_key
        # The robot commands are rebuilt only when the executor's commands
        # (the same dict while they do not change) or the hold change.
        cmds_of: tuple[Mapping[str, DirCommand], bool] | None = None
        robot_cmds: dict[str, dict[str, Any]] = {}
        # The cell's processes and the handle's tick, looked up once for the loop.
        world, read, screen = cell.world, cell.sensor.read, cell.robot.screen
        command, advance, tick = cell.robot.command, cell.library.advance, handle.tick
        record = self.trace_on or self.observer is not None
        try:
            while status == "running":
                t_s = world.time_s
                self._check_time(t_s, live)
                # A reading the force guard refuses (a spike) counts as a dropout.
                reading = screen(read())
                if reading.valid:
                    magnitude = reading.force_magnitude_n
                    if magnitude > self.peak_force_n:
                        self.peak_force_n = magnitude
                    dirs = info.active or tuple(commands)
                    q = reading.qualitative
                    f_in = [q[force_key[d]] for d in dirs]
                    p_in = [q[pos_key[d]] for d in dirs]
                    info = tick(dirs, f_in, p_in)
                    if info.commands is not commands:
                        commands = info.commands
                        self._apply_ranges(commands)
                    status = info.status
                    if info.events or info.phase != phase or info.skill != skill:
                        self._process_changes(info, world.time_s, live)
                        phase, skill = self._live_names(live)
                hold = not reading.valid or status != "running"
                if cmds_of is None or cmds_of[0] is not commands or cmds_of[1] != hold:
                    robot_cmds = self._robot_commands(commands, hold=hold)
                    cmds_of = (commands, hold)
                command(robot_cmds, reading)
                advance()
                if record:
                    self._record(reading, robot_cmds, info)
        except SafetyStop as exc:
            self._close_stage(live, "stopped")
            self._hold()
            return Outcome.word(exc.reason)
        except SensorFault as exc:
            self._close_stage(live, "sensor_fault")
            self._hold()
            self.events.append((cell.world.time_s, f"sensor_fault: {exc}"))
            return Outcome.word("sensor_fault")
        except UnreachablePoseError as exc:
            self._close_stage(live, "unreachable")
            self._hold()
            self.events.append((cell.world.time_s, f"unreachable: {exc}"))
            return Outcome.word("unreachable_pose")
        except ProcessTimeout as exc:
            self._close_stage(live, "timeout")
            self._hold()
            return Outcome.timeout(exc.process)
        except InputError:
            raise  # bad input (a skill's range beyond the force limit...): exit 2, not a run failure
        except Exception as exc:  # noqa: BLE001 - any fault ends the task cleanly, robot holding
            self._close_stage(live, "error")
            self._hold()
            self.events.append((cell.world.time_s, f"error: {type(exc).__name__}: {exc}"))
            return Outcome.error(f"{type(exc).__name__}: {exc}")
        self._close_stage(live, None)
        if status == "success":
            return Outcome.word("success")
        return self._outcome(info.reason) if info.reason else Outcome.word("fail")

    def _close_stage(self, live: dict[str, _Live], why: str | None) -> None:
        cur = live.pop("stage", None)
        if cur is not None:
            self.steps.append(
                Step(cur.name, Outcome.word(why or "end"), cur.t_start_s, self.cell.world.time_s))

    def _record(
        self, reading: SensorReading, robot_cmds: Mapping[str, Mapping[str, Any]], info: TickInfo
    ) -> None:
        """The tick's :class:`TickRecord` to the trace and the observer.

        As :meth:`TickRecord.from_reading`, but the copies of the robot
        commands and of the states are made only when they change (the
        scheduler's dicts are replaced, never changed, so the same object
        means the same content): the records of consecutive ticks share them.
        """
        last = self._last_rec
        if last is not None and robot_cmds is self._rec_src[0]:
            cmds = last.commands
        else:
            cmds = {d: dict(c) for d, c in robot_cmds.items()}
        if last is not None and info.states is self._rec_src[1]:
            states = last.states
        else:
            states = dict(info.states)
        self._rec_src = (robot_cmds, info.states)
        px, py, pz = reading.p_TTool_T.tolist()
        fx, fy, fz, tx, ty, tz = reading.F_Tool_T.tolist()
        rec = TickRecord(self.cell.world.time_s, (px, py, pz), (fx, fy, fz, tx, ty, tz),
                         dict(reading.qualitative), cmds, info.phase, states, info.phase_info)
        self._last_rec = rec
        if self.trace_on:
            self.records.append(rec)
        if self.observer is not None:
            self.observer(self.cell.world, rec)


def _states_outcome(states: Mapping[str, str]) -> Outcome:
    """The Final of a stage that ended without an event carrying one: its states
    (``{"d2": "[l,s]"}``, texts of :data:`~crs_py.exec_handle.STATE_TEXTS`), sorted
    by direction, written ``d1-[s,s],d2-[l,s]``."""
    items = sorted(states.items())
    text = ",".join(f"{d}-{s}" for d, s in items)
    pairs = {d: STATE_PAIRS.get(s) for d, s in items}
    if any(p is None for p in pairs.values()):  # a state that is not a pair [F,P]
        return Outcome.of("other", text, message=text)
    return Outcome.of_states({d: p for d, p in pairs.items() if p is not None}, text)


def task_force_ranges(session: Session, task: str) -> list[tuple[str, float, float]]:
    """The force ranges ``task`` holds in force mode, with the scenario's part facts applied.

    Returns:
        ``(label, lo, hi)`` per force-mode direction of every stage, N; the
        label names the skill, direction and range (``"insert(d2) along d2"``).

    Raises:
        UnknownSkillError, PrologError: The task does not reduce.
        SkillError: A stage's target has no range (one line naming the skill
            and its rule's file:line).
    """
    try:
        found = session.call("crs", "crs_task_force_ranges", [task], 1)
    except PrologError as exc:  # a target without a range: the skill's definition is bad input
        raise session.input_error(exc, "task", task) from exc
    rows = found[0] if found else None
    out: list[tuple[str, float, float]] = []
    for row in rows if isinstance(rows, list) else []:
        skill, direction, lo, hi = row
        out.append((f"{skill} along {direction}", float(lo), float(hi)))
    return out


def run_task(
    session: Session,
    task: str,
    scenario: "Scenario",
    *,
    variant: str = "new",
    config: SchedulerConfig | None = None,
    trace: bool = True,
    observer: Observer | None = None,
    gui: bool = False,
    checked: bool = False,
) -> RunResult:
    """Build a cell for ``scenario``, run ``task`` in it, close the cell.

    The scenario's part dimensions are given to the knowledge base first, so
    the ranges the automata use and the parts the simulator builds come from
    the same numbers. The task is reduced once, before anything is built
    (``checked``: the caller has done so already).

    Raises:
        UnknownSkillError, ParameterError: Bad task or parameter (nothing moved).
    """
    from crs_py.kb import part_facts
    from crs_py.rig import Cell

    if not checked:
        session.reduce(task)  # an unknown or malformed task: bad input, nothing built
    kb = part_facts(scenario, session)
    scenario.check_force_ranges(task_force_ranges(session, task))  # before the world is built
    # The arm's visual meshes only when something will look at the world.
    cell = Cell(scenario, gui=gui, kb=kb, visuals=gui or observer_renders(observer))
    try:
        result = Scheduler(
            session, cell, variant=variant, config=config, trace=trace, observer=observer
        ).run(task, checked=True)
        result.scenario = scenario
        return result
    finally:
        cell.close()
