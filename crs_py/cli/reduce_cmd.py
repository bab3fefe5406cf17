"""``crs reduce TASK [FILES...]``: the reduction tree of a task.

Prints the tree that constraint reduction (CRS) builds for TASK against the
skill base plus FILES, one process per line, indented by depth, each with
its kind and the file:line of the rule that reduced it. ``--json`` prints
the tree as JSON instead. A file with a syntax error, anything safe loading
refuses (``--trust`` consults FILES as trusted code instead) or an unknown
TASK exits with status 2.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any, Mapping

from crs_py.cli._intermixed import make_intermixed
from crs_py.cli.jsonout import emit
from crs_py.session import Session


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs reduce``."""
    parser = sub.add_parser(
        "reduce", help="show the reduction tree of a task",
        description="Reduce a task against the skill base and print the tree.",
    )
    make_intermixed(parser)
    parser.add_argument("task", metavar="TASK", help="e.g. peg_in_hole, touch(d2)")
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to consult first")
    parser.add_argument("--json", action="store_true", help="print the tree as JSON")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")
    parser.set_defaults(func=run)


def format_tree(tree: Mapping[str, Any], base: str | None = None) -> str:
    """The tree as indented text: ``process  [kind]  file:line``.

    Args:
        tree: A node of ``crs_reduce_json/2`` ({process, kind, children,
            file, line}).
        base: Show files relative to this directory when they are inside it.
    """
    lines: list[str] = []

    def where(node: Mapping[str, Any]) -> str:
        file = node.get("file")
        if not file:
            return ""
        shown = str(file)
        if base:
            try:
                rel = os.path.relpath(shown, base)
                if not rel.startswith(".."):
                    shown = rel
            except ValueError:
                pass
        line = node.get("line")
        return f"{shown}:{line}" if line else shown

    def walk(node: Mapping[str, Any], prefix: str, tail: str) -> None:
        text = f"{prefix}{node.get('process', '?')}"
        kind = node.get("kind")
        if kind:
            text += f"  [{kind}]"
        loc = where(node)
        if loc:
            text += f"  {loc}"
        lines.append(text)
        children = node.get("children") or []
        for i, child in enumerate(children):
            last = i == len(children) - 1
            walk(child, tail + ("└─ " if last else "├─ "), tail + ("   " if last else "│  "))

    walk(tree, "", "")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    """``crs reduce``: print the tree; exit 0."""
    with Session(args.files, trusted=args.trust) as session:
        tree = session.reduce(args.task)
    if args.json:
        emit(args, tree)
    else:
        print(format_tree(tree, os.getcwd()), end="")
    return 0
