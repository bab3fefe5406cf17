"""The Robot process (modes, outputs, compliance, safety) and the PyBullet robot library."""

from __future__ import annotations

import numpy as np
import pytest

from crs_py.errors import ParameterError, SafetyStop, UnreachablePoseError
from crs_py.frames import TaskFrames, make_pose, rpy_to_matrix, translation
from crs_py.interfaces import AxisCommand, SensorReading
from crs_py.robot import Robot
from crs_py.scenario import Scenario
from crs_py.rig import Cell
from tests.test_sensor import FakeLibrary


def _robot() -> tuple[Robot, FakeLibrary]:
    """A Robot over a stand-in library (fakes the backend to test the Robot's own logic)."""
    X_WT = make_pose((0.3, 0.0, 0.1), rpy_to_matrix(0.0, 0.5, 0.0))
    frames = TaskFrames(np.eye(4), X_WT)
    lib = FakeLibrary(X_WT @ translation((0.01, 0.0, 0.005)))
    return Robot(lib, frames, force_limit_n=40.0), lib


def _reading(F: tuple[float, float, float] = (0.0, 0.0, 0.0), valid: bool = True) -> SensorReading:
    return SensorReading(0.0, np.zeros(3), np.array([*F, 0.0, 0.0, 0.0]), valid)


@pytest.mark.parametrize(
    "value,match",
    [
        ({"mode": "torque", "output": "up", "speed": 0.01}, "mode"),
        ({"mode": "position", "output": "left", "speed": 0.01}, "output"),
        ({"mode": "position", "output": "up", "speed": -0.01}, "speed"),
        ({"mode": "force", "output": "up", "speed": 0.01}, "range"),
        ({"mode": "force", "output": "up", "speed": 0.01, "range": (6.0, 4.0)}, "lo > hi"),
        ({"mode": "position", "output": "up", "speed": 0.01, "gain": 3}, "unknown"),
        ({"output": "up"}, "bad command"),
    ],
)
def test_bad_commands_name_the_direction(value: dict, match: str) -> None:
    with pytest.raises(ParameterError, match=match) as info:
        AxisCommand.parse("d2", value)
    assert info.value.key == "d2"


def test_robot_refuses_unknown_direction_fast_speed_and_ranges_past_the_stop() -> None:
    robot, _ = _robot()
    with pytest.raises(ParameterError, match="d1\\|d2\\|d3"):
        robot.command({"z": {"mode": "position", "output": "up", "speed": 0.01}}, _reading())
    with pytest.raises(ParameterError, match="exceeds"):
        robot.command({"d1": {"mode": "position", "output": "up", "speed": 0.5}}, _reading())
    with pytest.raises(ParameterError, match="safety stop"):
        robot.command({"d2": {"mode": "force", "output": "up", "speed": 0.01, "range": (30.0, 38.0)}}, _reading())


def test_position_mode_moves_along_plus_D_for_up() -> None:
    robot, lib = _robot()
    p0 = robot.p_cmd_T.copy()
    st = robot.command(
        {
            "d1": {"mode": "position", "output": "up", "speed": 0.01},
            "d2": {"mode": "position", "output": "down", "speed": 0.005},
            "d3": {"mode": "position", "output": "hold", "speed": 0.01},
        },
        _reading(),
    )
    assert np.allclose(st.v_T, [0.01, 0.0, -0.005])
    assert np.allclose(robot.p_cmd_T - p0, np.array([0.01, 0.0, -0.005]) * lib.dt_s)
    # The library got the pose in B, with the nominal orientation (tool z along T's z).
    X_TTool = np.linalg.inv(robot.frames.X_BT) @ lib.X_BTool
    assert np.allclose(X_TTool[:3, 3], robot.p_cmd_T)
    assert np.allclose(X_TTool[:3, :3], np.eye(3), atol=1e-12)


def test_force_mode_up_moves_toward_the_obstacle_slower_near_the_range() -> None:
    robot, _ = _robot()
    up = AxisCommand("force", "up", 0.01, (4.0, 6.0))
    far = robot.axis_speed(up, 0.0)
    near = robot.axis_speed(up, 3.9)
    assert far < near < 0.0  # along -D, slower near the range
    assert robot.axis_speed(up, 7.0) == 0.0  # never raises past hi + beyond_range_n (1 N)
    down = AxisCommand("force", "down", 0.01, (4.0, 6.0))
    assert robot.axis_speed(down, 9.0) > 0.0 and robot.axis_speed(down, 3.0) == 0.0
    hold = AxisCommand("force", "hold", 0.01, (4.0, 6.0))
    assert robot.axis_speed(hold, 2.0) < 0.0 < robot.axis_speed(hold, 8.0)
    assert robot.axis_speed(hold, 5.0) == pytest.approx(0.0)
    assert abs(robot.axis_speed(hold, -100.0)) == pytest.approx(0.01)  # clipped to the speed


def test_force_mode_contract_beyond_the_range_and_hold_keeps_the_side() -> None:
    """up goes beyond the range (force_to_m can confirm m), down below it, hold keeps the side."""
    robot, _ = _robot()
    up = AxisCommand("force", "up", 0.01, (4.0, 6.0))
    assert robot.axis_speed(up, 6.3) < 0.0  # above hi but not yet hi + 1 N: still pressing
    assert robot.axis_speed(up, 7.0) == 0.0
    down = AxisCommand("force", "down", 0.01, (4.0, 6.0))
    assert robot.axis_speed(down, 3.5) > 0.0  # below lo but not yet lo - 1 N: still easing off
    assert robot.axis_speed(down, 3.0) == 0.0
    hold = AxisCommand("force", "hold", 0.01, (4.0, 6.0))
    assert robot.axis_speed(hold, 6.5) < 0.0  # above the range: toward hi + 1 N, not back to mid
    assert robot.axis_speed(hold, 7.5) > 0.0
    assert robot.axis_speed(hold, 3.5) > 0.0  # below the range: toward lo - 1 N
    light = AxisCommand("force", "hold", 0.01, (1.0, 5.0))
    assert robot.axis_speed(light, 0.2) == 0.0  # lo - 1 N is no contact force: stay
    # The target stays beyond_range_n under the safety stop (32 N of 40 N).
    near_stop = AxisCommand("force", "up", 0.01, (20.0, 31.5))
    assert robot.axis_speed(near_stop, 31.0) == 0.0
    with pytest.raises(ParameterError, match="beyond_range_n"):
        Robot(robot.library, robot.frames, force_limit_n=40.0, beyond_range_n=-1.0)


def test_uncommanded_directions_comply_to_zero_force_with_a_deadband() -> None:
    robot, _ = _robot()
    # A force out of nowhere is believed once it persists (the guard's spike screen).
    for _ in range(robot.guard.config.confirm_ticks):
        st = robot.command({}, _reading((3.0, -0.5, -2.0)))
    assert st.v_T[0] > 0.0  # pushed along +x: gives way along +x
    assert st.v_T[1] == 0.0  # inside the deadband
    assert st.v_T[2] < 0.0
    st = robot.command({}, _reading((3.0, 0.0, 0.0), valid=False))
    assert np.allclose(st.v_T, 0.0)  # no reading: hold


def test_a_lone_spike_is_refused_as_a_dropout_a_confirmed_force_stops() -> None:
    robot, _ = _robot()
    robot.command({}, _reading((0.0, 0.0, 0.0)))
    spike = robot.screen(_reading((0.0, 0.0, 36.0)))  # no motion can explain 36 N
    assert not spike.valid
    st = robot.command({}, spike)
    assert np.allclose(st.v_T, 0.0)  # held, not stopped
    assert robot.screen(_reading((0.0, 0.0, 0.3))).valid
    robot.command({}, _reading((0.0, 0.0, 0.3)))
    # The same high force five ticks in a row: believed, above the guard: stop.
    p_before = robot.p_cmd_T.copy()
    with pytest.raises(SafetyStop) as info:
        for _ in range(robot.guard.config.confirm_ticks):
            robot.command({"d2": {"mode": "position", "output": "down", "speed": 0.001}},
                          _reading((0.0, 0.0, 33.0)))
    assert info.value.reason == "force_limit"
    assert "predicted" in str(info.value)
    assert robot.p_cmd_T[2] > p_before[2] - 1e-9  # backed off (up the way it came), never pushed
    with pytest.raises(SafetyStop):  # latched
        robot.command({}, _reading())
    robot.clear_stop()
    assert robot.stopped == ""
    st = robot.command({}, _reading())  # released: commands are taken again
    assert np.allclose(st.v_T, 0.0)  # nothing commanded, no force: at rest
    st = robot.command({"d2": {"mode": "position", "output": "down", "speed": 0.01}}, _reading())
    assert st.v_T[2] == pytest.approx(-0.01) and np.allclose(st.v_T[:2], 0.0)


def test_guard_stops_before_the_predicted_force_passes_the_guard() -> None:
    """A climb the motion explains: the stop comes while the measured force is still below 0.8 x limit."""
    robot, _ = _robot()
    force = 0.0
    with pytest.raises(SafetyStop) as info:
        for _ in range(400):
            robot.command({"d2": {"mode": "position", "output": "down", "speed": 0.0025}},
                          _reading((0.0, 0.0, force)))
            force += 0.5  # a stiff contact under a steady push
    assert info.value.reason == "force_limit"
    assert force - 0.5 < robot.stop_force_n


def test_free_space_speed_is_governed_by_the_limit() -> None:
    """At a low limit, an impact at full speed could pass it: the guard slows the motion."""
    X_WT = make_pose((0.3, 0.0, 0.1), rpy_to_matrix(0.0, 0.5, 0.0))
    lib = FakeLibrary(X_WT @ translation((0.01, 0.0, 0.005)))
    slow = Robot(lib, TaskFrames(np.eye(4), X_WT), force_limit_n=5.0)
    fast = Robot(lib, TaskFrames(np.eye(4), X_WT), force_limit_n=40.0)
    cmd = {"d2": {"mode": "position", "output": "down", "speed": 0.01}}
    v_slow = [slow.command(cmd, _reading()).v_T[2] for _ in range(10)][-1]
    v_fast = [fast.command(cmd, _reading()).v_T[2] for _ in range(10)][-1]
    assert v_fast == pytest.approx(-0.01)
    assert -0.01 < v_slow < 0.0
    g = slow.guard
    assert g.config.impact_n_s_m * abs(v_slow) < g.guard_n  # an impact at that speed stays under


def test_contact_caps_the_speed_into_the_obstacle() -> None:
    robot, _ = _robot()
    for _ in range(robot.guard.config.confirm_ticks):  # a force out of nowhere: confirmed first
        robot.command({}, _reading((0.0, 0.0, 3.0)))
    st = robot.command({"d2": {"mode": "position", "output": "down", "speed": 0.02}}, _reading((0.0, 0.0, 3.0)))
    assert st.v_T[2] == pytest.approx(-robot.contact_speed)
    st = robot.command({"d2": {"mode": "position", "output": "up", "speed": 0.02}}, _reading((0.0, 0.0, 3.0)))
    assert st.v_T[2] == pytest.approx(0.02)  # away from it: not capped


def test_workspace_limit_stops() -> None:
    robot, _ = _robot()
    robot.move_to(np.array([0.079, 0.0, 0.0]))
    with pytest.raises(SafetyStop) as info:
        for _ in range(100):
            robot.command({"d1": {"mode": "position", "output": "up", "speed": 0.02}}, _reading())
    assert info.value.reason == "workspace"
    assert robot.p_cmd_T[0] <= 0.08


@pytest.mark.parametrize("speed", [0.005, 0.02])
def test_pressing_into_part_a_stops_under_the_force_limit(speed: float) -> None:
    """Real world: drive the shaft down into the surface in position mode."""
    cell = Cell(Scenario(seed=2), start_p_TTool_T=(0.016, 0.0, 0.002))
    try:
        with pytest.raises(SafetyStop) as info:
            for _ in range(1000):
                cell.tick({"d2": {"mode": "position", "output": "down", "speed": speed}})
        assert info.value.reason == "force_limit"
        cell.settle(25)
        assert cell.world.peak_contact_force_n < cell.world.scenario.force_limit_n
        assert np.linalg.norm(cell.world.last_contact.f_W) < 1.0  # backed off
    finally:
        cell.close()


def test_unreachable_pose_is_an_error_not_a_drift() -> None:
    cell = Cell(Scenario(seed=0))
    try:
        X_BTool = cell.library.read_tool_pose()
        with pytest.raises(UnreachablePoseError, match="no IK solution|jumps|outside"):
            cell.library.move_tool(translation((1.5, 0.0, 0.0)) @ X_BTool)
        q = cell.library.q_cmd
        with pytest.raises(UnreachablePoseError):
            cell.library.move_tool(translation((0.0, 0.0, 0.2)) @ X_BTool)  # a 20 cm jump in one tick
        assert cell.library.q_cmd == q  # nothing was commanded
    finally:
        cell.close()


def test_library_tracks_commanded_poses() -> None:
    """Real arm: a 2 mm move along T's x arrives within 0.05 mm, orientation held."""
    cell = Cell(Scenario(seed=0, pose_noise_mm=0.0))
    try:
        p0 = cell.sensor.read().p_TTool_T.copy()
        for _ in range(50):
            cell.tick({"d1": {"mode": "position", "output": "down", "speed": 0.01}})
        cell.settle(10)
        X = np.linalg.inv(cell.world.X_WT) @ cell.world.shaft_tool_pose_W()
        assert X[0, 3] == pytest.approx(p0[0] - 50 * 0.004 * 0.01, abs=5e-5)
        assert np.allclose(X[:3, :3], np.eye(3), atol=1e-3)
    finally:
        cell.close()
