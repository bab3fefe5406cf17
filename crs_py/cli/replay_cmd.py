"""``crs plot TRACE`` and ``crs replay TRACE``: re-render a saved run.

Usage::

    crs plot TRACE.jsonl [-o PLOT.png] [--scenario FILE]
    crs replay TRACE.jsonl [-o REPLAY.gif] [--frames N] [--size WxH] [--scenario FILE]

TRACE is the ``trace.jsonl`` of ``crs run --out DIR`` (or DIR itself); the
``summary.json`` and ``scenario.toml`` beside it give the title and the
world. ``plot`` draws the position/force/state plot again (default
``plot.png`` beside the trace); ``replay`` rebuilds the world from the
scenario and renders the arm where the trace measured the tool, as an
animated GIF with the time and stage on every frame (default ``replay.gif``
beside the trace). An incomplete or unreadable trace is bad input (exit 2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from crs_py.errors import InputError


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs plot`` and ``crs replay``."""
    plot = sub.add_parser("plot", help="plot a saved run again from its trace.jsonl",
                          description="Draw the position/force/state plot of a saved run "
                                      "(crs run --out DIR) from its trace.jsonl.")
    _common(plot)
    plot.add_argument("-o", "--output", type=Path, default=None,
                      help="PNG file to write (default plot.png beside the trace)")
    plot.set_defaults(func=run_plot)

    replay = sub.add_parser("replay", help="replay a saved run as an animation",
                            description="Rebuild the world of a saved run (crs run --out DIR) "
                                        "and render the arm where its trace measured the tool, "
                                        "as an animated GIF with time and stage on each frame.")
    _common(replay)
    replay.add_argument("-o", "--output", type=Path, default=None,
                        help="GIF file to write (default replay.gif beside the trace)")
    replay.add_argument("--frames", type=int, default=80, metavar="N",
                        help="most frames (default 80)")
    replay.add_argument("--size", default="480x360", metavar="WxH",
                        help="frame size in pixels (default 480x360)")
    replay.set_defaults(func=run_replay)


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("trace", metavar="TRACE", type=Path,
                        help="trace.jsonl of crs run --out DIR (or DIR)")
    parser.add_argument("--scenario", metavar="FILE", default=None,
                        help="the run's scenario (default scenario.toml beside the trace)")


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--size {text!r}: expected WIDTHxHEIGHT, e.g. 480x360") from None
    if not (16 <= w <= 4000 and 16 <= h <= 4000):
        raise InputError(f"--size {text!r}: width and height must be 16..4000 pixels")
    return w, h


def _default_out(trace: Path, name: str) -> Path:
    folder = trace if trace.is_dir() else trace.parent
    return folder / name


def run_plot(args: argparse.Namespace) -> int:
    """``crs plot``: write the plot; exit 0."""
    from crs_py.replay import load_run, plot_saved

    run = load_run(args.trace, args.scenario)
    out = args.output or _default_out(args.trace, "plot.png")
    plot_saved(run, out)
    print(f"wrote {out}", file=sys.stderr)
    return 0


def run_replay(args: argparse.Namespace) -> int:
    """``crs replay``: write the animation; exit 0."""
    from crs_py.replay import load_run, replay_gif

    size = _size(args.size)
    run = load_run(args.trace, args.scenario)
    out = args.output or _default_out(args.trace, "replay.gif")
    count = replay_gif(run, out, max_frames=args.frames, size=size)
    print(f"wrote {out} ({count} frames)", file=sys.stderr)
    return 0
