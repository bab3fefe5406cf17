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

from crs_py.cli._parser import CrsParser


class IntermixedParser(CrsParser):
    """CrsParser whose known-args parsing is intermixed (leaf parsers only)."""

    _plain = False

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: Any = None
    ) -> tuple[argparse.Namespace, list[str]]:
        if self._plain:
            return argparse.ArgumentParser.parse_known_args(self, args, namespace)
        self.check_options(args)
        self._plain = True
        try:
            ns, extras = self.parse_known_intermixed_args(args, namespace)
        finally:
            self._plain = False
        self.check_extras(extras)
        return ns, extras


def make_intermixed(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Turn a parser made by ``add_parser`` into an :class:`IntermixedParser`."""
    parser.__class__ = IntermixedParser
    return parser
