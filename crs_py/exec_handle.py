"""One execution of a task in the Prolog executor, seen from Python.

The executor's state lives in Prolog (``prolog/executor.pl``, kept per
execution id in a global variable by the real-time API of ``prolog/crs.pl``).
One control tick is ONE bridge call, ``crs_exec_step(+Id, +InputCode, -Reply)``,
with two integers in and, on most ticks, one integer out:

* the qualitative inputs are packed into one integer (:func:`input_code`,
  the same packing as ``crs_input_code/4``), because every list cell and
  atom the bridge converts costs 1-3 us;
* the reply is the tick number alone for a quiet tick, else one
  flat list of atoms and numbers, ``[Tick, Status, Reason | Sections]``,
  whose tagged sections carry only what changed: ``w`` skill/phase (with
  its kind and what an adjustment adjusts, :class:`~crs_py.trace.PhaseInfo`)/active,
  ``s`` states (integer codes, :data:`STATE_TEXTS`), ``c`` commands (with
  their numbers), ``o`` outputs alone, ``e`` events (four atoms each: kind,
  subject, Final, text; :class:`Event`). The handle keeps the last
  :class:`TickInfo` and applies the changes to it; no Prolog term text is
  parsed on the way;
* most ticks cross no bridge at all: an integer reply means that the
  executor is at a fixpoint for that input code (Prolog's ``quiet_tick/3``:
  no state changes and every state stays on these inputs), so every later
  tick with the same code is quiet again and gets the same reply but the
  tick. The handle answers such ticks itself and counts them; the count
  goes to Prolog with the next call (``crs_exec_step/5``, or
  ``crs_exec_skip/3`` before :meth:`ExecHandle.info`), and Prolog checks
  that the skipped tick is quiet before it advances its tick by the count.
  Python skips only calls whose answer Prolog has said; the semantics stay
  in Prolog.

Measured costs and the alternatives that were tried are in
``docs/performance.md``. :class:`TickInfo` is what every call returns.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from crs_py.errors import CrsError, InputError, ParameterError, PrologError, SkillError
from crs_py.session import Session, skill_error_message
from crs_py.trace import PRIM_STATES, STATE_PAIRS, PhaseInfo

# PRIM_STATES (crs_py.trace) is in the order of the state codes of
# ``crs_exec_step/3``: the product state ``[F,P]`` has the code ``4*F + P``.
#: The text of every product state code, e.g. ``STATE_TEXTS[9] == "[s,m]"``.
STATE_TEXTS = tuple(f"[{f},{p}]" for f in PRIM_STATES for p in PRIM_STATES)

_DIR_CODES = {"d1": 0, "d2": 1, "d3": 2}
_QUAL_CODES = {"less": 0, "suit": 1, "more": 2}
#: (direction, force input, position input) -> 5-bit digit of crs_input_code/4.
_DIGITS = {
    (d, f, p): 1 + 9 * dc + 3 * fc + pc
    for d, dc in _DIR_CODES.items()
    for f, fc in _QUAL_CODES.items()
    for p, pc in _QUAL_CODES.items()
}


@dataclass(frozen=True)
class DirCommand:
    """The command of one direction of the active stage.

    Attributes:
        mode: ``"position"`` or ``"force"`` (the control skill's mode).
        output: ``"up"``, ``"down"`` or ``"hold"`` (the mode primitive's output).
        range: ``(p_lo_m, p_hi_m, f_lo_n, f_hi_n)``: the ranges the Sensor
            quantises this direction's position (m, in T) and force (N) against.
    """

    mode: str
    output: str
    range: tuple[float, float, float, float]


class Event(NamedTuple):
    """One executor event of a tick, as the reply of ``crs_exec_step/3`` gives it.

    Attributes:
        kind: The event's name: ``"skill_start"``, ``"stage_start"``,
            ``"switch"``, ``"stage_end"``, ``"adjust"``, ``"adjusted"``,
            ``"resume"``, ``"success"``, ``"fail"`` or ``"done"``.
        subject: The name of the event's first argument, the skill or stage
            it is about (``"insert"`` for ``skill_start(insert(d2))``), ``""``
            for none.
        final: The text of the Final state the event carries (the Out
            message of a stage that ended, e.g. ``"[d2-[l,s]]"``), ``""`` for
            none; Prolog (``event_final/2``) says which events carry one.
        text: The event's Prolog text, for the run's event log (never parsed).
    """

    kind: str
    subject: str
    final: str
    text: str


@dataclass(frozen=True)
class TickInfo:
    """The executor's view after a tick (or after the start).

    Attributes:
        tick: Ticks stepped so far.
        status: ``"running"``, ``"success"`` or ``"fail"``.
        reason: Why it failed (Prolog term text), else ``None``.
        skill: The running skill, e.g. ``"fit(d1,d2)"``.
        phase: The running stage, e.g. ``"approach_to(d1)*keep_to_leave(d2)"``.
        states: Per direction the product state, e.g. ``{"d2": "[l,s]"}``.
        commands: Per direction of the active stage, its :class:`DirCommand`.
        active: The directions whose inputs the next tick needs, in order.
        events: The texts of this tick's events (:attr:`Event.text`), oldest first.
        phase_info: What the phase is: its kind and what an adjustment adjusts
            (the same object while the phase does not change).
        event_data: This tick's events as :class:`Event` values, oldest first
            (the same events as ``events``, so not compared).

    Consecutive TickInfo objects of one :class:`ExecHandle` share the
    ``states`` and ``commands`` dicts while they do not change (so ``is``
    tells a consumer that nothing changed); treat them as read-only.
    """

    tick: int
    status: str
    reason: str | None
    skill: str
    phase: str
    states: dict[str, str] = field(default_factory=dict)
    commands: dict[str, DirCommand] = field(default_factory=dict)
    active: tuple[str, ...] = ()
    events: tuple[str, ...] = ()
    event_data: tuple[Event, ...] = field(default=(), compare=False)
    phase_info: PhaseInfo = PhaseInfo("none")


def input_code(dirs: Sequence[str], force_in: Sequence[str], pos_in: Sequence[str]) -> int:
    """Pack one tick's qualitative inputs into the integer of ``crs_input_code/4``.

    Direction ``k`` of the lists (from 0) is the 5-bit digit
    ``1 + 9*D + 3*F + P`` at bit ``5*k``: D is 0, 1, 2 for d1, d2, d3 and F, P
    are 0, 1, 2 for less, suit, more. No direction packs to 0.

    Raises:
        ParameterError: The lists differ in length, or hold an unknown
            direction or qualitative value (named in the message).
    """
    n = len(dirs)
    if len(force_in) != n or len(pos_in) != n:
        raise ParameterError(
            "inputs", f"{n} directions but {len(force_in)} force and {len(pos_in)} position inputs"
        )
    code = 0
    shift = 0
    digits = _DIGITS
    for key in zip(dirs, force_in, pos_in):
        digit = digits.get(key)
        if digit is None:
            d, f, p = key
            if d not in _DIR_CODES:
                raise ParameterError("dirs", f"{d!r} is not a direction (d1, d2, d3)")
            bad, name = (f, "force_in") if f not in _QUAL_CODES else (p, "pos_in")
            raise ParameterError(name, f"{bad!r} for {d} is not one of more, suit, less")
        code |= digit << shift
        shift += 5
    return code


def _state(code: object) -> str:
    """The text of a state of a reply: a code of :data:`STATE_TEXTS`, or the text itself."""
    return STATE_TEXTS[code] if type(code) is int else str(code)


def apply_reply(prev: TickInfo | None, reply: Sequence[Any]) -> TickInfo:
    """Apply a list reply of ``crs_exec_step/3`` (or ``crs_exec_view/2``) to ``prev``.

    Args:
        prev: The view before the tick; ``None`` for a full view.
        reply: The reply list (see the module docstring).

    Raises:
        CrsError: A malformed reply, a section the handle does not know, or
            an ``o`` section without the commands it updates (a protocol error).
    """
    if len(reply) < 3 or type(reply[0]) is not int:
        raise CrsError(f"bad reply head from crs_exec_step: {list(reply[:3])!r}")
    if prev is None:
        skill, phase = "", ""
        states: dict[str, str] = {}
        commands: dict[str, DirCommand] = {}
        active: tuple[str, ...] = ()
        phase_info = PhaseInfo("none")
    else:
        skill, phase, states = prev.skill, prev.phase, prev.states
        commands, active, phase_info = prev.commands, prev.active, prev.phase_info
    events: tuple[str, ...] = ()
    event_data: tuple[Event, ...] = ()
    i, end = 3, len(reply)
    try:
        while i < end:
            tag = reply[i]
            if tag == "w":
                n = reply[i + 6]
                skill, phase, active = str(reply[i + 1]), str(reply[i + 2]), tuple(reply[i + 7:i + 7 + n])
                phase_info = PhaseInfo(str(reply[i + 3]), str(reply[i + 4]), str(reply[i + 5]))
                i += 7 + n
                continue
            n = reply[i + 1]
            i += 2
            if tag == "s":
                states = dict(sorted((reply[k], _state(reply[k + 1])) for k in range(i, i + 2 * n, 2)))
                i += 2 * n
            elif tag == "o":
                old = commands
                try:
                    commands = {
                        reply[k]: DirCommand(old[reply[k]].mode, reply[k + 1], old[reply[k]].range)
                        for k in range(i, i + 2 * n, 2)
                    }
                except KeyError as exc:
                    raise CrsError(f"crs_exec_step sent an output for {exc} without its command") from None
                i += 2 * n
            elif tag == "c":
                commands = {
                    reply[k]: DirCommand(reply[k + 1], reply[k + 2],
                                         (float(reply[k + 3]), float(reply[k + 4]),
                                          float(reply[k + 5]), float(reply[k + 6])))
                    for k in range(i, i + 7 * n, 7)
                }
                i += 7 * n
            elif tag == "e":
                event_data = tuple(Event(*reply[k:k + 4]) for k in range(i, i + 4 * n, 4))
                if len(event_data) != n:
                    raise IndexError("events section cut short")
                events = tuple(ev.text for ev in event_data)
                i += 4 * n
            else:
                raise CrsError(f"unknown section {tag!r} in a reply of crs_exec_step")
    except (IndexError, TypeError) as exc:
        raise CrsError(f"malformed reply of crs_exec_step at item {i}: {exc}") from None
    return TickInfo(
        tick=reply[0],
        status=str(reply[1]),
        reason=str(reply[2]) or None,
        skill=skill,
        phase=phase,
        states=states,
        commands=commands,
        active=active,
        events=events,
        event_data=event_data,
        phase_info=phase_info,
    )


def _quiet(last: TickInfo, tick: int) -> TickInfo:
    """``last`` at tick ``tick`` with no events (the reply of a quiet tick).

    The same as ``TickInfo(tick, last.status, ..., events=())`` at a
    quarter of the cost of the frozen dataclass's ``__init__``.
    """
    info = object.__new__(TickInfo)
    d = info.__dict__
    d.update(last.__dict__)
    d["tick"] = tick
    d["events"] = ()
    d["event_data"] = ()
    return info


class ExecHandle:
    """A task started in the Prolog executor; step it with :meth:`tick`.

    Args:
        session: The Prolog session (skill base and user files loaded).
        task: The task as text, e.g. ``"peg_in_hole"``.
        variant: ``"new"`` or ``"legacy"`` automata.
        skip_quiet: Answer the ticks that repeat the input code of a quiet
            tick without a bridge call (see the module docstring); False
            calls Prolog every tick. The TickInfo objects are the same either
            way (``tests/test_exec_handle.py``, ``tests/test_crs_run.py``).

    Attributes:
        calls: Bridge calls of :meth:`tick` so far.
        skipped: Ticks answered without a call so far.

    Raises:
        UnknownSkillError, ParameterError, PrologError: from ``crs_exec_open/3``.

    Example:
        >>> with Session() as s:                                # doctest: +SKIP
        ...     h = ExecHandle(s, "touch(d2)")
        ...     info = h.tick(["d2"], ["less"], ["more"])
        ...     h.close()
    """

    def __init__(self, session: Session, task: str, variant: str = "new", *,
                 skip_quiet: bool = True) -> None:
        self._session = session
        self.skip_quiet = skip_quiet
        #: The input code of the last quiet reply (-1: the last reply was not quiet).
        self._quiet_code = -1
        #: Ticks answered with that code since, not yet handed to Prolog.
        self._pending = 0
        self.calls = 0
        self.skipped = 0
        try:
            out = session.call("crs", "crs_exec_open", [task, variant], 1)
        except PrologError as exc:
            # The task reduced but cannot start: a skill without a range in one
            # of its directions, a bad set... bad input, named with the task.
            message = skill_error_message(exc)
            if message is not None:
                raise SkillError(message) from None
            raise InputError(f"task {task} cannot start: {exc}") from exc
        if out is None or not isinstance(out[0], int):
            raise CrsError(f"crs_exec_open failed for {task}")
        self._id: int = out[0]
        self._open = True
        self._last = self.info()

    @property
    def id(self) -> int:
        """The execution's id in Prolog (``crs_exec_view(Id, Text)`` shows it)."""
        return self._id

    def info(self) -> TickInfo:
        """The executor's current view (no step), all of it fetched from Prolog.

        The ticks answered without a call are handed to Prolog first
        (``crs_exec_skip/3``), so its stored state is up to date.
        """
        self._sync()
        out = self._session.call("crs", "crs_exec_view", [self._id], 1)
        if out is None or not isinstance(out[0], list):
            raise CrsError("crs_exec_view failed")
        self._last = apply_reply(None, out[0])
        return self._last

    def tick(self, dirs: Sequence[str], force_in: Sequence[str], pos_in: Sequence[str]) -> TickInfo:
        """Step every live automaton once with this tick's qualitative inputs.

        One bridge call (``crs_exec_step/3``), or none when the inputs
        repeat those of a quiet tick (the module docstring). A finished
        execution stays as it is (its tick does not advance).

        Args:
            dirs: The directions given, normally :attr:`TickInfo.active`.
            force_in: Per direction, the force input (more/suit/less).
            pos_in: Per direction, the position input (more/suit/less).

        Raises:
            ParameterError: An unknown direction or value, or lists of
                different lengths (before anything reaches Prolog).
            PrologError: From the executor, e.g. ``existence_error(input, D)``
                when a direction the stage steps is not given.
        """
        code = input_code(dirs, force_in, pos_in)
        if code == self._quiet_code:
            # Prolog said this code is a fixpoint: the reply is the next tick.
            self._pending += 1
            self.skipped += 1
            info = _quiet(self._last, self._last.tick + 1)
            self._last = info
            return info
        if self._pending:
            args = [self._id, self._quiet_code, self._pending, code]
            self._pending = 0
        else:
            args = [self._id, code]
        self._quiet_code = -1
        self.calls += 1
        out = self._session.call("crs", "crs_exec_step", args, 1)
        if out is None:
            raise CrsError("crs_exec_step failed")
        reply = out[0]
        if type(reply) is int:
            info = _quiet(self._last, reply)
            if self.skip_quiet:
                self._quiet_code = code
        elif isinstance(reply, list):
            info = apply_reply(self._last, reply)
        else:
            raise CrsError(f"crs_exec_step returned {reply!r}")
        self._last = info
        return info

    def _sync(self) -> None:
        """Hand the ticks answered without a call to Prolog (``crs_exec_skip/3``)."""
        if self._pending:
            pending, self._pending = self._pending, 0
            self._session.call("crs", "crs_exec_skip", [self._id, self._quiet_code, pending], 0)

    def close(self) -> None:
        """Forget the execution in Prolog; idempotent."""
        if self._open:
            self._open = False
            self._session.call("crs", "crs_exec_close", [self._id], 0)
