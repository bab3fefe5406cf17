"""``crs bench VARIANT``: speed measurements.

Variants are subcommands of ``bench`` (register more in :data:`VARIANTS`):

- ``crs bench sim [--json] [--ticks N] [--set key=value ...]``: control ticks
  per second of the simulated cell (sensor + robot command + physics steps at
  the scenario's rates), free and in contact, beside the bare physics step
  rate measured in the same run, and their ratios.
"""

from __future__ import annotations

import argparse
import json
import platform
from typing import Any, Callable

from crs_py.scenario import Scenario


def _add_sim(sub: "argparse._SubParsersAction[Any]") -> None:
    parser = sub.add_parser(
        "sim", help="control-tick rate of the simulated cell vs bare physics",
        description="Control ticks per second (sensor + robot command + physics) "
                    "free and in contact, beside bare pybullet.stepSimulation.")
    parser.add_argument("--ticks", type=int, default=2000, metavar="N",
                        help="control ticks timed per situation (default 2000)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="scenario parameter (see docs/scenarios.md)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_sim)


#: ``crs bench`` variants: name -> function registering its subparser.
VARIANTS: dict[str, Callable[["argparse._SubParsersAction[Any]"], None]] = {"sim": _add_sim}


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs bench`` and its variants."""
    parser = sub.add_parser("bench", help="speed measurements",
                            description="Speed measurements; choose a variant.")
    variants = parser.add_subparsers(dest="variant", required=True)
    for register in VARIANTS.values():
        register(variants)


def run_sim(args: argparse.Namespace) -> int:
    """``crs bench sim``: measure and print; returns 0."""
    from crs_sim.bench import bench_sim

    scenario = Scenario.from_overrides(args.overrides)
    rates = bench_sim(scenario, ticks=args.ticks)
    report: dict[str, Any] = {
        "bench": "sim",
        "control_hz": scenario.control_hz,
        "physics_hz": scenario.physics_hz,
        "steps_per_tick": scenario.steps_per_tick,
        "machine": f"{platform.machine()} {platform.python_implementation()} "
                   f"{platform.python_version()}",
        **{name: rate.to_dict() for name, rate in rates.items()},
    }
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"crs bench sim: {args.ticks} control ticks per situation at "
          f"{scenario.control_hz:g} Hz control, {scenario.physics_hz:g} Hz physics "
          f"({scenario.steps_per_tick} steps per tick)")
    print(f"{'':10} {'ticks/s':>10} {'bare steps/s':>13} {'bare ticks/s':>13} "
          f"{'ratio':>7} {'x realtime':>11} {'mean |F| N':>11} "
          f"{'sensor us':>10} {'command us':>11} {'physics us':>11}")
    for name, rate in rates.items():
        d = rate.to_dict()
        print(f"{name:10} {d['ticks_per_s']:10.0f} {d['bare_steps_per_s']:13.0f} "
              f"{d['bare_ticks_per_s']:13.0f} {d['ratio']:7.3f} {d['realtime_factor']:11.1f} "
              f"{d['mean_force_n']:11.2f} {d['sensor_us']:10.1f} {d['command_us']:11.1f} "
              f"{d['advance_us']:11.1f}")
    print("ratio = ticks/s over bare ticks/s (bare steps/s / steps per tick); "
          "sensor/command/physics us = mean wall time per tick of each part")
    return 0
