"""Vertical-channel observer: altitude, climb rate and unmodelled acceleration.

Beyond the paper. The paper's controller differentiates the measured
altitude (:class:`.derivative.RateEstimator`) and holds the vehicle with a
fixed hover feed-forward ``sqrt(m g / (4 b))`` from the nominal parameters.
Both break on a real vehicle: the differentiated rate amplifies altitude
noise (5 mm of noise through the 10 Hz filter is ~0.3 m/s of rate noise,
which near-bang-bang sets turn into rotor chatter), and with the mass 20 %
off the nominal feed-forward is 10 % off in rotor speed, an offset that no
PD (fuzzy or linear) removes.

:class:`AltitudeObserver` is an extended-state observer (the "ESO" of active
disturbance rejection control) of the vertical channel, ENU (up positive)::

    z'' = a(w, v) + d,   a(w, v) = 4 b w^2 / m - g - k v |v|

with the nominal b, m, g, all four rotors at the common speed w, and the
still-air vertical drag of the simulator's model, k = rho C_d A_z / (2 m)
(0.052 1/m with the defaults: 1.3 m/s^2 at a 5 m/s climb). Modelling the
drag keeps ``d`` near zero in nominal flight, so that a feed-forward from
``d`` corrects what differs from the configured vehicle (mass, thrust
coefficient, wind) and not the drag of every climb, which the sets already
account for (they are tuned on the model with drag).

States: altitude ``z`` [m], climb rate ``v`` [m/s], and ``d`` [m/s^2], all
the vertical acceleration the nominal model does not explain: a different
mass or thrust coefficient, wind, the ground's reaction.
Per accepted sample (interval ``dt`` from the sample stamps, irregular
allowed) it predicts with the rotor speed it was told was applied over the
interval (:meth:`applied`; the drag from the climb rate at the start of the
interval), then corrects with the measurement residual
``r = z_meas - z_pred``::

    z += alpha r,   v += beta r / dt,   d += 2 gamma r / dt^2
    theta = exp(-bandwidth dt),  alpha = 1 - theta^3,
    beta = 1.5 (1 - theta)^2 (1 + theta),  gamma = (1 - theta)^3 / 2

These are the gains that put all three poles of the estimation error at
``theta`` (a critically damped alpha-beta-gamma filter; ``test_observer.py``
checks the eigenvalues), so the error decays like ``exp(-bandwidth t)`` and
the discrete observer is stable for every ``dt > 0``.

:meth:`hover_speed_rad_s` is the rotor speed that holds the vehicle against
the estimated ``d``: ``sqrt((g - d) m / (4 b))``, clamped to the rotor
limits -- the feed-forward of ``FuzzyPDParams.disturbance_feedforward``.

Sample handling (as :class:`.derivative.RateEstimator`): the first accepted
sample sets ``z`` and zeroes ``v`` and ``d``; a non-finite sample or stamp,
or one whose update would not be finite, is rejected and the state held; a
repeated stamp is ignored; an out-of-order stamp is dropped; after a gap of
more than ``max_gap_s`` the observer starts again from the sample (``z`` set,
``v`` the difference quotient over the gap) but keeps ``d``.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from quad_sim.vehicle import QuadParams, vehicle_constants

__all__ = ["AltitudeObserver", "BatchObserver", "observer_gains", "vertical_model"]


def observer_gains(bandwidth_rad_s: float, dt_s):
    """(alpha, beta, gamma) of a triple pole at exp(-bandwidth dt) (module doc);
    ``dt_s`` a float or an array (the batch twin)."""
    th = (np.exp if isinstance(dt_s, np.ndarray) else math.exp)(-bandwidth_rad_s * dt_s)
    return 1.0 - th ** 3, 1.5 * (1.0 - th) ** 2 * (1.0 + th), 0.5 * (1.0 - th) ** 3


def vertical_model(quad: QuadParams) -> tuple[float, float, float]:
    """(g [m/s^2], 4 b / m [m/s^2 per (rad/s)^2], k = rho C_d A_z / (2 m) [1/m])
    of the observer's model, from the vehicle's constants (those the simulator uses)."""
    c = vehicle_constants(quad)
    return c.gravity_m_s2, 4.0 * c.thrust_per_mass, c.drag_z_per_m


class AltitudeObserver:
    """Extended-state observer of (altitude, climb rate, unmodelled acceleration)."""

    __slots__ = ("bandwidth_rad_s", "max_gap_s", "g", "thrust_per_w2", "drag_per_v2", "w_min",
                 "w_max",
                 "_t", "z", "v", "d", "_w", "rejected", "dropped", "repeated")

    def __init__(self, bandwidth_rad_s: float, quad: Optional[QuadParams] = None,
                 max_gap_s: float = 1.0) -> None:
        if not (isinstance(bandwidth_rad_s, (int, float)) and 0.0 < bandwidth_rad_s < math.inf):
            raise ValueError(f"observer bandwidth must be > 0 rad/s and finite, "
                             f"got {bandwidth_rad_s!r}")
        if not (isinstance(max_gap_s, (int, float)) and max_gap_s > 0.0):
            raise ValueError(f"max_gap_s must be > 0 s, got {max_gap_s!r}")
        quad = quad if quad is not None else QuadParams()
        self.bandwidth_rad_s = float(bandwidth_rad_s)
        self.max_gap_s = float(max_gap_s)
        # g [m/s^2], 4 b / m [m/s^2 per (rad/s)^2], vertical drag k [1/m]
        self.g, self.thrust_per_w2, self.drag_per_v2 = vertical_model(quad)
        self.w_min = quad.min_rotor_speed_rad_s                   # [rad/s]
        self.w_max = quad.max_rotor_speed_rad_s                   # [rad/s]
        self.reset()

    def reset(self) -> None:
        """Forget everything: no sample yet, rate and disturbance 0."""
        self._t: Optional[float] = None
        self.z = 0.0   # [m]
        self.v = 0.0   # [m/s]
        self.d = 0.0   # [m/s^2]
        self._w = math.sqrt(self.g / self.thrust_per_w2)  # applied rotor speed [rad/s]
        self.rejected = self.dropped = self.repeated = 0

    @property
    def initialized(self) -> bool:
        return self._t is not None

    def applied(self, rotor_speed_rad_s: float) -> None:
        """The common rotor speed [rad/s] applied from the last sample on
        (the controller's clamped command); ignored if not finite."""
        if math.isfinite(rotor_speed_rad_s):
            self._w = min(max(rotor_speed_rad_s, self.w_min), self.w_max)

    def update(self, t_s: float, z_m: float) -> tuple[float, float, float]:
        """Feed the altitude ``z_m`` [m] sampled at ``t_s`` [s]; returns
        (altitude [m], climb rate [m/s], unmodelled acceleration [m/s^2])."""
        if not (math.isfinite(t_s) and math.isfinite(z_m)):
            self.rejected += 1
            return self.z, self.v, self.d
        if self._t is None:
            self._t, self.z, self.v, self.d = t_s, z_m, 0.0, 0.0
            return self.z, self.v, self.d
        dt = t_s - self._t
        if dt == 0.0:
            self.repeated += 1
            return self.z, self.v, self.d
        if dt < 0.0:
            self.dropped += 1
            return self.z, self.v, self.d
        if dt > self.max_gap_s:
            z, v, d = z_m, (z_m - self.z) / dt, self.d
        else:
            acc = (self.thrust_per_w2 * self._w * self._w - self.g
                   - self.drag_per_v2 * self.v * abs(self.v) + self.d)
            zp = self.z + dt * (self.v + 0.5 * dt * acc)
            vp = self.v + dt * acc
            r = z_m - zp
            a, b, c = observer_gains(self.bandwidth_rad_s, dt)
            z, v, d = zp + a * r, vp + b * r / dt, self.d + 2.0 * c * r / (dt * dt)
        if not (math.isfinite(z) and math.isfinite(v) and math.isfinite(d)):
            self.rejected += 1  # overflow on absurd (finite) samples
            return self.z, self.v, self.d
        self._t, self.z, self.v, self.d = t_s, z, v, d
        return self.z, self.v, self.d

    def hover_speed_rad_s(self) -> float:
        """Rotor speed [rad/s] that holds the vehicle against the estimated
        disturbance, clamped to the rotor limits."""
        w2 = (self.g - self.d) / self.thrust_per_w2
        return min(max(math.sqrt(max(w2, 0.0)), self.w_min), self.w_max)


class BatchObserver:
    """Vectorised :class:`AltitudeObserver`, same model and gains.
    Finite samples only: a non-finite sample would stay in the state (the
    scalar rejects it; the batch loop never produces one)."""

    def __init__(self, n: int, bandwidth_rad_s: float, quad: QuadParams,
                 max_gap_s: float = 1.0) -> None:
        self.bandwidth_rad_s = float(bandwidth_rad_s)
        self.max_gap_s = max_gap_s
        # g [m/s^2], 4 b / m [m/s^2 per (rad/s)^2], vertical drag k [1/m]
        self.g, self.thrust_per_w2, self.drag_per_v2 = vertical_model(quad)
        self.w_min_rad_s, self.w_max_rad_s = quad.min_rotor_speed_rad_s, quad.max_rotor_speed_rad_s
        self.t = np.full(n, np.nan)                                   # last stamp [s]
        self.z, self.v, self.d = np.zeros(n), np.zeros(n), np.zeros(n)  # [m], [m/s], [m/s^2]
        self.w_rad_s = np.full(n, math.sqrt(self.g / self.thrust_per_w2))  # applied speed
        self._started = False   # every vehicle has had a sample (no first one left)

    def applied(self, w) -> None:
        self.w_rad_s = np.clip(w, self.w_min_rad_s, self.w_max_rad_s)

    def update(self, t, z):
        dt = t - self.t
        started = self._started
        if started:                                # no first sample left: first is all False
            new = dt > 0.0
        else:
            first = np.isnan(self.t)
            new = ~first & (dt > 0.0)
        dts = np.where(new, dt, 1.0)
        acc = (self.thrust_per_w2 * self.w_rad_s * self.w_rad_s - self.g
               - self.drag_per_v2 * self.v * np.abs(self.v) + self.d)
        zp = self.z + dts * (self.v + 0.5 * dts * acc)
        vp = self.v + dts * acc
        r = z - zp
        a, b, c = observer_gains(self.bandwidth_rad_s, dts)
        zn = zp + a * r
        vn = vp + b * r / dts
        dn = self.d + 2.0 * c * r / (dts * dts)
        gap = new & (dt > self.max_gap_s)
        if np.count_nonzero(gap):                  # (none: the three would copy zn, vn, dn)
            zn = np.where(gap, z, zn)
            vn = np.where(gap, (z - self.z) / dts, vn)
            dn = np.where(gap, self.d, dn)
        if started:
            self.z = np.where(new, zn, self.z)
        else:
            self.z = np.where(first, z, np.where(new, zn, self.z))
        self.v = np.where(new, vn, self.v)
        self.d = np.where(new, dn, self.d)
        self.t = np.where(new, t, self.t) if started else np.where(first | new, t, self.t)
        if not started:   # (an accepted t is a number)
            self._started = not np.count_nonzero(np.isnan(self.t))
        return self.z, self.v

    def hover_speed_rad_s(self):
        w2 = np.maximum((self.g - self.d) / self.thrust_per_w2, 0.0)
        return np.clip(np.sqrt(w2), self.w_min_rad_s, self.w_max_rad_s)
