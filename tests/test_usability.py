"""Issue 13 (items 2, 3, 6, 8): structured results, ``crs list``, CLI conventions, Python API.

Parse-only checks call :func:`crs_py.cli.main` in process (no Prolog is loaded
before a parse error); what needs the skill base or the simulator runs the real
``crs`` or a real Session.
"""

from __future__ import annotations

import json
import os
import pickle
import re
import subprocess
import tomllib
from pathlib import Path

import pytest

from crs_py.cli import build_parser, main
from crs_py.prolog_engine import hide_variables
from tests.helpers import CRS, REPO, crs

# ------------------------------------------------------------------ item 2


# The outcomes' parts: tests/test_outcome.py.


def test_prolog_variable_names_never_reach_a_message() -> None:
    assert hide_variables("foo(_3212) (error(existence_error(skill,foo(_3212)),_G3202))") == \
        "foo(_A) (error(existence_error(skill,foo(_A)),_))"
    for args in (["reduce", "foo(_)"], ["run", "touch(X)"]):
        proc = crs(*args)
        assert proc.returncode == 2, proc.stderr
        assert not re.search(r"_G?[0-9]+", proc.stderr), proc.stderr


def test_crs_run_json_has_structured_reason_and_finals_and_no_banner() -> None:
    proc = crs("run", "touch(d3)", "--json")  # no work range along d3: touch_to misses (0.4 s)
    assert proc.returncode == 1, proc.stderr
    assert "pybullet build time" not in proc.stderr
    assert len(proc.stdout.strip().splitlines()) == 1  # one-line JSON
    report = json.loads(proc.stdout)
    assert report["variant"] == "new"
    reason = report["reason"]
    assert reason["kind"] == "failed" and reason["skill"] == "touch(d3)"
    assert reason["direction"] == "d3" and reason["state"] == ["l", "l"]
    assert reason["message"] == "touch(d3): touch_to(d3) missed: force l while position l"
    assert reason["text"] == "skill_failed(touch(d3),failed(d3,touch_to(d3),[l,l]))"
    first = report["steps"][0]["final"]
    assert first["kind"] == "states" and first["states"] == {"d3": ["l", "s"]}


# ------------------------------------------------------------------ item 3


def test_crs_list_names_every_kind_with_its_true_file_and_line() -> None:
    proc = crs("list", "examples/ram.pl", "--json")
    assert proc.returncode == 0, proc.stderr
    entries = json.loads(proc.stdout)["entries"]
    kinds = {e["kind"] for e in entries}
    assert kinds >= {"task", "skill", "control_skill", "primitive"}
    by_name = {e["name"]: e for e in entries}
    assert by_name["ram"]["file"] == str(REPO / "examples" / "ram.pl")
    for entry in entries:  # the line really defines the name
        line = Path(entry["file"]).read_text(encoding="utf-8").splitlines()[entry["line"] - 1]
        assert entry["name"] in line, (entry, line)
    text = crs("list", "--kind", "primitive").stdout.splitlines()
    assert len(text) == 8 and all(t.startswith("primitive") and "fsa.pl:" in t for t in text)


def test_an_unknown_task_names_the_known_ones_and_the_closest() -> None:
    proc = crs("run", "peg_in_hol")
    assert proc.returncode == 2
    assert "unknown skill: peg_in_hol; did you mean peg_in_hole?" in proc.stderr
    assert "tasks: peg_in_hole" in proc.stderr and "control skills: approach_to" in proc.stderr


# ------------------------------------------------------------------ item 6


def test_version_and_bare_crs_shows_help(capsys: pytest.CaptureFixture[str]) -> None:
    version = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"crs {version}"
    assert main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: crs") and all(c in out for c in ("run", "list", "examples"))


@pytest.mark.parametrize("argv, usage, hint", [
    (["run"], "usage: crs run", "the following arguments are required: TASK\n"),
    (["run", "--jsn"], "usage: crs run", "did you mean --json?"),
    (["run", "peg_in_hole", "--controler", "crs"], "usage: crs run", "did you mean --controller?"),
    (["rn"], "usage: crs [", "did you mean 'run'?"),
    (["fsa", "stats", "approach_to", "--variant", "legcy"], "usage: crs fsa stats",
     "did you mean 'legacy'?"),
])
def test_errors_show_the_subcommands_usage_and_a_suggestion(
        argv: list[str], usage: str, hint: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert err.startswith(usage) and hint in err, err
    assert "FILES" not in err.split("error:", 1)[1]


def test_variant_is_the_option_everywhere_and_fsa_its_alias() -> None:
    parser = build_parser()
    for cmd in (["run", "peg_in_hole"], ["repl"], ["bench", "crs"]):
        for option in ("--variant", "--fsa"):
            try:
                ns = parser.parse_args([*cmd, option, "legacy"])
            except SystemExit:  # a command without a variant option
                pytest.fail(f"{cmd} {option}")
            assert ns.variant == "legacy"
    for option in ("--variant", "--fsa"):
        assert parser.parse_args(["fsa", "stats", "approach_to", option, "legacy"]).variant == "legacy"
    assert parser.parse_args(["check", "--variant", "legacy_s_jumps"]).variant == "legacy"


def test_fsa_is_a_hidden_alias(capsys: pytest.CaptureFixture[str]) -> None:
    """``--fsa`` still works (old scripts) but only ``--variant`` is shown in the help."""
    parser = build_parser()
    for cmd in (["run"], ["repl"], ["bench", "crs"], ["fsa", "stats"]):
        with pytest.raises(SystemExit):
            parser.parse_args([*cmd, "--help"])
        out = capsys.readouterr().out
        assert "--variant" in out and "--fsa" not in out, cmd


def test_every_json_output_is_one_line() -> None:
    proc = crs("reduce", "peg_in_hole", "--json")
    assert proc.returncode == 0 and proc.stdout.count("\n") == 1
    assert json.loads(proc.stdout)["process"] == "peg_in_hole"


def test_shell_completion_completes_commands_and_options(tmp_path: Path) -> None:
    script = crs("completion", "bash")
    assert script.returncode == 0 and "complete" in script.stdout and "crs" in script.stdout
    answer = tmp_path / "answer"
    env = {**os.environ, "_ARGCOMPLETE": "1", "COMP_LINE": "crs run peg_in_hole --va",
           "COMP_POINT": "24", "_ARGCOMPLETE_STDOUT_FILENAME": str(answer),
           "_ARGCOMPLETE_IFS": "\n"}
    subprocess.run([str(CRS)], env=env, timeout=60, capture_output=True, stdin=subprocess.DEVNULL)
    assert answer.read_text().split() == ["--variant"]
    env["COMP_LINE"], env["COMP_POINT"] = "crs li", "6"
    subprocess.run([str(CRS)], env=env, timeout=60, capture_output=True, stdin=subprocess.DEVNULL)
    assert answer.read_text().split() == ["list"]


def test_crs_examples_copies_the_packaged_examples(tmp_path: Path) -> None:
    proc = crs("examples", str(tmp_path / "ex"))
    assert proc.returncode == 0, proc.stderr
    for name in ("feel_wall.pl", "quick_touch.pl", "ram.pl"):
        assert (tmp_path / "ex" / name).read_bytes() == (REPO / "examples" / name).read_bytes()
    assert crs("examples", str(tmp_path / "ex")).returncode == 0  # the same files: fine
    (tmp_path / "ex" / "ram.pl").write_text("% mine\n")
    again = crs("examples", str(tmp_path / "ex"))
    assert again.returncode == 2 and "ram.pl already there and different" in again.stderr
    assert (tmp_path / "ex" / "ram.pl").read_text() == "% mine\n"


# ------------------------------------------------------------------ item 8


def test_session_run_takes_seed_time_limit_and_out(tmp_path: Path) -> None:
    from crs_py import Session
    from crs_py.errors import InputError, ParameterError, UnknownSkillError
    from crs_py.scenario import Scenario

    with Session(scenario=Scenario(seed=1)) as session:
        result = session.run("touch(d2)", seed=7, time_limit_s=0.3, out=tmp_path / "out")
        with pytest.raises(InputError, match="another run"):  # nothing of the first run is lost
            session.run("touch(d2)", seed=8, time_limit_s=0.1, out=tmp_path / "out")
        again = session.run("touch(d2)", seed=7, time_limit_s=0.3, out=tmp_path / "again")
        session.run("touch(d2)", seed=8, time_limit_s=0.1, out=tmp_path / "again", force=True)
        assert json.loads((tmp_path / "again" / "summary.json").read_text())["scenario"]["seed"] == 8
        assert again.reason == result.reason
        with pytest.raises(ParameterError, match="time_limit_s"):
            session.run("touch(d2)", time_limit_s=-1.0)
        with pytest.raises(UnknownSkillError, match="did you mean touch"):
            session.run("tuch(d2)")
    assert result.scenario is not None and result.scenario.seed == 7
    assert session.scenario.seed == 1  # the session's own scenario is left as it was
    assert not result.success and result.reason == "timeout(task)"
    assert result.reason.kind == "timeout" and "time limit" in result.reason.message
    files = {p.name for p in (tmp_path / "out").iterdir()}
    assert files >= {"trace.jsonl", "summary.json", "scenario.toml", "plot.png"}
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["reason"]["text"] == "timeout(task)" and summary["scenario"]["seed"] == 7
