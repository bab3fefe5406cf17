"""Outcomes (crs_py/outcome.py): their parts come from Prolog's fields, never from their text.

The scheduler asks Prolog (``crs_outcome_fields/2``, prolog/crs_outcome.pl) for
the parts of the executor's reason and Final terms; these tests do the same
with a real Session, and check that the outcomes Python makes itself, and the
JSON form read back, have the same parts.
"""

from __future__ import annotations

import json
import pickle
from collections.abc import Iterator
from typing import TYPE_CHECKING

import pytest

from crs_py.outcome import Outcome, as_outcome

if TYPE_CHECKING:
    from crs_py import Session


@pytest.fixture(scope="module")
def prolog() -> Iterator["Session"]:
    """A real Session: Prolog decomposes the reason and Final terms (crs_outcome_fields/2)."""
    from crs_py import Session

    with Session() as s:
        yield s


def outcome_of(session: "Session", text: str) -> Outcome:
    """The outcome of a term text as the scheduler builds it: Prolog gives the fields."""
    found = session.call("crs", "crs_outcome_fields", [text], 1)
    assert found is not None and isinstance(found[0], list)
    return Outcome.from_fields(text, found[0])


def test_a_failure_term_becomes_kind_skill_direction_state_and_words(prolog: "Session") -> None:
    out = outcome_of(prolog, "skill_failed(touch(d2),failed(d2,approach_to(d2),[s,m]))")
    assert out == "skill_failed(touch(d2),failed(d2,approach_to(d2),[s,m]))"  # still the text
    assert (out.kind, out.skill, out.process, out.direction) == (
        "failed", "touch(d2)", "approach_to(d2)", "d2")
    assert out.state == ["s", "m"] and out.states == {"d2": ["s", "m"]}
    assert out.message == "touch(d2): approach_to(d2) touched short: force s while position m"
    d = out.to_dict()
    assert d["text"] == out.text and d["state"] == ["s", "m"] and json.loads(json.dumps(d)) == d
    assert pickle.loads(pickle.dumps(out)).message == out.message
    back = Outcome.from_dict(json.loads(json.dumps(d)))
    assert back == out and back.to_dict() == d


@pytest.mark.parametrize("text, kind, states, words", [
    ("[d1-[s,s],d2-[l,s]]", "states", {"d1": ["s", "s"], "d2": ["l", "s"]},
     "d1: force s, position s; d2: force l, position s"),
    ("timeout(touch_to(d2))", "timeout", {}, "touch_to(d2) ran past its time limit"),
    ("skill_failed(fit(d1,d2),no_switch(s1,[d1-[l,m],d2-[s,s]]))", "no_switch",
     {"d1": ["l", "m"], "d2": ["s", "s"]}, "fit(d1,d2): stage s1 ended"),
    ("skill_failed(fit(d1,d2),adjust_failed(d1,keep_to_leave(d1),[m,m]))", "adjust_failed",
     {"d1": ["m", "m"]}, "fit(d1,d2): the adjustment keep_to_leave(d1) failed: force m"),
    ("no_stage_after_adjust(d3,[s,l])", "no_stage_after_adjust", {},
     "after adjusting d3 (force s while position l) no stage accepts"),
    ("adjust_limit(8)", "adjust_limit", {}, "gave up after 8 adjustments"),
    ("failed(d2,touch_to(d2),x)", "failed", {}, "touch_to(d2) missed in state x"),
    ("[s,m]", "state", {}, "force s while position m"),
    ("force_limit", "force_limit", {}, "force limit"),
    ("inserted", "inserted", {}, "bottom of the hole"),
    ("not_known_yet", "not_known_yet", {}, "not known yet"),
    ("frob(a,b)", "frob", {}, "frob(a,b)"),
])
def test_every_shape_of_outcome_has_a_kind_and_a_sentence(
        prolog: "Session", text: str, kind: str, states: dict[str, list[str]], words: str) -> None:
    out = outcome_of(prolog, text)
    assert out.kind == kind and out.states == states
    assert words in out.message


def test_outcomes_python_makes_have_the_same_parts_as_prologs(prolog: "Session") -> None:
    for made, text in ((Outcome.timeout("task"), "timeout(task)"),
                       (Outcome.word("sensor_fault"), "sensor_fault"),
                       (Outcome.of_states({"d2": ["l", "s"]}, "[d2-[l,s]]"), "[d2-[l,s]]")):
        assert made.to_dict() == outcome_of(prolog, text).to_dict()
    err = Outcome.error("ValueError: bad")
    assert (err, err.kind, err.message) == ("error(ValueError: bad)", "error",
                                            "ended by an error: ValueError: bad")
    assert Outcome.empty().to_dict()["kind"] == "none" and Outcome.empty() == ""
    with pytest.raises(ValueError, match="crs_outcome_fields"):
        Outcome.from_fields("x", ["word", "x"])
    with pytest.raises(ValueError, match="message"):
        Outcome.from_dict({"kind": "x", "text": "x"})


def test_prolog_names_variables_in_the_fields(prolog: "Session") -> None:
    found = prolog.call("crs", "crs_outcome_fields", ["failed(d2,touch_to(_G12),[_1,X,X])"], 1)
    assert found is not None and isinstance(found[0], list)
    assert found[0][3] == "touch_to(_)" and found[0][6] == "[_,_A,_A]"


def test_a_plain_text_is_a_word_and_a_mapping_its_json_form() -> None:
    word = as_outcome("not_inserted")
    assert (word.kind, word.message, word.states) == (
        "not_inserted", "the shaft is not at the bottom of the hole", {})
    assert as_outcome(word) is word
    assert as_outcome(word.to_dict()).to_dict() == word.to_dict()
