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
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Iterable, Iterator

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


def write_trace(path: str | Path, records: Iterable[TickRecord]) -> int:
    """Write ``records`` to ``path`` as JSON Lines; returns the number of lines.

    Raises:
        InputError: the file cannot be written (the message names it).
    """
    path = Path(path)
    count = 0
    try:
        with path.open("w", encoding="utf-8") as out:
            for record in records:
                out.write(json.dumps(tick_to_dict(record), separators=(",", ":")))
                out.write("\n")
                count += 1
    except OSError as exc:
        raise InputError(f"{path}: cannot write trace: {exc.strerror or exc}") from None
    return count


def read_trace(path: str | Path) -> Iterator[TickRecord]:
    """Read a trace written by :func:`write_trace` back as tick records.

    Raises:
        InputError: the file is missing or a line is not a tick object
            (the message names the file and line).
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise InputError(f"{path}: cannot read trace: {exc.strerror or exc}") from None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
            p = [_num(v) for v in obj["p_TTool_T"]]
            f = [_num(v) for v in obj["F_Tool_T"]]
            yield TickRecord(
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
