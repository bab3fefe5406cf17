"""``crs bench [VARIANT]``: speed measurements.

Variants are subcommands of ``bench`` (register more in :data:`VARIANTS`):

- ``crs bench [crs] [--json] [--ticks N] [--rounds R] [--variant new|legacy]
  [--phase fit|contact] [--clock wall|cpu] [--set key=value ...]`` (the default): ticks per second and microseconds
  per tick in contact of the full CRS loop, of the scripted baseline on the
  same scenario and seed, and of bare physics; the CRS share of a tick and
  the ratios, against the goals (see :func:`crs_py.bench.bench_crs` and
  ``docs/performance.md``).
- ``crs bench sim [--json] [--ticks N] [--set key=value ...]``: control ticks
  per second of the simulated cell (sensor + robot command + physics steps at
  the scenario's rates), free and in contact, beside the bare physics step
  rate measured in the same run, and their ratios.

Options of the default variant go after ``bench`` or after ``bench crs``.
"""

from __future__ import annotations

import argparse
import platform
from typing import Any, Callable

from crs_py.cli.jsonout import emit
from crs_py.scenario import Scenario, set_help
from crs_py.cli._variant import add_variant_option
from crs_py.variants import VARIANTS as AUTOMATA


def _add_sim(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs bench sim``."""
    parser = sub.add_parser(
        "sim", help="control-tick rate of the simulated cell vs bare physics",
        description="Control ticks per second (sensor + robot command + physics) "
                    "free and in contact, beside bare pybullet.stepSimulation.")
    parser.add_argument("--ticks", type=int, default=2000, metavar="N",
                        help="control ticks timed per situation (default 2000)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help=set_help("scenario parameter"))
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run_sim)


def _crs_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``crs bench crs`` (also taken by bare ``crs bench``)."""
    parser.add_argument("--ticks", type=int, default=1500, metavar="N",
                        help="ticks in contact timed per controller (default 1500)")
    parser.add_argument("--rounds", type=int, default=3, metavar="R",
                        help="rounds alternating the controllers (default 3)")
    add_variant_option(parser, "automaton variant of the CRS run (default new)", choices=AUTOMATA)
    parser.add_argument("--phase", choices=("fit", "contact"), default="fit",
                        help="ticks timed: fit = sliding while pressing (default), "
                             "contact = every tick in contact")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="time with the wall clock (default) or the thread's CPU time "
                             "(for a machine shared with other work)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help=set_help("scenario parameter"))
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _add_crs(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs bench crs``."""
    parser = sub.add_parser(
        "crs", help="CRS loop vs scripted baseline vs bare physics, in contact (default)",
        description="Ticks per second in contact of the full CRS loop, of the scripted "
                    "baseline on the same scenario and seed, and of bare physics; the "
                    "CRS share of a tick; the ratios against the goals.")
    _crs_options(parser)
    parser.set_defaults(func=run_crs)


#: ``crs bench`` variants: name -> function registering its subparser.
VARIANTS: dict[str, Callable[["argparse._SubParsersAction[Any]"], None]] = {
    "crs": _add_crs, "sim": _add_sim,
}

#: The variant bare ``crs bench`` runs.
DEFAULT_VARIANT = "crs"


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs bench`` and its variants (bare ``crs bench`` is ``crs bench crs``)."""
    parser = sub.add_parser(
        "bench", help="speed measurements",
        description=f"Speed measurements; the variant defaults to {DEFAULT_VARIANT}.")
    _crs_options(parser)
    parser.set_defaults(func=run_crs)
    variants = parser.add_subparsers(dest="bench_kind", required=False, metavar="VARIANT",
                                     title="variants")
    for register in VARIANTS.values():
        register(variants)


def _machine() -> str:
    """The machine and Python the figures were measured on."""
    return (f"{platform.machine()} {platform.python_implementation()} "
            f"{platform.python_version()}")


def run_crs(args: argparse.Namespace) -> int:
    """``crs bench [crs]``: measure and print; returns 0 (the goals are reported, not enforced)."""
    from crs_py.bench import bench_crs

    scenario = Scenario.from_overrides(args.overrides)
    result = bench_crs(scenario, ticks=args.ticks, rounds=args.rounds,
                       variant=args.variant, phase=args.phase, clock=args.clock)
    d = result.to_dict()
    report: dict[str, Any] = {"bench": "crs", "physics_hz": scenario.physics_hz,
                              "seed": scenario.seed, "machine": _machine(), **d}
    if args.json:
        emit(args, report)
        return 0
    met = d["goals_met"]
    print(f"crs bench crs: {d['task']} (fsa {d['variant']}), {d['ticks']} ticks "
          f"({'fit phase, ' if d['phase'] == 'fit' else ''}in contact) per "
          f"controller in {d['rounds']} alternating rounds, seed {scenario.seed}, "
          f"{scenario.control_hz:g} Hz control, {scenario.physics_hz:g} Hz physics "
          f"({d['steps_per_tick']} steps per tick)")
    print(f"{'':14} {'ticks/s':>9} {'us/tick':>9} {'x physics':>10}")
    for name, key in (("CRS loop", "crs"), ("scripted", "scripted"), ("bare physics", "physics")):
        tick_us = d[f"{key}_tick_us"]
        print(f"{name:14} {d[f'{key}_ticks_per_s']:9.0f} {tick_us:9.1f} "
              f"{tick_us / d['physics_tick_us']:10.2f}")
    print(f"CRS / scripted = {d['ratio_crs_to_scripted']:.3f} "
          f"(goal <= {d['goals']['ratio_crs_to_scripted_max']:g}: "
          f"{'met' if met['ratio_crs_to_scripted'] else 'NOT met'})")
    print(f"CRS share = {d['crs_share_us']:.1f} us per tick "
          f"(goal <= {d['goals']['crs_share_us_max']:g} us: "
          f"{'met' if met['crs_share_us'] else 'NOT met'}): "
          f"Prolog call {d['prolog_call_us']:.1f} us + scheduler {d['scheduler_us']:.1f} us")
    print(f"CRS / bare physics = {d['ratio_crs_to_physics']:.3f} "
          f"(goal <= {d['goals']['ratio_crs_to_physics_max']:g}: "
          f"{'met' if met['ratio_crs_to_physics'] else 'NOT met'}); CRS share / bare physics = "
          f"{d['crs_share_to_physics']:.3f} (goal <= {d['goals']['crs_share_to_physics_max']:g}: "
          f"{'met' if met['crs_share_to_physics'] else 'NOT met'}); "
          f"real-time factor {d['realtime_factor']:.2f} (simulated s per {d['clock']} s)")
    print(f"CRS loop parts: sensor {d['sensor_us']:.1f} us, robot command {d['command_us']:.1f} us, "
          f"physics {d['advance_us']:.1f} us; CRS tick - scripted tick = "
          f"{d['crs_share_diff_us']:.1f} us")
    print("CRS share = CRS tick less its sensor, robot command and physics parts, timed "
          "directly; times are means over the timed ticks (d2 force > 1 N"
          f"{', fit phase' if d['phase'] == 'fit' else ''})")
    return 0


def run_sim(args: argparse.Namespace) -> int:
    """``crs bench sim``: measure and print; returns 0."""
    from crs_py.bench import bench_sim

    scenario = Scenario.from_overrides(args.overrides)
    rates = bench_sim(scenario, ticks=args.ticks)
    report: dict[str, Any] = {
        "bench": "sim",
        "control_hz": scenario.control_hz,
        "physics_hz": scenario.physics_hz,
        "steps_per_tick": scenario.steps_per_tick,
        "machine": _machine(),
        **{name: rate.to_dict() for name, rate in rates.items()},
    }
    if args.json:
        emit(args, report)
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
