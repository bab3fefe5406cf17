"""``crs fsa stats|show``: automata of primitives and control skills, stage graphs of skills.

``crs fsa stats NAME [--variant new|legacy] [--full] [--json] [FILES...]``
prints the number of states and transitions and the initial, success and
fail sets of a primitive, control skill or product; of a skill or task (two
or more stages) it reports the whole: its skills and stages with the size of
each stage's automaton (``--full``: the first stage's automaton instead).
``crs fsa show NAME [--format dot|png|svg] [-o FILE] [--full] [...]`` draws
it with Graphviz: a skill or task as its stage graph, ``--full`` the first
stage's whole product automaton. The format follows ``-o``'s extension when
``--format`` is absent (dot text goes to stdout without ``-o``); ``dot`` gets
``--timeout`` seconds and a clean error (exit 1) when it gives up. FILES are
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
from crs_py.cli._variant import add_variant_option
from crs_py.cli.jsonout import emit
from crs_py.errors import CrsError, ParameterError
from crs_py.session import Session


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs fsa`` with its ``stats`` and ``show`` actions."""
    parser = sub.add_parser(
        "fsa", help="automata of primitives, control skills and products",
        description="Inspect the automaton of a primitive, control skill or product, "
                    "or the stage graph of a skill or task.",
    )
    actions = parser.add_subparsers(
        dest="fsa_action", required=True, parser_class=IntermixedParser
    )

    stats = actions.add_parser("stats", help="states, transitions, initial/success/fail")
    _common(stats)
    stats.add_argument("--json", action="store_true", help="print one JSON object")
    stats.set_defaults(func=run_stats)

    show = actions.add_parser("show", help="draw the automaton or stage graph with Graphviz")
    _common(show)
    show.add_argument("--format", choices=fsa_render.FORMATS, default=None,
                      help="output format (default: -o's extension, else dot)")
    show.add_argument("-o", "--output", type=Path, default=None,
                      help="write to this file (default: dot text to stdout)")
    show.add_argument("--collapse", choices=("auto", "yes", "no"), default="auto",
                      help="merge edges into counts and hide self-loops (default: "
                      f"auto, when over {fsa_render.BIG_STATES} states)")
    show.add_argument("--timeout", dest="timeout_s", type=float,
                      default=fsa_render.DOT_TIMEOUT_S, metavar="S",
                      help=f"seconds Graphviz may take (default {fsa_render.DOT_TIMEOUT_S:g})")
    show.set_defaults(func=run_show)


def _common(parser: argparse.ArgumentParser) -> None:
    """The NAME, --variant, --full, FILES and --trust arguments of both actions."""
    parser.add_argument("name", metavar="NAME",
                        help="e.g. approach_to, approach_to(d1), 'fit(d1,d2)', peg_in_hole")
    add_variant_option(parser, "the paper's automaton (new) or the earlier one (legacy)")
    parser.add_argument("--full", action="store_true",
                        help="of a skill or task: the first stage's whole automaton "
                             "instead of the stage graph")
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to consult first")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")


def _load(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """``("graph", stage graph)`` of a skill or task, else ``("fsa", automaton)``.

    A name of one stage (a primitive, control skill or product), or any name
    with ``--full``, gives its automaton.
    """
    with Session(args.files, trusted=args.trust) as session:
        fsa = session.fsa(args.name, args.variant)  # unknown or bad names: exit 2 here
        if args.full or fsa.get("kind") == "primitive" or len(fsa.get("stages") or []) < 2 \
                and len(fsa.get("skills") or []) < 2:
            return "fsa", fsa
        return "graph", session.stage_graph(args.name, args.variant)


def run_stats(args: argparse.Namespace) -> int:
    """``crs fsa stats``: print the summary; exit 0."""
    what, data = _load(args)
    if args.json:
        emit(args, fsa_render.stats(data) if what == "fsa" else fsa_render.stage_stats(data))
    elif what == "fsa":
        sys.stdout.write(fsa_render.stats_text(data))
    else:
        sys.stdout.write(fsa_render.stage_stats_text(data))
    return 0


def run_show(args: argparse.Namespace) -> int:
    """``crs fsa show``: write the diagram; exit 0 (1 when Graphviz gives up)."""
    fmt = fsa_render.format_of(None if args.output is None else str(args.output), args.format)
    if fmt != "dot" and args.output is None and sys.stdout.isatty():
        raise ParameterError("--output", f"{fmt} is binary: give -o FILE")
    if not args.timeout_s > 0:
        raise ParameterError("--timeout", f"must be a positive number of seconds, got {args.timeout_s}")
    what, data = _load(args)
    if what == "fsa":
        collapse = {"auto": None, "yes": True, "no": False}[args.collapse]
        dot = fsa_render.to_dot(data, collapse)
    else:
        dot = fsa_render.stage_graph_dot(data)
    try:
        picture = fsa_render.render(dot, fmt, timeout_s=args.timeout_s)
    except CrsError as exc:
        raise CrsError(f"{args.name}: {exc}") from None
    if args.output is None:
        sys.stdout.buffer.write(picture)
        sys.stdout.flush()
    else:
        try:
            args.output.write_bytes(picture)
        except OSError as exc:
            raise ParameterError("--output", f"cannot write {args.output}: {exc}") from exc
        print(f"wrote {args.output} ({len(picture)} bytes)", file=sys.stderr)
    return 0
