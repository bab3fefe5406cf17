"""The per-tick trace of a run as a JSON Lines file, and reading it back.

``trace.jsonl`` holds one JSON object per control tick, in time order, with the
fields of :class:`crs_py.trace.TickRecord`:

- ``t_s``: simulated time at the end of the tick, s;
- ``p_TTool_T``: measured tool (shaft-bottom centre) position in the task frame T, m;
- ``F_Tool_T``: measured wrench on the tool in T (fx, fy, fz, tx, ty, tz), N and N m;
- ``commands``: per direction, ``{"mode", "output", "speed"}``;
- ``qualitative``: per ``"direction/quantity"``, ``more``/``suit``/``less``;
- ``process``: the control skill (or controller phase) that drove the tick;
- ``states``: per direction, the automaton state.

Floats are written with 9 significant digits (sub-micrometre, sub-micronewton),
so two runs with the same seed give byte-identical files.

The last line marks the trace complete: ``{"end": {"ticks": N, "run_id": ID}}``
(``run_id`` the run it belongs to, as in its ``summary.json``).
:func:`read_trace` refuses a file without it. Every artefact of a run is
written atomically (:func:`atomic_path`: a temporary file in the same folder,
renamed into place when whole), so an interrupted run leaves either the old
file, no file, or the whole new one; :func:`check_run_dir` tells whether a
folder holds one complete run.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from crs_py.errors import InputError
from crs_py.trace import TickRecord


def _clean(value: Any) -> Any:
    """A JSON-safe copy: floats rounded to 9 significant digits, NaN/inf as null."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            return None
        return float(f"{value:.9g}")
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    try:  # numpy scalars and arrays
        return _clean(value.tolist())
    except AttributeError:
        return str(value)


def _num(value: Any) -> float:
    """A float from a trace field; null (a missing reading) becomes NaN."""
    return math.nan if value is None else float(value)


def tick_to_dict(record: TickRecord) -> dict[str, Any]:
    """One tick record as the dict written on its line."""
    return {
        "t_s": _clean(float(record.t_s)),
        "p_TTool_T": _clean(list(record.p_TTool_T)),
        "F_Tool_T": _clean(list(record.F_Tool_T)),
        "commands": _clean(record.commands),
        "qualitative": _clean(record.qualitative),
        "process": record.process,
        "states": _clean(record.states),
    }


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write; renamed to ``path`` when the block ends cleanly.

    The temporary name keeps the suffix (``.tmp-PID-plot.png``), so writers
    that pick the format by extension still work. On any exception, an
    interrupt included, the temporary file is removed and ``path`` is untouched.
    """
    path = Path(path)
    tmp = path.with_name(f".tmp-{os.getpid()}-{path.name}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_trace(path: str | Path, records: Iterable[TickRecord], run_id: str = "") -> int:
    """Write ``records`` to ``path`` as JSON Lines, atomically, with the end line; returns the tick count.

    Args:
        path: The file to write.
        records: The ticks, in time order.
        run_id: The run the trace belongs to (its ``summary.json`` names the same).

    Raises:
        InputError: the file cannot be written (the message names it).
    """
    path = Path(path)
    count = 0
    try:
        with atomic_path(path) as tmp, tmp.open("w", encoding="utf-8") as out:
            for record in records:
                out.write(json.dumps(tick_to_dict(record), separators=(",", ":")))
                out.write("\n")
                count += 1
            out.write(json.dumps({"end": {"ticks": count, "run_id": run_id}}, separators=(",", ":")))
            out.write("\n")
            out.flush()
            os.fsync(out.fileno())
    except OSError as exc:
        raise InputError(f"{path}: cannot write trace: {exc.strerror or exc}") from None
    return count


def trace_end(path: str | Path) -> dict[str, Any]:
    """The end line of a trace file (``{"ticks", "run_id"}``).

    Raises:
        InputError: the file is missing or has no end line (an incomplete trace).
    """
    path = Path(path)
    try:
        with path.open("rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - 4096))
            tail = f.read().decode("utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise InputError(f"{path}: cannot read trace: {exc.strerror or exc}") from None
    last = tail[-1] if tail else ""
    try:
        end = json.loads(last)["end"]
        return {"ticks": int(end["ticks"]), "run_id": str(end.get("run_id", ""))}
    except (ValueError, KeyError, TypeError):
        raise InputError(f"{path}: incomplete trace: no end line") from None


def read_trace(path: str | Path) -> Iterator[TickRecord]:
    """Read a trace written by :func:`write_trace` back as tick records.

    Raises:
        InputError: the file is missing, a line is not a tick object, or the
            end line is missing or disagrees with the tick count (the message
            names the file and line).
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise InputError(f"{path}: cannot read trace: {exc.strerror or exc}") from None
    count = 0
    ended = False
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if ended:
            raise InputError(f"{path}:{number}: a line after the end line")
        try:
            obj = json.loads(line)
            if "end" in obj:
                ended = True
                if int(obj["end"]["ticks"]) != count:
                    raise InputError(f"{path}:{number}: the end line says {obj['end']['ticks']}"
                                     f" ticks, the file holds {count}")
                continue
            p = [_num(v) for v in obj["p_TTool_T"]]
            f = [_num(v) for v in obj["F_Tool_T"]]
            record = TickRecord(
                t_s=float(obj["t_s"]),
                p_TTool_T=(p[0], p[1], p[2]),
                F_Tool_T=(f[0], f[1], f[2], f[3], f[4], f[5]),
                qualitative=dict(obj.get("qualitative", {})),
                commands=dict(obj.get("commands", {})),
                process=str(obj.get("process", "")),
                states=dict(obj.get("states", {})),
            )
        except (ValueError, KeyError, IndexError, TypeError) as exc:
            raise InputError(f"{path}:{number}: not a trace tick: {exc}") from None
        count += 1
        yield record
    if not ended:
        raise InputError(f"{path}: incomplete trace: no end line after {count} ticks")


#: The files ``crs run --out`` writes (``summary.json`` last: it completes the run).
ARTEFACTS: tuple[str, ...] = (
    "trace.jsonl", "plot.png", "final.png", "run.gif", "scenario.toml", "summary.json",
)


def check_run_dir(path: str | Path) -> dict[str, Any]:
    """The summary of the one complete run in folder ``path``.

    A folder holds a complete run when its ``summary.json`` exists and parses,
    every artefact it lists exists, and the trace's end line names the same
    ``run_id``.

    Raises:
        InputError: what is missing or inconsistent (the message names the file).
    """
    folder = Path(path)
    summary_path = folder / "summary.json"
    try:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        run_id = str(summary["run_id"])
        listed = [str(name) for name in summary["artefacts"]]
    except OSError as exc:
        raise InputError(f"{summary_path}: no complete run: {exc.strerror or exc}") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{summary_path}: not a run summary: {exc}") from None
    for name in listed:
        if not (folder / name).is_file():
            raise InputError(f"{folder / name}: listed in summary.json but missing")
    if "trace.jsonl" in listed:
        end = trace_end(folder / "trace.jsonl")
        if end["run_id"] != run_id:
            raise InputError(f"{folder / 'trace.jsonl'}: belongs to run {end['run_id']!r},"
                             f" summary.json to {run_id!r}")
    return dict(summary)
