"""``crs bench sim`` smoke test: a real (tiny) measurement through the installed command."""

from __future__ import annotations

import time
from typing import Any

import pytest

from crs_py.scenario import Scenario
from tests.helpers import crs, one_json


def _timed(*argv: str, timeout: float = 120.0) -> tuple[dict[str, Any], float]:
    """Run ``crs *argv`` and return its one JSON object and the wall time it took, s."""
    t0 = time.perf_counter()
    proc = crs(*argv, timeout=timeout)
    wall_s = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    return one_json(proc.stdout), wall_s


def test_bench_sim_json_keys_and_positive_numbers() -> None:
    report, wall_s = _timed("bench", "sim", "--json", "--ticks", "40")
    assert report["bench"] == "sim"
    # The scenario's own rates (independent of the bench): 1 kHz physics, 250 Hz control.
    sc = Scenario()
    assert report["steps_per_tick"] == round(sc.physics_hz / sc.control_hz) == 4
    # The timed ticks of both situations fit in the wall time of the whole process.
    assert sum(40 / report[s]["ticks_per_s"] for s in ("free", "contact")) < wall_s
    for situation in ("free", "contact"):
        rate = report[situation]
        assert rate["ticks"] == 40
        for key in ("ticks_per_s", "bare_steps_per_s", "bare_ticks_per_s", "ratio",
                    "realtime_factor", "sensor_us", "command_us", "advance_us"):
            assert rate[key] > 0, (situation, key)
        # The three timed parts fit in a tick's wall time.
        parts_s = (rate["sensor_us"] + rate["command_us"] + rate["advance_us"]) * 1e-6
        assert parts_s <= 1.05 / rate["ticks_per_s"]
        # Faster than real time is not a given, but a tick is bounded by the wall clock.
        assert 40 / rate["bare_steps_per_s"] * 4 < wall_s
    # The contact bench really presses (4-6 N target); the free one touches nothing.
    assert report["contact"]["mean_force_n"] > 2.0
    assert report["free"]["mean_force_n"] < 2.0


def test_bench_checks_variant_and_ticks() -> None:
    proc = crs("bench", "nonsense", timeout=60)
    assert proc.returncode == 2 and "sim" in proc.stderr and "crs" in proc.stderr
    for argv in (["bench", "--ticks", "0"], ["bench", "crs", "--ticks", "0"]):
        proc = crs(*argv, timeout=60)
        assert proc.returncode == 2 and "--ticks" in proc.stderr, argv
    proc = crs("bench", "--ticks", "4", "--rounds", "5", timeout=60)
    assert proc.returncode == 2 and "--rounds" in proc.stderr
    proc = crs("bench", "sim", "--ticks", "0", timeout=60)
    assert proc.returncode == 2 and "--ticks" in proc.stderr
    proc = crs("bench", "sim", "--set", "control_hz=-1", timeout=60)
    assert proc.returncode == 2 and "control_hz" in proc.stderr


CRS_KEYS = ("crs_tick_us", "scripted_tick_us", "physics_tick_us", "crs_share_us",
            "prolog_call_us", "sensor_us", "command_us", "advance_us",
            "crs_ticks_per_s", "scripted_ticks_per_s", "physics_ticks_per_s",
            "ratio_crs_to_scripted", "ratio_crs_to_physics", "ratio_scripted_to_physics",
            "crs_share_to_physics", "realtime_factor")


@pytest.mark.parametrize("argv", [["bench"], ["bench", "crs", "--phase", "contact", "--clock", "cpu"]])
def test_bench_crs_json_keys_and_positive_numbers(argv: list[str]) -> None:
    """Bare ``crs bench`` is the CRS-vs-scripted bench; a tiny real measurement, no timing goals."""
    report, wall_s = _timed(*argv, "--json", "--ticks", "12", "--rounds", "2", timeout=300)
    assert report["bench"] == "crs" and report["task"] == "peg_in_hole"
    assert report["ticks"] == 12 and report["rounds"] == 2
    assert report["phase"] == ("fit" if len(argv) == 1 else "contact")
    assert report["clock"] == ("wall" if len(argv) == 1 else "cpu")
    for key in CRS_KEYS:
        assert report[key] > 0, key
    # Figures the bench does not derive from one another: the Prolog call is timed
    # inside the CRS share, each part of a tick inside the tick, and all the timed
    # ticks of both controllers inside the wall time of the process (the CPU time
    # of one thread is no more than the wall time either).
    assert report["prolog_call_us"] < report["crs_share_us"] < report["crs_tick_us"]
    for part in ("sensor_us", "command_us", "advance_us"):
        assert report[part] < report["crs_tick_us"], part
    timed_s = 12 * (report["crs_tick_us"] + report["scripted_tick_us"]) * 1e-6
    assert timed_s < wall_s
    # The scenario's control rate (not the bench's), and the loop at least as fast
    # as 12 control periods of simulated time in the wall time of the whole process.
    assert report["control_hz"] == Scenario().control_hz
    assert report["realtime_factor"] > 12 / report["control_hz"] / wall_s
    # The goals are those docs/performance.md states.
    assert report["goals"] == {"ratio_crs_to_scripted_max": 1.5, "crs_share_us_max": 100.0,
                               "ratio_crs_to_physics_max": 1.5, "crs_share_to_physics_max": 0.1}
    assert set(report["goals_met"]) == {"ratio_crs_to_scripted", "crs_share_us",
                                        "ratio_crs_to_physics", "crs_share_to_physics"}
    # Each controller timed its 12 ticks, alternating, in runs of the same seed.
    for who in ("crs", "scripted"):
        runs = [r for r in report["runs"] if r["controller"] == who]
        assert sum(r["contact_ticks"] for r in runs) == 12 and len(runs) >= 2
    assert report["runs"][0]["controller"] == "scripted"
