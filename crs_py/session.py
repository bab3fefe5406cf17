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
* A Session may be used from inside a foreign predicate it registered (a
  nested call, as the REPL's ``run/2`` does); closing it is refused then.
* A file with any syntax error or load warning raises
  :class:`~crs_py.errors.SkillFileError` (file:line:column) and is unloaded
  again first, so nothing half-loaded runs. When the constructor's files
  fail, the Session is closed before the exception propagates.
* User files are loaded safely by default: read as data first, and loaded
  only when every term is a skill-language term, a helper clause whose body
  library(sandbox) accepts, or an allowed directive (``docs/security.md``);
  ``trusted=True`` consults them as SWI-Prolog does, for your own code.
  Either way a load is stopped after ``load_time_limit_s`` or by Ctrl-C,
  and ``halt/0,1`` from Prolog raises :class:`~crs_py.errors.HaltError`
  instead of ending the process.

Example (run a task on the simulated arm; see ``docs/python.md``)::

    from crs_py import Session
    from crs_py.scenario import Scenario

    with Session(["my_skills.pl"], scenario=Scenario(seed=3)) as session:
        tree = session.reduce("touch(d2)")     # the reduction tree, as dicts
        result = session.run("touch(d2)")      # a crs_py.trace.RunResult
        print(result.success, result.reason, len(result.trace))
"""

from __future__ import annotations

import importlib.resources
import json
import os
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any, Callable, Iterable, Sequence

from crs_py.errors import CrsError, ParameterError, PrologError, SkillError, UnknownSkillError
from crs_py.prolog_engine import PrologEngine, Text, Value
from crs_py.scenario import Scenario
from crs_py.trace import Observer, RunResult
from crs_py.variants import VARIANT_ALIASES, VARIANTS, canonical_variant, check_variant

if TYPE_CHECKING:  # the scheduler imports this module; import it lazily
    from crs_py.catalog import Entry
    from crs_py.scheduler import SchedulerConfig

LIBRARY_FILE = "crs.pl"
"""The file of ``crs_py.prolog`` that loads the whole skill language."""

SAFE_LOADER_FILE = "safe_load.pl"
"""The file of ``crs_py.prolog`` that checks a skill file before it is loaded."""

LOAD_TIME_LIMIT_S = 30.0
"""Default wall-clock seconds a user file may take to load."""

QUERY_TIME_LIMIT_S = 60.0
"""Default wall-clock seconds of a reduce/fsa/kb query of a Session."""

#: The formal kinds of ``error(Formal, _)`` that are bad input (a ParameterError).
_INPUT_ERRORS = frozenset({"domain_error", "type_error", "syntax_error"})

#: The skill language's skill-definition errors (a SkillError), by the kind
#: of their formal and the predicate of their context: a rule set that
#: reduces forever, a rule body or a task with unbound variables, a target
#: without a range. Each carries its one-line message, naming the rule's
#: file:line, as the context's text.
_SKILL_ERRORS = frozenset({
    ("resource_error", ("skill_lang", "reduce", 2)),
    ("instantiation_error", ("skill_lang", "reduce", 2)),
    ("instantiation_error", ("skill_lang", "process_plan", 2)),
    ("existence_error", ("knowledge_base", "dir_range", 4)),
})


def skill_error_message(error: PrologError) -> str | None:
    """The one-line message of a skill-definition error, or None for another error.

    The error is recognised by its structure (:data:`_SKILL_ERRORS`: the
    formal's functor and the context's predicate), never by its text; the
    message is the context's text, with line breaks made spaces.
    """
    if error.functor != "error" or error.message is None:
        return None
    if (error.kind, error.context) not in _SKILL_ERRORS:
        return None
    return " ".join(error.message.replace("\t", " ").split("\n"))


def _check_limit(key: str, value: object) -> float:
    """A time limit in seconds: a number >= 0 (0: no limit)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
        raise ParameterError(key, f"expected seconds >= 0 (0: no limit), got {value!r}")
    return float(value)


def _check_scenario(scenario: object) -> Scenario:
    if not isinstance(scenario, Scenario):
        raise ParameterError(
            "scenario",
            f"expected a crs_py.scenario.Scenario, got {type(scenario).__name__}",
        )
    return scenario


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
    return _packaged_dir()


def _packaged_dir() -> Path:
    """The package data directory of ``crs_py.prolog`` (no override)."""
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
        scenario: The scenario :meth:`run` builds its world from (default:
            ``Scenario()``, every parameter at its default).
        variant: The automaton variant :meth:`run` uses unless told
            otherwise, ``"new"`` (the paper's) or ``"legacy"``.
        library: ``True`` loads the skill language (``crs.pl`` of
            :func:`library_dir`); a path loads that file instead; ``False``
            loads none (tests of the bridge itself).
        api_module: The module whose predicates (``crs_fsa_json/3``...)
            the API methods call; a stand-in library used by tests has its
            own module name.
        trusted: ``False`` (default) loads ``files`` (and later
            :meth:`consult` calls) safely, as data checked before anything
            runs; ``True`` consults them as SWI-Prolog does, running their
            directives: only for code you trust.
        load_time_limit_s: Seconds a user file may take to load (0: none).
        query_time_limit_s: Seconds :meth:`reduce`, :meth:`fsa` and
            :meth:`kb` may take before they stop with an
            :class:`~crs_py.errors.InputError` (0: none). The limit
            guards user code: until the Session has consulted a file,
            run a goal of :meth:`once` or a :meth:`toplevel`, those
            queries answer from the built-in library alone and run
            without it (which spares loading SWI-Prolog's
            ``library(time)``, 0.06-0.09 s); Ctrl-C still stops them.

    Raises:
        CrsError: Another Session is open in this process.
        ParameterError: A bad ``scenario`` or ``variant`` (nothing is opened).
        SkillFileError: The library or a user file has an error or warning,
            or safe loading refused something in a user file.
    """

    def __init__(
        self,
        files: Iterable[str | os.PathLike[str]] = (),
        *,
        scenario: Scenario | None = None,
        variant: str = "new",
        library: bool | str | os.PathLike[str] = True,
        api_module: str = "crs",
        trusted: bool = False,
        load_time_limit_s: float = LOAD_TIME_LIMIT_S,
        query_time_limit_s: float = QUERY_TIME_LIMIT_S,
    ) -> None:
        self._scenario = Scenario() if scenario is None else _check_scenario(scenario)
        self._variant = check_variant(variant)
        self._api_module = api_module
        self._trusted = bool(trusted)
        self._load_limit = _check_limit("load_time_limit_s", load_time_limit_s)
        self._query_limit = _check_limit("query_time_limit_s", query_time_limit_s)
        self._safe_ready = False
        # Whether user code may be in the engine (a consulted file, a goal of
        # once()): the query time limit applies from then on (see above).
        self._user_code = False
        self._engine = PrologEngine("Session")
        try:
            if library is not False:
                path = library_dir() / LIBRARY_FILE if library is True else Path(library)
                self._user_code = library is not True  # a library of one's own is user code
                self._engine.consult(path, track=False, reload=False, packaged=library is True)
                self._engine.once(
                    f"( current_predicate({api_module}:kb_reset/0)"
                    f" -> {api_module}:kb_reset ; true )"
                )
            for user_file in files:
                self.consult(user_file)
        except BaseException:
            self._engine.close()
            raise

    # ------------------------------------------------------------- settings

    @property
    def scenario(self) -> Scenario:
        """The scenario :meth:`run` builds its world from.

        Set it to another :class:`~crs_py.scenario.Scenario` (derive one with
        ``dataclasses.replace`` or ``Scenario.from_overrides``); anything else
        raises :class:`~crs_py.errors.ParameterError`.
        """
        return self._scenario

    @scenario.setter
    def scenario(self, value: Scenario) -> None:
        self._scenario = _check_scenario(value)

    @property
    def variant(self) -> str:
        """The default automaton variant of :meth:`run`, ``"new"`` or ``"legacy"``."""
        return self._variant

    @variant.setter
    def variant(self, value: str) -> None:
        self._variant = check_variant(value)

    # --------------------------------------------------------------- general

    @property
    def trusted(self) -> bool:
        """Whether user files are consulted as trusted code (see the constructor)."""
        return self._trusted

    def consult(self, path: str | os.PathLike[str], *, trusted: bool | None = None) -> None:
        """Load a user skill file into module ``user``.

        Args:
            path: The file.
            trusted: ``True`` consults it as SWI-Prolog does (its directives
                run); ``False`` loads it safely (``docs/security.md``);
                ``None`` (default) as the Session was opened.

        Raises:
            SkillFileError: The file is missing, has an error or warning,
                holds something safe loading refuses, did not load within
                the time limit or called halt; nothing of it stays loaded.
        """
        trust = self._trusted if trusted is None else bool(trusted)
        self._user_code = True
        if not trust:
            self._ensure_safe_loader()
        self._engine.consult(
            path, module="user", safe=not trust, time_limit_s=self._load_limit
        )

    def _ensure_safe_loader(self) -> None:
        """Load ``safe_load.pl`` of the package (once per process).

        Its exports go into the bridge's module, not ``user``, where the
        REPL's ``safe_consult/1`` lives.
        """
        if not self._safe_ready:
            self._engine.consult(
                _packaged_dir() / SAFE_LOADER_FILE, module="crs_bridge",
                track=False, reload=False, packaged=True,
            )
            self._safe_ready = True

    def load_library_file(self, name: str) -> None:
        """Load a file of the skill language's directory (:func:`library_dir`) into ``user``.

        Like the library itself it is loaded once per process and stays
        loaded when the Session closes (e.g. ``repl.pl``, the REPL's
        predicates).

        Raises:
            SkillFileError: The file is missing or has an error or warning.
        """
        self._engine.consult(library_dir() / name, module="user", track=False, reload=False,
                             packaged=True)

    def toplevel(self, line_editing: bool = True) -> None:
        """Run SWI-Prolog's toplevel on the terminal until end of file.

        See :meth:`crs_py.prolog_engine.PrologEngine.toplevel`; the REPL
        (:mod:`crs_py.repl`) uses it.
        """
        self._user_code = True  # goals typed at the toplevel are user code (the query time limit)
        self._engine.toplevel(line_editing)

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
        """Run a goal text once in module ``user``; its bindings or ``None``.

        Raises:
            HaltError: The goal called ``halt/0,1``: the query is ended, the
                process keeps running.
            PrologError: The goal raised a Prolog error.
        """
        self._user_code = True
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
        variant = check_variant(variant)
        return self._json_call("crs_fsa_json", [name, variant], "name", name)

    def stage_graph(self, name: str, variant: str = "new") -> dict[str, Any]:
        """The stage graph of a skill or task: its skills, stages and their sets.

        Args:
            name: The skill or task as text, e.g. ``"peg_in_hole"``, ``"fit(d1,d2)"``.
            variant: ``"new"`` (the paper's automaton) or ``"legacy"``.

        Returns:
            The decoded JSON object of ``crs_stage_graph_json/3``: ``name``,
            ``variant`` and ``skills``, each ``{name, goal, stages}``, each
            stage ``{label, states, transitions, directions}`` (states and
            transitions count its product automaton), each direction
            ``{dir, control_skill, mode, initial, success, fail, adjusters}``.

        Raises:
            UnknownSkillError: No such name in the skill base.
            ParameterError: A malformed name, a primitive or an unknown variant.
        """
        check_variant(variant)
        return self._json_call("crs_stage_graph_json", [name, variant], "name", name)

    def reduce(self, task: str) -> dict[str, Any]:
        """The reduction tree of a task against the skill base.

        Args:
            task: The task as text, e.g. ``"peg_in_hole"`` or ``"touch(d2)"``.

        Returns:
            The decoded tree of ``crs_reduce_json/2``: ``process``, ``kind``,
            ``children`` (same shape), ``file`` and ``line`` of the rule used.
        """
        return self._json_call("crs_reduce_json", [task], "task", task)

    def run(
        self,
        task: str,
        *,
        seed: int | None = None,
        time_limit_s: float | None = None,
        out: str | os.PathLike[str] | None = None,
        force: bool = False,
        variant: str | None = None,
        trace: bool = True,
        observer: Observer | None = None,
        config: "SchedulerConfig | None" = None,
        gui: bool = False,
    ) -> RunResult:
        """Run a task on the simulated arm in a fresh world built from :attr:`scenario`.

        Calls :func:`crs_py.scheduler.run_task`: the scenario's part
        dimensions go to the knowledge base, a work cell is built, the task
        runs one Prolog tick per control tick, and the cell is closed again.
        A task that runs and fails is not an exception: look at
        ``result.success`` and ``result.reason``.

        Args:
            task: The task as text, e.g. ``"peg_in_hole"``, ``"touch(d2)"``
                or a task of a consulted user file.
            seed: Seed of every random draw for this run (default: the
                scenario's); ``result.scenario`` records the one used.
            time_limit_s: Simulated time limit of the whole task, s
                (default: the config's, 30 s).
            out: A directory to write the run's files to, as ``crs run
                --out`` does: trace.jsonl, summary.json, scenario.toml,
                plot.png, final.png, run.gif (created with its parents).
            force: With ``out``: replace another run's files there (as
                ``crs run --force``); without it such a folder is refused.
            variant: ``"new"`` or ``"legacy"``; default :attr:`variant`.
            trace: Keep one :class:`~crs_py.trace.TickRecord` per control
                tick in ``result.trace`` (positions in T, m; forces in T, N).
            observer: Called every tick as ``observer(world, record)``.
            config: Speeds and time limits
                (:class:`crs_py.scheduler.SchedulerConfig`).
            gui: Show the PyBullet GUI (needs a display).

        Returns:
            The run's :class:`~crs_py.trace.RunResult`: success judged from
            the world's ground truth, reason, simulated time (s), peak
            force (N), insertion depth (mm), executed steps and the trace.

        Raises:
            UnknownSkillError: The task is not in the skill base (the message
                names the known ones and the closest).
            ParameterError: A malformed task, a bad variant, seed or time
                limit (nothing moved).
            InputError: ``out`` is not a directory that can be created, or
                it holds another run's files and ``force`` is not set.
        """
        import dataclasses

        from crs_py.scheduler import SchedulerConfig, run_task

        chosen = self._variant if variant is None else check_variant(variant)
        scenario = self._scenario
        if seed is not None:
            scenario = Scenario.from_overrides([f"seed={seed}"], scenario)
        if time_limit_s is not None:
            if not isinstance(time_limit_s, (int, float)) or not 0.0 < time_limit_s < float("inf"):
                raise ParameterError("time_limit_s",
                                     f"expected a positive number of seconds, got {time_limit_s!r}")
            config = dataclasses.replace(config or SchedulerConfig(),
                                         task_time_limit_s=float(time_limit_s))
        recorder = None
        out_dir = None
        if out is not None:
            from crs_py import artefacts

            out_dir = artefacts.prepare_out(os.fspath(out), force=force)
            limit = (config or SchedulerConfig()).task_time_limit_s
            recorder = artefacts.artefact_observer(scenario, limit)
            trace = True
            user_observer = observer

            def both(world: Any, record: Any) -> None:
                recorder(world, record)
                if user_observer is not None:
                    user_observer(world, record)

            observer = both
        try:
            result = run_task(
                self, task, scenario,
                variant=chosen, config=config, trace=trace, observer=observer, gui=gui,
            )
        except UnknownSkillError as exc:
            raise self._with_known(exc) from None
        if out_dir is not None and recorder is not None:
            from crs_py import artefacts

            report = artefacts.run_report(task, "crs", chosen, result, scenario)
            artefacts.write_artefacts(out_dir, scenario, result, report, recorder)
        return result

    def check(
        self, variant: str = "new", model: str = "robot", exclude: Sequence[str] = ()
    ) -> dict[str, Any]:
        """Check the skill base before the robot moves (``docs/verification.md``).

        Checks the user files consulted (or, with none, the built-in skill
        base) for completeness, landmark sanity, reachability, traps and
        concatenation contracts under a qualitative model of the physics.

        Args:
            variant: The automaton variant, ``"new"`` or ``"legacy"``.
            model: The model of the physics, ``"robot"`` (the Robot's
                contract, the default) or ``"ideal"``.
            exclude: Rule heads (``"name/arity"``) not to check.

        Returns:
            ``{"checked": N, "findings": [...]}``; each finding has
            ``process``, ``skill``, ``property``, ``file``, ``line``,
            ``counterexample`` (a dry-run script: ticks of
            ``{"d2": [force, position]}``), ``script`` (the same as Prolog
            text), ``loop_from`` and ``message``.

        Raises:
            ParameterError: An unknown variant or model.
        """
        check_variant(variant)
        if model not in ("robot", "ideal"):
            raise ParameterError("model", f"{model!r} is not one of robot, ideal")
        return self._decoded(
            "verify", "verify_json", [self.files, variant, model, list(exclude)], "check"
        )

    def lint_landmarks(self, path: str | os.PathLike[str]) -> list[dict[str, Any]]:
        """The ``control_skill/5`` terms of a file whose mode or sets do not exist.

        Reads the file term by term without running or storing anything.

        Returns:
            One dict per problem: ``head``, ``name``, ``arity``, ``line``,
            ``start`` and ``end`` (character offsets of the term), ``message``.
        """
        result = self._engine.call("verify", "landmark_lint_json", [str(path)], 1)
        decoded = json.loads(str(result[0])) if result else []
        return decoded if isinstance(decoded, list) else []

    def _decoded(self, module: str, pred: str, args: Sequence[Value], what: str) -> dict[str, Any]:
        try:
            result = self._engine.call(module, pred, args, 1)
        except PrologError as exc:
            raise self.input_error(exc, what, what) from exc
        if result is None or not isinstance(result[0], str):
            raise CrsError(f"{pred} failed for {what}")
        decoded = json.loads(result[0])
        if not isinstance(decoded, dict):
            raise CrsError(f"{pred} returned {type(decoded).__name__}, expected an object")
        return decoded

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
            raise self.input_error(exc, key, repr(value)) from exc
        if ok is None:
            raise ParameterError(key, f"kb_set_param({key}, {value!r}) failed")

    def _json_call(
        self, pred: str, args: Sequence[Value], key: str, what: str
    ) -> dict[str, Any]:
        try:
            result = self._engine.call_limited(
                self._api_module, pred, args, 1, self._query_limit if self._user_code else 0.0
            )
        except PrologError as exc:
            raise self.input_error(exc, key, what) from exc
        except UnknownSkillError as exc:
            raise self._with_known(exc) from None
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

    def catalog(self) -> "list[Entry]":
        """Every task, skill, control skill and primitive, with its file and line.

        See :func:`crs_py.catalog.catalog` (the data of ``crs list``).
        """
        from crs_py.catalog import catalog

        return catalog(self)

    def _with_known(self, exc: UnknownSkillError) -> UnknownSkillError:
        """``exc`` with the known names and a "did you mean" (itself if it has them)."""
        if exc.known or self._api_module != "crs":
            return exc
        from crs_py.catalog import unknown_name

        try:
            return unknown_name(exc.name, self.catalog())
        except CrsError:
            return exc

    @staticmethod
    def input_error(exc: PrologError, key: str, value: str) -> CrsError:
        """The exception to raise for a Prolog error of a call given ``key`` = ``value``.

        Mapped by the error's functor (:class:`~crs_py.errors.PrologError`
        fields), never by its text: bad-input errors (domain, type, syntax)
        become ParameterError naming ``key``; skill-definition errors
        (:func:`skill_error_message`) SkillError; any other is ``exc``.
        """
        message = skill_error_message(exc)
        if message is not None:
            return SkillError(message)
        if exc.functor != "error" or exc.kind not in _INPUT_ERRORS:
            return exc
        if exc.kind == "syntax_error":
            message = str(exc).removeprefix("Prolog error: ").splitlines()[0]
            return ParameterError(key, f"{value!r} is not a Prolog term: {message}")
        return ParameterError(key, f"{value!r}: {exc}")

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


__all__ = [
    "Session", "library_dir", "check_variant", "canonical_variant", "VARIANT_ALIASES", "LIBRARY_FILE",
    "VARIANTS", "Observer", "Text", "LOAD_TIME_LIMIT_S", "QUERY_TIME_LIMIT_S",
]
