"""End-to-end runs of the Prolog-driven controller (issue 4).

Real parts throughout: SWI-Prolog through the bridge, the PyBullet cell, the
CRS scheduler. The many-seed sweeps run in-process with one Session (a process
start per run would double the suite's time); the CLI contract, user files
and the fault paths run as real ``crs`` subprocesses.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterator

import pytest

from crs_py.scenario import Scenario
from crs_py.scheduler import SchedulerConfig, run_task
from crs_py.session import Session
from tests.helpers import FIXTURES, REPO, crs

EXAMPLES = REPO / "examples"
SEEDS = range(20)


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    with Session() as s:
        yield s


def last_json(stdout: str) -> dict[str, object]:
    line = [ln for ln in stdout.splitlines() if ln.startswith("{")][-1]
    decoded: dict[str, object] = json.loads(line)
    return decoded


@pytest.mark.parametrize("fixture", sorted(FIXTURES))
@pytest.mark.parametrize("seed", SEEDS)
def test_peg_in_hole_succeeds_under_the_force_limit(session: Session, fixture: str, seed: int) -> None:
    scenario = Scenario(seed=seed, fixture_rpy_deg=FIXTURES[fixture])
    result = run_task(session, "peg_in_hole", scenario, trace=False)
    assert result.success, (fixture, seed, result.reason, result.summary()["steps"])
    assert result.reason == "inserted"
    assert result.peak_force_n < scenario.force_limit_n
    assert result.insertion_depth_mm == pytest.approx(scenario.hole_depth_mm, abs=0.6)
    names = [s.process for s in result.steps]
    assert names[0] == "approach_to(d2)" and names[-1] == "push_to(d2)"
    assert all(s.t_end_s >= s.t_start_s for s in result.steps)


def test_same_seed_same_run(session: Session) -> None:
    a = run_task(session, "peg_in_hole", Scenario(seed=7), trace=False).summary()
    b = run_task(session, "peg_in_hole", Scenario(seed=7), trace=False).summary()
    assert a == b


def test_process_time_limit_ends_the_task_cleanly(session: Session) -> None:
    config = SchedulerConfig(time_limits_s={"touch_to": 0.05})
    result = run_task(session, "peg_in_hole", Scenario(seed=1), config=config, trace=True)
    assert not result.success
    assert result.reason == "timeout(touch_to(d2))"
    assert result.trace, "the trace is kept on a failure"
    assert result.steps[-1].final == "timeout"


def test_legacy_automaton_runs_the_same_task(session: Session) -> None:
    result = run_task(session, "peg_in_hole", Scenario(seed=2), variant="legacy", trace=False)
    assert result.reason  # success or a named failure, never an exception
    assert result.peak_force_n < 40.0


def test_cli_json_contract() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--seed", "4")
    assert proc.returncode == 0, proc.stderr
    report = last_json(proc.stdout)
    for key in ("success", "reason", "sim_time_s", "peak_force_n", "insertion_depth_mm", "steps"):
        assert key in report
    assert report["success"] is True and report["controller"] == "crs"
    steps = report["steps"]
    assert isinstance(steps, list) and steps
    for step in steps:
        assert set(step) >= {"process", "final", "t_start_s", "t_end_s"}
    assert steps[0]["final"]["text"] == "[d2-[l,s]]" or steps[0]["final"]["text"].startswith("[d2-")


def test_cli_readable_output_has_tree_timeline_and_result() -> None:
    proc = crs("run", "peg_in_hole", "--seed", "5")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "reduction tree:" in out and "fit(d1,d2)" in out and "position_to_s(d2)" in out
    assert "approach_to(d1)*keep_to_leave(d2) -> [d1-" in out
    assert "SUCCESS (the shaft is at the bottom of the hole)" in out


def test_user_file_task_runs_from_the_cli() -> None:
    proc = crs("run", "peg_and_feel", str(EXAMPLES / "feel_wall.pl"), "--json", "--seed", "3")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = last_json(proc.stdout)
    processes = [s["process"] for s in report["steps"]]  # type: ignore[index]
    assert processes[-1] == "touch_to(d1)", processes
    assert report["steps"][-1]["final"]["text"] == "[d1-[s,s]]"  # type: ignore[index]


# ------------------------------------------------------------------- faults


def test_sensor_dropout_fails_cleanly() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--set", "dropout_rate=1.0")
    assert proc.returncode == 1, proc.stderr
    assert last_json(proc.stdout)["reason"]["text"] == "sensor_fault"
    assert "Traceback" not in proc.stderr


def test_task_time_out_fails_cleanly() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--time-limit", "0.5")
    assert proc.returncode == 1, proc.stderr
    report = last_json(proc.stdout)
    assert report["reason"]["text"] == "timeout(task)"
    assert float(report["sim_time_s"]) <= 0.6  # type: ignore[arg-type]


def test_force_limit_stop_holds_below_the_limit() -> None:
    proc = crs("run", "ram", str(EXAMPLES / "ram.pl"), "--json")
    assert proc.returncode == 1, proc.stderr
    report = last_json(proc.stdout)
    assert report["reason"]["text"] == "force_limit"
    assert float(report["peak_force_n"]) < 40.0  # type: ignore[arg-type]


def test_unknown_skill_exits_2_naming_it() -> None:
    proc = crs("run", "no_such_task")
    assert proc.returncode == 2
    assert "no_such_task" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_syntax_error_in_skill_file_exits_2_with_file_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pl"
    bad.write_text("ok_task :=> touch(d2).\nbroken :=> touch(d2) >> .\n", encoding="utf-8")
    proc = crs("run", "ok_task", str(bad))
    assert proc.returncode == 2
    assert f"{bad}:2" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_time_limit_declared_in_a_skill_file() -> None:
    proc = crs("run", "quick_touch", str(EXAMPLES / "quick_touch.pl"), "--json")
    assert proc.returncode == 1, proc.stderr
    report = last_json(proc.stdout)
    assert report["reason"]["text"] == "timeout(touch_to(d2))"
    last = report["steps"][-1]  # type: ignore[index]
    assert last["process"] == "touch_to(d2)" and last["final"]["text"] == "timeout"
    assert last["t_end_s"] - last["t_start_s"] == pytest.approx(0.2, abs=0.01)


def test_a_skill_without_ranges_in_a_direction_exits_2() -> None:
    """touch(d1) reduces, but the knowledge base has no work-landmark range along d1."""
    proc = crs("run", "touch(d1)")
    assert proc.returncode == 2
    assert "touch(d1)" in proc.stderr and "work-d1" in proc.stderr
    assert "Traceback" not in proc.stderr
