"""The exception hierarchy of crs.

Every error the package raises on purpose derives from :class:`CrsError`.
:class:`InputError` and its subclasses mean the user gave something bad (a
malformed skill file, an unknown skill, a bad parameter); the command-line tool
exits with status 2 for them. :class:`RunFault` and its subclasses are faults at
run time that any robot library can raise (a sensor fault, an unreachable
pose, a force-limit stop); :class:`SimError` is a fault of the simulator
itself.
"""

from __future__ import annotations

from typing import Any, Sequence


class CrsError(Exception):
    """Root of every error raised by crs."""


class InputError(CrsError):
    """Bad input from the user: the CLI exits with status 2."""


class SkillFileError(InputError):
    """A consulted skill file has a syntax error or a load warning.

    Attributes:
        file: Path of the file as given to consult.
        line: 1-based line number, or 0 when unknown.
        column: 1-based column number, or 0 when unknown.
        detail: Prolog's own message.
    """

    def __init__(self, file: str, line: int, column: int, detail: str) -> None:
        self.file = file
        self.line = line
        self.column = column
        self.detail = detail
        where = (f"{file}:{line}:{column}" if column else f"{file}:{line}") if line else file
        super().__init__(f"{where}: {detail}")


class HaltError(InputError):
    """Prolog code called ``halt/0,1``; crs refused it and ended the query instead.

    The process keeps running (an embedded Prolog that halts would end the
    Python process); the command-line tool exits with status 2.
    """


class UnknownSkillError(InputError):
    """A task, skill, control skill or primitive name that the skill base lacks.

    Attributes:
        name: The name as given.
        known: The names the skill base has (empty when not looked up).
        suggestion: The closest known name ("did you mean"), or None.
    """

    def __init__(self, name: str, detail: str = "", *, known: Sequence[str] = (),
                 suggestion: str | None = None, hint: str = "") -> None:
        self.name = name
        self.known = tuple(known)
        self.suggestion = suggestion
        msg = f"unknown skill: {name}"
        super().__init__((f"{msg} ({detail})" if detail else msg) + hint)


class ParameterError(InputError):
    """A bad parameter value or an unknown parameter key.

    Attributes:
        key: The parameter's name.
    """

    def __init__(self, key: str, detail: str) -> None:
        self.key = key
        super().__init__(f"parameter {key}: {detail}")


class PrologError(CrsError):
    """An error term raised inside Prolog, carried to Python.

    The bridge reads the term's structure (never its text) into the fields
    below, so a caller maps an error by its functor: ``error(domain_error(
    fsa_variant, foo), context(crs:crs_exec_open/3, _))`` has ``functor
    "error"``, ``kind "domain_error"``, ``culprits ("fsa_variant", "foo")``
    and ``context ("crs", "crs_exec_open", 3)``.

    Attributes:
        term: The error term as Prolog prints it (for messages only).
        functor: The name of the exception term (``"error"``, ``"stop"``...).
        kind: For ``error(Formal, Context)`` the name of Formal
            (``"domain_error"``); for another compound the name of its first
            argument (``stop(time_limit(5), F, L)``: ``"time_limit"``); else
            None.
        culprits: The arguments of Formal (of the first argument for another
            compound): atoms as ``str``, numbers as numbers, compound
            arguments as their text (shown, never parsed).
        context: ``(module, name, arity)`` of the predicate in
            ``context(Module:Name/Arity, Message)`` (module ``""`` when not
            qualified), else None.
        message: The Message of that context when it is text, else None.
    """

    def __init__(
        self,
        term: str,
        detail: str = "",
        *,
        functor: str | None = None,
        kind: str | None = None,
        culprits: tuple[object, ...] = (),
        context: tuple[str, str, int] | None = None,
        message: str | None = None,
    ) -> None:
        self.term = term
        self.functor = functor
        self.kind = kind
        self.culprits = culprits
        self.context = context
        self.message = message
        super().__init__(detail or term)

    def parts(self) -> dict[str, Any]:
        """The structured fields, to build a copy with another detail text."""
        return {"functor": self.functor, "kind": self.kind, "culprits": self.culprits,
                "context": self.context, "message": self.message}


class RunFault(CrsError):
    """A fault while the robot runs, which any robot library (a simulator or a
    real robot's driver) and the Sensor and Robot processes may raise: a
    safety stop, a sensor fault, an unreachable pose. The scheduler ends the
    run with it as the reason; it is not bad input."""


class SimError(CrsError):
    """A fault of the simulated world itself (PyBullet, rendering), not of the run."""


class UnreachablePoseError(RunFault):
    """Inverse kinematics cannot reach a commanded tool pose."""


class SafetyStop(RunFault):
    """The robot stopped itself: force limit or workspace limit.

    Attributes:
        reason: Short machine-readable reason, e.g. ``"force_limit"``.
    """

    def __init__(self, reason: str, detail: str) -> None:
        self.reason = reason
        super().__init__(f"{reason}: {detail}")


class SensorFault(RunFault):
    """The force/torque sensor or pose reading gave no usable value."""


class UnreachableTaskError(InputError):
    """A landmark pose of the task is out of the arm's reach (checked before anything moves).

    Attributes:
        landmark: The landmark's name.
        pose: The tool pose it needs, as text (position mm, orientation deg, in W).
    """

    def __init__(self, landmark: str, pose: str, detail: str) -> None:
        self.landmark = landmark
        self.pose = pose
        super().__init__(f"landmark {landmark} is unreachable: tool at {pose}: {detail}")


class SkillError(InputError):
    """A process that cannot run as written: it reduces forever, a target it
    needs does not exist in the knowledge base, or its head has unbound
    variables. The message is one line naming the skill and its rule's file:line."""
