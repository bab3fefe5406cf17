"""What the live status of ``crs run`` costs per control tick.

Two measurements, both within this one run:

1. Per tick: the ticks of a real peg_in_hole run (traced once) are fed to a
   :class:`crs_py.live.LiveView` again, in plain-line mode and in screen mode
   (``rich``, to a memory stream), with the wall clock as it is; printed in
   microseconds per tick beside the run's own wall time per tick.
2. Whole runs: peg_in_hole run with no observer, with the plain view and
   with the screen view (interleaved, ``--rounds`` each); printed as wall
   seconds and the ratio to the run without an observer.

Usage::

    .venv/bin/python benchmarks/live_view.py [--rounds 2]
"""

from __future__ import annotations

import argparse
import io
import time
from typing import Any

from crs_py.live import REFRESH_HZ, LiveView
from crs_py.scenario import Scenario
from crs_py.scheduler import run_task
from crs_py.session import Session


def _view(tree: Any, live: bool) -> LiveView:
    view = LiveView("peg_in_hole  bench", None, io.StringIO(), live=live)
    view.set_tree(tree)
    return view


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2, help="runs of each kind (default 2)")
    args = parser.parse_args()
    scenario = Scenario()
    with Session() as session:
        tree = session.reduce("peg_in_hole")
        t0 = time.perf_counter()
        traced = run_task(session, "peg_in_hole", scenario, trace=True)
        run_wall = time.perf_counter() - t0
        ticks = traced.trace
        per_tick_run_us = run_wall / len(ticks) * 1e6
        print(f"peg_in_hole: {len(ticks)} ticks, {run_wall:.2f} s wall traced, "
              f"{per_tick_run_us:.0f} us per tick")
        for live in (False, True):
            view = _view(tree, live)
            t0 = time.perf_counter()
            for tick in ticks:
                view(None, tick)  # type: ignore[arg-type]  # the view never reads the world
            view.close()
            us = (time.perf_counter() - t0) / len(ticks) * 1e6
            print(f"  view {'screen' if live else 'plain ':6}: {us:7.2f} us per tick "
                  f"({us / per_tick_run_us:.2%} of a tick), {view.redraws} redraws")
        view = _view(tree, True)
        view(None, ticks[len(ticks) // 2])  # type: ignore[arg-type]
        t0 = time.perf_counter()
        for _ in range(20):
            view._redraw()
        redraw_ms = (time.perf_counter() - t0) / 20 * 1e3
        view.close()
        print(f"  one screen redraw: {redraw_ms:.2f} ms; at most {REFRESH_HZ:g} per wall second "
              f"= at most {redraw_ms * REFRESH_HZ / 10:.1f}% of wall time")
        walls: dict[str, list[float]] = {"none": [], "plain": [], "screen": []}
        for _ in range(args.rounds):
            for kind in walls:
                observer = None if kind == "none" else _view(tree, kind == "screen")
                t0 = time.perf_counter()
                run_task(session, "peg_in_hole", scenario, trace=False, observer=observer)
                walls[kind].append(time.perf_counter() - t0)
                if observer is not None:
                    observer.close()
        base = min(walls["none"])
        for kind, values in walls.items():
            print(f"  whole run, {kind:6} observer: {min(values):6.2f} s wall (best of "
                  f"{args.rounds}), ratio {min(values) / base:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
