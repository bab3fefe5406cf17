"""The Sensor process: wrist wrench and tool pose, in the task frame, quantised.

Every control tick the Sensor reads the raw wrist wrench and the tool pose
from the robot library, removes the tool's weight (gravity compensation of the
shaft's mass at its centre of mass), expresses both in the task frame T and
quantises each ``direction/quantity`` against its current range into
``more`` (v > hi), ``suit`` (lo <= v <= hi) or ``less`` (v < lo).

Force convention (the contract with the automata): for direction D the force
quantity is the contact reaction on the tool along +D; pressing the shaft down
on part a's surface gives a positive force along d2.

Taring (:meth:`Sensor.tare`): before a task, with the robot at rest in free
space, the Sensor reads a number of ticks and estimates the sensor's bias (the
median of the gravity-compensated readings, removed from every later reading)
and its noise (the median absolute deviation, scaled to a standard deviation
per force axis), as a real controller tares its wrist sensor; the median
statistics ignore the odd spike and dropout.

Dropouts: when the library gives no wrench, the reading is *flagged*
(``valid=False``) and carries the last valid wrench and its qualitative values,
so a scheduler can hold for that tick; after ``max_dropout_ticks`` consecutive
dropouts :class:`~crs_py.errors.SensorFault` is raised.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crs_py.errors import ParameterError, SensorFault
from crs_py.frames import AXIS, TaskFrames, cross3, inverse, pose_of_rows, rows_of_pose
from crs_py.interfaces import RobotLibrary, SensorReading

#: The quantities a direction carries.
QUANTITIES: tuple[str, str] = ("position", "force")


def quantise(value: float, lo: float, hi: float) -> str:
    """The qualitative value of ``value`` against the range ``[lo, hi]``.

    Args:
        value: The measured value (m or N).
        lo: Lower bound of the range.
        hi: Upper bound of the range (``hi >= lo``).

    Returns:
        ``"more"`` if value > hi, ``"suit"`` if lo <= value <= hi, else ``"less"``.
    """
    if value > hi:
        return "more"
    if value < lo:
        return "less"
    return "suit"


def parse_key(key: str) -> tuple[str, str]:
    """Split and check a ``"direction/quantity"`` key such as ``"d2/force"``.

    Raises:
        ParameterError: Unknown direction or quantity.
    """
    direction, _, quantity = key.partition("/")
    if direction not in AXIS or quantity not in QUANTITIES:
        raise ParameterError(
            "range", f"bad key {key!r}: expected d1|d2|d3 / position|force"
        )
    return direction, quantity


@dataclass(frozen=True)
class Tare:
    """What taring found.

    Attributes:
        bias_S: The wrench the sensor reads with no contact, after gravity
            compensation, in S (N, N m); removed from every later reading.
        sigma_n: Standard deviation of the force noise, the largest of the
            three axes, N.
        samples: Readings it used (dropouts are skipped).
    """

    bias_S: NDArray[np.float64]
    sigma_n: float
    samples: int


#: MAD to standard deviation of a normal distribution.
_MAD_TO_SIGMA = 1.4826


def median_rows(data: NDArray[np.float64]) -> NDArray[np.float64]:
    """The median of each column of a 2-D float array with no NaN: ``np.median(data, axis=0)``.

    The same numbers (the middle value, or the mean of the two middle ones)
    without ``np.median``, whose first call imports ``numpy.ma`` (about
    0.1 s of a run's start).
    """
    s = np.sort(data, axis=0)
    n = s.shape[0]
    mid: NDArray[np.float64] = s[n // 2].copy() if n % 2 else (s[n // 2 - 1] + s[n // 2]) / 2.0
    return mid


class Sensor:
    """The Sensor process over one robot library.

    Args:
        library: The robot library that gives raw readings.
        frames: The coordinate-transformation state (updated with every pose reading).
        max_dropout_ticks: Consecutive dropouts tolerated before SensorFault.

    Example:
        >>> sensor.set_ranges({"d2/force": (3.0, 7.0)})      # doctest: +SKIP
        >>> r = sensor.read(); r.qualitative["d2/force"]      # doctest: +SKIP
        'less'
    """

    def __init__(
        self, library: "RobotLibrary", frames: TaskFrames, *, max_dropout_ticks: int = 25
    ) -> None:
        if max_dropout_ticks < 0:
            raise ParameterError("max_dropout_ticks", f"must be >= 0, got {max_dropout_ticks}")
        self._lib = library
        self._frames = frames
        self._max_dropouts = max_dropout_ticks
        self._dropouts = 0
        self._ranges: dict[str, tuple[float, float]] = {}
        #: ``_ranges`` parsed once for the per-tick loop: (key, axis, is_force, lo, hi).
        self._slots: tuple[tuple[str, int, bool, float, float], ...] = ()
        #: The last valid wrench in T (plain floats), repeated on a dropout.
        self._last_F: list[float] = [0.0] * 6
        #: The tare's bias (tare_result.bias_S) as plain floats, removed from every reading.
        self._bias: list[float] = [0.0] * 6
        #: The last tare, or None before any.
        self.tare_result: Tare | None = None
        self._last_q: dict[str, str] = {}
        # The tool's centre of mass in S: both frames are fixed on the tool.
        self._p_SCom_S = (inverse(library.X_ToolS) @ np.append(library.p_ToolCom_Tool, 1.0))[:3]
        # The same fixed quantities as plain floats, for the per-tick path.
        self._X_ToolS = np.array(library.X_ToolS, dtype=float)
        self._p_ToolS = tuple(float(v) for v in self._X_ToolS[:3, 3])
        #: S's axes are the tool's (R_ToolS exactly the identity): the rotations
        #: of S are those of the tool, no product needed.
        self._S_aligned = bool((self._X_ToolS[:3, :3] == np.eye(3)).all())
        self._mg_B = tuple(float(library.tool_mass_kg * v) for v in library.gravity_B)
        self._p_SCom = tuple(float(v) for v in self._p_SCom_S)

    def set_ranges(self, ranges: Mapping[str, tuple[float, float]], *, replace: bool = False) -> None:
        """Set the ranges that readings are quantised against.

        Args:
            ranges: Per ``"direction/quantity"`` key, ``(lo, hi)`` in m or N.
            replace: Drop every range not given here.

        Raises:
            ParameterError: A bad key, or ``lo > hi``.
        """
        new = {} if replace else dict(self._ranges)
        for key, (lo, hi) in ranges.items():
            parse_key(key)
            if not float(lo) <= float(hi):
                raise ParameterError("range", f"{key}: lo {lo} > hi {hi}")
            new[key] = (float(lo), float(hi))
        self._ranges = new
        slots = []
        for key, (lo, hi) in new.items():
            direction, quantity = parse_key(key)
            slots.append((key, AXIS[direction], quantity == "force", lo, hi))
        self._slots = tuple(slots)

    def tare(self, ticks: int, wait: Callable[[], None]) -> Tare:
        """Estimate bias and noise at rest; later readings have the bias removed.

        Args:
            ticks: Readings to take (one per control period).
            wait: Lets one control period pass (the robot holding still), e.g.
                the library's ``advance``.

        Returns:
            The estimate (also kept as :attr:`tare_result`).

        Raises:
            ParameterError: ``ticks`` < 5.
            SensorFault: Fewer than 5 readings came (all dropouts).
        """
        if ticks < 5:
            raise ParameterError("tare_ticks", f"must be >= 5, got {ticks}")
        lib = self._lib
        rows: list[NDArray[np.float64]] = []
        for _ in range(ticks):
            X_BTool = lib.read_tool_pose()
            raw = lib.read_wrench()
            if raw is not None and np.all(np.isfinite(raw)):
                rows.append(np.asarray(raw, dtype=float) - self.gravity_wrench_S(X_BTool))
            wait()
        if len(rows) < 5:
            raise SensorFault(f"taring got {len(rows)} readings in {ticks} ticks")
        data = np.array(rows)
        bias = median_rows(data)
        mad = median_rows(np.abs(data[:, :3] - bias[:3]))
        result = Tare(bias, float(np.max(mad) * _MAD_TO_SIGMA), len(rows))
        self._bias = bias.tolist()
        self.tare_result = result
        return result

    def gravity_wrench_S(self, X_BTool: NDArray[np.float64]) -> NDArray[np.float64]:
        """The tool's weight as a wrench at the sensor, in S's axes (N, N m)."""
        lib = self._lib
        X_BS = X_BTool @ lib.X_ToolS
        R_SB = X_BS[:3, :3].T
        f_S = lib.tool_mass_kg * (R_SB @ lib.gravity_B)
        return np.concatenate([f_S, cross3(self._p_SCom_S, f_S)])

    def _wrench_T(self, w_S: list[float], b: Sequence[float], t: Sequence[float]) -> list[float]:
        """A raw wrench (about S, S's axes) less the tool's weight, about the tool origin in T's axes.

        The same as :meth:`gravity_wrench_S`, :func:`~crs_py.frames.rotate_wrench`
        and :func:`~crs_py.frames.shift_wrench` in turn, in plain floats.

        Args:
            w_S: The raw wrench less the bias, N and N m.
            b: ``X_BTool``'s top three rows, 12 floats row by row.
            t: ``X_TTool``'s, the same way.
        """
        # R_BS and R_TS: the rotations of S (the tool's, times the fixed R_ToolS).
        if self._S_aligned:
            bs, ts = b, t
        else:
            bs, ts = self._times_R_ToolS(b), self._times_R_ToolS(t)
        gx, gy, gz = self._mg_B
        # The weight in S: R_SB (m g_B), and its moment about S.
        fx = bs[0] * gx + bs[4] * gy + bs[8] * gz
        fy = bs[1] * gx + bs[5] * gy + bs[9] * gz
        fz = bs[2] * gx + bs[6] * gy + bs[10] * gz
        cx, cy, cz = self._p_SCom
        fx, fy, fz, ux, uy, uz = (w_S[0] - fx, w_S[1] - fy, w_S[2] - fz, w_S[3] - (cy * fz - cz * fy),
                                  w_S[4] - (cz * fx - cx * fz), w_S[5] - (cx * fy - cy * fx))
        # Into T's axes.
        Fx = ts[0] * fx + ts[1] * fy + ts[2] * fz
        Fy = ts[4] * fx + ts[5] * fy + ts[6] * fz
        Fz = ts[8] * fx + ts[9] * fy + ts[10] * fz
        Tx = ts[0] * ux + ts[1] * uy + ts[2] * uz
        Ty = ts[4] * ux + ts[5] * uy + ts[6] * uz
        Tz = ts[8] * ux + ts[9] * uy + ts[10] * uz
        # About the tool origin: tau_Tool = tau_S - p_STool x f, p_STool = -R_TTool p_ToolS.
        sx, sy, sz = self._p_ToolS
        px = -(t[0] * sx + t[1] * sy + t[2] * sz)
        py = -(t[4] * sx + t[5] * sy + t[6] * sz)
        pz = -(t[8] * sx + t[9] * sy + t[10] * sz)
        return [Fx, Fy, Fz, Tx - (py * Fz - pz * Fy), Ty - (pz * Fx - px * Fz), Tz - (px * Fy - py * Fx)]

    def _times_R_ToolS(self, rows: Sequence[float]) -> list[float]:
        """A pose's 12 rows times ``X_ToolS`` (S's axes when they are not the tool's)."""
        return rows_of_pose(pose_of_rows(rows) @ self._X_ToolS)

    def read(self) -> SensorReading:
        """Read pose and wrench, compensate, transform to T and quantise.

        Returns:
            The reading; ``valid`` is False on a dropout tick.

        Raises:
            SensorFault: More than ``max_dropout_ticks`` consecutive dropouts,
                or a non-finite reading.
        """
        lib = self._lib
        rows_B, raw = lib.read_tick()
        if not all(map(math.isfinite, rows_B)):
            raise SensorFault("tool pose reading is not finite")
        rows_T = self._frames.update_rows(rows_B)
        p_list = [rows_T[3], rows_T[7], rows_T[11]]
        valid = raw is not None
        if raw is None:
            self._dropouts += 1
            if self._dropouts > self._max_dropouts:
                raise SensorFault(
                    f"force/torque sensor gave no reading for {self._dropouts} ticks"
                    f" (max_dropout_ticks={self._max_dropouts})"
                )
            F_list = self._last_F
        else:
            if not all(map(math.isfinite, raw)):
                raise SensorFault("wrench reading is not finite")
            self._dropouts = 0
            F_list = self._wrench_T([a - b for a, b in zip(raw, self._bias)], rows_B, rows_T)
            self._last_F = F_list
        F_T = np.array(F_list)
        qual: dict[str, str] = {}
        for key, i, is_force, lo, hi in self._slots:
            if is_force and not valid:
                qual[key] = self._last_q.get(key, quantise(F_list[i], lo, hi))
                continue
            qual[key] = quantise(F_list[i] if is_force else p_list[i], lo, hi)
        if valid:
            self._last_q = dict(qual)
        return SensorReading(lib.time_s, np.array(p_list), F_T, valid, qual, tuple(F_list))
