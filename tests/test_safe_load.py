"""Safe loading of skill files, trusted loading, halt, load limits (issue 9).

Everything runs for real: SWI-Prolog through pyswip, real files, the
installed ``crs`` command. The Python-API cases are batched into ONE child
process (:data:`BATCH`), which loads every hostile file of
``tests/hostile/`` (each marks the line safe loading must refuse with
``<- refused``), every error class of ``docs/skill-language.md`` in both
modes, calls ``halt`` every way, and loops in trusted files; the child then
reports what it saw as one JSON object, which proves it was still alive.
A few ``crs`` subprocesses check the exit status of the CLI.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

from tests.helpers import CRS, REPO, crs

HOSTILE = REPO / "tests" / "hostile"
MARK = "% <- refused"

#: Files of the error classes of docs/skill-language.md: name -> (text,
#: the line of the error, a word its message must hold). Every file has a
#: good rule first, so the line is not 1.
ERROR_CLASSES: dict[str, tuple[str, int, str]] = {
    "clash_skill": ("ok_e1 :=> touch(d2).\n\ntouch(D) :=> approach_to(D).\n", 3,
                    "already defined"),
    "clash_primitive": ("ok_e2 :=> touch(d2).\nforce_check(D) :=> approach_to(D).\n", 2,
                        "primitive"),
    "bad_mode": ("bm(D) :=> position_to_s(D) * force_check(D).\n"
                 "control_skill(bm(_), velocity, [[l,m]], [[s,s]], []).\n", 2, "control_mode"),
    "bad_mode_type": ("bt(D) :=> position_to_s(D) * force_check(D).\n"
                      "control_skill(bt(_), 3, [[l,m]], [[s,s]], []).\n", 2, "atom"),
    "bad_set": ("bs(D) :=> position_to_s(D) * force_check(D).\n\n"
                "control_skill(bs(_), position, [[s,q]], [[s,s]], []).\n", 3, "state_set"),
    "bad_goal": ("ok_e3 :=> touch(d2).\nskill_goal(ok_e3, [d2-[[s,q]]]).\n", 2, "skill_goal"),
    "bad_direction": ("ok_e4 :=> touch(d2).\nskill_target(ok_e4, d7, work, contact).\n", 2,
                      "direction"),
    "bad_time_limit": ("ok_e5 :=> touch(d2).\ntime_limit(ok_e5, -1).\n", 2,
                       "positive_time_limit"),
    "bad_time_type": ("ok_e6 :=> touch(d2).\ntime_limit(ok_e6, soon).\n", 2, "number"),
    "var_head": ("ok_e7 :=> touch(d2).\n_ :=> touch(d2).\n", 2, "instantiat"),
    "syntax": ("ok_e8 :=> touch(d2).\nbroken(:=> .\n", 2, "Syntax error"),
}

BATCH = r'''
import json, os, signal, sys, threading, time
from pathlib import Path
from crs_py.session import Session
from crs_py.errors import CrsError, HaltError, InputError, SkillFileError

hostile_dir, classes_dir, tmp = (Path(a) for a in sys.argv[1:4])
report = {"hostile": {}, "classes": {}, "halt": {}, "loops": {}}

def load(path, **kw):
    try:
        with Session([path], **kw):
            return {"loaded": True}
    except SkillFileError as e:
        return {"file": e.file, "line": e.line, "text": e.detail}

for f in sorted(hostile_dir.glob("*.pl")):
    report["hostile"][f.name] = load(f)
for f in sorted(classes_dir.glob("*.pl")):
    report["classes"][f.stem] = {"safe": load(f), "trusted": load(f, trusted=True)}

with Session() as s:
    for goal in ["halt", "halt(0)", "(halt ; true)", "catch(halt(3), _, true)"]:
        try:
            s.once(goal)
            report["halt"][goal] = "returned"
        except HaltError as e:
            report["halt"][goal] = "HaltError"
    try:
        s.call("user", "halt", [])
        report["halt"]["call"] = "returned"
    except HaltError:
        report["halt"]["call"] = "HaltError"
    report["halt"]["after"] = s.once("X is 6 * 7")["X"]
    # the state a hostile file would have changed
    report["state"] = {
        "system_flag": s.once("current_predicate(system:pwned_flag/0)") is not None,
        "pwned_rules": s.once("skill_lang:rule_decl(H, _, _, _), atom(H), sub_atom(H, 0, _, _, pwned)") is not None,
        "user_term_expansion": s.once("predicate_property(user:term_expansion(_, _), number_of_clauses(N)), N > 0") is not None,
        "op_rule": s.once("current_op(P, T, user:(:=>))"),
        "op_concat": s.once("current_op(P, T, user:(>>))"),
        "unknown_flag": s.once("current_prolog_flag(unknown, F)")["F"],
        "env": "CRS_PWNED" in os.environ,
    }

halt_file = tmp / "trusted_halt.pl"
halt_file.write_text("t_ok :=> touch(d2).\n:- halt.\n")
report["halt"]["trusted_file"] = load(halt_file, trusted=True)

loop_file = tmp / "trusted_loop.pl"
loop_file.write_text("t_ok2 :=> touch(d2).\n:- repeat, fail.\nt_after :=> touch(d2).\n")
t0 = time.monotonic()
report["loops"]["time_limit"] = load(loop_file, trusted=True, load_time_limit_s=0.5)
report["loops"]["time_limit_s"] = time.monotonic() - t0

main = threading.main_thread().ident
timer = threading.Timer(0.5, lambda: signal.pthread_kill(main, signal.SIGINT))
timer.start()
t0 = time.monotonic()
report["loops"]["ctrl_c"] = load(loop_file, trusted=True, load_time_limit_s=0)
report["loops"]["ctrl_c_s"] = time.monotonic() - t0
try:  # Python's own Ctrl-C handling is back after the load
    signal.pthread_kill(main, signal.SIGINT)
    time.sleep(1)
    report["loops"]["python_sigint"] = "ignored"
except KeyboardInterrupt:
    report["loops"]["python_sigint"] = "KeyboardInterrupt"

spin = tmp / "trusted_spin.pl"
spin.write_text("skill_lang:rule_decl(spin, _, _, _) :-\n    repeat, fail.\n")
with Session([spin], trusted=True, query_time_limit_s=0.5) as s:
    t0 = time.monotonic()
    try:
        s.reduce("spin")
        report["loops"]["reduce"] = "returned"
    except InputError as e:
        report["loops"]["reduce"] = str(e)
    report["loops"]["reduce_s"] = time.monotonic() - t0

print(json.dumps(report))
'''


def marked_line(path: Path) -> int:
    """The 1-based line of ``path`` that carries the ``<- refused`` mark."""
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if line.rstrip().endswith(MARK):
            return number
    raise AssertionError(f"{path.name} has no line marked {MARK!r}")


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Run :data:`BATCH` once in a child process; its report and its cwd."""
    root = tmp_path_factory.mktemp("safe_load")
    classes = root / "classes"
    classes.mkdir()
    for name, (text, _line, _word) in ERROR_CLASSES.items():
        (classes / f"{name}.pl").write_text(text)
    cwd = root / "cwd"
    cwd.mkdir()
    (cwd / "victim.txt").write_text("keep me\n")
    proc = subprocess.run(
        [sys.executable, "-c", BATCH, str(HOSTILE), str(classes), str(root)],
        cwd=cwd, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    report: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    report["cwd_files"] = sorted(p.name for p in cwd.iterdir())
    report["victim"] = (cwd / "victim.txt").read_text()
    return report


def test_corpus_is_large_and_marked() -> None:
    files = sorted(HOSTILE.glob("*.pl"))
    assert len(files) >= 20
    for path in files:
        marked_line(path)


def test_every_hostile_file_is_refused_at_its_line(batch: dict[str, Any]) -> None:
    hostile = batch["hostile"]
    assert sorted(hostile) == sorted(p.name for p in HOSTILE.glob("*.pl"))
    for name, got in hostile.items():
        path = HOSTILE / name
        assert not got.get("loaded"), f"{name} was loaded"
        assert got["file"] == str(path.resolve()), name
        assert got["line"] == marked_line(path), f"{name}: {got}"
        assert "refused" in got["text"] or "Syntax error" in got["text"], f"{name}: {got}"


def test_hostile_files_leave_no_trace(batch: dict[str, Any]) -> None:
    # no file created or deleted in the working directory of the child
    assert batch["cwd_files"] == ["victim.txt"]
    assert batch["victim"] == "keep me\n"
    state = batch["state"]
    assert state["system_flag"] is False
    assert state["pwned_rules"] is False
    assert state["user_term_expansion"] is False
    assert state["op_rule"] == {"P": 1200, "T": "xfx"}
    assert state["op_concat"] == {"P": 550, "T": "xfy"}
    assert state["unknown_flag"] == "error"
    assert state["env"] is False


def test_error_classes_of_the_docs_give_their_line(batch: dict[str, Any]) -> None:
    for name, (_text, line, word) in ERROR_CLASSES.items():
        for mode in ("safe", "trusted"):
            got = batch["classes"][name][mode]
            assert got.get("line") == line, f"{name} ({mode}): {got}"
            assert got["file"].endswith(f"{name}.pl")
            assert word in got["text"], f"{name} ({mode}): {got}"
            assert "<stream>" not in got["text"], f"{name} ({mode}): {got}"
            assert "not sufficiently instantiated" not in got["text"] or name == "var_head"


def test_halt_ends_the_query_not_the_process(batch: dict[str, Any]) -> None:
    halt = batch["halt"]
    for goal in ("halt", "halt(0)", "(halt ; true)", "catch(halt(3), _, true)", "call"):
        assert halt[goal] == "HaltError", goal
    assert halt["after"] == 42
    trusted = halt["trusted_file"]
    assert trusted["line"] == 2 and "halt" in trusted["text"]


def test_loops_in_trusted_files_stop_with_a_clear_message(batch: dict[str, Any]) -> None:
    loops = batch["loops"]
    limited = loops["time_limit"]
    assert limited["line"] == 2 and "stopped after 0.5 s" in limited["text"]
    assert loops["time_limit_s"] < 5
    interrupted = loops["ctrl_c"]
    assert interrupted["line"] == 2 and "interrupted (Ctrl-C)" in interrupted["text"]
    assert loops["ctrl_c_s"] < 5
    assert loops["python_sigint"] == "KeyboardInterrupt"
    assert "still running after 0.5 s" in loops["reduce"]
    assert loops["reduce_s"] < 5


def _doc_skill_blocks() -> list[tuple[str, str]]:
    """``prolog`` blocks of README and docs that hold rules and no query."""
    blocks = []
    for doc in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        for i, block in enumerate(re.findall(r"```prolog\n(.*?)```", doc.read_text(), re.S)):
            if ":=>" in block and "?-" not in block:
                blocks.append((f"{doc.name}#{i}", block))
    return blocks


def test_examples_and_doc_skill_files_load_safely(tmp_path: Path) -> None:
    examples = sorted((REPO / "examples").glob("*.pl"))
    blocks = _doc_skill_blocks()
    user_files = [(name, b) for name, b in blocks if b.lstrip().startswith("%")]
    assert len(examples) >= 3 and len(user_files) >= 2
    files = [str(p) for p in examples]
    for i, (_name, block) in enumerate(blocks):
        path = tmp_path / f"block{i}.pl"
        path.write_text(block)
        files.append(str(path))
    script = textwrap.dedent("""
        import json, sys
        from crs_py.session import Session
        from crs_py.errors import SkillFileError
        out = []
        for f in sys.argv[1:]:
            try:
                with Session([f]):
                    out.append("loaded")
            except SkillFileError as e:
                out.append(str(e))
        print(json.dumps(out))
    """)
    proc = subprocess.run([sys.executable, "-c", script, *files], capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    names = [p.name for p in examples] + [name for name, _b in blocks]
    for name, block, got in zip(names, [""] * len(examples) + [b for _n, b in blocks], results):
        first = block.lstrip().splitlines()[0] if block else ""
        if block and not first.startswith("%"):
            # a listing of the built-in skill base, not a user's file: it
            # clashes with the built-in rules it shows, and only so
            assert "already defined" in got, f"{name}: {got}"
        elif "refused" in first:  # a doc's example of a hostile file
            assert ": refused " in got, f"{name}: {got}"
        else:
            assert got == "loaded", f"{name}: {got}"


def test_security_doc_example_of_a_refused_file(tmp_path: Path) -> None:
    blocks = [b for name, b in _doc_skill_blocks() if name.startswith("security.md")]
    evil = next(b for b in blocks if b.startswith("% evil.pl"))
    (tmp_path / "evil.pl").write_text(evil)
    proc = crs("reduce", "peg_variant", "evil.pl", cwd=tmp_path)
    assert proc.returncode == 2
    assert "evil.pl:3:1: refused directive :-shell('touch pwned'): a skill file" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evil.pl"]


def test_cli_refuses_hostile_files_with_exit_2(tmp_path: Path) -> None:
    halt = crs("run", "evil", str(HOSTILE / "halt.pl"), "--json", cwd=tmp_path)
    assert halt.returncode == 2, halt
    assert f"halt.pl:{marked_line(HOSTILE / 'halt.pl')}" in halt.stdout + halt.stderr
    shell = crs("reduce", "peg_in_hole", str(HOSTILE / "shell_then_syntax_error.pl"), cwd=tmp_path)
    assert shell.returncode == 2
    assert "shell_then_syntax_error.pl:4:1: refused directive" in shell.stderr
    loop = crs("fsa", "stats", "approach_to", str(HOSTILE / "loop_directive.pl"), cwd=tmp_path)
    assert loop.returncode == 2 and "loop_directive.pl:3" in loop.stderr
    init = crs("check", str(HOSTILE / "initialization2.pl"), cwd=tmp_path)
    assert init.returncode == 2 and "initialization2.pl:4:1: refused directive" in init.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_cli_trust_runs_own_code_but_halt_is_still_exit_2(tmp_path: Path) -> None:
    own = tmp_path / "own.pl"
    own.write_text(":- dynamic seen/1.\n:- assertz(seen(1)).\nmine :=> touch(d2).\n")
    refused = crs("reduce", "mine", str(own), "--json", cwd=tmp_path)
    assert refused.returncode == 2 and "own.pl:1:1: refused directive" in refused.stderr
    trusted = crs("reduce", "mine", str(own), "--json", "--trust", cwd=tmp_path)
    assert trusted.returncode == 0, trusted.stderr
    assert json.loads(trusted.stdout)["process"] == "mine"
    listed = crs("list", str(own), "--json", "--trust", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    assert "mine" in {e["name"] for e in json.loads(listed.stdout)["entries"]}
    assert crs("list", str(own), "--json", cwd=tmp_path).returncode == 2
    halting = tmp_path / "halting.pl"
    halting.write_text("mine2 :=> touch(d2).\n:- halt(0).\n")
    halted = crs("run", "mine2", str(halting), "--trust", "--json", cwd=tmp_path)
    assert halted.returncode == 2
    assert "halting.pl:2" in halted.stdout + halted.stderr


def test_repl_safe_consult_and_consult(tmp_path: Path) -> None:
    own = tmp_path / "own.pl"
    own.write_text(":- assertz(seen(7)).\nmine :=> touch(d2).\n")
    queries = (
        f"safe_consult('{HOSTILE / 'shell.pl'}').\n"
        f"safe_consult('{own}').\n"
        f"consult('{own}').\n"
        "seen(X).\n"
    )
    proc = subprocess.run([str(CRS), "repl", "--no-banner"], input=queries, capture_output=True,
                          text=True, timeout=120, cwd=tmp_path)
    out = proc.stdout + proc.stderr
    assert "shell.pl:4:1: refused directive" in out
    assert "own.pl:1:1: refused directive" in out
    assert "X = 7." in out  # consult/1 is SWI-Prolog's: it ran the directive
    assert sorted(p.name for p in tmp_path.iterdir()) == ["own.pl"]
