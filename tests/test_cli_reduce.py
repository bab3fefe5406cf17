"""``crs reduce`` through real processes against the real skill language.

``test_format_tree_*`` feeds a hand-written tree to the formatter to test
its layout logic alone.
"""

from __future__ import annotations

import json
from pathlib import Path

from typing import Any

from crs_py.cli.reduce_cmd import format_tree
from tests.helpers import REPO, crs, one_json

SKILL_BASE = REPO / "prolog" / "skill_base.pl"


def test_peg_in_hole_tree_shows_skills_and_rule_locations() -> None:
    proc = crs("reduce", "peg_in_hole")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("peg_in_hole")
    text = proc.stdout
    for skill in ("touch(d2)", "fit(d1,d2)", "insert(d2)", "approach_to(d2)",
                  "keep_to_leave(d2)", "position_to_s(d2)"):
        assert skill in text.replace(" ", ""), skill
    assert "skill_base.pl:" in text  # rules carry their file:line
    assert any(line.startswith(("├─", "└─")) for line in lines[1:])


def _rule_line(head: str) -> int:
    """The line of skill_base.pl whose rule starts with ``head``, read from the file."""
    lines = SKILL_BASE.read_text(encoding="utf-8").splitlines()
    return next(i for i, line in enumerate(lines, 1) if line.startswith(head))


def _shape(node: dict[str, Any]) -> tuple[Any, ...]:
    return (node["process"], node["kind"], tuple(_shape(c) for c in node["children"]))


def test_json_tree() -> None:
    """touch(d2) reduces as skill_base.pl writes it, each rule node at its own line."""
    proc = crs("reduce", "touch(d2)", "--json")
    assert proc.returncode == 0, proc.stderr
    tree = one_json(proc.stdout)

    def cs(name: str, pos: str, force: str, product: str) -> tuple[Any, ...]:
        prims = ((pos, "primitive", ()), (force, "primitive", ()))
        if product == "pf":
            return (name, "control_skill", ((f"{pos}*{force}", "product", prims),))
        return (name, "control_skill", ((f"{force}*{pos}", "product", prims[::-1]),))

    assert _shape(tree) == ("touch(d2)", "skill", (("approach_to(d2)>>touch_to(d2)", "concatenation", (
        cs("approach_to(d2)", "position_to_s(d2)", "force_check(d2)", "pf"),
        cs("touch_to(d2)", "position_check(d2)", "force_to_s(d2)", "pf"),
    )),))
    assert Path(tree["file"]).resolve() == SKILL_BASE.resolve()
    assert tree["line"] == _rule_line("touch(D) :=>")
    assert [c["line"] for c in tree["children"][0]["children"]] == [
        _rule_line("approach_to(D) :=>"), _rule_line("touch_to(D) :=>")]


def test_user_rule_with_its_file_and_line(tmp_path: Path) -> None:
    mine = tmp_path / "mine.pl"
    mine.write_text("% my skills\n\nmy_touch(D) :=> approach_to(D) >> touch_to(D).\n")
    proc = crs("reduce", "my_touch(d2)", str(mine), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    first = proc.stdout.splitlines()[0]
    assert first.startswith("my_touch(d2)")
    assert "mine.pl:3" in first


def test_unknown_task_exits_2() -> None:
    proc = crs("reduce", "make_coffee")
    assert proc.returncode == 2
    assert "make_coffee" in proc.stderr


def test_syntax_error_exits_2_with_file_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pl"
    bad.write_text("ok_skill :=> touch(d2).\nbroken :=> touch(d2) >> .\n")
    proc = crs("reduce", "peg_in_hole", str(bad))
    assert proc.returncode == 2
    assert f"{bad.resolve()}:2:" in proc.stderr
    assert proc.stdout == ""


def test_format_tree_layout() -> None:
    tree = {"process": "t", "kind": "task", "file": "/w/a.pl", "line": 4, "children": [
        {"process": "s1", "kind": "skill", "children": [
            {"process": "p", "kind": "primitive", "children": []}]},
        {"process": "s2", "kind": "skill", "file": "/w/b.pl", "line": 9, "children": []},
    ]}
    text = format_tree(tree, "/w")
    assert text.splitlines() == [
        "t  [task]  a.pl:4",
        "├─ s1  [skill]",
        "│  └─ p  [primitive]",
        "└─ s2  [skill]  b.pl:9",
    ]
