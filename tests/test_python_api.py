"""Tests of the Python API, ``crs_py.Session``, with real SWI-Prolog and PyBullet.

The runs are short (``touch(d2)``, about 1.4 s of simulated time); the examples
of ``docs/python.md`` are run, and their output compared, by ``tests/test_docs.py``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import crs_py
from crs_py import Session
from crs_py.errors import ParameterError, SkillFileError, UnknownSkillError
from crs_py.scenario import Scenario
from crs_py.trace import RunResult, TickRecord

def test_session_is_exported_from_the_package() -> None:
    assert crs_py.Session is Session
    assert "Session" in crs_py.__all__


def test_run_returns_the_result_with_trace_and_steps(tmp_path: Path) -> None:
    seen: list[float] = []
    with Session(scenario=Scenario(seed=5)) as session:
        result = session.run("touch(d2)", observer=lambda world, rec: seen.append(rec.t_s))
    assert isinstance(result, RunResult)
    assert result.success and result.reason == "success"
    assert [s.process for s in result.steps] == ["approach_to(d2)", "touch_to(d2)"]
    assert result.steps[-1].final == "[d2-[s,s]]"
    assert result.trace and isinstance(result.trace[0], TickRecord)
    assert len(seen) == len(result.trace)
    assert result.trace[-1].t_s == pytest.approx(result.sim_time_s, abs=0.01)
    # pressing within the touch_to force range of the knowledge base (1-5 N)
    assert 1.0 <= result.trace[-1].F_Tool_T[2] <= 5.0 + 1.0


def test_scenario_and_variant_are_used_and_validated() -> None:
    with Session(scenario=Scenario(seed=2), variant="legacy") as session:
        assert session.scenario.seed == 2 and session.variant == "legacy"
        session.scenario = dataclasses.replace(session.scenario, seed=9)
        assert session.scenario.seed == 9
        with pytest.raises(ParameterError, match="scenario"):
            session.scenario = {"seed": 3}  # type: ignore[assignment]
        with pytest.raises(ParameterError, match="variant"):
            session.variant = "old"
        with pytest.raises(ParameterError, match="variant"):
            session.run("touch(d2)", variant="old")
        assert session.variant == "legacy" and session.scenario.seed == 9
        # The scenario's dimensions reach the knowledge base with the run.
        session.scenario = dataclasses.replace(session.scenario, clearance_mm=0.3)
        session.run("touch(d2)", trace=False)
        assert session.kb()["params"]["clearance_mm"] == pytest.approx(0.3)


def test_bad_constructor_arguments_open_nothing() -> None:
    with pytest.raises(ParameterError, match="variant"):
        Session(variant="newest")
    with pytest.raises(ParameterError, match="scenario"):
        Session(scenario="seed=3")  # type: ignore[arg-type]
    with Session() as session:  # nothing was left open
        assert not session.closed


def test_user_task_reduce_and_run(tmp_path: Path) -> None:
    path = tmp_path / "mine.pl"
    path.write_text("press_down :=> touch(d2).\n")
    with Session([path]) as session:
        tree = session.reduce("press_down")
        assert tree["process"] == "press_down" and tree["line"] == 1
        assert str(path) in tree["file"]
        result = session.run("press_down", trace=False)
        assert result.success and result.trace == []


def test_unknown_task() -> None:
    with Session() as session:
        with pytest.raises(UnknownSkillError, match="wiggle"):
            session.run("wiggle(d2)")
        with pytest.raises(UnknownSkillError):
            session.reduce("wiggle(d2)")


def test_bad_file_names_its_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.pl"
    path.write_text("ok :=> touch(d2).\nbroken :=> touch(d2) >> .\n")
    with pytest.raises(SkillFileError) as info:
        Session([path])
    assert info.value.line == 2 and info.value.file.endswith("bad.pl")
