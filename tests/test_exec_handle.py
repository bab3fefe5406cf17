"""ExecHandle: the one-call-per-tick real-time API, its changes against its whole views.

Real SWI-Prolog through the bridge, no simulator: the qualitative inputs are
seeded random draws, so every path of the executor the draws reach (switches,
adjustments, success, failure) is compared tick by tick.
"""

from __future__ import annotations

import random
from collections.abc import Iterator

import pytest

from crs_py.errors import CrsError, ParameterError, PrologError
from crs_py.exec_handle import Event, ExecHandle, apply_reply, input_code
from crs_py.session import Session

VALUES = ("less", "suit", "suit", "more")


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    with Session() as s:
        yield s


@pytest.mark.parametrize("variant", ["new", "legacy"])
@pytest.mark.parametrize("task", ["touch(d2)", "fit(d1,d2)", "peg_in_hole"])
def test_changes_add_up_to_the_whole_view(session: Session, task: str, variant: str) -> None:
    """Every tick's TickInfo, built from the changes, equals the whole view of the state.

    The handle skips the bridge calls of ticks that repeat a quiet tick's
    inputs (and hands them to Prolog with the next call, or before
    ``info()``); the reference handle calls Prolog every tick and fetches
    the whole view (``crs_exec_view/2``) after it.
    """
    rng = random.Random(f"{task}-{variant}")
    seen: set[str] = set()
    kinds: set[str] = set()
    changed_ticks = 0
    ticks = 0
    skipped = 0
    for _run in range(100):
        handle = ExecHandle(session, task, variant)
        ref_handle = ExecHandle(session, task, variant, skip_quiet=False)
        info = handle.info()
        assert info == ref_handle.info()
        held: dict[str, tuple[str, str]] = {}
        seen.update(ev.kind for ev in info.event_data)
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
                stepped = ref_handle.tick(dirs, f, p)
                ref = ref_handle.info()
                assert info == ref == stepped, (info, ref)
                assert info.event_data == stepped.event_data
                ticks += 1
                if info.states is not prev.states:
                    changed_ticks += 1
                seen.update(ev.kind for ev in info.event_data)
                # An adjustment's phase says what it adjusts (the same as its
                # adjust event), a stage's says it is one.
                for ev in info.event_data:
                    if ev.kind == "adjust":
                        kinds.add(info.phase_info.kind)
                        assert info.phase_info.direction in info.active
                if not info.event_data and info.status == "running":
                    assert info.phase_info.kind in ("stage", "adjust")
            # The view fetched whole agrees with the one kept by applying changes.
            assert handle.info() == info
            assert handle.calls + handle.skipped == info.tick
            skipped += handle.skipped
        finally:
            handle.close()
            ref_handle.close()
    print(task, variant, ticks, changed_ticks, sorted(seen))
    assert ticks > 150 and 0 < changed_ticks < ticks
    assert 0 < skipped < ticks
    assert {"skill_start", "stage_start", "switch", "success", "fail", "done"} <= seen
    if task != "touch(d2)":
        assert {"adjust", "adjusted"} <= seen
        assert "adjust" in kinds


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
                              "e", 2, "switch", "a", "[d2-[s,m]]", "switch(a,b,[d2-[s,m]])",
                              "resume", "b", "", "resume(b)"])
    assert info.states == {"d2": "[s,m]"}
    assert info.events == ("switch(a,b,[d2-[s,m]])", "resume(b)")
    assert info.event_data == (Event("switch", "a", "[d2-[s,m]]", "switch(a,b,[d2-[s,m]])"),
                               Event("resume", "b", "", "resume(b)"))
    with pytest.raises(CrsError, match="malformed reply"):
        apply_reply(None, [4, "running", "", "e", 1, "switch", "a", "[d2-[s,m]]"])


def test_events_carry_their_final_and_subject(session: Session) -> None:
    """The switch of touch(d2) carries the Final [d2-[l,s]]; the start names the skill."""
    handle = ExecHandle(session, "touch(d2)")
    try:
        start = handle.info()
        assert [(e.kind, e.subject, e.final) for e in start.event_data] == [
            ("skill_start", "touch", ""), ("stage_start", "approach_to", "")]
        handle.tick(["d2"], ["less"], ["more"])
        handle.tick(["d2"], ["less"], ["suit"])
        info = handle.tick(["d2"], ["less"], ["suit"])
        assert [(e.kind, e.subject, e.final) for e in info.event_data] == [
            ("switch", "approach_to", "[d2-[l,s]]")]
    finally:
        handle.close()
