"""What a skill base holds: every task, skill, control skill and primitive.

:func:`catalog` lists them with the file and line that define each (the
data of ``crs list`` and of the REPL's ``skills/0``); :func:`unknown_name`
turns an unknown name into an :class:`~crs_py.errors.UnknownSkillError`
that names the known ones and the closest ("did you mean").
"""

from __future__ import annotations

import difflib
import json
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from crs_py.errors import CrsError, UnknownSkillError

if TYPE_CHECKING:
    from crs_py.session import Session

#: Kinds in the order ``crs list`` shows them.
KINDS: tuple[str, ...] = ("task", "skill", "control_skill", "primitive", "rule")


@dataclass(frozen=True)
class Entry:
    """One name of the skill base.

    Attributes:
        name: The functor, e.g. ``"touch"``.
        kind: ``task``, ``skill``, ``control_skill``, ``primitive`` or ``rule``.
        head: The head with its arguments, e.g. ``"touch(A)"``.
        body: The rule's body (a primitive: its quantity and target).
        file: Absolute path of the file that defines it.
        line: 1-based line of the definition (0 when unknown).
    """

    name: str
    kind: str
    head: str
    body: str
    file: str
    line: int

    def where(self, base: str | None = None) -> str:
        """``file:line``, the file relative to ``base`` when it lies under it."""
        path = self.file
        if base and path:
            rel = os.path.relpath(path, base)
            if not rel.startswith(".."):
                path = rel
        return f"{path}:{self.line}"

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (name, kind, head, body, file, line)."""
        return {"name": self.name, "kind": self.kind, "head": self.head, "body": self.body,
                "file": self.file, "line": self.line}


def catalog(session: "Session") -> list[Entry]:
    """Every rule and primitive of ``session``'s skill base, in load order.

    Raises:
        CrsError: The Prolog side returned something malformed.
    """
    result = session.call("crs", "crs_catalog_json", [], 1)
    if result is None or not isinstance(result[0], str):
        raise CrsError("crs_catalog_json failed")
    try:
        return [Entry(str(e["name"]), str(e["kind"]), str(e["head"]), str(e["body"]),
                      str(e["file"]), int(e["line"])) for e in json.loads(result[0])]
    except (ValueError, KeyError, TypeError) as exc:
        raise CrsError(f"crs_catalog_json returned malformed JSON: {exc}") from exc


def _functor(name: str) -> str:
    return name.split("(", 1)[0].strip()


def unknown_name(name: str, entries: list[Entry]) -> UnknownSkillError:
    """The error for an unknown task or skill ``name``: the known names and the closest.

    The message reads e.g. ``unknown skill: peg_in_hol; did you mean
    peg_in_hole? (tasks: peg_in_hole; skills: touch, fit, insert; ...)``.
    """
    names = list(dict.fromkeys(e.name for e in entries if e.kind != "primitive"))
    close = difflib.get_close_matches(_functor(name), names, n=1, cutoff=0.6)
    groups = []
    for kind in KINDS:
        of_kind = list(dict.fromkeys(e.name for e in entries if e.kind == kind))
        if of_kind:
            groups.append(f"{kind.replace('_', ' ')}s: {', '.join(of_kind)}")
    hint = f"; did you mean {close[0]}?" if close else ""
    return UnknownSkillError(name, "", known=names, suggestion=close[0] if close else None,
                             hint=f"{hint} (known {'; '.join(groups)}; see crs list)")


__all__ = ["Entry", "KINDS", "catalog", "unknown_name"]
