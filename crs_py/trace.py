"""One record per control tick, and the run result that carries them.

Frames: T is the task frame (x = d1, z = d2 = hole axis out of the hole),
W the world, Tool the tool (shaft bottom centre). Units SI.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

from crs_py.outcome import Outcome, as_outcome

if TYPE_CHECKING:
    from crs_py.interfaces import SensorReading
    from crs_py.scenario import Scenario

PRIM_STATES: tuple[str, ...] = ("msl", "m", "s", "l")
"""The states of a primitive: not yet known (``msl``), more, suit, less."""

STATE_PAIRS: dict[str, tuple[str, str]] = {
    f"[{f},{p}]": (f, p) for f in PRIM_STATES for p in PRIM_STATES
}
"""The ``(Force, Position)`` pair of every state text of :attr:`TickRecord.states`:
``STATE_PAIRS["[l,s]"] == ("l", "s")`` (a table, so no reader parses the text)."""


class PhaseInfo(NamedTuple):
    """What the phase driving a tick is, from the executor (the ``w`` section of
    the tick reply, ``prolog/crs.pl``): never read from the phase's text.

    Attributes:
        kind: ``"stage"`` (a stage of the skill), ``"adjust"`` (an adjustment)
            or ``"none"`` (the task has ended).
        direction: The direction an adjustment adjusts (``"d2"``), else ``""``.
        skill: The control skill an adjustment adjusts (``"approach_to(d2)"``), else ``""``.
    """

    kind: str
    direction: str = ""
    skill: str = ""


@dataclass
class TickRecord:
    """What happened in one control tick.

    Attributes:
        t_s: Simulated time at the end of the tick, s.
        p_TTool_T: Measured tool position in T, m (x, y, z).
        F_Tool_T: Measured wrench on the tool in T (fx, fy, fz, tx, ty, tz), N and N m.
        qualitative: Per ``"direction/quantity"`` key, ``more``/``suit``/``less``.
        commands: Per direction (``"d1"``...), ``{"mode", "output", "speed"}``.
        process: Name of the control skill (or controller phase) driving the tick.
        states: Per direction, the automaton state (e.g. ``"[l,s]"``), if any.
        phase_info: What the phase driving the tick is (a stage, an adjustment),
            from the executor; None when not known (a scripted controller, a
            trace read back). Not written to trace files and not compared.

    The scheduler's records of consecutive ticks share their ``commands``
    and ``states`` dicts while those do not change; treat a record's dicts
    as read-only.
    """

    t_s: float
    p_TTool_T: tuple[float, float, float]
    F_Tool_T: tuple[float, float, float, float, float, float]
    qualitative: dict[str, str] = field(default_factory=dict)
    commands: dict[str, dict[str, Any]] = field(default_factory=dict)
    process: str = ""
    states: dict[str, str] = field(default_factory=dict)
    phase_info: PhaseInfo | None = field(default=None, compare=False)

    @classmethod
    def from_reading(
        cls,
        t_s: float,
        reading: "SensorReading",
        commands: Mapping[str, Mapping[str, Any]],
        process: str,
        states: Mapping[str, str] | None = None,
    ) -> "TickRecord":
        """The record of a tick from its Sensor reading (copied, as plain floats).

        Args:
            t_s: Simulated time at the end of the tick, s.
            reading: The tick's reading (position in T, m; wrench in T, N and N m).
            commands: Per direction, the Robot command of the tick (copied).
            process: The control skill (or controller phase) driving the tick.
            states: Per direction, the automaton state, if any.
        """
        px, py, pz = reading.p_TTool_T.tolist()
        fx, fy, fz, tx, ty, tz = reading.F_Tool_T.tolist()
        return cls(
            t_s=t_s,
            p_TTool_T=(px, py, pz),
            F_Tool_T=(fx, fy, fz, tx, ty, tz),
            qualitative=dict(reading.qualitative),
            commands={d: dict(c) for d, c in commands.items()},
            process=process,
            states={} if states is None else dict(states),
        )


class WorldView(Protocol):
    """The ground truth an observer is shown each tick: what any world (a
    simulator's, a test rig's) offers. A simulator's world has more (a
    :class:`crs_sim.world.World` has its PyBullet ``client``, ``X_WT``,
    ``kb``...); an observer that needs those types its argument ``Any``."""

    peak_contact_force_n: float
    """The largest contact force so far, N."""

    @property
    def time_s(self) -> float:
        """Time since the start, s."""

    def insertion_depth_m(self) -> float:
        """How deep the shaft bottom is below the hole mouth, m."""

    def inserted(self) -> bool:
        """Whether the shaft is at the bottom of the hole (ground truth)."""


Observer = Callable[[WorldView, TickRecord], None]
"""Called every control tick with the world (ground truth) and the tick's record."""


def observer_renders(observer: Observer | None) -> bool:
    """Whether ``observer`` takes pictures of the world, so the world needs its visual meshes.

    An observer says so with a ``renders`` attribute (the live view and the
    bench's timers have ``renders = False``); one without it is taken to
    render, the safe side: a world built without visuals renders nothing.
    """
    return observer is not None and bool(getattr(observer, "renders", True))


@dataclass
class Step:
    """One executed process (control skill) of a run, for the timeline.

    Attributes:
        process: The control skill (or controller phase), e.g. ``"approach_to(d2)"``.
        final: How it ended (:class:`~crs_py.outcome.Outcome`; a plain ``str``
            given here is taken as a word, see :func:`~crs_py.outcome.as_outcome`): its Final states (``[d2-[l,s]]``),
            a failure (``failed(d2,touch_to(d2),[l,l])``) or ``timeout``...
        t_start_s: Simulated time it started, s.
        t_end_s: Simulated time it ended, s.
    """

    process: str
    final: Outcome
    t_start_s: float
    t_end_s: float

    def __post_init__(self) -> None:
        self.final = as_outcome(self.final)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: process, final (structured, see Outcome.to_dict), times (s)."""
        return {"process": self.process, "final": self.final.to_dict(),
                "t_start_s": self.t_start_s, "t_end_s": self.t_end_s}


@dataclass
class RunResult:
    """The outcome of one run, judged from the world's ground truth.

    Attributes:
        success: True when the shaft bottom reached the hole bottom within tolerance.
        reason: Why the run ended, an :class:`~crs_py.outcome.Outcome` (a ``str``
            such as ``"inserted"``, ``"force_limit"``, ``"timeout(task)"``, with
            ``kind``, ``skill``, ``process``, ``direction``, ``state`` and a
            plain-words ``message``); a plain ``str`` given here is taken as a
            word (:func:`~crs_py.outcome.as_outcome`), never parsed.
        sim_time_s: Simulated time used, s.
        peak_force_n: Largest measured contact force magnitude, N (readings
            the force guard believed).
        peak_true_force_n: Largest true contact force magnitude of any
            physics step, N (the simulator's ground truth; NaN when unknown).
        insertion_depth_mm: Ground-truth depth of the shaft bottom below the hole mouth.
        steps: Executed processes in order.
        trace: Per-tick records (may be empty when tracing is off).
        scenario: The scenario the run was built from (None when unknown).
    """

    success: bool
    reason: Outcome
    sim_time_s: float
    peak_force_n: float
    insertion_depth_mm: float
    peak_true_force_n: float = math.nan
    steps: list[Step] = field(default_factory=list)
    trace: list[TickRecord] = field(default_factory=list)
    scenario: "Scenario | None" = None

    def __post_init__(self) -> None:
        self.reason = as_outcome(self.reason)

    def summary(self) -> dict[str, Any]:
        """The JSON-ready summary (no per-tick trace, no scenario).

        ``reason`` and each step's ``final`` are objects (see
        :meth:`crs_py.outcome.Outcome.to_dict`); their ``text`` is the term.
        """
        return {
            "success": self.success,
            "reason": self.reason.to_dict(),
            "sim_time_s": round(self.sim_time_s, 6),
            "peak_force_n": round(self.peak_force_n, 4),
            "peak_true_force_n": (round(self.peak_true_force_n, 4)
                                  if math.isfinite(self.peak_true_force_n) else None),
            "insertion_depth_mm": round(self.insertion_depth_mm, 4),
            "steps": [s.to_dict() for s in self.steps],
        }
