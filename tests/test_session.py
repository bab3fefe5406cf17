"""Tests of crs_py.session.Session with real SWI-Prolog.

Tests using the ``session``/``stand_in`` fixtures fake the skill language:
they load a small stand-in library (module ``crs_stand_in``, written to a tmp
dir) to test the Session's own logic (JSON decoding, error mapping,
lifetime) independently of it. The tests at the end run the real library
from ``crs_py.prolog``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Iterator

import pytest

from crs_py.errors import (
    CrsError,
    ParameterError,
    PrologError,
    SkillFileError,
    UnknownSkillError,
)
from crs_py.prolog_engine import PrologEngine
from crs_py.session import LIBRARY_FILE, Session, library_dir

STAND_IN = """\
:- module(crs_stand_in, [op(1200, xfx, :=>), op(550, xfy, >>)]).
:- dynamic param/2, user:rule_seen/1, active/0.
param(gain, 1.0).
crs_fsa_json(Name, Variant, Json) :-
    must_be(oneof([new, legacy]), Variant),
    term_string(T, Name),
    (   T == approach_to
    ->  format(atom(Json), '{"name":"~w","variant":"~w","states":10}', [Name, Variant])
    ;   throw(error(existence_error(skill, T), _))
    ).
crs_reduce_json(Task, Json) :-
    term_string(T, Task),
    (   user:rule_seen(T)
    ->  format(atom(Json), '{"process":"~w","kind":"skill","children":[]}', [Task])
    ;   throw(error(existence_error(skill, T), _))
    ).
crs_kb_json(Json) :-
    param(gain, G),
    format(atom(Json), '{"gain":~w}', [G]).
kb_reset :- retractall(param(_, _)), assertz(param(gain, 1.0)).
kb_set_param(K, V) :-
    (   param(K, _)
    ->  must_be(number, V), retractall(param(K, _)), assertz(param(K, V))
    ;   throw(error(existence_error(parameter, K), _))
    ).
:- multifile user:term_expansion/2.
user:term_expansion((H :=> _), user:rule_seen(H)) :- crs_stand_in:active.
"""


@pytest.fixture(scope="module")
def stand_in_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("stand_in") / "crs_stand_in.pl"
    path.write_text(STAND_IN)
    return path


@pytest.fixture()
def stand_in(stand_in_file: Path) -> Iterator[Path]:
    """The stand-in library, active for one test.

    A library stays loaded for the whole process, so its term-expansion hook
    only acts while ``crs_stand_in:active`` holds; afterwards it is retracted
    and the real skill language loads and reads ``:=>`` rules undisturbed.
    """
    yield stand_in_file
    with PrologEngine("deactivate stand-in") as engine:
        engine.once("retractall(crs_stand_in:active)")


def open_stand_in(stand_in: Path, files: tuple[Path, ...] = ()) -> Session:
    session = Session(library=stand_in, api_module="crs_stand_in")
    try:
        session.once("( crs_stand_in:active -> true ; assertz(crs_stand_in:active) )")
        for path in files:
            session.consult(path)
    except BaseException:
        session.close()
        raise
    return session


@pytest.fixture()
def session(stand_in: Path) -> Iterator[Session]:
    with open_stand_in(stand_in) as s:
        yield s


def test_library_dir_finds_the_package_data(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("CRS_PROLOG_DIR", raising=False)
    path = library_dir()
    assert (path / "fsa.pl").is_file()


def test_library_dir_override_must_hold_crs_pl(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CRS_PROLOG_DIR", str(tmp_path))
    with pytest.raises(CrsError, match="no crs.pl"):
        library_dir()


_PROBE_CHILD = """
from crs_py.session import Session
with Session() as s:
    print(s.call("knowledge_base", "crs_qlf_probe", [], 1)[0])
"""


def test_quick_load_files_are_written_and_never_used_stale(tmp_path: Path) -> None:
    """The library's .qlf files: written beside the sources at the first load,
    used when up to date, and never when a source is newer (a real child
    process each time: the library loads once per process)."""
    lib = tmp_path / "prolog"
    shutil.copytree(library_dir(), lib, ignore=shutil.ignore_patterns("*.qlf"))
    source = lib / "knowledge_base.pl"
    original = source.read_text()
    source.write_text(original + "crs_qlf_probe(1).\n")
    env = {**os.environ, "CRS_PROLOG_DIR": str(lib)}

    def probe() -> str:
        out = subprocess.run([sys.executable, "-c", _PROBE_CHILD], capture_output=True, text=True,
                             env=env, timeout=120, cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        assert out.stderr == ""  # no message about the quick-load files
        return out.stdout.strip()

    assert probe() == "1"
    qlf = lib / "knowledge_base.qlf"
    assert qlf.is_file() and (lib / "crs.qlf").is_file() and (lib / "fsa.qlf").is_file()
    assert probe() == "1"  # now from the quick-load files
    source.write_text(original + "crs_qlf_probe(2).\n")
    earlier = source.stat().st_mtime - 10.0
    os.utime(qlf, (earlier, earlier))  # the .qlf is older than its source
    assert probe() == "2"  # the newer source, not the stale .qlf
    assert qlf.stat().st_mtime >= source.stat().st_mtime  # and the .qlf was written again


_LIMIT_CHILD = """
import sys
from crs_py.session import Session
with Session() as s:
    s.reduce("peg_in_hole")
    print(s.call("user", "current_module", ["time"]) is not None)
    s.consult(sys.argv[1])
    s.reduce("peg_in_hole")
    print(s.call("user", "current_module", ["time"]) is not None)
"""


def test_the_query_time_limit_starts_with_user_code(tmp_path: Path) -> None:
    """The built-in library alone answers without the time limit (and without loading
    SWI-Prolog's library(time)); after a consulted file, the limit applies."""
    mine = tmp_path / "mine.pl"
    mine.write_text("my_touch(D) :=> approach_to(D) >> touch_to(D).\n")
    env = {k: v for k, v in os.environ.items() if k != "CRS_PROLOG_DIR"}
    out = subprocess.run([sys.executable, "-c", _LIMIT_CHILD, str(mine)], capture_output=True,
                         text=True, env=env, timeout=120, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "True"]


def test_fsa_json_is_decoded(session: Session) -> None:
    got = session.fsa("approach_to", "legacy")
    assert got == {"name": "approach_to", "variant": "legacy", "states": 10}


def test_unknown_name_and_bad_input(session: Session) -> None:
    with pytest.raises(UnknownSkillError) as info:
        session.fsa("fly_to(d1)")
    assert info.value.name == "fly_to(d1)"
    with pytest.raises(ParameterError, match="variant"):
        session.fsa("approach_to", "older")
    with pytest.raises(ParameterError, match="not a Prolog term"):
        session.fsa("fit(d1,")


def test_user_rules_and_reduce(session: Session, tmp_path: Path) -> None:
    skills = tmp_path / "mine.pl"
    skills.write_text("my_touch(D) :=> approach_to(D) >> touch_to(D).\n")
    with pytest.raises(UnknownSkillError):
        session.reduce("my_touch(d2)")
    session.consult(skills)
    assert session.reduce("my_touch(d2)")["process"] == "my_touch(d2)"
    assert session.files == [str(skills.resolve())]


def test_kb_params(session: Session) -> None:
    assert session.kb() == {"gain": 1.0}
    session.kb_set_param("gain", 2.5)
    assert session.kb() == {"gain": 2.5}
    with pytest.raises(ParameterError) as info:
        session.kb_set_param("no_such", 1)
    assert info.value.key == "no_such"
    with pytest.raises(ParameterError, match="gain"):
        session.kb_set_param("gain", "high")


def test_bad_file_in_constructor_closes_the_session(stand_in: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.pl"
    bad.write_text("good(1).\nbad(X :=> y.\n")
    with pytest.raises(SkillFileError) as info:
        Session([bad], library=stand_in, api_module="crs_stand_in")
    assert info.value.line == 2 and info.value.file == str(bad.resolve())
    # the failed Session released the engine: a new one opens
    with open_stand_in(stand_in) as s:
        with pytest.raises(PrologError, match="existence_error"):
            s.once("good(_)")


def test_second_session_refused_and_reopen_resets(stand_in: Path, tmp_path: Path) -> None:
    skills = tmp_path / "mine.pl"
    skills.write_text("my_skill :=> approach_to(d1).\n")
    first = open_stand_in(stand_in, (skills,))
    try:
        first.kb_set_param("gain", 9.0)
        with pytest.raises(CrsError, match="already open"):
            open_stand_in(stand_in)
    finally:
        first.close()
    first.close()  # idempotent
    with pytest.raises(CrsError, match="closed"):
        first.fsa("approach_to")
    with open_stand_in(stand_in) as second:
        with pytest.raises(UnknownSkillError):
            second.reduce("my_skill")  # the user file was unloaded
        assert second.kb() == {"gain": 1.0}  # kb_reset/0 ran at open


def test_real_library_loads_and_answers() -> None:
    """The real skill language from crs_py.prolog (no stand-in)."""
    if not (library_dir() / LIBRARY_FILE).is_file():
        pytest.fail(f"{LIBRARY_FILE} is missing from {library_dir()}")
    with Session() as s:
        assert s.fsa("approach_to")["states"] == 10
        assert s.fsa("approach_to", "legacy")["states"] == 16
        assert s.fsa("fit(d1,d2)")["states"] == 100
        with pytest.raises(UnknownSkillError):
            s.fsa("no_such_skill(d1)")
        tree = s.reduce("peg_in_hole")
        # The task's three skills, in order, each at its rule's line in skill_base.pl.
        base = library_dir() / "skill_base.pl"
        lines = base.read_text(encoding="utf-8").splitlines()
        at = {ln.split(" :=>")[0]: i for i, ln in enumerate(lines, 1) if " :=>" in ln}
        assert (tree["process"], tree["line"]) == ("peg_in_hole", at["peg_in_hole"])
        [seq] = tree["children"]
        assert (seq["process"], seq["kind"]) == ("touch(d2)>>fit(d1,d2)>>insert(d2)", "concatenation")
        assert [(c["process"], c["kind"], c["line"]) for c in seq["children"]] == [
            ("touch(d2)", "skill", at["touch(D)"]), ("fit(d1,d2)", "skill", at["fit(D1, D2)"]),
            ("insert(d2)", "skill", at["insert(D)"])]
        assert [g["process"] for g in seq["children"][2]["children"]] == ["push_to(d2)"]


def test_real_library_with_user_rule(tmp_path: Path) -> None:
    skills = tmp_path / "mine.pl"
    skills.write_text(textwrap.dedent("""\
        my_touch(D) :=> approach_to(D) >> touch_to(D).
        """))
    with Session([skills]) as s:
        tree = s.reduce("my_touch(d2)")
        assert "my_touch" in str(tree["process"])
        assert tree["file"] == str(skills.resolve()) and tree["line"] == 1
