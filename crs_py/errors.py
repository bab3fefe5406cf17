"""The exception hierarchy of crs.

Every error the package raises on purpose derives from :class:`CrsError`.
:class:`InputError` and its subclasses mean the user gave something bad (a
malformed skill file, an unknown skill, a bad parameter); the command-line tool
exits with status 2 for them. Other :class:`CrsError` subclasses are faults at
run time (a sensor fault, an unreachable pose, a force-limit stop).
"""

from __future__ import annotations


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
    """A task, skill, control skill or primitive name that the skill base lacks."""

    def __init__(self, name: str, detail: str = "") -> None:
        self.name = name
        msg = f"unknown skill: {name}"
        super().__init__(f"{msg} ({detail})" if detail else msg)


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


class SimError(CrsError):
    """A fault in the simulated world or the robot library."""


class UnreachablePoseError(SimError):
    """Inverse kinematics cannot reach a commanded tool pose."""


class SafetyStop(SimError):
    """The robot stopped itself: force limit or workspace limit.

    Attributes:
        reason: Short machine-readable reason, e.g. ``"force_limit"``.
    """

    def __init__(self, reason: str, detail: str) -> None:
        self.reason = reason
        super().__init__(f"{reason}: {detail}")


class SensorFault(SimError):
    """The force/torque sensor or pose reading gave no usable value."""
