"""The simulated world: part geometry, seeded pose error, reach of every fixture, ground truth."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet as p
import pytest

from crs_py.errors import ParameterError, SimError
from crs_py.frames import inverse
from crs_py.scenario import Scenario
from crs_sim.parts import CHAMFER_DROP_M, Box, block_boxes, part_specs
from crs_py.kb import part_facts
from crs_sim.parts import approach_point_T
from crs_sim.world import World


def _solid(boxes: list[Box], x: float, y: float, z: float) -> bool:
    """Whether a point of the block frame A lies in the union of the boxes."""
    for b in boxes:
        c, s_ = math.cos(b.pitch_rad), math.sin(b.pitch_rad)
        R = np.array([[c, 0, s_], [0, 1, 0], [-s_, 0, c]]) if b.axis == "y" else np.array([[1, 0, 0], [0, c, -s_], [0, s_, c]])
        local = R.T @ (np.array([x, y, z]) - np.array(b.p_AB_A))
        if np.all(np.abs(local) <= np.array(b.half_extents_m) + 1e-12):
            return True
    return False


def test_part_specs_follow_the_scenario() -> None:
    """The simulator's dimensions come from the Prolog part facts, overridden by the scenario."""
    kb = part_facts(Scenario(peg_diameter_mm=8.0, clearance_mm=0.1, hole_depth_mm=12.0, chamfer_mm=0.5))
    spec = part_specs(kb)
    assert spec.shaft_side_m == pytest.approx(8e-3)
    assert spec.hole_side_m == pytest.approx(8.1e-3)
    assert spec.clearance_m == pytest.approx(0.1e-3)
    assert spec.hole_depth_m == pytest.approx(12e-3)
    assert spec.shaft_length_m > spec.hole_depth_m
    assert spec.block_size_m[2] > spec.hole_depth_m
    assert spec.shaft_mass_kg == pytest.approx(7850 * 8e-3 * 8e-3 * spec.shaft_length_m)


@pytest.mark.parametrize(
    "key,value",
    [("clearance_mm", 0.0), ("clearance_mm", -0.1), ("peg_diameter_mm", 0.5), ("hole_depth_mm", 100.0),
     ("chamfer_mm", 9.0), ("chamfer_mm", -1.0)],
)
def test_part_specs_reject_bad_dimensions_naming_the_key(key: str, value: float) -> None:
    """Scenario validation or part_specs refuses; the error names a dimension key."""
    with pytest.raises(ParameterError) as info:
        part_specs(part_facts(dataclasses.replace(Scenario(), **{key: value})))
    assert info.value.key in {key, "chamfer_mm", "clearance_mm", "peg_diameter_mm", "hole_depth_mm"}
    assert info.value.key in str(info.value)


def test_one_edit_of_a_part_fact_changes_the_simulator() -> None:
    """A knowledge-base parameter the scenario does not carry (the shaft length) reaches the world."""
    from crs_py.kb import apply_scenario
    from crs_py.session import Session

    with Session() as session:
        apply_scenario(session, Scenario())
        session.kb_set_param("peg_length_mm", 50.0)
        kb = session.kb()
    assert part_specs(kb).shaft_length_m == pytest.approx(0.050)
    with World(Scenario(), kb=kb) as world:
        assert world.spec.shaft_length_m == pytest.approx(0.050)


def test_block_boxes_form_a_chamfered_square_hole() -> None:
    """The union of boxes: flat top, 45-degree chamfer, straight walls, a bottom."""
    spec = part_specs(part_facts(Scenario()))
    boxes = block_boxes(spec)
    h, c, d = 0.5 * spec.hole_side_m, spec.chamfer_m, spec.hole_depth_m
    e, um = CHAMFER_DROP_M, 1e-6
    for sgn in (1.0, -1.0):
        for axis in ("x", "y"):
            def at(u: float, z: float) -> bool:
                return _solid(boxes, sgn * u, 0.0, z) if axis == "x" else _solid(boxes, 0.0, sgn * u, z)

            # Flat top beside the mouth.
            assert at(h + c + 1e-3, -10 * um) and not at(h + c + 1e-3, 10 * um)
            # The chamfer: 45 degrees from (h + c, -e) down toward (h, -c - e).
            for f in (0.2, 0.5, 0.8):
                u = h + f * c
                z = -e - (h + c - u)
                assert at(u, z - 10 * um) and not at(u, z + 10 * um), (axis, sgn, f)
            # Straight walls with the clearance: free at h - 1 um, solid at h + 1 um.
            for z in (-0.3 * d, -0.9 * d):
                assert not at(h - um, z) and at(h + um, z)
    # The hole is open down to its bottom, closed below.
    assert not _solid(boxes, 0.0, 0.0, -d + 10 * um) and _solid(boxes, 0.0, 0.0, -d - 10 * um)
    # Corners of the hole are square: free just inside, solid just outside both walls.
    assert not _solid(boxes, h - um, h - um, -0.5 * d) and _solid(boxes, h + um, h + um, -0.5 * d)


def test_world_builds_the_boxes_of_parts() -> None:
    """The world's block has one link per box of parts.block_boxes, at its place."""
    sc = Scenario(pos_error_mm=(0.0, 0.0, 0.0))
    with World(sc, kb=part_facts(sc)) as world:
        boxes = block_boxes(world.spec)
        assert p.getNumJoints(world.block, physicsClientId=world.client) == len(boxes)
        X_TW = inverse(world.X_WT_true)
        for i, b in enumerate(boxes):
            lo, hi = (np.array(v) for v in p.getAABB(world.block, i, physicsClientId=world.client))
            centre = (X_TW @ np.append(0.5 * (lo + hi), 1.0))[:3]
            assert np.allclose(centre, b.p_AB_A, atol=1e-5), i
            if b.pitch_rad == 0.0:
                assert np.allclose(0.5 * (hi - lo), b.half_extents_m, atol=1e-5), i


def test_pose_error_is_seeded_bounded_and_only_in_the_true_pose() -> None:
    sc = Scenario(pos_error_mm=(2.0, 0.5, 0.3), seed=7)
    draws = []
    kb = part_facts(sc)
    for seed in (7, 7, 8):
        with World(dataclasses.replace(sc, seed=seed), kb=kb) as world:
            e = world.pos_error_T
            assert np.all(np.abs(e) <= np.array([2.0, 0.5, 0.3]) * 1e-3)
            # The nominal frame is the same for every seed; the true one is off by e along T.
            assert np.allclose((inverse(world.X_WT) @ world.X_WT_true)[:3, 3], e)
            draws.append(e.copy())
    assert np.array_equal(draws[0], draws[1])
    assert not np.array_equal(draws[0], draws[2])


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.0, 30.0, 0.0), (0.0, 90.0, 0.0), (0.0, 45.0, 0.0), (20.0, 0.0, 30.0)])
def test_every_fixture_orientation_is_reachable_at_the_approach_point(rpy: tuple[float, float, float]) -> None:
    sc = Scenario(fixture_rpy_deg=rpy, pos_error_mm=(0.0, 0.0, 0.0))
    with World(sc, kb=part_facts(sc)) as world:
        X_TTool = inverse(world.X_WT) @ world.shaft_tool_pose_W()
        assert np.allclose(X_TTool[:3, 3], approach_point_T(world.kb), atol=1e-4)
        assert np.allclose(X_TTool[:3, :3], np.eye(3), atol=2e-3)  # shaft along the hole axis
        assert world.insertion_depth_m() == pytest.approx(-approach_point_T(world.kb)[2], abs=1e-4)
        assert not world.inserted()


def test_world_steps_time_and_closes() -> None:
    world = World(Scenario(), kb=part_facts(Scenario()))
    for _ in range(10):
        world.step()
    assert world.time_s == pytest.approx(10 / 1000.0)
    assert world.peak_contact_force_n == 0.0  # the shaft starts in free space
    world.close()
    world.close()  # idempotent


def test_gui_without_a_display_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the display check is for Linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(SimError, match="display"):
        World(Scenario(), gui=True, kb=part_facts(Scenario()))


def test_display_available_reads_the_display_variables(monkeypatch: pytest.MonkeyPatch) -> None:
    """The one display check World and the CLI's --gui share."""
    import sys

    from crs_sim.display import display_available

    if not sys.platform.startswith("linux"):
        pytest.skip("the display check is for Linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not display_available()
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert display_available()
    monkeypatch.delenv("WAYLAND_DISPLAY")
    monkeypatch.setenv("DISPLAY", ":0")
    assert display_available()
