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
import hashlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Protocol

from crs_py.cli._intermixed import make_intermixed
from crs_py.cli._variant import add_variant_option
from crs_py.cli.jsonout import emit
from crs_py.errors import InputError
from crs_py.scenario import Scenario, set_help
from crs_py.trace import Observer, RunResult, TickRecord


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
                        trace=trace, observer=observer, gui=args.gui)


#: Tasks the scripted baseline controller can do.
SCRIPTED_TASKS: tuple[str, ...] = ("peg_in_hole",)

#: Controller name -> runner.
CONTROLLERS: dict[str, Controller] = {"crs": _crs, "scripted": _scripted}

#: The controller used when ``--controller`` is not given.
DEFAULT_CONTROLLER = "crs"

#: Most frames in ``run.gif``, most frames per simulated second (each costs a
#: render), and its picture size (width, height), pixels.
GIF_MAX_FRAMES = 80
GIF_MAX_FPS = 6
GIF_SIZE = (480, 360)
#: ``final.png`` picture size (width, height), pixels.
FINAL_SIZE = (800, 600)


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

    observer: _FinalFrameObserver | None = None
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


def run_report(task: str, controller: str, variant: str | None, result: RunResult,
               scenario: Scenario) -> dict[str, Any]:
    """The JSON report of a run (``--json``, ``summary.json``): task, controller,
    variant, the result's summary and the scenario."""
    return {"task": task, "controller": controller, "variant": variant, **result.summary(),
            "scenario": scenario.to_dict()}


def artefact_observer(scenario: Scenario, time_limit_s: float) -> "_FinalFrameObserver":
    """The observer that records what :func:`write_artefacts` needs (GIF frames,
    the final state) during a run of at most ``time_limit_s`` simulated seconds."""
    from crs_sim.render import FrameRecorder

    ticks_in_limit = time_limit_s * scenario.control_hz
    every = max(1, int(ticks_in_limit // (4 * GIF_MAX_FRAMES)),
                int(scenario.control_hz // GIF_MAX_FPS))
    recorder = FrameRecorder(every=every, max_frames=GIF_MAX_FRAMES, size=GIF_SIZE)
    return _FinalFrameObserver(recorder, scenario)


class _FinalFrameObserver:
    """Feeds the GIF recorder every tick and keeps what the final picture needs.

    The final picture must show the state after the last tick, but the
    controller closes its world when it returns, and the observer cannot know
    which tick is the last. So every tick this records a kinematic snapshot of
    the world (each body's pose and joint positions, a few microseconds); after
    the run it rebuilds the world from the same scenario (same seed, so the
    same part poses) and the run's knowledge-base facts (the same parts, also
    when the run's skill files changed a part parameter), restores the
    snapshot and renders that.
    """

    def __init__(self, recorder: Any, scenario: Scenario) -> None:
        self.recorder = recorder
        self.scenario = scenario
        self.last: Any = None
        self.kb: Any = None
        self.last_captured = False

    def __call__(self, world: Any, tick: TickRecord) -> None:
        from crs_sim.render import snapshot

        before = len(self.recorder.frames), self.recorder.every
        self.recorder(world, tick)
        self.last_captured = (len(self.recorder.frames), self.recorder.every) != before
        self.last = snapshot(world.client)
        self.kb = world.kb

    def final_frame(self, size: tuple[int, int]) -> Any:
        """RGB picture of the state after the last tick (None when nothing was observed)."""
        from crs_sim.render import render_final, restore
        from crs_sim.world import World

        if self.last is None:
            return None
        world = World(self.scenario, gui=False, kb=self.kb)
        try:
            restore(world.client, self.last)
            return render_final(world, size, self.recorder.camera)
        finally:
            world.close()

    def finish(self, final_small: Any) -> None:
        """Make the GIF end on the final state (unless the last tick is its last frame)."""
        frames = self.recorder.frames
        if final_small is None or self.last_captured:
            return
        if len(frames) >= self.recorder.max_frames:
            frames[-1] = final_small
        else:
            frames.append(final_small)


def prepare_out(path: str, force: bool = False) -> Path:
    """Create the output directory (parents too); with ``force``, remove another run's files.

    Raises:
        InputError: it exists as a file, cannot be created, or holds another
            run's files and ``force`` is not set.
    """
    from crs_py.tracefile import ARTEFACTS

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise InputError(f"--out {path}: not a directory") from None
    except OSError as exc:
        raise InputError(f"--out {path}: cannot create directory: {exc.strerror or exc}") from None
    # summary.json first: a folder whose old files are half removed never reads as a run.
    present = [name for name in ("summary.json", *ARTEFACTS[:-1]) if (out / name).exists()]
    if present and not force:
        raise InputError(f"--out {path}: holds another run's files ({', '.join(present)});"
                         " use --force to replace them, or another folder")
    for name in present:
        try:
            (out / name).unlink()
        except OSError as exc:
            raise InputError(f"--out {path}: cannot remove {name}: {exc.strerror or exc}") from None
    return out


def write_artefacts(out: Path, scenario: Scenario, result: RunResult,
                    report: dict[str, Any], observer: _FinalFrameObserver) -> None:
    """Write every ``--out`` file, each atomically; ``summary.json`` last, naming them all.

    The run id is a digest of the report (the same inputs and result give the
    same id); the trace's end line carries it too.
    """
    from crs_py.plot import plot_run
    from crs_py.tracefile import atomic_path, write_trace
    from crs_sim.render import save_gif, save_png

    run_id = hashlib.sha256(json.dumps(report, sort_keys=True).encode()).hexdigest()[:16]
    written = ["trace.jsonl"]
    write_trace(out / "trace.jsonl", result.trace, run_id=run_id)
    with atomic_path(out / "scenario.toml") as tmp:
        tmp.write_text(scenario.to_toml(), encoding="utf-8")
    written.append("scenario.toml")
    if result.trace:
        with atomic_path(out / "plot.png") as tmp:
            plot_run(result, tmp, force_limit_n=scenario.force_limit_n, meta=report)
        written.append("plot.png")
    final = observer.final_frame(FINAL_SIZE)
    if final is not None:
        with atomic_path(out / "final.png") as tmp:
            save_png(final, tmp)
        written.append("final.png")
        observer.finish(_shrink(final, GIF_SIZE))
    frames = observer.recorder.frames
    if frames:
        with atomic_path(out / "run.gif") as tmp:
            save_gif(frames, tmp, observer.recorder.frame_ms(scenario.control_hz))
        written.append("run.gif")
    summary = {**report, "run_id": run_id, "artefacts": written + ["summary.json"]}
    with atomic_path(out / "summary.json") as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")


def _shrink(rgb: Any, size: tuple[int, int]) -> Any:
    """An RGB picture resized to ``size`` (width, height)."""
    import numpy as np
    from PIL import Image

    return np.asarray(Image.fromarray(rgb, mode="RGB").resize(size, Image.Resampling.LANCZOS))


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
