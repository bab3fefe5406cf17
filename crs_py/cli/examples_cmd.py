"""``crs examples [DIR]``: copy the example skill files out of the package.

The examples (``feel_wall.pl``, ``quick_touch.pl``, ``ram.pl``...) are
package data of ``crs_py.examples``, so an installed ``crs`` has them too.
This copies them to DIR (default ``crs-examples``) and prints each path.
A file already there with the same content is left as it is; one that
differs (your edits) is never overwritten: nothing is copied and the
command exits 2.
"""

from __future__ import annotations

import argparse
import importlib.resources
from pathlib import Path
from typing import Any

from crs_py.errors import CrsError, InputError


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs examples``."""
    parser = sub.add_parser(
        "examples", help="copy the example skill files to a directory",
        description="Copy the example skill files to DIR (default crs-examples).")
    parser.add_argument("dir", metavar="DIR", nargs="?", default="crs-examples", type=Path,
                        help="where to copy them (created; default crs-examples)")
    parser.set_defaults(func=run)


def example_files() -> dict[str, bytes]:
    """Name -> content of every example file.

    They are package data of ``crs_py.examples`` (an installed wheel); an
    editable checkout, whose finder does not map that subpackage, reads the
    repository's ``examples/`` folder instead.

    Raises:
        CrsError: Neither is there.
    """
    root: Any
    try:
        root = importlib.resources.files("crs_py.examples")
    except ModuleNotFoundError:
        root = Path(__file__).resolve().parent.parent.parent / "examples"
        if not root.is_dir():
            raise CrsError("cannot find the examples (package data crs_py.examples)") from None
    return {entry.name: entry.read_bytes() for entry in sorted(root.iterdir(), key=lambda e: e.name)
            if entry.is_file() and not entry.name.startswith(("_", "."))}


def run(args: argparse.Namespace) -> int:
    """Copy the examples; exit 0 (2 when DIR cannot be made or a file exists)."""
    out: Path = args.dir
    files = example_files()
    clashes = [name for name, data in files.items()
               if (out / name).exists() and (out / name).read_bytes() != data]
    if clashes:
        raise InputError(f"{out}: {', '.join(clashes)} already there and different "
                         "(nothing copied; give another DIR)")
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            if not (out / name).exists():
                (out / name).write_bytes(data)
            print(out / name)
    except OSError as exc:
        raise InputError(f"{out}: cannot write: {exc.strerror or exc}") from None
    return 0
