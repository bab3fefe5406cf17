"""Any approach side: the knowledge base, the scenario key and the simulator agree, and fit slides along d3.

``approach_side`` selects the side of the hole (in T, fixed to part a) that the
shaft comes from; ``fit(d3, d2)`` from ``+y`` must work as ``fit(d1, d2)`` does
from ``+x``, and a negative side must work as well (the directions are then
measured along -x, -y of T).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from crs_py.errors import ParameterError
from crs_py.kb import part_facts
from crs_py.scenario import Scenario
from crs_py.session import Session
from crs_sim.world import World
from tests.helpers import crs

PEG3 = "% peg3.pl: peg_in_hole with the slide along d3\npeg3 :=> touch(d2) >> fit(d3, d2) >> insert(d2).\n"


def test_scenario_key_parses_validates_and_round_trips(tmp_path: Path) -> None:
    assert Scenario().approach_side == "+x"
    sc = Scenario.from_overrides(["approach_side=-Y"])
    assert sc.approach_side == "-y"
    path = tmp_path / "s.toml"
    path.write_text(sc.to_toml(), encoding="utf-8")
    assert Scenario.from_file(path).approach_side == "-y"
    with pytest.raises(ParameterError, match="approach_side.*one of \\+x, -x, \\+y, -y"):
        Scenario.from_overrides(["approach_side=+z"])


@pytest.mark.parametrize(
    "side,point,sliding,axis_d1",
    [("+x", (14.1, 0.0), "d1", 1.0), ("-x", (-14.1, 0.0), "d1", -1.0),
     ("+y", (0.0, 12.6), "d3", 1.0), ("-y", (0.0, -12.6), "d3", -1.0)],
)
def test_world_starts_on_the_knowledge_bases_side(side: str, point: tuple[float, float],
                                                  sliding: str, axis_d1: float) -> None:
    with Session() as session:
        sc = Scenario(approach_side=side)
        kb = part_facts(sc, session)
        assert kb["sliding_direction"] == sliding
        approach = next(m for m in kb["landmarks"] if m["name"] == "approach")
        assert np.allclose(approach["point_mm"][:2], point)
        with World(sc, kb=kb) as world:
            # The arm really starts there (ground truth, in the nominal T).
            X = np.linalg.inv(world.X_WT) @ world.shaft_tool_pose_W()
            assert np.allclose(X[:3, 3] * 1e3, [*point, 10.0], atol=0.3)
            assert np.allclose(world.X_WK[:3, 0], world.X_WT[:3, :3] @ [axis_d1, 0.0, 0.0])


def _run(task: str, *args: str, files: tuple[Path, ...] = ()) -> dict:
    proc = crs("run", task, *map(str, files), "--json", *args, timeout=240.0)
    assert proc.returncode in (0, 1), proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_fit_along_d3_from_plus_y(tmp_path: Path) -> None:
    path = tmp_path / "peg3.pl"
    path.write_text(PEG3, encoding="utf-8")
    for seed in (2,):
        out = _run("peg3", "--set", "approach_side=+y", "--set", "pos_error_mm=0.5,2,0",
                   "--seed", str(seed), files=(path,))
        assert out["success"] and out["reason"]["text"] == "inserted", out
        stages = [s["process"] for s in out["steps"]]
        assert "approach_to(d3)*keep_to_leave(d2)" in stages


def test_peg_in_hole_from_minus_x() -> None:
    out = _run("peg_in_hole", "--set", "approach_side=-x", "--seed", "3")
    assert out["success"] and out["reason"]["text"] == "inserted", out
