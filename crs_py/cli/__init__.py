"""The ``crs`` command-line tool.

Each subcommand lives in its own module with an ``add_parser(subparsers)``
function that registers it and sets ``func`` to a callable taking the parsed
namespace and returning an exit status. Exit status: 0 success, 1 a task that
ran and failed, 2 bad input (:class:`crs_py.errors.InputError`).
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from crs_py.errors import CrsError, InputError


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    from crs_py.cli import (bench_cmd, check_cmd, fsa_cmd, reduce_cmd, repl_cmd, replay_cmd,
                            run_cmd)

    parser = argparse.ArgumentParser(
        prog="crs",
        description="Robot assembly skills as Prolog rules, run on a simulated arm.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for module in (fsa_cmd, reduce_cmd, run_cmd, repl_cmd, bench_cmd, check_cmd, replay_cmd):
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``crs``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.func(args)
    except InputError as exc:
        print(f"crs: error: {exc}", file=sys.stderr)
        return 2
    except CrsError as exc:
        print(f"crs: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("crs: interrupted", file=sys.stderr)
        return 130
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
