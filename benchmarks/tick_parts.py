"""Time per call of the functions on the control tick's path, in one seeded ``peg_in_hole`` run.

Wraps each function of :data:`TARGETS` (class attributes, so every call in the
run counts) in a timer and runs the CRS controller on ``peg_in_hole`` once
(trace off). Prints, per function, its calls and its mean time per call
(inclusive: a function's time counts in its callers' too) in microseconds,
and the loop's ticks and wall time. Each timer adds about 0.3 us to its
function and to every caller's time, so compare two versions of the code
with this same script, and read ratios from runs made back to back.

Usage::

    .venv/bin/python benchmarks/tick_parts.py [--seed N] [--clock wall|cpu] [--repeat R] [--json]

Run it on another tree with ``PYTHONPATH=TREE:TREE/sim`` to compare.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Callable
from typing import Any

#: module, class, attribute of every timed function.
TARGETS: tuple[tuple[str, str, str], ...] = (
    ("crs_py.scheduler", "Scheduler", "_loop"),
    ("crs_py.sensor", "Sensor", "read"),
    ("crs_py.sensor", "Sensor", "_wrench_T"),
    ("crs_py.frames", "TaskFrames", "update"),
    ("crs_py.frames", "TaskFrames", "tool_in_B"),
    ("crs_py.robot", "Robot", "screen"),
    ("crs_py.robot", "Robot", "command"),
    ("crs_py.robot", "Robot", "_move"),
    ("crs_py.robot", "Robot", "_cap_push3"),
    ("crs_py.safety", "ForceGuard", "screen"),
    ("crs_py.safety", "ForceGuard", "govern"),
    ("crs_py.safety", "ForceGuard", "screen3"),
    ("crs_py.safety", "ForceGuard", "govern3"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "read_tick"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "read_tool_pose"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "read_wrench"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "move_tool"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "move_tool_rows"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "advance"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "_draw"),
    ("crs_sim.pybullet_robot", "ArmKinematics", "track"),
    ("crs_sim.pybullet_robot", "ArmKinematics", "track_pose"),
    ("crs_sim.pybullet_robot", "ArmKinematics", "pose"),
    ("crs_sim.pybullet_robot", "ArmKinematics", "dls_inverse"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "_true_wrench"),
    ("crs_sim.pybullet_robot", "PyBulletRobot", "_sense"),
    ("crs_sim.world", "World", "step"),
    ("crs_sim.world", "World", "_contact_sums"),
    ("crs_sim.world", "World", "flange_pose_W"),
)


def _wrap(fn: Callable[..., Any], slot: list[float], clock: Callable[[], float]) -> Callable[..., Any]:
    def timed(*args: Any, **kwargs: Any) -> Any:
        t0 = clock()
        try:
            return fn(*args, **kwargs)
        finally:
            slot[0] += clock() - t0
            slot[1] += 1

    return timed


def main(argv: list[str] | None = None) -> int:
    """Run, print the table; return the exit status (2 for bad input)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="scenario seed (default 0)")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="perf_counter (wall) or thread_time (cpu)")
    parser.add_argument("--repeat", type=int, default=1, help="runs to time (default 1)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        print("tick_parts: --repeat must be >= 1", file=sys.stderr)
        return 2
    clock = time.perf_counter if args.clock == "wall" else time.thread_time

    from crs_py.scenario import Scenario
    from crs_py.scheduler import run_task
    from crs_py.session import Session

    slots: dict[str, list[float]] = {}
    for module, cls, attr in TARGETS:
        owner = getattr(importlib.import_module(module), cls, None)
        fn = getattr(owner, attr, None) if owner is not None else None
        if fn is None:
            continue  # not in this version of the code
        slot = slots.setdefault(f"{cls}.{attr}", [0.0, 0])
        setattr(owner, attr, _wrap(fn, slot, clock))
    success = []
    with Session() as session:
        for _ in range(args.repeat):
            result = run_task(session, "peg_in_hole", Scenario(seed=args.seed), trace=False)
            success.append(bool(result.success))
    rows = {name: {"calls": int(n), "us": round(1e6 * t / n, 1) if n else 0.0}
            for name, (t, n) in slots.items()}
    loop = slots.get("Scheduler._loop", [0.0, 0])
    out = {"clock": args.clock, "seed": args.seed, "repeat": args.repeat, "success": success,
           "loop_s": round(loop[0] / max(1, args.repeat), 3), "functions": rows}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"clock {args.clock}, seed {args.seed}, runs {args.repeat}, success {success}, "
          f"loop {out['loop_s']} s a run")
    print(f"{'function':32} {'calls':>8} {'us/call':>9}")
    for name, row in rows.items():
        print(f"{name:32} {row['calls']:>8} {row['us']:>9}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
