"""The ``crs`` command-line tool.

Each subcommand lives in its own module with an ``add_parser(subparsers)``
function that registers it and sets ``func`` to a callable taking the parsed
namespace and returning an exit status. Exit status: 0 success, 1 a task that
ran and failed, 2 bad input (:class:`crs_py.errors.InputError`), 130 interrupted.
With ``--json`` every command prints exactly one JSON object on stdout on
every exit path (:mod:`crs_py.cli.jsonout`).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import sys
import threading
from typing import Sequence, TextIO

from crs_py.cli.jsonout import JsonChannel, error_object, wants_json
from crs_py.errors import CrsError, InputError


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    from crs_py import __version__
    from crs_py.cli import (
        bench_cmd,
        check_cmd,
        completion_cmd,
        examples_cmd,
        experiment_cmd,
        fsa_cmd,
        list_cmd,
        reduce_cmd,
        repl_cmd,
        replay_cmd,
        run_cmd,
    )
    from crs_py.cli._parser import CrsParser

    parser = CrsParser(
        prog="crs",
        description="Robot assembly skills as Prolog rules, run on a simulated arm.",
    )
    parser.add_argument("--version", action="version", version=f"crs {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=CrsParser)
    for module in (run_cmd, list_cmd, reduce_cmd, fsa_cmd, check_cmd, repl_cmd, bench_cmd,
                   experiment_cmd, replay_cmd, examples_cmd, completion_cmd):
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``crs``; returns the exit status.

    With ``--json`` stdout holds exactly one JSON object on every exit path
    (see :mod:`crs_py.cli.jsonout`): the command's, or
    ``{"error": {"type", "message"}, "exit": N}`` when it ended without one,
    an interrupt (exit 130) included. SIGINT is held off while stdout is
    being switched and while the object is written, and ignored once the
    status is decided when run as the ``crs`` program (``argv`` None: a
    Ctrl-C while the interpreter shuts down must not print a traceback over
    the result).

    Bare ``crs`` prints the help (exit 0). When the shell asks for
    completions (argcomplete's ``_ARGCOMPLETE``), this answers and exits.
    """
    if "_ARGCOMPLETE" in os.environ:
        import argcomplete

        argcomplete.autocomplete(build_parser())
    args_list = list(sys.argv[1:] if argv is None else argv)
    if not args_list:
        build_parser().print_help()
        return 0
    _mask_sigint(True)
    try:
        with JsonChannel(wants_json(args_list)) as channel:
            _mask_sigint(False)
            try:
                status, error = _dispatch(args_list, channel)
            except KeyboardInterrupt:
                status, error = 130, error_object("interrupted", "interrupted (SIGINT)", 130)
            finally:
                _mask_sigint(True)
            if channel.enabled and not channel.emitted:
                channel.emit(error or {"exit": status})
        return status
    finally:
        if argv is None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # the process is about to exit
        _mask_sigint(False)


def _mask_sigint(block: bool) -> None:
    """Hold off (or let through) SIGINT on this thread, where the platform can."""
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK if block else signal.SIG_UNBLOCK, {signal.SIGINT})


def _dispatch(argv: list[str], channel: JsonChannel) -> tuple[int, dict[str, object] | None]:
    """Parse and run one command; its status and, when it ended without a result, the error object."""
    parser = build_parser()
    try:
        if channel.enabled:
            captured = io.StringIO()
            with contextlib.redirect_stderr(_Tee(captured, sys.stderr)), \
                    contextlib.redirect_stdout(captured):
                args = parser.parse_args(argv)
        else:
            args = parser.parse_args(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        if not channel.enabled:
            raise
        text = captured.getvalue()
        if code == 0:  # --help: the text on stderr, the object says so
            sys.stderr.write(text)
            return 0, {"help": text, "exit": 0}
        lines = [ln for ln in text.strip().splitlines() if ln.strip()]
        # The parser's "PROG: error: ..." line (a "(see PROG --help)" hint follows it).
        errors = [ln for ln in lines if ": error: " in ln]
        message = errors[-1] if errors else lines[-1] if lines else "bad command line"
        return code, error_object("usage", message, code)
    args.json_channel = channel
    try:
        _check_common(args)
        status: int = args.func(args)
        return status, None
    except InputError as exc:
        print(f"crs: error: {exc}", file=sys.stderr)
        return 2, error_object(type(exc).__name__, str(exc), 2)
    except CrsError as exc:
        print(f"crs: failed: {exc}", file=sys.stderr)
        return 1, error_object(type(exc).__name__, str(exc), 1)
    except KeyboardInterrupt:
        print("crs: interrupted", file=sys.stderr)
        return 130, error_object("interrupted", "interrupted (SIGINT)", 130)


def _check_common(args: argparse.Namespace) -> None:
    """Checks of arguments several commands share: a task text, skill files.

    Raises:
        InputError: An empty task or name; a directory given as a skill file.
    """
    for key in ("task", "name"):
        value = getattr(args, key, None)
        if isinstance(value, str) and not value.strip():
            raise InputError(f"the {key} is empty: give one such as peg_in_hole or touch(d2)")
    for path in getattr(args, "files", None) or ():
        if os.path.isdir(path):
            raise InputError(f"{path}: is a directory, not a skill file")


class _Tee(io.TextIOBase):
    """A text stream writing to two streams (argparse's message: to stderr and kept)."""

    def __init__(self, first: TextIO, second: TextIO) -> None:
        self._streams = (first, second)

    def write(self, text: str) -> int:
        for stream in self._streams:
            stream.write(text)
        return len(text)

    def flush(self) -> None:
        for stream in self._streams:
            stream.flush()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
