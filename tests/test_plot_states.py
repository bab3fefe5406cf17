"""The state panel of the run plot: runs of constant automaton state per direction."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from crs_py.plot import plot_run, state_segments
from crs_py.trace import RunResult, Step, TickRecord


def _tick(t: float, states: dict[str, str]) -> TickRecord:
    return TickRecord(t_s=t, p_TTool_T=(0.0, 0.0, 0.0), F_Tool_T=(0.0,) * 6, states=states)


def test_state_segments_split_force_and_position_runs() -> None:
    trace = [
        _tick(0.1, {"d2": "[l,m]"}),
        _tick(0.2, {"d2": "[l,m]"}),
        _tick(0.3, {"d2": "[msl,msl]"}),
        _tick(0.4, {"d2": "[l,s]", "d1": "[l,m]"}),
    ]
    rows = state_segments(trace)
    assert list(rows) == ["d1 F", "d1 P", "d2 F", "d2 P"]
    assert rows["d2 P"] == [(0.1, 0.2, "m"), (0.2, 0.3, "msl"), (0.3, 0.4, "s")]
    assert rows["d2 F"] == [(0.1, 0.2, "l"), (0.2, 0.3, "msl"), (0.3, 0.4, "l")]
    assert rows["d1 P"] == [(0.3, 0.4, "m")]


def test_state_segments_leave_out_what_is_not_a_state() -> None:
    trace = [_tick(0.1, {"d2": "[l,m]", "d1": "moving"}), _tick(0.2, {"d2": "[l,m,s]"})]
    rows = state_segments(trace)
    assert list(rows) == ["d2 F", "d2 P"]
    assert rows["d2 F"] == [(0.1, 0.1, "l")]  # the second tick is left out


def test_plot_with_states_has_a_third_panel(tmp_path: Path) -> None:
    trace = [_tick(0.004 * k, {"d2": "[l,m]" if k < 50 else "[s,s]"}) for k in range(1, 100)]
    result = RunResult(True, "success", 0.4, 1.0, 0.0,
                       steps=[Step("approach_to(d2)", "[d2-[l,s]]", 0.0, 0.4)], trace=trace)
    with_states = tmp_path / "a.png"
    plot_run(result, with_states)
    for rec in trace:
        rec.states = {}
    without = tmp_path / "b.png"
    plot_run(result, without)
    with Image.open(with_states) as a, Image.open(without) as b:
        assert a.size[1] > b.size[1]  # the state panel makes the figure taller
