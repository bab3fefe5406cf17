"""One execution of a task in the Prolog executor, seen from Python.

The executor's state lives in Prolog (``prolog/executor.pl``, kept by handle
in ``prolog/crs.pl``); Python passes an integer handle and flat lists across
the bridge, once per control tick. :class:`TickInfo` is what comes back.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from crs_py.errors import CrsError
from crs_py.session import Session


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
        events: Events of this tick (Prolog term texts), oldest first.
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

    @staticmethod
    def from_json(text: str) -> "TickInfo":
        """Decode the JSON object of ``crs_exec_info_json/2``."""
        d: dict[str, Any] = json.loads(text)
        commands = {
            str(k): DirCommand(str(v["mode"]), str(v["output"]), tuple(float(x) for x in v["range"]))  # type: ignore[arg-type]
            for k, v in (d.get("commands") or {}).items()
        }
        return TickInfo(
            tick=int(d.get("tick", 0)),
            status=str(d.get("status")),
            reason=None if d.get("reason") is None else str(d["reason"]),
            skill=str(d.get("skill") or ""),
            phase=str(d.get("phase") or ""),
            states={str(k): str(v) for k, v in (d.get("states") or {}).items()},
            commands=commands,
            active=tuple(str(x) for x in (d.get("active") or ())),
            events=tuple(str(x) for x in (d.get("events") or ())),
        )


class ExecHandle:
    """A task started in the Prolog executor; step it with :meth:`tick`.

    Args:
        session: The Prolog session (skill base and user files loaded).
        task: The task as text, e.g. ``"peg_in_hole"``.
        variant: ``"new"`` or ``"legacy"`` automata.

    Raises:
        UnknownSkillError, ParameterError, PrologError: from ``crs_exec_start/3``.

    Example:
        >>> with Session() as s:                                # doctest: +SKIP
        ...     h = ExecHandle(s, "touch(d2)")
        ...     info = h.tick(["d2"], ["less"], ["more"])
        ...     h.close()
    """

    def __init__(self, session: Session, task: str, variant: str = "new") -> None:
        self._session = session
        out = session.call("crs", "crs_exec_start", [task, variant], 1)
        if out is None:
            raise CrsError(f"crs_exec_start failed for {task}")
        self._id = out[0]
        self._open = True

    def info(self) -> TickInfo:
        """The executor's current view (no step)."""
        out = self._session.call("crs", "crs_exec_info_json", [self._id], 1)
        if out is None or not isinstance(out[0], str):
            raise CrsError("crs_exec_info_json failed")
        return TickInfo.from_json(out[0])

    def tick(self, dirs: Sequence[str], force_in: Sequence[str], pos_in: Sequence[str]) -> TickInfo:
        """Step every live automaton once with this tick's qualitative inputs.

        Args:
            dirs: The directions given, normally :attr:`TickInfo.active`.
            force_in: Per direction, the force input (more/suit/less).
            pos_in: Per direction, the position input (more/suit/less).
        """
        out = self._session.call(
            "crs", "crs_exec_tick", [self._id, list(dirs), list(force_in), list(pos_in)], 1
        )
        if out is None or not isinstance(out[0], str):
            raise CrsError("crs_exec_tick failed")
        return TickInfo.from_json(out[0])

    def close(self) -> None:
        """Forget the execution in Prolog; idempotent."""
        if self._open:
            self._open = False
            self._session.call("crs", "crs_exec_stop", [self._id], 0)
