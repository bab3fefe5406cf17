"""Imports go one way: each layer imports only the layers below it.

The layer map is the table under "## Layers" in docs/architecture.md (one
definition: the page and this test cannot disagree). Every module of
``crs_py`` and ``sim/crs_sim`` is parsed with :mod:`ast`; every import at any
depth (module level, inside a function, under ``TYPE_CHECKING``) of a crs
module is checked against the table, and a wrong one is reported as
file:line. Runs in well under a second (no module is imported).
"""

from __future__ import annotations

import ast
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "architecture.md"
#: Where each top-level package's sources are.
PACKAGES = {"crs_py": ROOT / "crs_py", "crs_sim": ROOT / "sim" / "crs_sim"}


@dataclass(frozen=True)
class Layer:
    """One row of the layer table.

    Attributes:
        name: The layer's name.
        patterns: Module names, ``pkg.*`` for a package and everything in it.
        may_import: Names of the layers its modules may import (its own included).
    """

    name: str
    patterns: tuple[str, ...]
    may_import: frozenset[str]


def read_layers(text: str) -> list[Layer]:
    """The layer table of docs/architecture.md: ``| layer | modules | may import |`` rows."""
    section = text.split("\n## Layers\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| **")]
    layers: list[Layer] = []
    for row in rows:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        name = cells[0].strip("*")
        patterns = tuple(re.findall(r"`([A-Za-z_][\w.]*(?:\.\*)?)`", cells[1]))
        may = cells[2]
        layers.append(Layer(name, patterns, frozenset(re.findall(r"\*\*(\w+)\*\*", may))))
    every = frozenset(layer.name for layer in layers)
    return [Layer(lay.name, lay.patterns, every) if not lay.may_import else lay for lay in layers]


def modules() -> dict[str, Path]:
    """Every module name of the two packages and its file."""
    found: dict[str, Path] = {}
    for package, root in PACKAGES.items():
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join([package, *parts])] = path
    return found


def layer_of(module: str, layers: list[Layer]) -> Layer | None:
    """The layer whose most specific pattern names ``module`` (None: not in the table)."""
    best: tuple[int, Layer] | None = None
    for layer in layers:
        for pattern in layer.patterns:
            if pattern.endswith(".*"):
                base = pattern[:-2]
                hit = module == base or module.startswith(base + ".")
                score = len(base)
            else:
                hit = module == pattern
                score = len(pattern) + 1000  # an exact name beats any package pattern
            if hit and (best is None or score > best[0]):
                best = (score, layer)
    return None if best is None else best[1]


def imports_of(module: str, path: Path, known: set[str]) -> list[tuple[str, int]]:
    """The crs modules that ``module`` imports, with the line of each import.

    ``from pkg import name`` counts as an import of ``pkg.name`` when that is
    a module, else of ``pkg``; relative imports are resolved.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    out: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = module.split(".")
                parent = parent if is_package else parent[:-1]
                parent = parent[: len(parent) - (node.level - 1)]
                base = ".".join([*parent, base] if base else parent)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                out.append((sub if sub in known else base, node.lineno))
    return [(name, line) for name, line in out if name.split(".")[0] in PACKAGES]


def violations() -> list[str]:
    """Every import that goes the wrong way, and every module the table lacks."""
    layers = read_layers(DOC.read_text(encoding="utf-8"))
    found = modules()
    known = set(found)
    problems: list[str] = []
    for module, path in found.items():
        where = path.relative_to(ROOT)
        mine = layer_of(module, layers)
        if mine is None:
            problems.append(f"{where}:1: module {module} is in no layer of docs/architecture.md")
            continue
        for target, line in imports_of(module, path, known):
            theirs = layer_of(target, layers)
            if theirs is None:
                problems.append(f"{where}:{line}: {module} imports {target}, which is in no layer")
            elif theirs.name not in mine.may_import:
                problems.append(f"{where}:{line}: {module} ({mine.name}) imports {target}"
                                f" ({theirs.name}); {mine.name} may import only"
                                f" {', '.join(sorted(mine.may_import))}")
    return problems


def test_the_layer_table_is_readable() -> None:
    """The table has the five layers, and the core imports only the core."""
    layers = {layer.name: layer for layer in read_layers(DOC.read_text(encoding="utf-8"))}
    assert list(layers) == ["core", "processes", "simulator", "runtime", "application"]
    assert layers["core"].may_import == {"core"}
    assert layers["simulator"].may_import == {"core", "simulator"}
    assert layers["application"].may_import == set(layers)


def test_no_import_goes_up() -> None:
    problems = violations()
    assert not problems, "\n".join(problems)


def test_an_upward_import_is_found(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The check fails, naming file:line, on an upward import inside a function
    and on a relative import (a check that finds nothing proves nothing)."""
    sim = tmp_path / "sim" / "crs_sim"
    core = tmp_path / "crs_py"
    (tmp_path / "docs").mkdir()
    sim.mkdir(parents=True)
    core.mkdir()
    (tmp_path / "docs" / "architecture.md").write_text(
        "# A\n\n## Layers\n\n| layer | modules | may import |\n|---|---|---|\n"
        "| **core** | `crs_py.errors`, `crs_py` | **core** |\n"
        "| **simulator** | `crs_sim.*` | **core**, **simulator** |\n"
        "| **runtime** | `crs_py.session` | every layer |\n\n## Next\n",
        encoding="utf-8")
    (core / "__init__.py").write_text("", encoding="utf-8")
    (core / "errors.py").write_text("from . import session\n", encoding="utf-8")
    (core / "session.py").write_text("import crs_sim.world\n", encoding="utf-8")
    (sim / "__init__.py").write_text("", encoding="utf-8")
    (sim / "world.py").write_text("from crs_py.errors import X\n\n\ndef f():\n"
                                  "    from crs_py.session import Session\n", encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "DOC", tmp_path / "docs" / "architecture.md")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGES", {"crs_py": core, "crs_sim": sim})
    problems = violations()
    assert any(p.startswith("sim/crs_sim/world.py:5: crs_sim.world (simulator) imports crs_py.session")
               for p in problems), problems
    assert any(p.startswith("crs_py/errors.py:1: crs_py.errors (core) imports crs_py.session")
               for p in problems), problems
    assert len(problems) == 2, problems
