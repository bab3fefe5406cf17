"""ExecHandle: the one-call-per-tick real-time API against the JSON API of crs.pl.

Real SWI-Prolog through the bridge, no simulator: the qualitative inputs are
seeded random draws, so every path of the executor the draws reach (switches,
adjustments, success, failure) is compared tick by tick.
"""

from __future__ import annotations

import random
from collections.abc import Iterator

import pytest

from crs_py.errors import CrsError, ParameterError, PrologError
from crs_py.exec_handle import ExecHandle, TickInfo, apply_reply, input_code
from crs_py.session import Session

VALUES = ("less", "suit", "suit", "more")


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    with Session() as s:
        yield s


def _json_tick(session: Session, jid: int, dirs: list[str], f: list[str], p: list[str]) -> TickInfo:
    out = session.call("crs", "crs_exec_tick", [jid, dirs, f, p], 1)
    assert out is not None
    return TickInfo.from_json(str(out[0]))


@pytest.mark.parametrize("variant", ["new", "legacy"])
@pytest.mark.parametrize("task", ["touch(d2)", "fit(d1,d2)", "peg_in_hole"])
def test_same_views_as_the_json_api(session: Session, task: str, variant: str) -> None:
    """Every tick's TickInfo equals the one decoded from crs_exec_tick/5's JSON.

    The handle skips the bridge calls of ticks that repeat a quiet tick's
    inputs (and hands them to Prolog with the next call, or before
    ``info()``); the JSON API is called every tick.
    """
    rng = random.Random(f"{task}-{variant}")
    seen: set[str] = set()
    changed_ticks = 0
    ticks = 0
    skipped = 0
    for _run in range(100):
        handle = ExecHandle(session, task, variant)
        out = session.call("crs", "crs_exec_start", [task, variant], 1)
        assert out is not None
        jid = out[0]
        assert isinstance(jid, int)
        ref_out = session.call("crs", "crs_exec_info_json", [jid], 1)
        assert ref_out is not None
        info = handle.info()
        assert info == TickInfo.from_json(str(ref_out[0]))
        held: dict[str, tuple[str, str]] = {}
        seen.update(ev.split("(", 1)[0] for ev in info.events)
        try:
            for _ in range(300):
                if info.status != "running":
                    break
                dirs = list(info.active)
                # Sticky draws (a sensor's reading changes now and then), so
                # the automata get to hold states and the stages get to end.
                for d in dirs:
                    if d not in held or rng.random() < 0.25:
                        held[d] = (rng.choice(VALUES), rng.choice(VALUES))
                f = [held[d][0] for d in dirs]
                p = [held[d][1] for d in dirs]
                prev = info
                info = handle.tick(dirs, f, p)
                ref = _json_tick(session, jid, dirs, f, p)
                assert info == ref, (info, ref)
                ticks += 1
                if info.states is not prev.states:
                    changed_ticks += 1
                seen.update(ev.split("(", 1)[0] for ev in info.events)
            # The view fetched whole agrees with the one kept by applying changes.
            assert handle.info() == info
            assert handle.calls + handle.skipped == info.tick
            skipped += handle.skipped
        finally:
            handle.close()
            session.call("crs", "crs_exec_stop", [jid], 0)
    print(task, variant, ticks, changed_ticks, sorted(seen))
    assert ticks > 150 and 0 < changed_ticks < ticks
    assert 0 < skipped < ticks
    assert {"skill_start", "stage_start", "switch", "success", "fail", "done"} <= seen
    if task != "touch(d2)":
        assert {"adjust", "adjusted"} <= seen


def test_unchanged_ticks_share_the_dicts(session: Session) -> None:
    handle = ExecHandle(session, "touch(d2)")
    try:
        a = handle.tick(["d2"], ["less"], ["more"])
        b = handle.tick(["d2"], ["less"], ["more"])
        assert (a.tick, b.tick) == (1, 2)
        assert b.states is a.states and b.commands is a.commands and b.events == ()
        assert b.commands["d2"].output == "down"
    finally:
        handle.close()


def test_skipped_ticks_reach_prolog(session: Session) -> None:
    """A quiet tick's inputs again: no call, the same view; Prolog gets the count later."""
    handle = ExecHandle(session, "touch(d2)")
    try:
        a = handle.tick(["d2"], ["less"], ["more"])      # [l,m]: a change, a list reply
        b = handle.tick(["d2"], ["less"], ["more"])      # quiet: the code is a fixpoint
        assert (handle.calls, handle.skipped) == (2, 0)
        c = handle.tick(["d2"], ["less"], ["more"])
        d = handle.tick(["d2"], ["less"], ["more"])
        assert (handle.calls, handle.skipped) == (2, 2)
        assert (a.tick, b.tick, c.tick, d.tick) == (1, 2, 3, 4)
        assert d.states is b.states and d.commands is b.commands and d.events == ()
        out = session.call("crs", "crs_exec_view", [handle.id], 1)
        assert out is not None and isinstance(out[0], list) and out[0][0] == 2  # not handed over yet
        assert handle.info().tick == 4                   # info() hands them over first
        handle.tick(["d2"], ["less"], ["more"])
        e = handle.tick(["d2"], ["less"], ["suit"])      # another code: one call with the count
        assert (e.tick, e.states["d2"], handle.calls, handle.skipped) == (6, "[msl,msl]", 3, 3)
        assert handle.info() == e
    finally:
        handle.close()
    plain = ExecHandle(session, "touch(d2)", skip_quiet=False)
    try:
        for _ in range(4):
            plain.tick(["d2"], ["less"], ["more"])
        assert (plain.calls, plain.skipped) == (4, 0)
    finally:
        plain.close()


def test_finished_execution_stays(session: Session) -> None:
    handle = ExecHandle(session, "touch(d2)")
    try:
        for f, p in [("less", "more"), ("less", "suit"), ("less", "suit"), ("suit", "suit"), ("suit", "suit")]:
            info = handle.tick(["d2"], [f], [p])
        assert info.status == "success" and info.skill == "none" and info.commands == {}
        assert "done(success)" in info.events
        again = handle.tick([], [], [])
        assert again.tick == info.tick and again.status == "success" and again.events == ()
    finally:
        handle.close()
    handle.close()


def test_input_code_matches_prolog(session: Session) -> None:
    dirs, f, p = ["d1", "d2", "d3"], ["less", "suit", "more"], ["more", "less", "suit"]
    out = session.call("crs", "crs_input_code", [dirs, f, p], 1)
    assert out is not None and out[0] == input_code(dirs, f, p)
    assert input_code([], [], []) == 0


@pytest.mark.parametrize(
    "dirs, f, p, key",
    [(["d4"], ["suit"], ["suit"], "dirs"), (["d2"], ["lots"], ["suit"], "force_in"),
     (["d2"], ["suit"], ["x"], "pos_in"), (["d2"], [], ["suit"], "inputs")],
)
def test_bad_inputs_name_the_parameter(session: Session, dirs: list[str], f: list[str],
                                       p: list[str], key: str) -> None:
    handle = ExecHandle(session, "touch(d2)")
    try:
        with pytest.raises(ParameterError) as err:
            handle.tick(dirs, f, p)
        assert err.value.key == key
        # A direction the stage steps but not given is the executor's error.
        with pytest.raises(PrologError, match="input"):
            handle.tick(["d1"], ["suit"], ["suit"])
        assert handle.info().tick == 0
    finally:
        handle.close()


def test_apply_reply_rejects_unknown_sections() -> None:
    with pytest.raises(CrsError, match="unknown section 'z' in a reply of crs_exec_step"):
        apply_reply(None, [1, "running", "", "z", 1])
    with pytest.raises(CrsError, match="an output for 'd2' without its command"):
        apply_reply(None, [1, "running", "", "o", 1, "d2", "up"])
    with pytest.raises(CrsError, match="malformed reply of crs_exec_step at item 5"):
        apply_reply(None, [1, "running", "", "s", 2, "d2", 0])
    with pytest.raises(CrsError, match=r"bad reply head from crs_exec_step: \['1', 'running', ''\]"):
        apply_reply(None, ["1", "running", ""])


def test_reply_states_are_codes_events_come_apart() -> None:
    info = apply_reply(None, [4, "running", "", "s", 1, "d2", 9,
                              "e", 1, "switch", "switch(a,b,[d2-[s,m]])", 3, "a", "b", "[d2-[s,m]]"])
    assert info.states == {"d2": "[s,m]"}
    assert info.events == ("switch(a,b,[d2-[s,m]])",)
    assert info.event_terms == (("switch", "a", "b", "[d2-[s,m]]"),)
