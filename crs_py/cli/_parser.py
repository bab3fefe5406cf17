"""The argument parser class of every ``crs`` command.

:class:`CrsParser` is :class:`argparse.ArgumentParser` with the command
line's conventions: an error prints the usage of the (sub)command that
failed, not the top-level one; an unknown option of a subcommand is
reported by that subcommand; a mistyped command, choice or option gets a
"did you mean"; a ``FILES...`` positional (optional) is never said to be
required.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from typing import Any, NoReturn, Sequence

_CHOICE = re.compile(r"invalid choice: '([^']*)' \(choose from (.*)\)")
_UNRECOGNISED = "unrecognized arguments: "
_REQUIRED = "the following arguments are required: "


def close_match(word: str, candidates: Sequence[str]) -> str | None:
    """The candidate closest to ``word`` (difflib, ratio >= 0.6), or None."""
    found = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return found[0] if found else None


class CrsParser(argparse.ArgumentParser):
    """ArgumentParser whose errors name the failing subcommand and suggest a fix."""

    def _is_leaf(self) -> bool:
        return self._subparsers is None

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: Any = None
    ) -> tuple[argparse.Namespace, list[str]]:
        if self._is_leaf():
            self.check_options(args)
        ns, extras = super().parse_known_args(args, namespace)
        if self._is_leaf():
            self.check_extras(extras)
        return ns, extras

    def check_options(self, args: Sequence[str] | None) -> None:
        """Report a ``--long`` option this (sub)command lacks before anything else.

        (Otherwise a missing positional would be reported first, without
        the hint for the mistyped option.) Abbreviations argparse accepts
        pass; nothing after ``--`` is looked at.
        """
        options = [o for o in self._option_string_actions if o.startswith("--")]
        unknown = []
        for word in args or ():
            if word == "--":
                break
            if word.startswith("--"):
                name = word.split("=", 1)[0]
                if not any(o.startswith(name) for o in options):
                    unknown.append(word)
        if unknown:
            self.error(_UNRECOGNISED + " ".join(unknown))

    def check_extras(self, extras: Sequence[str]) -> None:
        """Report unknown arguments as this (sub)command's error."""
        if extras:
            self.error(_UNRECOGNISED + " ".join(extras))

    def _suggest(self, message: str) -> str:
        """``message`` with a "did you mean" (or a corrected required list)."""
        match = _CHOICE.search(message)
        if match:
            choices = [c.strip().strip("'") for c in match.group(2).split(",")]
            best = close_match(match.group(1), choices)
            return f"{message}; did you mean {best!r}?" if best else message
        if message.startswith(_UNRECOGNISED):
            options = [o for o in self._option_string_actions if o.startswith("--")]
            hints = []
            for word in message[len(_UNRECOGNISED):].split():
                name = word.split("=", 1)[0]
                if name.startswith("-"):
                    best = close_match(name, options)
                    if best:
                        hints.append((best, name))
            if len(hints) == 1:
                return f"{message}; did you mean {hints[0][0]}?"
            if hints:
                shown = ", ".join(f"{best} for {name}" for best, name in hints)
                return f"{message}; did you mean {shown}?"
            return message
        if message.startswith(_REQUIRED):
            optional = {a.metavar or a.dest for a in self._actions
                        if a.nargs in ("*", "?") and not a.option_strings}
            names = [n for n in message[len(_REQUIRED):].split(", ") if n not in optional]
            return _REQUIRED + ", ".join(names)
        return message

    def error(self, message: str) -> NoReturn:
        """Print this parser's usage and the message (with a suggestion); exit 2."""
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {self._suggest(message)}\n"
                     f"(see {self.prog} --help)\n")
