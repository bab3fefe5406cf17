"""Wall time of whole ``crs run peg_in_hole`` processes: the real-time factor of a full run.

Runs ``python -m crs_py.cli run peg_in_hole -q --json`` as a fresh process
``--runs`` times and prints, per run, the wall time (from the start of the
process to its end: imports, the Prolog load, building the world, the run),
the CPU time of the process, the simulated time, the real-time factor
(simulated s per wall s) and the 1-minute load average before the run.
With ``--tree DIR`` (repeatable) the same runs are made, round by round,
with another checkout of the code on ``PYTHONPATH`` (for instance one made
with ``git archive REV | tar -x -C DIR``), so a change of load on a shared
machine hits every tree alike; compare ratios within one run of this script.

``--phases`` also runs the task once inside this process, timing its phases
(imports, the Session with the Prolog load, the reduction and the knowledge
base, the cell, the control loop) for the code of this checkout, and the
bare physics inside the loop (every ``stepSimulation`` call): its share of
the loop, and the real-time factor the physics alone would allow, which
shows how fast the machine is at the time.

Usage::

    .venv/bin/python benchmarks/realtime.py [--runs 5] [--tree DIR ...]
        [--set key=value ...] [--phases] [--json]

Exit status 0 (whatever the figures), 2 for bad input, 1 when a run fails
to start or to finish.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]


def _one_run(tree: Path, sets: list[str], cwd: str) -> dict[str, Any]:
    """One ``crs run peg_in_hole -q --json`` process with ``tree`` on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("CRS_PROLOG_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = os.pathsep.join([str(tree), str(tree / "sim")])
    env["CRS_PROLOG_DIR"] = str(tree / "prolog")
    cmd = [sys.executable, "-m", "crs_py.cli", "run", "peg_in_hole", "-q", "--json"]
    for kv in sets:
        cmd += ["--set", kv]
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env, timeout=600)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode not in (0, 1):
        raise RuntimeError(f"{tree}: exit {out.returncode}: {out.stderr.strip()[-400:]}")
    report = json.loads(out.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    sim = float(report["sim_time_s"])
    return {"wall_s": round(wall, 3), "cpu_s": round(cpu, 3), "sim_time_s": sim,
            "realtime_factor": round(sim / wall, 3), "cpu_realtime_factor": round(sim / cpu, 3),
            "success": bool(report["success"]), "load_1min": round(load, 2)}


def _phases(sets: list[str]) -> dict[str, float]:
    """The phases of one run in this process (this checkout's code), wall s."""
    t0 = time.perf_counter()
    from crs_py.kb import part_facts
    from crs_py.rig import Cell
    from crs_py.scenario import Scenario
    from crs_py.scheduler import Scheduler, task_force_ranges
    from crs_py.session import Session

    t1 = time.perf_counter()
    scenario = Scenario.from_overrides(sets)
    session = Session()
    t2 = time.perf_counter()
    session.reduce("peg_in_hole")
    kb = part_facts(scenario, session)
    scenario.check_force_ranges(task_force_ranges(session, "peg_in_hole"))
    t3 = time.perf_counter()
    cell = Cell(scenario, kb=kb, visuals=False)
    t4 = time.perf_counter()
    # The bare physics inside the loop: every stepSimulation call, timed.
    import pybullet

    step = pybullet.stepSimulation
    physics = [0.0]

    def timed_step(*args: Any, **kwargs: Any) -> Any:
        ts = time.perf_counter()
        try:
            return step(*args, **kwargs)
        finally:
            physics[0] += time.perf_counter() - ts

    pybullet.stepSimulation = timed_step
    try:
        result = Scheduler(session, cell, trace=False).run("peg_in_hole", checked=True)
    finally:
        t5 = time.perf_counter()
        pybullet.stepSimulation = step
        cell.close()
        session.close()
    sim = float(result.sim_time_s)
    return {"imports_s": t1 - t0, "session_s": t2 - t1, "reduce_and_kb_s": t3 - t2,
            "cell_s": t4 - t3, "loop_s": t5 - t4, "physics_s": physics[0],
            "physics_share_of_loop": physics[0] / (t5 - t4),
            "physics_realtime_factor": sim / physics[0], "sim_time_s": sim}


def main(argv: list[str] | None = None) -> int:
    """Run, print the figures; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per tree (default 5)")
    parser.add_argument("--tree", action="append", default=[], metavar="DIR",
                        help="another checkout to time round by round with this one")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scenario parameter for every run (crs run --set)")
    parser.add_argument("--phases", action="store_true", help="also time the phases in this process")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.runs < 1:
        print("realtime: --runs must be >= 1", file=sys.stderr)
        return 2
    trees = [REPO] + [Path(t).resolve() for t in args.tree]
    for tree in trees:
        if not (tree / "crs_py" / "cli").is_dir() or not (tree / "prolog" / "crs.pl").is_file():
            print(f"realtime: {tree} is not a checkout of crs (no crs_py/cli or prolog/crs.pl)",
                  file=sys.stderr)
            return 2
    runs: dict[str, list[dict[str, Any]]] = {str(t): [] for t in trees}
    with tempfile.TemporaryDirectory(prefix="crs_realtime_") as cwd:
        try:
            for _ in range(args.runs):
                for tree in trees:
                    runs[str(tree)].append(_one_run(tree, args.set, cwd))
        except (RuntimeError, subprocess.TimeoutExpired, json.JSONDecodeError, KeyError) as exc:
            print(f"realtime: {exc}", file=sys.stderr)
            return 1
    summary = {}
    for tree, rs in runs.items():
        walls = [r["wall_s"] for r in rs]
        summary[tree] = {
            "runs": rs,
            "median_wall_s": statistics.median(walls),
            "min_wall_s": min(walls),
            "max_wall_s": max(walls),
            "median_realtime_factor": statistics.median(r["realtime_factor"] for r in rs),
            "best_realtime_factor": max(r["realtime_factor"] for r in rs),
            "median_cpu_realtime_factor": statistics.median(r["cpu_realtime_factor"] for r in rs),
        }
    out: dict[str, Any] = {"trees": summary}
    if len(trees) > 1:
        base = summary[str(REPO)]["median_wall_s"]
        out["wall_ratio_to_this_checkout"] = {t: round(s["median_wall_s"] / base, 3)
                                              for t, s in summary.items()}
    if args.phases:
        out["phases"] = {k: round(v, 3) for k, v in _phases(args.set).items()}
    if args.json:
        print(json.dumps(out))
        return 0
    for tree, s in summary.items():
        print(f"{tree}")
        for r in s["runs"]:
            print(f"  wall {r['wall_s']:6.3f} s  cpu {r['cpu_s']:6.3f} s  sim {r['sim_time_s']:6.3f} s"
                  f"  x{r['realtime_factor']:.2f} real time  load {r['load_1min']:.2f}"
                  f"  {'ok' if r['success'] else 'FAILED'}")
        print(f"  median wall {s['median_wall_s']:.3f} s (min {s['min_wall_s']:.3f}, max {s['max_wall_s']:.3f}),"
              f" median x{s['median_realtime_factor']:.2f} real time (best x{s['best_realtime_factor']:.2f};"
              f" by CPU time x{s['median_cpu_realtime_factor']:.2f})")
    if "wall_ratio_to_this_checkout" in out:
        print("median wall / this checkout's:",
              ", ".join(f"{Path(t).name} {r:.3f}" for t, r in out["wall_ratio_to_this_checkout"].items()))
    if args.phases:
        print("phases (s):", ", ".join(f"{k} {v:.3f}" for k, v in out["phases"].items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
