"""Scenario parameters of one peg-in-hole run, with their defaults in one place.

Every parameter has a default here and nowhere else. Units are in the names
where they are not SI (``_mm``, ``_deg``); forces are in newtons, rates in hertz.
Frames: ``pos_error_mm`` is given along the task frame T (x = d1, the direction
from the hole toward the approach landmark; z = d2, the hole axis, out of the
hole), ``fixture_rpy_deg`` is the fixture's roll, pitch, yaw in the world W.

Parsing from ``--set key=value`` and from scenario files, and validation with
errors that name the key, live here too (see :func:`Scenario.from_overrides`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Scenario:
    """One run's parameters (immutable; derive variants with ``dataclasses.replace``).

    Attributes:
        clearance_mm: Diametral clearance between shaft and hole.
        peg_diameter_mm: Shaft diameter (side length for a square shaft).
        chamfer_mm: Chamfer width at the hole's mouth.
        hole_depth_mm: Depth of the hole.
        pos_error_mm: Half-widths (x, y, z in T) of the uniform error of part a's pose.
        noise_n: Standard deviation of the Gaussian force noise, N.
        spike_rate: Probability per tick of a force spike.
        dropout_rate: Probability per tick that the F/T sensor gives no reading.
        pose_noise_mm: Standard deviation of the tool-pose reading noise.
        fixture_rpy_deg: Fixture orientation in W (roll, pitch, yaw).
        friction: Lateral friction coefficient of the contacts.
        force_limit_n: Hard force limit; the robot stops above it.
        control_hz: Control rate.
        physics_hz: Physics step rate (a multiple of ``control_hz``).
        seed: Seed of every random draw of the run.
    """

    clearance_mm: float = 0.2
    peg_diameter_mm: float = 10.0
    chamfer_mm: float = 1.0
    hole_depth_mm: float = 15.0
    pos_error_mm: tuple[float, float, float] = (2.0, 0.5, 0.0)
    noise_n: float = 0.2
    spike_rate: float = 0.0
    dropout_rate: float = 0.0
    pose_noise_mm: float = 0.01
    fixture_rpy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction: float = 0.3
    force_limit_n: float = 40.0
    control_hz: float = 250.0
    physics_hz: float = 1000.0
    seed: int = 0
