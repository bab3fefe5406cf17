"""The Sensor process: quantisation, gravity compensation, task-frame forces, dropouts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from crs_py.errors import ParameterError, SensorFault
from crs_py.frames import TaskFrames, make_pose, rpy_to_matrix, translation
from crs_py.interfaces import RobotLibrary
from crs_py.scenario import Scenario
from crs_py.sensor import Sensor, median_rows, parse_key, quantise
from crs_py.rig import Cell


class FakeLibrary(RobotLibrary):
    """A stand-in robot library (fakes the backend to test the Sensor's own logic).

    The tool hangs in free space under gravity: the raw reading is the tool's
    weight plus a chosen contact wrench, at a chosen pose; ``drop`` makes it
    return no reading.
    """

    def __init__(self, X_BTool: np.ndarray, contact_S: np.ndarray | None = None) -> None:
        self.X_BTool = X_BTool
        self.contact_S = np.zeros(6) if contact_S is None else contact_S
        self.drop = False
        self._X_ToolS = translation((0.0, 0.0, 0.04))
        self._com = np.array([0.0, 0.0, 0.02])

    dt_s = 0.004
    time_s = 0.0
    tool_mass_kg = 0.5

    @property
    def X_ToolS(self) -> np.ndarray:
        return self._X_ToolS

    @property
    def p_ToolCom_Tool(self) -> np.ndarray:
        return self._com

    @property
    def gravity_B(self) -> np.ndarray:
        return np.array([0.0, 0.0, -9.81])

    def read_tool_pose(self) -> np.ndarray:
        return self.X_BTool.copy()

    def read_wrench(self) -> np.ndarray | None:
        if self.drop:
            return None
        X_BS = self.X_BTool @ self._X_ToolS
        f_S = X_BS[:3, :3].T @ (self.tool_mass_kg * self.gravity_B)
        p_SCom = self._com - self._X_ToolS[:3, 3]
        return np.concatenate([f_S, np.cross(p_SCom, f_S)]) + self.contact_S

    def move_tool(self, X_BTool: np.ndarray) -> None:
        self.X_BTool = X_BTool

    def advance(self) -> None:
        pass


@pytest.mark.parametrize(
    "value,expected", [(3.0, "less"), (4.0, "suit"), (5.0, "suit"), (6.0, "suit"), (6.0001, "more"), (-1.0, "less")]
)
def test_quantise_is_closed_on_both_ends(value: float, expected: str) -> None:
    assert quantise(value, 4.0, 6.0) == expected


def test_bad_keys_and_ranges_are_named() -> None:
    with pytest.raises(ParameterError, match="d4/force"):
        parse_key("d4/force")
    with pytest.raises(ParameterError, match="torque"):
        parse_key("d1/torque")
    lib = FakeLibrary(np.eye(4))
    sensor = Sensor(lib, TaskFrames(np.eye(4), np.eye(4)))
    with pytest.raises(ParameterError, match="lo 7.0 > hi 3.0"):
        sensor.set_ranges({"d2/force": (7.0, 3.0)})


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.3, -1.2, 2.0), (np.pi, 0.0, 0.0)])
def test_weight_is_compensated_and_contact_expressed_in_T(rpy: tuple[float, float, float]) -> None:
    """Any tool orientation: the weight vanishes; a contact force comes out in T's axes."""
    X_BTool = make_pose((0.3, 0.1, 0.2), rpy_to_matrix(*rpy))
    X_WT = make_pose((0.25, 0.0, 0.1), rpy_to_matrix(0.0, 0.7, 0.2))
    frames = TaskFrames(np.eye(4), X_WT)
    lib = FakeLibrary(X_BTool)
    sensor = Sensor(lib, frames)
    r = sensor.read()
    assert np.allclose(r.F_Tool_T, 0.0, atol=1e-12)
    # 10 N pushing the tool along T's +z, applied at the tool point (no torque there).
    f_T = np.array([0.0, 0.0, 10.0])
    R_ST = (np.linalg.inv(X_WT) @ X_BTool @ lib.X_ToolS)[:3, :3].T
    f_S = R_ST @ f_T
    p_STool_S = -lib.X_ToolS[:3, 3]
    lib.contact_S = np.concatenate([f_S, np.cross(p_STool_S, f_S)])
    r = sensor.read()
    assert np.allclose(r.F_Tool_T, [0.0, 0.0, 10.0, 0.0, 0.0, 0.0], atol=1e-9)
    assert np.allclose(r.p_TTool_T, (np.linalg.inv(X_WT) @ X_BTool)[:3, 3])


def test_dropout_is_flagged_then_faults() -> None:
    lib = FakeLibrary(np.eye(4), contact_S=np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0]))
    sensor = Sensor(lib, TaskFrames(np.eye(4), np.eye(4)), max_dropout_ticks=3)
    sensor.set_ranges({"d2/force": (4.0, 6.0), "d2/position": (-1e-3, 1e-3)})
    good = sensor.read()
    assert good.valid and good.qualitative == {"d2/force": "suit", "d2/position": "suit"}
    lib.drop = True
    lib.X_BTool = translation((0.0, 0.0, 0.005))  # the pose is still read during a dropout
    for _ in range(3):
        r = sensor.read()
        assert not r.valid
        assert np.allclose(r.F_Tool_T, good.F_Tool_T)  # last valid wrench
        assert r.qualitative == {"d2/force": "suit", "d2/position": "more"}
    with pytest.raises(SensorFault, match="4 ticks"):
        sensor.read()
    lib.drop = False
    assert sensor.read().valid


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.0, 90.0, 0.0)])
def test_resting_on_part_a_reads_the_commanded_force_back(rpy: tuple[float, float, float]) -> None:
    """Real world: press on the surface in force mode; after settling the Sensor
    reads the force the robot's force-mode contract targets within 10 %, and so
    does the world's ground-truth contact force. A hold that starts below its
    range keeps that side: it settles at ``lo - beyond_range_n`` (4.5 - 1 N)."""
    sc = Scenario(seed=3, fixture_rpy_deg=rpy)
    cell = Cell(sc, start_p_TTool_T=(0.016, 0.0, 0.002))
    try:
        cmd = {"d2": {"mode": "force", "output": "hold", "speed": 0.005, "range": (4.5, 5.5)}}
        target_n = 4.5 - cell.robot.beyond
        assert target_n == pytest.approx(3.5)  # the documented default beyond_range_n, 1 N
        readings, truth = [], []
        R_TW = np.linalg.inv(cell.world.X_WT_true)[:3, :3]
        for _ in range(500):
            r, _ = cell.tick(cmd)
            readings.append(r.F_Tool_T[2])
            # Ground truth: the contact force on the shaft along T's z (it chatters
            # from one physics step to the next, so it is compared as a mean).
            truth.append(float((R_TW @ cell.world.last_contact.f_W)[2]))
        settled = float(np.mean(readings[-100:]))
        true_n = float(np.mean(truth[-100:]))
        assert settled == pytest.approx(target_n, rel=0.10)
        assert true_n == pytest.approx(target_n, rel=0.10)
        # 100 readings of 0.2 N noise: their mean is the true mean within a few 0.02 N.
        assert settled == pytest.approx(true_n, abs=0.15)
    finally:
        cell.close()


def test_free_space_reading_is_only_noise_for_every_fixture() -> None:
    for rpy in [(0.0, 0.0, 0.0), (0.0, 30.0, 0.0), (0.0, 90.0, 0.0)]:
        cell = Cell(dataclasses.replace(Scenario(seed=1), fixture_rpy_deg=rpy, noise_n=0.0))
        try:
            cell.settle(5)
            r = cell.sensor.read()
            assert np.allclose(r.F_Tool_T[:3], 0.0, atol=1e-3)
        finally:
            cell.close()


def test_median_rows_is_numpys_median_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 6, 40, 41):
        data = rng.normal(0.0, 0.3, (n, 6)) + rng.integers(0, 3, (n, 6))  # ties too
        assert np.array_equal(median_rows(data), np.median(data, axis=0)), n


def test_noise_draws_are_the_stream_of_one_call_per_draw() -> None:
    """The simulated sensor's noise draws, merged into fewer calls, are the numbers
    of the plain sequence (6 normals, a uniform, an integer in [0, 3), two uniforms,
    3 normals a tick) from the same generator state."""
    from crs_py.kb import part_facts
    from crs_sim.pybullet_robot import PyBulletRobot
    from crs_sim.world import World

    scenario = Scenario(seed=11)
    world = World(scenario, kb=part_facts(scenario), visuals=False)
    try:
        ref = np.random.default_rng()
        ref.bit_generator.state = world.rng.bit_generator.state
        robot = PyBulletRobot(world)
        try:
            for _ in range(300):
                want = (ref.standard_normal(6).tolist(), ref.random(), int(ref.integers(0, 3)),
                        ref.random(), ref.random(), ref.standard_normal(3).tolist())
                got = (robot._noise, robot._spike_u, robot._spike_axis, robot._spike_sign,
                       robot._drop_u, robot._pose_eps)
                assert got == want
                robot._draw()
        finally:
            robot.close()
    finally:
        world.close()
