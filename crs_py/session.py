"""A Session: the skill library plus the user's skill files in one Prolog engine.

A :class:`Session` owns the process's Prolog engine
(:class:`crs_py.prolog_engine.PrologEngine`), loads the skill language
(module ``crs``, ``crs.pl`` among the package data of ``crs_py.prolog``),
consults the user's skill files on top of it and offers the Prolog API of
the skill language to Python as plain Python values (JSON decoded to dicts).

Lifetime rules (pyswip's engine is process-global):

* Only one Session is open per process; opening a second one raises
  :class:`~crs_py.errors.CrsError`. Close the first (or leave its ``with``
  block) and a new one may be opened.
* A Session is used from the thread that opened it; a call from any other
  thread raises :class:`~crs_py.errors.CrsError` before Prolog is touched.
* Closing unloads every user file the Session consulted and removes the
  foreign predicates it registered. The library is loaded once per process
  and stays loaded; every Session calls the library's ``kb_reset/0`` when it
  opens, so parameters changed with :meth:`Session.kb_set_param` do not leak
  into the next Session.
* A file with any syntax error or load warning raises
  :class:`~crs_py.errors.SkillFileError` (file:line:column) and is unloaded
  again first, so nothing half-loaded runs. When the constructor's files
  fail, the Session is closed before the exception propagates.
"""

from __future__ import annotations

import importlib.resources
import json
import os
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Iterable, Sequence

from crs_py.errors import CrsError, ParameterError, PrologError
from crs_py.prolog_engine import PrologEngine, Text, Value

LIBRARY_FILE = "crs.pl"
"""The file of ``crs_py.prolog`` that loads the whole skill language."""

_INPUT_ERRORS = ("error(domain_error(", "error(type_error(", "error(syntax_error(")


def library_dir() -> Path:
    """The directory holding the Prolog sources of the skill language.

    The sources are package data of ``crs_py.prolog``; this works for an
    installed wheel and for the editable checkout (where ``crs_py.prolog``
    maps to the repository's ``prolog/`` folder).

    The environment variable ``CRS_PROLOG_DIR``, when set, names another
    directory to load the skill language from (a development checkout, or
    a test's stand-in library).

    Raises:
        CrsError: The sources cannot be found.
    """
    override = os.environ.get("CRS_PROLOG_DIR")
    if override:
        path = Path(override)
        if not (path / LIBRARY_FILE).is_file():
            raise CrsError(f"CRS_PROLOG_DIR={override}: no {LIBRARY_FILE} there")
        return path
    try:
        # A namespace package (no __init__.py) gives a MultiplexedPath, whose
        # joinpath is a real file path in the directory that holds the file.
        entry = importlib.resources.files("crs_py.prolog").joinpath(LIBRARY_FILE)
        if entry.is_file():
            return Path(str(entry)).parent
    except (ModuleNotFoundError, TypeError):
        pass
    # An editable checkout whose prolog/ has no __init__.py yet: the
    # repository layout puts it beside the crs_py package.
    checkout = Path(__file__).resolve().parent.parent / "prolog"
    if checkout.is_dir():
        return checkout
    raise CrsError("cannot find the Prolog sources (package data crs_py.prolog)")


class Session:
    """The skill base in one Prolog engine, used from one thread.

    Args:
        files: User skill files to consult after the library, in order.
        library: ``True`` loads the skill language (``crs.pl`` of
            :func:`library_dir`); a path loads that file instead; ``False``
            loads none (tests of the bridge itself).
        api_module: The module whose predicates (``crs_fsa_json/3``...)
            the API methods call; a stand-in library used by tests has its
            own module name.

    Raises:
        CrsError: Another Session is open in this process.
        SkillFileError: The library or a user file has an error or warning.
    """

    def __init__(
        self,
        files: Iterable[str | os.PathLike[str]] = (),
        *,
        library: bool | str | os.PathLike[str] = True,
        api_module: str = "crs",
    ) -> None:
        self._api_module = api_module
        self._engine = PrologEngine("Session")
        try:
            if library is not False:
                path = library_dir() / LIBRARY_FILE if library is True else Path(library)
                self._engine.consult(path, track=False, reload=False)
                self._engine.once(
                    f"( current_predicate({api_module}:kb_reset/0)"
                    f" -> {api_module}:kb_reset ; true )"
                )
            for path in files:
                self.consult(path)
        except BaseException:
            self._engine.close()
            raise

    # --------------------------------------------------------------- general

    def consult(self, path: str | os.PathLike[str]) -> None:
        """Consult a user skill file into module ``user``.

        Raises:
            SkillFileError: The file is missing or has an error or warning;
                it is unloaded again before the exception is raised.
        """
        self._engine.consult(path, module="user")

    @property
    def files(self) -> list[str]:
        """Absolute paths of the user files consulted, in order."""
        return self._engine.files

    @property
    def closed(self) -> bool:
        """Whether the Session has been closed."""
        return self._engine.closed

    def call(
        self, module: str, name: str, args: Sequence[Value] = (), n_out: int = 0
    ) -> tuple[Value, ...] | None:
        """Call ``Module:Name(Args..., Outs...)`` once; ``None`` on failure.

        The fast path for the control loop (one call per tick). See
        :meth:`crs_py.prolog_engine.PrologEngine.call`.
        """
        return self._engine.call(module, name, args, n_out)

    def once(self, goal: str) -> dict[str, Value] | None:
        """Run a goal text once in module ``user``; its bindings or ``None``."""
        return self._engine.once(goal)

    def register_foreign(
        self,
        name: str,
        func: Callable[..., Any],
        n_in: int,
        n_out: int = 0,
        module: str = "user",
    ) -> None:
        """Make a Python callable a Prolog predicate (see the engine's docs)."""
        self._engine.register_foreign(name, func, n_in, n_out, module)

    # ------------------------------------------------------ skill-language API

    def fsa(self, name: str, variant: str = "new") -> dict[str, Any]:
        """The automaton of a primitive, control skill or product.

        Args:
            name: Its name as text, e.g. ``"approach_to"``, ``"fit(d1,d2)"``.
            variant: ``"new"`` (the paper's automaton) or ``"legacy"``.

        Returns:
            The decoded JSON object of ``crs_fsa_json/3``: ``name``,
            ``variant``, ``kind``, ``states`` (count), ``state_list``,
            ``transitions`` (list of {from, input, to, output}), ``initial``,
            ``success``, ``fail``, ``mode`` and maybe ``stages``.

        Raises:
            UnknownSkillError: No such name in the skill base.
            ParameterError: A malformed name or an unknown variant.
        """
        if variant not in ("new", "legacy"):
            raise ParameterError("variant", f"{variant!r} is not one of new, legacy")
        return self._json_call("crs_fsa_json", [name, variant], "name", name)

    def reduce(self, task: str) -> dict[str, Any]:
        """The reduction tree of a task against the skill base.

        Args:
            task: The task as text, e.g. ``"peg_in_hole"`` or ``"touch(d2)"``.

        Returns:
            The decoded tree of ``crs_reduce_json/2``: ``process``, ``kind``,
            ``children`` (same shape), ``file`` and ``line`` of the rule used.
        """
        return self._json_call("crs_reduce_json", [task], "task", task)

    def kb(self) -> dict[str, Any]:
        """The knowledge base (parts, landmarks, parameters) as decoded JSON."""
        return self._json_call("crs_kb_json", [], "kb", "knowledge base")

    def kb_set_param(self, key: str, value: Value) -> None:
        """Set a knowledge-base parameter for this Session.

        Raises:
            ParameterError: Unknown key or a value of the wrong domain.
        """
        try:
            ok = self._engine.call(self._api_module, "kb_set_param", [key, value], 0)
        except PrologError as exc:
            raise self._as_input_error(exc, key, repr(value)) from exc
        if ok is None:
            raise ParameterError(key, f"kb_set_param({key}, {value!r}) failed")

    def _json_call(
        self, pred: str, args: Sequence[Value], key: str, what: str
    ) -> dict[str, Any]:
        try:
            result = self._engine.call(self._api_module, pred, args, 1)
        except PrologError as exc:
            raise self._as_input_error(exc, key, what) from exc
        if result is None:
            raise CrsError(f"{pred} failed for {what}")
        text = result[0]
        if not isinstance(text, str):
            raise CrsError(f"{pred} returned {text!r}, expected JSON text")
        try:
            decoded = json.loads(text)
        except json.JSONDecodeError as exc:
            raise CrsError(f"{pred} returned malformed JSON: {exc}") from exc
        if not isinstance(decoded, dict):
            raise CrsError(f"{pred} returned {type(decoded).__name__}, expected an object")
        return decoded

    @staticmethod
    def _as_input_error(exc: PrologError, key: str, value: str) -> CrsError:
        """Bad-input Prolog errors (domain, type, syntax) become ParameterError."""
        if exc.term.startswith("error(syntax_error("):
            message = str(exc).removeprefix("Prolog error: ").splitlines()[0]
            return ParameterError(key, f"{value!r} is not a Prolog term: {message}")
        if exc.term.startswith(_INPUT_ERRORS):
            return ParameterError(key, f"{value!r}: {exc}")
        return exc

    # -------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Unload user files and foreign predicates; idempotent."""
        self._engine.close()

    def __enter__(self) -> "Session":
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


__all__ = ["Session", "library_dir", "LIBRARY_FILE", "Text"]
