"""``crs experiment``: paired trials of several arms, sweeps, resumable, on workers or Ray.

    crs experiment [--arms crs:new,crs:legacy,scripted] [--trials N] [--seed0 S]
        [--task TASK] [FILES...] [--set KEY=VALUE ...] [--sweep KEY=V1,V2,... ...]
        [--workers K] [--backend local|ray] [--address ADDR] [--out DIR] [--json] [--quiet]

Every arm runs the same seeded draws (seeds S..S+N-1) at every sweep point. With
``--out DIR`` each finished trial is appended to ``DIR/results.jsonl`` at once, and a
rerun of the same command skips the trials already there; at the end ``summary.json``,
``report.md`` and (for a sweep) ``sweep.png`` are written. Exit status 0 when the
experiment ran (its figures are the result), 2 for bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from crs_py.cli._intermixed import make_intermixed
from crs_py.cli.jsonout import emit
from crs_py.errors import InputError
from crs_py.scenario import set_help

#: The default arms: the new automaton, the paper-literal legacy one, the scripted baseline.
DEFAULT_ARMS = "crs:new,crs:legacy,scripted"


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs experiment``."""
    parser = sub.add_parser(
        "experiment", help="paired trials of several controllers, with sweeps",
        description="Run paired, seeded trials of several arms (controller and automaton "
                    "variant) and report success rates, Wilson intervals and McNemar tests.",
    )
    make_intermixed(parser)
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files for the crs arms")
    parser.add_argument("--arms", default=DEFAULT_ARMS,
                        help="comma-separated arms: crs:VARIANT, scripted, or "
                             f"crs:VARIANT:TASK[:FILE+FILE] (default {DEFAULT_ARMS})")
    parser.add_argument("--trials", type=int, default=20, help="trials per arm and point")
    parser.add_argument("--seed0", type=int, default=0, help="first seed (default 0)")
    parser.add_argument("--task", default="peg_in_hole", help="task of the crs arms")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help=set_help("scenario parameter for every trial; repeatable"))
    parser.add_argument("--sweep", dest="sweeps", action="append", default=[],
                        metavar="KEY=V1,V2,...",
                        help="sweep a scenario parameter (';' between 3-vectors); repeatable: grid")
    parser.add_argument("--time-limit", dest="time_limit_s", type=float, default=None,
                        help="task time limit of the crs arms, s")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes or Ray actors (default: one per core)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="where trials run (ray needs pip install '.[cluster]')")
    parser.add_argument("--address", default=None, help="Ray cluster address (--backend ray)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for results.jsonl and the report (resumable)")
    parser.add_argument("--json", action="store_true", help="print the report as one JSON object")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``crs experiment``: run, print the report; exit 0."""
    from crs_py.experiment import (
        ExperimentSpec,
        format_report,
        parse_arm,
        parse_sweep,
        ray_backend,
        run_experiment,
        write_report,
    )

    files = [str(f) for f in args.files]
    for f in args.files:
        if not f.is_file():
            raise InputError(f"{f}: no such skill file")
    arms = tuple(parse_arm(a, args.task, files) for a in args.arms.split(",") if a.strip())
    spec = ExperimentSpec(
        arms=arms,
        trials=args.trials,
        seed0=args.seed0,
        overrides=tuple(args.overrides),
        sweeps=tuple(parse_sweep(s) for s in args.sweeps),
        time_limit_s=args.time_limit_s,
    )
    backend = ray_backend(args.address) if args.backend == "ray" else None
    report = run_experiment(spec, args.out, workers=args.workers, backend=backend,
                            progress=not args.quiet)
    if args.out is not None:
        write_report(report, args.out)
    if args.json:
        emit(args, report, sort_keys=True)
    else:
        print(format_report(report))
    return 0
