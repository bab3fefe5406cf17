"""Run every ``prolog/*.plt`` plunit file in a real ``swipl`` subprocess.

One pytest case per ``.plt`` file (found by glob, so test files other
engineers add under ``prolog/`` are picked up). A case fails when swipl
exits non-zero or plunit reports a failed test, and shows swipl's output.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

PROLOG_DIR = Path(__file__).resolve().parent.parent / "prolog"
PLT_FILES = sorted(PROLOG_DIR.glob("*.plt"))

# Exit status 1 from run_tests/0 failing, or from an uncaught error while loading.
GOAL = (
    "set_prolog_flag(debug_on_error, false),"
    "(load_test_files([]), run_tests -> halt(0) ; halt(1))"
)


@pytest.mark.skipif(shutil.which("swipl") is None, reason="swipl not installed")
@pytest.mark.parametrize("plt", PLT_FILES, ids=[p.name for p in PLT_FILES])
def test_plunit_file(plt: Path) -> None:
    """Consult the module beside ``plt`` and run its plunit tests."""
    source = plt.with_suffix(".pl")
    assert source.exists(), f"{plt.name} has no {source.name} beside it"
    proc = subprocess.run(
        ["swipl", "-q", "--on-error=status", "--on-warning=status", "-g", GOAL, "-t", "halt(2)", str(source)],
        cwd=PROLOG_DIR,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=300,
    )
    output = proc.stdout + proc.stderr
    failed = proc.returncode != 0 or "tests failed" in output or "FAILED" in output
    assert not failed, f"swipl exit {proc.returncode} on {plt.name}:\n{output}"
