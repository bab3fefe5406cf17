"""Plot a run: tool position and contact force per task direction over time.

The figure has two panels sharing the time axis: the measured tool position in
the task frame T (mm; d1 = x, d3 = y, d2 = z the hole axis) and the measured
contact force on the tool in T (N, the reaction along +D as the task frame
contract defines it). The executed steps (control skills, or the scripted
controller's phases) are shaded and labelled with their Final states, and the
force limit is drawn. When the trace carries automaton states (the CRS
controller), a third panel shows, per direction, the force and position state
(m / s / l / msl) of the running control skill over time.
Uses matplotlib's Agg backend, so it needs no display.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

from crs_py.errors import InputError
from crs_py.outcome import Outcome
from crs_py.trace import RunResult, Step, TickRecord

#: Task-frame axes as the paper names its directions (x = d1, y = d3, z = d2).
AXIS_NAMES: tuple[str, str, str] = ("d1 (x)", "d3 (y)", "d2 (z)")
_COLOURS = ("tab:red", "tab:green", "tab:blue")
#: Colour of each qualitative state in the state panel.
STATE_COLOURS: dict[str, str] = {"m": "tab:red", "s": "tab:green", "l": "tab:blue", "msl": "0.7"}


def state_segments(trace: Sequence[TickRecord]) -> dict[str, list[tuple[float, float, str]]]:
    """Per ``"d2 F"`` / ``"d2 P"`` row, the runs ``(t0, t1, state)`` of constant state.

    A tick's ``states[d]`` is the product state ``[F,P]`` of direction d.
    """
    rows: dict[str, list[tuple[float, float, str]]] = {}
    t_prev = trace[0].t_s if trace else 0.0
    for record in trace:
        for d, text in record.states.items():
            parts = text.strip("[]").split(",")
            if len(parts) != 2:
                continue
            for quantity, value in zip(("F", "P"), parts):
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
            steps.append(Step(record.process, Outcome(""), t_prev, record.t_s))
        t_prev = record.t_s
    return [s for s in steps if s.process]


def plot_run(result: RunResult, path: str | Path, *, title: str = "",
             force_limit_n: float | None = None) -> None:
    """Write the position/force plot of ``result`` as a PNG at ``path``.

    Args:
        result: A run with its per-tick trace.
        path: Output PNG file.
        title: Figure title (a default from the summary when empty).
        force_limit_n: Drawn as a dashed line on the force panel when given, N.

    Raises:
        InputError: the result has no trace, or the file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trace = result.trace
    if not trace:
        raise InputError("cannot plot a run without a trace (run with tracing on)")
    t = [r.t_s for r in trace]
    rows = state_segments(trace)
    if rows:
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8.0, 7.5), dpi=100,
                                 gridspec_kw={"height_ratios": [3, 3, 1.4]})
        ax_p, ax_f, ax_s = axes
    else:
        fig, (ax_p, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(8.0, 6.0), dpi=100)
        ax_s = None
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
        steps = result.steps or steps_from_trace(trace)
        for k, step in enumerate(steps):
            for ax in (ax_p, ax_f):
                ax.axvspan(step.t_start_s, step.t_end_s,
                           color="0.85" if k % 2 == 0 else "0.95", zorder=0)
                ax.axvline(step.t_start_s, color="0.5", linewidth=0.5, zorder=1)
            label = step.process + (f"\n-> {step.final}" if step.final else "")
            ax_p.text((step.t_start_s + step.t_end_s) / 2.0, 1.01 + 0.09 * (k % 2), label,
                      transform=ax_p.get_xaxis_transform(), ha="center", va="bottom",
                      fontsize=6.5, clip_on=False)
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
            ax_s.set_ylabel("state", fontsize=8)
            ax_s.legend(handles=[Patch(color=c, label=k) for k, c in STATE_COLOURS.items()],
                        loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=6, ncol=4,
                        frameon=False)
            for step in steps:
                ax_s.axvline(step.t_start_s, color="0.3", linewidth=0.5)
        (ax_s if ax_s is not None else ax_f).set_xlabel("simulated time [s]")
        ax_p.legend(loc="upper right", fontsize=7)
        ax_f.legend(loc="upper right", fontsize=7)
        if not title:
            title = (f"{'success' if result.success else 'failure'} ({result.reason}), "
                     f"peak {result.peak_force_n:.1f} N, "
                     f"depth {result.insertion_depth_mm:.2f} mm")
        fig.suptitle(title, fontsize=9, y=0.99)
        fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))
        try:
            fig.savefig(str(path), format="png")
        except OSError as exc:
            raise InputError(f"{path}: cannot write plot: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
