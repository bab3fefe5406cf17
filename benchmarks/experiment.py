"""Batch experiment: peg_in_hole with the new and the legacy automaton on the same draws.

A thin caller of :mod:`crs_py.experiment` (the library behind ``crs experiment``),
kept for scripts written against its older command line: it runs the arms
``crs:new`` and ``crs:legacy`` (``--variants`` for others) paired on the same
seeds, at each fixture orientation asked for (a sweep of ``fixture_rpy_deg``),
and prints each arm's success rate with its 95% Wilson interval, the paired
McNemar test and the failure reasons (``--json``: the report as one object).
Everything else (workers, Ray, resumable ``--out``, other sweeps) is
``crs experiment``'s; see docs/experiment.md.

Usage::

    .venv/bin/python benchmarks/experiment.py --seeds 20 [--fixtures upright,tilted,wall]
        [--set noise_n=1.0 --set spike_rate=0.01 ...] [--workers K] [--out DIR] [--json]

Exit status 0 (the figures are the result), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from crs_py.errors import InputError
from crs_py.experiment import (
    ExperimentSpec,
    format_report,
    parse_arm,
    run_experiment,
    wilson_interval,
)

#: The fixture orientations by name: roll, pitch, yaw of part a, degrees.
FIXTURES: dict[str, tuple[float, float, float]] = {
    "upright": (0.0, 0.0, 0.0),
    "tilted": (0.0, 30.0, 0.0),
    "wall": (0.0, 90.0, 0.0),
}
#: The automaton variants compared by default.
VARIANTS = ("new", "legacy")

__all__ = ["FIXTURES", "VARIANTS", "build_spec", "main", "wilson_interval"]


def build_spec(seeds: int, fixtures: Sequence[str], task: str = "peg_in_hole",
               overrides: Sequence[str] = (), variants: Sequence[str] = VARIANTS) -> ExperimentSpec:
    """The experiment of this script's command line.

    Args:
        seeds: Trials per arm and fixture (seeds 0 .. seeds - 1).
        fixtures: Names of :data:`FIXTURES`.
        task: The task every arm runs.
        overrides: ``key=value`` scenario overrides.
        variants: Automaton variants, one ``crs:VARIANT`` arm each.

    Raises:
        InputError: Bad seeds, an unknown fixture or variant, a bad override.
    """
    if seeds < 1:
        raise InputError(f"--seeds must be >= 1, got {seeds}")
    unknown = [f for f in fixtures if f not in FIXTURES]
    if unknown or not fixtures:
        raise InputError(f"--fixtures: unknown {unknown} (known: {', '.join(FIXTURES)})")
    points = tuple(",".join(f"{v:g}" for v in FIXTURES[f]) for f in fixtures)
    return ExperimentSpec(
        arms=tuple(parse_arm(f"crs:{v}", task=task) for v in variants),
        trials=seeds,
        overrides=tuple(overrides),
        sweeps=(("fixture_rpy_deg", points),),
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds per fixture and arm")
    parser.add_argument("--fixtures", default="upright,tilted,wall",
                        help=f"comma-separated, of {', '.join(FIXTURES)}")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario parameter (see docs/scenarios.md); repeatable")
    parser.add_argument("--task", default="peg_in_hole")
    parser.add_argument("--variants", default=",".join(VARIANTS),
                        help="comma-separated automaton variants (default new,legacy)")
    parser.add_argument("--workers", type=int, default=1,
                        help="worker processes (default 1: in this process)")
    parser.add_argument("--out", metavar="DIR", help="resumable results folder")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        spec = build_spec(args.seeds, [f for f in args.fixtures.split(",") if f], args.task,
                          args.overrides, [v for v in args.variants.split(",") if v])
        report: dict[str, Any] = run_experiment(spec, args.out, workers=args.workers)
    except InputError as exc:
        print(f"experiment: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(report) if args.json else format_report(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
