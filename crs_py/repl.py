"""The crs REPL: SWI-Prolog's own toplevel with the skill language and a live work cell.

``crs repl [FILES...]`` (see ``docs/repl.md``) opens a :class:`Session`,
attaches a :class:`Repl` to it and hands the terminal to SWI-Prolog's
toplevel. The REPL's predicates (``run/2,3``, ``reset_world/0``,
``set_scenario/2``, ``scenario/2``, ``world_state/1``, ``crs_help/0``) are
written in Prolog (``prolog/repl.pl``, module ``crs_repl``); they call the
foreign predicates of module ``crs_repl_backend`` that this class registers,
with flat data only.

``run/2`` is a nested call: the toplevel's query calls the foreign
predicate, which runs the Python scheduler, which calls the Prolog executor
once per control tick as an inner query (see
:mod:`crs_py.prolog_engine`). Everything stays on the one thread.

The live world: a :class:`crs_py.rig.Cell` kept between queries. A run
builds a fresh one from the scenario (repeatable experiments) unless asked
to ``world(continue)``; it stays open after the run so ``world_state/1``
shows where the run left the arm; ``reset_world/0`` rebuilds it.

``halt/0`` ends the process from inside Prolog, so Python's ``finally``
blocks do not run: an ``at_halt/1`` hook of ``repl.pl`` calls
:meth:`Repl.halt_hook`, which closes the PyBullet client and flushes
Python's output streams first.
"""

from __future__ import annotations

import dataclasses
import signal
import sys
from types import FrameType, TracebackType
from typing import TYPE_CHECKING, Any, Callable

from crs_py.errors import CrsError, ParameterError
from crs_py.prolog_engine import Value
from crs_py.scenario import PARAMETERS, Scenario
from crs_py.kb import apply_scenario, part_facts
from crs_py.scheduler import Scheduler, SchedulerConfig
from crs_py.session import Session, check_variant
from crs_py.trace import RunResult

if TYPE_CHECKING:
    from crs_py.rig import Cell

BACKEND_MODULE = "crs_repl_backend"
"""The Prolog module the backend's foreign predicates are registered in."""

REPL_FILE = "repl.pl"
"""The REPL's predicates, a file of the skill language's directory."""

BANNER = (
    "crs REPL: SWI-Prolog with the skill language and a simulated work cell.\n"
    "  ?- run(peg_in_hole, R).   ?- reduce(touch(d2), T).   ?- reset_world.\n"
    "  ?- crs_help.  for the rest; Ctrl-D or halt. to leave."
)


def _vec(value: Any) -> Value:
    """A scenario value as Prolog data (tuples become lists)."""
    return list(value) if isinstance(value, tuple) else value


class Repl:
    """The state behind the REPL's predicates: a Session, its scenario, the live cell.

    Args:
        session: The open Session (skill language loaded); its
            :attr:`Session.scenario` and :attr:`Session.variant` are the
            REPL's, and ``set_scenario/2`` changes the former.
        gui: Build every world with the PyBullet GUI.
        config: Speeds and time limits of the scheduler.

    Raises:
        SkillFileError: ``repl.pl`` does not load.
        CrsError: The backend's predicates are registered already (another
            Repl on this Session).
    """

    def __init__(
        self,
        session: Session,
        *,
        gui: bool = False,
        config: SchedulerConfig | None = None,
    ) -> None:
        import crs_sim.world  # noqa: F401  (pybullet prints its banner now, not mid-run)

        self._session = session
        self._gui = gui
        self._config = config or SchedulerConfig()
        self._cell: Cell | None = None
        self._running = False
        self.last_result: RunResult | None = None
        """The last run's full result, trace included (Python side only)."""
        register: Callable[..., None] = session.register_foreign
        register("run", self._run, 6, 1, BACKEND_MODULE)
        register("scenario_values", self._scenario_values, 0, 1, BACKEND_MODULE)
        register("set_scenario", self._set_scenario, 2, 1, BACKEND_MODULE)
        register("reset_world", self.reset_world, 0, 0, BACKEND_MODULE)
        register("world_state", self._world_state, 0, 1, BACKEND_MODULE)
        register("halt_hook", self.halt_hook, 0, 0, BACKEND_MODULE)
        session.load_library_file(REPL_FILE)

    # ------------------------------------------------------------ toplevel

    def loop(self, *, banner: bool = True, line_editing: bool = True) -> int:
        """Run the toplevel until end of file (Ctrl-D); returns exit status 0.

        Ctrl-C during a run stops that run (a Prolog error, back to the
        prompt); at the prompt it is ignored.

        Args:
            banner: Print :data:`BANNER` first.
            line_editing: Use ``library(editline)`` when stdin is a terminal.
        """
        if banner:
            print(BANNER, flush=True)
        previous = signal.signal(signal.SIGINT, self._on_sigint)
        try:
            self._session.toplevel(line_editing)
            # Ctrl-D returns here without halting: keep the query history as swipl does
            self._session.call("crs_repl", "save_history")
        finally:
            signal.signal(signal.SIGINT, previous)
            sys.stdout.flush()
        return 0

    def _on_sigint(self, signum: int, frame: FrameType | None) -> None:
        """Ctrl-C: stop a running task; ignored at the prompt."""
        if self._running:
            raise KeyboardInterrupt

    # --------------------------------------------------------- the backend

    def _run(
        self, task: str, variant: str, seed: Value, overrides: Value, world: str, limit: Value
    ) -> list[Value]:
        """``crs_repl_backend:run/7``: one run; flat answer (see ``repl.pl``)."""
        changes: dict[str, Any] = {}
        if seed != "none":
            changes["seed"] = seed
        for pair in overrides if isinstance(overrides, list) else []:
            if isinstance(pair, list) and len(pair) == 2:
                changes[str(pair[0])] = pair[1]
        if world == "continue" and self._cell is not None:
            scenario = self._cell.world.scenario
        else:
            try:
                scenario = Scenario.from_mapping(changes, self._session.scenario)
            except ParameterError as exc:
                return self._input_error(exc, changes)
        chosen = self._session.variant if variant == "default" else check_variant(variant)
        # The ranges the automata use come from the same part dimensions as
        # the world's parts: a fresh cell gives them to the knowledge base as
        # it is built (part_facts), a continued one is given them again here.
        if world != "continue" or self._cell is None:
            self._new_cell(scenario)
        else:
            apply_scenario(self._session, scenario)
        cell = self._require_cell()
        config = self._config
        total = float(limit) if isinstance(limit, (int, float)) else config.task_time_limit_s
        # The scheduler's task limit is on the world's clock, which a
        # continued run does not restart.
        config = dataclasses.replace(config, task_time_limit_s=cell.world.time_s + total)
        self._running = True
        try:
            result = Scheduler(
                self._session, cell, variant=chosen, config=config, trace=True
            ).run(task)
        except KeyboardInterrupt:
            raise KeyboardInterrupt("run stopped by Ctrl-C") from None
        finally:
            self._running = False
        self.last_result = result
        summary = result.summary()
        steps: list[Value] = [
            [s.process, s.final, round(s.t_start_s, 6), round(s.t_end_s, 6)]
            for s in result.steps
        ]
        return [
            "ok", task, chosen, result.success, result.reason,
            summary["sim_time_s"], summary["peak_force_n"], summary["insertion_depth_mm"],
            steps,
        ]

    @staticmethod
    def _input_error(exc: ParameterError, changes: dict[str, Any]) -> list[Value]:
        kind = "bad_value" if exc.key in PARAMETERS else "unknown_key"
        value = _vec(changes.get(exc.key, ""))
        return ["error", kind, exc.key, value, str(exc)]

    def _scenario_values(self) -> list[Value]:
        """``crs_repl_backend:scenario_values/1``: ``[[Key, Value], ...]``."""
        return [[k, _vec(v)] for k, v in self._session.scenario.to_dict().items()]

    def _set_scenario(self, key: str, value: Value) -> list[Value]:
        """``crs_repl_backend:set_scenario/3``: ``[ok]`` or ``[Kind, Message]``."""
        try:
            self._session.scenario = Scenario.from_mapping({key: value}, self._session.scenario)
        except ParameterError as exc:
            return ["bad_value" if key in PARAMETERS else "unknown_key", str(exc)]
        return ["ok"]

    def _world_state(self) -> list[Value]:
        """``crs_repl_backend:world_state/1``: ground truth of the live world."""
        world = self._require_cell().world
        p = world.tool_in_true_T()[:3, 3] * 1e3
        return [
            ["sim_time_s", round(world.time_s, 6)],
            ["tool_p_T_mm", [round(float(x), 4) for x in p]],
            ["insertion_depth_mm", round(world.insertion_depth_m() * 1e3, 4)],
            ["inserted", bool(world.inserted())],
            ["seed", world.scenario.seed],
        ]

    # --------------------------------------------------------------- world

    def reset_world(self) -> None:
        """Close the live world and build a fresh one from the current scenario."""
        self._new_cell(self._session.scenario)

    def _new_cell(self, scenario: Scenario) -> None:
        from crs_py.rig import Cell

        self._close_cell()
        facts = part_facts(scenario, self._session)
        self._cell = Cell(scenario, gui=self._gui, kb=facts)

    def _require_cell(self) -> "Cell":
        if self._cell is None:
            self.reset_world()
        if self._cell is None:  # pragma: no cover  (reset_world raises instead)
            raise CrsError("no live world")
        return self._cell

    def _close_cell(self) -> None:
        cell, self._cell = self._cell, None
        if cell is not None:
            cell.close()

    # ------------------------------------------------------------ lifetime

    def halt_hook(self) -> None:
        """Release the simulator and flush Python's output (``halt/0`` is coming)."""
        try:
            self._close_cell()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()

    def close(self) -> None:
        """Close the live world; idempotent. The Session stays open."""
        self._close_cell()

    def __enter__(self) -> "Repl":
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


__all__ = ["Repl", "BANNER", "BACKEND_MODULE", "REPL_FILE"]
