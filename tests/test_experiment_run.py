"""``crs experiment`` / ``crs_py.experiment``: specs, statistics, resumable runs, backends."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from crs_py.errors import InputError, ParameterError
from crs_py.experiment import (
    ExperimentSpec,
    jobs_of,
    local_backend,
    markdown_report,
    mcnemar_exact,
    parse_arm,
    parse_sweep,
    read_results,
    run_experiment,
    summarise,
    trial_key,
    wilson_interval,
    write_report,
)

ROOT = Path(__file__).resolve().parent.parent
CRS = [sys.executable, "-m", "crs_py.cli"]
#: Short trials: touch(d2) alone takes about 1.5 s of simulated time.
TOUCH_ARMS = "crs:new:touch(d2),crs:legacy_direct:touch(d2)"


# ------------------------------------------------------------------ specs


def test_parse_arm_forms() -> None:
    assert parse_arm("crs:new").label == "crs:new"
    assert parse_arm("crs").variant == "new"
    scripted = parse_arm("scripted")
    assert scripted.controller == "scripted" and scripted.variant is None
    user = parse_arm("crs:legacy:peg_and_feel:examples/feel_wall.pl")
    assert user.task == "peg_and_feel" and user.files == ("examples/feel_wall.pl",)
    assert user.label == "crs:legacy:peg_and_feel"
    with pytest.raises(InputError, match="unknown controller 'robot'"):
        parse_arm("robot:new")
    with pytest.raises(InputError, match="takes no variant"):
        parse_arm("scripted:new")


def test_parse_sweep_checks_every_value() -> None:
    assert parse_sweep("noise_n=0,0.5,1") == ("noise_n", ("0", "0.5", "1"))
    assert parse_sweep("fixture_rpy_deg=0,0,0;0,30,0") == (
        "fixture_rpy_deg", ("0,0,0", "0,30,0"))
    with pytest.raises(ParameterError, match="noise_nn"):
        parse_sweep("noise_nn=1")
    with pytest.raises(ParameterError, match="clearance_mm"):
        parse_sweep("clearance_mm=0.2,-1")
    with pytest.raises(ParameterError, match="seed"):
        parse_sweep("seed=1,2")


def test_spec_refuses_bad_input() -> None:
    arm = parse_arm("crs:new")
    with pytest.raises(InputError, match="--trials"):
        ExperimentSpec(arms=(arm,), trials=0)
    with pytest.raises(InputError, match="named twice"):
        ExperimentSpec(arms=(arm, parse_arm("crs:new")))
    with pytest.raises(ParameterError, match="force_limit_n"):
        ExperimentSpec(arms=(arm,), overrides=("force_limit_n=-3",))


def test_jobs_are_paired_and_seed_major() -> None:
    spec = ExperimentSpec(arms=(parse_arm("crs:new"), parse_arm("scripted")), trials=3, seed0=5,
                          sweeps=(parse_sweep("noise_n=0.1,0.4"),))
    jobs = jobs_of(spec)
    assert len(jobs) == 3 * 2 * 2
    assert [j.seed for j in jobs[:4]] == [5, 5, 5, 5]
    # Every arm gets exactly the same (point, seed) draws.
    draws = {arm: sorted((j.point, j.seed) for j in jobs if j.arm.label == arm)
             for arm in ("crs:new", "scripted")}
    assert draws["crs:new"] == draws["scripted"]
    scenario = jobs[1].scenario()
    assert scenario.seed == 5 and scenario.noise_n == 0.1


# ------------------------------------------------------------------ statistics


def test_wilson_interval_known_values() -> None:
    # Reference values of the Wilson score interval (z = 1.96).
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    with pytest.raises(InputError):
        wilson_interval(3, 2)


def test_mcnemar_exact_known_values() -> None:
    # Two-sided exact binomial test on the discordant pairs: 0 of 6 -> 2 * 0.5**6.
    assert mcnemar_exact(0, 6) == pytest.approx(0.03125)
    assert mcnemar_exact(3, 3) == pytest.approx(1.0)
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(1, 9) == pytest.approx(0.021484375)


def test_summarise_pairs_draw_by_draw() -> None:
    # Records written by hand (this tests the bookkeeping, not the simulator).
    spec = ExperimentSpec(arms=(parse_arm("crs:new"), parse_arm("crs:legacy")), trials=4)
    outcomes = {"crs:new": [True, True, False, True], "crs:legacy": [False, True, False, False]}
    records: dict[str, dict[str, Any]] = {}
    for arm, wins in outcomes.items():
        for seed, win in enumerate(wins):
            key = trial_key(arm, (), seed)
            records[key] = {"key": key, "arm": arm, "seed": seed, "success": win,
                            "reason": "inserted" if win else "timeout", "sim_time_s": 9.0 + seed,
                            "peak_force_n": 7.0 + seed}
    report = summarise(spec, records)
    new = report["arms"]["crs:new"]
    assert (new["successes"], new["trials"], new["failures"]) == (3, 4, {"timeout": 1})
    pair = report["points"][0]["paired"][0]
    assert (pair["both"], pair["only_a"], pair["only_b"], pair["neither"]) == (1, 2, 0, 1)
    assert pair["p_value"] == pytest.approx(0.5)
    text = markdown_report(report)
    assert "| defaults | crs:new | 3/4 (75.0%)" in text


def test_read_results_cuts_a_torn_last_line(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"key": "a|defaults|0", "success": true}\n{"key": "a|def')
    records = read_results(path)
    assert list(records) == ["a|defaults|0"]
    assert path.read_text().endswith("true}\n")
    path.write_text('not json\n{"key": "x"}\n')
    with pytest.raises(InputError, match="results.jsonl:1"):
        read_results(path)


# ------------------------------------------------------------------ real runs


def test_run_writes_results_report_and_resumes(tmp_path: Path) -> None:
    spec = ExperimentSpec(arms=tuple(parse_arm(a) for a in TOUCH_ARMS.split(",")), trials=1,
                          sweeps=(parse_sweep("noise_n=0.1,0.3"),))
    seen: list[str] = []
    report = run_experiment(spec, tmp_path, workers=1, on_record=lambda r: seen.append(r["key"]))
    assert len(seen) == 4 and len(set(seen)) == 4
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert sorted(json.loads(line)["key"] for line in lines) == sorted(seen)
    for point in report["points"]:
        for cell in point["arms"].values():
            assert cell["trials"] == 1 and cell["successes"] + sum(cell["failures"].values()) == 1
    files = {p.name for p in write_report(report, tmp_path)}
    assert files == {"summary.json", "report.md", "sweep.png"}
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Rerunning skips every trial already in the file.
    again: list[str] = []
    run_experiment(spec, tmp_path, workers=1, on_record=lambda r: again.append(r["key"]))
    assert again == []
    # Another experiment in the same folder is refused.
    other = ExperimentSpec(arms=(parse_arm("crs:new:touch(d2)"),), trials=1)
    with pytest.raises(InputError, match="another experiment"):
        run_experiment(other, tmp_path, workers=1)


def _count_lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.exists() else 0


def test_sigkill_then_rerun_loses_nothing_and_repeats_nothing(tmp_path: Path) -> None:
    out = tmp_path / "exp"
    cmd = CRS + ["experiment", "--arms", TOUCH_ARMS, "--trials", "3", "--workers", "2",
                 "--out", str(out), "--quiet", "--json"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, env=env, start_new_session=True)
    deadline = time.monotonic() + 240
    while _count_lines(out / "results.jsonl") < 2 and time.monotonic() < deadline:
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the parent and its workers, at once
    proc.wait(timeout=30)
    done_before = _count_lines(out / "results.jsonl")
    assert 1 <= done_before < 6, "the kill should land in the middle of the run"
    rerun = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300,
                           stdin=subprocess.DEVNULL)
    assert rerun.returncode == 0, rerun.stderr
    keys = [json.loads(line)["key"] for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(keys) == 6 and len(set(keys)) == 6
    report = json.loads(rerun.stdout)
    assert {arm: cell["trials"] for arm, cell in report["arms"].items()} == {
        "crs:new:touch(d2)": 3, "crs:legacy_direct:touch(d2)": 3}


def test_cli_bad_input_exits_2(tmp_path: Path) -> None:
    for args, words in ((["--trials", "0"], "--trials"),
                        (["--arms", "crs:newer"], "newer"),
                        (["--sweep", "noise=1,2"], "noise"),
                        (["--arms", "crs:new:no_such_task", "--trials", "1"], "no_such_task")):
        done = subprocess.run(CRS + ["experiment", "--quiet", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
        assert done.returncode == 2, (args, done.stderr)
        assert words in done.stderr


def test_ray_backend_gives_the_local_results() -> None:
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install '.[cluster]'")
    from crs_py.experiment import ray_backend

    spec = ExperimentSpec(arms=(parse_arm("crs:new:touch(d2)"), parse_arm("crs:legacy:touch(d2)")),
                          trials=2)
    jobs = jobs_of(spec)
    local = {r["key"]: r for r in local_backend(jobs, 1)}
    try:
        remote = {r["key"]: r for r in ray_backend()(jobs, 2)}
    finally:
        if ray.is_initialized():
            ray.shutdown()
    assert set(remote) == set(local)
    for key, record in local.items():
        for field in ("success", "reason", "sim_time_s", "peak_force_n", "insertion_depth_mm"):
            assert remote[key][field] == record[field], (key, field)


def test_arms_get_the_same_draws_run_by_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every arm gets the same draws, seed by seed: the scenario, part a's drawn pose
    error and the first (noisy) wrench reading. A spy wraps the real run_task (it still
    runs every task, in this process: one worker) and records each run's draws."""
    import crs_py.scheduler as scheduler

    real_run_task = scheduler.run_task
    draws: dict[str, list[tuple[object, ...]]] = {}

    def spy(session, task, scenario, *, variant="new", **kwargs):  # type: ignore[no-untyped-def]
        first: list[tuple[object, ...]] = []

        def observer(world, rec):  # type: ignore[no-untyped-def]
            if not first:
                first.append((tuple(world.pos_error_T), tuple(rec.F_Tool_T)))

        result = real_run_task(session, task, scenario, variant=variant, observer=observer,
                               **kwargs)
        draws.setdefault(variant, []).append((scenario, *first[0]))
        return result

    monkeypatch.setattr(scheduler, "run_task", spy)
    spec = ExperimentSpec(arms=tuple(parse_arm(a) for a in TOUCH_ARMS.split(",")), trials=3,
                          overrides=("noise_n=0.3",))
    report = run_experiment(spec, None, workers=1)
    assert set(draws) == {"new", "legacy_direct"}
    assert len(draws["new"]) == len(draws["legacy_direct"]) == 3
    for seed, (new, legacy) in enumerate(zip(draws["new"], draws["legacy_direct"])):
        assert new == legacy, seed
        assert new[0].seed == seed and new[0].noise_n == 0.3
    assert len({d[1] for d in draws["new"]}) == 3, "the seeds drew the same pose error"
    assert {a: c["trials"] for a, c in report["arms"].items()} == {
        "crs:new:touch(d2)": 3, "crs:legacy_direct:touch(d2)": 3}


def test_docs_python_example_runs(capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / "docs" / "experiment.md").read_text(encoding="utf-8")
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(block, "docs/experiment.md", "exec"), {"__name__": "docs_experiment_md"})
    lines = capsys.readouterr().out.splitlines()
    assert lines == [
        "noise_n=0.2 crs:new:touch(d2) 2 trials",
        "noise_n=0.2 crs:legacy_direct:touch(d2) 2 trials",
        "noise_n=0.6 crs:new:touch(d2) 2 trials",
        "noise_n=0.6 crs:legacy_direct:touch(d2) 2 trials",
    ]
