"""The batch stepper: N vehicles at once (numpy, ROS-free), beside the scalar
:class:`.dynamics.QuadSim`.

:class:`BatchQuadSim` is ``QuadSim.step`` with one RK4 substep for N
vehicles: the same rotor clamping, exact motor lag, sticky ground contact
and RK4 of the same equations (:func:`derivatives_batch` is
:func:`.dynamics.derivatives` row by row). N = 1 equals ``QuadSim`` to
rounding (the order of a few float operations and numpy's exp).

The vehicles share one :class:`~quad_sim.vehicle.QuadParams` except for a
per-vehicle mass and thrust coefficient scale (``mass_scale``,
``thrust_scale``). They enter the equations as b/m (thrust) and 1/m (drag):
the thrust is exact by scaling the squared rotor speeds with
(b_i/m_i)/(b/m), the drag by adding (m/m_i - 1) times the nominal drag.
Scaling the squared speeds also scales the rotor *torques*; they are exactly
zero while all four rotors get the same command (altitude control). When they
can be nonzero (a per-rotor command, shape (n, 4), or a rotor thrust fault
:meth:`BatchQuadSim.set_rotor_thrust_scale`, as ``QuadSim``'s) the torque rows
are recomputed with the vehicle's own b_i and k (not divided by m_i), so each
vehicle is then ``QuadSim`` with b_i, m_i and the fault, to rounding.
:meth:`BatchQuadSim.reset` takes the same attitude as ``QuadSim.reset`` and
``specific_force_flu_m_s2`` is the accelerometer reading of every vehicle.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from quad_sim.vehicle import QuadParams, vehicle_constants

__all__ = ["BatchQuadSim", "derivatives_batch"]

_ENU_TO_CORE = np.array([1.0, -1.0, -1.0])  # the rotation by pi about x (see frames)
_ENU_TO_CORE_T = _ENU_TO_CORE[:, None]
# State rows that stay exactly zero in vertical flight (level, no lateral or
# angular motion): roll, pitch, vx, vy, p, q, r. Position x, y and yaw may be anything.
_LEVEL_ROWS = np.array([3, 4, 6, 7, 9, 10, 11])


def derivatives_batch(states, rotor_speeds_sq, wind_core, params: QuadParams):
    """Vectorised :func:`derivatives` for N vehicles (numpy; free flight).

    Parameters
    ----------
    states : array_like, shape (N, 12)
        Core-frame states.
    rotor_speeds_sq : array_like, shape (N, 4) or (4,)
        Squared rotor speeds [(rad/s)^2].
    wind_core : array_like, shape (N, 3) or (3,)
        Wind in the core world frame [m/s].
    params : QuadParams
        Shared by all vehicles.

    Returns
    -------
    ndarray, shape (N, 12)
        State derivatives. Same equations as :func:`.dynamics.derivatives` (no ground
        contact, no clamping, no motor lag: a batch simulator would add them).
    """
    s = np.atleast_2d(np.asarray(states, dtype=float))
    u = np.broadcast_to(np.asarray(rotor_speeds_sq, dtype=float), (s.shape[0], 4))
    w = np.broadcast_to(np.asarray(wind_core, dtype=float), (s.shape[0], 3))
    if s.shape[1] != 12:
        raise ValueError(f"states must have shape (N, 12), got {s.shape}")
    return _Equations(vehicle_constants(params)).derivatives(s, u, w)[0]


# Rows 9..11 of the derivatives subtract gyro * (q r, p r, p q): state columns of the factors.
_GYRO_A, _GYRO_B = np.array([10, 9, 9]), np.array([11, 11, 10])


class _Equations:
    """The equations of :func:`derivatives_batch` with the vehicle's constants
    taken apart once (the stepper calls them four times per step). Every
    expression is the scalar model's, in its order of operations."""

    def __init__(self, c) -> None:
        self.c = c
        self.g, self.b_m = c.gravity_m_s2, c.thrust_per_mass
        self.kvec = np.array([c.drag_xy_per_m, c.drag_xy_per_m, c.drag_z_per_m])
        self.gyro = np.array([c.gyro_x, c.gyro_y, c.gyro_z])
        self.kvec_t, self.gyro_t = self.kvec[:, None], self.gyro[:, None]

    def rotor_terms(self, u1, u2, u3, u4):
        """The parts of the derivatives that depend on the squared rotor speeds
        only: b/m (u1 + u2 + u3 + u4), shape (N,), and the torque terms of rows
        9..11, shape (N, 3)."""
        c = self.c
        a_t = self.b_m * (u1 + u2 + u3 + u4)
        tq = np.empty((a_t.shape[0], 3))
        np.multiply(c.roll_per_speed_sq, u4 - u2, out=tq[:, 0])
        np.multiply(c.pitch_per_speed_sq, u1 - u3, out=tq[:, 1])
        np.multiply(c.yaw_per_speed_sq, u1 - u2 + u3 - u4, out=tq[:, 2])
        return a_t, tq

    def uniform_rotor_terms(self, u):
        """:meth:`rotor_terms` with the same squared speed ``u`` (N,) on all four
        rotors (u4 - u2 and u1 - u3 are one difference), the torque terms
        transposed: shape (3, N), for :meth:`derivatives_t`."""
        c = self.c
        a_t = self.b_m * (u + u + u + u)
        d0 = u - u
        tq = np.empty((3, a_t.shape[0]))
        np.multiply(c.roll_per_speed_sq, d0, out=tq[0])
        np.multiply(c.pitch_per_speed_sq, d0, out=tq[1])
        np.multiply(c.yaw_per_speed_sq, d0 + u - u, out=tq[2])
        return a_t, tq

    def derivatives_t(self, s, w, terms):
        """:meth:`derivatives` transposed: states ``s`` (12, N), one row per
        state component (each row contiguous: numpy's fastest loops, no (N, 3)
        strided blocks), wind ``w`` (3, N), ``terms`` of
        :meth:`uniform_rotor_terms`; returns (derivatives (12, N), drag (3, N))."""
        a_t, tq = terms
        ang = s[3:6]
        sn, cs = np.sin(ang), np.cos(ang)
        sph, sth, sps = sn[0], sn[1], sn[2]
        cph, cth, cps = cs[0], cs[1], cs[2]
        p, q, r = s[9], s[10], s[11]
        v = s[6:9]
        rel = w - v
        drag = rel * np.abs(rel) * self.kvec_t
        t = q * sph + r * cph
        out = np.empty(s.shape)
        out[0:3] = v
        np.add(p, t * sth / cth, out=out[3])
        np.subtract(q * cph, r * sph, out=out[4])
        np.divide(t, cth, out=out[5])
        c_s = cph * sth
        np.subtract(drag[0], a_t * (c_s * cps + sph * sps), out=out[6])
        np.subtract(drag[1], a_t * (c_s * sps - sph * cps), out=out[7])
        np.subtract(drag[2] + self.g, a_t * cph * cth, out=out[8])
        np.subtract(tq, self.gyro_t * s[_GYRO_A] * s[_GYRO_B], out=out[9:12])
        return out, drag

    def derivatives(self, s, u, w, terms=None):
        """(derivatives (N, 12), drag (N, 3)) for states ``s`` (N, 12), squared
        rotor speeds ``u`` (N, 4) (or None with ``terms`` from :meth:`rotor_terms`)
        and wind ``w`` (N, 3)."""
        a_t, tq = self.rotor_terms(u[:, 0], u[:, 1], u[:, 2], u[:, 3]) if terms is None else terms
        ang = s[:, 3:6]
        sn, cs = np.sin(ang), np.cos(ang)
        sph, sth, sps = sn[:, 0], sn[:, 1], sn[:, 2]
        cph, cth, cps = cs[:, 0], cs[:, 1], cs[:, 2]
        p, q, r = s[:, 9], s[:, 10], s[:, 11]
        v = s[:, 6:9]
        rel = w - v
        drag = rel * np.abs(rel) * self.kvec
        t = q * sph + r * cph
        out = np.empty(s.shape)
        out[:, 0:3] = v
        np.add(p, t * sth / cth, out=out[:, 3])
        np.subtract(q * cph, r * sph, out=out[:, 4])
        np.divide(t, cth, out=out[:, 5])
        c_s = cph * sth
        np.subtract(drag[:, 0], a_t * (c_s * cps + sph * sps), out=out[:, 6])
        np.subtract(drag[:, 1], a_t * (c_s * sps - sph * cps), out=out[:, 7])
        np.subtract(drag[:, 2] + self.g, a_t * cph * cth, out=out[:, 8])
        np.subtract(tq, self.gyro * s[:, _GYRO_A] * s[:, _GYRO_B], out=out[:, 9:12])
        return out, drag


class BatchQuadSim:
    """N quadrotors stepped together; see the module doc.

    Args:
        params: the nominal vehicle, shared by all.
        n: number of vehicles.
        mass_scale, thrust_scale: per-vehicle m_i / m and b_i / b, shape (n,)
            (default 1: the nominal vehicle).
    """

    def __init__(self, params: QuadParams, n: int, mass_scale: Optional[np.ndarray] = None,
                 thrust_scale: Optional[np.ndarray] = None) -> None:
        self.params = params
        self.n = int(n)
        mass = np.ones(self.n) if mass_scale is None else np.broadcast_to(
            np.asarray(mass_scale, dtype=float), (self.n,))
        thrust = np.ones(self.n) if thrust_scale is None else np.broadcast_to(
            np.asarray(thrust_scale, dtype=float), (self.n,))
        c = vehicle_constants(params)
        self._kxyz = np.array([c.drag_xy_per_m, c.drag_xy_per_m, c.drag_z_per_m])
        self._u_scale = (thrust / mass)[:, None]     # exact: (b_i/m_i) / (b/m) as b_i = b*s
        self._drag_fix = (1.0 / mass - 1.0)[:, None]
        self._drag_fix_t = self._drag_fix[:, 0]      # the same, for (3, n) drag rows
        self._exact = bool(np.all(self._u_scale == 1.0) and np.all(self._drag_fix == 0.0))
        self._u_scale1 = self._u_scale[:, 0]         # the same, shape (n,)
        self._thrust = thrust[:, None]               # b_i / b
        self._rotor: Optional[np.ndarray] = None     # rotor thrust scale (n, 4); None = all 1
        self._c = c
        self._eq = _Equations(c)
        self.w_min_rad_s = float(params.min_rotor_speed_rad_s)
        self.w_max_rad_s = float(params.max_rotor_speed_rad_s)
        self._tau = float(params.motor_time_constant_s)
        self._ground = bool(params.ground_contact)
        self._lag_h: Optional[float] = None
        self._lag_a = self._lag_ah = 0.0
        self.reset()

    def reset(self, position_enu_m: Sequence[float] = (0.0, 0.0, 0.0), yaw_enu_rad: float = 0.0,
              roll_rad: float = 0.0, pitch_rad: float = 0.0) -> None:
        """All vehicles at rest at ``position_enu_m`` [m] with the REP 103 attitude
        (level by default), rotors at the minimum speed, as ``QuadSim.reset``
        (resting if on the ground; the rotor thrust scale is kept)."""
        x0, y0, z0 = position_enu_m
        for col, angle in ((3, roll_rad), (4, -pitch_rad), (5, -yaw_enu_rad)):
            if not math.isfinite(angle) or (col == 4 and not abs(angle) < 0.5 * math.pi):
                raise ValueError(f"reset: roll, pitch, yaw = {roll_rad!r}, {pitch_rad!r}, "
                                 f"{yaw_enu_rad!r}: expected finite angles, |pitch| < pi/2")
        s = np.zeros((12, self.n))                   # core frame, see dynamics (transposed)
        s[0], s[1], s[2] = x0, -y0, -z0
        for col, angle in ((3, roll_rad), (4, -pitch_rad), (5, -yaw_enu_rad)):
            if angle != 0.0:                         # a level start keeps +0.0 as before
                s[col] = angle
        self._set_state_t(s)
        self.on_ground = np.full(self.n, self._ground and -z0 >= 0.0)
        # The rotor speeds: while all four rotors of every vehicle turn alike
        # (commands of shape (n,), no rotor fault) one speed per vehicle,
        # ``_w_vec`` (n,), with the rotor terms of its squares (``_w_terms``, for
        # the next step's first stage); else ``_w4`` (n, 4).
        self._w_vec: Optional[np.ndarray] = np.full(self.n, self.w_min_rad_s)
        self._w4: Optional[np.ndarray] = None
        self._w_terms: Optional[tuple] = None
        self._last_wind = np.zeros(3)                # core world; for the accelerometer

    def set_rotor_thrust_scale(self, scale) -> None:
        """The plant fault of ``QuadSim.set_rotor_thrust_scale`` for every vehicle:
        shape (4,) (all alike) or (n, 4); each 0 < s <= 2. Raises ValueError."""
        r = np.array(np.broadcast_to(np.asarray(scale, dtype=float), (self.n, 4)))
        if not np.all(np.isfinite(r) & (r > 0.0) & (r <= 2.0)):
            raise ValueError(f"rotor_thrust_scale: expected 0 < s <= 2, got {np.asarray(scale)!r}")
        self._rotor = None if np.all(r == 1.0) else r

    @property
    def state(self) -> np.ndarray:
        """Core-frame states, shape (n, 12) (see dynamics). Kept transposed,
        (12, n), for the stepper: this is a read-only view of that array (set
        it, do not change it in place)."""
        v = self._s.T
        v.flags.writeable = False
        return v

    @state.setter
    def state(self, value) -> None:
        self._set_state_t(np.array(np.asarray(value, dtype=float).T, order="C"))

    def _set_state_t(self, s: np.ndarray) -> None:
        """Store the transposed state ``s`` (12, n) and whether every vehicle is
        level and still (see :meth:`_step_vertical`)."""
        self._s = s
        self._level = not np.count_nonzero(s[_LEVEL_ROWS])

    @property
    def rotor_speeds_rad_s(self) -> np.ndarray:
        """Actual rotor speeds [rad/s], shape (n, 4) (a new array while all
        rotors turn alike: set it, do not change it in place)."""
        if self._w4 is not None:
            return self._w4
        assert self._w_vec is not None
        return np.repeat(self._w_vec[:, None], 4, axis=1)

    @rotor_speeds_rad_s.setter
    def rotor_speeds_rad_s(self, value) -> None:
        self._w4 = value
        self._w_vec = self._w_terms = None

    @property
    def altitude_m(self) -> np.ndarray:
        """Height above the ground plane (ENU z) of each vehicle [m], shape (n,)."""
        return -self._s[2]

    def _deriv(self, s, u, wind, torques=False):
        """Derivatives; ``torques``: rotor torques can be nonzero (recompute them exactly)."""
        rotor = self._rotor
        if self._exact and rotor is None:
            return self._eq.derivatives(s, u, wind)[0]
        us = u * self._u_scale if rotor is None else u * (self._u_scale * rotor)
        out, drag = self._eq.derivatives(s, us, wind)
        if not self._exact:
            out[:, 6:9] += self._drag_fix * drag
            if torques or rotor is not None:   # b_i and k per rotor, not divided by m_i
                c = self._c
                ub = u * self._thrust if rotor is None else u * (self._thrust * rotor)
                uk = u if rotor is None else u * rotor
                p, q, r = s[:, 9], s[:, 10], s[:, 11]
                out[:, 9] = c.roll_per_speed_sq * (ub[:, 3] - ub[:, 1]) - c.gyro_x * q * r
                out[:, 10] = c.pitch_per_speed_sq * (ub[:, 0] - ub[:, 2]) - c.gyro_y * p * r
                out[:, 11] = (c.yaw_per_speed_sq * (uk[:, 0] - uk[:, 1] + uk[:, 2] - uk[:, 3])
                              - c.gyro_z * p * q)
        return out

    @property
    def specific_force_flu_m_s2(self) -> np.ndarray:
        """The accelerometer reading of each vehicle, FLU body [m/s^2], shape (n, 3),
        as ``QuadSim.specific_force_flu_m_s2`` (from the derivatives at the current
        state, the actual rotor speeds and the last wind; resting on the ground,
        the net vertical force not upward, (0, 0, g) of the world in the body)."""
        s = self.state
        g = self._c.gravity_m_s2
        w = self.rotor_speeds_rad_s
        d = self._deriv(s, w * w, np.broadcast_to(self._last_wind, (self.n, 3)), torques=True)
        f = d[:, 6:9] - np.array([0.0, 0.0, g])          # core world (z down)
        f[self.on_ground & (d[:, 8] >= 0.0)] = (0.0, 0.0, -g)   # resting; else lifting off
        sph, cph, sth, cth, sps, cps = (np.sin(s[:, 3]), np.cos(s[:, 3]), np.sin(s[:, 4]),
                                        np.cos(s[:, 4]), np.sin(s[:, 5]), np.cos(s[:, 5]))
        # rows of R^T, R = R_z(psi) R_y(theta) R_x(phi) (body FRD -> core world)
        bx = cth * cps * f[:, 0] + cth * sps * f[:, 1] - sth * f[:, 2]
        by = ((sph * sth * cps - cph * sps) * f[:, 0] + (sph * sth * sps + cph * cps) * f[:, 1]
              + sph * cth * f[:, 2])
        bz = ((cph * sth * cps + sph * sps) * f[:, 0] + (cph * sth * sps - sph * cps) * f[:, 1]
              + cph * cth * f[:, 2])
        return np.stack([bx, -by, -bz], axis=1)            # FRD -> FLU

    def step(self, rotor_cmd_rad_s: np.ndarray, wind_enu_m_s: np.ndarray, dt_s: float) -> None:
        """Advance every vehicle by ``dt_s`` [s] (one RK4 substep).

        ``rotor_cmd_rad_s``: shape (n,) (the same speed on all four rotors)
        or (n, 4) [rad/s], clamped to the rotor limits; ``wind_enu_m_s``:
        shape (n, 3) [m/s], ENU; both held over the step.
        """
        h = float(dt_s)
        w = np.asarray(rotor_cmd_rad_s, dtype=float)
        if w.ndim == 1 and self._rotor is None and self._w_vec is not None:
            self._step_uniform(w, wind_enu_m_s, h)
            return
        if self._w4 is None:                         # from one speed per vehicle to (n, 4)
            self._w4 = self.rotor_speeds_rad_s
            self._w_vec = self._w_terms = None
        wc = self._clamp(w)
        per_rotor = wc.ndim == 2
        if not per_rotor:
            wc = wc[:, None] * np.ones((1, 4))
        wind = np.asarray(wind_enu_m_s, dtype=float) * _ENU_TO_CORE
        if self._tau > 0.0:
            if h != self._lag_h:
                self._lag_h = h
                self._lag_a, self._lag_ah = math.exp(-h / self._tau), math.exp(-0.5 * h / self._tau)
            w_act = self._w4
            wm = wc + (w_act - wc) * self._lag_ah
            w1 = wc + (w_act - wc) * self._lag_a
            u0, um, u1 = w_act * w_act, wm * wm, w1 * w1
        else:
            w1 = wc
            u0 = um = u1 = wc * wc
        s = self.state
        h2, h6 = 0.5 * h, h / 6.0
        k1 = self._deriv(s, u0, wind, per_rotor)
        resting = self.on_ground & (k1[:, 8] >= 0.0)     # net force not upward: stays put
        k2 = self._deriv(s + h2 * k1, um, wind, per_rotor)
        k3 = self._deriv(s + h2 * k2, um, wind, per_rotor)
        k4 = self._deriv(s + h * k3, u1, wind, per_rotor)
        new = s + h6 * (k1 + 2.0 * (k2 + k3) + k4)
        if self._ground:
            down = ~resting & (new[:, 2] >= 0.0)
            new[down, 2] = 0.0
            new[down, 6:] = 0.0
            self.on_ground = np.where(resting, self.on_ground, down)
        self.state = np.where(resting[:, None], s, new)
        self._w4 = w1
        self._last_wind = wind

    def _rotor_terms(self, u):
        """The rotor terms (:meth:`_Equations.uniform_rotor_terms`) of the squared
        speeds ``u`` (n,), scaled by b_i/m_i as :meth:`_deriv` scales them."""
        return self._eq.uniform_rotor_terms(u if self._exact else u * self._u_scale1)

    def _step_uniform(self, w, wind_enu_m_s, h: float) -> None:
        """:meth:`step` while the four rotors of each vehicle get one command (n,)
        and turn alike, no rotor fault: the same operations on one speed per
        vehicle instead of four equal ones, the rotor terms of each squared speed
        computed once (the first stage's are the last step's fourth's)."""
        wc = self._clamp(w)
        wind_t = np.multiply(np.asarray(wind_enu_m_s, dtype=float).T, _ENU_TO_CORE_T,
                             out=np.empty((3, self.n)))
        vertical = self._level and not np.count_nonzero(wind_t[0:2])
        if self._tau > 0.0:
            if h != self._lag_h:
                self._lag_h = h
                self._lag_a, self._lag_ah = math.exp(-h / self._tau), math.exp(-0.5 * h / self._tau)
            w_act = self._w_vec
            assert w_act is not None                 # (step calls this only then)
            dw = w_act - wc
            wm = wc + dw * self._lag_ah
            w1 = wc + dw * self._lag_a
        else:
            wm = w1 = wc
        if vertical:
            self._step_vertical(wc, wm, w1, wind_t, h)
            return
        t0 = self._w_terms
        if wm is wc:                                 # no motor lag: one speed for all stages
            t0 = tm = t1 = self._rotor_terms(wc * wc)
        else:
            if t0 is None or t0[1] is None:          # (none kept, or only the thrust term)
                w0 = self._w_vec
                assert w0 is not None
                t0 = self._rotor_terms(w0 * w0)
            tm, t1 = self._rotor_terms(wm * wm), self._rotor_terms(w1 * w1)
        s = self._s
        h2, h6 = 0.5 * h, h / 6.0
        deriv, exact, fix = self._eq.derivatives_t, self._exact, self._drag_fix_t
        k1, drag = deriv(s, wind_t, t0)
        if not exact:
            k1[6:9] += fix * drag
        resting = self._resting(k1[8])
        k2, drag = deriv(s + h2 * k1, wind_t, tm)
        if not exact:
            k2[6:9] += fix * drag
        k3, drag = deriv(s + h2 * k2, wind_t, tm)
        if not exact:
            k3[6:9] += fix * drag
        k4, drag = deriv(s + h * k3, wind_t, t1)
        if not exact:
            k4[6:9] += fix * drag
        new = s + h6 * (k1 + 2.0 * (k2 + k3) + k4)
        self._set_state_t(self._contact(s, new, resting))
        self._w_vec, self._w_terms = w1, t1
        self._last_wind = wind_t.T

    def _clamp(self, w):
        """Rotor commands clamped to the rotor limits [rad/s]. By maximum/minimum:
        the same bits as the comparisons (NaN stays NaN) unless a limit is 0
        (then which of -0.0 and +0.0 comes back would differ)."""
        lo, hi = self.w_min_rad_s, self.w_max_rad_s
        if lo != 0.0 and hi != 0.0:
            return np.minimum(np.maximum(w, lo), hi)
        return np.where(w < lo, lo, np.where(w > hi, hi, w))

    def _resting(self, dvz):
        """Which vehicles on the ground stay put (their net force, vertical
        acceleration ``dvz`` of the first stage (core z down), not upward), or
        None when none rests (count_nonzero is numpy's cheapest "any")."""
        og = self.on_ground
        if not np.count_nonzero(og):
            return None
        resting = og & (dvz >= 0.0)
        return resting if np.count_nonzero(resting) else None

    def _contact(self, s, new, resting):
        """The transposed state after the step: ``new`` (12, n) from the RK4 with
        the vehicles that reached the ground plane stopped on it (updating
        ``on_ground``), and the resting ones kept at ``s``."""
        if self._ground:
            down = new[2] >= 0.0
            if resting is not None:
                down &= ~resting
            if np.count_nonzero(down):
                new[2, down] = 0.0
                new[6:, down] = 0.0
            self.on_ground = down if resting is None else np.where(resting, self.on_ground, down)
        return new if resting is None else np.where(resting, s, new)

    def _thrust_terms(self, u):
        """The thrust term of :meth:`_rotor_terms` alone, (b/m (u + u + u + u), None):
        in level flight with all rotors alike the torque terms are zero."""
        return self._eq.b_m * ((us := u if self._exact else u * self._u_scale1) + us + us + us), None

    def _step_vertical(self, wc, wm, w1, wind_t, h: float) -> None:
        """:meth:`_step_uniform` while every vehicle is level and still (roll,
        pitch, vx, vy, p, q, r exactly zero) and the wind has no horizontal part:
        sin and cos of the stage angles are then exactly 0 and 1, the torque and
        horizontal rows of the derivatives exactly zero, and the state stays level,
        so only altitude and vertical speed (rows 2 and 8) move. They get the
        same operations as in the full equations (row 8: (drag + g) - b/m sum u,
        a_t cos(phi) cos(theta) being a_t), so every bit of the state is the one
        :meth:`_step_uniform` gives (a level row set to -0.0 reads +0.0 after a
        step), at about a third of the numpy calls."""
        if wm is wc:                                 # no motor lag: one speed for all stages
            t1 = self._thrust_terms(wc * wc)
            a0 = am = a1 = t1[0]
        else:                                        # t0: the last step's t1 (None: not known)
            t0, w0 = self._w_terms, self._w_vec
            assert w0 is not None                    # (the uniform path keeps one speed)
            a0 = (t0 if t0 is not None else self._thrust_terms(w0 * w0))[0]
            am, t1 = self._thrust_terms(wm * wm)[0], self._thrust_terms(w1 * w1)
            a1 = t1[0]
        eq, fix = self._eq, None if self._exact else self._drag_fix_t
        wz, g, kz = wind_t[2], eq.g, eq.kvec[2]

        def accel(vz, a_t):
            rel = wz - vz
            drag = rel * np.abs(rel) * kz
            acc = (drag + g) - a_t
            return acc if fix is None else acc + fix * drag

        s = self._s
        h2, h6 = 0.5 * h, h / 6.0
        vz = s[8]
        a1v = accel(vz, a0)
        resting = self._resting(a1v)
        vz2 = vz + h2 * a1v
        a2v = accel(vz2, am)
        vz3 = vz + h2 * a2v
        a3v = accel(vz3, am)
        vz4 = vz + h * a3v
        a4v = accel(vz4, a1)
        new = s + 0.0                                # rows other than 2 and 8: s + (+-0)
        new[2] = s[2] + h6 * (vz + 2.0 * (vz2 + vz3) + vz4)
        new[8] = vz + h6 * (a1v + 2.0 * (a2v + a3v) + a4v)
        self._s = self._contact(s, new, resting)     # still level: no _set_state_t check
        self._w_vec, self._w_terms = w1, t1
        self._last_wind = wind_t.T
