"""Experiment throughput: trials per minute with 1 and 2 workers, local and on Ray.

Runs the same small experiment (``--trials`` paired trials of ``--arms``) once per
configuration, measures the wall time, and prints trials per minute and the scaling
efficiency (rate with K workers / (K x rate with 1 worker)). The machine's load average
is printed with the figures: other work on the machine takes cores from the workers.

Usage::

    .venv/bin/python benchmarks/throughput.py [--trials 6] [--arms crs:new]
        [--no-ray] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

from crs_py.errors import InputError
from crs_py.experiment import Backend, ExperimentSpec, parse_arm, ray_backend, run_experiment


def measure(spec: ExperimentSpec, workers: int, backend: Backend | None) -> dict[str, Any]:
    """Run ``spec`` once; wall time (s) and trials per minute."""
    started = time.perf_counter()
    report = run_experiment(spec, None, workers=workers, backend=backend)
    wall_s = time.perf_counter() - started
    trials = sum(cell["trials"] for cell in report["arms"].values())
    return {"workers": workers, "trials": trials, "wall_s": round(wall_s, 2),
            "trials_per_min": round(60.0 * trials / wall_s, 2)}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=6, help="trials per arm")
    parser.add_argument("--arms", default="crs:new", help="comma-separated arms")
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray backend")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        spec = ExperimentSpec(arms=tuple(parse_arm(a) for a in args.arms.split(",")),
                              trials=args.trials)
        rows: dict[str, Any] = {"load_avg_1min_before": round(os.getloadavg()[0], 2)}
        rows["local_1"] = measure(spec, 1, None)
        rows["local_2"] = measure(spec, 2, None)
        if not args.no_ray:
            try:
                backend = ray_backend()
            except InputError as exc:
                print(f"throughput: skipping Ray: {exc}", file=sys.stderr)
            else:
                rows["ray_1"] = measure(spec, 1, backend)
                rows["ray_2"] = measure(spec, 2, backend)
        rows["load_avg_1min_after"] = round(os.getloadavg()[0], 2)
        base = rows["local_1"]["trials_per_min"]
        rows["speedup_local_2"] = round(rows["local_2"]["trials_per_min"] / base, 3)
        if "ray_2" in rows:
            rows["speedup_ray_2"] = round(rows["ray_2"]["trials_per_min"] / base, 3)
            rows["speedup_ray_2_vs_ray_1"] = round(
                rows["ray_2"]["trials_per_min"] / rows["ray_1"]["trials_per_min"], 3)
    except InputError as exc:
        print(f"throughput: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(rows))
    else:
        for name, row in rows.items():
            if isinstance(row, dict):
                print(f"{name:10s} {row['trials']:3d} trials in {row['wall_s']:7.2f} s = "
                      f"{row['trials_per_min']:6.2f} trials/min")
            else:
                print(f"{name:24s} {row}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
