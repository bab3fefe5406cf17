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

from typing import Sequence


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

    Attributes:
        term: The error term as Prolog prints it.
    """

    def __init__(self, term: str, detail: str = "") -> None:
        self.term = term
        super().__init__(detail or term)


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
