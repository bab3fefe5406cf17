"""The scripted baseline solves the world: upright, tilted and wall-mounted, over seeds."""

from __future__ import annotations

import dataclasses

import pytest

from crs_py.kb import part_facts
from crs_py.scenario import Scenario
from crs_py.scripted import run_scripted
from crs_py.trace import TickRecord
from crs_sim.world import World
from tests.helpers import FIXTURES

#: The suite's sample of seeds per fixture (kept small: `make test` stays within its
#: time). The whole matrix runs in the benchmarks: `crs experiment --trials 200` at the
#: defaults and `benchmarks/conformance.py --peg 200` over random orientations.
SEEDS = range(8)


class _Peak:
    """Observer that keeps the world's ground-truth peak contact force."""

    def __init__(self) -> None:
        self.peak_n = 0.0
        self.ticks = 0

    def __call__(self, world: World, rec: TickRecord) -> None:
        self.peak_n = world.peak_contact_force_n
        self.ticks += 1


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("fixture", sorted(FIXTURES))
def test_scripted_inserts_under_the_force_limit(fixture: str, seed: int) -> None:
    sc = Scenario(seed=seed, fixture_rpy_deg=FIXTURES[fixture])
    obs = _Peak()
    r = run_scripted(sc, trace=False, observer=obs)
    assert r.success, (r.reason, r.insertion_depth_mm, r.steps)
    assert r.reason == "inserted"
    assert r.insertion_depth_mm == pytest.approx(sc.hole_depth_mm, abs=0.5)
    assert [s.process for s in r.steps] == ["touch", "fit", "insert"]
    assert r.peak_force_n < sc.force_limit_n  # measured
    assert obs.peak_n < sc.force_limit_n  # ground truth, every physics step
    assert obs.ticks == pytest.approx(r.sim_time_s * sc.control_hz, abs=1)


def test_same_seed_same_result_twice() -> None:
    sc = Scenario(seed=11, fixture_rpy_deg=(0.0, 30.0, 0.0), spike_rate=0.01, dropout_rate=0.01)
    a = run_scripted(sc)
    b = run_scripted(sc)
    assert a.summary() == b.summary()
    assert len(a.trace) == len(b.trace) > 100
    assert all(x == y for x, y in zip(a.trace, b.trace))
    c = run_scripted(dataclasses.replace(sc, seed=12))
    assert c.trace[-1].p_TTool_T != a.trace[-1].p_TTool_T


def test_trace_records_phases_and_commands() -> None:
    r = run_scripted(Scenario(seed=4))
    procs = [rec.process for rec in r.trace]
    assert procs[0] == "touch" and procs[-1] == "insert" and "fit" in procs
    fit = next(rec for rec in r.trace if rec.process == "fit")
    assert fit.commands["d1"] == {"mode": "position", "output": "down", "speed": pytest.approx(0.008)}
    assert fit.commands["d2"]["mode"] == "force"
    assert "d3" not in fit.commands  # compliant
    ts = [rec.t_s for rec in r.trace]
    assert ts == sorted(ts)
    assert r.steps[0].t_start_s == 0.0 and r.steps[-1].t_end_s == pytest.approx(r.sim_time_s)


def test_time_limit_and_sensor_dropouts_end_runs_with_a_reason() -> None:
    r = run_scripted(Scenario(seed=1), trace=False, time_limit_s=0.3)
    assert not r.success and r.reason == "timeout"
    assert r.sim_time_s == pytest.approx(0.3, abs=0.01)
    # Nearly every reading drops out (a rate of 1 is refused: no reading at all):
    # seed 1 draws no reading in the first 25 ticks (at 0.999 that has a chance of
    # 97.5 %), so the Sensor raises SensorFault at its 25th consecutive dropout
    # (max_dropout_ticks), after 24 control ticks.
    sc = Scenario(seed=1, dropout_rate=0.999)
    r = run_scripted(sc, trace=False)
    assert not r.success and r.reason == "sensor_fault"
    assert r.sim_time_s == pytest.approx(24 / sc.control_hz, abs=1e-9)


def test_missing_the_hole_is_reported_from_ground_truth() -> None:
    """Part a's true pose is more than a hole width off along y: the shaft slides past."""
    kb = part_facts(Scenario(pos_error_mm=(0.0, 15.0, 0.0)))
    for seed in range(100):
        sc = Scenario(seed=seed, pos_error_mm=(0.0, 15.0, 0.0))
        world = World(sc, kb=kb)
        try:
            err_y = float(world.pos_error_T[1])
        finally:
            world.close()
        if abs(err_y) > 12e-3:
            break
    else:
        pytest.fail("no seed in 100 draws |e_y| > 12 mm")
    r = run_scripted(sc, trace=False)
    assert not r.success
    assert r.reason == "missed"
    assert r.insertion_depth_mm < 0.5
