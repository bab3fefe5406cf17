"""Batch experiment: peg_in_hole with the new and the legacy automaton on the same draws.

The paper (section 5) reports about 50% successful assemblies with its earlier
automaton and nearly 100% with the new one. This script runs the task with
both variants on the same seeded draws (part a's pose error, sensor noise,
spikes, dropouts), for each fixture orientation asked for, and prints the
success rate of each variant with a 95% Wilson confidence interval and the
reasons of the failures. ``--json`` prints one object instead.

Usage::

    .venv/bin/python benchmarks/experiment.py --seeds 20 [--fixtures upright,tilted,wall]
        [--set noise_n=1.0 --set spike_rate=0.01 ...] [--json]

Exit status 0 (the figures are the result), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from crs_py.errors import InputError
from crs_py.scenario import Scenario
from crs_py.scheduler import run_task
from crs_py.session import Session

FIXTURES: dict[str, tuple[float, float, float]] = {
    "upright": (0.0, 0.0, 0.0),
    "tilted": (0.0, 30.0, 0.0),
    "wall": (0.0, 90.0, 0.0),
}
VARIANTS = ("new", "legacy")


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95% for the default z).

    Raises:
        InputError: ``n < 1`` or ``successes`` outside ``0..n``.
    """
    if n < 1 or not 0 <= successes <= n:
        raise InputError(f"wilson_interval needs 0 <= successes <= n and n >= 1, got {successes}/{n}")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def run_experiment(
    base: Scenario, seeds: int, fixtures: Sequence[str], task: str = "peg_in_hole"
) -> dict[str, Any]:
    """Run ``task`` for every seed, fixture and variant; the same draws for both variants.

    Returns:
        ``{"task", "seeds", "scenario", "results": {fixture: {variant: {...}}}}``
        with per cell ``successes``, ``runs``, ``rate``, ``ci95``, ``failures``
        (reason -> count) and ``mean_sim_time_s`` of the successful runs.
    """
    results: dict[str, dict[str, Any]] = {}
    with Session() as session:
        for fixture in fixtures:
            results[fixture] = {}
            for variant in VARIANTS:
                ok = 0
                failures: Counter[str] = Counter()
                times: list[float] = []
                peak = 0.0
                for seed in range(seeds):
                    scenario = replace(base, seed=seed, fixture_rpy_deg=FIXTURES[fixture])
                    result = run_task(session, task, scenario, variant=variant, trace=False)
                    peak = max(peak, result.peak_force_n)
                    if result.success:
                        ok += 1
                        times.append(result.sim_time_s)
                    else:
                        failures[result.reason] += 1
                lo, hi = wilson_interval(ok, seeds)
                results[fixture][variant] = {
                    "successes": ok,
                    "runs": seeds,
                    "rate": ok / seeds,
                    "ci95": [round(lo, 4), round(hi, 4)],
                    "failures": dict(failures.most_common()),
                    "mean_sim_time_s": round(sum(times) / len(times), 3) if times else None,
                    "peak_force_n": round(peak, 3),
                }
    return {"task": task, "seeds": seeds, "scenario": base.to_dict(), "results": results}


def format_report(report: dict[str, Any]) -> str:
    """The human-readable table of :func:`run_experiment`'s result."""
    lines = [f"{report['task']}: {report['seeds']} seeds per cell, same draws for both automata"]
    for fixture, by_variant in report["results"].items():
        for variant, cell in by_variant.items():
            lo, hi = cell["ci95"]
            lines.append(
                f"  {fixture:8s} {variant:7s} {cell['successes']:3d}/{cell['runs']:<3d}"
                f" = {100 * cell['rate']:5.1f}%  (95% CI {100 * lo:5.1f}-{100 * hi:5.1f}%)"
                f"  peak {cell['peak_force_n']:.1f} N"
            )
            for reason, count in cell["failures"].items():
                lines.append(f"      {count:3d} x {reason}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds per fixture and variant")
    parser.add_argument("--fixtures", default="upright,tilted,wall",
                        help=f"comma-separated, of {', '.join(FIXTURES)}")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario parameter (see docs/scenarios.md); repeatable")
    parser.add_argument("--task", default="peg_in_hole")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        if args.seeds < 1:
            raise InputError(f"--seeds must be >= 1, got {args.seeds}")
        fixtures = [f for f in args.fixtures.split(",") if f]
        unknown = [f for f in fixtures if f not in FIXTURES]
        if unknown or not fixtures:
            raise InputError(f"--fixtures: unknown {unknown} (known: {', '.join(FIXTURES)})")
        base = Scenario.from_overrides(list(args.overrides))
        report = run_experiment(base, args.seeds, fixtures, args.task)
    except InputError as exc:
        print(f"experiment: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(report) if args.json else format_report(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
