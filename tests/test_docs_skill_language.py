"""Every example of docs/skill-language.md, run as it stands.

The Prolog code blocks are taken out of the document: the user's skill file
runs in the simulator, the built-in rules are compared with the skill base,
the ``?- reduce`` and ``?- dry_run`` queries run in SWI-Prolog and their
results are checked against what the document says. The inline examples
(``fsa_transition(...)`` gives ..., the error terms, the API table) are listed
below with the text they are quoted by, which must be in the document, and
all run in one real ``swipl`` process. The approach-side block is the skill
file that tests/test_approach_side.py runs in the simulator, and the error
messages are the ones tests/test_skill_errors.py gets from ``crs run``.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

from tests.helpers import REPO, crs
from tests.test_approach_side import PEG3

DOC = REPO / "docs" / "skill-language.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```prolog\n(.*?)```", TEXT, flags=re.S)


def _swipl(goals: list[tuple[str, str]], tmp_path: Path, files: dict[str, str] | None = None) -> str:
    """Run each (name, goal) in one swipl with crs.pl loaded; 'PASS name' or 'FAIL name' lines."""
    for name, text in (files or {}).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lines = [":- use_module('%s')." % (REPO / "prolog" / "crs.pl").as_posix(),
             ":- use_module(library(http/json))."]
    # Each goal on a copy: the goals of one clause share variable names, not bindings.
    lines.append("check(Name, Goal0) :- copy_term(Goal0, Goal), "
                 "( catch(Goal, E, (print_message(error, E), fail)) "
                 "-> format('PASS ~w~n', [Name]) ; format('FAIL ~w~n', [Name]) ).")
    body = ",\n    ".join(f"check({name}, ({goal}))" for name, goal in goals)
    lines.append(f"main :-\n    {body}.")
    script = tmp_path / "doc_examples.pl"
    script.write_text("\n".join(lines) + "\n", encoding="utf-8")
    proc = subprocess.run(["swipl", "-q", "-g", "main", "-t", "halt", str(script)],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path,
                          stdin=subprocess.DEVNULL)
    return proc.stdout + proc.stderr


def test_the_document_has_its_blocks() -> None:
    assert len(BLOCKS) == 5
    assert "press_to(D) :=> position_check(D) * force_to_m(D)." in BLOCKS[0]
    assert BLOCKS[4] == PEG3  # the approach-side example is what test_approach_side runs


def test_user_skill_file_example_runs_in_the_simulator(tmp_path: Path) -> None:
    path = tmp_path / "my.pl"
    path.write_text(BLOCKS[0], encoding="utf-8")
    proc = crs("run", "my_task", str(path), "--json", "--seed", "1", timeout=240.0)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["success"] and out["reason"]["text"] == "inserted"
    finals = {s["process"]: s["final"]["text"] for s in out["steps"]}
    assert finals["press_to(d2)"] == "[d2-[m,s]]"  # as the text after the block says


def test_builtin_rules_are_the_skill_base(tmp_path: Path) -> None:
    rules = [r.strip().rstrip(".") for r in BLOCKS[1].strip().splitlines()]
    assert len(rules) == 4
    goals = []
    for k, rule in enumerate(rules):
        head, body = (part.strip() for part in rule.split(":=>"))
        goals.append((f"rule{k}", f"skill_lang:skill_rule(H, B, F, _), H = {head}, B =@= ({body}), "
                                  f"sub_atom(F, _, _, 0, 'skill_base.pl')"))
    out = _swipl(goals, tmp_path)
    assert out.count("PASS") == 4, out


def test_reduce_example(tmp_path: Path) -> None:
    assert BLOCKS[2].startswith("?- reduce(touch(d2), T).")
    lines = [int(n) for n in re.findall(r"skill_base\.pl':(\d+)", BLOCKS[2])]
    assert len(lines) == 2
    goal = (
        "reduce(touch(d2), T), "
        f"T = node(touch(d2), skill, F1:{lines[0]}, "
        "[node(approach_to(d2)>>touch_to(d2), concatenation, none, "
        f"[node(approach_to(d2), control_skill, F2:{lines[1]}, "
        "[node(position_to_s(d2)*force_check(d2), product, none, "
        "[node(position_to_s(d2), primitive, builtin, []), node(force_check(d2), primitive, builtin, [])])]), "
        "node(touch_to(d2), control_skill, _, _)])]), "
        "sub_atom(F1, _, _, 0, 'skill_base.pl'), F1 == F2"
    )
    out = _swipl([("reduce_touch", goal)], tmp_path)
    assert "PASS reduce_touch" in out, out


def test_dry_run_example(tmp_path: Path) -> None:
    # the block's query prints the ticks of this dry run (its output is compared by
    # tests/test_docs.py); here the run itself is checked tick by tick
    found = re.search(r"dry_run\(touch\(d2\), new,.*?\]\], T\)", BLOCKS[3], re.DOTALL)
    assert found, BLOCKS[3]
    goal = found.group(0)
    checks = (
        f"{goal}, last(T, result(success)), "
        "member(tick(1, _, _, [d2-[l,m]], [d2-cmd(position, down, _)], _), T), "
        "member(tick(2, _, _, [d2-[msl,msl]], [d2-cmd(position, hold, _)], _), T), "
        "member(tick(3, _, _, [d2-[l,s]], [d2-cmd(force, up, _)], E3), T), "
        "memberchk(ev(3, switch(approach_to(d2), touch_to(d2), [d2-[l,s]])), E3), "
        "member(tick(4, _, _, [d2-[msl,msl]], _, _), T), "
        "member(tick(5, _, _, [d2-[s,s]], _, E5), T), memberchk(ev(5, success(touch(d2))), E5), "
        "memberchk(ev(5, done(success)), E5)"
    )
    out = _swipl([("dry_run_touch", checks)], tmp_path)
    assert "PASS dry_run_touch" in out, out


#: (name, the text the document quotes it by, goal that checks it).
INLINE: list[tuple[str, str, str]] = [
    ("ops", "`a(D1) * b(D2) >> c(D1) * b(D2)` is\n`(a(D1) * b(D2)) >> (c(D1) * b(D2))`",
     "term_string(A, \"a(D1) * b(D2) >> c(D1) * b(D2)\", [module(crs)]), "
     "term_string(B, \"(a(D1) * b(D2)) >> (c(D1) * b(D2))\", [module(crs)]), A =@= B"),
    ("fsa_transition", "`fsa_transition(new, position_to_s, m, suit, S, O)` gives\n`S = msl, O = hold`",
     "fsa_transition(new, position_to_s, m, suit, S, O), S == msl, O == hold"),
    ("cs_step_new", "`cs_step(new, position_to_s, force_check, [l,m], in(suit,more), S, O)` gives\n"
     "  `S = [msl,msl], O = out(hold,hold)`",
     "product:cs_step(new, position_to_s, force_check, [l,m], in(suit,more), S, O), "
     "S == [msl,msl], O == out(hold,hold)"),
    ("cs_step_legacy", "in legacy `S = [msl,m]`",
     "product:cs_step(legacy, position_to_s, force_check, [l,m], in(suit,more), S, _), S == [msl,m]"),
    ("state_count", "`product_state_count(new, [prims(position_to_s, force_check)], N)` gives `N = 10`",
     "product:product_state_count(new, [prims(position_to_s, force_check)], N), N == 10"),
    ("clearance", "`kb_set_param(clearance_mm, 0.3)` makes the hole 10.3 mm",
     "kb_set_param(clearance_mm, 0.3), knowledge_base:functional_element(part_a, hole, hole, A), "
     "memberchk(side_mm(S), A), kb_reset, abs(S - 10.3) < 1e-9"),
    ("kb_param_error", "`existence_error(kb_param, Key)`",
     "catch(kb_set_param(colour, 1), error(existence_error(kb_param, colour), _), true)"),
    ("positive_error", "`domain_error(positive, -1)`",
     "catch(kb_set_param(clearance_mm, -1), error(domain_error(positive, -1), _), true)"),
    ("unknown_skill", "`existence_error(skill, wiggle(d2))`",
     "catch(reduce(wiggle(d2), _), error(existence_error(skill, wiggle(d2)), _), true)"),
    ("bad_direction", "`domain_error(direction, d7)`",
     "catch(reduce(position_to_s(d7), _), error(domain_error(direction, d7), _), true)"),
    ("loop", "'skill loop(d2) reduces forever (loop(d2) repeats, rule loop/1 at my.pl:1)",
     "consult('my.pl'), catch(reduce(loop(d2), _), error(resource_error(reduction_depth), context(_, M)), true), "
     "sub_atom(M, 0, _, _, 'skill loop(d2) reduces forever (loop(d2) repeats, rule loop/1 at '), "
     "sub_atom(M, _, _, _, 'my.pl:1): depth limit 64 exceeded (loop(d2) -> loop(d2) ->')"),
    ("unbound_body", "'skill bad (rule bad/0 at my.pl:2): its body touch(_) has unbound variables",
     "catch(reduce(bad, _), error(instantiation_error, context(_, M)), true), "
     "sub_atom(M, 0, _, _, 'skill bad (rule bad/0 at '), "
     "sub_atom(M, _, _, _, 'my.pl:2): its body touch(_) has unbound variables')"),
    ("unbound_head", "'task touch(_) has unbound variables (rule touch/1 at .../skill_base.pl:56)",
     "catch(skill_lang:process_plan(touch(_), _), error(instantiation_error, context(_, M)), true), "
     "sub_atom(M, 0, _, _, 'task touch(_) has unbound variables (rule touch/1 at '), "
     "sub_atom(M, _, _, _, 'skill_base.pl:56)')"),
    ("missing_target", "`skill touch(d1) (rule touch/1 at .../skill_base.pl:56): its target work/contact\n"
     "along d1 does not exist",
     "catch(exec_start(touch(d1), new, _), error(existence_error(landmark_range, work-d1), context(_, M)), true), "
     "sub_atom(M, 0, _, _, 'skill touch(d1) (rule touch/1 at '), "
     "sub_atom(M, _, _, _, 'skill_base.pl:56): its target work/contact along d1 does not exist')"),
    ("approach_points", "`[14.1, 0, 10]` for `'+x'`, `[0, -12.6, 10]`\n  for `'-y'`",
     "knowledge_base:landmark(approach, [14.1, 0.0, 10.0], _), kb_set_param(approach_side, '-y'), "
     "knowledge_base:landmark(approach, [X, Y, Z], _), kb_reset, X == 0.0, abs(Y + 12.6) < 1e-9, Z == 10.0"),
    ("fsa_json", "`crs_fsa_json('fit(d1,d2)', new, J)`: kind product, states 100",
     "crs_fsa_json('fit(d1,d2)', new, J), atom_json_dict(J, D, []), get_dict(kind, D, \"product\"), get_dict(states, D, 100)"),
    ("reduce_json", "`crs_reduce_json(peg_in_hole, J)`: `{\"process\":\"peg_in_hole\",\"kind\":\"task\","
     "\"file\":\".../skill_base.pl\",\"line\":72",
     "crs_reduce_json(peg_in_hole, J), atom_json_dict(J, D, []), get_dict(kind, D, \"task\"), get_dict(line, D, 72)"),
    ("dry_run_json", "ScriptText `'[[d2-in(less,more)], ...]'`",
     "crs_dry_run_json('touch(d2)', new, '[[d2-in(less,more)], [d2-in(less,suit)], [d2-in(less,suit)], "
     "[d2-in(suit,suit)], [d2-in(suit,suit)]]', J), atom_json_dict(J, D, []), get_dict(success, D, true)"),
    ("exec", "`crs_exec_open(peg_in_hole, new, Id)`, Id an integer",
     "crs_exec_open(peg_in_hole, new, Id), integer(Id), crs_input_code([d2], [less], [more], C), "
     "crs_exec_step(Id, C, [1, running, ''|_]), crs_exec_close(Id)"),
    ("force_ranges", "`crs_task_force_ranges(peg_in_hole, Rows)`",
     "crs_task_force_ranges(peg_in_hole, Rows), Rows = [[S, D, Lo, Hi]|_], atom(S), atom(D), Lo < Hi"),
    ("parse", "`'fit'` gives `fit(d1,d2)`, `'touch'` gives `touch(d2)`",
     "crs_parse_process(fit, P1), P1 == fit(d1,d2), crs_parse_process(touch, P2), P2 == touch(d2)"),
    ("time_limit", "`crs_time_limit('touch_to(d2)', S)`",
     "( crs_time_limit('touch_to(d2)', S) -> number(S) ; true )"),
]


@pytest.mark.parametrize("name,quoted,goal", INLINE, ids=[n for n, _, _ in INLINE])
def test_inline_example_is_in_the_document(name: str, quoted: str, goal: str) -> None:
    assert quoted in TEXT, f"{name}: the document no longer says {quoted!r}"


def test_inline_examples_run(tmp_path: Path) -> None:
    files = {"my.pl": "loop(D) :=> loop(D).\nbad :=> touch(_D).\n"}
    out = _swipl([(name, goal) for name, _, goal in INLINE], tmp_path, files)
    failed = [ln for ln in out.splitlines() if ln.startswith("FAIL")]
    assert not failed and out.count("PASS") == len(INLINE), out


#: The load errors of section 1: (what the document quotes, file text, line, what the error says).
LOAD_ERRORS = [
    ("`permission_error(modify, skill, touch/1)` (\"rule touch/1 already defined at\n  .../skill_base.pl:56\")",
     "touch(D) :=> approach_to(D).\n", 1, "rule touch/1 already defined at"),
    ("`permission_error(modify, primitive, force_check/1)`",
     "force_check(D) :=> position_check(D).\n", 1, "primitive `force_check/1'"),
    ("`domain_error(control_mode, velocity)`",
     "x(D) :=> position_to_s(D) * force_check(D).\ncontrol_skill(x(_), velocity, [], [], []).\n", 2,
     "`control_mode' expected, found `velocity'"),
    ("`domain_error(state_set, [[s,q]])`",
     "y(D) :=> position_to_s(D) * force_check(D).\ncontrol_skill(y(_), force, [[s,q]], [], []).\n", 2,
     "`state_set' expected, found `[[s,q]]'"),
    ("`domain_error(skill_goal, G)`", "skill_goal(touch(_), bad).\n", 1, "`skill_goal' expected"),
]


@pytest.mark.parametrize("quoted,text,line,says", LOAD_ERRORS, ids=["clash", "primitive", "mode", "set", "goal"])
def test_load_errors_name_file_and_line(tmp_path: Path, quoted: str, text: str, line: int, says: str) -> None:
    from crs_py.errors import SkillFileError
    from crs_py.session import Session

    assert quoted in TEXT
    path = tmp_path / "user.pl"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SkillFileError) as info:
        Session([path]).close()
    assert info.value.line == line and says in str(info.value)
    assert str(path) in str(info.value)
