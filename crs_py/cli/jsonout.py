"""The ``--json`` contract of every ``crs`` command: exactly one JSON object on stdout.

With ``--json``, whatever happens (success, a task that failed, bad input, an
interrupt), stdout holds exactly one JSON object followed by a newline, and
everything else goes to stderr. :class:`JsonChannel` makes that hold for text
that does not come through Python too (a skill file's directive printing from
Prolog, a C library): while it is open, file descriptor 1 points at stderr, and
the one object is written to a duplicate of the real stdout.

A command with ``--json`` hands its object to :func:`emit` (``emit(args, obj)``);
:func:`crs_py.cli.main` opens the channel around parsing and running the
command and, when the command ended without emitting (an error or an
interrupt), emits ``{"error": {"type": ..., "message": ...}, "exit": N}``.
A new command (``crs check``...) only needs to call :func:`emit` instead of
printing its object.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from types import TracebackType
from typing import Any, TextIO


class JsonChannel:
    """Owns stdout while a ``--json`` command runs.

    Args:
        enabled: False: a no-op channel (plain output, nothing redirected).

    Attributes:
        emitted: Whether the one object has been written.
    """

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.emitted = False
        self._saved_fd: int | None = None
        self._saved_stdout: TextIO | None = None
        self._object_to_fd = False

    def __enter__(self) -> "JsonChannel":
        if not self.enabled:
            return self
        sys.stdout.flush()
        on_fd1 = _writes_to_fd1(sys.stdout)
        # Text written to file descriptor 1 (Prolog, C libraries) goes to stderr
        # while the channel is open. The object goes to the real fd 1 when
        # Python's stdout writes there, else to Python's stdout object (a host or
        # a test replaced it with a stream of its own, e.g. pytest's capsys).
        self._object_to_fd = on_fd1
        self._saved_fd = None
        try:
            os.fstat(1)
            self._saved_fd = os.dup(1)
            os.dup2(2, 1)
        except OSError:  # no real file descriptors: Python-level only
            self._saved_fd = None
        self._saved_stdout = sys.stdout
        sys.stdout = sys.stderr
        return self

    def emit(self, obj: Any, indent: int | None = None, sort_keys: bool = False) -> None:
        """Write the one JSON object to the real stdout (a second call is a bug).

        Args:
            obj: The object (anything :func:`json.dumps` takes).
            indent: ``json.dumps``'s indent.
            sort_keys: ``json.dumps``'s sort_keys.

        Raises:
            RuntimeError: An object was already written.
        """
        if self.emitted:
            raise RuntimeError("--json: a command emitted a second JSON object")
        text = json.dumps(obj, indent=indent, sort_keys=sort_keys) + "\n"
        self.emitted = True
        blocked = hasattr(signal, "pthread_sigmask")
        if blocked:  # the object is written whole or not at all: no SIGINT in between
            old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            self._write(text)
        finally:
            if blocked and signal.SIGINT not in old:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

    def _write(self, text: str) -> None:
        if not self.enabled:
            sys.stdout.write(text)
            sys.stdout.flush()
            return
        sys.stderr.flush()
        if self._saved_fd is not None and self._object_to_fd:
            data = text.encode("utf-8")
            while data:
                data = data[os.write(self._saved_fd, data):]
        elif self._saved_stdout is not None:
            self._saved_stdout.write(text)
            self._saved_stdout.flush()

    def close(self) -> None:
        """Give stdout back (idempotent)."""
        if self._saved_stdout is not None:
            sys.stdout = self._saved_stdout
            self._saved_stdout = None
        if self._saved_fd is not None:
            try:
                sys.stderr.flush()
                os.dup2(self._saved_fd, 1)
            finally:
                os.close(self._saved_fd)
                self._saved_fd = None

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def _writes_to_fd1(stream: TextIO) -> bool:
    """Whether ``stream`` writes to what file descriptor 1 is open on.

    Its descriptor is 1, or another descriptor on the same open file (a
    capture that duplicated its file onto fd 1, as pytest's ``capfd`` does).
    """
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return False
    if fd == 1:
        return True
    try:
        mine, one = os.fstat(fd), os.fstat(1)
    except OSError:
        return False
    return (mine.st_dev, mine.st_ino) == (one.st_dev, one.st_ino)


def error_object(kind: str, message: str, status: int) -> dict[str, Any]:
    """The object of a command that ended without a result: ``{"error": {...}, "exit": N}``."""
    return {"error": {"type": kind, "message": message}, "exit": status}


def emit(args: argparse.Namespace, obj: Any, indent: int | None = None,
         sort_keys: bool = False) -> None:
    """Print the command's one JSON object (through the channel :func:`crs_py.cli.main` opened).

    Every command with ``--json`` prints its object through this, never with
    ``print``: inside the channel ``sys.stdout`` is stderr.
    """
    channel = getattr(args, "json_channel", None)
    if channel is None:
        print(json.dumps(obj, indent=indent, sort_keys=sort_keys))
        sys.stdout.flush()
    else:
        channel.emit(obj, indent, sort_keys)


def wants_json(argv: list[str]) -> bool:
    """Whether a command line asks for ``--json`` (before ``--``, as argparse reads it)."""
    for arg in argv:
        if arg == "--":
            return False
        if arg == "--json":
            return True
    return False
