"""Every example of README.md and docs/*.md runs, and prints what the docs show.

A fenced block is an example by its language:

* ``console``: a shell transcript. Each ``$ command`` line runs (bash, in the
  repository, with this environment's ``crs`` first on PATH); the lines up to
  the next ``$`` are what it prints (stdout and stderr together).
* ``sh``: commands without their output; each must exit with status 0.
* ``python``: a script, run as a child process. When a ``text`` block follows
  it (after at most one paragraph), that is what it prints.
* ``prolog`` starting with ``?-``: a ``crs repl`` transcript. The goals run in
  one ``crs repl`` (stdin a pipe, in a fresh directory); the other lines are
  the answers. A ``prolog`` block whose first line is ``% NAME.pl`` is a file,
  written to that directory for the transcripts after it to consult.

Other blocks (skill-file excerpts, tables in ``text``) are not examples.
Outputs are compared exactly (numbers included: runs are seeded and
deterministic) after trailing spaces are dropped; a REPL answer is compared
with its whitespace collapsed (the docs wrap long answers), and ``...`` in an
expected output stands for any text. A block preceded by
``<!-- doctest: skip (why) -->`` is not run; the docs say why beside each.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tests.helpers import CRS, REPO

DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.S | re.M)
_SKIP = re.compile(r"<!--\s*doctest:\s*skip\b[^>]*-->\s*$")


@dataclass
class Block:
    """One fenced block of a Markdown file."""

    path: Path
    line: int
    lang: str
    body: str
    skip: bool
    text_after: str | None = None  # the ``text`` block that shows a python block's output
    files: dict[str, str] = field(default_factory=dict)  # skill files written before it

    @property
    def id(self) -> str:
        return f"{self.path.relative_to(REPO)}:{self.line}"


def _blocks(path: Path) -> list[Block]:
    text = path.read_text(encoding="utf-8")
    found: list[Block] = []
    files: dict[str, str] = {}
    matches = list(_FENCE.finditer(text))
    for i, m in enumerate(matches):
        lang, body = m.group(1), m.group(2)
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        line = text.count("\n", 0, m.start()) + 1
        if lang == "prolog":
            first = body.split("\n", 1)[0].strip()
            named = re.fullmatch(r"%\s*(\w+\.pl)", first)
            if named:
                files[named.group(1)] = body
                continue
            if not body.lstrip().startswith("?-"):
                continue
        elif lang not in ("console", "sh", "python"):
            continue
        block = Block(path, line, lang, body, bool(_SKIP.search(before)), files=dict(files))
        if lang == "python" and i + 1 < len(matches):
            nxt = matches[i + 1]
            between = text[m.end():nxt.start()].strip()
            if nxt.group(1) == "text" and between.count("\n\n") == 0:
                block.text_after = nxt.group(2)
        found.append(block)
    return found


BLOCKS = [b for doc in DOCS for b in _blocks(doc)]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("CRS_PROLOG_DIR", "DISPLAY")}
    env["PATH"] = f"{CRS.parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONUNBUFFERED"] = "1"
    env["COLUMNS"] = "100"
    return env


def _clean(text: str) -> str:
    return "\n".join(line.rstrip() for line in text.strip("\n").split("\n"))


def _matches(expected: str, got: str, collapse: bool = False) -> bool:
    if collapse:
        expected, got = " ".join(expected.split()), " ".join(got.split())
    else:
        expected, got = _clean(expected), _clean(got)
    pattern = ".*?".join(re.escape(part) for part in expected.split("..."))
    return re.fullmatch(pattern, got, re.S) is not None


def _console(block: Block) -> None:
    commands: list[tuple[str, list[str]]] = []
    for line in block.body.rstrip("\n").split("\n"):
        if line.startswith("$ "):
            commands.append((line[2:], []))
        elif commands:
            commands[-1][1].append(line)
    assert commands, f"{block.id}: a console block without a $ command"
    for command, expected in commands:
        proc = subprocess.run(["bash", "-c", command + " 2>&1"], cwd=REPO, env=_env(),
                              capture_output=True, text=True, timeout=300,
                              stdin=subprocess.DEVNULL)
        shown = "\n".join(expected)
        assert _matches(shown, proc.stdout), (
            f"{block.id}: $ {command}\n--- the docs show:\n{shown}\n--- it printed:\n{proc.stdout}")


def _sh(block: Block) -> None:
    for line in block.body.split("\n"):
        command = line.split(" #", 1)[0].strip()
        if not command or command.startswith("#"):
            continue
        proc = subprocess.run(["bash", "-c", command], cwd=REPO, env=_env(),
                              capture_output=True, text=True, timeout=300,
                              stdin=subprocess.DEVNULL)
        assert proc.returncode == 0, f"{block.id}: {command} exited {proc.returncode}:\n" \
                                     f"{proc.stderr[-2000:]}"


def _python(block: Block) -> None:
    proc = subprocess.run([sys.executable, "-c", block.body], cwd=REPO, env=_env(),
                          capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, f"{block.id}: exited {proc.returncode}:\n{proc.stderr[-3000:]}"
    if block.text_after is not None:
        assert _matches(block.text_after, proc.stdout), (
            f"{block.id}\n--- the docs show:\n{block.text_after}\n--- it printed:\n{proc.stdout}")


def _repl(block: Block) -> None:
    goals: list[str] = []
    answers: list[list[str]] = []
    current: list[str] | None = None
    for line in block.body.rstrip("\n").split("\n"):
        if line.startswith("?- "):
            goals.append(line[3:])
            answers.append([])
            current = goals
        elif current is goals and goals and not goals[-1].rstrip().endswith("."):
            goals[-1] += " " + line.strip()
        elif answers:
            current = None
            answers[-1].append(line)
    work = Path(tempfile.mkdtemp(prefix="crs-doctest-"))
    try:
        for name, text in block.files.items():
            (work / name).write_text(text, encoding="utf-8")
        proc = subprocess.run([str(CRS), "repl", "--no-banner"], cwd=work, env=_env(),
                              input="\n".join(goals) + "\n", capture_output=True, text=True,
                              timeout=300)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    expected = " ".join(" ".join(a) for a in answers)
    got = proc.stdout + proc.stderr
    assert _matches(expected, got, collapse=True), (
        f"{block.id}\n--- the docs show:\n{expected}\n--- it printed:\n{got}")


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_example_prints_what_the_docs_show(block: Block) -> None:
    if block.skip:
        pytest.skip("marked <!-- doctest: skip --> in the docs (the reason is beside it)")
    {"console": _console, "sh": _sh, "python": _python, "prolog": _repl}[block.lang](block)


def test_the_docs_have_examples_of_every_kind() -> None:
    kinds = {b.lang for b in BLOCKS if not b.skip}
    assert kinds == {"console", "sh", "python", "prolog"}
    skipped = [b.id for b in BLOCKS if b.skip]
    assert len(skipped) <= 3, skipped  # marks are for what cannot run here, used sparingly


def test_no_doc_refers_to_a_path_outside_the_repository() -> None:
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        assert not re.search(r"(?<![\w.])/work/|shared/design", text), doc
        assert "MODEL.md" not in text or doc.name == "experiment.md", doc
