"""Fault matrix: the true contact force against the hard limit, every limit, skill and fault.

Runs the ramming example (``examples/ram.pl``: a skill that drives the shaft
into part a in position mode with nothing in it to stop) and the built-in
``peg_in_hole`` over force limits x spike rates x dropout rates x seeds, and
prints per cell the worst ratio of the simulator's ground-truth peak contact
force (every physics step) to the limit, and the worst ratio over the matrix.
Where the built-in task's force levels reach the safety stop of a low limit,
they are scaled down to fit (otherwise the run is refused as bad input before
anything moves, which says nothing about the guard).

Usage::

    .venv/bin/python benchmarks/faults.py [--seeds 2] [--limits 5,8,10,20,40]
        [--spikes 0,0.05,0.2] [--dropouts 0,0.2,0.5] [--tasks ram,peg_in_hole] [--json]

Exit status 0 when the true peak never passed the limit, 1 when it did, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from crs_py.errors import InputError
from crs_py.scenario import STOP_FRACTION, Scenario
from crs_py.scheduler import run_task
from crs_py.session import Session

REPO = Path(__file__).resolve().parents[1]
#: Task name -> skill files it needs.
TASKS: dict[str, tuple[Path, ...]] = {
    "ram": (REPO / "examples" / "ram.pl",),
    "peg_in_hole": (),
}
#: The knowledge base's force levels and their default ranges, N.
LEVELS: dict[str, tuple[float, float]] = {
    "contact_force_n": (1.0, 5.0),
    "pressing_force_n": (2.0, 6.0),
    "butting_force_n": (1.0, 4.0),
    "seating_force_n": (4.0, 10.0),
}


def level_scale(limit_n: float) -> float:
    """Factor on the force levels so the highest (10 N) stays at 70 % of the stop; 1 when it fits."""
    highest = max(hi for _, hi in LEVELS.values())
    return min(1.0, 0.7 * STOP_FRACTION * limit_n / highest)


def run_cell(session: Session, task: str, limit_n: float, spike: float, dropout: float,
             seed: int) -> dict[str, Any]:
    """One run; returns its reason, measured and true peaks and the true peak / limit ratio."""
    scale = level_scale(limit_n)
    for key, (lo, hi) in LEVELS.items():
        session.kb_set_param(key, [lo * scale, hi * scale])
    scenario = Scenario(force_limit_n=limit_n, spike_rate=spike, dropout_rate=dropout, seed=seed)
    result = run_task(session, task, scenario, trace=False)
    return {
        "task": task, "force_limit_n": limit_n, "spike_rate": spike, "dropout_rate": dropout,
        "seed": seed, "reason": result.reason, "peak_force_n": round(result.peak_force_n, 3),
        "peak_true_force_n": round(result.peak_true_force_n, 3),
        "ratio": round(result.peak_true_force_n / limit_n, 4),
    }


def run_matrix(tasks: Sequence[str], limits: Sequence[float], spikes: Sequence[float],
               dropouts: Sequence[float], seeds: Sequence[int]) -> list[dict[str, Any]]:
    """Every cell of the matrix (one Session per task: its skill files)."""
    rows: list[dict[str, Any]] = []
    for task in tasks:
        with Session(list(TASKS[task])) as session:
            for limit in limits:
                for spike in spikes:
                    for dropout in dropouts:
                        for seed in seeds:
                            rows.append(run_cell(session, task, limit, spike, dropout, seed))
    return rows


def _floats(text: str, name: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--{name}: expected comma-separated numbers, got {text!r}") from None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the matrix and print it; see the module docstring for the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--limits", default="5,8,10,20,40")
    parser.add_argument("--spikes", default="0,0.05,0.2")
    parser.add_argument("--dropouts", default="0,0.2,0.5")
    parser.add_argument("--tasks", default="ram,peg_in_hole")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        if args.seeds < 1:
            raise InputError(f"--seeds must be >= 1, got {args.seeds}")
        tasks = [t for t in args.tasks.split(",") if t]
        unknown = [t for t in tasks if t not in TASKS]
        if unknown:
            raise InputError(f"--tasks: unknown {unknown} (known: {', '.join(TASKS)})")
        rows = run_matrix(tasks, _floats(args.limits, "limits"), _floats(args.spikes, "spikes"),
                          _floats(args.dropouts, "dropouts"), list(range(args.seeds)))
    except InputError as exc:
        print(f"faults: error: {exc}", file=sys.stderr)
        return 2
    worst = max(rows, key=lambda r: r["ratio"])
    if args.json:
        print(json.dumps({"runs": len(rows), "worst_ratio": worst["ratio"], "worst": worst,
                          "rows": rows}))
    else:
        for r in rows:
            print(f"{r['task']:12} limit {r['force_limit_n']:5.1f} N  spike {r['spike_rate']:.2f}"
                  f"  dropout {r['dropout_rate']:.2f}  seed {r['seed']}:  true peak"
                  f" {r['peak_true_force_n']:6.2f} N  ({r['ratio']:.3f} of the limit),"
                  f" measured {r['peak_force_n']:6.2f} N, {r['reason']}")
        print(f"{len(rows)} runs; worst true peak / limit = {worst['ratio']:.3f}"
              f" ({worst['task']}, limit {worst['force_limit_n']:g} N, spike {worst['spike_rate']:g},"
              f" dropout {worst['dropout_rate']:g}, seed {worst['seed']})")
    return 0 if worst["ratio"] <= 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
