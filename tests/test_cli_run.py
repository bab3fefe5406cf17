"""``crs run`` through the installed command (real subprocesses of ``.venv/bin/crs``).

Bad input must exit 2 with a message naming the parameter/file; a real
simulated run must print its summary, write valid artefacts with ``--out``,
and repeat exactly with the same seed.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CRS = Path(sys.executable).with_name("crs")


def crs(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    """Run the installed ``crs`` with ``args``; capture text output."""
    return subprocess.run([str(CRS), *args], capture_output=True, text=True,
                          timeout=timeout, cwd=str(REPO))


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--set", "clearance_mm=-1"], ["clearance_mm", "> 0"]),
        (["--set", "clearence_mm=0.1"], ["clearence_mm", "did you mean clearance_mm"]),
        (["--set", "physics_hz=1001"], ["physics_hz", "multiple of control_hz"]),
        (["--set", "pos_error_mm=1,2"], ["pos_error_mm", "three numbers"]),
        (["--set", "noise_n"], ["noise_n", "key=value"]),
        (["--seed", "x"], ["seed", "integer"]),
        (["--time-limit", "-1"], ["--time-limit"]),
    ],
)
def test_bad_parameter_exits_2_naming_it(args: list[str], fragments: list[str]) -> None:
    proc = crs("run", "peg_in_hole", *args)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    for fragment in fragments:
        assert fragment in proc.stderr


def test_unknown_task_and_controller_exit_2() -> None:
    proc = crs("run", "peg_in_slot")
    assert proc.returncode == 2
    assert "unknown task 'peg_in_slot'" in proc.stderr and "peg_in_hole" in proc.stderr
    proc = crs("run", "peg_in_hole", "--controller", "nonesuch")
    assert proc.returncode == 2 and "nonesuch" in proc.stderr


def test_bad_scenario_file_exits_2_naming_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("seed = 1\nforce_limit_n = -5\n", encoding="utf-8")
    proc = crs("run", "peg_in_hole", "--scenario", str(bad))
    assert proc.returncode == 2
    assert f"{bad}:2" in proc.stderr and "force_limit_n" in proc.stderr
    broken = tmp_path / "broken.toml"
    broken.write_text("seed = [1,\n", encoding="utf-8")
    proc = crs("run", "peg_in_hole", "--scenario", str(broken))
    assert proc.returncode == 2 and str(broken) in proc.stderr and "invalid TOML" in proc.stderr
    proc = crs("run", "peg_in_hole", "--scenario", str(tmp_path / "missing.toml"))
    assert proc.returncode == 2 and "missing.toml" in proc.stderr


def test_out_that_is_a_file_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("x")
    proc = crs("run", "peg_in_hole", "--out", str(target))
    assert proc.returncode == 2 and "not a directory" in proc.stderr
