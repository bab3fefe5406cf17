"""The knowledge base's part facts, as the simulator and the runtime read them.

The part facts live in Prolog (``prolog/knowledge_base.pl``): the single
description of parts, functional elements and landmarks. A run's scenario
overrides some of them (the part dimensions, friction); :func:`part_facts`
applies those overrides and returns the decoded ``crs_kb_json/1`` object,
which the simulator builds its parts from (``crs_sim.parts.part_specs``) and
the automata take their ranges from. One edit of a fact changes both.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from crs_py.scenario import PARAMETERS

if TYPE_CHECKING:
    from crs_py.scenario import Scenario
    from crs_py.session import Session

#: Scenario parameters that are also knowledge-base parameters (``kb`` in the
#: one parameter table, :data:`crs_py.scenario.PARAMETERS`).
KB_SCENARIO_KEYS: tuple[str, ...] = tuple(key for key, spec in PARAMETERS.items() if spec.kb)


def apply_scenario(session: "Session", scenario: "Scenario") -> None:
    """Give the knowledge base of ``session`` the scenario's part parameters.

    Raises:
        ParameterError: A value the knowledge base refuses (names the key).
    """
    for key in KB_SCENARIO_KEYS:
        value = getattr(scenario, key)
        session.kb_set_param(key, list(value) if isinstance(value, tuple) else value)


def part_facts(scenario: "Scenario", session: "Session | None" = None) -> dict[str, Any]:
    """The knowledge base (parts, functional elements, landmarks) for a scenario.

    Args:
        scenario: The run's parameters; its part dimensions override the facts.
        session: The open Session to read from. Without one, a Session is
            opened for the read and closed again (a process has at most one
            open Session: pass it when one is open).

    Returns:
        The decoded JSON object of ``crs_kb_json/1``.

    Raises:
        CrsError: No session given while another Session is open.
        ParameterError: A bad part parameter.
    """
    from crs_py.session import Session

    if session is not None:
        apply_scenario(session, scenario)
        return session.kb()
    with Session() as own:
        apply_scenario(own, scenario)
        return own.kb()
