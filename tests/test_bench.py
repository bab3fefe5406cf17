"""``crs bench sim`` smoke test: a real (tiny) measurement through the installed command."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

CRS = Path(sys.executable).with_name("crs")


def test_bench_sim_json_keys_and_positive_numbers() -> None:
    proc = subprocess.run([str(CRS), "bench", "sim", "--json", "--ticks", "40"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["bench"] == "sim"
    assert report["steps_per_tick"] == 4
    for situation in ("free", "contact"):
        rate = report[situation]
        assert rate["ticks"] == 40
        for key in ("ticks_per_s", "bare_steps_per_s", "bare_ticks_per_s", "ratio",
                    "realtime_factor", "sensor_us", "command_us", "advance_us"):
            assert rate[key] > 0, (situation, key)
        # The three timed parts fit in a tick's wall time.
        parts_s = (rate["sensor_us"] + rate["command_us"] + rate["advance_us"]) * 1e-6
        assert parts_s <= 1.05 / rate["ticks_per_s"]
        assert rate["bare_ticks_per_s"] == round(rate["bare_steps_per_s"] / 4, 1) or \
            abs(rate["bare_ticks_per_s"] - rate["bare_steps_per_s"] / 4) < 0.1
    # The contact bench really presses (4-6 N target); the free one touches nothing.
    assert report["contact"]["mean_force_n"] > 2.0
    assert report["free"]["mean_force_n"] < 2.0


def test_bench_needs_a_variant_and_checks_ticks() -> None:
    proc = subprocess.run([str(CRS), "bench"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "sim" in proc.stderr
    proc = subprocess.run([str(CRS), "bench", "sim", "--ticks", "0"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--ticks" in proc.stderr
    proc = subprocess.run([str(CRS), "bench", "sim", "--set", "control_hz=-1"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "control_hz" in proc.stderr
