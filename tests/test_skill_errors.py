"""Bad input stays bad input: skills that cannot run exit 2 with one line naming the skill and rule.

A rule set that reduces forever, a task whose targets do not exist
(``touch(d1)``: the work landmark has no range along d1), a task head with
unbound variables and a rule whose body leaves a variable unbound: each is
refused by the real ``crs run`` before anything moves, with exit status 2 and
one line that names the skill and its rule's file:line, never a raw Prolog term
(with ``--json``, stdout holds the one error object of the JSON contract instead of a result).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.helpers import crs

SKILLS = """\
loop(D) :=> loop(D).
spin(D) :=> twirl(D).
twirl(D) :=> spin(D).
bad :=> touch(_D).
"""


@pytest.fixture(scope="module")
def skill_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("skills") / "bad_skills.pl"
    path.write_text(SKILLS, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "task,fragments",
    [
        ("loop(d2)", ["skill loop(d2) reduces forever", "rule loop/1 at ", "bad_skills.pl:1"]),
        ("spin(d2)", ["skill spin(d2) reduces forever", "rule spin/1 at ", "bad_skills.pl:2"]),
        ("touch(d1)", ["skill touch(d1) (rule touch/1 at ", "skill_base.pl:",
                       "target work/contact along d1 does not exist"]),
        ("touch(D)", ["task touch(_) has unbound variables", "rule touch/1 at ", "skill_base.pl:"]),
        ("bad", ["skill bad (rule bad/0 at ", "bad_skills.pl:4", "touch(_) has unbound variables"]),
    ],
)
def test_skill_that_cannot_run_exits_2_with_one_line(skill_file: Path, task: str, fragments: list[str]) -> None:
    proc = crs("run", task, str(skill_file), "--json")
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln and not ln.startswith("pybullet build time")]
    assert len(lines) == 1, lines
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert "error(" not in lines[0] and "_G" not in lines[0]  # no raw Prolog term
    # Nothing ran, so no result: --json prints the one error object (crs_py/cli/jsonout.py).
    out = json.loads(proc.stdout)
    assert set(out) == {"error", "exit"} and out["exit"] == 2, out
    assert out["error"]["type"] == "SkillError" and lines[0].endswith(out["error"]["message"]), out
