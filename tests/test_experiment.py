"""The batch experiment script (benchmarks/experiment.py): a thin caller of crs_py.experiment."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import pytest

import crs_py.experiment as library
from tests.helpers import load_script, one_json

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "experiment.py"


def _load() -> ModuleType:
    module: ModuleType = load_script(SCRIPT, "crs_experiment")
    return module


def test_the_script_uses_the_library_not_a_copy() -> None:
    exp = _load()
    assert exp.wilson_interval is library.wilson_interval
    assert exp.run_experiment is library.run_experiment
    text = SCRIPT.read_text(encoding="utf-8")
    assert "run_task" not in text and "def wilson_interval" not in text


def test_spec_pairs_both_variants_over_the_fixtures() -> None:
    exp = _load()
    spec = exp.build_spec(4, ["upright", "wall"], task="touch(d2)", overrides=["noise_n=0.2"])
    assert [a.label for a in spec.arms] == ["crs:new:touch(d2)", "crs:legacy:touch(d2)"]
    assert spec.sweeps == (("fixture_rpy_deg", ("0,0,0", "0,90,0")),)
    assert list(spec.seeds()) == [0, 1, 2, 3] and spec.overrides == ("noise_n=0.2",)
    # Every arm meets every seed at every point: paired trials.
    jobs = library.jobs_of(spec)
    by_arm: dict[str, list[tuple[object, int]]] = {}
    for job in jobs:
        by_arm.setdefault(job.arm.label, []).append((job.point, job.seed))
    new, legacy = by_arm.values()
    assert new == legacy and len(new) == 8


def test_bad_input_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    exp = _load()
    assert exp.main(["--seeds", "0"]) == 2
    assert exp.main(["--seeds", "1", "--fixtures", "ceiling"]) == 2
    assert exp.main(["--seeds", "1", "--set", "clearance_mm=-1"]) == 2
    assert exp.main(["--seeds", "1", "--variants", "newest"]) == 2
    err = capsys.readouterr().err
    assert "--seeds" in err and "ceiling" in err and "clearance_mm" in err and "newest" in err


def test_one_seed_both_variants_one_run_each(capsys: pytest.CaptureFixture[str]) -> None:
    exp = _load()
    assert exp.main(["--seeds", "1", "--fixtures", "upright", "--task", "touch(d2)", "--json"]) == 0
    report = one_json(capsys.readouterr().out)
    assert report["spec"]["trials"] == 1
    (point,) = report["points"]
    assert point["point"] == {"fixture_rpy_deg": "0,0,0"}
    cells = point["arms"]
    assert set(cells) == {"crs:new:touch(d2)", "crs:legacy:touch(d2)"}
    for cell in cells.values():
        assert cell["trials"] == 1 and cell["successes"] + sum(cell["failures"].values()) == 1
        assert cell["max_peak_true_force_n"] < 40.0
    (pair,) = point["paired"]
    assert pair["pairs"] == 1 and pair["both"] + pair["only_a"] + pair["only_b"] + pair["neither"] == 1
