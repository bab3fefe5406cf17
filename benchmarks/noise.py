"""Noise trend: peg_in_hole success against the sensor noise, with the tare's derived thresholds.

Runs the built-in task at the default scenario with ``noise_n`` set to each
level, for seeds 0..N-1, and prints per level the successes, the 95% Wilson
interval, the noise the tare measured, and the failure reasons.

Usage::

    .venv/bin/python benchmarks/noise.py [--seeds 40] [--levels 0,0.5,1,1.5,2] [--json]

Exit status 0 (the figures are the result), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Sequence
from typing import Any

from crs_py.errors import InputError
from crs_py.kb import part_facts
from crs_py.scenario import Scenario
from crs_py.scheduler import Scheduler
from crs_py.session import Session


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The 95% Wilson score interval of k successes in n."""
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / d
    return max(0.0, c - h), min(1.0, c + h)


def run_level(session: Session, noise_n: float, seeds: int) -> dict[str, Any]:
    """``seeds`` runs at one noise level."""
    from crs_py.rig import Cell

    ok = 0
    reasons: Counter[str] = Counter()
    sigmas = []
    for seed in range(seeds):
        scenario = Scenario(noise_n=noise_n, seed=seed)
        cell = Cell(scenario, kb=part_facts(scenario, session))
        try:
            sched = Scheduler(session, cell, trace=False)
            result = sched.run("peg_in_hole")
        finally:
            cell.close()
        ok += result.success
        if sched.tare is not None:
            sigmas.append(sched.tare.sigma_n)
        if not result.success:
            why = result.reason  # its parts, never cut from its text
            reasons[f"{why.skill}: {why.kind}" if why.skill else why.text] += 1
    lo, hi = wilson(ok, seeds)
    return {"noise_n": noise_n, "runs": seeds, "successes": ok, "ci95": [round(lo, 3), round(hi, 3)],
            "tare_sigma_n": round(sum(sigmas) / max(1, len(sigmas)), 3), "failures": dict(reasons)}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the levels and print them."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--levels", default="0,0.5,1,1.5,2")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        if args.seeds < 1:
            raise InputError(f"--seeds must be >= 1, got {args.seeds}")
        levels = [float(x) for x in args.levels.split(",") if x.strip()]
        with Session() as session:
            rows = [run_level(session, level, args.seeds) for level in levels]
    except (InputError, ValueError) as exc:
        print(f"noise: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"rows": rows}))
        return 0
    print("| noise_n (N) | tare sigma (N) | successes | 95% CI | failures |")
    print("|---|---|---|---|---|")
    for r in rows:
        fails = ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "-"
        print(f"| {r['noise_n']:g} | {r['tare_sigma_n']:.2f} | {r['successes']}/{r['runs']} |"
              f" {100 * r['ci95'][0]:.0f}-{100 * r['ci95'][1]:.0f}% | {fails} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
