"""Conformance matrix: every primitive target, in each mode and direction, does what its automaton says.

For each primitive target (``s``, ``m``, ``l``), each mode (``position``: the
position primitive ``position_to_<t>`` drives, with ``force_check``; ``force``:
``force_to_<t>`` drives, with ``position_check``) and each direction d1, d2,
d3, a one-stage user control skill is written as a skill file (the text of
:func:`skill_file_text`) and run in the simulator after ``touch(d2)``, over
fixture orientations drawn at random from a fixed seed (tilt 0-90 deg about a
random horizontal axis, any yaw: :func:`random_fixture_rpy`) and several run
seeds. A cell passes when the control skill reaches its success set (every
state whose driven quantity has the target value). The lateral force cells
(d1, d3 in force mode) have no obstacle beside the shaft after ``touch(d2)``,
so they also run in a second context, after ``touch(d2) >> fit(d1, d2)``, with
the shaft in the mouth of the hole against its wall.

Cells that are physically impossible are named (:data:`IMPOSSIBLE`) and left
out of the total: they run and are expected to fail with the reason given.

``--peg N`` instead runs ``peg_in_hole`` over N random fixture orientations,
each with its own seed, and prints the pass rate over the reachable ones
(an unreachable orientation exits 2 from ``crs run`` before anything moves;
here it is counted apart).

Usage::

    .venv/bin/python benchmarks/conformance.py [--orientations 4] [--seeds 3] [--first-seed 1]
        [--matrix-seed 7] [--cells pos_m_d1,force_l_d2] [--json]
    .venv/bin/python benchmarks/conformance.py --peg 200 [--matrix-seed 7] [--json]

Exit status 0 (the figures are the result), 2 for bad input.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from crs_py.errors import InputError
from crs_py.scenario import Scenario
from crs_py.scheduler import run_task
from crs_py.session import Session

TARGETS: tuple[str, ...] = ("s", "m", "l")
MODES: tuple[str, ...] = ("position", "force")
DIRECTIONS: tuple[str, ...] = ("d1", "d2", "d3")
#: The contexts a cell's control skill runs in: the skills before it.
CONTEXTS: dict[str, str] = {"touch": "touch(d2)", "fit": "touch(d2) >> fit(d1, d2)"}
STATES: tuple[str, ...] = ("l", "s", "m")

#: Physically impossible cells, (mode, target, direction, context) -> why.
IMPOSSIBLE: dict[tuple[str, str, str, str], str] = {
    ("position", "l", "d2", "touch"):
        "below the work range along d2 is inside part a: the shaft presses on the"
        " surface until the force limit stops it",
    ("position", "l", "d2", "fit"):
        "below the work range along d2 the shaft is in the chamfer, pressing on the hole wall",
    ("force", "s", "d1", "touch"):
        "nothing beside the shaft along d1 on the flat surface: no contact force to bring into range",
    ("force", "m", "d1", "touch"):
        "nothing beside the shaft along d1 on the flat surface: no contact force to raise",
    ("force", "s", "d3", "touch"):
        "nothing beside the shaft along d3 on the flat surface: no contact force to bring into range",
    ("force", "m", "d3", "touch"):
        "nothing beside the shaft along d3 on the flat surface: no contact force to raise",
}


@dataclass(frozen=True)
class Cell:
    """One cell of the matrix.

    Attributes:
        mode: ``"position"`` or ``"force"``: which primitive drives.
        target: ``"s"``, ``"m"`` or ``"l"``.
        direction: ``"d1"``, ``"d2"`` or ``"d3"``.
        context: A key of :data:`CONTEXTS`.
    """

    mode: str
    target: str
    direction: str
    context: str = "touch"

    @property
    def name(self) -> str:
        """``pos_m_d1`` (context touch) or ``force_s_d3@fit``."""
        base = f"{'pos' if self.mode == 'position' else 'force'}_{self.target}_{self.direction}"
        return base if self.context == "touch" else f"{base}@{self.context}"

    @property
    def task(self) -> str:
        """The task text of this cell (defined by :func:`skill_file_text`)."""
        return f"cf_{self.context}_{self.mode}_{self.target}({self.direction})"

    @property
    def impossible(self) -> str:
        """Why the cell cannot pass, or ``""``."""
        return IMPOSSIBLE.get((self.mode, self.target, self.direction, self.context), "")

    @staticmethod
    def parse(name: str) -> "Cell":
        """The cell of a :attr:`name`.

        Raises:
            InputError: Not a cell name.
        """
        base, _, context = name.partition("@")
        parts = base.split("_")
        mode = {"pos": "position", "position": "position", "force": "force"}.get(parts[0], "")
        if (len(parts) != 3 or not mode or parts[1] not in TARGETS or parts[2] not in DIRECTIONS
                or (context or "touch") not in CONTEXTS):
            raise InputError(f"--cells: {name!r} is not a cell (e.g. pos_m_d1, force_s_d3@fit)")
        return Cell(mode, parts[1], parts[2], context or "touch")


def all_cells() -> list[Cell]:
    """Every cell: the 18 after touch(d2), and the 6 lateral force cells after fit(d1, d2)."""
    cells = [Cell(m, t, d) for m in MODES for t in TARGETS for d in DIRECTIONS]
    cells += [Cell("force", t, d, "fit") for t in TARGETS for d in ("d1", "d3")]
    return cells


def skill_file_text() -> str:
    """The user skill file of the matrix: one control skill per (mode, target), tasks per context.

    ``cf_position_m(D) :=> position_to_m(D) * force_check(D)`` in position
    mode with success = every state ``[F, m]``, initial = every other known
    state, no fail set (a safety stop or the time limit ends a run that
    cannot reach it); likewise in force mode with ``[m, P]``.
    """
    lines = ["% Generated by benchmarks/conformance.py: one control skill per mode and target."]
    for mode in MODES:
        for t in TARGETS:
            if mode == "position":
                body = f"position_to_{t}(D) * force_check(D)"
                success = [f"[{f},{t}]" for f in STATES]
            else:
                body = f"position_check(D) * force_to_{t}(D)"
                success = [f"[{t},{p}]" for p in STATES]
            every = [f"[{f},{p}]" for f in STATES for p in STATES]
            initial = [s for s in every if s not in success]
            cs = f"cf_{mode}_{t}"
            lines.append(f"{cs}(D) :=> {body}.")
            lines.append(f"control_skill({cs}(_), {mode}, [{','.join(initial)}], [{','.join(success)}], []).")
            lines.append(f"{cs}_skill(D) :=> {cs}(D).")
            for context, before in CONTEXTS.items():
                lines.append(f"cf_{context}_{mode}_{t}(D) :=> {before} >> {cs}_skill(D).")
    return "\n".join(lines) + "\n"


def random_fixture_rpy(rng: np.random.Generator, max_tilt_deg: float = 90.0) -> tuple[float, float, float]:
    """A random fixture orientation as (roll, pitch, yaw) in degrees.

    The fixture is first turned about its own z by a yaw drawn from [0, 360),
    then tilted by an angle drawn from [0, ``max_tilt_deg``] about a horizontal
    axis of W whose direction is drawn from [0, 360): roll and pitch both.
    """
    yaw = rng.uniform(0.0, 2.0 * math.pi)
    tilt = math.radians(rng.uniform(0.0, max_tilt_deg))
    a = rng.uniform(0.0, 2.0 * math.pi)
    ux, uy = math.cos(a), math.sin(a)
    c, s = math.cos(tilt), math.sin(tilt)
    # Rodrigues for the unit axis (ux, uy, 0).
    R_tilt = np.array([
        [c + ux * ux * (1 - c), ux * uy * (1 - c), uy * s],
        [ux * uy * (1 - c), c + uy * uy * (1 - c), -ux * s],
        [-uy * s, ux * s, c],
    ])
    R_yaw = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    R = R_tilt @ R_yaw
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw_out = math.atan2(R[1, 0], R[0, 0])
    return (round(math.degrees(roll), 3), round(math.degrees(pitch), 3), round(math.degrees(yaw_out), 3))


def orientations(n: int, matrix_seed: int) -> list[tuple[float, float, float]]:
    """``n`` fixture orientations drawn from ``matrix_seed`` (the first is upright)."""
    rng = np.random.default_rng(matrix_seed)
    out: list[tuple[float, float, float]] = [(0.0, 0.0, 0.0)]
    while len(out) < n:
        out.append(random_fixture_rpy(rng))
    return out[:n]


@dataclass(frozen=True)
class Outcome:
    """One run of a cell.

    Attributes:
        cell: The cell's name.
        rpy_deg: Fixture orientation.
        seed: Run seed.
        success: The control skill reached its success set.
        reason: The run's reason (``success`` or why it failed; ``unreachable: ...``
            when the pre-run check refused the fixture).
        wall_s: Wall time of the run, s.
    """

    cell: str
    rpy_deg: tuple[float, float, float]
    seed: int
    success: bool
    reason: str
    wall_s: float

    @property
    def unreachable(self) -> bool:
        """The pre-run reachability check refused the fixture (nothing moved)."""
        return self.reason.startswith("unreachable:")


def run_one(session: Session, task: str, scenario: Scenario) -> tuple[bool, str]:
    """Run ``task`` once; ``(success, reason)``; an unreachable fixture gives ``(False, "unreachable: ...")``."""
    from crs_py.errors import UnreachableTaskError

    try:
        result = run_task(session, task, scenario, trace=False)
    except UnreachableTaskError as exc:
        return False, f"unreachable: {exc}"
    return result.success, result.reason


@contextlib.contextmanager
def matrix_session() -> Iterator[Session]:
    """A Session with the matrix's skill file (:func:`skill_file_text`) consulted."""
    with tempfile.TemporaryDirectory(prefix="crs_conformance_") as tmp:
        path = Path(tmp) / "conformance.pl"
        path.write_text(skill_file_text(), encoding="utf-8")
        with Session([path]) as session:
            yield session


def run_cells(
    cells: Sequence[Cell],
    rpys: Sequence[tuple[float, float, float]],
    seeds: Iterable[int],
    base: Scenario | None = None,
    session: Session | None = None,
) -> list[Outcome]:
    """Run every cell at every orientation and seed.

    Args:
        cells: The cells.
        rpys: Fixture orientations (deg).
        seeds: Run seeds.
        base: The scenario the orientation and seed are set on.
        session: A Session of :func:`matrix_session` (one is opened otherwise).
    """
    if session is None:
        with matrix_session() as own:
            return run_cells(cells, rpys, seeds, base, own)
    base = base or Scenario()
    seeds = list(seeds)
    out: list[Outcome] = []
    for cell in cells:
        for rpy in rpys:
            for seed in seeds:
                scenario = Scenario.from_mapping({"fixture_rpy_deg": rpy, "seed": seed}, base)
                t0 = time.perf_counter()
                ok, reason = run_one(session, cell.task, scenario)
                out.append(Outcome(cell.name, rpy, seed, ok, reason, time.perf_counter() - t0))
    return out


def summarise(cells: Sequence[Cell], outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """Pass rate per cell and in total (impossible cells and unreachable fixtures apart)."""
    per: dict[str, Any] = {}
    passed = total = 0
    for cell in cells:
        runs = [o for o in outcomes if o.cell == cell.name and not o.unreachable]
        ok = sum(o.success for o in runs)
        reasons = Counter(o.reason for o in runs if not o.success)
        per[cell.name] = {
            "passed": ok, "runs": len(runs),
            "unreachable": sum(o.unreachable for o in outcomes if o.cell == cell.name),
            "impossible": cell.impossible, "failures": dict(reasons.most_common()),
            "failed_runs": [[list(o.rpy_deg), o.seed] for o in runs if not o.success][:5],
        }
        if not cell.impossible:
            passed += ok
            total += len(runs)
    return {"cells": per, "passed": passed, "runs": total,
            "pass_rate": passed / total if total else float("nan")}


def print_matrix(summary: dict[str, Any]) -> None:
    """The matrix as text: one row per cell."""
    print(f"{'cell':<16} {'pass':>9} {'rate':>6}  notes")
    for name, c in summary["cells"].items():
        rate = c["passed"] / c["runs"] if c["runs"] else float("nan")
        note = f"IMPOSSIBLE: {c['impossible']}" if c["impossible"] else ""
        if c["impossible"] and c["failures"]:
            note += " (ended: " + ", ".join(f"{k} x{v}" for k, v in c["failures"].items()) + ")"
        if c["failures"] and not c["impossible"]:
            note = "failures: " + ", ".join(f"{k} x{v}" for k, v in c["failures"].items())
            note += f"; e.g. {c['failed_runs'][:2]}"
        if c["unreachable"]:
            note += f" ({c['unreachable']} unreachable fixtures)"
        print(f"{name:<16} {c['passed']:>4}/{c['runs']:<4} {rate:>6.1%}  {note}")
    print(f"TOTAL (possible cells) {summary['passed']}/{summary['runs']} = {summary['pass_rate']:.1%}")


def run_peg(n: int, matrix_seed: int, base: Scenario | None = None,
            progress: bool = False) -> dict[str, Any]:
    """``peg_in_hole`` over ``n`` random fixture orientations, each with its own seed.

    With ``progress``, one line per run goes to stderr as it ends.
    """
    base = base or Scenario()
    rng = np.random.default_rng(matrix_seed)
    runs: list[dict[str, Any]] = []
    with Session() as session:
        for k in range(n):
            rpy = random_fixture_rpy(rng)
            scenario = Scenario.from_mapping({"fixture_rpy_deg": rpy, "seed": k}, base)
            t0 = time.perf_counter()
            ok, reason = run_one(session, "peg_in_hole", scenario)
            runs.append({"rpy_deg": list(rpy), "seed": k, "success": ok, "reason": reason,
                         "wall_s": round(time.perf_counter() - t0, 2)})
            if progress:
                print(f"peg {k + 1}/{n} rpy={list(rpy)} seed={k}: {reason}", file=sys.stderr, flush=True)
    reachable = [r for r in runs if not r["reason"].startswith("unreachable:")]
    ok = sum(r["success"] for r in reachable)
    return {"orientations": n, "reachable": len(reachable), "passed": ok,
            "pass_rate": ok / len(reachable) if reachable else float("nan"),
            "failures": [r for r in reachable if not r["success"]],
            "unreachable": [r for r in runs if r["reason"].startswith("unreachable:")]}


def main(argv: Sequence[str] | None = None) -> int:
    """Command line; see the module docstring."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--orientations", type=int, default=4, help="fixture orientations (the first upright)")
    ap.add_argument("--seeds", type=int, default=3, help="run seeds per orientation")
    ap.add_argument("--first-seed", type=int, default=1, help="the first run seed (default 1)")
    ap.add_argument("--matrix-seed", type=int, default=7, help="seed of the orientation draw")
    ap.add_argument("--cells", default="", help="comma-separated cell names (default: all)")
    ap.add_argument("--peg", type=int, default=0, metavar="N",
                    help="instead: peg_in_hole over N random orientations")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--progress", action="store_true", help="one line per run on stderr")
    args = ap.parse_args(argv)
    try:
        if args.orientations < 1 or args.seeds < 1 or args.peg < 0:
            raise InputError("--orientations and --seeds must be >= 1, --peg >= 0")
        if args.peg:
            t0 = time.perf_counter()
            peg = run_peg(args.peg, args.matrix_seed, progress=args.progress)
            peg["wall_s"] = round(time.perf_counter() - t0, 1)
            if args.json:
                print(json.dumps(peg))
            else:
                print(f"peg_in_hole over {peg['orientations']} random orientations"
                      f" (matrix seed {args.matrix_seed}): {peg['passed']}/{peg['reachable']} reachable"
                      f" passed = {peg['pass_rate']:.1%}; {len(peg['unreachable'])} unreachable"
                      f" (exit 2 before moving); {peg['wall_s']} s")
                for r in peg["failures"]:
                    print(f"  FAIL rpy={r['rpy_deg']} seed={r['seed']}: {r['reason']}")
                for r in peg["unreachable"]:
                    print(f"  unreachable rpy={r['rpy_deg']}: {r['reason']}")
            return 0
        cells = [Cell.parse(c) for c in args.cells.split(",") if c] if args.cells else all_cells()
    except InputError as exc:
        print(f"conformance: error: {exc}", file=sys.stderr)
        return 2
    rpys = orientations(args.orientations, args.matrix_seed)
    t0 = time.perf_counter()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    outcomes = run_cells(cells, rpys, seeds)
    summary = summarise(cells, outcomes)
    summary["orientations"] = [list(r) for r in rpys]
    summary["seeds"] = args.seeds
    summary["wall_s"] = round(time.perf_counter() - t0, 1)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"orientations (matrix seed {args.matrix_seed}): {rpys}; seeds {seeds.start}..{seeds.stop - 1}")
        print_matrix(summary)
        print(f"wall time {summary['wall_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
