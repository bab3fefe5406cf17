"""Part geometry of the peg-in-hole task: one structure shared by robot and world.

Part a is a block with a square, chamfered hole; part b is a square shaft. The
numbers come from the Prolog knowledge base's part facts
(``prolog/knowledge_base.pl``, read with :func:`crs_py.kb.part_facts`, the
scenario's dimensions applied); :func:`part_specs` is the one place that turns
them into the simulator's dimensions, so one edit of a fact changes what the
robot believes (its ranges) and what the simulator builds.

Frames: the block frame A has its origin at the hole centre on the block's top
surface, z along the hole axis out of the hole, x and y along its edges (it
coincides with the task frame T when part a sits at its nominal pose). The
shaft frame P has its origin at the shaft's bottom centre, z along the shaft
axis toward the wrist. Units are metres and kilograms.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from crs_py.errors import ParameterError

#: Depth below the top surface at which the chamfer starts, m (see block_boxes).
CHAMFER_DROP_M = 0.1e-3
#: Overhang of the chamfer's lower end into the hole, m (at most a quarter of the clearance).
CHAMFER_LIP_M = 0.03e-3
#: Height of the groove between the chamfer's lip and the collars below it, m.
CHAMFER_NOTCH_M = 0.2e-3
#: Density of the steel shaft, kg/m^3.
STEEL_DENSITY_KG_M3 = 7850.0


@dataclass(frozen=True)
class Box:
    """One box primitive of a compound collision shape.

    Attributes:
        half_extents_m: Half side lengths along the box's own axes, m.
        p_AB_A: Box centre in the part's frame, m.
        pitch_rad: Rotation of the box about the axis ``axis`` of the part frame.
        axis: ``"x"`` or ``"y"``, the rotation axis of ``pitch_rad``.
    """

    half_extents_m: tuple[float, float, float]
    p_AB_A: tuple[float, float, float]
    pitch_rad: float = 0.0
    axis: str = "y"


@dataclass(frozen=True)
class PartSpecs:
    """Dimensions of shaft (part b) and block with hole (part a).

    Attributes:
        shaft_side_m: Side of the square shaft (the scenario's peg diameter), m.
        shaft_length_m: Length of the shaft, m.
        shaft_mass_kg: Mass of the shaft, kg.
        hole_side_m: Side of the square hole (shaft side + diametral clearance), m.
        hole_depth_m: Depth of the hole below the top surface, m.
        chamfer_m: Width (and height, 45 degrees) of the chamfer at the mouth, m.
        block_size_m: Block extent along x, y, z of A, m.
        insert_tolerance_m: Shaft bottom this close to the hole bottom counts as inserted, m.
    """

    shaft_side_m: float
    shaft_length_m: float
    shaft_mass_kg: float
    hole_side_m: float
    hole_depth_m: float
    chamfer_m: float
    block_size_m: tuple[float, float, float]
    insert_tolerance_m: float

    @property
    def clearance_m(self) -> float:
        """Diametral clearance between shaft and hole, m."""
        return self.hole_side_m - self.shaft_side_m


def _element(kb: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    """The attributes of the functional element ``name`` of the knowledge base.

    Raises:
        ParameterError: The knowledge base has no such element.
    """
    for element in kb.get("functional_elements", []):
        if element.get("name") == name:
            attributes: Mapping[str, Any] = element.get("attributes", {})
            return attributes
    raise ParameterError("knowledge base", f"no functional element {name!r}")


def part_specs(kb: Mapping[str, Any]) -> PartSpecs:
    """The part dimensions from the knowledge base's part facts.

    Args:
        kb: The decoded ``crs_kb_json/1`` object (see :func:`crs_py.kb.part_facts`):
            the shaft element (``side_mm``, ``length_mm``), the hole element
            (``side_mm``, ``depth_mm``, ``chamfer_mm``) and the parameter
            ``block_size_mm``.

    Returns:
        The dimensions, SI.

    Raises:
        ParameterError: A dimension is out of the simulator's physical range;
            the scenario key is named.
    """
    shaft = _element(kb, "shaft")
    hole = _element(kb, "hole")
    params: Mapping[str, Any] = kb.get("params", {})
    side_mm = float(shaft["side_mm"])
    side = side_mm * 1e-3
    hole_side = float(hole["side_mm"]) * 1e-3
    clearance_mm = float(hole["side_mm"]) - side_mm
    depth_mm = float(hole["depth_mm"])
    chamfer_mm = float(hole["chamfer_mm"])
    depth = depth_mm * 1e-3
    chamfer = chamfer_mm * 1e-3
    if not 2e-3 <= side <= 40e-3:
        raise ParameterError("peg_diameter_mm", f"must be in [2, 40], got {side_mm}")
    if not 0.0 < hole_side - side <= 0.5 * side:
        raise ParameterError("clearance_mm", f"must be > 0 and at most half the peg side, got {clearance_mm:g}")
    if not 2e-3 <= depth <= 60e-3:
        raise ParameterError("hole_depth_mm", f"must be in [2, 60], got {depth_mm}")
    if not 0.0 <= chamfer <= min(0.5 * depth, 0.5 * side):
        raise ParameterError("chamfer_mm", f"must be in [0, min(depth, side)/2], got {chamfer_mm}")
    length = float(shaft["length_mm"]) * 1e-3
    if length < depth + 5e-3:
        raise ParameterError("peg_length_mm", f"the shaft ({length * 1e3:g} mm) must be 5 mm longer than the hole is deep")
    mass = STEEL_DENSITY_KG_M3 * side * side * length
    block = tuple(float(v) * 1e-3 for v in params["block_size_mm"])
    if len(block) != 3 or block[0] < 2 * (hole_side / 2 + chamfer) + 20e-3 or block[2] < depth + 5e-3:
        raise ParameterError("block_size_mm", f"{params['block_size_mm']} mm is too small for the hole")
    return PartSpecs(
        shaft_side_m=side,
        shaft_length_m=length,
        shaft_mass_kg=mass,
        hole_side_m=hole_side,
        hole_depth_m=depth,
        chamfer_m=chamfer,
        block_size_m=(block[0], block[1], block[2]),
        insert_tolerance_m=0.5e-3,
    )


def approach_point_T(kb: Mapping[str, Any]) -> tuple[float, float, float]:
    """The ``approach`` landmark, where the shaft starts, in the nominal T, m."""
    for landmark in kb.get("landmarks", []):
        if landmark.get("name") == "approach":
            x, y, z = (float(v) * 1e-3 for v in landmark["point_mm"])
            return (x, y, z)
    raise ParameterError("knowledge base", "no approach landmark")


def block_boxes(spec: PartSpecs) -> list[Box]:
    """The box primitives that make up part a, in the block frame A.

    The hole is the square prism ``|x|, |y| < h`` (``h`` = half the hole side)
    from the top surface ``z = 0`` down to ``z = -depth``; the chamfer widens the
    mouth to ``h + c`` at ``z = -e`` (``e = CHAMFER_DROP_M``, a 0.1 mm step
    that hides the boxes' internal end faces from a shaft sinking into the
    compliant surface) along 45-degree slopes made of four boxes tilted by
    45 degrees. Outer walls span the full height; inner collars fill
    ``h..h+c`` below the chamfer; a bottom slab closes the hole.

    Args:
        spec: The part dimensions.

    Returns:
        Boxes whose union is the block (they may overlap, never leave a gap).
    """
    h = 0.5 * spec.hole_side_m
    c = spec.chamfer_m
    d = spec.hole_depth_m
    bx, by, bz = (0.5 * s for s in spec.block_size_m)
    height = spec.block_size_m[2]
    bottom = height - d
    boxes = [Box((bx, by, 0.5 * bottom), (0.0, 0.0, -d - 0.5 * bottom))]
    hc = h + c
    # Outer walls, full hole depth: +x, -x (full y), +y, -y (between them).
    wx = 0.5 * (bx - hc)
    wy = 0.5 * (by - hc)
    boxes.append(Box((wx, by, 0.5 * d), (hc + wx, 0.0, -0.5 * d)))
    boxes.append(Box((wx, by, 0.5 * d), (-hc - wx, 0.0, -0.5 * d)))
    boxes.append(Box((hc, wy, 0.5 * d), (0.0, hc + wy, -0.5 * d)))
    boxes.append(Box((hc, wy, 0.5 * d), (0.0, -hc - wy, -0.5 * d)))
    if c > 0.0:
        # Two box-primitive artefacts are avoided here (a shaft sinks a few
        # hundredths of a millimetre into the compliant surfaces):
        # * the chamfer starts e = CHAMFER_DROP_M below the top surface, so the
        #   slope boxes' upper end faces (inside the outer walls) stay hidden;
        # * the slope ends in a lip eps inside the hole and the collars' tops
        #   lie CHAMFER_NOTCH_M below the lip, so no horizontal face hides under
        #   the slope (a shaft edge sinking into the slope would rest on it);
        #   this leaves a small triangular groove under the lip.
        e = CHAMFER_DROP_M
        eps = min(CHAMFER_LIP_M, 0.25 * spec.clearance_m)
        top = -c - e - eps - CHAMFER_NOTCH_M  # collar top
        collar = 0.5 * (d + top)
        zc = top - collar
        boxes.append(Box((0.5 * c, hc, collar), (h + 0.5 * c, 0.0, zc)))
        boxes.append(Box((0.5 * c, hc, collar), (-h - 0.5 * c, 0.0, zc)))
        boxes.append(Box((h, 0.5 * c, collar), (0.0, h + 0.5 * c, zc)))
        boxes.append(Box((h, 0.5 * c, collar), (0.0, -h - 0.5 * c, zc)))
        # Slopes: the face from (h - eps, -c - e - eps) to (h + c, -e) in the
        # x-z plane; the box (thickness t = c) lies on the material side.
        t = c
        span = c + eps
        half_len = 0.5 * span * math.sqrt(2.0)
        mx, mz = h + c - 0.5 * span, -e - 0.5 * span  # face midpoint
        off = 0.5 * t / math.sqrt(2.0)  # centre offset along the inward normal (1, -1)/sqrt2
        for sign in (1.0, -1.0):
            # R_y(-45 deg) turns the box x-axis to (1, 0, 1)/sqrt2, the +x slope;
            # R_x(+45 deg) turns its y-axis to (0, 1, 1)/sqrt2, the +y slope.
            boxes.append(
                Box(
                    (half_len, hc, 0.5 * t),
                    (sign * (mx + off), 0.0, mz - off),
                    pitch_rad=-sign * math.pi / 4.0,
                    axis="y",
                )
            )
            boxes.append(
                Box(
                    (hc, half_len, 0.5 * t),
                    (0.0, sign * (mx + off), mz - off),
                    pitch_rad=sign * math.pi / 4.0,
                    axis="x",
                )
            )
    return boxes
