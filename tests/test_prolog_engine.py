"""Tests of crs_py.prolog_engine against real SWI-Prolog (through pyswip).

The Prolog files used here are small ones written to tmp dirs, so the engine
is tested independently of the skill language.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path
from typing import Iterator

import pytest

from crs_py.errors import (
    CrsError,
    ParameterError,
    PrologError,
    SafetyStop,
    SkillFileError,
    UnknownSkillError,
)
from crs_py.prolog_engine import PrologEngine, Term, Text


@pytest.fixture()
def engine() -> Iterator[PrologEngine]:
    eng = PrologEngine("test engine")
    try:
        yield eng
    finally:
        eng.close()


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_values_round_trip(engine: PrologEngine) -> None:
    got = engine.once(
        'A = hello, S = "text", I = -42, F = 2.5, L = [1, x, "y", 0.5], N = [], '
        "C = f(a, 'B c'), V = _, Big = 12345678901"
    )
    assert got is not None
    assert got["A"] == "hello" and not isinstance(got["A"], Text)
    assert got["S"] == "text" and isinstance(got["S"], Text)
    assert got["I"] == -42 and isinstance(got["I"], int)
    assert got["F"] == 2.5 and isinstance(got["F"], float)
    assert got["L"] == [1, "x", "y", 0.5]
    assert got["N"] == []
    assert isinstance(got["C"], Term) and got["C"] == "f(a,'B c')"
    assert got["V"] is None
    assert got["Big"] == 12345678901


def test_call_inputs_and_outputs(engine: PrologEngine) -> None:
    assert engine.call("user", "atom_length", ["hello"], 1) == (5,)
    assert engine.call("user", "string_length", [Text("héllo")], 1) == (5,)
    assert engine.call("user", "sum_list", [[1, 2.5, 3]], 1) == (6.5,)
    assert engine.call("user", "length", [[]], 1) == (0,)
    assert engine.call("user", "atom_length", ["abc", 4], 0) is None
    assert engine.call("user", "atom_length", ["abc", 3], 0) == ()


def test_bad_python_value_is_refused(engine: PrologEngine) -> None:
    with pytest.raises(CrsError, match="cannot pass dict"):
        engine.call("user", "atom_length", [{"a": 1}], 1)  # type: ignore[list-item]


def test_prolog_error_carries_term_and_message(engine: PrologEngine) -> None:
    with pytest.raises(PrologError) as info:
        engine.call("user", "atom_length", [None], 1)
    assert info.value.term.startswith("error(instantiation_error")
    assert "not sufficiently instantiated" in str(info.value)


def test_prolog_error_fields_come_from_the_term_structure(engine: PrologEngine) -> None:
    """functor, kind, culprits, context and message are read from the term, not its text."""
    with pytest.raises(PrologError) as err:
        engine.call("user", "throw", [None], 0)  # an unbound ball: instantiation_error
    assert (err.value.functor, err.value.kind) == ("error", "instantiation_error")
    goal = "throw(error(domain_error(fsa_variant, f(x)), context(crs:crs_exec_open/3, 'no such variant')))"
    with pytest.raises(PrologError) as err:
        engine.once(goal)
    e = err.value
    assert (e.functor, e.kind, e.culprits) == ("error", "domain_error", ("fsa_variant", "f(x)"))
    assert e.context == ("crs", "crs_exec_open", 3) and e.message == "no such variant"
    with pytest.raises(PrologError) as err:
        engine.once("throw(stop(time_limit(5), '', 0))")
    assert (err.value.functor, err.value.kind, err.value.culprits) == ("stop", "time_limit", (5,))
    assert err.value.context is None and err.value.message is None


def test_unknown_procedure_is_an_error_not_a_failure(engine: PrologEngine) -> None:
    with pytest.raises(PrologError, match="existence_error\\(procedure"):
        engine.call("user", "no_such_predicate_xyz", [1], 0)


def test_existence_error_skill_maps_to_unknown_skill(engine: PrologEngine) -> None:
    with pytest.raises(UnknownSkillError) as info:
        engine.once("throw(error(existence_error(skill, fit(d9)), _))")
    assert info.value.name == "fit(d9)"
    with pytest.raises(UnknownSkillError) as info2:
        engine.once("throw(error(existence_error(skill, touch), _))")
    assert info2.value.name == "touch"


def test_existence_error_parameter_maps_to_parameter_error(engine: PrologEngine) -> None:
    with pytest.raises(ParameterError) as info:
        engine.once("throw(error(existence_error(parameter, gain_x), _))")
    assert info.value.key == "gain_x"


def test_foreign_predicate_outputs(engine: PrologEngine) -> None:
    engine.register_foreign("py_add", lambda a, b: a + b, 2, 1)
    engine.register_foreign("py_split", lambda x: (x, [x, x]), 1, 2)
    engine.register_foreign("py_even", lambda n: n % 2 == 0, 1, 0)
    assert engine.once("py_add(2, 3, X)") == {"X": 5}
    assert engine.once("py_add(2, 3, 6)") is None
    assert engine.once("py_split(a, X, Y)") == {"X": "a", "Y": ["a", "a"]}
    assert engine.once("py_even(4)") == {}
    assert engine.once("py_even(3)") is None
    with pytest.raises(CrsError, match="already registered"):
        engine.register_foreign("py_add", lambda a, b: a, 2, 1)


def test_python_exception_in_foreign_is_reraised_not_failure(engine: PrologEngine) -> None:
    stop = SafetyStop("force_limit", "|F| = 31 N > 30 N")

    def guarded(force: float) -> None:
        raise stop

    engine.register_foreign("py_guard", guarded, 1)
    with pytest.raises(SafetyStop) as info:
        engine.once("py_guard(31.0)")
    assert info.value is stop
    # Inside Prolog it is an ordinary error term that catch/3 sees.
    got = engine.once("catch(py_guard(1.0), error(python_exception(_, C, M), _), true)")
    assert got is not None and got["C"] == "SafetyStop"
    assert "force_limit" in str(got["M"])


def test_wrong_output_count_from_foreign_is_an_error(engine: PrologEngine) -> None:
    engine.register_foreign("py_pair", lambda x: (x,), 1, 2)
    with pytest.raises(CrsError, match="returned 1 value"):
        engine.once("py_pair(1, A, B)")


def test_nested_call_two_levels_deep(engine: PrologEngine, tmp_path: Path) -> None:
    """Prolog -> Python -> Prolog -> Python -> Prolog, with values at each level."""
    path = write(tmp_path, "nest.pl", """\
        outer(X, Y) :- py_level1(X, A), Y is A + 1.
        middle(X, Y) :- py_level2(X, B), Y is B * 10.
    """)
    engine.consult(path)
    depths: list[int] = []

    def level1(x: int) -> int:
        depths.append(engine.depth)
        got = engine.call("user", "middle", [x], 1)
        assert got is not None
        depths.append(engine.depth)
        # x is still this level's input after the inner call
        return int(got[0]) + x  # type: ignore[arg-type]

    def level2(x: int) -> int:
        depths.append(engine.depth)
        got = engine.once(f"Z is {x} * 2")
        assert got is not None
        return int(got["Z"])  # type: ignore[arg-type]

    engine.register_foreign("py_level1", level1, 1, 1)
    engine.register_foreign("py_level2", level2, 1, 1)
    assert engine.call("user", "outer", [3], 1) == (64,)  # (3*2*10 + 3) + 1
    assert depths == [1, 2, 1]
    assert engine.depth == 0
    assert engine.call("user", "outer", [1], 1) == (22,)  # usable again


def test_inner_prolog_error_propagates_as_the_same_term(
    engine: PrologEngine, tmp_path: Path
) -> None:
    path = write(tmp_path, "nest_err.pl", """\
        inner(S) :- throw(error(existence_error(skill, S), _)).
        outer(S) :- py_back(S).
        caught(S, Got) :- catch(outer(S), error(existence_error(skill, Got), _), true).
    """)
    engine.consult(path)
    seen: list[BaseException] = []

    def back(s: str) -> None:
        try:
            engine.call("user", "inner", [s], 0)
        except UnknownSkillError as exc:
            seen.append(exc)
            raise

    engine.register_foreign("py_back", back, 1)
    # Prolog code above the foreign predicate sees the original ISO term ...
    assert engine.call("user", "caught", ["wiggle"], 1) == ("wiggle",)
    # ... and uncaught, Python gets the very exception object of the inner call.
    with pytest.raises(UnknownSkillError) as info:
        engine.call("user", "outer", ["wobble"], 0)
    assert info.value is seen[-1] and info.value.name == "wobble"
    assert engine.depth == 0 and engine.once("X = 1") == {"X": 1}


def test_python_exception_at_the_inner_level_comes_out(
    engine: PrologEngine, tmp_path: Path
) -> None:
    path = write(tmp_path, "nest_py.pl", """\
        outer :- py_mid.
        middle :- py_stop.
    """)
    engine.consult(path)
    stop = SafetyStop("force_limit", "41 N > 40 N")

    def raise_stop() -> None:
        raise stop

    engine.register_foreign("py_mid", lambda: engine.call("user", "middle", [], 0), 0)
    engine.register_foreign("py_stop", raise_stop, 0)
    with pytest.raises(SafetyStop) as info:
        engine.call("user", "outer", [], 0)
    assert info.value is stop


def test_inner_error_handled_in_python_does_not_leak(engine: PrologEngine) -> None:
    def tolerant() -> int:
        with pytest.raises(PrologError):
            engine.once("X is foo + 1")
        return 7

    engine.register_foreign("py_tolerant", tolerant, 0, 1)
    assert engine.once("py_tolerant(X)") == {"X": 7}


def test_close_is_refused_inside_a_query(engine: PrologEngine) -> None:
    engine.register_foreign("py_close", engine.close, 0)
    with pytest.raises(CrsError, match="cannot be closed while a Prolog query is open"):
        engine.once("py_close")
    assert not engine.closed and engine.once("X = 1") == {"X": 1}


def test_consult_good_file(engine: PrologEngine, tmp_path: Path) -> None:
    path = write(tmp_path, "good.pl", """\
        colour(red).
        colour(green).
        """)
    engine.consult(path)
    assert engine.once("findall(C, colour(C), Cs)") == {"C": None, "Cs": ["red", "green"]}
    assert engine.files == [str(path.resolve())]


def test_syntax_error_names_file_line_column_and_unloads(
    engine: PrologEngine, tmp_path: Path
) -> None:
    path = write(tmp_path, "bad.pl", """\
        half_loaded(yes).
        ok(1).
        broken(a b).
        after(1).
        """)
    with pytest.raises(SkillFileError) as info:
        engine.consult(path)
    err = info.value
    assert err.file == str(path.resolve())
    assert err.line == 3
    assert err.column == 10
    assert "Operator expected" in err.detail
    assert f"{path.resolve()}:3:10" in str(err)
    # nothing of the file is left: its good clauses were unloaded too
    with pytest.raises(PrologError, match="existence_error"):
        engine.once("half_loaded(_)")
    assert engine.files == []


def test_warning_is_an_error_too(engine: PrologEngine, tmp_path: Path) -> None:
    path = write(tmp_path, "warn.pl", """\
        fine(1).

        lonely(X) :- true.
        """)
    with pytest.raises(SkillFileError) as info:
        engine.consult(path)
    assert info.value.line == 3
    assert "Singleton" in info.value.detail
    with pytest.raises(PrologError):
        engine.once("fine(_)")


def test_several_messages_are_all_kept(engine: PrologEngine, tmp_path: Path) -> None:
    path = write(tmp_path, "two.pl", "a(1 .\nb(X) :- true.\nc(\n")
    with pytest.raises(SkillFileError) as info:
        engine.consult(path)
    messages = info.value.messages  # type: ignore[attr-defined]
    assert len(messages) >= 2
    assert [m.line for m in messages][:2] == [1, 2]


def test_failed_directive_is_an_error(engine: PrologEngine, tmp_path: Path) -> None:
    path = write(tmp_path, "dir.pl", "p(1).\n:- fail.\n")
    with pytest.raises(SkillFileError) as info:
        engine.consult(path)
    assert info.value.line == 2


def test_reload_with_error_removes_old_version(engine: PrologEngine, tmp_path: Path) -> None:
    path = write(tmp_path, "re.pl", "v(1).\n")
    engine.consult(path)
    assert engine.once("v(X)") == {"X": 1}
    path.write_text("v(2).\nw(a b).\n")
    with pytest.raises(SkillFileError):
        engine.consult(path)
    with pytest.raises(PrologError):
        engine.once("v(_)")


def test_missing_file(engine: PrologEngine, tmp_path: Path) -> None:
    with pytest.raises(SkillFileError, match="no such file"):
        engine.consult(tmp_path / "nope.pl")


def test_other_thread_is_refused(engine: PrologEngine) -> None:
    errors: list[BaseException] = []

    def worker() -> None:
        try:
            engine.once("true")
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    assert len(errors) == 1 and isinstance(errors[0], CrsError)
    assert "one thread" in str(errors[0])
    assert engine.once("X = ok") == {"X": "ok"}


def test_one_engine_per_process_and_reopen(tmp_path: Path) -> None:
    path = write(tmp_path, "u.pl", "user_fact(1).\n")
    first = PrologEngine()
    try:
        first.consult(path)
        first.register_foreign("py_one", lambda: None, 0)
        with pytest.raises(CrsError, match="already open"):
            PrologEngine()
    finally:
        first.close()
    with pytest.raises(CrsError, match="closed"):
        first.once("true")
    with PrologEngine() as second:
        # the first engine's user file and foreign predicate are gone
        with pytest.raises(PrologError, match="existence_error"):
            second.once("user_fact(_)")
        with pytest.raises(PrologError, match="existence_error"):
            second.once("py_one")
        second.register_foreign("py_one", lambda: None, 0)
        assert second.once("py_one") == {}


def test_round_trip_and_callback_are_fast(engine: PrologEngine) -> None:
    engine.register_foreign("py_inc", lambda n: n + 1, 1, 1)
    n = 2000
    start = time.perf_counter()
    for i in range(n):
        engine.call("user", "succ", [i], 1)
    per_query = (time.perf_counter() - start) / n
    start = time.perf_counter()
    engine.once(f"forall(between(1, {n}, I), py_inc(I, _))")
    per_callback = (time.perf_counter() - start) / n
    # generous bounds (shared CI cores); measured ~3-10 us each on this machine
    assert per_query < 200e-6
    assert per_callback < 200e-6


STDIN_SCRIPT = """
import sys
from crs_py.prolog_engine import PrologEngine
from crs_py.errors import PrologError
e = PrologEngine()
print(e.once("read(X)"), flush=True)
try:
    e.once("trace, atom_length(_, _)")
except PrologError as exc:
    print("error", exc.term.split("(")[1], flush=True)
try:
    e.once("spy(atom_length/2), atom_length(_, _)")
except PrologError as exc:
    print("error again", flush=True)
print(e.once("nospyall, notrace, X = done"), flush=True)
"""


def test_errors_never_read_stdin_or_open_the_tracer() -> None:
    """A real child process whose stdin stays open: it must never block on it."""
    proc = subprocess.Popen(
        [sys.executable, "-c", STDIN_SCRIPT],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the Prolog engine blocked reading stdin")
    assert proc.returncode == 0, err
    lines = out.splitlines()
    assert lines[0] == "{'X': 'end_of_file'}"
    assert lines[1] == "error instantiation_error,context"
    assert lines[2] == "error again"
    assert lines[3] == "{'X': 'done'}"
