"""Property-based tests (hypothesis): the automata under random input streams, scenario round trips.

The automata run in the real SWI-Prolog through one Session; each example is
one Prolog call that steps a whole random stream (``scanl/4`` over
``cs_step/7``, or a dry run of a skill), so a few hundred examples cost
about a second.

The declared state sets are written here, not read from Prolog: a control
skill's product has the 9 pairs of known states plus ``[msl,msl]`` in the
``new`` variant (it collapses every pair with an msl) and all 16 pairs of
``{msl, m, s, l}`` in the ``legacy`` variant (docs/automata.md).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from pathlib import Path
from tempfile import TemporaryDirectory

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crs_py.scenario import APPROACH_SIDES, NOISE_Z, PARAMETERS, STOP_FRACTION, Scenario
from crs_py.session import Session

KNOWN = ("m", "s", "l")
DECLARED = {
    "new": {("msl", "msl")} | {(f, p) for f in KNOWN for p in KNOWN},
    "legacy": {(f, p) for f in ("msl", *KNOWN) for p in ("msl", *KNOWN)},
}
INPUTS = ("more", "suit", "less")
POSITION_PRIMS = ("position_to_s", "position_to_m", "position_to_l", "position_check")
FORCE_PRIMS = ("force_to_s", "force_to_m", "force_to_l", "force_check")

PROPERTY = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

inputs = st.tuples(st.sampled_from(INPUTS), st.sampled_from(INPUTS))
streams = st.lists(inputs, min_size=1, max_size=40)


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    with Session() as s:
        yield s


def _pairs(text: str) -> list[tuple[str, str]]:
    """The ``[F,P]`` pairs of a Prolog term's text, in order."""
    return re.findall(r"\[(msl|m|s|l),(msl|m|s|l)\]", text.replace(" ", ""))


def _prolog_inputs(stream: list[tuple[str, str]]) -> str:
    return "[" + ",".join(f"in({f},{p})" for f, p in stream) + "]"


def _visited(session: Session, variant: str, pos: str, force: str,
             stream: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """Every state of one control-skill product stepped from [msl,msl] through ``stream``."""
    goal = (f"scanl([I,S0,S]>>(product:cs_step({variant},{pos},{force},S0,I,S,_)),"
            f"{_prolog_inputs(stream)},[msl,msl],States),"
            f"format(atom(A), '~w', [States])")
    answer = session.once(goal)
    assert answer is not None, goal
    states = _pairs(str(answer["A"]))
    assert len(states) == len(stream) + 1 and states[0] == ("msl", "msl")
    return states


@pytest.mark.parametrize("variant", ["new", "legacy"])
@PROPERTY
@given(pos=st.sampled_from(POSITION_PRIMS), force=st.sampled_from(FORCE_PRIMS), stream=streams)
def test_product_stays_in_its_declared_states(session: Session, variant: str, pos: str, force: str,
                                              stream: list[tuple[str, str]]) -> None:
    states = _visited(session, variant, pos, force, stream)
    assert set(states) <= DECLARED[variant], (variant, pos, force, stream, states)


@PROPERTY
@given(pos=st.sampled_from(POSITION_PRIMS), force=st.sampled_from(FORCE_PRIMS), stream=streams)
def test_new_product_never_mixes_msl(session: Session, pos: str, force: str,
                                     stream: list[tuple[str, str]]) -> None:
    """new: a component that loses its state takes the other with it ([msl,msl])."""
    for f, p in _visited(session, "new", pos, force, stream):
        assert (f == "msl") == (p == "msl"), (pos, force, stream, (f, p))


@PROPERTY
@given(pos=st.sampled_from(POSITION_PRIMS), force=st.sampled_from(FORCE_PRIMS), stream=streams)
def test_legacy_product_is_the_plain_product(session: Session, pos: str, force: str,
                                             stream: list[tuple[str, str]]) -> None:
    """legacy: each component steps alone, so the pair is the pair of the
    primitives' own runs (each primitive stepped by fsa_transition/6)."""
    states = _visited(session, "legacy", pos, force, stream)
    for k, (prim, idx) in enumerate(((force, 0), (pos, 1))):
        one = "[" + ",".join((f if k == 0 else p) for f, p in stream) + "]"
        goal = (f"scanl([I,S0,S]>>(fsa:fsa_transition(legacy,{prim},S0,I,S,_)),{one},msl,L),"
                f"format(atom(A), '~w', [L])")
        answer = session.once(goal)
        assert answer is not None, goal
        alone = str(answer["A"]).strip("[]").split(",")
        assert [s[idx] for s in states] == alone


ticks = st.lists(st.tuples(inputs, inputs), min_size=1, max_size=60)


@pytest.mark.parametrize("variant", ["new", "legacy"])
@PROPERTY
@given(script=ticks)
def test_executor_states_under_random_inputs(session: Session, variant: str,
                                             script: list[tuple[tuple[str, str], tuple[str, str]]]) -> None:
    """The executor (a dry run of peg_in_hole's fit skill, random inputs in both
    directions) only ever holds declared states; the new variant never a mixed one."""
    text = "[" + ",".join(f"[d1-in({a},{b}),d2-in({c},{d})]" for (a, b), (c, d) in script) + "]"
    goal = (f"executor:dry_run(fit(d1,d2),{variant},{text},Trace),"
            "findall(S, (member(tick(_,_,_,Sts,_,_), Trace), member(_-S, Sts)), Ss),"
            "last(Trace, result(R)),"
            "format(atom(A), '~w', [Ss]), format(atom(B), '~q', [R])")
    answer = session.once(goal)
    assert answer is not None, goal
    states = _pairs(str(answer["A"]))
    assert states, "a dry run steps at least one tick"
    assert set(states) <= DECLARED[variant]
    if variant == "new":
        assert all((f == "msl") == (p == "msl") for f, p in states)
    assert str(answer["B"]).startswith(("success", "fail("))


# --------------------------------------------------------------- scenarios

finite = {"allow_nan": False, "allow_infinity": False}


@st.composite
def scenarios(draw: st.DrawFn) -> Scenario:
    """Valid scenarios, including the cross-parameter rules (geometry, rates, and the
    noise against the force guard: ``NOISE_Z * noise_n * sqrt(3) < STOP_FRACTION *
    force_limit_n / 2``)."""
    peg = draw(st.floats(2.0, 40.0, **finite))
    non_neg = st.floats(0.0, 1e3, **finite)
    vec = st.tuples(non_neg, non_neg, non_neg)
    control = draw(st.floats(1.0, 2000.0, **finite))
    limit = draw(st.floats(0.1, 1e3, **finite))
    noise_max = 0.5 * STOP_FRACTION * limit / (NOISE_Z * math.sqrt(3.0))
    return Scenario(
        clearance_mm=peg * draw(st.floats(0.001, 0.999, **finite)),
        peg_diameter_mm=peg,
        chamfer_mm=0.5 * peg * draw(st.floats(0.0, 0.999, **finite)),
        hole_depth_mm=draw(st.floats(0.1, 100.0, **finite)),
        pos_error_mm=draw(vec),
        noise_n=noise_max * draw(st.floats(0.0, 0.999, **finite)),
        spike_rate=draw(st.floats(0.0, 1.0, **finite)),
        dropout_rate=draw(st.floats(0.0, 0.999, **finite)),
        pose_noise_mm=draw(non_neg),
        fixture_rpy_deg=draw(st.tuples(*[st.floats(-360.0, 360.0, **finite)] * 3)),
        approach_side=draw(st.sampled_from(APPROACH_SIDES)),
        friction=draw(st.floats(0.0, 2.0, **finite)),
        force_limit_n=limit,
        control_hz=control,
        physics_hz=control * draw(st.integers(1, 10)),
        seed=draw(st.integers(0, 2**32 - 1)),
    )


@settings(max_examples=150, deadline=None)
@given(sc=scenarios())
def test_scenario_round_trips(sc: Scenario) -> None:
    """TOML text, the dict and ``--set`` pairs all give back the same scenario."""
    with TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.toml"
        path.write_text(sc.to_toml(), encoding="utf-8")
        assert Scenario.from_file(path) == sc
        json_path = Path(tmp) / "s.json"
        import json

        json_path.write_text(json.dumps(sc.to_dict()), encoding="utf-8")
        assert Scenario.from_file(json_path) == sc
    assert Scenario.from_mapping(sc.to_dict()) == sc
    pairs = [f"{k}=" + (",".join(repr(x) for x in v) if isinstance(v, list)
                        else v if isinstance(v, str) else repr(v))
             for k, v in sc.to_dict().items()]
    assert Scenario.from_overrides(pairs) == sc
    assert set(sc.to_dict()) == set(PARAMETERS)
    assert all(math.isfinite(float(x)) for v in sc.to_dict().values() if not isinstance(v, str)
               for x in (v if isinstance(v, list) else [v]))
