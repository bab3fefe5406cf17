"""``--json``: exactly one JSON object on stdout on every exit path of every command that has it.

Most paths run ``crs_py.cli.main`` in this process (the real commands, real
Prolog and PyBullet) with file-descriptor capture, so text that Prolog writes
to fd 1 is seen too; the interrupt and the ``--out`` kill tests run the
installed ``crs`` as a real process and signal it.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import time
from pathlib import Path
from typing import Any, Callable

import pytest
from PIL import Image

from crs_py import cli
from crs_py.errors import InputError, SimError
from crs_py.tracefile import ARTEFACTS, check_run_dir, read_trace
from tests.helpers import CRS, REPO, crs

RAM = str(REPO / "examples" / "ram.pl")


def one_object(out: str) -> dict[str, Any]:
    """The one JSON object ``out`` holds (nothing but whitespace around it)."""
    obj, end = json.JSONDecoder().raw_decode(out.lstrip())
    assert out.lstrip()[end:].strip() == "", f"more than one object on stdout: {out!r}"
    assert isinstance(obj, dict)
    return obj


def _talky(tmp_path: Path) -> str:
    talky = tmp_path / "talky.pl"
    talky.write_text(":- writeln(hello_from_a_directive).\n"
                     ":- format(user_output, \"more text~n\", []).\n", encoding="utf-8")
    return str(talky)


Check = Callable[[dict[str, Any]], bool]

#: (command line, exit status (-1: 0 or 1), what the object must say); ``TALKY`` is the
#: talkative skill file.
CASES: list[tuple[list[str], int, Check]] = [
    (["run", "touch(d2)", "TALKY", "--trust", "--json"], 0, lambda o: o["success"] is True),
    (["run", "ram", RAM, "--json"], 1,
     lambda o: o["success"] is False and o["reason"]["text"] == "force_limit"),
    (["run", "peg_in_hole", "--json", "--set", "force_limit_n=10"], 2,
     lambda o: "force_limit_n" in o["error"]["message"] and "(4.0, 10.0)" in o["error"]["message"]),
    (["run", "peg_in_slot", "--json"], 2, lambda o: o["error"]["type"] == "UnknownSkillError"),
    (["run", "", "--json"], 2, lambda o: "empty" in o["error"]["message"]),
    (["run", "ram", str(REPO / "examples"), "--json"], 2,
     lambda o: "directory" in o["error"]["message"]),
    (["run", "peg_in_hole", "--json", "--set", "clearance_mm=-1"], 2,
     lambda o: "clearance_mm" in o["error"]["message"]),
    (["run", "peg_in_hole", "--json", "--bogus"], 2, lambda o: o["error"]["type"] == "usage"),
    (["run", "--help", "--json"], 0, lambda o: "usage" in o["help"]),
    (["reduce", "peg_in_hole", "TALKY", "--trust", "--json"], 0,
     lambda o: o["process"] == "peg_in_hole"),
    (["reduce", "peg_in_slot", "--json"], 2, lambda o: "peg_in_slot" in o["error"]["message"]),
    (["reduce", "--json"], 2, lambda o: o["error"]["type"] == "usage"),
    (["fsa", "stats", "approach_to", "--json"], 0, lambda o: o["states"] == 10),
    (["fsa", "stats", "no_such_primitive", "--json"], 2,
     lambda o: "no_such_primitive" in o["error"]["message"]),
    (["bench", "sim", "--ticks", "10", "--json"], 0, lambda o: o["bench"] == "sim"),
    (["check", "--json"], -1, lambda o: o["ok"] is (o["exit"] == 0)),  # 0 or 1: its findings
    (["check", "no_such_file.pl", "--json"], 2, lambda o: "no_such_file" in o["error"]["message"]),
    (["bench", "--set", "bogus=1", "--json"], 2, lambda o: "bogus" in o["error"]["message"]),
    (["bench", "--ticks", "x", "--json"], 2, lambda o: o["error"]["type"] == "usage"),
    (["bench", "sim", "--ticks", "0", "--json"], 2, lambda o: "--ticks" in o["error"]["message"]),
    # (crs bench crs's success object: tests/test_bench.py, it runs a task to its fit phase.)
    (["bench", "crs", "--ticks", "0", "--json"], 2, lambda o: "--ticks" in o["error"]["message"]),
    (["list", "--kind", "task", "--json"], 0,
     lambda o: [e["name"] for e in o["entries"]] == ["peg_in_hole"]),
    (["list", "TALKY", "--json"], 2,  # safe loading refuses its directive
     lambda o: "refused directive" in o["error"]["message"]),
    (["list", "no_such_file.pl", "--json"], 2, lambda o: "no_such_file" in o["error"]["message"]),
    (["list", "--kind", "bogus", "--json"], 2,
     lambda o: o["error"]["type"] == "usage" and "bogus" in o["error"]["message"]),
    (["experiment", "--arms", "crs:new:touch(d2)", "--trials", "1", "--workers", "1", "--quiet",
      "--json"], 0, lambda o: o["arms"]["crs:new:touch(d2)"]["trials"] == 1),
    (["experiment", "--trials", "0", "--quiet", "--json"], 2,
     lambda o: "--trials" in o["error"]["message"]),
    (["experiment", "--arms", "crs:newer", "--quiet", "--json"], 2,
     lambda o: "newer" in o["error"]["message"]),
    (["replay", "--json"], 2, lambda o: o["error"]["type"] == "usage"),  # no --json: still one
]


def _json_commands() -> set[str]:
    """Every (sub)command of ``crs`` that has a ``--json`` option, as ``"fsa stats"``."""
    import argparse

    found: set[str] = set()

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        if "--json" in parser._option_string_actions:
            found.add(path)
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}".strip())

    walk(cli.build_parser(), "")
    return found


def test_every_command_with_json_is_walked() -> None:
    """A new command with ``--json`` needs its cases here (success and bad input at least)."""
    commands = _json_commands()
    assert {"run", "list", "reduce", "fsa stats", "check", "bench", "experiment"} <= commands
    for command in commands:
        words = command.split()
        walked = [argv for argv, _, _ in CASES if argv[:len(words)] == words]
        assert walked, f"crs {command} --json has no case in CASES"
        statuses = {status for argv, status, _ in CASES if argv[:len(words)] == words}
        assert 2 in statuses, f"crs {command} --json: no bad-input case"


@pytest.mark.parametrize("argv,status,check", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_every_exit_path_prints_one_object(argv: list[str], status: int, check: Check,
                                           tmp_path: Path, capfd: pytest.CaptureFixture[str]
                                           ) -> None:
    argv = [_talky(tmp_path) if a == "TALKY" else a for a in argv]
    got = cli.main(argv)
    out, err = capfd.readouterr()
    obj = one_object(out)
    if status == -1:  # either verdict; the object must state the status returned
        assert got in (0, 1) and obj["exit"] == got
        status = got
    assert got == status, (out, err)
    assert check(obj), obj
    if "error" in obj:
        assert obj["exit"] == status
    if "--trust" in argv and any(a.endswith("talky.pl") for a in argv):
        assert "hello_from_a_directive" in err and "more text" in err  # moved, not lost


@pytest.mark.parametrize("exc,status", [(KeyboardInterrupt(), 130), (SimError("boom"), 1),
                                        (InputError("bad"), 2)])
def test_a_command_ending_by_an_exception_still_prints_one_object(
        exc: BaseException, status: int, monkeypatch: pytest.MonkeyPatch,
        capfd: pytest.CaptureFixture[str]) -> None:
    """The command itself is faked (it only raises) to test main's own exit paths."""
    from crs_py.cli import reduce_cmd

    def raising(args: Any) -> int:
        print("text a command printed before it ended")
        raise exc

    monkeypatch.setattr(reduce_cmd, "run", raising)
    assert cli.main(["reduce", "peg_in_hole", "--json"]) == status
    out, err = capfd.readouterr()
    obj = one_object(out)
    assert obj["exit"] == status and obj["error"]["message"]
    assert "text a command printed" in err


def _start(*args: str) -> subprocess.Popen[str]:
    env = {k: v for k, v in os.environ.items() if k != "CRS_PROLOG_DIR"}
    return subprocess.Popen([str(CRS), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, text=True, cwd=REPO, env=env)


def _wait_started(proc: subprocess.Popen[str]) -> None:
    """Until the child is inside the task: its first stage line on stderr (or it ended).

    (Not stderr is not a terminal, so ``crs run`` prints one line per stage there,
    ``[   0.204 s sim    7.1 s wall] touch(d2) > approach_to(d2) ...``.)
    """
    assert proc.stderr is not None
    while True:
        line = proc.stderr.readline()
        if not line or " s wall] " in line:
            return


def test_sigint_during_a_run_prints_one_object_and_exits_130() -> None:
    rng = random.Random(5)
    for _ in range(2):
        proc = _start("run", "peg_in_hole", "--json")
        _wait_started(proc)
        time.sleep(rng.uniform(0.0, 1.5))
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, err
        obj = one_object(out)
        assert obj == {"error": {"type": "interrupted", "message": "interrupted (SIGINT)"},
                       "exit": 130}
        assert "Traceback" not in err


def _assert_not_a_false_complete_run(folder: Path) -> bool:
    """Every file in ``folder`` is whole; it reads as a complete run only if it is one."""
    for name in ARTEFACTS:
        path = folder / name
        if not path.exists():
            continue
        if name == "trace.jsonl":
            list(read_trace(path))  # whole: has its end line
        elif name.endswith((".png", ".gif")):
            with Image.open(path) as im:
                im.load()
        elif name == "summary.json":
            json.loads(path.read_text(encoding="utf-8"))
    try:
        summary = check_run_dir(folder)
    except InputError:
        return False
    assert (folder / "trace.jsonl").exists() and summary["task"] == "touch(d2)"
    return True


def test_killed_out_runs_never_leave_a_run_that_reads_complete(tmp_path: Path) -> None:
    folder = tmp_path / "out"
    rng = random.Random(9)
    interrupted = 0
    for sig in (signal.SIGINT, signal.SIGKILL, signal.SIGKILL):
        proc = _start("run", "touch(d2)", "--out", str(folder), "--force", "--json")
        _wait_started(proc)
        assert proc.poll() is None, "the run ended before its first stage line was read"
        time.sleep(rng.uniform(0.0, 4.0))
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=60)
        complete = _assert_not_a_false_complete_run(folder)
        if proc.returncode == 0:  # it finished before the signal: then it is a complete run
            assert complete
        else:
            interrupted += 1
            assert not complete
            if sig == signal.SIGINT:
                assert one_object(out)["exit"] == 130
    assert interrupted >= 1, "every signal came after the run had ended: the test tested nothing"
    # A whole run, then another run into the same folder: refused without --force.
    proc = crs("run", "touch(d2)", "--out", str(folder), "--force", "--json")
    assert proc.returncode == 0, proc.stderr
    assert _assert_not_a_false_complete_run(folder)
    assert one_object(proc.stdout)["success"] is True
    proc = crs("run", "touch(d2)", "--seed", "4", "--out", str(folder), "--json")
    assert proc.returncode == 2
    obj = one_object(proc.stdout)
    assert "--force" in obj["error"]["message"] and "summary.json" in obj["error"]["message"]
    assert check_run_dir(folder)["scenario"]["seed"] == 0  # the first run's files, untouched
