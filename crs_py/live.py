"""The live status of a run (``crs run``): the reduction tree with the active stage marked.

A :class:`LiveView` is a run observer (:data:`crs_py.trace.Observer`): the
scheduler calls it every control tick with the world and the tick's record.
It keeps, per stage of the task's reduction tree, whether it is done, active
or still to come (with each finished stage's Final state), and shows

- on a terminal, one screen redrawn in place (``rich``): the tree of skills
  and stages with the active node marked, each active direction's ``[F,P]``
  state, mode, force (N) and position (mm, task frame), and the elapsed
  simulated and wall time;
- elsewhere (a pipe, a log file), one plain line per stage change.

The screen is redrawn at most :data:`REFRESH_HZ` times per second of wall
time: between redraws a tick costs a comparison and a clock read. All output
goes to the given stream (``crs run`` uses stderr, so stdout keeps only the
result, and ``--json`` exactly one JSON object).

Frames: T is the task frame (x = d1, y = d3, z = d2, the hole axis); forces
and positions are shown in T, N and mm.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import IO, TYPE_CHECKING, Any

from crs_py.frames import AXIS

if TYPE_CHECKING:
    from crs_py.trace import TickRecord, WorldView

REFRESH_HZ = 5.0
"""Most screen redraws per second of wall time (a redraw costs a few ms)."""


@dataclass
class Row:
    """One line of the outline: a task, skill, stage or a stage's control skill.

    Attributes:
        depth: Indentation level (0 the task).
        process: The process text, e.g. ``"touch_to(d2)"``.
        kind: ``task``, ``skill``, ``control_skill`` or ``product``.
        stage: True for a stage (a control skill or a product of control
            skills that runs as one phase).
        status: ``todo``, ``active`` or ``done``.
        span: Simulated start and end of a stage, s (end None while it runs).
        note: What the stage does now besides its own control skills
            (``"adjusting approach_to(d2)"``).
    """

    depth: int
    process: str
    kind: str
    stage: bool = False
    status: str = "todo"
    span: tuple[float, float | None] | None = None
    note: str = ""
    children: list[int] = field(default_factory=list)


def outline(tree: Mapping[str, Any] | None) -> list[Row]:
    """The rows of a reduction tree (:meth:`crs_py.session.Session.reduce`) worth showing.

    Tasks, skills and stages are kept, concatenations are flattened into
    their parent, a product of control skills is a stage whose factors are
    shown under it, and what a control skill reduces to (its primitives) is
    left out.
    """
    rows: list[Row] = []
    if tree is None:
        return rows

    def is_stage_product(node: Mapping[str, Any]) -> bool:
        kids = node.get("children") or []
        return bool(kids) and all(k.get("kind") in ("control_skill", "product")
                                  and (k.get("kind") == "control_skill" or is_stage_product(k))
                                  for k in kids)

    def visit(node: Mapping[str, Any], depth: int, in_stage: bool) -> None:
        kind = str(node.get("kind", ""))
        kids = list(node.get("children") or [])
        if kind == "concatenation":
            for k in kids:
                visit(k, depth, in_stage)
            return
        if kind == "primitive":
            return
        if kind == "product" and not is_stage_product(node):
            return  # the primitives of a control skill
        stage = kind in ("control_skill", "product") and not in_stage
        rows.append(Row(depth, str(node.get("process", "?")), kind, stage=stage))
        if kind == "control_skill":
            return
        for k in kids:
            visit(k, depth + 1, in_stage or stage)

    visit(tree, 0, False)
    return rows


class LiveView:
    """A run observer that shows the run's progress (see the module docstring).

    Args:
        title: Words of the header, e.g. ``"peg_in_hole  crs  variant new  seed 0"``.
        tree: The task's reduction tree (None: show the running process only).
        stream: Where to write (a text stream; ``crs run`` gives stderr).
        live: Redraw one screen in place (a terminal) instead of plain lines.
        clock: Wall clock, s (monotonic; a parameter for tests).

    Attributes:
        renders: False: it shows text, never a picture of the world
            (:func:`crs_py.trace.observer_renders`).
    """

    renders = False

    def __init__(self, title: str, tree: Mapping[str, Any] | None, stream: IO[str], *,
                 live: bool, clock: Callable[[], float] = time.monotonic) -> None:
        self.title = title
        self.rows = outline(tree)
        self.stream = stream
        self.live = live
        self.clock = clock
        self.min_interval_s = 1.0 / REFRESH_HZ
        self.process = ""
        self.t_s = 0.0
        self.states: dict[str, str] = {}
        self.tick: TickRecord | None = None
        self.redraws = 0
        self._stage_rows = [i for i, r in enumerate(self.rows) if r.stage]
        self._active: int | None = None
        self._start = clock()
        self._last = -1e9
        self._screen: Any = None
        self._tree_lines: list[Any] | None = None

    def set_tree(self, tree: Mapping[str, Any] | None) -> None:
        """Show the reduction tree ``tree`` (before the first tick)."""
        self.rows = outline(tree)
        self._stage_rows = [i for i, r in enumerate(self.rows) if r.stage]
        self._active = None
        self._tree_lines = None

    def _start_screen(self) -> None:
        from rich.console import Console
        from rich.live import Live

        console = Console(file=self.stream, force_terminal=True)
        self._screen = Live(console=console, auto_refresh=False, transient=False,
                            redirect_stdout=False, redirect_stderr=False)
        self._screen.start()

    # ------------------------------------------------------------ observer

    def __call__(self, world: "WorldView", tick: "TickRecord") -> None:
        """Take one tick's record; redraw when due (at most :data:`REFRESH_HZ`)."""
        if self.live and self._screen is None:
            self._start_screen()
        changed = tick.process != self.process
        if changed:
            self._enter(tick)
        self.tick = tick
        self.t_s = tick.t_s
        if tick.states:
            self.states = tick.states
        if changed and not self.live:
            self._line()
            return
        now = self.clock()
        if self.live and (changed or now - self._last >= self.min_interval_s):
            self._last = now
            self._redraw()

    def close(self, outcome: str | None = None) -> None:
        """Show the last state (and ``outcome``) and stop redrawing."""
        if self._active is not None:
            self._finish(self.rows[self._active])
            self._active = None
        self._tree_lines = None
        if self.live and self._screen is not None:
            self._redraw(outcome)
            self._screen.stop()
            self.live = False  # closed: later ticks (none expected) write nothing
            self._screen = None
        elif not self.live and outcome is not None:
            self.stream.write(f"[{self.t_s:8.3f} s sim {self.clock() - self._start:6.1f} s wall] "
                              f"{outcome}\n")
            self.stream.flush()

    # ------------------------------------------------------------ state

    def _enter(self, tick: "TickRecord") -> None:
        """The run entered the phase ``tick.process``: move the active mark."""
        self.process = tick.process
        self._tree_lines = None
        phase = tick.phase_info
        if phase is not None and phase.kind == "adjust":
            if self._active is not None:
                self.rows[self._active].note = f"adjusting {phase.skill}"
            return
        found = None
        start = 0 if self._active is None else self._stage_rows.index(self._active)
        for i in self._stage_rows[start:]:
            if self.rows[i].process == tick.process:
                found = i
                break
        if self._active is not None and found != self._active:
            self._finish(self.rows[self._active])
        elif self._active is not None:
            self.rows[self._active].note = ""
        if found is not None and found != self._active:
            for i in self._stage_rows:
                if i < found and self.rows[i].status == "todo":
                    self.rows[i].status = "skipped"
            self.rows[found].status = "active"
            self.rows[found].span = (tick.t_s, None)
            self._active = found
        elif found is None:
            self._active = None

    def _finish(self, row: Row) -> None:
        """Mark a stage done at the current simulated time."""
        start = row.span[0] if row.span is not None else self.t_s
        row.status, row.span, row.note = "done", (start, self.t_s), ""

    def _status(self, i: int) -> str:
        """A row's status; a task or skill is active or done with its stages."""
        row = self.rows[i]
        if row.stage:
            return row.status
        below = []
        for other in self.rows[i + 1:]:
            if other.depth <= row.depth:
                break
            if other.stage:
                below.append(other.status)
        if not below:  # a factor of a product stage follows its stage
            parent = next((r for r in reversed(self.rows[:i]) if r.stage), None)
            return parent.status if parent is not None else row.status
        if "active" in below:
            return "active"
        if all(b in ("done", "skipped") for b in below):
            return "done"
        return "todo"

    def path(self) -> list[str]:
        """The active node and its ancestors, outermost first (``[task, skill, stage]``)."""
        if self._active is None:
            return [self.process] if self.process and self.process != "none" else []
        chain = [self.rows[self._active]]
        depth = chain[0].depth
        for row in reversed(self.rows[: self._active]):
            if row.depth < depth:
                chain.append(row)
                depth = row.depth
        return [r.process for r in reversed(chain)]

    # ------------------------------------------------------------ output

    def _directions(self) -> list[tuple[str, str, str, float, float]]:
        """Per active direction: name, mode, ``[F,P]`` state, force N, position mm."""
        tick = self.tick
        if tick is None:
            return []
        dirs = sorted(set(tick.states) | set(tick.commands))
        out = []
        for d in dirs:
            axis = AXIS.get(d)
            force = tick.F_Tool_T[axis] if axis is not None else float("nan")
            pos_mm = tick.p_TTool_T[axis] * 1000.0 if axis is not None else float("nan")
            mode = str(tick.commands.get(d, {}).get("mode", ""))
            out.append((d, mode, tick.states.get(d, ""), force, pos_mm))
        return out

    def _line(self) -> None:
        """One plain line: times, the active path and the directions."""
        wall = self.clock() - self._start
        where = " > ".join(self.path()) or self.process or "-"
        if self.process == "none":
            where = "end of task"
        dirs = "  ".join(f"{d} {s} F {f:+.2f} N p {p:+.2f} mm"
                         for d, _m, s, f, p in self._directions())
        self.stream.write(f"[{self.t_s:8.3f} s sim {wall:6.1f} s wall] {where}"
                          + (f"  {dirs}" if dirs else "") + "\n")
        self.stream.flush()
        self.redraws += 1

    def renderable(self, outcome: str | None = None) -> Any:
        """The screen as a ``rich`` renderable: plain styled lines (cheap to draw)."""
        from rich.console import Group
        from rich.text import Text

        wall = self.clock() - self._start
        head = Text.assemble((self.title, "bold"), "   sim ", (f"{self.t_s:7.3f} s", "cyan"),
                             "   wall ", (f"{wall:6.1f} s", "cyan"))
        if self._tree_lines is None:
            self._tree_lines = self._tree_text()
        parts: list[Any] = [head, *self._tree_lines,
                            Text.assemble("process ", (self.process or "-", "yellow")),
                            Text(f"{'dir':<4} {'mode':<9} {'[F,P]':<9} {'force N':>8}  "
                                 f"{'position mm':>11}", style="bold")]
        for d, mode, state, force, pos in self._directions():
            # Text, not markup: "[s,m]" would be read as a rich style tag
            parts.append(Text.assemble(f"{d:<4} {mode:<9} ", (f"{state:<9}", "bold"),
                                       f" {force:+8.2f}  {pos:+11.3f}"))
        if outcome:
            parts.append(Text(outcome, style="bold"))
        return Group(*parts)

    def _tree_text(self) -> list[Any]:
        """The outline as one styled line per row, with tree guides."""
        from rich.text import Text

        marks = {"done": ("✓ ", "green"), "active": ("▶ ", "bold yellow"),
                 "todo": ("  ", "dim"), "skipped": ("- ", "dim")}
        lines = []
        for i, row in enumerate(self.rows):
            guide = ""
            for depth in range(1, row.depth + 1):
                last = self._last_at(i, depth)
                if depth == row.depth:
                    guide += "└── " if last else "├── "
                else:
                    guide += "    " if last else "│   "
            text = Text(guide, style="dim")
            text.append_text(self._row_text(i, marks))
            lines.append(text)
        return lines

    def _last_at(self, i: int, depth: int) -> bool:
        """True when row ``i``'s ancestor at ``depth`` (or the row) has no later sibling."""
        for row in self.rows[i + 1:]:
            if row.depth < depth:
                return True
            if row.depth == depth:
                return False
        return True

    def _row_text(self, i: int, marks: Mapping[str, tuple[str, str]]) -> Any:
        from rich.text import Text

        row = self.rows[i]
        status = self._status(i)
        mark, style = marks.get(status, ("  ", ""))
        text = Text(mark, style=style)
        text.append(row.process, style=style if status != "todo" else "")
        if row.span is not None:
            start, end = row.span
            text.append(f"  {start:.3f}-{end:.3f} s" if end is not None else f"  since {start:.3f} s",
                        style="dim")
        if row.note:
            text.append(f"  ({row.note})", style="magenta")
        return text

    def _redraw(self, outcome: str | None = None) -> None:
        if self._screen is not None:
            self._screen.update(self.renderable(outcome), refresh=True)
            self.redraws += 1


class _Chain:
    """Observers called in turn; it renders when one of them does."""

    def __init__(self, observers: Sequence[Callable[["WorldView", "TickRecord"], None]]) -> None:
        from crs_py.trace import observer_renders

        self.observers = tuple(observers)
        self.renders = any(observer_renders(o) for o in self.observers)

    def __call__(self, world: "WorldView", tick: "TickRecord") -> None:
        for observer in self.observers:
            observer(world, tick)


def combine(observers: Sequence[Callable[["WorldView", "TickRecord"], None] | None]
            ) -> Callable[["WorldView", "TickRecord"], None] | None:
    """One observer calling each of ``observers`` (None ones left out) in order.

    It has ``renders`` (:func:`crs_py.trace.observer_renders`) when one of
    them renders.
    """
    live = [o for o in observers if o is not None]
    if not live:
        return None
    if len(live) == 1:
        return live[0]
    return _Chain(live)


def view_for(args: Any, scenario: Any, stdout: IO[str] | None = None,
             stderr: IO[str] | None = None) -> LiveView:
    """The live view ``crs run`` uses for its parsed ``args`` and scenario.

    The screen is redrawn in place on stderr when both stdout and stderr are
    terminals and ``--json`` is absent; otherwise plain lines go to stderr
    (stdout keeps the result alone).
    """
    import sys

    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    live = out.isatty() and err.isatty() and not getattr(args, "json", False)
    parts = [str(args.task), f"{args.controller} controller"]
    if args.controller == "crs":
        parts.append(f"variant {args.variant}")
    parts.append(f"seed {scenario.seed}")
    return LiveView("  ".join(parts), None, err, live=live)
