"""The batch experiment script (benchmarks/experiment.py): statistics and one tiny real run."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

from tests.helpers import one_json

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "experiment.py"


def _load() -> ModuleType:
    spec = importlib.util.spec_from_file_location("crs_experiment", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_wilson_interval_known_values() -> None:
    exp = _load()
    lo, hi = exp.wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = exp.wilson_interval(10, 10)
    assert lo == pytest.approx(0.7225, abs=1e-4) and hi == pytest.approx(1.0)
    lo, hi = exp.wilson_interval(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)


def test_bad_input_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    exp = _load()
    assert exp.main(["--seeds", "0"]) == 2
    assert exp.main(["--seeds", "1", "--fixtures", "ceiling"]) == 2
    assert exp.main(["--seeds", "1", "--set", "clearance_mm=-1"]) == 2
    err = capsys.readouterr().err
    assert "--seeds" in err and "ceiling" in err and "clearance_mm" in err


def test_one_seed_both_variants_one_run_each(capsys: pytest.CaptureFixture[str]) -> None:
    exp = _load()
    assert exp.main(["--seeds", "1", "--fixtures", "upright", "--task", "touch(d2)", "--json"]) == 0
    report = one_json(capsys.readouterr().out)
    assert report["task"] == "touch(d2)" and report["seeds"] == 1
    cells = report["results"]["upright"]
    assert set(cells) == {"new", "legacy"}
    for cell in cells.values():
        assert cell["runs"] == 1 and cell["successes"] + sum(cell["failures"].values()) == 1
        assert cell["peak_force_n"] < 40.0


def test_paired_draws_are_the_same_draw_by_draw(monkeypatch: pytest.MonkeyPatch) -> None:
    """Both automata get the same draws, seed by seed: the scenario, part a's drawn
    pose error and the first (noisy) wrench reading. A spy wraps the real run_task
    (it still runs every task) and records each run's draws; the report's counts
    must be those of the runs it made."""
    exp = _load()
    real_run_task = exp.run_task
    draws: dict[str, list[tuple[object, ...]]] = {"new": [], "legacy": []}
    outcomes: dict[str, list[bool]] = {"new": [], "legacy": []}

    def spy(session, task, scenario, *, variant="new", **kwargs):  # type: ignore[no-untyped-def]
        first: list[tuple[object, ...]] = []

        def observer(world, rec):  # type: ignore[no-untyped-def]
            if not first:
                first.append((tuple(world.pos_error_T), tuple(rec.F_Tool_T)))

        result = real_run_task(session, task, scenario, variant=variant, observer=observer, **kwargs)
        draws[variant].append((scenario, *first[0]))
        outcomes[variant].append(result.success)
        return result

    monkeypatch.setattr(exp, "run_task", spy)
    base = exp.Scenario.from_overrides(["noise_n=0.3"])
    report = exp.run_experiment(base, 3, ["upright"], task="touch(d2)")
    assert len(draws["new"]) == len(draws["legacy"]) == 3
    for seed, (new, legacy) in enumerate(zip(draws["new"], draws["legacy"])):
        assert new == legacy, seed
        assert new[0].seed == seed and new[0].noise_n == 0.3
    assert len({d[1] for d in draws["new"]}) == 3, "the seeds drew the same pose error"
    for variant, cell in report["results"]["upright"].items():
        assert cell["successes"] == sum(outcomes[variant]) and cell["runs"] == 3
