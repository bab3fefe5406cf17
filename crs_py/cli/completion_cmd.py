"""``crs completion [bash|zsh|fish|tcsh|powershell]``: the shell's completion script.

Completion comes from argcomplete: the script makes the shell call ``crs``
itself (with ``_ARGCOMPLETE`` set) to complete commands, options and choices.
Install it for bash with::

    eval "$(crs completion bash)"      # in ~/.bashrc
"""

from __future__ import annotations

import argparse
from typing import Any

SHELLS = ("bash", "zsh", "fish", "tcsh", "powershell")


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs completion``."""
    parser = sub.add_parser(
        "completion", help="print the shell completion script",
        description='Print the completion script of a shell; e.g. eval "$(crs completion bash)".')
    parser.add_argument("shell", nargs="?", choices=SHELLS, default="bash",
                        help="the shell (default bash)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the script; exit 0."""
    import argcomplete

    print(argcomplete.shellcode(["crs"], shell=args.shell), end="")
    return 0
