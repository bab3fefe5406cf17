"""A saved run read back from its ``--out`` folder, re-plotted and replayed.

``crs run TASK --out DIR`` writes ``trace.jsonl`` (one record per control
tick) beside ``summary.json`` (what ran and how it ended) and
``scenario.toml`` (every parameter, the seed included). :func:`load_run`
reads them back into a :class:`SavedRun`; :func:`plot_saved` draws the plot
again; :func:`replay_frames` rebuilds the world from the scenario (the same
seed gives the same part poses) and, for every few ticks, puts the arm where
the trace measured the tool (inverse kinematics to the recorded tool
position in the task frame T, the tool's axes those of T) and renders it, as
the live run's GIF does (cut away, with the time, stage and states).

The trace is read through :func:`crs_py.tracefile.read_trace`, which refuses
a file that is not a whole trace.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crs_py.errors import InputError
from crs_py.outcome import Outcome
from crs_py.scenario import Scenario
from crs_py.trace import RunResult, Step, TickRecord


@dataclass
class SavedRun:
    """A run read back from its files.

    Attributes:
        trace_path: The ``trace.jsonl`` read.
        ticks: Its tick records, in time order.
        summary: The ``summary.json`` beside it (empty when there is none).
        scenario: The run's scenario (``scenario.toml`` beside the trace,
            or the file given), None when neither exists.
    """

    trace_path: Path
    ticks: list[TickRecord]
    summary: dict[str, Any] = field(default_factory=dict)
    scenario: Scenario | None = None

    def result(self) -> RunResult:
        """The run as a :class:`RunResult` (the summary's figures, else from the trace)."""
        s = self.summary
        steps = [Step(str(x.get("process", "")), _outcome(x.get("final", "")),
                      float(x.get("t_start_s", 0.0)), float(x.get("t_end_s", 0.0)))
                 for x in s.get("steps", []) if isinstance(x, Mapping)]
        peak = max((sum(f * f for f in t.F_Tool_T[:3]) ** 0.5 for t in self.ticks), default=0.0)
        return RunResult(
            success=bool(s.get("success", False)),
            reason=_outcome(s.get("reason", "unknown (no summary.json)")),
            sim_time_s=float(s.get("sim_time_s", self.ticks[-1].t_s if self.ticks else 0.0)),
            peak_force_n=float(s.get("peak_force_n", peak)),
            insertion_depth_mm=float(s.get("insertion_depth_mm", float("nan"))),
            steps=steps,
            trace=self.ticks,
        )


def load_run(trace_path: str | Path, scenario_path: str | Path | None = None) -> SavedRun:
    """Read a saved trace and the summary and scenario beside it.

    Args:
        trace_path: A ``trace.jsonl`` written by ``crs run --out``.
        scenario_path: The scenario file to use instead of the
            ``scenario.toml`` beside the trace.

    Raises:
        InputError: the trace is missing, incomplete or not a trace; the
            summary or scenario beside it is unreadable (the message names
            the file).
    """
    from crs_py.tracefile import read_trace

    path = Path(trace_path)
    if path.is_dir():
        path = path / "trace.jsonl"
    if not path.is_file():
        raise InputError(f"{path}: no such trace file")
    ticks = list(read_trace(path))
    if not ticks:
        raise InputError(f"{path}: the trace holds no ticks")
    summary: dict[str, Any] = {}
    summary_path = path.with_name("summary.json")
    if summary_path.is_file():
        try:
            loaded = json.loads(summary_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InputError(f"{summary_path}: not a run summary: {exc}") from None
        if isinstance(loaded, dict):
            summary = loaded
    scenario = None
    chosen = Path(scenario_path) if scenario_path is not None else path.with_name("scenario.toml")
    if scenario_path is not None or chosen.is_file():
        scenario = Scenario.from_file(chosen)
    return SavedRun(path, ticks, summary, scenario)


def plot_saved(run: SavedRun, out: str | Path) -> None:
    """Draw the plot of a saved run to ``out`` (PNG), titled from its summary.

    Raises:
        InputError: the file cannot be written.
    """
    from crs_py.plot import plot_run

    limit = run.scenario.force_limit_n if run.scenario is not None else None
    plot_run(run.result(), out, force_limit_n=limit, meta=run.summary)


def replay_frames(run: SavedRun, *, max_frames: int = 80,
                  size: tuple[int, int] = (480, 360)) -> tuple[list[Any], int]:
    """Render the saved run again: at most ``max_frames`` evenly spaced frames.

    Returns:
        The RGB frames (the last tick's last) and the ticks between frames.

    Raises:
        InputError: the run has no scenario (none beside the trace, none given).
        UnreachablePoseError: a recorded tool position has no arm pose.
    """
    import pybullet as p

    from crs_py.frames import inverse, translation
    from crs_py.kb import part_facts
    from crs_sim.pybullet_robot import ArmKinematics
    from crs_sim.render import Camera, annotate, cutaway_world, frame_lines, render_rgb
    from crs_sim.world import ARM_JOINTS, World

    if run.scenario is None:
        raise InputError(f"{run.trace_path}: no scenario.toml beside the trace; "
                         "give the run's scenario with --scenario FILE")
    if max_frames < 2:
        raise InputError(f"--frames must be at least 2, got {max_frames}")
    every = max(1, -(-len(run.ticks) // max_frames))
    chosen = run.ticks[::every]
    if chosen[-1] is not run.ticks[-1]:
        chosen = chosen[:-1] + [run.ticks[-1]] if len(chosen) >= max_frames else chosen + [run.ticks[-1]]
    world = World(run.scenario, gui=False, kb=part_facts(run.scenario))
    kin = ArmKinematics()
    camera = Camera()
    frames = []
    try:
        cutaway_world(world)
        X_BW = inverse(world.X_WB)
        X_ToolFlange = inverse(world.X_FlangeTool)
        q = list(world.q_start)
        for tick in chosen:
            X_WTool = world.X_WT @ translation(tuple(float(v) for v in tick.p_TTool_T))
            q = kin.solve(X_BW @ X_WTool @ X_ToolFlange, q)
            for joint, qj in zip(ARM_JOINTS, q):
                p.resetJointState(world.arm, joint, qj, physicsClientId=world.client)
            rgb = render_rgb(world.client, world.X_WT, size, camera)
            frames.append(annotate(rgb, ["replay  " + frame_lines(tick)[0], *frame_lines(tick)[1:]]))
    finally:
        kin.close()
        world.close()
    return frames, every


def replay_gif(run: SavedRun, out: str | Path, *, max_frames: int = 80,
               size: tuple[int, int] = (480, 360)) -> int:
    """Write the replay of a saved run as a GIF at ``out``; returns the frame count.

    Raises:
        InputError: no scenario, or the file cannot be written.
    """
    from crs_sim.render import save_gif

    frames, every = replay_frames(run, max_frames=max_frames, size=size)
    scenario = run.scenario
    hz = scenario.control_hz if scenario is not None else 250.0
    frame_ms = max(40, min(200, int(round(1000.0 * every / hz))))
    save_gif(frames, out, frame_ms)
    return len(frames)


def _outcome(value: Any) -> Outcome:
    """An outcome from summary.json: its JSON object (:meth:`Outcome.from_dict`), or a
    plain string of an older file, kept as its text (:meth:`Outcome.word`, never parsed)."""
    if isinstance(value, Mapping):
        return Outcome.from_dict(value)
    return Outcome.word(str(value))
