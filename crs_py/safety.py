"""The predictive force guard: the hard force limit holds on the true contact force.

The Robot process asks the guard twice a tick (:class:`ForceGuard`):

1. :meth:`ForceGuard.screen` with the tick's sensor reading: is it a reading
   the guard believes? A force that changed from the last believed one by
   more than the noise band is held for confirmation (the Robot holds still
   that tick, the scheduler skips it): believed when the next reading agrees
   and the commanded motion can explain the change (``stiffness *
   displacement``), or after ``confirm_ticks`` agreeing readings when it
   cannot. A spike lasts one tick and is never believed.
2. :meth:`ForceGuard.govern` with the tool velocity the Robot wants to
   command: it *predicts* the contact force at the end of the next control
   period,

       F_pred = |F_ref| + z * sigma + k * growth(d)

   where ``F_ref`` is the last believed force, ``sigma`` the sensor noise (from
   the tare, :meth:`crs_py.sensor.Sensor.tare`), ``k`` the contact stiffness
   (the larger of a prior and the stiffness measured on the way into the
   contact) and ``d`` the commanded tool displacement from where the tool was
   when ``F_ref`` was measured (``lag_ticks`` control periods before its
   reading, covering the sensor's averaging window and the arm's tracking lag)
   to where it is commanded to be after this tick. In contact (``|F_ref|``
   above the contact threshold) ``growth`` counts the displacement into the
   contact normal and the whole sideways displacement; in free space the whole
   displacement (an obstacle may be anywhere).

   If ``F_pred`` stays at or below ``guard_fraction * force_limit_n`` the
   velocity is commanded as it is. Otherwise, in free space the velocity is
   scaled down until it does (a speed governor: the tool approaches any
   obstacle slowly enough that the first tick of contact stays under the
   limit); in contact the guard **stops** (:class:`~crs_py.errors.SafetyStop`
   ``force_limit``): the Robot backs off along the contact force and latches.
   Dropouts and refused readings leave ``F_ref`` where it was, so blind motion
   accumulates in ``d`` and is governed the same way.

Guarantee: the true contact force stays at or below ``force_limit_n`` as long
as the contact is no stiffer than ``k`` and the sensor noise no larger than
``sigma`` (z = 3 covers 99.7 % of readings per axis). The margin is
``(1 - guard_fraction) * force_limit_n`` (20 % by default) for what the model
leaves out: the peak of the physics steps within one period above the
period's average, the arm's dynamic overshoot and an edge contact stiffer than
the prior. ``benchmarks/faults.py`` measures the worst ratio of true peak to
limit over force limits, skills, spike and dropout rates.

Frames: every vector is in the task frame T, forces in N, positions in m.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crs_py.errors import ParameterError
from crs_py.scenario import NOISE_Z, STOP_FRACTION

Vec = NDArray[np.float64]

_SQRT3 = math.sqrt(3.0)


#: A 3-vector as plain floats (the guard's per-tick state and arithmetic).
V3 = tuple[float, float, float]

_ZERO3: V3 = (0.0, 0.0, 0.0)


def _v3(x: "Vec | V3 | list[float]") -> V3:
    """The first three components of a vector as plain floats."""
    return (float(x[0]), float(x[1]), float(x[2]))


def _len3(x: V3) -> float:
    """|x| of a plain 3-vector."""
    return math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])


def _dist3(a: V3, b: V3) -> float:
    """|a - b| of two plain 3-vectors."""
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@dataclass(frozen=True)
class GuardConfig:
    """The guard's parameters (SI).

    Attributes:
        guard_fraction: The predicted force may reach this fraction of the limit.
        stiffness_prior_n_m: Contact stiffness assumed before any is measured, N/m.
        stiffness_max_n_m: Largest stiffness a measurement may raise it to, N/m.
        impact_n_s_m: Peak force of an impact per unit approach speed, N/(m/s)
            (the arm stopped by an obstacle in one physics step; about
            1450 N s/m measured in the simulator at 2-20 mm/s, any physics rate).
        lag_ticks: Control periods between the commanded position and the one
            the tick's reading reflects (sensor averaging + arm lag).
        noise_z: Noise band in standard deviations.
        confirm_ticks: Refused readings in a row, agreeing with each other,
            after which the force is believed to have changed.
        jump_slack_n: Extra force change a reading may show beyond the
            predicted one and the noise band before it is refused, N.
        backoff_m: The least distance the Robot backs off on a stop, m.
        backoff_stiffness_n_m: The softest contact the back-off unloads, N/m.
    """

    guard_fraction: float = STOP_FRACTION
    stiffness_prior_n_m: float = 2.5e5
    stiffness_max_n_m: float = 1.0e6
    impact_n_s_m: float = 1500.0
    lag_ticks: int = 2
    noise_z: float = NOISE_Z
    confirm_ticks: int = 4
    jump_slack_n: float = 1.0
    backoff_m: float = 0.1e-3
    backoff_stiffness_n_m: float = 5.0e4


@dataclass
class GuardVerdict:
    """What :meth:`ForceGuard.govern` decided for one tick.

    Attributes:
        v_T: The velocity to command, m/s (the wanted one, or scaled down).
        predicted_n: The predicted contact force at the end of the tick, N.
        stop: Non-empty: stop now (why, for the SafetyStop message).
    """

    v_T: Vec
    predicted_n: float
    stop: str = ""


class ForceGuard:
    """Predicts the contact force a tick ahead and keeps it under the limit.

    Args:
        force_limit_n: The hard limit on the true contact force, N.
        dt_s: Control period, s.
        contact_force_n: Force magnitude above which the tool is in contact, N.
        config: The guard's parameters.

    Attributes:
        sigma_n: Sensor noise per force axis, N (set by the tare).
        stiffness_n_m: The stiffness used in the prediction, N/m.
        peak_predicted_n: The largest force predicted for a commanded tick, N.
    """

    def __init__(
        self,
        force_limit_n: float,
        dt_s: float,
        *,
        contact_force_n: float = 1.0,
        config: GuardConfig | None = None,
    ) -> None:
        cfg = config or GuardConfig()
        if not force_limit_n > 0.0:
            raise ParameterError("force_limit_n", f"must be > 0, got {force_limit_n}")
        if not 0.0 < cfg.guard_fraction <= 1.0:
            raise ParameterError("guard_fraction", f"must be in (0, 1], got {cfg.guard_fraction}")
        if cfg.lag_ticks < 0 or cfg.confirm_ticks < 1:
            raise ParameterError("lag_ticks", "lag_ticks must be >= 0 and confirm_ticks >= 1")
        self.config = cfg
        self.force_limit_n = float(force_limit_n)
        self.guard_n = cfg.guard_fraction * self.force_limit_n
        self.dt_s = float(dt_s)
        self.contact_force_n = float(contact_force_n)
        self.sigma_n = 0.0
        self.stiffness_n_m = cfg.stiffness_prior_n_m
        self.peak_predicted_n = 0.0
        # The per-tick state is plain floats (3-tuples): numpy costs 1-5 us an
        # operation on 3-vectors, the same arithmetic on floats 0.1-0.5 us.
        self._F_ref: V3 = _ZERO3
        self._f_ref = 0.0
        #: Commanded positions of the last ticks, newest last (before this tick's command).
        self._p_hist: deque[V3] = deque(maxlen=cfg.lag_ticks + 1)
        #: The commanded position the reference reading reflects.
        self._p_anchor: V3 | None = None
        self._refused: list[V3] = []
        self._contact_hist: deque[tuple[V3, V3]] = deque(maxlen=8)
        #: The force growth over the reference the last prediction allowed, N.
        self._growth_bound = 0.0
        #: The commanded position when the current contact was first seen.
        self._contact_anchor: V3 | None = None

    # ------------------------------------------------------------- noise, reset

    def set_noise(self, sigma_n: float, contact_force_n: float | None = None) -> None:
        """Set the noise per force axis (from the tare) and the contact threshold, N."""
        if not (math.isfinite(sigma_n) and sigma_n >= 0.0):
            raise ParameterError("sigma_n", f"must be finite and >= 0, got {sigma_n}")
        self.sigma_n = float(sigma_n)
        if contact_force_n is not None:
            self.contact_force_n = float(contact_force_n)

    @property
    def reference_force_T(self) -> Vec:
        """The last believed contact force in T, N (a copy)."""
        return np.array(self._F_ref)

    def backoff_direction(self, p_cmd_T: Vec) -> Vec:
        """Unit direction to back off along on a stop (zeros: hold where it is).

        Along the believed contact force (a believed force persisted, so it is
        a contact, not a spike); with none, back the way the tool came.
        """
        if self._f_ref > 0.0:
            f = self._f_ref
            return np.array([c / f for c in self._F_ref])
        anchor = self._history_anchor()
        if anchor is None:
            return np.zeros(3)
        p = _v3(p_cmd_T)
        came = (p[0] - anchor[0], p[1] - anchor[1], p[2] - anchor[2])
        moved = _len3(came)
        return np.array([-c / moved for c in came]) if moved > 1e-9 else np.zeros(3)

    def backoff_distance_m(self) -> float:
        """How far to back off on a stop, m: enough to unload the believed force
        through the softest contact (``backoff_stiffness_n_m``), at least ``backoff_m``, at most 1 mm."""
        cfg = self.config
        return float(min(1e-3, max(cfg.backoff_m, 1.2 * self._f_ref / cfg.backoff_stiffness_n_m)))

    @property
    def noise_band_n(self) -> float:
        """The force the noise may hide, N (``noise_z`` sigma per axis, as a magnitude)."""
        return self.config.noise_z * self.sigma_n * _SQRT3

    def _contact_level(self) -> float:
        """Force magnitude above which a believed reading is a contact, N."""
        return max(self.contact_force_n, self.noise_band_n)

    def reset(self) -> None:
        """Forget the reference reading and the commanded positions (after a stop is cleared).

        The back-off of the stop is not blind motion toward an obstacle: the
        next reading is the reference where the tool is then.
        """
        self._p_hist.clear()
        self._p_anchor = None
        self._contact_anchor = None
        self._f_ref = 0.0
        self._growth_bound = 0.0
        self._refused.clear()
        self._contact_hist.clear()

    # ------------------------------------------------------------- per tick

    def _history_anchor(self) -> V3 | None:
        """The commanded position ``lag_ticks`` ticks ago (the oldest kept), or None."""
        return self._p_hist[0] if self._p_hist else None

    def screen(self, F_T: Vec, valid: bool, p_cmd_T: Vec) -> bool:
        """Whether to believe this tick's force reading; updates the reference.

        Call exactly once per control tick, before :meth:`govern`.

        Args:
            F_T: The measured contact force in T, N (3 components).
            valid: False on a sensor dropout.
            p_cmd_T: The commanded tool position before this tick's command, m.

        Returns:
            True for a believed reading; False for a dropout or a refused one.
        """
        return self.screen3(_v3(F_T), valid, _v3(p_cmd_T))

    def screen3(self, F: V3, valid: bool, p: V3) -> bool:
        """:meth:`screen` with the force (N) and position (m) as plain 3-tuples of floats."""
        self._p_hist.append(p)
        return valid and self._believe(F, p)

    def _believe(self, F: V3, p: V3) -> bool:
        cfg = self.config
        if self._p_anchor is None:
            # The first tick (or after a reset): the tare found the tool in free
            # space, so the reference is zero force where the tool is now.
            self._F_ref = _ZERO3
            self._f_ref = 0.0
            self._p_anchor = p
        # A change within the noise is believed at once. A larger one the
        # commanded motion can explain (within what the last prediction allowed)
        # is believed when the next reading agrees (a spike lasts one tick); one
        # it cannot explain, after ``confirm_ticks`` agreeing readings.
        small = 2.0 * (cfg.noise_z * self.sigma_n * _SQRT3) + cfg.jump_slack_n
        jump = _dist3(F, self._F_ref)
        if jump <= small:
            if self._refused:
                self._refused.clear()
            self._accept(F)
            return True
        moved = _dist3(p, self._p_anchor)
        explained = jump <= max(self._growth_bound, self.stiffness_n_m * moved) + small
        if self._refused and _dist3(F, self._refused[-1]) > small:
            self._refused.clear()
        self._refused.append(F)
        if len(self._refused) >= (cfg.confirm_ticks - 1 if explained else cfg.confirm_ticks):
            self._refused.clear()
            self._accept(F)
            return True
        return False

    def _accept(self, F: V3) -> None:
        """Take F as the reference force, measured at the oldest kept command."""
        anchor = self._p_hist[0] if self._p_hist else None
        self._growth_bound = 0.0
        level = max(self.contact_force_n, self.config.noise_z * self.sigma_n * _SQRT3)
        was_touching = self._f_ref > level
        self._F_ref = F
        self._f_ref = _len3(F)
        self._p_anchor = anchor
        if self._f_ref <= level:
            self._contact_anchor = None
        elif not was_touching and self._p_hist:
            # The first reading in contact already shows the impact of the motion
            # committed before it: push is counted from where the tool is commanded now.
            self._contact_anchor = self._p_hist[-1]
        self._measure_stiffness(F, anchor)

    def _measure_stiffness(self, F: V3, p: V3 | None) -> None:
        """Raise the stiffness when the force climbed faster than assumed on the way in."""
        if p is None or self._f_ref <= self.contact_force_n:
            if self._contact_hist:
                self._contact_hist.clear()
            return
        self._contact_hist.append((p, F))
        if len(self._contact_hist) < self._contact_hist.maxlen:  # type: ignore[operator]
            return
        p0, F0 = self._contact_hist[0]
        f = self._f_ref
        into = -((p[0] - p0[0]) * F[0] + (p[1] - p0[1]) * F[1] + (p[2] - p0[2]) * F[2]) / f
        rise = f - _len3(F0)
        if into > 2e-5 and rise > 4.0 * self.noise_band_n + self.config.jump_slack_n:
            k = min(rise / into, self.config.stiffness_max_n_m)
            if k > self.stiffness_n_m:
                self.stiffness_n_m = k

    def govern(self, v_T: Vec, p_cmd_T: Vec) -> GuardVerdict:
        """The velocity to command this tick, slowed or refused to keep the force under the guard.

        Args:
            v_T: The velocity the Robot wants, m/s in T.
            p_cmd_T: The commanded position before this tick, m in T.
        """
        v, predicted, stop = self.govern3(_v3(v_T), _v3(p_cmd_T))
        return GuardVerdict(np.array(v), predicted, stop)

    def govern3(self, v: V3, p: V3) -> tuple[V3, float, str]:
        """:meth:`govern` on plain 3-tuples: the velocity (m/s), the predicted force (N), why it stops."""
        cfg = self.config
        k, b = self.stiffness_n_m, cfg.impact_n_s_m
        dt = self.dt_s
        vx, vy, vz = v
        px, py, pz = p
        ax, ay, az = self._p_anchor if self._p_anchor is not None else p
        cx, cy, cz = px - ax, py - ay, pz - az  # committed since the reference reading
        ux, uy, uz = vx * dt, vy * dt, vz * dt  # this tick's step
        band = cfg.noise_z * self.sigma_n * _SQRT3  # noise_band_n
        base = self._f_ref + band
        in_contact = self._f_ref > max(self.contact_force_n, band)
        if in_contact:
            f = self._f_ref
            nx, ny, nz = self._F_ref[0] / f, self._F_ref[1] / f, self._F_ref[2] / f  # away from the obstacle
            c_n = cx * nx + cy * ny + cz * nz
            u_n = ux * nx + uy * ny + uz * nz
            ctx, cty, ctz = cx - c_n * nx, cy - c_n * ny, cz - c_n * nz
            utx, uty, utz = ux - u_n * nx, uy - u_n * ny, uz - u_n * nz
            if self._contact_anchor is not None:
                qx, qy, qz = self._contact_anchor
                c_n = max(c_n, (px - qx) * nx + (py - qy) * ny + (pz - qz) * nz)
            # Into the touched obstacle: its stiffness over the displacement.
            # Speeding up into it adds an impact as well (the arm is stopped rigidly).
            push = k * max(0.0, -(c_n + u_n)) + b * max(0.0, -u_n / dt)
            held = k * max(0.0, -c_n)
            normal_ok = base + push <= self.guard_n or (u_n > 0.0 and base <= self.guard_n)
            if not normal_ok or (push > held and base + push > self.guard_n):
                sx, sy, sz = ctx + utx, cty + uty, ctz + utz
                predicted = base + push + k * math.sqrt(sx * sx + sy * sy + sz * sz)
                return (
                    _ZERO3, predicted,
                    f"predicted |F| {predicted:.1f} N > {self.guard_n:.1f} N "
                    f"({cfg.guard_fraction:g} x the {self.force_limit_n:g} N limit;"
                    f" measured {self._f_ref:.1f} N, stiffness {k:.3g} N/m)",
                )
            budget = self.guard_n - base - push
            w = u_n / dt
            vnx, vny, vnz = w * nx, w * ny, w * nz
            vtx, vty, vtz = vx - vnx, vy - vny, vz - vnz
        else:
            ctx, cty, ctz, utx, uty, utz = cx, cy, cz, ux, uy, uz
            vnx = vny = vnz = 0.0
            vtx, vty, vtz = vx, vy, vz
            budget = self.guard_n - base
        # Sideways (or anywhere, in free space) an obstacle may be met: its
        # stiffness over the blind and new displacement plus the impact of the
        # speed, k (|c_t| + s |u_t|) + b s |v_t| <= budget (triangle bound).
        ct = math.sqrt(ctx * ctx + cty * cty + ctz * ctz)
        ut = math.sqrt(utx * utx + uty * uty + utz * utz)
        vt = math.sqrt(vtx * vtx + vty * vty + vtz * vtz)
        # The impact coefficient was measured with the arm's lag in it: only
        # motion committed beyond the lag window (blind ticks) adds stiffness.
        ct = max(0.0, ct - cfg.lag_ticks * ut)
        need = k * ut + b * vt
        room = budget - k * ct
        s = 1.0 if need <= room else (max(0.0, room) / need if need > 0.0 else 0.0)
        s = min(1.0, s)
        predicted = self.guard_n - budget + k * ct + s * need
        if predicted > self.peak_predicted_n:
            self.peak_predicted_n = predicted
        self._growth_bound = predicted - base
        return (vnx + s * vtx, vny + s * vty, vnz + s * vtz), predicted, ""
