"""A seeded sample of the conformance matrix and of the random-orientation peg_in_hole benchmark.

The whole matrix and the 200-orientation benchmark are ``benchmarks/conformance.py``
(they print pass rates); this runs, in the real simulator, each of the eight
primitives in a user-written one-stage control skill where it is physically
meaningful (the ``_check`` primitives as the watching partner of every cell),
each at a different random fixture orientation drawn from the benchmark's
fixed seed, one impossible cell (to show it fails for the reason the matrix
names), and two orientations of the peg_in_hole benchmark's draw.
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from crs_py.errors import InputError
from crs_py.frames import rpy_to_matrix

from tests.helpers import load_script

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "conformance.py"


def _load() -> ModuleType:
    module: ModuleType = load_script(SCRIPT, "crs_conformance_benchmark")
    return module


conformance = _load()

#: One physically meaningful cell per driving primitive (the two _check ones watch in every cell).
SAMPLE = ("pos_s_d1", "pos_m_d2", "pos_l_d3", "force_m_d2", "force_l_d2", "force_s_d3@fit")


def test_random_orientations_tilt_0_to_90_with_roll_pitch_and_yaw() -> None:
    rng = np.random.default_rng(1)
    tilts, rolls, pitches = [], [], []
    for _ in range(200):
        r, p, y = conformance.random_fixture_rpy(rng)
        R = rpy_to_matrix(*np.radians([r, p, y]))
        tilts.append(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0))))
        rolls.append(abs(r))
        pitches.append(abs(p))
    assert 0.0 <= min(tilts) and max(tilts) <= 90.0 + 1e-6
    assert max(tilts) > 80.0 and min(tilts) < 10.0  # the whole range is drawn
    assert max(rolls) > 30.0 and max(pitches) > 30.0  # roll and pitch both
    # The draw is reproducible from its seed.
    assert conformance.orientations(5, 7) == conformance.orientations(5, 7)


def test_cells_and_impossible_cells_are_named() -> None:
    cells = conformance.all_cells()
    assert len(cells) == 24 and len({c.name for c in cells}) == 24
    impossible = {c.name for c in cells if c.impossible}
    assert impossible == {"pos_l_d2", "force_s_d1", "force_m_d1", "force_s_d3", "force_m_d3"}
    assert conformance.Cell.parse("force_s_d3@fit") == conformance.Cell("force", "s", "d3", "fit")
    with pytest.raises(InputError, match="not a cell"):
        conformance.Cell.parse("pos_q_d1")


def test_seeded_sample_of_the_matrix_every_primitive_reaches_its_success_set() -> None:
    cells = [conformance.Cell.parse(name) for name in SAMPLE] + [conformance.Cell.parse("pos_l_d2")]
    rpys = conformance.orientations(len(cells) + 1, 7)[1:]  # random ones, not the upright
    with conformance.matrix_session() as session:
        outcomes = []
        for k, cell in enumerate(cells):
            outcomes += conformance.run_cells([cell], [rpys[k]], [k + 1], session=session)
    by_cell = {o.cell: o for o in outcomes}
    failed = {n: (o.rpy_deg, o.seed, o.reason) for n, o in by_cell.items()
              if n in SAMPLE and not o.success}
    assert not failed
    impossible = by_cell["pos_l_d2"]
    assert not impossible.success and impossible.reason == "force_limit"


def test_seeded_sample_of_the_peg_in_hole_orientation_benchmark() -> None:
    result = conformance.run_peg(2, 7)
    assert result["orientations"] == 2
    assert result["passed"] == result["reachable"] == 2, result["failures"]


def test_benchmark_command_line_prints_the_matrix_and_refuses_bad_input() -> None:
    import subprocess

    run = [sys.executable, str(SCRIPT)]
    proc = subprocess.run([*run, "--cells", "nope"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "not a cell" in proc.stderr
    proc = subprocess.run([*run, "--cells", "pos_s_d3", "--orientations", "1", "--seeds", "1", "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = __import__("json").loads(proc.stdout.strip().splitlines()[-1])
    assert out["cells"]["pos_s_d3"]["passed"] == 1 and out["pass_rate"] == 1.0
