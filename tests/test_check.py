"""Tests of ``crs check`` (docs/verification.md) with real SWI-Prolog.

The findings on the built-in skill base are pinned per variant (the doc's table
explains each); the broken file of the doc is extracted from the document and
checked as it stands. Most cases call the CLI's ``main`` in-process (one Session
at a time, closed again); one runs the installed ``crs`` as a real process for
the exit status and the one-object ``--json`` contract.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from crs_py import Session
from crs_py.cli import main
from tests.helpers import crs

DOC = Path(__file__).resolve().parent.parent / "docs" / "verification.md"

PRESS = """\
press_to(D) :=> position_check(D) * force_to_m(D).
control_skill(press_to(_), force, [[l,s],[s,s]], [[m,s]], [[l,l],[s,l],[m,l]]).
press(D) :=> press_to(D).
"""

SINK = """\
lower_to(D) :=> position_to_l(D) * force_check(D).
control_skill(lower_to(_), position, [[l,m]], [[l,l]],
              [[s,m],[s,s],[s,l],[m,m],[m,s],[m,l]]).
sink(D) :=> lower_to(D).
"""

#: (variant, skill, property, line) of every finding on the built-in base, model robot:
#: the new automaton and legacy_direct pass, legacy has one hole (docs/verification.md).
BUILTIN = {
    ("legacy", "fit(d1,d2)", "concatenation", 59),
}

#: The stage-1 Final of that hole: d2 in a mixed msl state.
LEGACY_HOLE = "[d1-[l,s],d2-[msl,s]]"


def broken_file_text() -> str:
    """The ``prolog broken`` block of the doc's section "A broken file".

    (Marked ``broken`` so that the check that every skill file of the docs
    loads safely, tests/test_safe_load.py, leaves it out: it must not load.)
    """
    section = DOC.read_text().split("## A broken file", 1)[1]
    blocks = re.findall(r"^```prolog broken\n(.*?)^```", section, flags=re.S | re.M)
    assert len(blocks) == 1
    return blocks[0]


def check_json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict[str, Any]]:
    status = main(["check", *argv, "--json"])
    out = capsys.readouterr().out
    return status, json.loads(out)


def test_builtin_base_passes_with_the_new_automaton(capsys: pytest.CaptureFixture[str]) -> None:
    status, report = check_json(capsys)
    assert (status, report["exit"], report["ok"], report["findings"]) == (0, 0, True, [])
    assert report["variants"] == ["new"] and report["model"] == "robot"
    assert report["checked"] >= 16


def test_builtin_base_every_variant_pinned(capsys: pytest.CaptureFixture[str]) -> None:
    status, report = check_json(capsys, "--variant", "all")
    assert status == 1 and report["exit"] == 1 and report["ok"] is False
    assert report["variants"] == ["new", "legacy", "legacy_direct"]
    found = {(f["variant"], f["skill"], f["property"], f["line"]) for f in report["findings"]}
    assert found == BUILTIN
    for f in report["findings"]:
        assert {"skill", "property", "counterexample", "file", "line"} <= set(f)
        assert f["file"].endswith("skill_base.pl")
        for tick in f["counterexample"]:
            for force, position in tick.values():
                assert force in ("less", "suit", "more") and position in ("less", "suit", "more")


def test_legacy_hole_goes_through_a_mixed_msl_state(capsys: pytest.CaptureFixture[str]) -> None:
    status, report = check_json(capsys, "--variant", "legacy")
    assert status == 1
    [hole] = report["findings"]
    assert hole["property"] == "concatenation" and hole["skill"] == "fit(d1,d2)"
    assert LEGACY_HOLE in hole["message"]
    assert hole["counterexample"] == [
        {"d1": ["less", "less"], "d2": ["less", "suit"]},
        {"d1": ["less", "suit"], "d2": ["less", "suit"]},
        {"d1": ["less", "suit"], "d2": ["suit", "suit"]},
    ]


def test_both_models_agree_and_old_findings_are_gone(capsys: pytest.CaptureFixture[str]) -> None:
    """With the Robot's contract (force up/down go past the edge, hold keeps the side
    reached) the models agree; the old contract's touch and push_to findings are gone."""
    _, robot = check_json(capsys, "--variant", "all")
    _, ideal = check_json(capsys, "--variant", "all", "--model", "ideal")
    key = [(f["variant"], f["skill"], f["property"], f["counterexample"]) for f in robot["findings"]]
    assert key == [(f["variant"], f["skill"], f["property"], f["counterexample"])
                   for f in ideal["findings"]]
    pairs = {(f["skill"], f["property"]) for f in robot["findings"]}
    assert not pairs & {("touch(d2)", "trap"), ("push_to(d2)", "reachability"),
                        ("insert(d2)", "trap")}


def test_held_force_does_not_drive_the_position(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """keep_to_leave alone: in force mode the Robot only holds the force, so nothing
    takes the position out of its range, which its success needs: reported."""
    path = tmp_path / "leave.pl"
    path.write_text("leave(D) :=> keep_to_leave(D).\n")
    status, report = check_json(capsys, str(path))
    assert status == 1
    [trap] = report["findings"]
    assert (trap["skill"], trap["property"], trap["line"]) == ("leave(d2)", "trap", 1)
    assert trap["counterexample"] == [{"d2": ["suit", "suit"]}, {"d2": ["suit", "suit"]}]


def test_counterexamples_replay_in_the_dry_run(capsys: pytest.CaptureFixture[str]) -> None:
    _, report = check_json(capsys, "--variant", "legacy")
    assert report["findings"]
    with Session() as session:
        for f in report["findings"]:
            trace = session.call(
                "crs", "crs_dry_run_json",
                [f["process"], "legacy", json.dumps(f["counterexample"])], 1)
            assert trace is not None
            result = json.loads(str(trace[0]))["result"]
            if f["property"] == "concatenation":
                assert "no_switch" in result
            else:
                assert result == "fail(script_exhausted)"


def test_broken_file_of_the_doc(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "broken.pl"
    path.write_text(broken_file_text())
    status, report = check_json(capsys, str(path))
    assert status == 1
    found = sorted((f["line"], f["property"], f["skill"]) for f in report["findings"])
    assert found == [(5, "landmarks", "bad_set(A)"),
                     (13, "concatenation", "dive(d2)"),
                     (16, "reachability", "stuck_to(d2)")]
    assert all(f["file"] == str(path.resolve()) for f in report["findings"])
    hole = next(f for f in report["findings"] if f["property"] == "concatenation")
    assert hole["counterexample"] == [{"d2": ["less", "less"]}, {"d2": ["less", "suit"]},
                                      {"d2": ["less", "suit"]}]
    assert main(["check", str(path)]) == 1
    text = capsys.readouterr().out
    assert "broken.pl:5: bad_set(A): landmarks" in text
    assert "broken.pl:13: dive(d2): concatenation" in text
    assert "broken.pl:16: stuck_to(d2): reachability" in text


def test_press_to_passes_with_the_robots_contract(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """force_to_m in force mode: up takes the force beyond the range and hold keeps
    it there, so the second reading of ``more`` comes (the first Robot's hold
    servoed back to mid and made this a trap)."""
    path = tmp_path / "press.pl"
    path.write_text(PRESS)
    status, report = check_json(capsys, str(path), "--variant", "all")
    assert (status, report["findings"]) == (0, [])
    # The same skill without the fail states below the position range is reported:
    # pressing can push the position out of its range, and [m,l] is in no set.
    path.write_text(PRESS.replace("[[l,l],[s,l],[m,l]]", "[[l,l]]"))
    status, report = check_json(capsys, str(path))
    assert status == 1
    [trap] = report["findings"]
    assert (trap["skill"], trap["property"]) == ("press(d2)", "trap")
    loop = trap["counterexample"][trap["loop_from"] - 1:]
    assert loop == [{"d2": ["more", "less"]}]


def test_a_sound_file_passes_and_session_check(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "sink.pl"
    path.write_text(SINK)
    status, report = check_json(capsys, str(path), "--variant", "all")
    assert (status, report["ok"], report["findings"]) == (0, True, [])
    with Session([path]) as session:
        assert session.check("legacy")["findings"] == []
        assert session.check()["checked"] == report["checked"]


def test_cli_exit_status_and_one_json_object(tmp_path: Path) -> None:
    proc = crs("check", "--json")
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["exit"] == 0
    proc = crs("check", "--variant", "legacy", "--json")
    assert proc.returncode == 1
    assert json.loads(proc.stdout)["exit"] == 1
    missing = crs("check", str(tmp_path / "nope.pl"), "--json")
    assert missing.returncode == 2
    error = json.loads(missing.stdout)
    assert error["exit"] == 2 and "nope.pl" in error["error"]["message"]
    bad = tmp_path / "syntax.pl"
    bad.write_text("touch_again(D) :=> approach_to(D) >>.\n")
    proc = crs("check", str(bad))
    assert proc.returncode == 2 and "syntax.pl:1" in proc.stderr
