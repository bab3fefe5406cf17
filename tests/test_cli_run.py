"""``crs run`` through the installed command (real subprocesses of ``.venv/bin/crs``).

Bad input must exit 2 with a message naming the parameter/file; a real
simulated run must print its summary, write valid artefacts with ``--out``,
and repeat exactly with the same seed.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.helpers import crs


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--set", "clearance_mm=-1"], ["clearance_mm", "> 0"]),
        (["--set", "clearence_mm=0.1"], ["clearence_mm", "did you mean clearance_mm"]),
        (["--set", "physics_hz=1001"], ["physics_hz", "multiple of control_hz"]),
        (["--set", "pos_error_mm=1,2"], ["pos_error_mm", "three numbers"]),
        (["--set", "noise_n"], ["noise_n", "key=value"]),
        (["--seed", "x"], ["seed", "integer"]),
        (["--time-limit", "-1"], ["--time-limit"]),
    ],
)
def test_bad_parameter_exits_2_naming_it(args: list[str], fragments: list[str]) -> None:
    proc = crs("run", "peg_in_hole", *args)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    for fragment in fragments:
        assert fragment in proc.stderr


def test_unknown_task_and_controller_exit_2() -> None:
    proc = crs("run", "peg_in_slot")
    assert proc.returncode == 2
    assert "unknown skill: peg_in_slot" in proc.stderr
    proc = crs("run", "peg_in_slot", "--controller", "scripted")
    assert proc.returncode == 2
    assert "peg_in_slot" in proc.stderr and "peg_in_hole" in proc.stderr
    proc = crs("run", "peg_in_hole", "--controller", "nonesuch")
    assert proc.returncode == 2 and "nonesuch" in proc.stderr


def test_bad_scenario_file_exits_2_naming_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("seed = 1\nforce_limit_n = -5\n", encoding="utf-8")
    proc = crs("run", "peg_in_hole", "--scenario", str(bad))
    assert proc.returncode == 2
    assert f"{bad}:2" in proc.stderr and "force_limit_n" in proc.stderr
    broken = tmp_path / "broken.toml"
    broken.write_text("seed = [1,\n", encoding="utf-8")
    proc = crs("run", "peg_in_hole", "--scenario", str(broken))
    assert proc.returncode == 2 and str(broken) in proc.stderr and "invalid TOML" in proc.stderr
    proc = crs("run", "peg_in_hole", "--scenario", str(tmp_path / "missing.toml"))
    assert proc.returncode == 2 and "missing.toml" in proc.stderr


def test_out_that_is_a_file_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("x")
    proc = crs("run", "peg_in_hole", "--out", str(target))
    assert proc.returncode == 2 and "not a directory" in proc.stderr


def _json_run(*extra: str) -> tuple[int, dict]:
    proc = crs("run", "peg_in_hole", "--controller", "scripted", "--json", *extra)
    assert proc.returncode in (0, 1), proc.stderr
    report = json.loads(proc.stdout)
    assert proc.returncode == (0 if report["success"] else 1)
    return proc.returncode, report


def test_json_summary_and_same_seed_repeats_exactly() -> None:
    args = ("--time-limit", "1.2", "--seed", "3")
    _, first = _json_run(*args)
    for key in ("success", "reason", "sim_time_s", "peak_force_n", "insertion_depth_mm",
                "steps", "scenario"):
        assert key in first
    assert first["scenario"]["seed"] == 3
    assert 0.0 < first["sim_time_s"] <= 1.2 + 1e-9
    _, second = _json_run(*args)
    assert second == first
    _, other = _json_run("--time-limit", "1.2", "--seed", "4")
    assert other["scenario"]["seed"] == 4


def test_scenario_file_and_set_precedence(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text("seed = 11\nnoise_n = 0.5\nfriction = 0.4\n", encoding="utf-8")
    _, report = _json_run("--scenario", str(path), "--set", "friction=0.2",
                          "--time-limit", "0.3")
    sc = report["scenario"]
    assert (sc["seed"], sc["noise_n"], sc["friction"]) == (11, 0.5, 0.2)
    _, report = _json_run("--scenario", str(path), "--seed", "12", "--time-limit", "0.3")
    assert report["scenario"]["seed"] == 12


def test_out_writes_valid_artefacts(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "run1"
    proc = crs("run", "peg_in_hole", "--controller", "scripted", "--time-limit", "1.5",
               "--out", str(out))
    assert proc.returncode in (0, 1), proc.stderr
    assert "peg_in_hole" in proc.stdout and "peak force" in proc.stdout
    lines = (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()
    ticks = [json.loads(line) for line in lines[:-1]]
    # The last line marks the trace complete, with the run id its summary names.
    end = json.loads(lines[-1])["end"]
    assert end["ticks"] == len(ticks)
    assert len(ticks) >= 0.9 * 1.5 * 250  # one line per control tick
    times = [t["t_s"] for t in ticks]
    assert times == sorted(times) and times[0] > 0
    for key in ("t_s", "p_TTool_T", "F_Tool_T", "commands", "qualitative", "process"):
        assert key in ticks[0]
    assert len(ticks[0]["p_TTool_T"]) == 3 and len(ticks[0]["F_Tool_T"]) == 6
    summary = json.loads((out / "summary.json").read_text())
    assert summary["run_id"] == end["run_id"] and "trace.jsonl" in summary["artefacts"]
    assert summary["sim_time_s"] == pytest.approx(times[-1], abs=0.01)
    with Image.open(out / "plot.png") as im:
        assert im.format == "PNG" and im.size[0] >= 400
    with Image.open(out / "final.png") as im:
        assert im.format == "PNG"
        final = im.convert("RGB")
    # The final picture shows the scene (not a blank frame): many distinct colours.
    import numpy as np

    pixels = np.asarray(final.resize((64, 48))).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 20
    with Image.open(out / "run.gif") as im:
        assert im.format == "GIF" and im.size == (480, 360)
        assert 1 < im.n_frames <= 80
    # The run can be repeated from the scenario it wrote.
    _, again = _json_run("--scenario", str(out / "scenario.toml"), "--time-limit", "1.5")
    assert again["peak_force_n"] == summary["peak_force_n"]
    assert again["scenario"] == summary["scenario"]


def test_gui_without_display_exits_2() -> None:
    proc = crs("run", "peg_in_hole", "--gui", timeout=60, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    assert proc.returncode == 2 and "DISPLAY" in proc.stderr


def test_final_frame_redraws_the_runs_own_parts() -> None:
    """In process: the final picture is rebuilt from the run's knowledge base, so
    a part parameter the scenario does not carry (the shaft length) survives."""
    import numpy as np

    from crs_py.artefacts import FinalFrameObserver
    from crs_py.kb import apply_scenario
    from crs_py.scenario import Scenario
    from crs_py.session import Session
    from crs_sim.render import FrameRecorder, render_final
    from crs_sim.world import World

    scenario = Scenario(seed=2)
    with Session() as session:
        apply_scenario(session, scenario)
        session.kb_set_param("peg_length_mm", 55.0)
        kb = session.kb()
    size = (96, 72)
    observer = FinalFrameObserver(FrameRecorder(every=1000, size=size), scenario)
    with World(scenario, kb=kb) as world:
        assert world.spec.shaft_length_m == pytest.approx(0.055)
        for _ in range(5):
            world.step()
        observer(world, None)  # type: ignore[arg-type]  # the recorder ignores the record
        seen = render_final(world, size, observer.recorder.camera)  # with its close-up inset
    assert np.array_equal(observer.final_frame(size), seen)
