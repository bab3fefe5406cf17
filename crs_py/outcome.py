"""Why a run or a step ended, as structured data and in plain words.

The executor reports a run's end as a Prolog term, e.g.
``skill_failed(touch(d2),failed(d2,approach_to(d2),[s,m]))``, and a step's
Final as the states it ended in, e.g. ``[d2-[l,s]]``. :class:`Outcome` keeps
that text (it *is* the text: an ``Outcome`` is a ``str``, so code comparing
``result.reason == "inserted"`` keeps working) and adds its parts:

* ``kind``: what happened (``"inserted"``, ``"failed"``, ``"timeout"``,
  ``"force_limit"``, ``"states"``...);
* ``skill``: the skill that failed, ``process``: the control skill (or
  process) concerned, ``direction``: its direction;
* ``state``: that direction's state as a list ``[Force, Position]``, and
  ``states``: every direction's state (``{"d2": ["l", "s"]}``);
* ``message``: a sentence, e.g. ``"touch(d2): approach_to(d2) touched short:
  force s while position m"``. It never shows a Prolog variable name.

:meth:`Outcome.to_dict` is the JSON form (``text`` holds the term text).
State letters: ``m`` more than the range, ``s`` suitable, ``l`` less,
``msl`` not known (see ``docs/notation.md``).
"""

from __future__ import annotations

import re
from typing import Any

#: Plain words for how a control skill fails, by its name (functor).
FAILURE_WORDS: dict[str, str] = {
    "approach_to": "touched short",
    "touch_to": "missed",
    "keep_to_leave": "lost the surface",
    "push_to": "went past the bottom",
}

#: Sentences for the reasons that are single words.
_WORDS: dict[str, str] = {
    "inserted": "the shaft is at the bottom of the hole",
    "success": "the task's goal holds",
    "believed_success_not_inserted":
        "the skills ended in success but the shaft is not at the bottom of the hole",
    "fail": "the task failed",
    "force_limit": "stopped: the contact force reached the force limit",
    "workspace": "stopped: the motion would leave the robot's workspace",
    "sensor_fault": "the force sensor gave no valid reading",
    "unreachable_pose": "the arm cannot reach the commanded pose",
    "unreachable": "the arm cannot reach the commanded pose",
    "timeout": "ran past its time limit",
    "missed": "the shaft slid past the hole",
    "not_inserted": "the shaft is not at the bottom of the hole",
    "stopped": "stopped by the safety layer",
    "end": "ended",
    "ok": "done",
    "error": "ended by an error",
    "settle_limit": "the states did not settle",
}

_VAR = re.compile(r"(?<![A-Za-z0-9_'])_(?:G|_)?[0-9]+\b")


def hide_variables(text: str) -> str:
    """``text`` with Prolog's internal variable names (``_3194``, ``_G12``) shown as ``_``.

    A variable that occurs more than once is named ``_A``, ``_B``... so that
    sharing stays visible.
    """
    names = _VAR.findall(text)
    repeated = sorted({n for n in names if names.count(n) > 1}, key=names.index)
    letters = {n: f"_{chr(ord('A') + i % 26)}{i // 26 or ''}" for i, n in enumerate(repeated)}
    return _VAR.sub(lambda m: letters.get(m.group(0), "_"), text)


def split_args(text: str) -> list[str]:
    """The top-level arguments of a compound term's text (``f(a,g(b,c))`` -> ``[a, g(b,c)]``)."""
    if "(" not in text or not text.endswith(")"):
        return []
    inner = text[text.index("(") + 1:-1]
    args: list[str] = []
    depth, start = 0, 0
    for i, ch in enumerate(inner):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            args.append(inner[start:i])
            start = i + 1
    args.append(inner[start:])
    return [a.strip() for a in args]


def _split_list(text: str) -> list[str] | None:
    """The elements of a list's text (``[a,b-[c]]``), or None if it is not one."""
    text = text.strip()
    if not (text.startswith("[") and text.endswith("]")):
        return None
    if text == "[]":
        return []
    return split_args("l(" + text[1:-1] + ")")


def _pair(text: str) -> list[str] | None:
    """A state ``[F,P]`` as ``["F", "P"]``, or None."""
    items = _split_list(text)
    if items is None or len(items) != 2 or any(not re.fullmatch(r"[a-z]+", i) for i in items):
        return None
    return items


def _states(text: str) -> dict[str, list[str]] | None:
    """``[d1-[s,s],d2-[l,s]]`` (or without the brackets) as a dict, or None."""
    items = _split_list(text)
    if items is None:
        items = split_args("l(" + text + ")")
    out: dict[str, list[str]] = {}
    for item in items:
        d, sep, s = item.partition("-")
        pair = _pair(s)
        if not sep or pair is None or not re.fullmatch(r"d[0-9]+", d):
            return None
        out[d] = pair
    return out or None


def _state_words(state: list[str]) -> str:
    return f"force {state[0]} while position {state[1]}"


def _states_words(states: dict[str, list[str]]) -> str:
    return "; ".join(f"{d}: force {s[0]}, position {s[1]}" for d, s in states.items())


class Outcome(str):
    """Why a run or step ended: the term text plus its parts (see the module doc).

    ``Outcome(text)`` parses ``text``; an unknown shape gets ``kind`` = its
    name and a message made from the text itself.

    Attributes:
        kind: What happened, e.g. ``"failed"``, ``"timeout"``, ``"inserted"``, ``"states"``.
        skill: The skill that failed (``"touch(d2)"``), or None.
        process: The control skill or process concerned (``"approach_to(d2)"``), or None.
        direction: Its direction (``"d2"``), or None.
        state: That direction's state ``[Force, Position]``, or None.
        states: Every direction's state, ``{"d2": ["l", "s"]}`` (may be empty).
        message: The outcome in plain words.
    """

    kind: str
    skill: str | None
    process: str | None
    direction: str | None
    state: list[str] | None
    states: dict[str, list[str]]
    message: str

    def __new__(cls, text: str = "") -> "Outcome":
        clean = hide_variables(str(text))
        self = super().__new__(cls, clean)
        self.skill = self.process = self.direction = None
        self.state = None
        self.states = {}
        self._parse(clean)
        return self

    @property
    def text(self) -> str:
        """The term text (the plain ``str`` value)."""
        return str.__str__(self)

    def _parse(self, text: str) -> None:
        name = text.split("(", 1)[0].strip()
        args = split_args(text)
        self.kind = name or "none"
        if name == "skill_failed" and len(args) == 2:
            why = Outcome(args[1])
            self.kind, self.process, self.direction = why.kind, why.process, why.direction
            self.state, self.states = why.state, why.states
            self.skill = args[0]
            self.message = f"{args[0]}: {why.message}"
        elif name in ("failed", "adjust_failed") and len(args) == 3:
            self.direction, self.process = args[0], args[1]
            self.state = _pair(args[2])
            if self.state is not None:
                self.states = {args[0]: self.state}
            functor = args[1].split("(", 1)[0]
            if name == "failed":
                verb = FAILURE_WORDS.get(functor, "failed")
                self.message = f"{args[1]} {verb}"
            else:
                self.message = f"the adjustment {args[1]} failed"
            if self.state is not None:
                self.message += f": {_state_words(self.state)}"
            else:
                self.message += f" in state {args[2]}"
        elif name == "no_switch" and len(args) == 2:
            self.process = args[0]
            self.states = _states(args[1]) or {}
            shown = _states_words(self.states) if self.states else args[1]
            self.message = f"stage {args[0]} ended ({shown}) and no next stage accepts that"
        elif name == "no_stage_after_adjust" and len(args) == 2:
            self.direction = args[0]
            self.state = _pair(args[1])
            shown = _state_words(self.state) if self.state else args[1]
            self.message = f"after adjusting {args[0]} ({shown}) no stage accepts the states"
        elif name == "adjust_limit" and len(args) == 1:
            self.message = f"gave up after {args[0]} adjustments"
        elif name == "timeout" and len(args) == 1:
            self.process = args[0]
            what = "the task" if args[0] == "task" else args[0]
            self.message = f"{what} ran past its time limit"
        elif name == "error" and args:
            self.message = f"ended by an error: {text[len('error('):-1]}"
        elif (states := _states(text)) is not None:
            self.kind, self.states = "states", states
            if len(states) == 1:
                self.direction, self.state = next(iter(states.items()))
            self.message = _states_words(states)
        elif (pair := _pair(text)) is not None:
            self.kind, self.state, self.states = "state", pair, {}
            self.message = _state_words(pair)
        elif name in _WORDS and not args:
            self.message = _WORDS[name]
        else:
            self.message = text.replace("_", " ") if re.fullmatch(r"[a-z_]+", text) else text

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: kind, skill, process, direction, state, states, message, text."""
        return {
            "kind": self.kind,
            "skill": self.skill,
            "process": self.process,
            "direction": self.direction,
            "state": self.state,
            "states": self.states,
            "message": self.message,
            "text": self.text,
        }


def as_outcome(value: str) -> Outcome:
    """``value`` as an :class:`Outcome` (itself when it already is one)."""
    return value if isinstance(value, Outcome) else Outcome(value)


__all__ = ["Outcome", "as_outcome", "hide_variables", "split_args", "FAILURE_WORDS"]
