"""The tick's plain-float maths (issue 12) against the numpy formulas they replace.

The Sensor's wrench transform, the simulated robot's tool pose and wrench
model are written out in plain floats on the tick path; these tests compare
them with the numpy chain of the general functions (``crs_py.frames``) on
seeded random poses, including a sensor frame turned against the tool (the
path the simulated cell does not take). ``benchmarks/trace_digest.py``'s
tolerance comparison is checked on made-up run folders.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from crs_py.frames import TaskFrames, make_pose, rotate_wrench, rpy_to_matrix, shift_wrench
from crs_py.rig import Cell
from crs_py.scenario import Scenario
from crs_py.sensor import Sensor
from tests.test_sensor import FakeLibrary

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import trace_digest  # noqa: E402


def _numpy_wrench_T(sensor: Sensor, lib: FakeLibrary, w: np.ndarray, X_BTool: np.ndarray,
                    X_TTool: np.ndarray) -> np.ndarray:
    """Gravity compensation, rotation into T and shift to the tool origin, in numpy."""
    X_TS = X_TTool @ lib.X_ToolS
    w_S = w - sensor.gravity_wrench_S(X_BTool)
    return shift_wrench(rotate_wrench(X_TS[:3, :3], w_S), X_TTool[:3, 3] - X_TS[:3, 3])


@pytest.mark.parametrize("turned", [False, True])
def test_sensor_float_wrench_is_the_numpy_chain(turned: bool) -> None:
    rng = np.random.default_rng(7)
    lib = FakeLibrary(np.eye(4))
    if turned:  # S's axes turned against the tool's: the general path
        lib._X_ToolS = make_pose((0.01, -0.02, 0.04), rpy_to_matrix(0.3, -0.2, 1.1))
    frames = TaskFrames(np.eye(4), make_pose((0.25, 0.0, 0.1), rpy_to_matrix(0.0, 0.7, 0.2)))
    sensor = Sensor(lib, frames)
    assert sensor._S_aligned is not turned
    for _ in range(20):
        X_BTool = make_pose(rng.uniform(-0.5, 0.5, 3), rpy_to_matrix(*rng.uniform(-3.0, 3.0, 3)))
        X_TTool = frames.tool_in_T(X_BTool)
        w = rng.normal(0.0, 5.0, 6)
        got = sensor._wrench_T(w.tolist(), X_BTool[:3].ravel().tolist(), X_TTool[:3].ravel().tolist())
        want = _numpy_wrench_T(sensor, lib, w, X_BTool, X_TTool)
        assert np.allclose(got, want, rtol=0.0, atol=1e-12)


def test_frames_update_rows_is_the_numpy_product() -> None:
    rng = np.random.default_rng(5)
    frames = TaskFrames(make_pose((0.4, 0.1, 0.0), rpy_to_matrix(0.0, 0.0, 3.0)),
                        make_pose((0.0, 0.05, 0.16), rpy_to_matrix(0.2, -0.6, 0.4)))
    for _ in range(20):
        X_BTool = make_pose(rng.uniform(-0.5, 0.5, 3), rpy_to_matrix(*rng.uniform(-3.0, 3.0, 3)))
        got = frames.update_rows(X_BTool[:3].ravel().tolist())
        assert np.allclose(np.array(got).reshape(3, 4), frames.tool_in_T(X_BTool)[:3], rtol=0.0, atol=1e-15)
        assert np.array_equal(frames.X_BTool, X_BTool)  # the array, made when asked for
        assert np.allclose(frames.X_TTool, frames.tool_in_T(X_BTool), rtol=0.0, atol=0.0)


def test_simulated_pose_and_wrench_are_the_numpy_products() -> None:
    cell = Cell(Scenario(seed=2))
    try:
        lib = cell.library
        for _ in range(3):
            lib.advance()
        X_WF = lib.world.flange_pose_W()
        X_BTool = lib._X_BW @ X_WF @ lib.world.X_FlangeTool
        X_BTool[:3, 3] += lib._pose_noise_m * np.array(lib._pose_eps)
        assert np.allclose(lib.read_tool_pose(), X_BTool, rtol=0.0, atol=1e-15)
        # The wrench model's frames: S and the shaft's centre of mass from the flange pose.
        X_WS = X_WF @ lib._X_FlangeS
        p_WCom = (X_WF @ lib._p_FCom_h)[:3]
        f_W = np.array(lib._w_sum[:3]) / lib._n
        tau_W = np.array(lib._w_sum[3:]) / lib._n
        g = np.array(lib._g_W)
        tau_S = tau_W - np.cross(X_WS[:3, 3], f_W) + np.cross(p_WCom - X_WS[:3, 3], g)
        want = np.concatenate([X_WS[:3, :3].T @ (f_W + g), X_WS[:3, :3].T @ tau_S])
        assert np.allclose(lib._true_wrench(), want, rtol=0.0, atol=1e-12)
        # The per-tick read is the two readings, as floats.
        rows, w = lib.read_tick()
        assert rows == lib.read_tool_pose()[:3].ravel().tolist()
        wrench = lib.read_wrench()
        assert wrench is not None and w == wrench.tolist()
    finally:
        cell.close()


def _run_folder(root: Path, name: str, ends: list[list[float]], reason: str = "inserted") -> Path:
    """A made-up run: one tick a position in ``ends``, and its summary."""
    folder = root / name
    folder.mkdir()
    lines = [json.dumps({"t_s": 0.004 * (i + 1), "p_TTool_T": p, "process": "push_to(d2)"})
             for i, p in enumerate(ends)]
    (folder / "trace.jsonl").write_text("\n".join(lines + [json.dumps({"end": {"ticks": len(ends)}})]) + "\n")
    (folder / "summary.json").write_text(json.dumps({
        "success": reason == "inserted", "reason": {"kind": reason, "text": reason},
        "sim_time_s": 0.004 * len(ends), "peak_force_n": 7.0, "peak_true_force_n": 7.0}))
    return folder


def test_tolerance_compare_passes_last_bits_and_fails_a_far_end_or_another_reason(tmp_path: Path) -> None:
    base = _run_folder(tmp_path, "a", [[0.0, 0.0, 0.01], [0.0, 0.0, 0.0]])
    near = _run_folder(tmp_path, "b", [[0.0, 0.0, 0.01 + 1e-12], [0.0, 2e-5, 0.0]])
    far = _run_folder(tmp_path, "c", [[0.0, 0.0, 0.01], [0.0, 6e-5, 0.0]])
    other = _run_folder(tmp_path, "d", [[0.0, 0.0, 0.01], [0.0, 0.0, 0.0]], reason="time_limit")
    ok = trace_digest.tolerance_compare(base, near, 0.05)
    assert ok["passes"] and ok["same_processes"] and ok["matched_ticks"] == 2
    assert ok["end_dp_mm"] == pytest.approx(0.02)
    assert ok["max_dp_mm"] == pytest.approx(0.02)
    assert not trace_digest.tolerance_compare(base, far, 0.05)["passes"]
    bad = trace_digest.tolerance_compare(base, other, 0.05)
    assert not bad["passes"] and not bad["same_reason"] and not bad["same_success"]


def test_a_replaced_reading_or_command_is_honoured_by_the_fast_paths() -> None:
    """A subclass of the simulated robot library that replaces ``read_wrench`` or
    ``move_tool`` sees the per-tick calls (``read_tick``, ``move_tool_rows``) go
    through its methods."""
    from crs_sim.pybullet_robot import PyBulletRobot

    calls: list[str] = []

    class Faulty(PyBulletRobot):
        def read_wrench(self) -> np.ndarray | None:
            calls.append("read_wrench")
            return None  # a dropout every tick

        def move_tool(self, X_BTool: np.ndarray) -> None:
            calls.append("move_tool")
            super().move_tool(X_BTool)

    cell = Cell(Scenario(seed=2))
    try:
        lib = Faulty(cell.world)
        try:
            rows, w = lib.read_tick()
            assert w is None and calls == ["read_wrench"]
            assert rows == lib.read_tool_pose()[:3].ravel().tolist()
            lib.move_tool_rows(rows)
            assert calls == ["read_wrench", "move_tool"]
        finally:
            lib.close()
    finally:
        cell.close()
