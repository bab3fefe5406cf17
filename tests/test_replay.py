"""Pictures of a run and re-rendering a saved one: ``crs plot``, ``crs replay``, the camera.

A short real run (the scripted controller, 1.5 s simulated) with ``--out``
gives the saved trace the commands read back. The camera and close-up tests
build a real world and pose the arm by inverse kinematics.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import pytest
from PIL import Image

from crs_py.frames import inverse, translation
from crs_py.plot import figure_run, stack_rows
from crs_py.replay import load_run
from crs_py.scenario import Scenario
from crs_py.trace import Step
from tests.helpers import crs


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("saved") / "run"
    proc = crs("run", "peg_in_hole", "--controller", "scripted", "--time-limit", "1.5",
               "--seed", "3", "--out", str(out), "--quiet")
    assert proc.returncode in (0, 1), proc.stderr
    assert " s wall] " not in proc.stderr + proc.stdout  # --quiet: no progress lines
    assert "peg_in_hole (scripted controller)" in proc.stdout
    return out


def test_plot_and_replay_from_a_saved_trace(saved: Path, tmp_path: Path) -> None:
    plot = tmp_path / "again.png"
    proc = crs("plot", str(saved / "trace.jsonl"), "-o", str(plot))
    assert proc.returncode == 0, proc.stderr
    with Image.open(plot) as im:
        assert im.format == "PNG" and im.size[0] >= 700
    gif = tmp_path / "again.gif"
    proc = crs("replay", str(saved), "-o", str(gif), "--frames", "6", "--size", "240x180")
    assert proc.returncode == 0, proc.stderr
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.size == (240, 180)
        assert 2 <= im.n_frames <= 7
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    # the overlay: a dark box with light text at the top left
    corner = last[:12, :40].reshape(-1, 3)
    assert (corner.max(axis=1) < 60).mean() > 0.5 and corner.max() > 150


def test_incomplete_trace_and_missing_scenario_are_bad_input(saved: Path, tmp_path: Path) -> None:
    lines = (saved / "trace.jsonl").read_text(encoding="utf-8").splitlines()
    broken = tmp_path / "broken" / "trace.jsonl"
    broken.parent.mkdir()
    broken.write_text("\n".join(lines[:-2]) + "\n" + lines[-2][: len(lines[-2]) // 2],
                      encoding="utf-8")  # cut mid-line, as an interrupted run leaves it
    proc = crs("plot", str(broken))
    assert proc.returncode == 2
    assert str(broken) in proc.stderr and "Traceback" not in proc.stderr
    assert "incomplete" in proc.stderr or "not a trace tick" in proc.stderr
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "trace.jsonl").write_text((saved / "trace.jsonl").read_text(encoding="utf-8"),
                                       encoding="utf-8")
    proc = crs("replay", str(alone / "trace.jsonl"))
    assert proc.returncode == 2 and "--scenario" in proc.stderr and "Traceback" not in proc.stderr


def test_plot_title_and_step_labels_do_not_overlap(saved: Path) -> None:
    import matplotlib.pyplot as plt

    run = load_run(saved / "trace.jsonl")
    result = run.result()
    # many short steps (a stand-in timeline on the real trace) force stacked labels
    t_end = result.trace[-1].t_s
    edges = [k * 0.01 for k in range(13)] + [t_end / 2, t_end]  # twelve crowded steps
    result.steps = [Step(f"step_{k}(d2)", "[d2-[s,s]]", a, b)
                    for k, (a, b) in enumerate(zip(edges, edges[1:]))]
    meta = {"task": "peg_in_hole", "controller": "crs", "variant": "legacy", "scenario": {"seed": 3}}
    fig = figure_run(result, meta=meta)
    try:
        title = fig._suptitle.get_text()
        assert title.startswith("peg_in_hole \u2014 crs controller, variant legacy, seed 3\n")
        assert ("SUCCESS" in title) or ("FAILED" in title)
        renderer = fig.canvas.get_renderer()
        labels = [t for t in fig.findobj(match=lambda a: getattr(a, "get_gid", lambda: None)()
                                         == "step-label")]
        assert [t.get_text() for t in labels] == [str(k + 1) for k in range(14)]
        boxes = [t.get_window_extent(renderer) for t in labels]
        for a, b in itertools.combinations(boxes, 2):
            assert not a.overlaps(b)
        assert len({round(b.y0) for b in boxes}) > 2  # stacked in rows
        key = "\n".join(t.get_text() for t in fig.axes[-1].texts)
        assert " 1  step_0(d2)  0.00-" in key and "-> [d2-[s,s]]" in key
    finally:
        plt.close(fig)


def test_stack_rows_is_greedy() -> None:
    assert stack_rows([(0, 2), (1, 3), (2.5, 4), (3.5, 5)]) == [0, 1, 0, 1]
    assert stack_rows([(0, 1), (2, 3)]) == [0, 0]


def _pixel(view: list[float], proj: list[float], p_W: np.ndarray, size: tuple[int, int]) -> Any:
    V = np.asarray(view).reshape(4, 4).T
    P = np.asarray(proj).reshape(4, 4).T
    clip = P @ V @ np.append(p_W, 1.0)
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * size[0], (1 - ndc[1]) / 2 * size[1]


def test_camera_frames_shaft_and_hole_and_close_up_shows_depth() -> None:
    from crs_sim.pybullet_robot import ArmKinematics
    from crs_sim.render import CLOSE_UP, Camera, render_final
    from crs_py.kb import part_facts
    from crs_sim.world import ARM_JOINTS, World

    size = (480, 360)
    world = World(Scenario(), kb=part_facts(Scenario()))
    try:
        view, proj = Camera().matrices(world.X_WT, size)
        start = world.X_WT @ translation(world.start_p_TTool_T)
        mouth = world.X_WT @ translation((0.0, 0.0, 0.0))
        bottom = world.X_WT @ translation((0.0, 0.0, -world.spec.hole_depth_m))
        points = [_pixel(view, proj, X[:3, 3], size) for X in (start, mouth, bottom)]
        for u, v in points:
            assert 0 <= u < size[0] and 0 <= v < size[1]
        depth_px = points[2][1] - points[1][1]
        assert depth_px > 60  # 15 mm of insertion moves the shaft by 60+ pixels
        # the arm at 12 mm deep: the close-up inset shows the shaft inside the hole
        kin = ArmKinematics()
        X = world.X_WT_true @ translation((0.0, 0.0, -0.012))
        q = kin.solve(inverse(world.X_WB) @ X @ inverse(world.X_FlangeTool), world.q_start)
        kin.close()
        for j, qj in zip(ARM_JOINTS, q):
            p.resetJointState(world.arm, j, qj, physicsClientId=world.client)
        picture = render_final(world, (400, 300))
        inset = picture[300 - 112 - 6:300 - 6, 400 - 150 - 6:400 - 6].reshape(-1, 3).astype(int)
        brown = (inset[:, 0] > 90) & (inset[:, 0] - inset[:, 2] > 50)  # the shaft's colour
        assert brown.mean() > 0.1
        vi, pi = CLOSE_UP.matrices(world.X_WT, (150, 112))
        u, v = _pixel(vi, pi, bottom[:3, 3], (150, 112))
        assert 0 <= u < 150 and 0 <= v < 112  # the hole bottom is in the close-up
    finally:
        world.close()
