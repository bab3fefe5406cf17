"""Differential IK and the one-read-per-tick library (issue 12), on the real PyBullet arm.

The class-level comparison (every fixture, 20 seeds) is benchmarks/ik_tolerance.py;
here a seeded sample of it and the solver's own contract.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pybullet as p
import pytest

from crs_py.scenario import Scenario
from crs_sim import pybullet_robot as pr
from crs_py.rig import Cell
from crs_sim.pybullet_robot import ArmKinematics, pose_error

from tests.helpers import load_script

Q = [0.1, -0.4, -0.6, 0.1, 1.0, 0.2]
BENCHMARK = Path(__file__).resolve().parent.parent / "benchmarks" / "ik_tolerance.py"


@pytest.fixture()
def kin() -> Iterator[ArmKinematics]:
    k = ArmKinematics()
    yield k
    k.close()


def _norms(e: tuple[float, ...]) -> tuple[float, float]:
    return float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))


def test_kinematic_urdf_gives_the_full_urdfs_kinematics_bit_for_bit(kin: ArmKinematics) -> None:
    # The solver's arm has no meshes; its link states, Jacobians and IK are the mesh URDF's.
    full = ArmKinematics(pr.ARM_URDF)
    try:
        assert "<mesh" not in pr.kinematic_urdf() and "<joint" in pr.kinematic_urdf()
        rng = np.random.default_rng(7)
        X = kin.fk(Q)
        X[:3, 3] += (3e-3, -2e-3, 1e-3)  # a full solve, not one already at its answer
        assert kin.solve(X, Q) == full.solve(X, Q)
        for _ in range(20):
            q = [float(v) for v in rng.uniform(-1.5, 1.5, 6)]
            assert kin.pose(q) == full.pose(q)
            assert np.array_equal(kin.jacobian(q), full.jacobian(q))
    finally:
        full.close()


def test_jacobian_matches_finite_differences(kin: ArmKinematics) -> None:
    J = kin.jacobian(Q)
    pose0 = kin.pose(Q)
    h = 1e-4  # PyBullet's link states are single precision: a larger step than 1e-7
    for i in range(6):
        q = list(Q)
        q[i] += h
        column = np.array(pose_error(kin.pose(q), pose0)) / h
        assert np.abs(J[:, i] - column).max() < 1e-3, i


def test_track_reaches_a_small_move_within_a_micrometre(kin: ArmKinematics) -> None:
    pose0 = kin.pose(Q)
    X = kin.fk(Q)
    X[:3, 3] += (40e-6, -30e-6, 20e-6)
    found = kin.track(X, Q, pose0)
    assert found is not None
    q, pose = found
    assert pose == kin.pose(q)  # the pose it returns is the forward kinematics of q
    dp, dr = _norms(pose_error(pr._pose_tuple(X), pose))
    assert dp <= pr.TRACK_POS_TOL_M and dr <= pr.TRACK_ROT_TOL_RAD
    assert max(abs(a - b) for a, b in zip(q, Q)) < 1e-3
    # Already there: the same joints back, no step.
    again = kin.track(kin.fk(q), q, pose)
    assert again is not None and again[0] == q


def test_track_leaves_large_moves_and_joint_limits_to_the_full_solver(kin: ArmKinematics) -> None:
    pose0 = kin.pose(Q)
    X = kin.fk(Q)
    X[:3, 3] += (pr.TRACK_MAX_POS_M * 1.5, 0.0, 0.0)
    assert kin.track(X, Q, pose0) is None
    # The full solver takes it (seeded with the last joints).
    q = kin.solve(X, Q)
    dp, _ = _norms(pose_error(pr._pose_tuple(X), kin.pose(q)))
    assert dp < pr.IK_POS_TOL_M
    # A joint limit right at the start joints (narrowed here, the arm itself is
    # real): a step that must cross it is refused, not clipped into a wrong pose.
    X = kin.fk(Q)
    X[:3, 3] += (50e-6, 50e-6, 50e-6)
    kin.lower = [v - 1e-9 for v in Q]
    kin.upper = [v + 1e-9 for v in Q]
    assert kin.track(X, Q, pose0) is None


def test_one_read_of_the_arm_per_tick(monkeypatch: pytest.MonkeyPatch) -> None:
    cell = Cell(Scenario(seed=1))
    try:
        cell.settle(2)
        reads: list[int] = []
        real = p.getLinkState

        def spy(*args: object, **kwargs: object) -> object:  # counts, then calls the real one
            if kwargs.get("physicsClientId") == cell.world.client:
                reads.append(1)
            return real(*args, **kwargs)

        monkeypatch.setattr(p, "getLinkState", spy)
        hold = {d: {"mode": "position", "output": "hold", "speed": 0.0} for d in ("d1", "d2", "d3")}
        for _ in range(5):
            cell.tick(hold)
        assert len(reads) == 5  # the pose reading and the wrench model share one read
        assert cell.library.full_solves == 0
    finally:
        cell.close()


def _ik_tolerance() -> ModuleType:
    module: ModuleType = load_script(BENCHMARK, "crs_ik_tolerance")
    return module


def test_differential_and_full_ik_end_within_tolerance() -> None:
    """A seeded sample of benchmarks/ik_tolerance.py: same outcome, end poses within 0.05 mm."""
    bench = _ik_tolerance()
    report = bench.compare(["tilted"], 1, Scenario(seed=3))
    tilted = report["fixtures"]["tilted"]
    assert report["within_tolerance"], tilted
    assert tilted["differential_successes"] == tilted["full_successes"] == 1
    assert tilted["max_end_diff_mm"] < bench.TOLERANCE_MM
    assert tilted["differential_full_solves"] == 0  # every tick by differential IK
    assert 1 <= tilted["differential_jacobians"] < 20


def test_ik_tolerance_bad_fixture_is_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert _ik_tolerance().main(["--fixtures", "sideways", "--seeds", "1"]) == 2
    assert "sideways" in capsys.readouterr().err
