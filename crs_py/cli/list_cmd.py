"""``crs list [FILES...]``: every task, skill, control skill and primitive.

Prints one line per name of the skill base plus FILES, grouped by kind
(task, skill, control skill, primitive): the head, the body (a primitive's
quantity and target) and the file:line that defines it (relative to the
current directory when inside it). ``--kind`` keeps one kind; ``--json``
prints one JSON object ``{"entries": [{name, kind, head, body, file, line}]}``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from crs_py.catalog import KINDS, Entry
from crs_py.cli._intermixed import make_intermixed
from crs_py.cli.jsonout import emit
from crs_py.session import Session


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs list``."""
    parser = sub.add_parser(
        "list", help="list every task, skill, control skill and primitive",
        description="List every task, skill, control skill and primitive of the skill "
                    "base (plus FILES) with the file:line that defines it.")
    make_intermixed(parser)
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to consult first")
    parser.add_argument("--kind", choices=[k for k in KINDS if k != "rule"],
                        help="list only this kind")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")
    parser.set_defaults(func=run)


def format_entries(entries: list[Entry], base: str | None = None) -> str:
    """The entries as aligned text, grouped by kind, one per line."""
    ordered = sorted(entries, key=lambda e: KINDS.index(e.kind) if e.kind in KINDS else 99)
    if not ordered:
        return ""
    w_kind = max(len(e.kind) for e in ordered)
    w_head = max(len(e.head) for e in ordered)
    w_body = max(len(e.body) for e in ordered)
    return "".join(f"{e.kind:<{w_kind}}  {e.head:<{w_head}}  {e.body:<{w_body}}  "
                   f"{e.where(base)}\n" for e in ordered)


def run(args: argparse.Namespace) -> int:
    """``crs list``: print the catalog; exit 0."""
    with Session(args.files, trusted=args.trust) as session:
        entries = session.catalog()
    if args.kind:
        entries = [e for e in entries if e.kind == args.kind]
    if args.json:
        emit(args, {"entries": [e.to_dict() for e in entries]})
    else:
        print(format_entries(entries, os.getcwd()), end="")
    return 0
