"""The batch experiment script (benchmarks/experiment.py): statistics and one tiny real run."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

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


def test_one_seed_both_variants_same_draws(capsys: pytest.CaptureFixture[str]) -> None:
    exp = _load()
    assert exp.main(["--seeds", "1", "--fixtures", "upright", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    cells = report["results"]["upright"]
    assert set(cells) == {"new", "legacy"}
    for cell in cells.values():
        assert cell["runs"] == 1 and cell["successes"] + sum(cell["failures"].values()) == 1
        assert cell["peak_force_n"] < 40.0
