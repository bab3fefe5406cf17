"""The files of a run's ``--out`` folder, written by ``crs run`` and ``Session.run(out=...)``.

``trace.jsonl``, ``scenario.toml``, ``plot.png``, ``final.png``, ``run.gif``
and, last, ``summary.json``, each atomically (see :mod:`crs_py.tracefile`).
:func:`prepare_out` makes (or, with ``force``, empties) the folder;
:func:`artefact_observer` is the run observer that records the GIF frames
and the final state; :func:`write_artefacts` writes the files after the run.
Runtime layer: the command line and the Python API both use it.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from crs_py.errors import InputError
from crs_py.scenario import Scenario
from crs_py.trace import RunResult, TickRecord

#: Most frames in ``run.gif``, most frames per simulated second (each costs a
#: render), and its picture size (width, height), pixels.
GIF_MAX_FRAMES = 80
GIF_MAX_FPS = 6
GIF_SIZE = (480, 360)
#: ``final.png`` picture size (width, height), pixels.
FINAL_SIZE = (800, 600)


def run_report(task: str, controller: str, variant: str | None, result: RunResult,
               scenario: Scenario) -> dict[str, Any]:
    """The JSON report of a run (``--json``, ``summary.json``): task, controller,
    variant, the result's summary and the scenario."""
    return {"task": task, "controller": controller, "variant": variant, **result.summary(),
            "scenario": scenario.to_dict()}


def artefact_observer(scenario: Scenario, time_limit_s: float) -> "FinalFrameObserver":
    """The observer that records what :func:`write_artefacts` needs (GIF frames,
    the final state) during a run of at most ``time_limit_s`` simulated seconds."""
    from crs_sim.render import FrameRecorder

    ticks_in_limit = time_limit_s * scenario.control_hz
    every = max(1, int(ticks_in_limit // (4 * GIF_MAX_FRAMES)),
                int(scenario.control_hz // GIF_MAX_FPS))
    recorder = FrameRecorder(every=every, max_frames=GIF_MAX_FRAMES, size=GIF_SIZE)
    return FinalFrameObserver(recorder, scenario)


class FinalFrameObserver:
    """Feeds the GIF recorder every tick and keeps what the final picture needs.

    The final picture must show the state after the last tick, but the
    controller closes its world when it returns, and the observer cannot know
    which tick is the last. So every tick this records a kinematic snapshot of
    the world (each body's pose and joint positions, a few microseconds); after
    the run it rebuilds the world from the same scenario (same seed, so the
    same part poses) and the run's knowledge-base facts (the same parts, also
    when the run's skill files changed a part parameter), restores the
    snapshot and renders that.

    Attributes:
        renders: True: the run's world needs its visual meshes
            (:func:`crs_py.trace.observer_renders`).
    """

    renders = True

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
                    report: dict[str, Any], observer: FinalFrameObserver) -> None:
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
