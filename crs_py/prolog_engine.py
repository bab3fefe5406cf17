"""The one gateway to SWI-Prolog: calls, consults and foreign predicates.

This is the only module of crs that imports pyswip. It talks to SWI-Prolog's
foreign language interface directly (through the ctypes handles pyswip
exposes) instead of through ``pyswip.Prolog.query``, for three reasons:

* speed: a call goes straight to a cached predicate handle with its
  arguments put into term references, with no goal text to parse, so the
  per-control-tick round trip stays in the tens of microseconds;
* errors: an exception raised in Prolog comes back as a Python exception
  mapped on its ISO error term (:class:`~crs_py.errors.UnknownSkillError`,
  :class:`~crs_py.errors.ParameterError`, :class:`~crs_py.errors.PrologError`),
  and a Python exception raised inside a foreign predicate becomes a Prolog
  error (``PL_raise_exception``), never a silent failure, and is re-raised as
  the original Python object when it reaches the calling query;
* loading: every message of kind error or warning printed while a file is
  consulted is captured by a ``user:message_hook/3`` clause with its
  file:line:column, and a file with any such message is unloaded again
  before :class:`~crs_py.errors.SkillFileError` is raised. A file is
  loaded either trusted (as SWI-Prolog consults it) or safely (read as data
  and checked by ``safe_load.pl`` before anything runs); either way a time
  limit and Ctrl-C stop a load that does not end, at the file and line it
  was running;
* halt: ``halt/0,1`` called while a query of the engine runs (outside the
  interactive toplevel) is cancelled by an ``at_halt/1`` hook and the query
  ends with :class:`~crs_py.errors.HaltError`: an embedded Prolog that
  halts would end the Python process.

Data exchanged with Prolog is flat: Python ``str`` is a Prolog atom,
:class:`Text` a Prolog string, ``int`` an integer, ``float`` a float, and a
``list``/``tuple`` of these a Prolog list. Results come back the same way;
``[]`` is an empty list, an unbound variable is ``None`` and any compound
term is returned as :class:`Term`, its ``writeq/1`` text.

The Prolog engine is process-global (pyswip initialises one when it is
imported), so :class:`PrologEngine` enforces the rules that make that safe:

* at most one open engine object per process; the marker lives in the Prolog
  database itself (``crs_bridge:engine_open/1``), not in Python module state;
* every call comes from the thread that opened the engine; another thread
  gets a :class:`~crs_py.errors.CrsError` before anything touches Prolog;
* calls nest, strictly: a foreign predicate may call back into Prolog (the
  scheduler that ``run/2`` of the REPL starts calls the executor once per
  control tick). Each call opens its own foreign frame and query inside the
  running one and closes both before it returns, so only the innermost query
  is ever active, and it is the only one touched. A Prolog error of an inner
  call that Python does not handle is raised again in the outer query as the
  *same* Prolog term (kept with ``PL_record``), so ``existence_error(skill,
  S)`` stays itself across any depth; :meth:`close` is refused while a
  query is open;
* the flag ``debug_on_error`` is false, queries run with ``PL_Q_NODEBUG``,
  the tracer's interception hook answers ``continue`` instead of prompting
  and Prolog's ``user_input`` is an empty stream, so no Prolog error can
  open the tracer or read the process's standard input. The one exception
  is :meth:`PrologEngine.toplevel`, which hands the terminal to SWI-Prolog's
  own toplevel on purpose and restores all of this when it returns.

Closing the engine unloads the files it consulted and removes the foreign
predicates it registered; a later engine in the same process starts from the
libraries that stay loaded.
"""

from __future__ import annotations

import contextlib
import importlib.resources
import ctypes
import itertools
import os
import re
import signal
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence, Union

import pyswip  # noqa: F401  (importing it initialises the Prolog engine)
from pyswip import core as _pl

from crs_py.errors import (
    CrsError,
    HaltError,
    InputError,
    ParameterError,
    PrologError,
    SkillFileError,
    UnknownSkillError,
)


_VAR = re.compile(r"(?<![A-Za-z0-9_'])_(?:G|_)?[0-9]+\b")


def hide_variables(text: str) -> str:
    """``text`` with Prolog's internal variable names (``_3194``, ``_G12``) shown as ``_``.

    For the messages of Prolog exceptions, whose texts the C API writes
    (``PL_get_nchars`` with ``CVT_WRITEQ``, SWI-Prolog's message text), so no
    write option names the variables; a variable that occurs more than once is
    named ``_A``, ``_B``... so that sharing stays visible. A display rewrite:
    nothing is read from the text.
    """
    names = _VAR.findall(text)
    repeated = sorted({n for n in names if names.count(n) > 1}, key=names.index)
    letters = {n: f"_{chr(ord('A') + i % 26)}{i // 26 or ''}" for i, n in enumerate(repeated)}
    return _VAR.sub(lambda m: letters.get(m.group(0), "_"), text)


class Text(str):
    """A Python string that goes to Prolog as a string object, not an atom."""


class Term(str):
    """The ``writeq/1`` text of a compound Prolog term returned by a call."""


Value = Union[str, int, float, None, Sequence["Value"]]
"""A flat value exchanged with Prolog (see the module docstring)."""

ForeignFunc = Callable[..., Any]


@dataclass(frozen=True)
class LoadMessage:
    """One error or warning printed by Prolog while a file was consulted.

    Attributes:
        kind: ``"error"`` or ``"warning"``.
        file: The file the message points at.
        line: 1-based line, 0 when unknown.
        column: 1-based column, 0 when unknown.
        text: Prolog's message, as it would have printed it.
    """

    kind: str
    file: str
    line: int
    column: int
    text: str


# Text-conversion flags of SWI-Prolog 9's SWI-Prolog.h (pyswip 0.3.3's
# CVT_WRITEQ is the pre-9 value, so these are spelled out here).
_REP_UTF8 = 0x00100000
_CVT_ATOM = 0x00000001
_CVT_STRING = 0x00000002
_CVT_WRITEQ = 0x00000200
_Q_FLAGS = _pl.PL_Q_NODEBUG | _pl.PL_Q_CATCH_EXCEPTION

#: The bridge's Prolog module (``crs_bridge``), a file of the package data.
BRIDGE_FILE = "bridge.pl"


def _bridge_path() -> Path:
    """The file of the bridge's Prolog module among the package data of ``crs_py.prolog``.

    Raises:
        CrsError: The file cannot be found.
    """
    try:
        entry = importlib.resources.files("crs_py.prolog").joinpath(BRIDGE_FILE)
        if entry.is_file():
            return Path(str(entry))
    except (ModuleNotFoundError, TypeError):
        pass
    checkout = Path(__file__).resolve().parent.parent / "prolog" / BRIDGE_FILE
    if checkout.is_file():
        return checkout
    raise CrsError(f"cannot find the Prolog bridge module {BRIDGE_FILE} (package data crs_py.prolog)")


def _fn(name: str, argtypes: list[Any], restype: Any) -> Any:
    """A private ctypes handle on a libswipl function.

    ``CDLL.__getitem__`` returns a fresh function object, so setting its
    argument types does not change the handle pyswip itself uses.
    """
    func = _pl._lib[name]
    func.argtypes = argtypes
    func.restype = restype
    return func


_term = ctypes.c_size_t
_atom = ctypes.c_size_t
_cint = ctypes.c_int
_size_p = ctypes.POINTER(ctypes.c_size_t)
_char_pp = ctypes.POINTER(ctypes.c_char_p)


class _Api:
    """ctypes handles on the libswipl functions the bridge uses."""

    def __init__(self) -> None:
        self.new_term_ref = _fn("PL_new_term_ref", [], _term)
        self.new_term_refs = _fn("PL_new_term_refs", [_cint], _term)
        self.open_frame = _fn("PL_open_foreign_frame", [], ctypes.c_size_t)
        self.discard_frame = _fn("PL_discard_foreign_frame", [ctypes.c_size_t], None)
        self.predicate = _fn(
            "PL_predicate", [ctypes.c_char_p, _cint, ctypes.c_char_p], ctypes.c_void_p
        )
        self.open_query = _fn(
            "PL_open_query", [ctypes.c_void_p, _cint, ctypes.c_void_p, _term],
            ctypes.c_size_t,
        )
        self.next_solution = _fn("PL_next_solution", [ctypes.c_size_t], _cint)
        self.cut_query = _fn("PL_cut_query", [ctypes.c_size_t], _cint)
        self.exception = _fn("PL_exception", [ctypes.c_size_t], _term)
        self.clear_exception = _fn("PL_clear_exception", [], None)
        self.copy_term_ref = _fn("PL_copy_term_ref", [_term], _term)
        self.term_type = _fn("PL_term_type", [_term], _cint)
        self.put_chars = _fn(
            "PL_put_chars", [_term, _cint, ctypes.c_size_t, ctypes.c_char_p], _cint
        )
        self.put_int64 = _fn("PL_put_int64", [_term, ctypes.c_int64], _cint)
        self.put_float = _fn("PL_put_float", [_term, ctypes.c_double], _cint)
        self.put_nil = _fn("PL_put_nil", [_term], _cint)
        self.put_variable = _fn("PL_put_variable", [_term], _cint)
        self.cons_list = _fn("PL_cons_list", [_term, _term, _term], _cint)
        self.cons_functor_v = _fn(
            "PL_cons_functor_v", [_term, ctypes.c_size_t, _term], _cint
        )
        self.new_atom = _fn("PL_new_atom", [ctypes.c_char_p], _atom)
        self.new_functor = _fn("PL_new_functor", [_atom, _cint], ctypes.c_size_t)
        self.get_nchars = _fn(
            "PL_get_nchars", [_term, _size_p, _char_pp, ctypes.c_uint], _cint
        )
        self.get_int64 = _fn("PL_get_int64", [_term, ctypes.POINTER(ctypes.c_int64)], _cint)
        self.get_float = _fn("PL_get_float", [_term, ctypes.POINTER(ctypes.c_double)], _cint)
        self.get_list = _fn("PL_get_list", [_term, _term, _term], _cint)
        self.get_arg = _fn("PL_get_arg", [_cint, _term, _term], _cint)
        self.get_name_arity = _fn(
            "PL_get_name_arity",
            [_term, ctypes.POINTER(_atom), ctypes.POINTER(ctypes.c_size_t)], _cint,
        )
        self.atom_nchars = _fn(
            "PL_atom_nchars", [_atom, _size_p], ctypes.c_char_p
        )
        self.unify = _fn("PL_unify", [_term, _term], _cint)
        self.compare = _fn("PL_compare", [_term, _term], _cint)
        self.raise_exception = _fn("PL_raise_exception", [_term], _cint)
        self.register_foreign = _fn(
            "PL_register_foreign_in_module",
            [ctypes.c_char_p, ctypes.c_char_p, _cint, ctypes.c_void_p, _cint], _cint,
        )
        self.record = _fn("PL_record", [_term], ctypes.c_void_p)
        self.recorded = _fn("PL_recorded", [ctypes.c_void_p, _term], _cint)
        self.erase = _fn("PL_erase", [ctypes.c_void_p], None)
        self.thread_self = _fn("PL_thread_self", [], _cint)
        self.thread_attach = _fn("PL_thread_attach_engine", [ctypes.c_void_p], _cint)
        self.t_var = _pl.PL_VARIABLE
        self.t_atom = _pl.PL_ATOM
        self.t_int = _pl.PL_INTEGER
        self.t_float = _pl.PL_FLOAT
        self.t_string = _pl.PL_STRING
        self.t_nil = getattr(_pl, "PL_NIL", -1)
        self.t_pair = getattr(_pl, "PL_LIST_PAIR", -1)
        self.atom_text = _pl.PL_ATOM | _REP_UTF8
        self.string_text = _pl.PL_STRING | _REP_UTF8


@contextlib.contextmanager
def _python_sigint_kept() -> Iterator[None]:
    """Give SIGINT back to Python after a goal that let Prolog handle it.

    ``guarded/2`` installs Prolog's own SIGINT handler around a load or a
    limited call and restores Prolog's previous one, which is not Python's:
    without this, Ctrl-C during a later run would be taken by Prolog and lost.
    Only the main thread can set signal handlers; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = signal.getsignal(signal.SIGINT)
    try:
        yield
    finally:
        if saved is not None:
            signal.signal(signal.SIGINT, saved)


class PrologEngine:
    """The process's SWI-Prolog engine, owned by one thread.

    Use it as a context manager or call :meth:`close`. See the module
    docstring for the rules it enforces.

    Args:
        name: A label for error messages ("Session", a test name).

    Raises:
        CrsError: Another engine is open in this process.
    """

    def __init__(self, name: str = "PrologEngine") -> None:
        self._api = _Api()
        self._name = name
        self._thread = threading.get_ident()
        self._preds: dict[tuple[str, str, int], int] = {}
        self._functors: dict[tuple[str, int], int] = {}
        self._depth = 0
        self._closed = False
        self._files: list[str] = []
        self._foreign: dict[tuple[str, str, int], Any] = {}
        self._pending: dict[int, BaseException] = {}
        # The buffer _get reads integers into (read at once, so one serves every call).
        self._int64 = ctypes.c_int64()
        self._int64_ref = ctypes.byref(self._int64)
        # Prolog errors of inner calls, kept (PL_record) until the outermost
        # call ends, so a foreign predicate can raise the same term again.
        self._records: dict[int, int] = {}
        # The recorded terms raised again for a Python exception (see
        # _raise_in_prolog), matched by their structure when they come back.
        self._reraised: list[tuple[int, BaseException]] = []
        self._ids = itertools.count(1)
        self._token = f"{os.getpid()}-{id(self)}"
        # halt/0,1 seen during the running query (crs_bridge:halt_hook) and
        # whether the interactive toplevel runs (where halt is the user's).
        self._halted = False
        self._in_toplevel = False
        self._consulting = False
        self._attach()
        self._install_bridge()
        if not self._once_raw("crs_bridge", "claim", [self._token]):
            raise CrsError(
                "a Prolog engine is already open in this process "
                "(pyswip's engine is process-global: close the open Session first)"
            )
        self.register_foreign("halt_requested", self._halt_requested, 0, 0, "crs_bridge")

    # ------------------------------------------------------------------ setup

    def _attach(self) -> None:
        api = self._api
        if api.thread_self() == -1 and api.thread_attach(None) < 0:
            raise CrsError("cannot attach a Prolog engine to this thread")

    def _install_bridge(self) -> None:
        """Load the bridge module, ``prolog/bridge.pl`` (once per process)."""
        api = self._api
        goal = (
            "( current_module(crs_bridge) -> true"
            " ; set_prolog_flag(debug_on_error, false),"
            "   set_prolog_flag(report_error, false),"
            "   open_string(\"\", In),"
            "   stream_property(Out, alias(user_output)),"
            "   stream_property(Err, alias(user_error)),"
            "   set_prolog_IO(In, Out, Err),"
            "   prompt(_, ''),"
            # By its name without .pl and the flag qcompile at auto, as the
            # library (crs_bridge:load/4): from bridge.qlf when up to date.
            f"   atom_string(F, {_quote_string(str(_bridge_path().with_suffix('')))}),"
            "   current_prolog_flag(qcompile, Q),"
            "   setup_call_cleanup(set_prolog_flag(qcompile, auto),"
            "                      load_files(F, [silent(true)]),"
            "                      set_prolog_flag(qcompile, Q))"
            " )"
        ).encode()
        chars_to_term = _fn("PL_chars_to_term", [ctypes.c_char_p, _term], _cint)
        fid = api.open_frame()
        try:
            term = api.new_term_ref()
            if not chars_to_term(goal, term):
                raise CrsError("cannot parse the Prolog bridge boot goal")
            qid = api.open_query(None, _Q_FLAGS, self._pred("user", "call", 1), term)
            try:
                ok = api.next_solution(qid)
                exc = None if ok else api.exception(qid)
                error = self._error(exc) if exc else None
            finally:
                api.cut_query(qid)
        finally:
            api.discard_frame(fid)
        if error is not None:
            raise error
        if not ok:
            raise CrsError("cannot install the Prolog bridge module")

    # ------------------------------------------------------------------ halt

    def _halt_requested(self) -> bool:
        """``crs_bridge:halt_requested/0``: should the halt under way be cancelled?

        Called by the bridge's ``at_halt/1`` hook. While a query of this
        engine runs (outside the interactive toplevel) the halt is noted
        and cancelled, so ``halt/0,1`` ends the query with
        :class:`~crs_py.errors.HaltError` instead of ending the process.
        """
        if self._depth == 0 or self._in_toplevel or self._closed:
            return False
        self._halted = True
        return True

    def _check_halt(self, cause: BaseException | None = None) -> None:
        """Raise HaltError once the outermost query that called halt has ended.

        Args:
            cause: The exception that query ended with, if any (chained).
        """
        if self._halted and self._depth == 0 and not self._consulting:
            self._halted = False
            raise HaltError(
                "halt/0,1 was called from Prolog: refused, the query is ended "
                "and the process keeps running"
            ) from cause

    # ---------------------------------------------------------------- checks

    def _check(self) -> None:
        if self._closed:
            raise CrsError(f"{self._name} is closed")
        if threading.get_ident() != self._thread:
            raise CrsError(
                f"{self._name} belongs to thread {self._thread}; the Prolog engine "
                f"is used from one thread only (called from {threading.get_ident()})"
            )

    def _enter(self) -> None:
        self._depth += 1

    def _leave(self) -> None:
        self._depth -= 1
        if self._depth == 0 and (self._pending or self._reraised or self._records):
            self._pending.clear()
            self._reraised.clear()
            for record in self._records.values():
                self._api.erase(record)
            self._records.clear()

    @property
    def depth(self) -> int:
        """How many calls are open: 0 idle, 1 a call, 2 a call made from inside it..."""
        return self._depth

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    @property
    def files(self) -> list[str]:
        """Absolute paths of the files consulted so far, in order."""
        return list(self._files)

    # ----------------------------------------------------------------- calls

    def call(
        self, module: str, name: str, args: Sequence[Value] = (), n_out: int = 0
    ) -> tuple[Value, ...] | None:
        """Call ``Module:Name(Args..., Outs...)`` once.

        Args:
            module: The module the predicate is looked up in (``"user"``).
            name: The predicate's name.
            args: Input arguments (flat values, see the module docstring).
            n_out: Number of output arguments appended as fresh variables.

        Returns:
            The output arguments' values, or ``None`` when the goal fails.

        Raises:
            UnknownSkillError: The goal threw ``existence_error(skill, S)``.
            ParameterError: The goal threw ``existence_error(parameter, K)``.
            PrologError: Any other Prolog exception.
            HaltError: The goal called ``halt/0,1`` (refused: the process
                keeps running).
            CrsError: Wrong thread or closed engine.

        A call made from inside a foreign predicate (a nested call) runs as
        an inner query of the running one; see the module docstring.
        """
        self._check()
        self._enter()
        try:
            result = self._raw_call(module, name, args, n_out)
        except BaseException as exc:
            self._leave()
            self._check_halt(exc)
            raise
        self._leave()
        self._check_halt()
        return result

    def call_limited(
        self, module: str, name: str, args: Sequence[Value], n_out: int,
        time_limit_s: float,
    ) -> tuple[Value, ...] | None:
        """:meth:`call` with a wall-clock time limit and Ctrl-C honoured.

        Args:
            module: The module the predicate is looked up in.
            name: The predicate's name.
            args: Input arguments (flat values).
            n_out: Number of output arguments.
            time_limit_s: Seconds the goal may run (0: no limit).

        Raises:
            InputError: The goal ran longer than ``time_limit_s`` (e.g. a
                helper clause of a trusted file that loops) or was
                interrupted with Ctrl-C.
            UnknownSkillError, ParameterError, PrologError: as :meth:`call`.
        """
        try:
            with _python_sigint_kept():
                result = self.call(
                    "crs_bridge", "call_limited",
                    [float(time_limit_s), module, name, list(args), n_out], 1,
                )
        except PrologError as exc:
            if exc.functor == "stop" and exc.kind == "time_limit":
                raise InputError(
                    f"{module}:{name}: still running after {time_limit_s:g} s "
                    "(an endless loop in a helper clause?); stopped"
                ) from exc
            if exc.functor == "stop" and exc.kind == "interrupted":
                raise InputError(f"{module}:{name}: interrupted (Ctrl-C)") from exc
            raise
        if result is None:
            return None
        outs = result[0]
        if outs == [] and n_out == 0:
            return ()
        if not isinstance(outs, list) or len(outs) != n_out:
            raise CrsError(f"call_limited returned {outs!r}")
        return tuple(outs)

    def once(self, goal: str) -> dict[str, Value] | None:
        """Parse and run a goal text once in module ``user``.

        Args:
            goal: A Prolog goal, e.g. ``"X is 1+2"`` (no final full stop).

        Returns:
            The bindings of the goal's named variables, or ``None`` on failure.
        """
        result = self.call("crs_bridge", "once_text", [Text(goal)], 2)
        if result is None:
            return None
        names, values = result
        if not isinstance(names, list) or not isinstance(values, list):
            raise CrsError(f"once_text returned {result!r}")
        return {str(n): v for n, v in zip(names, values)}

    def toplevel(self, line_editing: bool = True) -> None:
        """Run SWI-Prolog's interactive toplevel on this process's terminal.

        Reads queries from standard input (file descriptor 0) and prints
        answers on standard output until end of file (Ctrl-D), then returns
        with the bridge's quiet setup restored (see ``crs_bridge:toplevel/1``
        in ``prolog/bridge.pl``). The query runs without ``PL_Q_NODEBUG``, so
        ``trace/0`` works as in ``swipl``. Foreign predicates called from the
        toplevel may call back into Prolog (nested calls). ``halt/0`` ends
        the process from inside Prolog (status 0): register an ``at_halt/1``
        hook for anything that must be released first.

        Args:
            line_editing: Load ``library(editline)`` and the query history
                when standard input is a terminal.

        Raises:
            CrsError: Wrong thread or closed engine.
        """
        self._check()
        self._enter()
        self._in_toplevel = True
        try:
            self._raw_call(
                "crs_bridge", "toplevel", ["true" if line_editing else "false"], 0,
                flags=_pl.PL_Q_CATCH_EXCEPTION,
            )
        finally:
            self._in_toplevel = False
            self._leave()

    def _once_raw(self, module: str, name: str, args: Sequence[Value]) -> bool:
        self._enter()
        try:
            return self._raw_call(module, name, args, 0) is not None
        finally:
            self._leave()

    def _pred(self, module: str, name: str, arity: int) -> int:
        key = (module, name, arity)
        pred = self._preds.get(key)
        if pred is None:
            pred = self._api.predicate(name.encode(), arity, module.encode())
            self._preds[key] = pred
        return pred

    def _raw_call(
        self, module: str, name: str, args: Sequence[Value], n_out: int,
        flags: int = _Q_FLAGS,
    ) -> tuple[Value, ...] | None:
        api = self._api
        arity = len(args) + n_out
        pred = self._pred(module, name, arity)
        fid = api.open_frame()
        try:
            t0 = api.new_term_refs(arity) if arity else api.new_term_ref()
            for i, value in enumerate(args):
                if type(value) is int:  # the control tick's arguments: no dispatch
                    api.put_int64(t0 + i, value)
                else:
                    self._put(t0 + i, value)
            qid = api.open_query(None, flags, pred, t0)
            exc = 0
            try:
                if not api.next_solution(qid):
                    exc = api.exception(qid)
                    if not exc:
                        return None
                    exc = api.copy_term_ref(exc)
                    error = self._error(exc)
                elif n_out == 1:
                    return (self._get(t0 + len(args)),)
                else:
                    return tuple(self._get(t0 + len(args) + j) for j in range(n_out))
            finally:
                api.cut_query(qid)
            fresh = getattr(error, "_crs_prolog_record", None) is None
            if fresh and isinstance(error, PrologError):
                error = PrologError(error.term, self._message(exc, error.term), **error.parts())
            if self._depth > 1 and not self._is_python_exception(exc):
                self._keep_record(error, exc)
            raise error
        finally:
            api.discard_frame(fid)

    def _message(self, exc: int, text: str) -> str:
        """Prolog's own message for an exception term (after its query ended)."""
        api = self._api
        args = api.new_term_refs(2)
        api.unify(args, exc)
        qid = api.open_query(
            None, _Q_FLAGS, self._pred("crs_bridge", "error_message", 2), args
        )
        try:
            message = self._get(args + 1) if api.next_solution(qid) else None
        finally:
            api.cut_query(qid)
        if isinstance(message, str) and message:
            return hide_variables(f"Prolog error: {message} [{text}]")
        return hide_variables(f"Prolog error: {text}")

    # ------------------------------------------------------------ conversion

    def _put(self, term: int, value: Value) -> None:
        api = self._api
        if isinstance(value, Text):
            data = value.encode()
            api.put_chars(term, api.string_text, len(data), data)
        elif isinstance(value, str):
            data = value.encode()
            api.put_chars(term, api.atom_text, len(data), data)
        elif isinstance(value, bool):
            data = b"true" if value else b"false"
            api.put_chars(term, api.atom_text, len(data), data)
        elif isinstance(value, int):
            api.put_int64(term, value)
        elif isinstance(value, float):
            api.put_float(term, value)
        elif value is None:
            api.put_variable(term)
        elif isinstance(value, (list, tuple)):
            api.put_nil(term)
            head = api.new_term_ref()
            for item in reversed(value):
                self._put(head, item)
                api.cons_list(term, head, term)
        else:
            raise CrsError(
                f"cannot pass {type(value).__name__} {value!r} to Prolog: "
                "use str, Text, int, float, None or a list of these"
            )

    def _text(self, term: int, flags: int) -> str | None:
        length = ctypes.c_size_t()
        ptr = ctypes.c_char_p()
        if not self._api.get_nchars(
            term, ctypes.byref(length), ctypes.byref(ptr), flags | _REP_UTF8
        ):
            return None
        return ctypes.string_at(ptr, length.value).decode("utf-8")

    def _get(self, term: int) -> Value:
        api = self._api
        kind = api.term_type(term)
        if kind == api.t_int:  # first: the reply of most control ticks
            if api.get_int64(term, self._int64_ref):
                return self._int64.value
            return int(self._text(term, _CVT_WRITEQ) or "0")
        if kind == api.t_atom:
            text = self._text(term, _CVT_ATOM)
            return text if text is not None else ""
        if kind == api.t_string:
            text = self._text(term, _CVT_STRING)
            return Text(text if text is not None else "")
        if kind == api.t_float:
            fval = ctypes.c_double()
            api.get_float(term, ctypes.byref(fval))
            return fval.value
        if kind == api.t_var:
            return None
        if kind == api.t_nil:
            return []
        if kind == api.t_pair:
            items: list[Value] = []
            rest = api.copy_term_ref(term)
            head = api.new_term_ref()
            while api.get_list(rest, head, rest):
                items.append(self._get(head))
            if api.term_type(rest) == api.t_nil:
                return items
        return Term(self._text(term, _CVT_WRITEQ) or "")

    # ---------------------------------------------------------------- errors

    def _error(self, exc_term: int) -> CrsError | BaseException:
        """Map a Prolog exception term on the Python exception to raise."""
        api = self._api
        text = self._text(exc_term, _CVT_WRITEQ) or "<unprintable Prolog exception>"
        if self._reraised:
            back = api.new_term_ref()
            for k, (record, raised) in enumerate(self._reraised):
                if api.recorded(record, back) and self._same_shape(back, exc_term):
                    del self._reraised[k]
                    return raised
        formal = api.new_term_ref()
        if self._is(exc_term, "error", 2) and api.get_arg(1, exc_term, formal):
            arg1 = api.new_term_ref()
            arg2 = api.new_term_ref()
            if self._is(formal, "python_exception", 3):
                api.get_arg(1, formal, arg1)
                key = self._get(arg1)
                if isinstance(key, int) and key in self._pending:
                    return self._pending.pop(key)
            if self._is(formal, "existence_error", 2):
                api.get_arg(1, formal, arg1)
                api.get_arg(2, formal, arg2)
                what = self._get(arg1)
                culprit = self._get(arg2)
                shown = culprit if isinstance(culprit, str) else str(culprit)
                if what == "skill":
                    return UnknownSkillError(hide_variables(shown))
                if what == "parameter":
                    return ParameterError(shown, hide_variables(f"unknown parameter ({text})"))
        return PrologError(text, hide_variables(f"Prolog error: {text}"), **self._parts(exc_term))

    def _same_shape(self, a: int, b: int) -> bool:
        """Whether two terms are equal up to the names of their variables.

        A term copied by ``PL_recorded`` has fresh variables; this tells it
        from another term by its structure (functors, atoms, numbers).
        """
        api = self._api
        kind = api.term_type(a)
        if kind != api.term_type(b):
            return False
        if kind == api.t_var:
            return True
        if kind in (api.t_atom, api.t_int, api.t_float, api.t_string, api.t_nil):
            return bool(api.compare(a, b) == 0)
        shape = self._name_arity(a)
        if shape is None or shape != self._name_arity(b):
            return False
        arg_a, arg_b = api.new_term_ref(), api.new_term_ref()
        for i in range(1, shape[1] + 1):
            api.get_arg(i, a, arg_a)
            api.get_arg(i, b, arg_b)
            if not self._same_shape(arg_a, arg_b):
                return False
        return True

    def _name_arity(self, term: int) -> tuple[str, int] | None:
        """The name and arity of an atom or compound term, else None."""
        api = self._api
        atom = _atom()
        got = ctypes.c_size_t()
        if not api.get_name_arity(term, ctypes.byref(atom), ctypes.byref(got)):
            return None
        length = ctypes.c_size_t()
        chars = api.atom_nchars(atom.value, ctypes.byref(length))
        if chars is None:
            return None
        return chars[: length.value].decode("utf-8"), int(got.value)

    def _args(self, term: int, arity: int) -> tuple[Value, ...]:
        """The arguments of a compound term as flat values (:meth:`_get`)."""
        api = self._api
        ref = api.new_term_ref()
        out: list[Value] = []
        for i in range(1, arity + 1):
            api.get_arg(i, term, ref)
            out.append(self._get(ref))
        return tuple(out)

    def _parts(self, exc_term: int) -> dict[str, Any]:
        """The structured fields of :class:`~crs_py.errors.PrologError` for an exception term.

        Read through the foreign interface (functor names and arguments),
        so no text of the term is parsed.
        """
        api = self._api
        top = self._name_arity(exc_term)
        if top is None:
            return {}
        functor, arity = top
        parts: dict[str, Any] = {"functor": functor}
        if arity == 0:
            return parts
        first = api.new_term_ref()
        api.get_arg(1, exc_term, first)
        inner = self._name_arity(first)
        if inner is not None:
            parts["kind"] = inner[0]
            parts["culprits"] = self._args(first, inner[1])
        if functor == "error" and arity == 2:
            ctx = api.new_term_ref()
            api.get_arg(2, exc_term, ctx)
            if self._name_arity(ctx) == ("context", 2):
                pred, msg = api.new_term_ref(), api.new_term_ref()
                api.get_arg(1, ctx, pred)
                api.get_arg(2, ctx, msg)
                parts["context"] = self._indicator(pred)
                text = self._get(msg)
                if isinstance(text, str) and not isinstance(text, Term):
                    parts["message"] = str(text)
        return parts

    def _indicator(self, term: int) -> tuple[str, str, int] | None:
        """``(module, name, arity)`` of a predicate indicator ``M:N/A`` or ``N/A``."""
        api = self._api
        module = ""
        if self._name_arity(term) == (":", 2):
            m, rest = api.new_term_ref(), api.new_term_ref()
            api.get_arg(1, term, m)
            api.get_arg(2, term, rest)
            got = self._get(m)
            if not isinstance(got, str) or isinstance(got, Term):
                return None
            module, term = str(got), rest
        if self._name_arity(term) not in (("/", 2), ("//", 2)):
            return None
        name, arity = self._args(term, 2)
        if not isinstance(name, str) or isinstance(name, Term) or not isinstance(arity, int):
            return None
        return module, str(name), arity

    def _is(self, term: int, name: str, arity: int) -> bool:
        api = self._api
        atom = _atom()
        got = ctypes.c_size_t()
        if not api.get_name_arity(term, ctypes.byref(atom), ctypes.byref(got)):
            return False
        if got.value != arity:
            return False
        length = ctypes.c_size_t()
        chars = api.atom_nchars(atom.value, ctypes.byref(length))
        return chars is not None and chars[: length.value] == name.encode()

    def _functor(self, name: str, arity: int) -> int:
        key = (name, arity)
        functor = self._functors.get(key)
        if functor is None:
            functor = self._api.new_functor(self._api.new_atom(name.encode()), arity)
            self._functors[key] = functor
        return functor

    def _is_python_exception(self, exc_term: int) -> bool:
        formal = self._api.new_term_ref()
        return bool(
            self._is(exc_term, "error", 2)
            and self._api.get_arg(1, exc_term, formal)
            and self._is(formal, "python_exception", 3)
        )

    def _keep_record(self, error: BaseException, exc_term: int) -> None:
        """Remember the Prolog term an inner call's Python exception came from."""
        key = next(self._ids)
        self._records[key] = self._api.record(exc_term)
        try:
            setattr(error, "_crs_prolog_record", key)
        except AttributeError:  # an exception class with __slots__
            self._api.erase(self._records.pop(key))

    def _raise_in_prolog(self, exc: BaseException) -> int:
        """Raise the exception of a foreign predicate in Prolog.

        An exception that came from a Prolog error of an inner call (see
        :meth:`_keep_record`) raises that same Prolog term again; any other
        raises ``error(python_exception(Id, Class, Message), _)``. Either way
        the Python object is kept, so the outer :meth:`call` re-raises it.
        """
        api = self._api
        record = self._records.get(getattr(exc, "_crs_prolog_record", -1))
        if record is not None:
            term = api.new_term_ref()
            if api.recorded(record, term):
                self._reraised.append((record, exc))
                return int(api.raise_exception(term))
        key = next(self._ids)
        self._pending[key] = exc
        args = api.new_term_refs(3)
        self._put(args, key)
        self._put(args + 1, type(exc).__name__)
        self._put(args + 2, str(exc))
        formal = api.new_term_ref()
        api.cons_functor_v(formal, self._functor("python_exception", 3), args)
        pair = api.new_term_refs(2)
        api.unify(pair, formal)
        api.put_variable(pair + 1)
        error = api.new_term_ref()
        api.cons_functor_v(error, self._functor("error", 2), pair)
        return int(api.raise_exception(error))

    # --------------------------------------------------------------- consult

    def consult(
        self,
        path: str | os.PathLike[str],
        module: str = "user",
        track: bool = True,
        reload: bool = True,
        safe: bool = False,
        time_limit_s: float = 0.0,
        packaged: bool = False,
    ) -> None:
        """Load (or reload) a Prolog file; any error or warning undoes the load.

        Ctrl-C stops the load, and so does ``time_limit_s``, with a
        :class:`~crs_py.errors.SkillFileError` at the file and line it had
        reached; a ``halt/0,1`` while loading is refused the same way.

        Args:
            path: The file to load.
            module: The module the file's clauses go into when it has no
                module header of its own.
            track: Unload the file again on :meth:`close` (user files); a
                library passes ``False`` and stays loaded in the process.
            reload: Load the file even when it is loaded already (user
                files); ``False`` loads it once per process (libraries).
            safe: Read the file as data first and load it only if every
                term passes (``safe_load:safe_load_file/3``; the module
                ``safe_load`` must be loaded); ``False`` consults it as
                SWI-Prolog does (trusted code).
            time_limit_s: Wall-clock seconds the load may take (0: none).
            packaged: A file of this package (the skill language and
                base, the safe loader, the REPL's predicates): loaded once
                per process, from SWI-Prolog's quick-load files (``.qlf``,
                compiled clauses) beside the sources when they are up to
                date, writing them there when the folder is writable
                (``crs_bridge:load/4``). Implies ``reload=False``, and not
                ``safe``.

        Raises:
            SkillFileError: The file is missing, something in it was refused
                (safe loading), or loading it printed an
                error or a warning; the first message gives file:line:column,
                all of them are in the exception's ``messages``.
        """
        self._check()
        file = str(Path(path).resolve())
        if not Path(file).is_file():
            raise SkillFileError(str(path), 0, 0, "no such file")
        self._consulting = True
        try:
            with _python_sigint_kept():
                result = self.call(
                    "crs_bridge", "consult_checked",
                    [file, module, "true" if reload and not packaged else "not_loaded",
                     "library" if packaged else "safe" if safe else "trusted",
                     float(time_limit_s)], 1,
                )
        finally:
            self._consulting = False
            self._halted = False
        raw = result[0] if result else []
        messages = [_load_message(m) for m in raw] if isinstance(raw, list) else []
        if messages:
            self._once_raw("user", "unload_file", [file])
            first = messages[0]
            detail = first.text
            if len(messages) > 1:
                detail += f" (and {len(messages) - 1} more message(s))"
                shown = messages[1:1 + _MORE_SHOWN]
                detail += "".join(f"\n  {_where(m)}: {m.text}" for m in shown)
                if len(messages) - 1 > len(shown):
                    detail += f"\n  ... {len(messages) - 1 - len(shown)} more"
            err = SkillFileError(first.file, first.line, first.column, detail)
            err.messages = messages  # type: ignore[attr-defined]
            raise err
        if track and file not in self._files:
            self._files.append(file)

    # --------------------------------------------------------------- foreign

    def register_foreign(
        self,
        name: str,
        func: ForeignFunc,
        n_in: int,
        n_out: int = 0,
        module: str = "user",
    ) -> None:
        """Make a Python callable a Prolog predicate ``Module:Name/(n_in+n_out)``.

        The first ``n_in`` arguments are converted to Python values and passed
        to ``func``. With ``n_out == 0`` the predicate succeeds unless ``func``
        returns ``False``; otherwise ``func`` returns the output value (one
        output) or a sequence of ``n_out`` values, unified with the remaining
        arguments, or ``False`` to fail. Any Python exception raised by
        ``func`` becomes the Prolog error
        ``error(python_exception(Id, Class, Message), _)``; if it reaches the
        query that the engine is running, the original Python exception object
        is raised from :meth:`call`.

        Raises:
            CrsError: The predicate is already registered by this engine.
        """
        self._check()
        arity = n_in + n_out
        key = (module, name, arity)
        if key in self._foreign:
            raise CrsError(f"foreign predicate {module}:{name}/{arity} already registered")
        api = self._api

        def trampoline(*terms: int) -> int:
            try:
                inputs = [self._get(t) for t in terms[:n_in]]
                result = func(*inputs)
                if result is False:
                    return 0
                if n_out == 0:
                    return 1
                outs = (result,) if n_out == 1 else tuple(result)
                if len(outs) != n_out:
                    raise CrsError(
                        f"foreign predicate {name}/{arity} returned {len(outs)} "
                        f"value(s), expected {n_out}"
                    )
                tmp = api.new_term_ref()
                for term, value in zip(terms[n_in:], outs):
                    self._put(tmp, value)
                    if not api.unify(term, tmp):
                        return 0
                return 1
            except BaseException as exc:  # noqa: BLE001  (goes to Prolog)
                return self._raise_in_prolog(exc)

        ctype = ctypes.CFUNCTYPE(ctypes.c_size_t, *([_term] * arity))
        cfunc = ctype(trampoline)
        ok = api.register_foreign(
            module.encode(), name.encode(), arity, ctypes.cast(cfunc, ctypes.c_void_p), 0
        )
        if not ok:
            raise CrsError(f"cannot register foreign predicate {module}:{name}/{arity}")
        self._foreign[key] = cfunc

    # ----------------------------------------------------------------- close

    def close(self) -> None:
        """Unload consulted files, remove foreign predicates, free the engine.

        Idempotent. Must run on the owning thread.
        """
        if self._closed:
            return
        if threading.get_ident() != self._thread:
            raise CrsError(f"{self._name} must be closed on the thread that opened it")
        if self._depth:
            raise CrsError(
                f"{self._name} cannot be closed while a Prolog query is open "
                "(close called from inside a foreign predicate)"
            )
        self._enter()
        try:
            for file in reversed(self._files):
                self._raw_call("user", "unload_file", [file], 0)
            for module, name, arity in self._foreign:
                self._raw_call("crs_bridge", "abolish_foreign", [module, name, arity], 0)
            self._raw_call("crs_bridge", "release", [self._token], 0)
        finally:
            self._leave()
            self._closed = True
            self._files.clear()

    def __enter__(self) -> "PrologEngine":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_MORE_SHOWN = 20
"""How many further load messages a SkillFileError lists after the first."""


def _where(message: LoadMessage) -> str:
    """``file:line:column`` of a load message (line and column when known)."""
    if not message.line:
        return message.file
    if not message.column:
        return f"{message.file}:{message.line}"
    return f"{message.file}:{message.line}:{message.column}"


def _load_message(raw: Value) -> LoadMessage:
    """A LoadMessage from consult_checked's [Kind, File, Line, Column, Text]."""
    if isinstance(raw, list) and len(raw) == 5:
        kind, file, line, column, text = raw
        # Prolog strips the location its own text of a syntax error starts
        # with (crs_bridge:strip_location/2): the fields name it.
        return LoadMessage(
            str(kind), str(file),
            line if isinstance(line, int) else 0,
            column if isinstance(column, int) else 0,
            str(text),
        )
    return LoadMessage("error", "", 0, 0, str(raw))


def _quote_string(text: str) -> str:
    """Quote text as a Prolog double-quoted string literal."""
    out = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{out}"'
