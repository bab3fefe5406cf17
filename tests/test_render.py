"""Pictures from PyBullet's software renderer, the GIF recorder, the run plot, the trace file.

These use a real PyBullet DIRECT client with a small scene built here (a
plane and a box with a marker), not the project's world, so that they test the
rendering logic alone; the full-run artefacts are tested in test_cli_run.py.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Iterator

import numpy as np
import pybullet as p
import pybullet_data
import pytest
from PIL import Image

from crs_py.errors import InputError
from crs_py.plot import plot_run, steps_from_trace
from crs_py.trace import RunResult, Step, TickRecord
from crs_py.tracefile import read_trace, tick_to_dict, write_trace
from crs_sim.render import Camera, FrameRecorder, pose_to_pq, render_rgb, save_gif, save_png


class _Scene:
    """A plane and a red box at the task frame origin (stands in for the world)."""

    def __init__(self, client: int, X_WT: object) -> None:
        self.client = client
        self.X_WT = X_WT


@pytest.fixture()
def scene() -> Iterator[_Scene]:
    client = p.connect(p.DIRECT)
    p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    p.loadURDF("plane.urdf", physicsClientId=client)
    half = [0.02, 0.02, 0.01]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[1, 0, 0, 1],
                              physicsClientId=client)
    body = p.createMultiBody(0.1, col, vis, [0.5, 0.2, 0.01], physicsClientId=client)
    yield _Scene(client, ([0.5, 0.2, 0.02], [0.0, 0.0, 0.0, 1.0]))
    del body
    p.disconnect(physicsClientId=client)


def _red_fraction(rgb: np.ndarray) -> float:
    r, g, b = (rgb[:, :, i].astype(int) for i in range(3))
    return float(np.mean((r > 150) & (g < 80) & (b < 80)))


def test_camera_aims_at_task_frame_origin(scene: _Scene) -> None:
    rgb = render_rgb(scene.client, scene.X_WT, (160, 120))
    assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
    h, w = rgb.shape[:2]
    centre = rgb[h // 4: 3 * h // 4, w // 4: 3 * w // 4]
    assert _red_fraction(centre) > 0.05  # the box at T's origin is in the middle
    # Aimed elsewhere (T far from the box) the box is out of the picture.
    away = render_rgb(scene.client, ([3.0, 3.0, 0.02], [0, 0, 0, 1]), (160, 120))
    assert _red_fraction(away) == 0.0


def test_camera_follows_task_frame_rotation(scene: _Scene) -> None:
    """Rotating T about its z axis moves the eye around the hole: still centred."""
    q = p.getQuaternionFromEuler([0.0, 0.0, math.pi / 2])
    rgb = render_rgb(scene.client, ([0.5, 0.2, 0.02], q), (160, 120))
    h, w = rgb.shape[:2]
    assert _red_fraction(rgb[h // 4: 3 * h // 4, w // 4: 3 * w // 4]) > 0.05
    eye = np.asarray(Camera().p_TEye_T)
    view_a, _ = Camera().matrices(([0, 0, 0], [0, 0, 0, 1]), (4, 3))
    view_b, _ = Camera().matrices(([0, 0, 0], q), (4, 3))
    assert not np.allclose(view_a, view_b)
    assert np.linalg.norm(eye) > 0.1


def test_pose_forms() -> None:
    X = np.eye(4)
    X[:3, :3] = np.asarray(p.getMatrixFromQuaternion([0, 0, math.sin(0.3), math.cos(0.3)])).reshape(3, 3)
    X[:3, 3] = [1.0, 2.0, 3.0]
    pos, quat = pose_to_pq(X)
    assert np.allclose(pos, [1, 2, 3])
    assert np.allclose(np.abs(quat), [0, 0, math.sin(0.3), math.cos(0.3)])
    pos2, quat2 = pose_to_pq(([1, 2, 3], [0, 0, 0, 1]))
    assert np.allclose(quat2, [0, 0, 0, 1])
    from crs_py.errors import SimError
    with pytest.raises(SimError):
        pose_to_pq("nonsense")


def test_recorder_decimates_to_max_frames(scene: _Scene) -> None:
    rec = FrameRecorder(every=1, max_frames=8, size=(64, 48))
    for _ in range(40):
        rec(scene, None)
    assert 4 <= len(rec.frames) <= 8
    assert rec.every in (8, 16)
    # Frames evenly spaced: ticks 0, every, 2*every, ... up to 39.
    assert len(rec.frames) == 39 // rec.every + 1
    with pytest.raises(InputError):
        FrameRecorder(every=0)


def test_png_and_gif_files(scene: _Scene, tmp_path: Path) -> None:
    rec = FrameRecorder(every=1, max_frames=10, size=(80, 60))
    for i in range(5):
        p.resetBasePositionAndOrientation(
            1, [0.5 + 0.01 * i, 0.2, 0.01], [0, 0, 0, 1], physicsClientId=scene.client)
        rec(scene, None)
    save_png(rec.frames[-1], tmp_path / "f.png")
    save_gif(rec.frames, tmp_path / "a.gif", rec.frame_ms(250.0))
    with Image.open(tmp_path / "f.png") as im:
        assert im.format == "PNG" and im.size == (80, 60)
    with Image.open(tmp_path / "a.gif") as im:
        assert im.format == "GIF" and im.size == (80, 60)
        assert im.n_frames == 5
    with pytest.raises(InputError):
        save_gif([], tmp_path / "empty.gif", 40)
    assert rec.frame_ms(250.0) == 40 and FrameRecorder(every=100).frame_ms(250.0) == 200


def _fake_result(n: int = 50) -> RunResult:
    """A made-up run (not simulated) to test the plot and trace files alone."""
    trace = []
    for i in range(n):
        t = (i + 1) * 0.004
        phase = "approach" if i < n // 2 else "touch"
        trace.append(TickRecord(
            t_s=t, p_TTool_T=(0.002 - 1e-5 * i, 0.0, 0.01 - 2e-4 * i),
            F_Tool_T=(0.0, 0.0, 0.3 * max(0, i - n // 2), 0.0, 0.0, float("nan") if i == 3 else 0.0),
            qualitative={"d2/force": "less"}, commands={"d2": {"mode": "position", "output": "down", "speed": 0.01}},
            process=phase, states={"d2": "[l,m]"}))
    return RunResult(True, "inserted", n * 0.004, 7.5, 14.9,
                     steps=[], trace=trace)


def test_trace_round_trip(tmp_path: Path) -> None:
    result = _fake_result()
    path = tmp_path / "trace.jsonl"
    assert write_trace(path, result.trace, run_id="r1") == len(result.trace)
    lines = path.read_text().splitlines()
    assert len(lines) == len(result.trace) + 1
    assert json.loads(lines[-1]) == {"end": {"ticks": len(result.trace), "run_id": "r1"}}
    first = json.loads(lines[0])
    assert set(first) == {"t_s", "p_TTool_T", "F_Tool_T", "commands", "qualitative",
                          "process", "states"}
    back = list(read_trace(path))
    assert back[10].p_TTool_T == pytest.approx(result.trace[10].p_TTool_T)
    assert back[10].commands == result.trace[10].commands
    assert math.isnan(back[3].F_Tool_T[5])  # a missing reading survives as NaN
    assert tick_to_dict(back[10]) == tick_to_dict(result.trace[10])
    (tmp_path / "bad.jsonl").write_text(lines[0] + "\n{\"t_s\": 1}\n")
    with pytest.raises(InputError, match="bad.jsonl:2"):
        list(read_trace(tmp_path / "bad.jsonl"))
    # A trace cut short (no end line) is refused, however cleanly its lines parse.
    (tmp_path / "cut.jsonl").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(InputError, match="incomplete trace"):
        list(read_trace(tmp_path / "cut.jsonl"))


def test_plot_png(tmp_path: Path) -> None:
    result = _fake_result()
    steps = steps_from_trace(result.trace)
    assert [s.process for s in steps] == ["approach", "touch"]
    assert steps[0].t_end_s == pytest.approx(25 * 0.004)
    result.steps = [Step("approach_to(d2)", "[l,s]", 0.0, 0.1), Step("touch_to(d2)", "[s,s]", 0.1, 0.2)]
    plot_run(result, tmp_path / "plot.png", force_limit_n=40.0)
    with Image.open(tmp_path / "plot.png") as im:
        assert im.format == "PNG" and im.size[0] >= 400
    with pytest.raises(InputError, match="without a trace"):
        plot_run(RunResult(False, "timeout", 1.0, 0.0, 0.0), tmp_path / "x.png")


def test_snapshot_restore_redraws_the_same_picture(tmp_path: Path) -> None:
    """A snapshot restored into a rebuilt scene renders the same as the original."""
    from crs_sim.render import restore, snapshot

    def build() -> tuple[int, int]:
        client = p.connect(p.DIRECT)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        p.loadURDF("plane.urdf", physicsClientId=client)
        arm = p.loadURDF("xarm/xarm6_robot.urdf", [0.3, 0.0, 0.0], useFixedBase=True,
                         physicsClientId=client)
        return client, arm

    X_WT = ([0.0, 0.0, 0.1], [0.0, 0.0, 0.0, 1.0])
    a, arm_a = build()
    try:
        for j in range(p.getNumJoints(arm_a, physicsClientId=a)):
            p.resetJointState(arm_a, j, 0.3 * j, physicsClientId=a)
        snap = snapshot(a)
        original = render_rgb(a, X_WT, (96, 72), Camera(p_TEye_T=(0.6, -0.6, 0.5)))
    finally:
        p.disconnect(physicsClientId=a)
    b, _ = build()
    try:
        untouched = render_rgb(b, X_WT, (96, 72), Camera(p_TEye_T=(0.6, -0.6, 0.5)))
        restore(b, snap)
        redrawn = render_rgb(b, X_WT, (96, 72), Camera(p_TEye_T=(0.6, -0.6, 0.5)))
        assert np.array_equal(redrawn, original)
        assert not np.array_equal(untouched, original)
        from crs_py.errors import SimError
        p.loadURDF("plane.urdf", [5, 5, 0], physicsClientId=b)
        with pytest.raises(SimError, match="bodies"):
            restore(b, snap)
    finally:
        p.disconnect(physicsClientId=b)


def test_a_world_without_visual_meshes_refuses_pictures() -> None:
    """``visuals=False`` skips the arm's meshes; a picture of it would miss the arm, so
    rendering it raises instead of drawing one."""
    from crs_py.errors import SimError
    from crs_py.kb import part_facts
    from crs_py.scenario import Scenario
    from crs_sim.render import render_final
    from crs_sim.world import World

    scenario = Scenario(seed=4)
    bare = World(scenario, kb=part_facts(scenario), visuals=False)
    try:
        assert bare.visuals is False
        with pytest.raises(SimError, match="visuals=False"):
            render_final(bare, (64, 48))
        with pytest.raises(SimError, match="visuals=False"):
            FrameRecorder(every=1, max_frames=4, size=(64, 48))(bare)
        # The arm has none of its visual meshes (PyBullet may show the collision
        # meshes instead), and the same joints.
        files = [d[4] for d in p.getVisualShapeData(bare.arm, physicsClientId=bare.client)]
        assert not any(b"/visual/" in f for f in files)
        n_bare = p.getNumJoints(bare.arm, physicsClientId=bare.client)
    finally:
        bare.close()
    full = World(scenario, kb=part_facts(scenario))
    try:
        assert full.visuals is True
        files = [d[4] for d in p.getVisualShapeData(full.arm, physicsClientId=full.client)]
        assert any(b"/visual/" in f for f in files)
        assert p.getNumJoints(full.arm, physicsClientId=full.client) == n_bare
        assert render_final(full, (64, 48)).shape == (48, 64, 3)
    finally:
        full.close()
