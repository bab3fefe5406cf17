"""The mutation check (benchmarks/mutation.py): its list, and the commands docs/testing.md shows.

The whole table is not run here (one pytest run per mutant, minutes); one cheap
mutant is, through the very command the document gives, to show the runner
copies, mutates, runs and restores.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path
from types import ModuleType

from tests.helpers import REPO, load_script

SCRIPT = REPO / "benchmarks" / "mutation.py"
DOC = REPO / "docs" / "testing.md"
AREAS = {"fsa", "product", "executor", "knowledge base", "sensor", "robot", "scheduler", "experiment"}


def _load() -> ModuleType:
    module: ModuleType = load_script(SCRIPT, "crs_mutation")
    return module


def _doc_commands() -> list[str]:
    """The ``benchmarks/mutation.py`` command lines of docs/testing.md."""
    return [ln.strip() for ln in DOC.read_text(encoding="utf-8").splitlines()
            if ln.strip().startswith(".venv/bin/python benchmarks/mutation.py")]


def test_the_list_spans_every_area_with_unique_ids() -> None:
    mut = _load()
    ids = [m.id for m in mut.MUTATIONS]
    assert len(ids) == len(set(ids)) >= 20
    assert AREAS <= {m.area for m in mut.MUTATIONS}
    for m in mut.MUTATIONS:
        assert m.snippet != m.replacement and m.tests, m.id
        assert (REPO / m.path).suffix in (".pl", ".py"), m.id


#: The five bugs a first probe found surviving the suite (issue 15).
FIRST_PROBE = ("exec-adjust-limit", "exec-resume-first", "sched-belief-only", "cli-fsa-ignored",
               "exp-legacy-seeds")


def test_every_snippet_is_in_the_code_once() -> None:
    """A rewrite that removes (or duplicates) a mutation's snippet fails here, in the
    suite, instead of silently leaving the mutation out of the score: re-target it."""
    mut = _load()
    ids = {m.id for m in mut.MUTATIONS}
    assert set(FIRST_PROBE) <= ids
    for m in mut.MUTATIONS:
        count = (REPO / m.path).read_text(encoding="utf-8").count(m.snippet)
        assert count == 1, f"{m.id}: snippet found {count} times in {m.path}"


def test_a_missing_snippet_is_not_applicable(tmp_path: Path) -> None:
    """A snippet no longer in its file is reported, not applied and not scored."""
    mut = _load()
    gone = mut.Mutation("gone", "fsa", "prolog/fsa.pl", "no such text\n", "x", ("tests",), "gone")
    [outcome] = mut.run_all([gone], timeout_s=60, baseline=False, echo=False)
    assert outcome.result == "not applicable" and outcome.detail == "snippet not found"
    assert mut.score([outcome]) == (0, 0)


def test_the_documented_commands_run() -> None:
    commands = _doc_commands()
    assert len(commands) >= 2, "docs/testing.md shows how to list and how to run one mutation"
    for line in commands:
        argv = shlex.split(line)
        if "--only" not in argv and "--list" not in argv:
            continue  # the whole table: minutes, run by hand (make mutate)
        proc = subprocess.run([sys.executable, *argv[1:]], cwd=REPO, capture_output=True, text=True,
                              timeout=600, stdin=subprocess.DEVNULL)
        assert proc.returncode == 0, line + "\n" + proc.stdout + proc.stderr
        if "--list" in argv:
            assert "exec-adjust-limit" in proc.stdout
        else:
            assert "mutation score: 1/1 caught = 100.0%" in proc.stdout, proc.stdout
    # The checkout is left as it was: the mutant went into a scratch copy.
    assert 'method="wilson"' in (REPO / "crs_py" / "experiment.py").read_text(encoding="utf-8")
