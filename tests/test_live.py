"""The live status of ``crs run``: through a pseudo-terminal, through pipes, and its logic.

The terminal test runs the real ``crs`` in a pseudo-terminal (pexpect) and
reads the screens it drew; the pipe test checks the plain lines on stderr
and that stdout keeps one JSON object. The logic tests feed hand-made tick
records (a stand-in for a run, to test the view's bookkeeping) to
:class:`crs_py.live.LiveView` with a fake clock.
"""

from __future__ import annotations

import io
import json
import os
import re
from typing import Any

import pexpect
import pytest

from crs_py.live import REFRESH_HZ, LiveView, outline
from crs_py.session import Session
from crs_py.trace import PhaseInfo, TickRecord
from tests.helpers import CRS, REPO, crs

_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
ROWS, COLS = 30, 100


def test_live_screen_through_a_pseudo_terminal() -> None:
    env = {k: v for k, v in os.environ.items() if k != "CRS_PROLOG_DIR"}
    child = pexpect.spawn(str(CRS), ["run", "touch(d2)"], cwd=str(REPO), env=env,
                          dimensions=(ROWS, COLS), timeout=240, encoding="utf-8")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    text = _ANSI.sub("", child.before.replace("\r", ""))
    title = "touch(d2)  crs controller  variant new  seed 0"
    screens = text.split(title)[1:]
    assert len(screens) >= 3, text
    # a screen while touch_to runs: the tree with the active node marked, the
    # direction's [F,P] state, force and position, simulated and wall time
    running = [s for s in screens if "▶ touch_to(d2)" in s]
    assert running, screens[-1]
    screen = running[0]
    assert re.search(r"sim\s+\d+\.\d{3} s\s+wall\s+\d+\.\d s", screen)
    # (the task starts after the Sensor's 0.2 s tare at rest)
    assert "✓ approach_to(d2)  0.204-1.104 s" in screen
    assert re.search(r"d2\s+force\s+\[[lms],[lms]\]\s+[+-]\d+\.\d\d\s+[+-]\d+\.\d{3}", screen)
    # one screen: no frame is taller than the terminal
    for s in screens[:-1]:
        assert s.count("\n") < ROWS
    # the last screen shows everything done, then the result
    assert "✓ touch_to(d2)" in screens[-1] and "SUCCESS" in screens[-1]
    # the static 40-line tree is not printed on a terminal: the screen shows it
    assert "reduction tree:" not in text
    # redraws are rate-limited: at most REFRESH_HZ per wall second plus one per stage change
    wall = float(re.findall(r"wall\s+(\d+\.\d) s", screens[-1])[0])
    assert len(screens) <= wall * REFRESH_HZ + 6


def test_plain_lines_on_stderr_and_one_json_object_on_stdout() -> None:
    proc = crs("run", "touch(d2)", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)  # exactly one JSON object, nothing else
    assert report["task"] == "touch(d2)"
    lines = [ln for ln in proc.stderr.splitlines() if " s wall] " in ln]
    assert len(lines) == 3, proc.stderr
    assert re.match(r"\[\s+0\.204 s sim\s+\d+\.\d s wall\] touch\(d2\) > approach_to\(d2\)  "
                    r"d2 \[l,m\] F [+-]\d+\.\d\d N p [+-]\d+\.\d\d mm$", lines[0])
    assert "touch(d2) > touch_to(d2)  d2 [l,s]" in lines[1]
    assert lines[2].endswith("end of task")
    # --quiet shows nothing: tests/test_replay.py's saved run checks it


# ------------------------------------------------------------ logic


@pytest.fixture(scope="module")
def fit_tree() -> dict[str, Any]:
    with Session() as session:
        return session.reduce("fit(d1,d2)")


def _tick(t_s: float, process: str, states: dict[str, str],
          phase: PhaseInfo | None = None) -> TickRecord:
    return TickRecord(t_s=t_s, p_TTool_T=(0.001, 0.0, 0.002), F_Tool_T=(0.5, 0.0, -3.0, 0, 0, 0),
                      commands={d: {"mode": "force"} for d in states}, process=process,
                      states=states, phase_info=phase or PhaseInfo("stage"))


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_outline_keeps_skills_stages_and_factors(fit_tree: dict[str, Any]) -> None:
    rows = outline(fit_tree)
    assert [(r.depth, r.process, r.stage) for r in rows] == [
        (0, "fit(d1,d2)", False),
        (1, "approach_to(d1)*keep_to_leave(d2)", True),
        (2, "approach_to(d1)", False), (2, "keep_to_leave(d2)", False),
        (1, "touch_to(d1)*keep_to_leave(d2)", True),
        (2, "touch_to(d1)", False), (2, "keep_to_leave(d2)", False),
    ]


def test_view_marks_active_stage_adjustment_and_rate_limits(fit_tree: dict[str, Any]) -> None:
    clock = FakeClock()
    out = io.StringIO()
    view = LiveView("fit", None, out, live=True, clock=clock)
    view.set_tree(fit_tree)
    first = "approach_to(d1)*keep_to_leave(d2)"
    view(None, _tick(0.004, first, {"d1": "[l,m]", "d2": "[s,s]"}))  # type: ignore[arg-type]
    assert view.redraws == 1 and view.path() == ["fit(d1,d2)", first]
    for i in range(100):  # 100 ticks within 50 ms of wall time: no redraw
        clock.now = i * 0.0005
        view(None, _tick(0.008 + i * 0.004, first, {"d1": "[l,m]", "d2": "[s,s]"}))  # type: ignore[arg-type]
    assert view.redraws == 1
    clock.now = 1.0
    adjusting = PhaseInfo("adjust", "d2", "approach_to(d2)")  # the executor says so, not the text
    view(None, _tick(0.5, "adjust(d2,approach_to(d2))", {"d2": "[l,m]"}, adjusting))  # type: ignore[arg-type]
    assert view.rows[1].note == "adjusting approach_to(d2)"
    view(None, _tick(0.6, first, {"d1": "[l,m]", "d2": "[s,s]"}))  # type: ignore[arg-type]
    assert view.rows[1].note == "" and view.rows[1].status == "active"
    view(None, _tick(1.2, "touch_to(d1)*keep_to_leave(d2)", {"d1": "[l,s]", "d2": "[s,s]"}))  # type: ignore[arg-type]
    assert view.rows[1].status == "done" and view.rows[1].span == (0.004, 0.6)  # its last tick
    assert view.rows[4].status == "active"
    view.close()
    screen = _ANSI.sub("", out.getvalue()).split("fit   sim")[-1]
    assert "✓ approach_to(d1)*keep_to_leave(d2)  0.004-0.600 s" in screen
    assert "✓ touch_to(d1)*keep_to_leave(d2)  1.200-1.200 s" in screen
    assert re.search(r"d1\s+force\s+\[l,s\]\s+\+0\.50\s+\+1\.000", screen)
    assert "├── ✓ approach_to(d1)*keep_to_leave(d2)" in screen
    assert "    └── keep_to_leave(d2)" in screen or "    └── ✓ keep_to_leave(d2)" in screen


def test_observers_say_whether_they_render() -> None:
    """The run's world gets its visual meshes only for an observer that takes pictures:
    the live view does not, an observer that does not say is taken to, and a chain of
    observers renders when one of them does."""
    from crs_py.live import combine
    from crs_py.trace import observer_renders

    view = LiveView("t", None, io.StringIO(), live=False)

    def plain(world: Any, tick: Any) -> None:
        pass

    assert observer_renders(None) is False
    assert observer_renders(view) is False
    assert observer_renders(plain) is True
    assert observer_renders(combine([view, None])) is False
    assert observer_renders(combine([view, LiveView("u", None, io.StringIO(), live=False)])) is False
    assert observer_renders(combine([view, plain])) is True


def test_run_task_builds_the_world_without_visuals_unless_an_observer_renders() -> None:
    from crs_py.scenario import Scenario
    from crs_py.scheduler import SchedulerConfig, run_task

    seen: list[bool] = []

    class Watcher:
        def __init__(self, renders: bool) -> None:
            self.renders = renders

        def __call__(self, world: Any, tick: Any) -> None:
            seen.append(world.visuals)
            raise KeyboardInterrupt  # one tick is enough

    with Session() as session:
        for renders in (False, True):
            seen.clear()
            with pytest.raises(KeyboardInterrupt):
                run_task(session, "peg_in_hole", Scenario(seed=1), trace=False,
                         observer=Watcher(renders), config=SchedulerConfig())
            assert seen == [renders]
