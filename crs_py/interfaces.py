"""The interfaces between the layers: what a robot library offers, what the processes exchange.

Core layer (``docs/architecture.md``): this module imports nothing of crs
but :mod:`crs_py.errors`, so a robot library (the simulator ``crs_sim``, a
real robot's driver) can implement :class:`RobotLibrary` without importing
the processes or the runtime.

* :class:`RobotLibrary`: the robot (or simulator) backend the Sensor and
  Robot processes drive.
* :class:`SensorReading`: what the Sensor process gives each control tick.
* :class:`AxisCommand`: what the Robot process takes per task-frame direction.
* The enums :class:`Mode`, :class:`Output`, :class:`Variant` and
  :class:`RunStatus`: their members are ``str`` values (``Mode.FORCE ==
  "force"``, ``str(Mode.FORCE) == "force"``, ``json.dumps(Mode.FORCE) ==
  '"force"'``), so traces and JSON keep today's strings.

Frames: B robot base, Tool the shaft-bottom centre (z along the shaft toward
the wrist), S the wrist force/torque sensor, T the task frame. Units SI.
"""

from __future__ import annotations

import enum
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from crs_py.errors import ParameterError

if TYPE_CHECKING:  # numpy only for the types: the command line imports this module without it
    import numpy as np
    from numpy.typing import NDArray

    Mat = NDArray[np.float64]


class Mode(str, enum.Enum):
    """The control mode of a task-frame direction."""

    POSITION = "position"
    FORCE = "force"

    def __str__(self) -> str:
        """The value, as the plain string would print."""
        return str(self.value)


class Output(str, enum.Enum):
    """The output of a direction: ``up`` raises the measured quantity, ``down`` lowers it."""

    UP = "up"
    DOWN = "down"
    HOLD = "hold"

    def __str__(self) -> str:
        """The value, as the plain string would print."""
        return str(self.value)


class Variant(str, enum.Enum):
    """The automaton variants (:data:`crs_py.variants.VARIANTS` lists their names)."""

    NEW = "new"
    LEGACY = "legacy"
    LEGACY_DIRECT = "legacy_direct"

    def __str__(self) -> str:
        """The value, as the plain string would print."""
        return str(self.value)


class RunStatus(str, enum.Enum):
    """The executor's status after a tick (:attr:`crs_py.exec_handle.TickInfo.status`)."""

    RUNNING = "running"
    SUCCESS = "success"
    FAIL = "fail"

    def __str__(self) -> str:
        """The value, as the plain string would print."""
        return str(self.value)


PartFacts = Mapping[str, Any]
"""The plain parts description a robot library or simulator builds from: the
decoded ``crs_kb_json/1`` object of the knowledge base (JSON data only:
``params``, ``parts``, ``functional_elements``, ``landmarks``,
``direction_axes_T``, ...), made by the runtime with
:func:`crs_py.kb.part_facts`, so the simulator never opens a Session."""

#: The mode names, in :class:`Mode` order.
MODES: tuple[str, ...] = tuple(m.value for m in Mode)
#: The output names, in :class:`Output` order.
OUTPUTS: tuple[str, ...] = tuple(o.value for o in Output)


@dataclass
class SensorReading:
    """One tick's sensor output.

    Attributes:
        t_s: Simulated (or wall) time of the reading, s.
        p_TTool_T: Tool (shaft-bottom centre) position in T, m.
        F_Tool_T: Contact wrench on the tool in T's axes about the tool origin
            (fx, fy, fz in N, tx, ty, tz in N m), tool weight removed.
        valid: False when the force sensor dropped out this tick (the wrench is
            the last valid one).
        qualitative: Per ``"direction/quantity"`` key with a range, the
            qualitative value.
    """

    t_s: float
    p_TTool_T: NDArray[np.float64]
    F_Tool_T: NDArray[np.float64]
    valid: bool = True
    qualitative: dict[str, str] = field(default_factory=dict)
    #: ``F_Tool_T`` as six plain floats when the Sensor made them (the
    #: per-tick path reads these: numpy costs 1-5 us an operation on
    #: 6-vectors); None: take them from ``F_Tool_T``.
    F_floats: tuple[float, ...] | None = field(default=None, repr=False, compare=False)

    @property
    def F_Tool_T_floats(self) -> tuple[float, ...]:
        """``F_Tool_T`` as six plain floats (N, N m)."""
        F = self.F_floats
        return F if F is not None else tuple(self.F_Tool_T.tolist())

    @property
    def force_magnitude_n(self) -> float:
        """Magnitude of the contact force, N."""
        fx, fy, fz = self.F_Tool_T_floats[:3]
        return math.sqrt(fx * fx + fy * fy + fz * fz)

class RobotLibrary(ABC):
    """What a robot (or simulator) offers the runtime: one subclass per backend.

    Frames: B robot base, Tool the shaft-bottom centre (z along the shaft toward
    the wrist), S the wrist force/torque sensor. Units SI.
    """

    @property
    @abstractmethod
    def dt_s(self) -> float:
        """Control period, s."""

    @property
    @abstractmethod
    def time_s(self) -> float:
        """Time since the start, s."""

    @property
    @abstractmethod
    def X_ToolS(self) -> Mat:
        """Sensor frame S in the tool frame (fixed)."""

    @property
    @abstractmethod
    def tool_mass_kg(self) -> float:
        """Mass of the tool below the sensor, kg."""

    @property
    @abstractmethod
    def p_ToolCom_Tool(self) -> Mat:
        """The tool's centre of mass in the tool frame, m (fixed)."""

    @property
    @abstractmethod
    def gravity_B(self) -> Mat:
        """Gravity acceleration in base axes, m/s^2."""

    @abstractmethod
    def read_tool_pose(self) -> Mat:
        """The measured tool pose ``X_BTool`` (encoders + forward kinematics)."""

    @abstractmethod
    def read_wrench(self) -> Mat | None:
        """The raw wrist reading, or None on a dropout.

        Returns:
            The wrench on the tool from everything but the wrist (contacts and
            the tool's weight) about S's origin in S's axes (N, N m).
        """

    def read_tick(self) -> tuple[list[float], list[float] | None]:
        """This tick's two readings as plain floats, for the per-tick path.

        Returns:
            ``X_BTool`` (:meth:`read_tool_pose`) as its top three rows, 12
            floats row by row (rotation and position in m), and the wrench
            (:meth:`read_wrench`, 6 floats) or None on a dropout. This
            default converts the two; a backend overrides it to skip numpy.
        """
        import numpy as np

        from crs_py.frames import rows_of_pose

        rows = rows_of_pose(self.read_tool_pose())
        w = self.read_wrench()
        return rows, None if w is None else np.asarray(w, dtype=float).tolist()

    @abstractmethod
    def move_tool(self, X_BTool: Mat) -> None:
        """Command the tool pose for the next control period.

        Raises:
            UnreachablePoseError: Inverse kinematics has no solution close
                enough to the pose.
        """

    def move_tool_rows(self, rows_BTool: Sequence[float]) -> None:
        """:meth:`move_tool` with ``X_BTool`` as its top three rows, 12 plain floats row by row.

        The per-tick path; this default makes the matrix, a backend
        overrides it to skip numpy.

        Raises:
            UnreachablePoseError: As :meth:`move_tool`.
        """
        from crs_py.frames import pose_of_rows

        self.move_tool(pose_of_rows(rows_BTool))

    @abstractmethod
    def advance(self) -> None:
        """Let one control period pass (a simulator steps its physics)."""

    def close(self) -> None:  # noqa: B027 (a default that does nothing)
        """Release the backend (its connection, its simulator); by default nothing."""

@dataclass(frozen=True)
class AxisCommand:
    """The command for one task-frame direction.

    Attributes:
        mode: ``"position"`` or ``"force"`` (a :class:`Mode` value).
        output: ``"up"``, ``"down"`` or ``"hold"`` (an :class:`Output` value).
        speed: Position mode: tool speed, m/s. Force mode: the largest speed, m/s.
        range: Force mode: the target range ``(lo, hi)``, N (required).
    """

    mode: str
    output: str
    speed: float
    range: tuple[float, float] | None = None

    @staticmethod
    def parse(direction: str, value: "AxisCommand | Mapping[str, Any]") -> "AxisCommand":
        """An AxisCommand from itself or from a mapping with the same keys.

        Raises:
            ParameterError: Unknown key, mode or output, negative speed, or a
                force command without a range; the direction is named.
        """
        if isinstance(value, AxisCommand):
            cmd = value
        else:
            unknown = set(value) - {"mode", "output", "speed", "range"}
            if unknown:
                raise ParameterError(direction, f"unknown command keys {sorted(unknown)}")
            try:
                rng = value.get("range")
                cmd = AxisCommand(
                    str(value["mode"]),
                    str(value["output"]),
                    float(value.get("speed", 0.0)),
                    None if rng is None else (float(rng[0]), float(rng[1])),
                )
            except (KeyError, TypeError, ValueError, IndexError) as exc:
                raise ParameterError(direction, f"bad command {dict(value)!r}: {exc}") from exc
        if cmd.mode not in MODES:
            raise ParameterError(direction, f"mode must be position|force, got {cmd.mode!r}")
        if cmd.output not in OUTPUTS:
            raise ParameterError(direction, f"output must be up|down|hold, got {cmd.output!r}")
        if not cmd.speed >= 0.0:
            raise ParameterError(direction, f"speed must be >= 0 m/s, got {cmd.speed}")
        if cmd.mode == "force":
            if cmd.range is None:
                raise ParameterError(direction, "a force command needs range=(lo, hi) in N")
            if not cmd.range[0] <= cmd.range[1]:
                raise ParameterError(direction, f"range lo > hi: {cmd.range}")
        return cmd



__all__ = [
    "AxisCommand",
    "MODES",
    "Mode",
    "OUTPUTS",
    "Output",
    "PartFacts",
    "RobotLibrary",
    "RunStatus",
    "SensorReading",
    "Variant",
]
