"""Where the arm stands: a base placement chosen for the fixture, and the reachability check.

A fixed base cannot serve every fixture orientation: with the base 0.42 m in
front of the hole, a hole tilted ~25 deg toward the arm lines the tool axis up
with the forearm (joint 5 near 0, the wrist singularity), and the per-tick IK
loses its 0.1 mm accuracy there. So the world chooses the base for the
fixture, before anything moves, from a fixed list of candidates (the default
first, then other bearings around the hole and other distances), and takes the
first one whose whole task path is *well* reachable:

* the tool poses of every landmark of the knowledge base (``approach``,
  ``work``, ``hole_edge``, ``hole_bottom``), the start pose, and the hole
  bottom displaced by part a's placement tolerance (the real hole is there),
  each with the nominal tool orientation (the tool frame along T);
* solved in path order, each solve seeded from the previous one (as the run
  seeds every tick from the last command), within the joint limits, with no
  branch change between neighbours;
* every pose at least :data:`WRIST_MARGIN_RAD` from the wrist singularity
  (``|q5|``) and :data:`LIMIT_MARGIN_RAD` inside the joint limits;
* no arm link other than the shaft within :data:`CLEARANCE_M` of part a.

When no candidate reaches every pose at all, :func:`choose_base` raises
:class:`~crs_py.errors.UnreachableTaskError` naming the landmark and the tool
pose (``crs run`` exits 2). When some reach every pose but none with the
margins, the one with the largest margin is taken.

Frames: W world, B arm base, T task frame (nominal), F flange, Tool shaft-bottom
centre. SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from crs_py.errors import UnreachablePoseError, UnreachableTaskError
from crs_py.frames import inverse, make_pose, rpy_to_matrix, translation

Mat = NDArray[np.float64]

#: Least |q5| (rad) on the path: farther from the wrist singularity than this.
WRIST_MARGIN_RAD = 0.3
#: Least distance (rad) of every joint from its limits on the path.
LIMIT_MARGIN_RAD = 0.1
#: Least distance (m) between part a and any arm link but the shaft.
CLEARANCE_M = 0.003
#: Largest joint change (rad) between two neighbouring path poses (no branch change).
MAX_PATH_JUMP_RAD = 0.5
#: Candidate base distances from the hole axis's foot, m (the default first).
RADII_M: tuple[float, ...] = (0.42, 0.36, 0.48, 0.32)
#: Candidate bearings of the base around the hole, deg from +x of W (the default first).
BEARINGS_DEG: tuple[float, ...] = tuple(float(b) for b in range(0, 360, 30))


@dataclass(frozen=True)
class PathPose:
    """A tool pose the task needs.

    Attributes:
        name: The landmark (and what displaced it), e.g. ``"hole_bottom"``.
        X_WTool: The tool pose in W.
    """

    name: str
    X_WTool: Mat

    def describe(self) -> str:
        """The pose as text: position mm and tool z axis in W."""
        p = np.round(self.X_WTool[:3, 3] * 1e3, 1).tolist()
        z = np.round(self.X_WTool[:3, 2], 3).tolist()
        return f"{p} mm in W, tool axis {z}"


@dataclass(frozen=True)
class Placement:
    """A chosen base placement.

    Attributes:
        X_WB: The arm base in W.
        q_start: Joint angles at the first path pose (the start), rad.
        margin_rad: The path's score (see :func:`evaluate`; 1 or more meets the margins).
        bearing_deg: Bearing of the base around the hole, deg from +x of W.
        radius_m: Horizontal distance of the base from the hole mouth, m.
    """

    X_WB: Mat
    q_start: list[float]
    margin_rad: float
    bearing_deg: float
    radius_m: float


def base_pose(p_WHole: Sequence[float] | Mat, bearing_deg: float, radius_m: float) -> Mat:
    """The base on the floor (z = 0) at ``radius_m`` from the hole, bearing ``bearing_deg``, facing it."""
    b = math.radians(bearing_deg)
    x = float(p_WHole[0]) + radius_m * math.cos(b)
    y = float(p_WHole[1]) + radius_m * math.sin(b)
    return make_pose((x, y, 0.0), rpy_to_matrix(0.0, 0.0, b + math.pi))


def candidates(X_WT: Mat) -> list[tuple[float, float]]:
    """(bearing deg, radius m) candidates, the default (0 deg, 0.42 m) first.

    The others are ordered by how squarely the base faces the hole's mouth:
    bearings toward the horizontal part of the hole axis first (the arm then
    reaches into the hole from the side it opens to).
    """
    axis = X_WT[:3, 2]
    horiz = math.hypot(axis[0], axis[1])
    facing = math.degrees(math.atan2(axis[1], axis[0])) if horiz > 1e-6 else 0.0

    def off(b: float) -> float:
        return abs((b - facing + 180.0) % 360.0 - 180.0)

    out = [(BEARINGS_DEG[0], RADII_M[0])]
    for r in RADII_M:
        for b in sorted(BEARINGS_DEG, key=lambda b: (off(b) if horiz > 0.05 else 0.0, b)):
            if (b, r) != out[0]:
                out.append((b, r))
    return out


def task_poses(
    X_WT: Mat, points_T: Sequence[tuple[str, Sequence[float]]], tolerance_T: Sequence[float]
) -> list[PathPose]:
    """The tool poses of a task path in W: the points in order, then the hole bottom displaced.

    Args:
        X_WT: Nominal task frame.
        points_T: Named tool positions in T (m), in path order; a point named
            ``hole_bottom`` is repeated at the four corners of the placement
            tolerance.
        tolerance_T: Part a's placement tolerance along x, y of T, m.
    """
    out: list[PathPose] = []
    tx, ty = float(tolerance_T[0]), float(tolerance_T[1])
    for name, p in points_T:
        out.append(PathPose(name, X_WT @ translation(p)))
        if name == "hole_bottom" and (tx or ty):
            for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
                q = (p[0] + sx * tx, p[1] + sy * ty, p[2])
                label = f"hole_bottom (part a off by {sx * tx * 1e3:+.1f}, {sy * ty * 1e3:+.1f} mm)"
                out.append(PathPose(label, X_WT @ translation(q)))
    return out


class Solver(Protocol):
    """What the search needs of the kinematics (:class:`crs_sim.pybullet_robot.ArmKinematics`)."""

    lower: list[float]
    upper: list[float]

    def solve(self, X_BF: Mat, q_seed: list[float] | None) -> list[float]:
        """Joint angles (rad) that put the flange at ``X_BF``; UnreachablePoseError otherwise."""


def evaluate(
    kin: Solver,
    X_WB: Mat,
    poses: Sequence[PathPose],
    X_FlangeTool: Mat,
    clearance: Callable[[Mat, list[float]], float] | None = None,
) -> tuple[float, list[float], PathPose | None, str]:
    """How well a base reaches a path.

    Returns:
        ``(score, q_start, failed, why)``. The score is the least, over the
        path, of ``|sin q5| / WRIST_MARGIN_RAD`` and (joint-limit distance) /
        ``LIMIT_MARGIN_RAD``: 1 or more meets the margins; 0 when a
        neighbouring pair needs a branch change; negative when an arm link
        comes within ``CLEARANCE_M`` of part a; ``-inf`` with the first pose
        out of reach and why. ``q_start`` is the solution at the first pose.
    """
    X_BW = inverse(X_WB)
    X_ToolFlange = inverse(X_FlangeTool)
    q: list[float] | None = None
    q_start: list[float] = []
    score = math.inf
    for pose in poses:
        X_BF = X_BW @ pose.X_WTool @ X_ToolFlange
        try:
            q_new = kin.solve(X_BF, q)
        except UnreachablePoseError as exc:
            if q is None:
                return -math.inf, [], pose, str(exc)
            try:  # the seeded solve may fail where a fresh one does not: a branch change
                q_new = kin.solve(X_BF, None)
            except UnreachablePoseError:
                return -math.inf, [], pose, str(exc)
        if q is not None and max(abs(a - b) for a, b in zip(q_new, q)) > MAX_PATH_JUMP_RAD:
            score = min(score, 0.0)
        q = q_new
        if not q_start:
            q_start = list(q)
        wrist = abs(math.sin(q[4])) / WRIST_MARGIN_RAD
        limits = min(min(qk - lo, hi - qk) for qk, lo, hi in zip(q, kin.lower, kin.upper)) / LIMIT_MARGIN_RAD
        score = min(score, wrist, limits)
        if clearance is not None:
            gap = clearance(X_WB, q)
            if gap < CLEARANCE_M:
                score = min(score, gap / CLEARANCE_M - 1.0)
    return score, q_start, None, ""


def choose_base(
    kin: Solver,
    X_WT: Mat,
    poses: Sequence[PathPose],
    X_FlangeTool: Mat,
    clearance: Callable[[Mat, list[float]], float] | None = None,
) -> Placement:
    """The first candidate base that reaches the whole path with the margins, else the best one.

    Raises:
        UnreachableTaskError: No candidate reaches every pose; names the
            landmark and the pose the default placement fails on.
    """
    best: Placement | None = None
    first_fail: tuple[PathPose, str] | None = None
    p_hole = X_WT[:3, 3]
    tried = candidates(X_WT)
    for bearing, radius in tried:
        X_WB = base_pose(p_hole, bearing, radius)
        score, q_start, failed, why = evaluate(kin, X_WB, poses, X_FlangeTool, clearance)
        if failed is not None:
            first_fail = first_fail or (failed, why)
            continue
        placement = Placement(X_WB, q_start, score, bearing, radius)
        if score >= 1.0:
            return placement
        if best is None or score > best.margin_rad:
            best = placement
    if best is not None:
        return best
    pose, why = first_fail if first_fail is not None else (poses[0], "no candidate")
    raise UnreachableTaskError(
        pose.name.split(" ")[0], pose.describe(),
        f"{why} (from any of {len(tried)} base placements)")
