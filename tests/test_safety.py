"""A run a user can trust: the force limit on the TRUE contact force, up-front scenario checks, taring.

The fault matrix (force limits x the ramming example and the built-in task x
spike and dropout rates) is generated here the same way as in
``benchmarks/faults.py`` (which runs all of it and prints the worst ratio);
this test runs a seeded sample of its cells in the real simulator.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from crs_py.errors import ParameterError
from crs_py.frames import TaskFrames
from crs_py.scenario import Scenario
from crs_py.scheduler import run_task
from crs_py.sensor import Sensor
from crs_py.session import Session
from tests.test_sensor import FakeLibrary

from tests.helpers import load_script

REPO = Path(__file__).resolve().parents[1]
LIMITS = (5.0, 8.0, 10.0, 20.0, 40.0)
SPIKES = (0.0, 0.05, 0.2)
DROPOUTS = (0.0, 0.2, 0.5)


def _faults() -> ModuleType:
    module: ModuleType = load_script(REPO / "benchmarks" / "faults.py", "crs_faults")
    return module


def _sample() -> list[tuple[str, float, float, float, int]]:
    """A seeded sample of the matrix: every limit once per task, faults drawn."""
    rng = random.Random(8)
    cells = []
    for task, limit in itertools.product(("ram", "peg_in_hole"), LIMITS):
        cells.append((task, limit, rng.choice(SPIKES), rng.choice(DROPOUTS), rng.randrange(100)))
    return rng.sample(cells, 4)


@pytest.mark.parametrize("task,limit,spike,dropout,seed", _sample())
def test_true_peak_never_passes_the_limit(task: str, limit: float, spike: float, dropout: float,
                                          seed: int) -> None:
    faults = _faults()
    with Session([str(f) for f in faults.TASKS[task]]) as session:
        row = faults.run_cell(session, task, limit, spike, dropout, seed)
    assert row["peak_true_force_n"] <= limit, row
    assert row["peak_force_n"] <= limit, row


def test_the_ram_stops_under_the_limit_where_it_used_to_pass_it() -> None:
    """The issue's case: ram at 8 N, seed 11 reached 13.1 N true before the guard."""
    with Session([str(REPO / "examples" / "ram.pl")]) as session:
        result = run_task(session, "ram", Scenario(force_limit_n=8.0, seed=11), trace=False)
    assert result.reason == "force_limit"
    assert 0.0 < result.peak_true_force_n <= 8.0
    assert result.summary()["peak_true_force_n"] == pytest.approx(result.peak_true_force_n, abs=1e-4)


def test_a_range_conflicting_with_the_limit_is_refused_before_the_world_is_built() -> None:
    with Session() as session:
        with pytest.raises(ParameterError, match=r"force_limit_n.*\(4\.0, 10\.0\).*insert\(d2\)"):
            run_task(session, "peg_in_hole", Scenario(force_limit_n=10.0), trace=False)
        # The ram holds no force range in force mode: the same limit is fine for it.
        Scenario(force_limit_n=10.0).check_force_ranges([])


@pytest.mark.parametrize(
    "values,key",
    [
        ({"dropout_rate": 1.0}, "dropout_rate"),
        ({"noise_n": 2.0, "force_limit_n": 8.0}, "noise_n"),
    ],
)
def test_whole_scenario_relations_are_checked(values: dict, key: str) -> None:
    with pytest.raises(ParameterError, match=key):
        Scenario(**values)


def test_tare_estimates_bias_and_noise_and_removes_the_bias() -> None:
    """A stand-in library (fakes the backend to test the Sensor's tare logic) with a known bias and noise."""
    rng = np.random.default_rng(4)
    bias = np.array([0.7, -0.4, 1.5, 0.01, 0.0, -0.02])
    lib = FakeLibrary(np.eye(4), contact_S=bias.copy())
    base = lib.read_wrench

    def noisy() -> np.ndarray | None:
        w = base()
        assert w is not None
        w[:3] += rng.normal(0.0, 0.5, 3)
        if rng.random() < 0.05:
            w[int(rng.integers(0, 3))] += 15.0  # spikes must not spoil the estimate
        return w

    lib.read_wrench = noisy  # type: ignore[method-assign]
    sensor = Sensor(lib, TaskFrames(np.eye(4), np.eye(4)))
    tare = sensor.tare(200, lambda: None)
    assert np.allclose(tare.bias_S[:3], bias[:3], atol=0.12)
    assert tare.sigma_n == pytest.approx(0.5, rel=0.25)
    lib.read_wrench = base  # type: ignore[method-assign]
    assert np.allclose(sensor.read().F_Tool_T[:3], 0.0, atol=0.12)
    with pytest.raises(ParameterError, match="tare_ticks"):
        sensor.tare(2, lambda: None)


@pytest.mark.parametrize("seed", [7])
def test_peg_in_hole_succeeds_at_1_n_noise(seed: int) -> None:
    """The noise the scenarios doc's tight example uses (1.0 N); 40 seeds in docs/simulation.md."""
    with Session() as session:
        result = run_task(session, "peg_in_hole", Scenario(noise_n=1.0, seed=seed), trace=False)
        assert result.success, result.reason
        # The derived thresholds were this run's only: the knowledge base is as before.
        assert session.kb()["params"]["contact_force_n"] == [1.0, 5.0]


def test_docs_running_example_of_a_refused_limit(capfd: pytest.CaptureFixture[str]) -> None:
    """The example in docs/running.md, run as it stands: its command and the error it shows."""
    from crs_py import cli

    lines = (REPO / "docs" / "running.md").read_text(encoding="utf-8").splitlines()
    at = next(i for i, ln in enumerate(lines) if ln.strip() == "crs run peg_in_hole --set force_limit_n=10")
    expected = lines[at + 1].strip()
    assert cli.main(lines[at].split()[1:]) == 2
    assert capfd.readouterr().err.strip().splitlines()[-1] == expected
