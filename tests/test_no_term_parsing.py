"""No Python code parses Prolog term text (issue 10): a ratchet over crs_py and sim.

Prolog hands Python structured data (JSON lists, codes); cutting term text at
``]``, stripping brackets or splitting arguments by hand is what this test
looks for. :data:`STILL_PARSING` lists the files that still do: none (the
last ones, outcome.py and live.py, now get fields from Prolog). A file that
starts to parse fails the test, and so would a listed file that no longer does.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: Signs of term-text parsing: cutting at "]", stripping brackets, matching a
#: term's functor by its text, splitting a term's arguments by hand.
PATTERN = re.compile(
    r"""split\(\s*["']\]["']\s*\)|strip\(\s*["']\[\]|index\(\s*["']\]["']\s*\)"""
    r"""|startswith\(\s*["'](?:error\(|skill_start\(|adjust\(|\[)"""
    r"""|\b_?split_args\(|\b_split_list\("""
)

#: Files that still parse term text (issue 10, typed messages across the bridge):
#: none. A file that starts to must get structured data from Prolog instead.
STILL_PARSING: set[str] = set()


def parsing_files() -> set[str]:
    """The files under crs_py/ and sim/ with a line that matches :data:`PATTERN`."""
    found = set()
    for path in sorted([*(ROOT / "crs_py").rglob("*.py"), *(ROOT / "sim").rglob("*.py")]):
        if any(PATTERN.search(line) for line in path.read_text(encoding="utf-8").splitlines()):
            found.add(path.relative_to(ROOT).as_posix())
    return found


def test_the_pattern_finds_the_old_state_cutting() -> None:
    assert PATTERN.search('rest = state[state.index("]") + 1 : -1]')
    assert PATTERN.search('parts = text.strip("[]").split(",")')
    assert PATTERN.search('if exc.term.startswith("error(syntax_error("):')
    assert not PATTERN.search('if rel.startswith(".."):')


def test_no_new_file_parses_term_text() -> None:
    found = parsing_files()
    assert found - STILL_PARSING == set(), "parses Prolog term text; get structured data instead"
    assert STILL_PARSING - found == set(), "no longer parses term text: take it off STILL_PARSING"
