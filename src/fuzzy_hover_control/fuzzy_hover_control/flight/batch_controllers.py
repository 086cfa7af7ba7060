"""Vectorised twins of the altitude controllers (numpy, ROS-free): N vehicles'
controllers answered in one call, as the scalar :mod:`.controllers` answer one.

:class:`BatchFuzzyPD` (height defuzzification; per-vehicle sets allowed,
which the tuner uses to fly a whole population at once), :class:`BatchPD`,
:class:`BatchPID`; the rate estimate and the observer are the twins in
:mod:`.derivative` and :mod:`.observer`, the fuzzy parts
:class:`fuzzy_hover_control.fuzzy.batch.BatchHeightMamdani`.
"""

from __future__ import annotations

from typing import Optional, Sequence, Union

import numpy as np

from fuzzy_hover_control.flight.controllers import (AUTHORITY_SCALE_LIMITS, FuzzyPDParams, PDParams,
                                                    PIDParams, braking_authority, build_fuzzy_parts)
from fuzzy_hover_control.flight.derivative import BatchRate
from fuzzy_hover_control.flight.observer import BatchObserver
from fuzzy_hover_control.fuzzy.batch import BatchHeightMamdani, BatchHeightPair
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

__all__ = ["BatchController", "BatchFuzzyPD", "BatchPD", "BatchPID", "batch_controller",
           "per_vehicle"]


def per_vehicle(value, n: int, default: float) -> np.ndarray:
    """``value`` (None, a scalar or shape (n,)) as a float array of shape (n,)."""
    if value is None:
        return np.full(n, float(default))
    a = np.asarray(value, dtype=float)
    return np.broadcast_to(a, (n,)).copy()


class BatchController:
    """Hover feed-forward, clamping and the rate estimate, as ``_AltitudeController``."""

    def __init__(self, n: int, quad: Optional[QuadParams], rate_cutoff_hz: float,
                 hover_rad_s=None) -> None:
        self.n = n
        self.quad = quad if quad is not None else QuadParams()
        self.hover_rad_s = (np.full(n, hover_rotor_speed_rad_s(self.quad)) if hover_rad_s is None
                            else per_vehicle(hover_rad_s, n, 0.0))
        self.min_rad_s = float(self.quad.min_rotor_speed_rad_s)
        self.max_rad_s = float(self.quad.max_rotor_speed_rad_s)
        self.cutoff_hz = rate_cutoff_hz
        # the clamp by maximum/minimum equals the comparisons to the bit (NaN stays
        # NaN) unless a limit is zero (which of -0.0 and +0.0 is returned)
        self._clamp_minmax = self.min_rad_s != 0.0 and self.max_rad_s != 0.0
        self.reset()

    def reset(self) -> None:
        self.rate = BatchRate(self.n, self.cutoff_hz)

    def _estimate(self, t, z):
        return z, self.rate.update(t, z)

    def _parts(self, t, e, edot):
        raise NotImplementedError

    def _after(self, t, e, sat) -> None:
        pass

    def _sent(self, w) -> None:
        pass

    def update(self, t: np.ndarray, z: np.ndarray, setpoint: float):
        """Commands (N,) [rad/s] and saturation flags (N,) for samples (t, z)."""
        zu, rate = self._estimate(t, z)
        edot = -rate
        e = setpoint - zu
        up, ud, ui = self._parts(t, e, edot)
        raw = self.hover_rad_s + up + ud + ui
        if self._clamp_minmax:
            w = np.minimum(np.maximum(raw, self.min_rad_s), self.max_rad_s)
        else:
            w = np.where(raw < self.min_rad_s, self.min_rad_s,
                         np.where(raw > self.max_rad_s, self.max_rad_s, raw))
        sat = raw != w
        self._after(t, e, sat)
        self._sent(w)
        return w, sat


class BatchFuzzyPD(BatchController):
    """Vectorised :class:`.controllers.FuzzyPD` (height method). ``params`` is
    one FuzzyPDParams for all vehicles or a sequence of N (same rate cutoff)."""

    def __init__(self, n: int, params: Union[FuzzyPDParams, Sequence[FuzzyPDParams], None] = None,
                 quad: Optional[QuadParams] = None, hover_rad_s=None) -> None:
        plist: list[FuzzyPDParams] = (list(params) if isinstance(params, (list, tuple))
                                      else [params or FuzzyPDParams()])  # type: ignore[list-item]
        if len(plist) not in (1, n):
            raise ValueError(f"need 1 or {n} FuzzyPDParams, got {len(plist)}")
        for name in ("rate_cutoff_hz", "observer_bandwidth_rad_s", "disturbance_feedforward",
                     "authority_scheduling"):
            if len({getattr(p, name) for p in plist}) != 1:
                raise ValueError(f"all vehicles of a batch need the same {name}")
        parts = [build_fuzzy_parts(p) for p in plist]
        self.p_part = BatchHeightMamdani([fp for fp, _ in parts])
        self.d_part = BatchHeightMamdani([fd for _, fd in parts])
        self._pd_parts = BatchHeightPair(self.p_part, self.d_part, n)   # both in one pass
        self.structure = plist[0]
        super().__init__(n, quad, plist[0].rate_cutoff_hz, hover_rad_s)
        # The nominal vehicle's brake, also when hover_rad_s is the true one
        # (robustness.sweep(feedforward="true")), as in the scalar controller.
        self._authority_nominal = braking_authority(self.quad, hover_rotor_speed_rad_s(self.quad))

    def reset(self) -> None:
        super().reset()
        bw = self.structure.observer_bandwidth_rad_s
        self.observer = BatchObserver(self.n, bw, self.quad) if bw > 0.0 else None

    def _estimate(self, t, z):
        return super()._estimate(t, z) if self.observer is None else self.observer.update(t, z)

    def _sent(self, w) -> None:
        if self.observer is not None:
            self.observer.applied(w)

    def _parts(self, t, e, edot):
        p = self.structure
        w_ff = self.hover_rad_s if self.observer is None else self.observer.hover_speed_rad_s()
        if p.authority_scheduling:
            dn, up = braking_authority(self.quad, np.maximum(w_ff, 1e-9))
            (dn0, up0), (lo, hi) = self._authority_nominal, AUTHORITY_SCALE_LIMITS
            with np.errstate(invalid="ignore", divide="ignore"):
                a = np.where(e > 0.0, np.where(dn0 > 0.0, dn / dn0, 1.0),
                             np.where(up0 > 0.0, up / up0, 1.0))
            a = np.where(w_ff > 0.0, a, 1.0)   # no thrust needed: no estimate of the brake
            e = e * np.clip(a, lo, hi)
        ui = w_ff - self.hover_rad_s if p.disturbance_feedforward else 0.0
        up, ud = self._pd_parts(e, edot)
        return up, ud, ui


class BatchPD(BatchController):
    """Vectorised :class:`.controllers.PD`."""

    def __init__(self, n: int, params: Optional[PDParams] = None,
                 quad: Optional[QuadParams] = None, hover_rad_s=None) -> None:
        p = params or PDParams()
        self.kp, self.kd = p.gains
        super().__init__(n, quad, p.rate_cutoff_hz, hover_rad_s)

    def _parts(self, t, e, edot):
        return self.kp * e, self.kd * edot, 0.0


class BatchPID(BatchController):
    """Vectorised :class:`.controllers.PID` (conditional integration)."""

    def __init__(self, n: int, params: Optional[PIDParams] = None,
                 quad: Optional[QuadParams] = None, hover_rad_s=None) -> None:
        self.params = params or PIDParams()
        super().__init__(n, quad, self.params.rate_cutoff_hz, hover_rad_s)

    def reset(self) -> None:
        super().reset()
        self.integral = np.zeros(self.n)
        self.t_last = np.full(self.n, np.nan)

    def _parts(self, t, e, edot):
        p = self.params
        return p.kp_rad_s_per_m * e, p.kd_rad_per_m * edot, self.integral

    def _after(self, t, e, sat) -> None:
        p = self.params
        first = np.isnan(self.t_last)
        new = first | (t > self.t_last)              # repeated / old stamps add nothing
        dt = t - self.t_last
        go = new & ~first & ~sat
        if p.integral_zone_m > 0.0:
            go &= ~(np.abs(e) > p.integral_zone_m)
        lim = p.integral_limit_rad_s
        i = self.integral + p.ki_rad_s2_per_m * e * dt
        i = np.where(i < -lim, -lim, np.where(i > lim, lim, i))
        self.integral = np.where(go, i, self.integral)
        self.t_last = np.where(new, t, self.t_last)


def batch_controller(kind: str, n: int, params=None, quad: Optional[QuadParams] = None,
                     hover_rad_s=None) -> BatchController:
    """The vectorised controller ``kind`` ('fuzzy_pd', 'pd', 'pid') for n vehicles."""
    classes = {"fuzzy_pd": BatchFuzzyPD, "pd": BatchPD, "pid": BatchPID}
    if kind not in classes:
        raise ValueError(f"controller kind {kind!r} is not one of {tuple(classes)}")
    return classes[kind](n, params, quad, hover_rad_s)
