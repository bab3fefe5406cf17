"""Run every ``prolog/*.plt`` plunit file in a real ``swipl`` subprocess, strictly.

One pytest case per ``.plt`` file (found by glob, so test files other
engineers add under ``prolog/`` are picked up). A case fails when swipl
exits non-zero or plunit reports a failed test, and shows swipl's output.

Strict (tests/plunit_strict.pl): a file that prints an error or warning
while loading fails, a test that succeeds leaving a choicepoint fails unless
it is declared ``nondet``, and a ``forall(Generator)`` test whose generator
yields no case fails. ``test_strict_runner_*`` show both on
a small ``.plt`` of their own.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

PROLOG_DIR = Path(__file__).resolve().parent.parent / "prolog"
PLT_FILES = sorted(PROLOG_DIR.glob("*.plt"))
STRICT = Path(__file__).resolve().parent / "plunit_strict.pl"

# Exit status 1 from a failed, choicepoint-leaving or empty-forall test, or an
# uncaught error while loading.
GOAL = (
    "set_prolog_flag(debug_on_error, false),"
    f"use_module('{STRICT.as_posix()}'),"
    "(load_test_files([]), run_tests_strictly -> halt(0) ; halt(1))"
)


def run_plunit(source: Path, cwd: Path = PROLOG_DIR) -> subprocess.CompletedProcess[str]:
    """Consult ``source`` in a fresh swipl and run its ``.plt`` strictly."""
    return subprocess.run(
        ["swipl", "-q", "--on-error=status", "--on-warning=status", "-g", GOAL, "-t", "halt(2)", str(source)],
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _failed(proc: subprocess.CompletedProcess[str]) -> bool:
    output = proc.stdout + proc.stderr
    return proc.returncode != 0 or "tests failed" in output or "FAILED" in output


@pytest.mark.skipif(shutil.which("swipl") is None, reason="swipl not installed")
@pytest.mark.parametrize("plt", PLT_FILES, ids=[p.name for p in PLT_FILES])
def test_plunit_file(plt: Path) -> None:
    """Consult the module beside ``plt`` and run its plunit tests."""
    source = plt.with_suffix(".pl")
    assert source.exists(), f"{plt.name} has no {source.name} beside it"
    proc = run_plunit(source)
    assert not _failed(proc), f"swipl exit {proc.returncode} on {plt.name}:\n{proc.stdout + proc.stderr}"


STRICT_CASES = {
    "choicepoint": ("test(t) :- member(_, [a, b]).", "succeeded with a choicepoint"),
    "empty_forall": ("test(t, [forall(member(_, []))]) :- true.", "ran no case"),
    "load_error": ("test(t) :- true.\nbroken :- .", "while loading"),
}


@pytest.mark.skipif(shutil.which("swipl") is None, reason="swipl not installed")
@pytest.mark.parametrize("case", sorted(STRICT_CASES))
def test_strict_runner_fails_a_weak_test(tmp_path: Path, case: str) -> None:
    """A weak test makes its file fail, naming the line; declared nondet / a real case passes."""
    body, message = STRICT_CASES[case]
    (tmp_path / "m.pl").write_text(":- module(m, []).\n", encoding="utf-8")
    plt = tmp_path / "m.plt"
    plt.write_text(f":- begin_tests(m).\n{body}\n:- end_tests(m).\n", encoding="utf-8")
    proc = run_plunit(tmp_path / "m.pl", cwd=tmp_path)
    assert proc.returncode == 1 and message in proc.stderr, proc.stdout + proc.stderr
    assert "line 2" in proc.stderr or "m.plt:2" in proc.stderr or "m.plt:3" in proc.stderr
    # The same test, made honest, passes.
    fixed = (body.replace("test(t)", "test(t, [nondet])").replace("member(_, [])", "member(_, [x])")
             .replace("\nbroken :- .", ""))
    plt.write_text(f":- begin_tests(m).\n{fixed}\n:- end_tests(m).\n", encoding="utf-8")
    proc = run_plunit(tmp_path / "m.pl", cwd=tmp_path)
    assert not _failed(proc), proc.stdout + proc.stderr
