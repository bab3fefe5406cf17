"""``crs repl [FILES...]``: SWI-Prolog's toplevel with the skill language and a live world.

Usage::

    crs repl [FILES...] [--scenario FILE] [--set KEY=VALUE ...] [--seed N]
        [--variant new|legacy] [--gui] [--no-banner]

The skill language is loaded, then the REPL's predicates (``prolog/repl.pl``),
then each FILE (a file with an error or warning exits 2 before the prompt).
The scenario is built as for ``crs run``: defaults, ``--scenario`` file, each
``--set``, ``--seed``. See ``docs/repl.md``. Exit status 0 after Ctrl-D or
``halt.``; ``halt(N).`` exits N.
"""

from __future__ import annotations

import argparse
from typing import Any

from crs_py.cli._variant import add_variant_option
from crs_py.errors import InputError
from crs_py.scenario import set_help


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs repl``."""
    parser = sub.add_parser(
        "repl", help="Prolog toplevel with the skill language and a simulated work cell",
        description="SWI-Prolog's toplevel with the skill language loaded and a "
                    "simulated work cell attached: run(Task, Result), reduce(Task, Tree), "
                    "reset_world, set_scenario(Key, Value), scenario(Key, Value). "
                    "Leave with Ctrl-D or halt.")
    parser.add_argument("files", nargs="*", metavar="FILE", help="skill files to consult")
    parser.add_argument("--scenario", metavar="FILE",
                        help="scenario file (TOML, or JSON by extension .json)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help=set_help())
    parser.add_argument("--seed", metavar="N", help="seed of every random draw (overrides)")
    add_variant_option(parser, "automaton variant of run/2 (default new)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet GUI")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")
    parser.add_argument("--no-banner", dest="banner", action="store_false",
                        help="do not print the greeting")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Open the session and the REPL, consult FILES, run the toplevel."""
    from crs_py.cli.run_cmd import build_scenario
    from crs_py.repl import Repl
    from crs_py.session import Session

    if args.gui:
        from crs_sim.display import display_available

        if not display_available():
            raise InputError("--gui needs a display, and DISPLAY is not set")
    scenario = build_scenario(args)
    with Session(scenario=scenario, variant=args.variant) as session:
        with Repl(session, gui=args.gui) as repl:
            for path in args.files:
                session.consult(path, trusted=args.trust)
            return repl.loop(banner=args.banner)
