"""Why a run or a step ended, as structured data and in plain words.

The executor reports a run's end as a Prolog term, e.g.
``skill_failed(touch(d2),failed(d2,approach_to(d2),[s,m]))``, and a step's
Final as the states it ended in, e.g. ``[d2-[l,s]]``. :class:`Outcome` keeps
that text (it *is* the text: an ``Outcome`` is a ``str``, so code comparing
``result.reason == "inserted"`` keeps working) and adds its parts. The parts
are never read back from the text: Prolog decomposes its own terms
(``crs_outcome_fields/2`` of ``prolog/crs_outcome.pl``, read by
:meth:`Outcome.from_fields`), Python builds the outcomes it makes itself
(:meth:`Outcome.word`, :meth:`Outcome.timeout`, :meth:`Outcome.error`,
:meth:`Outcome.of_states`) from their parts, and a trace's summary gives
them back whole (:meth:`Outcome.from_dict`):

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

from collections.abc import Mapping, Sequence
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

#: The characters of a plain word (``not_inserted``), shown with ``_`` as a space.
_WORD_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz_")

#: The fields of ``crs_outcome_fields/2`` before the ``Dir, F, P`` triples.
_HEAD = 9


def _state_words(state: Sequence[str]) -> str:
    return f"force {state[0]} while position {state[1]}"


def _states_words(states: Mapping[str, Sequence[str]]) -> str:
    return "; ".join(f"{d}: force {s[0]}, position {s[1]}" for d, s in states.items())


def _plain(word: str) -> str:
    """``word`` with ``_`` as a space if it is a plain word (a-z and ``_``), else itself."""
    return word.replace("_", " ") if word and set(word) <= _WORD_CHARS else word


def _message(form: str, kind: str, process: str | None, functor: str, direction: str | None,
             detail: str, state: list[str] | None, states: Mapping[str, list[str]]) -> str:
    """The plain words of an outcome of the form ``form`` (see ``prolog/crs_outcome.pl``)."""
    if form in ("failed", "adjust_failed"):
        if form == "failed":
            message = f"{process} {FAILURE_WORDS.get(functor, 'failed')}"
        else:
            message = f"the adjustment {process} failed"
        return message + (f": {_state_words(state)}" if state is not None else f" in state {detail}")
    if form == "no_switch":
        shown = _states_words(states) if states else detail
        return f"stage {process} ended ({shown}) and no next stage accepts that"
    if form == "no_stage_after_adjust":
        shown = _state_words(state) if state is not None else detail
        return f"after adjusting {direction} ({shown}) no stage accepts the states"
    if form == "adjust_limit":
        return f"gave up after {detail} adjustments"
    if form == "timeout":
        what = "the task" if process == "task" else process
        return f"{what} ran past its time limit"
    if form == "error":
        return f"ended by an error: {detail}"
    if form == "states":
        return _states_words(states)
    if form == "state" and state is not None:
        return _state_words(state)
    if form == "word":
        return _WORDS.get(kind, detail)
    return detail


class Outcome(str):
    """Why a run or step ended: the term text plus its parts (see the module doc).

    Build one with :meth:`of` (every part given), :meth:`from_fields`
    (Prolog's decomposition), :meth:`from_dict` (the JSON form) or the
    constructors of the outcomes Python makes (:meth:`word`,
    :meth:`timeout`, :meth:`error`, :meth:`of_states`). ``Outcome(text)``
    alone is :meth:`word` (a plain one-word reason such as ``"inserted"``);
    the text is never parsed.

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
        self = super().__new__(cls, str(text))
        word = self.text
        self.kind = word or "none"
        self.skill = self.process = self.direction = None
        self.state = None
        self.states = {}
        self.message = _WORDS.get(word, _plain(word))
        return self

    @classmethod
    def of(
        cls,
        kind: str,
        text: str,
        *,
        message: str,
        skill: str | None = None,
        process: str | None = None,
        direction: str | None = None,
        state: Sequence[str] | None = None,
        states: Mapping[str, Sequence[str]] | None = None,
    ) -> "Outcome":
        """The outcome with these parts and this term text (nothing is derived)."""
        self = super().__new__(cls, text)
        self.kind = kind
        self.skill, self.process, self.direction = skill, process, direction
        self.state = list(state) if state is not None else None
        self.states = {d: list(s) for d, s in (states or {}).items()}
        self.message = message
        return self

    @classmethod
    def from_fields(cls, text: str, fields: Sequence[Any]) -> "Outcome":
        """The outcome of the term ``text`` from Prolog's fields of it.

        Args:
            text: The term's text, as the executor wrote it (variables named ``_``).
            fields: The list of ``crs_outcome_fields/2`` (``prolog/crs_outcome.pl``):
                form, kind, skill, process, functor, direction, detail, the
                state's force and position letters, then ``Dir, F, P`` per
                direction; ``""`` for none.

        Raises:
            ValueError: ``fields`` is not such a list.
        """
        items = [str(f) for f in fields]
        if len(items) < _HEAD or (len(items) - _HEAD) % 3:
            raise ValueError(f"not the fields of crs_outcome_fields/2: {list(fields)!r}")
        form, kind, skill, process, functor, direction, detail, f, p = items[:_HEAD]
        rest = items[_HEAD:]
        states = {rest[k]: [rest[k + 1], rest[k + 2]] for k in range(0, len(rest), 3)}
        state = [f, p] if f else None
        message = _message(form, kind, process or None, functor, direction or None, detail,
                           state, states)
        if skill:
            message = f"{skill}: {message}"
        return cls.of(kind, text, message=message, skill=skill or None, process=process or None,
                      direction=direction or None, state=state, states=states)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Outcome":
        """The outcome of its JSON form (:meth:`to_dict`, e.g. read from summary.json).

        Raises:
            ValueError: ``d`` lacks ``kind``, ``text`` or ``message``.
        """
        try:
            kind, text, message = str(d["kind"]), str(d["text"]), str(d["message"])
        except KeyError as exc:
            raise ValueError(f"an outcome object needs {exc.args[0]!r}: {dict(d)!r}") from None
        state = d.get("state")
        states = d.get("states") or {}

        def opt(key: str) -> str | None:
            value = d.get(key)
            return None if value is None else str(value)

        return cls.of(kind, text, message=message, skill=opt("skill"), process=opt("process"),
                      direction=opt("direction"),
                      state=[str(x) for x in state] if state is not None else None,
                      states={str(k): [str(x) for x in v] for k, v in states.items()})

    @classmethod
    def word(cls, name: str) -> "Outcome":
        """A one-word reason or Final (``"inserted"``, ``"force_limit"``, ``"timeout"``...)."""
        return cls(name)

    @classmethod
    def empty(cls) -> "Outcome":
        """No outcome (kind ``"none"``, empty text and message)."""
        return cls("")

    @classmethod
    def timeout(cls, process: str) -> "Outcome":
        """``timeout(Process)``: ``process`` (a process's text, or ``"task"``) ran too long."""
        return cls.of("timeout", f"timeout({process})", process=process,
                      message=_message("timeout", "timeout", process, "", None, "", None, {}))

    @classmethod
    def error(cls, detail: str) -> "Outcome":
        """``error(Detail)``: the run was ended by an error, ``detail`` in words."""
        return cls.of("error", f"error({detail})", message=f"ended by an error: {detail}")

    @classmethod
    def of_states(cls, states: Mapping[str, Sequence[str]], text: str) -> "Outcome":
        """The Final ``states`` (``{"d2": ["l", "s"]}``, in order), written ``text``."""
        if not states:
            return cls.empty() if not text else cls.of("none", text, message=text)
        one = next(iter(states.items())) if len(states) == 1 else None
        return cls.of("states", text, states=states, message=_states_words(states),
                      direction=one[0] if one else None, state=one[1] if one else None)

    @property
    def text(self) -> str:
        """The term text (the plain ``str`` value)."""
        return str.__str__(self)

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


def as_outcome(value: str | Mapping[str, Any]) -> Outcome:
    """``value`` as an :class:`Outcome`: itself when it already is one, the outcome of
    its JSON form (:meth:`Outcome.from_dict`) for a mapping, else a word
    (:meth:`Outcome.word`; a text is never parsed)."""
    if isinstance(value, Outcome):
        return value
    if isinstance(value, Mapping):
        return Outcome.from_dict(value)
    return Outcome.word(value)


__all__ = ["Outcome", "as_outcome", "FAILURE_WORDS"]
