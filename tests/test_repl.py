"""Tests of ``crs repl`` through a pseudo-terminal (pexpect), with real SWI-Prolog and PyBullet.

Each test starts ``.venv/bin/crs repl`` as a user would, types queries and
reads the terminal. Tasks that run are short ones (``touch(d2)`` succeeds
in about 1.4 s of simulated time); ``run(peg_in_hole, R)`` is only checked
to return a result term, whatever the physics makes of it.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Iterator

import pexpect
import pytest

CRS = str(Path(sys.executable).with_name("crs"))
PROMPT = r"\?- "
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")

USER_SKILLS = """\
% A skill of my own from built-in control skills: touch a side wall along D
% (the landmark hole_edge and the butting force of the knowledge base).
side_touch(D) :=> approach_to(D) >> touch_to(D).
skill_target(side_touch(D), D, hole_edge, butting).

% Tasks from built-in skills.
press_down :=> touch(d2).
down_then_side :=> touch(d2) >> side_touch(d1).
"""


def clean(text: str) -> str:
    """Terminal text without colour and cursor escapes, with plain newlines."""
    return ANSI.sub("", text).replace("\r", "")


class Terminal:
    """A ``crs repl`` child on a pseudo-terminal, with everything it printed."""

    def __init__(self, args: list[str], home: Path) -> None:
        env = dict(os.environ, HOME=str(home), TERM="xterm")
        self.child = pexpect.spawn(
            CRS, ["repl", *args], encoding="utf-8", timeout=60, env=env,
            dimensions=(40, 200),
        )
        self.log: list[str] = []

    def expect(self, pattern: str) -> str:
        self.child.expect(pattern)
        text = clean(self.child.before + self.child.after)
        self.log.append(text)
        return text

    def query(self, text: str) -> str:
        """Type a query; return what was printed up to the next prompt."""
        self.child.sendline(text)
        return clean(self.expect(PROMPT))

    def eof(self) -> int:
        """Send Ctrl-D at the prompt; the exit status."""
        self.child.sendeof()
        return self.wait()

    def wait(self) -> int:
        self.child.expect(pexpect.EOF)
        self.log.append(clean(self.child.before))
        self.child.close()
        assert self.child.signalstatus is None
        return int(self.child.exitstatus)

    @property
    def output(self) -> str:
        return "".join(self.log)


@pytest.fixture()
def user_file(tmp_path: Path) -> Path:
    path = tmp_path / "my_skills.pl"
    path.write_text(USER_SKILLS)
    return path


@pytest.fixture()
def home(tmp_path: Path) -> Path:
    """A HOME of its own, so the query history is not written to the real one."""
    path = tmp_path / "home"
    path.mkdir()
    return path


@pytest.fixture()
def term(home: Path) -> Iterator[Terminal]:
    """``crs repl --no-banner`` (so the first ``?- `` seen is the prompt)."""
    t = Terminal(["--no-banner"], home)
    yield t
    if t.child.isalive():
        t.child.terminate(force=True)


def test_session_reduce_consult_run_errors_and_ctrl_d(home: Path, user_file: Path) -> None:
    term = Terminal([], home)
    try:
        _session(term, user_file)
    finally:
        if term.child.isalive():
            term.child.terminate(force=True)


def _session(term: Terminal, user_file: Path) -> None:
    banner = term.expect(r"to leave\.")
    assert "run(peg_in_hole, R)" in banner
    term.expect(PROMPT)

    out = term.query("reduce(touch(d2), T).")
    assert "T = node(touch(d2), skill," in out and "skill_base.pl" in out

    # A user file, consulted at the prompt, and its tasks run on the arm.
    out = term.query(f"consult('{user_file}').")
    assert "true." in out
    out = term.query("run(press_down, R), R.success == true.")
    assert "R = result{" in out and "success:true" in out and "task:press_down" in out
    assert "step(approach_to(d2), [d2-[l, s]]" in out and "step(touch_to(d2)" in out
    out = term.query("run(down_then_side, R), R.steps = [_, _, step(P, _, _, _)|_].")
    assert "R = result{" in out and "P = approach_to(d1)" in out

    # Bad input: a clear Prolog error, and the next query still works.
    out = term.query("run(wiggle(d2), R).")
    assert "ERROR:" in out and "skill `wiggle(d2)' does not exist" in out
    out = term.query("X is 6 * 7.")
    assert "X = 42." in out
    out = term.query("set_scenario(clearence_mm, 0.3).")
    assert "scenario_parameter `clearence_mm' does not exist" in out
    assert "did you mean clearance_mm" in out
    out = term.query("run(touch(d2), R, [fsa(old)]).")
    assert "Domain error: `run_option' expected, found `fsa(old)'" in out

    # The scenario, changed and read back.
    term.query("set_scenario(fixture_rpy_deg, [0, 30, 0]).")
    out = term.query("scenario(fixture_rpy_deg, V).")
    assert "V = [0.0, 30.0, 0.0]." in out
    term.query("set_scenario(fixture_rpy_deg, [0, 0, 0]).")

    # The built-in task returns a result term, success or not.
    out = term.query("run(peg_in_hole, R, [seed(1)]), is_dict(R, result).")
    assert "R = result{" in out and "task:peg_in_hole" in out
    # At the defaults (the fixture set back upright) the task inserts the shaft,
    # as `crs run peg_in_hole --seed 1` does.
    assert "success:true" in out and "reason:inserted" in out
    depth = re.search(r"insertion_depth_mm:([0-9.]+)", out)
    assert depth and abs(float(depth.group(1)) - 15.0) < 0.6
    assert re.search(r"success:(true|false)", out)
    assert "|..." not in out and "step(push_to(d2)" in out  # the whole answer

    assert term.eof() == 0
    assert "Traceback" not in term.output


def test_live_world_reset_and_halt(term: Terminal) -> None:
    term.expect(PROMPT)
    out = term.query("world_state(W0), run(touch(d2), R), world_state(W1).")
    m0 = re.search(r"W0 = world\{.*?sim_time_s:([0-9.]+)", out)
    m1 = re.search(r"W1 = world\{.*?sim_time_s:([0-9.]+)", out)
    assert m0 and m1 and float(m0.group(1)) == 0.0 and float(m1.group(1)) > 1.0
    # A second run continues in the world the first left: already touching.
    out = term.query("run(touch(d2), R, [world(continue)]), R.sim_time_s > 1.0.")
    assert "success:true" in out
    out = term.query("reset_world, world_state(W).")
    assert re.search(r"sim_time_s:0\.0\b", out)
    term.child.sendline("halt.")
    assert term.wait() == 0
    assert "Traceback" not in term.output


def test_files_on_the_command_line_and_options(home: Path, user_file: Path) -> None:
    t = Terminal(["--no-banner", "--fsa", "legacy", "--seed", "7", str(user_file)], home)
    try:
        t.expect(PROMPT)
        assert "to leave" not in t.output
        out = t.query("scenario(seed, S).")
        assert "S = 7." in out
        out = t.query("run(press_down, R).")
        assert "fsa:legacy" in out and "success:true" in out
        assert t.eof() == 0
    finally:
        if t.child.isalive():
            t.child.terminate(force=True)
    assert "Traceback" not in t.output


def test_ctrl_c_stops_a_run_not_the_repl(term: Terminal) -> None:
    term.expect(PROMPT)
    term.child.sendline("run(touch(d2), R, [time_limit(60), set(force_limit_n, 500),"
                        " set(pos_error_mm, [0, 0, 0])]), run(peg_in_hole, R2).")
    time.sleep(1.5)
    term.child.sendintr()
    out = term.expect(PROMPT)
    assert "run stopped by Ctrl-C" in out
    assert "KeyboardInterrupt" not in out and "ERROR" not in out
    assert "X = 1." in term.query("X = 1.")
    assert term.eof() == 0
    assert "Traceback" not in term.output


def test_bad_skill_file_exits_2_before_the_prompt(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pl"
    bad.write_text(textwrap.dedent("""\
        good :=> touch(d2).
        broken :=> touch(d2) >> .
    """))
    proc = subprocess.run([CRS, "repl", str(bad)], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert f"{bad}:2:" in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout


def test_queries_from_a_pipe(tmp_path: Path) -> None:
    """Without a terminal there is no line editing and no prompt, as in swipl."""
    proc = subprocess.run(
        [CRS, "repl", "--no-banner"], input="X is 1 + 2.\nreduce(touch(d2), T), T = node(P, K, _, _).\n",
        capture_output=True, text=True, timeout=60, env=dict(os.environ, HOME=str(tmp_path)),
    )
    assert proc.returncode == 0, proc.stderr
    assert "X = 3." in proc.stdout
    assert "P = touch(d2)" in proc.stdout and "K = skill" in proc.stdout
    assert "Traceback" not in proc.stderr


def test_listing_help_did_you_mean_tree_and_history(home: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PAGER", "cat")  # help/1 pages its text through $PAGER
    feel = Path(__file__).resolve().parents[1] / "examples" / "feel_wall.pl"
    t = Terminal(["--no-banner", str(feel)], home)
    try:
        t.expect(PROMPT)
        # listing/1 of a skill: its declarations with file:line, no tracer
        out = t.query("listing(feel_wall).")
        assert "feel_wall.pl:10" in out and "feel_wall(A) :=>" in out
        assert "approach_to(A)>>touch_to(A)." in out and "true." in out
        assert "Exception" not in out and "trace" not in out
        out = t.query("listing(no_such_thing).")
        assert "neither a predicate nor a skill" in out and "Exception" not in out
        out = t.query("skill_listing(touch/1).")
        assert "skill_base.pl:56" in out and "skill_target(touch(A), A, work, contact)." in out
        # help/1 on a bare name
        out = t.query("help(reduce).")
        assert "reduce(+Process, -Tree) is det" in out
        # did you mean
        out = t.query("run(peg_in_hol, R).")
        assert "skill `peg_in_hol' does not exist (did you mean peg_in_hole?)" in out
        # the tree printer
        out = t.query("reduce(touch(d2), T), print_reduction(T).")
        assert "touch(d2)  [skill]" in out and "└─ approach_to(d2)>>touch_to(d2)  [concatenation]" in out
        assert "   ├─ approach_to(d2)  [control_skill]" in out
        # answers are not cut with |...
        out = t.query("numlist(1, 40, L).")
        assert "37, 38, 39, 40]." in out and "|..." not in out
        assert t.eof() == 0
    finally:
        if t.child.isalive():
            t.child.terminate(force=True)
    # Ctrl-D kept this session's queries, as swipl does
    histories = list((home / ".config" / "swi-prolog" / "dir-history").glob("*"))
    assert len(histories) == 1
    saved = histories[0].read_text()
    assert "numlist(1, 40, L)." in saved.replace("\\040", " ")  # editline escapes spaces
    assert "Traceback" not in t.output
