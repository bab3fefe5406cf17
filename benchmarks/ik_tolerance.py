"""Differential IK against the full solver: same draws, same task, how far apart do they end?

The robot library solves each control tick by differential IK (damped least
squares from the last command, ``crs_sim.pybullet_robot.ArmKinematics.track``)
and keeps the full seeded solver for large moves and as a fallback. This
script runs ``peg_in_hole`` with the CRS controller on each fixture
orientation and seed twice, once per solver (``PyBulletRobot.differential_ik``),
and prints per fixture: the successes of each, the largest difference of the
final tool pose in the real hole frame (ground truth, mm), of the simulated
duration (s) and of the peak force (N), how many commands went to the full
solver and how many Jacobians the differential runs computed, and the wall
time of each solver's runs. ``--json`` prints one object instead.

Usage::

    .venv/bin/python benchmarks/ik_tolerance.py --seeds 20 [--fixtures upright,tilted,wall]
        [--set key=value ...] [--json]

The tolerance (docs/performance.md): the same success on every draw and final
tool poses within ``TOLERANCE_MM``. Exit status 0 when it holds, 1 when it
does not, 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from crs_py.errors import InputError
from crs_py.kb import part_facts
from crs_py.scenario import Scenario
from crs_py.scheduler import Scheduler
from crs_py.session import Session
from crs_py.rig import Cell

FIXTURES: dict[str, tuple[float, float, float]] = {
    "upright": (0.0, 0.0, 0.0),
    "tilted": (0.0, 30.0, 0.0),
    "wall": (0.0, 90.0, 0.0),
}
#: Largest difference of the final tool position between the solvers, mm.
TOLERANCE_MM = 0.05


def run_once(session: Session, scenario: Scenario, differential: bool) -> dict[str, Any]:
    """One CRS ``peg_in_hole`` run with the chosen solver; its outcome and final pose.

    Returns:
        ``success``, ``reason``, ``sim_time_s``, ``peak_force_n``, ``p_end_mm``
        (the tool in the real hole frame at the end, mm), ``full_solves``,
        ``jacobians`` and ``wall_s``.
    """
    cell = Cell(scenario, kb=part_facts(scenario, session))
    try:
        cell.library.differential_ik = differential
        t0 = time.perf_counter()
        result = Scheduler(session, cell, trace=False).run("peg_in_hole")
        wall = time.perf_counter() - t0
        p_end = cell.world.tool_in_true_T()[:3, 3] * 1e3
        return {
            "success": result.success,
            "reason": result.reason,
            "sim_time_s": result.sim_time_s,
            "peak_force_n": result.peak_force_n,
            "p_end_mm": [float(v) for v in p_end],
            "full_solves": cell.library.full_solves,
            "jacobians": cell.library._kin.jacobians,
            "wall_s": wall,
        }
    finally:
        cell.close()


def compare(fixtures: Sequence[str], seeds: int, base: Scenario) -> dict[str, Any]:
    """Run every fixture and seed with both solvers; the per-fixture figures.

    Raises:
        InputError: An unknown fixture or ``seeds < 1``.
    """
    if seeds < 1:
        raise InputError(f"--seeds must be >= 1, got {seeds}")
    for name in fixtures:
        if name not in FIXTURES:
            raise InputError(f"unknown fixture {name!r}; expected one of {', '.join(FIXTURES)}")
    out: dict[str, Any] = {"tolerance_mm": TOLERANCE_MM, "seeds": seeds, "fixtures": {}}
    with Session() as session:
        for name in fixtures:
            rows = []
            for seed in range(base.seed, base.seed + seeds):
                scenario = replace(base, seed=seed, fixture_rpy_deg=FIXTURES[name])
                diff = run_once(session, scenario, True)
                full = run_once(session, scenario, False)
                rows.append((seed, diff, full))
            end_mm = [max(abs(a - b) for a, b in zip(d["p_end_mm"], f["p_end_mm"])) for _, d, f in rows]
            out["fixtures"][name] = {
                "differential_successes": sum(d["success"] for _, d, _ in rows),
                "full_successes": sum(f["success"] for _, _, f in rows),
                "same_outcome": sum(d["reason"] == f["reason"] for _, d, f in rows),
                "max_end_diff_mm": round(max(end_mm), 5),
                "max_sim_time_diff_s": round(max(abs(d["sim_time_s"] - f["sim_time_s"]) for _, d, f in rows), 4),
                "max_peak_force_diff_n": round(max(abs(d["peak_force_n"] - f["peak_force_n"])
                                                   for _, d, f in rows), 4),
                "differential_full_solves": sum(d["full_solves"] for _, d, _ in rows),
                "differential_jacobians": sum(d["jacobians"] for _, d, _ in rows),
                "differential_wall_s": round(sum(d["wall_s"] for _, d, _ in rows), 2),
                "full_wall_s": round(sum(f["wall_s"] for _, _, f in rows), 2),
                "different": [{"seed": s, "differential": d["reason"], "full": f["reason"]}
                              for s, d, f in rows if d["reason"] != f["reason"]],
            }
    out["within_tolerance"] = all(
        v["same_outcome"] == seeds and v["max_end_diff_mm"] <= TOLERANCE_MM for v in out["fixtures"].values())
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the options, run, print; the exit status (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds per fixture (default 20)")
    parser.add_argument("--fixtures", default="upright,tilted,wall",
                        help="comma-separated fixture orientations (default all three)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario parameter (see docs/scenarios.md)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    try:
        base = Scenario.from_overrides(args.overrides)
        report = compare([f for f in args.fixtures.split(",") if f], args.seeds, base)
    except InputError as exc:
        print(f"ik_tolerance: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report))
    else:
        print(f"differential vs full IK, peg_in_hole, {args.seeds} seeds from {base.seed}; "
              f"tolerance: same outcome, final pose within {TOLERANCE_MM} mm")
        for name, v in report["fixtures"].items():
            print(f"{name:8} successes {v['differential_successes']}/{args.seeds} vs "
                  f"{v['full_successes']}/{args.seeds}, same outcome {v['same_outcome']}/{args.seeds}; "
                  f"max |d end| {v['max_end_diff_mm']:.4f} mm, |d time| {v['max_sim_time_diff_s']:.3f} s, "
                  f"|d peak| {v['max_peak_force_diff_n']:.3f} N; full solves {v['differential_full_solves']}, "
                  f"Jacobians {v['differential_jacobians']}; wall {v['differential_wall_s']:.1f} s vs "
                  f"{v['full_wall_s']:.1f} s")
        print("within tolerance" if report["within_tolerance"] else "NOT within tolerance")
    return 0 if report["within_tolerance"] else 1


if __name__ == "__main__":
    sys.exit(main())
