"""``crs fsa stats|show``: the automaton of a primitive, control skill or product.

``crs fsa stats NAME [--variant new|legacy] [--json] [FILES...]`` prints the
number of states and transitions and the initial, success and fail sets;
``crs fsa show NAME --format dot|png|svg [-o FILE] [--variant ...] [FILES...]``
draws it with Graphviz (dot text goes to stdout without ``-o``). FILES are
user skill files consulted before NAME is looked up; a file with a syntax
error or an unknown NAME exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from crs_py import fsa_render
from crs_py.cli._intermixed import IntermixedParser
from crs_py.cli.jsonout import emit
from crs_py.errors import ParameterError
from crs_py.session import Session
from crs_py.variants import VARIANTS, canonical_variant


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs fsa`` with its ``stats`` and ``show`` actions."""
    parser = sub.add_parser(
        "fsa", help="automata of primitives, control skills and products",
        description="Inspect the automaton of a primitive, control skill or product.",
    )
    actions = parser.add_subparsers(
        dest="fsa_action", required=True, parser_class=IntermixedParser
    )

    stats = actions.add_parser("stats", help="states, transitions, initial/success/fail")
    _common(stats)
    stats.add_argument("--json", action="store_true", help="print one JSON object")
    stats.set_defaults(func=run_stats)

    show = actions.add_parser("show", help="draw the automaton with Graphviz")
    _common(show)
    show.add_argument("--format", choices=fsa_render.FORMATS, default="dot",
                      help="output format (default dot)")
    show.add_argument("-o", "--output", type=Path, default=None,
                      help="write to this file (default: dot text to stdout)")
    show.add_argument("--collapse", choices=("auto", "yes", "no"), default="auto",
                      help="merge edges into counts and hide self-loops (default: "
                      f"auto, when over {fsa_render.BIG_STATES} states)")
    show.set_defaults(func=run_show)


def _common(parser: argparse.ArgumentParser) -> None:
    """The NAME, --variant, FILES and --trust arguments of both actions."""
    parser.add_argument("name", metavar="NAME",
                        help="e.g. approach_to, approach_to(d1), 'fit(d1,d2)', position_to_s")
    parser.add_argument("--variant", "--fsa", dest="variant", choices=VARIANTS, type=canonical_variant,
                        default="new",
                        help="the paper's automaton (new) or the earlier one (legacy); "
                             "--fsa is an alias")
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to consult first")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")


def _load(args: argparse.Namespace) -> dict[str, Any]:
    """The automaton of ``args.name`` (``args.variant``) after consulting ``args.files``."""
    with Session(args.files, trusted=args.trust) as session:
        return session.fsa(args.name, args.variant)


def run_stats(args: argparse.Namespace) -> int:
    """``crs fsa stats``: print the summary; exit 0."""
    fsa = _load(args)
    if args.json:
        emit(args, fsa_render.stats(fsa))
    else:
        sys.stdout.write(fsa_render.stats_text(fsa))
    return 0


def run_show(args: argparse.Namespace) -> int:
    """``crs fsa show``: write the diagram; exit 0."""
    if args.format != "dot" and args.output is None and sys.stdout.isatty():
        raise ParameterError("--output", f"{args.format} is binary: give -o FILE")
    fsa = _load(args)
    collapse = {"auto": None, "yes": True, "no": False}[args.collapse]
    data = fsa_render.render(fsa_render.to_dot(fsa, collapse), args.format)
    if args.output is None:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
    else:
        try:
            args.output.write_bytes(data)
        except OSError as exc:
            raise ParameterError("--output", f"cannot write {args.output}: {exc}") from exc
        print(f"wrote {args.output} ({len(data)} bytes)", file=sys.stderr)
    return 0
