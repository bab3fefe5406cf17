"""Plot a run: tool position and contact force per task direction over time.

The figure has two panels sharing the time axis: the measured tool position in
the task frame T (mm; d1 = x, d3 = y, d2 = z the hole axis) and the measured
contact force on the tool in T (N, the reaction along +D as the task frame
contract defines it). The executed steps (control skills, or the scripted
controller's phases) are shaded and numbered (numbers that would overlap are
stacked in rows), a key under the panels names each step with its times and
Final state, and the force limit is drawn. The title names the task,
controller, automaton variant, seed and outcome. When the trace carries automaton states (the CRS
controller), a third panel shows, per direction, the force and position state
(m / s / l / msl) of the running control skill over time.
Uses matplotlib's Agg backend, so it needs no display.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Sequence

from crs_py.errors import InputError
from crs_py.outcome import Outcome
from crs_py.trace import STATE_PAIRS, RunResult, Step, TickRecord

#: Task-frame axes as the paper names its directions (x = d1, y = d3, z = d2).
AXIS_NAMES: tuple[str, str, str] = ("d1 (x)", "d3 (y)", "d2 (z)")
_COLOURS = ("tab:red", "tab:green", "tab:blue")
#: Colour of each qualitative state in the state panel.
STATE_COLOURS: dict[str, str] = {"m": "tab:red", "s": "tab:green", "l": "tab:blue", "msl": "0.7"}


def state_segments(trace: Sequence[TickRecord]) -> dict[str, list[tuple[float, float, str]]]:
    """Per ``"d2 F"`` / ``"d2 P"`` row, the runs ``(t0, t1, state)`` of constant state.

    A tick's ``states[d]`` is the product state ``[F,P]`` of direction d
    (read through :data:`crs_py.trace.STATE_PAIRS`; any other text is left out).
    """
    rows: dict[str, list[tuple[float, float, str]]] = {}
    t_prev = trace[0].t_s if trace else 0.0
    for record in trace:
        for d, text in record.states.items():
            pair = STATE_PAIRS.get(text)
            if pair is None:
                continue
            for quantity, value in zip(("F", "P"), pair):
                runs = rows.setdefault(f"{d} {quantity}", [])
                if runs and runs[-1][2] == value and runs[-1][1] >= t_prev - 1e-9:
                    runs[-1] = (runs[-1][0], record.t_s, value)
                else:
                    runs.append((t_prev, record.t_s, value))
        t_prev = record.t_s
    return dict(sorted(rows.items()))


def steps_from_trace(trace: Sequence[TickRecord]) -> list[Step]:
    """Steps recovered from the ``process`` field when a result carries none.

    A step is a maximal run of consecutive ticks with the same process name;
    its ``final`` is unknown here and left empty.
    """
    steps: list[Step] = []
    t_prev = 0.0
    for record in trace:
        if steps and steps[-1].process == record.process:
            steps[-1].t_end_s = record.t_s
        else:
            steps.append(Step(record.process, Outcome.empty(), t_prev, record.t_s))
        t_prev = record.t_s
    return [s for s in steps if s.process]


def run_title(result: RunResult, meta: Mapping[str, Any] | None = None) -> str:
    """Two title lines: task, controller, variant and seed; then the outcome.

    Args:
        result: The run.
        meta: What the run was (``crs run``'s report or ``summary.json``):
            ``task``, ``controller``, ``fsa`` (the variant), ``seed`` or
            ``scenario.seed``; missing keys are left out.
    """
    meta = meta or {}
    scenario = meta.get("scenario") if isinstance(meta.get("scenario"), Mapping) else {}
    seed = meta.get("seed", scenario.get("seed") if scenario else None)
    variant = meta.get("variant", meta.get("fsa"))
    first = str(meta.get("task") or "run")
    words = []
    if meta.get("controller"):
        words.append(f"{meta['controller']} controller")
    if variant:
        words.append(f"variant {variant}")
    if seed is not None:
        words.append(f"seed {seed}")
    if words:
        first += " \u2014 " + ", ".join(words)
    second = (f"{'SUCCESS' if result.success else 'FAILED'} ({result.reason}): "
              f"{result.sim_time_s:.2f} s, peak {result.peak_force_n:.1f} N, "
              f"depth {result.insertion_depth_mm:.2f} mm")
    return f"{first}\n{second}"


def stack_rows(spans: Sequence[tuple[float, float]]) -> list[int]:
    """Rows for labels occupying the x ``spans`` (lo, hi): the lowest row where each
    fits without overlapping an earlier label (greedy, in order)."""
    ends: list[float] = []  # per row, the right end of its last label
    rows = []
    for lo, hi in spans:
        for row, end in enumerate(ends):
            if lo > end:
                ends[row] = hi
                rows.append(row)
                break
        else:
            ends.append(hi)
            rows.append(len(ends) - 1)
    return rows


def plot_run(result: RunResult, path: str | Path, *, title: str = "",
             force_limit_n: float | None = None,
             meta: Mapping[str, Any] | None = None) -> None:
    """Write the position/force plot of ``result`` as a PNG at ``path``.

    Args:
        result: A run with its per-tick trace.
        path: Output PNG file.
        title: Figure title (default :func:`run_title` of ``result`` and ``meta``).
        force_limit_n: Drawn as a dashed line on the force panel when given, N.
        meta: What the run was, for the default title (see :func:`run_title`).

    Raises:
        InputError: the result has no trace, or the file cannot be written.
    """
    import matplotlib.pyplot as plt

    fig = figure_run(result, title=title, force_limit_n=force_limit_n, meta=meta)
    try:
        try:
            fig.savefig(str(path), format="png")
        except OSError as exc:
            raise InputError(f"{path}: cannot write plot: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)


def figure_run(result: RunResult, *, title: str = "", force_limit_n: float | None = None,
               meta: Mapping[str, Any] | None = None) -> Any:
    """The matplotlib Figure of :func:`plot_run` (the caller closes it).

    The step numbers are Text artists with gid ``"step-label"``.

    Raises:
        InputError: the result has no trace.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trace = result.trace
    if not trace:
        raise InputError("cannot plot a run without a trace (run with tracing on)")
    t = [r.t_s for r in trace]
    rows = state_segments(trace)
    steps = result.steps or steps_from_trace(trace)
    key_lines = max(1, math.ceil(len(steps) / (2 if len(steps) > 8 else 1)))
    key_h = 0.32 + 0.16 * key_lines
    if rows:
        fig, axes = plt.subplots(4, 1, figsize=(8.0, 7.5 + key_h), dpi=100,
                                 gridspec_kw={"height_ratios": [3, 3, 1.4, key_h * 1.2]})
        ax_p, ax_f, ax_s, ax_k = axes
        ax_s.sharex(ax_p)
    else:
        fig, (ax_p, ax_f, ax_k) = plt.subplots(3, 1, figsize=(8.0, 6.0 + key_h), dpi=100,
                                               gridspec_kw={"height_ratios": [3, 3, key_h * 1.2]})
        ax_s = None
    ax_f.sharex(ax_p)
    try:
        for i, (name, colour) in enumerate(zip(AXIS_NAMES, _COLOURS)):
            ax_p.plot(t, [r.p_TTool_T[i] * 1e3 for r in trace], color=colour,
                      label=name, linewidth=1.0)
            ax_f.plot(t, [r.F_Tool_T[i] for r in trace], color=colour,
                      label=f"F {name}", linewidth=0.8)
        ax_p.axhline(0.0, color="0.6", linewidth=0.6)
        ax_f.axhline(0.0, color="0.6", linewidth=0.6)
        if force_limit_n is not None and math.isfinite(force_limit_n):
            ax_f.axhline(force_limit_n, color="k", linestyle="--", linewidth=0.8,
                         label="force limit")
        for k, step in enumerate(steps):
            for ax in (ax_p, ax_f):
                ax.axvspan(step.t_start_s, step.t_end_s,
                           color="0.85" if k % 2 == 0 else "0.95", zorder=0)
                ax.axvline(step.t_start_s, color="0.5", linewidth=0.5, zorder=1)
        ax_p.set_ylabel("tool position in T [mm]")
        ax_f.set_ylabel("contact force on tool in T [N]")
        if ax_s is not None:
            from matplotlib.patches import Patch

            names = list(rows)
            for y, name in enumerate(names):
                runs = rows[name]
                ax_s.broken_barh([(a, max(b - a, 1e-4)) for a, b, _ in runs], (y - 0.4, 0.8),
                                 facecolors=[STATE_COLOURS.get(v, "k") for _, _, v in runs])
            ax_s.set_yticks(range(len(names)), names, fontsize=7)
            ax_s.set_ylim(-0.6, len(names) - 0.4)
            ax_s.set_ylabel("state [F,P]", fontsize=8)
            ax_s.legend(handles=[Patch(color=c, label=k) for k, c in STATE_COLOURS.items()],
                        loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=6, ncol=4,
                        frameon=False)
            for step in steps:
                ax_s.axvline(step.t_start_s, color="0.3", linewidth=0.5)
        (ax_s if ax_s is not None else ax_f).set_xlabel("simulated time [s]")
        ax_p.legend(loc="upper right", fontsize=7)
        ax_f.legend(loc="upper right", fontsize=7)
        fig.suptitle(title or run_title(result, meta), fontsize=9, y=0.995)
        # The key: one line per step, in one or two columns.
        ax_k.axis("off")
        entries = [f"{k + 1:>2}  {s.process}  {s.t_start_s:.2f}-{s.t_end_s:.2f} s"
                   + (f"  -> {s.final}" if s.final else "") for k, s in enumerate(steps)]
        columns = 2 if len(entries) > 8 else 1
        per = math.ceil(len(entries) / columns) if entries else 0
        for c in range(columns):
            ax_k.text(0.0 + 0.5 * c, 1.0, "\n".join(entries[c * per:(c + 1) * per]),
                      transform=ax_k.transAxes, ha="left", va="top", fontsize=7,
                      family="monospace")
        fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
        _number_steps(fig, ax_p, steps)
    except BaseException:
        plt.close(fig)
        raise
    return fig


def _number_steps(fig: Any, ax: Any, steps: Sequence[Step]) -> None:
    """Write each step's number above ``ax`` at its middle, in rows that do not overlap."""
    renderer = fig.canvas.get_renderer()
    texts = []
    for k, step in enumerate(steps):
        texts.append(ax.text((step.t_start_s + step.t_end_s) / 2.0, 1.01, str(k + 1),
                             transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                             fontsize=7, clip_on=False, gid="step-label",
                             bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "0.6",
                                   "lw": 0.5}))
    boxes = [tx.get_window_extent(renderer) for tx in texts]
    rows = stack_rows([(b.x0 - 1.0, b.x1 + 1.0) for b in boxes])
    height = max((b.height for b in boxes), default=0.0)
    axes_h = ax.get_window_extent(renderer).height or 1.0
    for tx, row in zip(texts, rows):
        tx.set_y(1.01 + row * (height + 2.0) / axes_h)
