"""``crs run TASK``: run one assembly task on the simulated arm.

Usage::

    crs run TASK [FILES...] [--controller crs|scripted] [--variant new|legacy]
        [--set key=value ...] [--scenario FILE] [--seed N] [--time-limit S]
        [--json] [--out DIR [--force]] [--gui]

The default controller ``crs`` reduces TASK against the skill base (plus the
user's FILES) and runs it with the CRS scheduler; it prints the reduction
tree, a timeline of control skills with their Final states and times, and the
result. ``scripted`` is the hand-written baseline (``peg_in_hole`` only).

The scenario is built from the defaults (:class:`crs_py.scenario.Scenario`),
then the ``--scenario`` file, then each ``--set`` in order, then ``--seed``.
``--json`` prints one JSON object (the run summary plus task, controller and
scenario); otherwise a readable summary. ``--out DIR`` writes ``trace.jsonl``,
``plot.png``, ``final.png``, ``run.gif``, ``scenario.toml`` and, last,
``summary.json``, each atomically (see :mod:`crs_py.tracefile`); a folder that
holds another run's files is refused unless ``--force`` (which removes them
first). Exit status: 0 the task succeeded, 1 it ran and failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any, Protocol

from crs_py.artefacts import (
    FinalFrameObserver,
    artefact_observer,
    prepare_out,
    run_report,
    write_artefacts,
)
from crs_py.cli._intermixed import make_intermixed
from crs_py.cli._variant import add_variant_option
from crs_py.cli.jsonout import emit
from crs_py.errors import InputError
from crs_py.scenario import Scenario, set_help
from crs_py.trace import Observer, RunResult


class Controller(Protocol):
    """How ``crs run`` starts a controller on a scenario."""

    def __call__(self, args: argparse.Namespace, scenario: Scenario, *, trace: bool,
                 observer: Observer | None) -> RunResult: ...


def _scripted(args: argparse.Namespace, scenario: Scenario, *, trace: bool,
              observer: Observer | None) -> RunResult:
    """The baseline scripted controller (no skill base)."""
    from crs_py.scripted import run_scripted

    if args.task not in SCRIPTED_TASKS:
        raise InputError(f"the scripted controller knows only {', '.join(SCRIPTED_TASKS)}, "
                         f"not {args.task!r} (use --controller crs)")
    if args.files:
        raise InputError("skill files need --controller crs (the scripted controller has no skill base)")
    return run_scripted(scenario, trace=trace, observer=observer, gui=args.gui,
                        time_limit_s=args.time_limit_s)


def _crs(args: argparse.Namespace, scenario: Scenario, *, trace: bool,
         observer: Observer | None) -> RunResult:
    """The CRS controller: the task reduced against the skill base, run by the scheduler."""
    from crs_py.cli.reduce_cmd import format_tree
    from crs_py.scheduler import SchedulerConfig, run_task
    from crs_py.session import Session

    config = SchedulerConfig(task_time_limit_s=args.time_limit_s)
    with Session(args.files, trusted=args.trust) as session:
        tree = session.reduce(args.task)  # bad task: exit 2 before anything moves
        view = getattr(args, "live_view", None)
        if view is not None:
            view.set_tree(tree)
        if not args.json and not (view is not None and view.live):
            print("reduction tree:")
            print(format_tree(tree, base=os.getcwd()))
            sys.stdout.flush()
        return run_task(session, args.task, scenario, variant=args.variant, config=config,
                        trace=trace, observer=observer, gui=args.gui, checked=True)


#: Tasks the scripted baseline controller can do.
SCRIPTED_TASKS: tuple[str, ...] = ("peg_in_hole",)

#: Controller name -> runner.
CONTROLLERS: dict[str, Controller] = {"crs": _crs, "scripted": _scripted}

#: The controller used when ``--controller`` is not given.
DEFAULT_CONTROLLER = "crs"


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs run``."""
    parser = sub.add_parser(
        "run", help="run an assembly task on the simulated arm",
        description="Run an assembly task on the simulated arm. Exit status: "
                    "0 success, 1 the task ran and failed, 2 bad input.")
    make_intermixed(parser)
    parser.add_argument("task", metavar="TASK", help="task to run, e.g. peg_in_hole or touch(d2)")
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to consult first (crs controller)")
    parser.add_argument("--controller", choices=sorted(CONTROLLERS), default=DEFAULT_CONTROLLER,
                        help=f"controller that drives the arm (default {DEFAULT_CONTROLLER})")
    add_variant_option(parser, "automaton variant of the crs controller (default new)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help=set_help())
    parser.add_argument("--scenario", metavar="FILE",
                        help="scenario file (TOML, or JSON by extension .json)")
    parser.add_argument("--seed", metavar="N", help="seed of every random draw (overrides)")
    parser.add_argument("--time-limit", dest="time_limit_s", type=float, default=30.0,
                        metavar="S", help="simulated time limit of the whole task, s (default 30)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")
    parser.add_argument("--out", metavar="DIR",
                        help="write trace.jsonl, plot.png, final.png, run.gif, "
                             "scenario.toml, summary.json there")
    parser.add_argument("--force", action="store_true",
                        help="with --out: replace another run's files in DIR")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet GUI")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress (default: a live status on a terminal, "
                             "else one line per stage on stderr)")
    parser.set_defaults(func=run)


def build_scenario(args: argparse.Namespace) -> Scenario:
    """The scenario of ``args``: defaults, then file, then ``--set``, then ``--seed``.

    Raises:
        InputError: a bad file, key or value (the message names it).
    """
    scenario = Scenario()
    if args.scenario:
        scenario = Scenario.from_file(args.scenario, scenario)
    pairs = list(args.overrides)
    if args.seed is not None:
        pairs.append(f"seed={args.seed}")
    return Scenario.from_overrides(pairs, scenario)


def run(args: argparse.Namespace) -> int:
    """Run the task of ``args``; returns the exit status (0 ok, 1 failed)."""
    if not (math.isfinite(args.time_limit_s) and args.time_limit_s > 0.0):
        raise InputError(f"--time-limit must be a positive number of seconds, "
                         f"got {args.time_limit_s!r}")
    if args.gui:
        from crs_sim.display import display_available

        if not display_available():
            raise InputError("--gui needs a display, and DISPLAY is not set "
                             "(run without --gui, or use --out DIR for pictures)")
    if args.force and not args.out:
        raise InputError("--force needs --out DIR")
    scenario = build_scenario(args)
    out_dir = prepare_out(args.out, args.force) if args.out else None
    controller = CONTROLLERS[args.controller]

    observer: FinalFrameObserver | None = None
    if out_dir is not None:
        observer = artefact_observer(scenario, args.time_limit_s)

    from crs_py.live import combine, view_for

    args.live_view = None if args.quiet else view_for(args, scenario)
    try:
        result = controller(args, scenario, trace=out_dir is not None,
                            observer=combine([observer, args.live_view]))
    finally:
        if args.live_view is not None:
            args.live_view.close()

    report = run_report(args.task, args.controller,
                        args.variant if args.controller == "crs" else None, result, scenario)
    if out_dir is not None and observer is not None:
        write_artefacts(out_dir, scenario, result, report, observer)
    if args.json:
        emit(args, report)
    else:
        print(_readable(report, out_dir))
        sys.stdout.flush()
    return 0 if result.success else 1


def _num(value: Any) -> str:
    """A force for the readable summary ('?' when unknown)."""
    return "?" if value is None else f"{float(value):.2f}"


def _readable(report: dict[str, Any], out_dir: Path | None) -> str:
    """The human summary of a run."""
    lines = [
        f"{report['task']} ({report['controller']} controller): "
        f"{'SUCCESS' if report['success'] else 'FAILED'} ({report['reason']['message']})",
        f"  simulated time  {report['sim_time_s']:.3f} s",
        f"  peak force      {report['peak_force_n']:.2f} N measured, "
        f"{_num(report.get('peak_true_force_n'))} N true (limit "
        f"{report['scenario']['force_limit_n']:g} N)",
        f"  insertion depth {report['insertion_depth_mm']:.3f} mm",
    ]
    steps = report.get("steps") or []
    if steps:
        lines.append("  steps:")
        for s in steps:
            fin = s.get("final") or {}
            # states stay compact ([d2-[l,s]]); anything else in words
            shown = fin.get("text") if fin.get("kind") in ("states", "state") else fin.get("message")
            final = f" -> {shown}" if shown else ""
            lines.append(f"    {s['t_start_s']:7.3f}-{s['t_end_s']:7.3f} s  {s['process']}{final}")
    if out_dir is not None:
        lines.append(f"  artefacts in {out_dir}/ (trace.jsonl, plot.png, final.png, run.gif,"
                     " scenario.toml, summary.json)")
    return "\n".join(lines)
