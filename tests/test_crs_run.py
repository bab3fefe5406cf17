"""End-to-end runs of the Prolog-driven controller (issue 4).

Real parts throughout: SWI-Prolog through the bridge, the PyBullet cell, the
CRS scheduler. The many-seed sweeps run in-process with one Session (a process
start per run would double the suite's time); the CLI contract, user files
and the fault paths run as real ``crs`` subprocesses.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterator

import pytest

from crs_py.scenario import Scenario
from crs_py.scheduler import SchedulerConfig, run_task
from crs_py.session import Session
from tests.helpers import FIXTURES, REPO, crs, one_json

EXAMPLES = REPO / "examples"
#: The suite's sample of seeds per fixture (kept small: `make test` stays within its
#: time). The whole matrix runs in the benchmarks: `crs experiment --trials 200` at the
#: defaults and `benchmarks/conformance.py --peg 200` over random orientations.
SEEDS = range(8)


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    with Session() as s:
        yield s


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


def _counting_steps(session: Session, counts: dict[str, int]) -> Any:
    """Make ``session.call`` count the calls per predicate name; returns the original."""
    original = session.call

    def call(module: str, name: str, args: Any = (), n_out: int = 0) -> Any:
        counts[name] = counts.get(name, 0) + 1
        return original(module, name, args, n_out)

    session.call = call  # type: ignore[method-assign]
    return original


@pytest.mark.parametrize("fixture, seed, limits", [
    ("tilted", 11, {}), ("upright", 1, {"fit": 0.3}),
])
def test_skipping_quiet_calls_changes_nothing(session: Session, fixture: str, seed: int,
                                              limits: dict[str, float]) -> None:
    """The same seeded run with and without skipping the quiet ticks' bridge calls:
    the same trace tick for tick (exact floats, process and states), steps and
    result, a stage time limit included; only the number of calls differs."""
    scenario = Scenario(seed=seed, fixture_rpy_deg=FIXTURES[fixture])
    runs = []
    for skip in (False, True):
        counts: dict[str, int] = {}
        original = _counting_steps(session, counts)
        try:
            config = SchedulerConfig(skip_quiet_ticks=skip, time_limits_s=limits)
            result = run_task(session, "peg_in_hole", scenario, config=config, trace=True)
        finally:
            session.call = original  # type: ignore[method-assign]
        runs.append((result, counts))
    (plain, plain_calls), (skipping, skip_calls) = runs
    assert skipping.trace == plain.trace
    assert skipping.steps == plain.steps
    assert skipping.summary() == plain.summary()
    # One call a tick (a tick the force guard holds for confirmation has none).
    assert len(plain.trace) - 25 < plain_calls["crs_exec_step"] <= len(plain.trace)
    assert len(plain.trace) > 400
    # Most ticks repeat a quiet tick's inputs: a few dozen calls remain.
    assert skip_calls["crs_exec_step"] < len(plain.trace) // 10
    if limits:
        assert skipping.reason == "timeout(fit(d1,d2))"  # the Python-counted limit is exact
    else:
        assert skipping.reason == "inserted"


#: The states of a control skill's product in each variant: new collapses every
#: pair with an msl to [msl,msl] (10 states); legacy is the plain product (16).
KNOWN = ("m", "s", "l")
NEW_STATES = {"[msl,msl]"} | {f"[{f},{p}]" for f in KNOWN for p in KNOWN}
LEGACY_STATES = {f"[{f},{p}]" for f in ("msl", *KNOWN) for p in ("msl", *KNOWN)}


def _states_in_trace(path: Path) -> set[str]:
    """Every control-skill state of every tick of a ``trace.jsonl``."""
    states: set[str] = set()
    for line in path.read_text(encoding="utf-8").splitlines():
        record = json.loads(line)
        if "end" not in record:  # the end line marks a complete trace
            states.update(record["states"].values())
    return states


def _check_artefacts(out: Path, report: dict[str, Any], states: set[str]) -> list[dict[str, Any]]:
    """Every ``--out`` file of a crs-controller run, against the run's own figures.

    Returns the decoded trace records.
    """
    import numpy as np
    from PIL import Image

    from crs_py.artefacts import FINAL_SIZE, GIF_MAX_FRAMES, GIF_SIZE

    assert sorted(p.name for p in out.iterdir()) == [
        "final.png", "plot.png", "run.gif", "scenario.toml", "summary.json", "trace.jsonl"]
    scenario = Scenario.from_file(str(out / "scenario.toml"))
    assert scenario.to_dict() == report["scenario"]
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    # summary.json is the --json object plus the run id and the files written before it
    assert {k: v for k, v in summary.items() if k not in ("run_id", "artefacts")} == report
    assert sorted(summary["artefacts"]) == sorted(p.name for p in out.iterdir())
    lines = [json.loads(ln) for ln in (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()]
    # the trace ends with its end line, naming the summary's run id
    assert lines[-1]["end"]["run_id"] == summary["run_id"]
    records = lines[:-1]
    assert lines[-1]["end"]["ticks"] == len(records)
    # One record per control tick, 1/control_hz apart, ending at the run's time.
    dt = 1.0 / scenario.control_hz
    # (the 0.2 s the Sensor is tared at rest before the task are not traced)
    assert records[0]["t_s"] == pytest.approx(0.2 + dt, abs=1e-6)
    assert len(records) == round((report["sim_time_s"] - 0.2) / dt)
    times = [r["t_s"] for r in records]
    assert all(b - a == pytest.approx(dt, abs=1e-6) for a, b in zip(times, times[1:]))
    assert times[-1] == pytest.approx(report["sim_time_s"], abs=1e-6)
    # Every tick's process is the step of the timeline that was running then.
    for step in report["steps"]:
        inside = [r["process"] for r in records if step["t_start_s"] < r["t_s"] < step["t_end_s"]]
        assert inside and set(inside) == {step["process"]}, step
    assert _states_in_trace(out / "trace.jsonl") <= states
    # The measured peak is the largest force magnitude of the trace.
    peak = max(float(np.linalg.norm(r["F_Tool_T"][:3])) for r in records)
    assert peak == pytest.approx(report["peak_force_n"], abs=1e-3)
    with Image.open(out / "plot.png") as im:
        assert im.format == "PNG" and im.size[0] >= 400
    with Image.open(out / "final.png") as im:
        assert im.format == "PNG" and im.size == FINAL_SIZE
        pixels = np.asarray(im.convert("RGB").resize((64, 48))).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 20  # the scene, not a blank frame
    with Image.open(out / "run.gif") as im:
        assert im.format == "GIF" and im.size == GIF_SIZE
        assert 1 < im.n_frames <= GIF_MAX_FRAMES
    return records


def test_cli_legacy_variant_reaches_the_executor(tmp_path: Path) -> None:
    """``--fsa legacy`` runs the legacy automaton: its trace holds mixed-msl states
    (only the legacy product has them: approach_to's position leaves m through msl
    while its force stays l), and the skill still succeeds. touch(d2) keeps it short."""
    out = tmp_path / "legacy"
    proc = crs("run", "touch(d2)", "--fsa", "legacy", "--json", "--seed", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = one_json(proc.stdout)
    assert report["variant"] == "legacy" and report["success"] is True and report["reason"]["text"] == "success"
    assert [(s["process"], s["final"]["text"]) for s in report["steps"]] == [
        ("approach_to(d2)", "[d2-[l,s]]"), ("touch_to(d2)", "[d2-[s,s]]")]
    _check_artefacts(out, report, LEGACY_STATES)
    mixed = {s for s in _states_in_trace(out / "trace.jsonl") if "msl" in s and s != "[msl,msl]"}
    assert mixed, "no mixed-msl state: the run did not use the legacy automaton"


def test_demo_path_out_with_the_crs_controller(tmp_path: Path) -> None:
    """``make demo``'s own command (``crs run peg_in_hole --out DIR``, new automaton)."""
    out = tmp_path / "demo"
    proc = crs("run", "peg_in_hole", "--out", str(out), timeout=300)  # renders a GIF: slow when busy
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "SUCCESS (the shaft is at the bottom of the hole)" in proc.stdout and f"artefacts in {out}/" in proc.stdout
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    report = {k: v for k, v in summary.items() if k not in ("run_id", "artefacts")}
    assert report["variant"] == "new" and report["controller"] == "crs"
    records = _check_artefacts(out, report, NEW_STATES)
    # The last tick is the one the task ended in (no process any more).
    assert [r["process"] for r in records[-2:]] == ["push_to(d2)", "none"]
    assert report["insertion_depth_mm"] == pytest.approx(report["scenario"]["hole_depth_mm"], abs=0.6)


def test_believed_success_is_not_enough(session: Session) -> None:
    """A world fault: debris 1.2 mm thick lies at the bottom of the hole, and the
    model's bottom band is lenient (2 mm), so push_to reaches [s,s] on the debris.
    The executor believes success; the ground truth (the shaft is 1.2 mm short of
    the bottom, past the 0.5 mm tolerance) must make the run a failure."""
    import pybullet as p

    from crs_py.frames import pose_to_pq, translation
    from crs_py.kb import part_facts
    from crs_py.scheduler import Scheduler
    from crs_py.rig import Cell

    scenario = Scenario(seed=3)
    facts = part_facts(scenario, session)
    band = facts["params"]["bottom_band_mm"]
    session.kb_set_param("bottom_band_mm", 2.0)
    try:
        cell = Cell(scenario, kb=facts)
        try:
            world = cell.world
            thick_m, side_m = 1.2e-3, 0.8 * world.spec.hole_side_m
            debris_T = translation((0.0, 0.0, -world.spec.hole_depth_m + thick_m / 2))
            pos, orn = pose_to_pq(world.X_WT_true @ debris_T)
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[side_m / 2, side_m / 2, thick_m / 2],
                                           physicsClientId=world.client)
            p.createMultiBody(0.0, shape, -1, list(pos), list(orn), physicsClientId=world.client)
            result = Scheduler(session, cell, trace=False).run("peg_in_hole")
        finally:
            cell.close()
    finally:
        session.kb_set_param("bottom_band_mm", band)
    assert result.steps[-1].process == "push_to(d2)" and result.steps[-1].final == "[d2-[s,s]]"
    assert result.insertion_depth_mm == pytest.approx(scenario.hole_depth_mm - 1.2, abs=0.3)
    assert not result.success
    assert result.reason == "believed_success_not_inserted"


def test_cli_json_contract() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--seed", "4")
    assert proc.returncode == 0, proc.stderr
    report = one_json(proc.stdout)
    for key in ("success", "reason", "sim_time_s", "peak_force_n", "insertion_depth_mm", "steps"):
        assert key in report
    assert report["success"] is True and report["controller"] == "crs"
    steps = report["steps"]
    assert isinstance(steps, list) and steps
    for step in steps:
        assert set(step) >= {"process", "final", "t_start_s", "t_end_s"}
    # The timeline is the reduced task, stage after stage without gaps, ending with
    # the run; each Final is the state that ended that stage (approach_to(d2)
    # stops in the band above the surface before contact, touch_to at contact).
    assert [s["process"] for s in steps[:2]] == ["approach_to(d2)", "touch_to(d2)"]
    assert steps[-1]["process"] == "push_to(d2)"
    assert [s["final"]["text"] for s in steps[:2]] == ["[d2-[l,s]]", "[d2-[s,s]]"]
    assert steps[-1]["final"]["text"] == "[d2-[s,s]]"
    assert all(a["t_end_s"] == b["t_start_s"] for a, b in zip(steps, steps[1:]))
    # The task ends one control tick after its last stage did (the world steps once more).
    dt = 1.0 / report["scenario"]["control_hz"]  # type: ignore[index]
    # The first stage starts once the Sensor is tared at rest (0.2 s, docs/running.md).
    assert steps[0]["t_start_s"] == pytest.approx(0.2, abs=1e-6)
    assert report["sim_time_s"] - steps[-1]["t_end_s"] == pytest.approx(dt, abs=1e-6)
    assert report["reason"]["text"] == "inserted" and report["variant"] == "new"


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
    report = one_json(proc.stdout)
    processes = [s["process"] for s in report["steps"]]  # type: ignore[index]
    assert processes[-1] == "touch_to(d1)", processes
    assert report["steps"][-1]["final"]["text"] == "[d1-[s,s]]"  # type: ignore[index]


# ------------------------------------------------------------------- faults


def test_sensor_dropout_fails_cleanly() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--set", "dropout_rate=1.0")
    assert proc.returncode == 2, proc.stderr  # every reading missing: refused up front
    assert "dropout_rate" in one_json(proc.stdout)["error"]["message"]
    proc = crs("run", "peg_in_hole", "--json", "--set", "dropout_rate=0.99")
    assert proc.returncode == 1, proc.stderr
    obj = one_json(proc.stdout)  # the tare gets too few readings: the run ends, one result
    assert obj["success"] is False and obj["reason"]["text"] == "sensor_fault"
    assert "Traceback" not in proc.stderr


def test_a_dropout_tick_holds_every_direction(session: Session) -> None:
    """On a tick without a force reading the executor is not stepped and the robot
    holds in every direction (position mode too: it would move blind). A dropout
    tick shows in the trace as a wrench repeated exactly (the Sensor repeats its
    last reading; with noise no two real readings are equal)."""
    scenario = Scenario(seed=5, dropout_rate=0.2)
    result = run_task(session, "touch(d2)", scenario, trace=True)
    assert result.success, result.reason
    records = result.trace
    dropped = [b for a, b in zip(records, records[1:]) if b.F_Tool_T == a.F_Tool_T]
    assert len(dropped) > 0.1 * len(records)  # about a fifth of the ticks
    for rec in dropped:
        assert {c["output"] for c in rec.commands.values()} == {"hold"}, (rec.t_s, rec.commands)
    moving = [r for r in records if r not in dropped and r.process == "approach_to(d2)"]
    assert any(c["output"] == "down" for r in moving for c in r.commands.values())


def test_task_time_out_fails_cleanly() -> None:
    proc = crs("run", "peg_in_hole", "--json", "--time-limit", "0.5")
    assert proc.returncode == 1, proc.stderr
    report = one_json(proc.stdout)
    assert report["reason"]["text"] == "timeout(task)"
    assert float(report["sim_time_s"]) <= 0.6  # type: ignore[arg-type]


def test_force_limit_stop_holds_below_the_limit() -> None:
    proc = crs("run", "ram", str(EXAMPLES / "ram.pl"), "--json")
    assert proc.returncode == 1, proc.stderr
    report = one_json(proc.stdout)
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
    report = one_json(proc.stdout)
    assert report["reason"]["text"] == "timeout(touch_to(d2))"
    last = report["steps"][-1]  # type: ignore[index]
    assert last["process"] == "touch_to(d2)" and last["final"]["text"] == "timeout"
    assert last["t_end_s"] - last["t_start_s"] == pytest.approx(0.2, abs=0.01)


def test_a_skill_without_ranges_in_a_direction_exits_2() -> None:
    """touch(d1) reduces, but the knowledge base has no work-landmark range along d1."""
    proc = crs("run", "touch(d1)")
    assert proc.returncode == 2
    # one line naming the skill, its rule's file:line and the missing range
    assert "skill touch(d1) (rule touch/1 at " in proc.stderr and "skill_base.pl:" in proc.stderr
    assert "work/contact along d1 does not exist" in proc.stderr
    assert "Traceback" not in proc.stderr
