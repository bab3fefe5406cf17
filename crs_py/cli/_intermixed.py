"""An argument parser that lets options and positionals mix freely.

``crs fsa stats approach_to --json my.pl`` puts a positional (the skill
file) after an option; plain argparse then reports it as unrecognised
because the ``FILES`` positional was already matched (empty) before
``--json``. :class:`IntermixedParser` parses with
:meth:`argparse.ArgumentParser.parse_known_intermixed_args` instead.
"""

from __future__ import annotations

import argparse
from typing import Any, Sequence


class IntermixedParser(argparse.ArgumentParser):
    """ArgumentParser whose known-args parsing is intermixed (leaf parsers only)."""

    _plain = False

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: Any = None
    ) -> tuple[argparse.Namespace, list[str]]:
        if self._plain:
            return super().parse_known_args(args, namespace)
        self._plain = True
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._plain = False


def make_intermixed(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Turn a parser made by ``add_parser`` into an :class:`IntermixedParser`."""
    parser.__class__ = IntermixedParser
    return parser
