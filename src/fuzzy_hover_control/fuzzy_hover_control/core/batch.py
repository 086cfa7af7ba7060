"""Vectorised headless closed loop: N vehicles at once (numpy, ROS-free).

:func:`simulate` flies one :class:`~.scenario.Scenario` with N vehicles in
lockstep, step for step what :func:`.headless.fly` does for one:

1. sample k of every vehicle, stamped ``t_k`` (the same nanosecond stamps);
2. each vehicle's controller answers the sample it *receives* (after its
   sensor delay, with its sensor noise) with one common rotor speed;
3. the wind of each vehicle at ``t_k`` (its own gust);
4. one RK4 step of the full 12-state model
   (:func:`quad_sim.core.dynamics.derivatives_batch`) with the same rotor
   clamping, motor lag and sticky ground contact as ``QuadSim.step``.

With no perturbation, N = 1 reproduces ``headless.fly`` to rounding (the
test asserts 1e-9 m over a whole scenario); the only differences are the
order of a few float operations inside ``derivatives_batch`` and numpy's exp.

Per-vehicle perturbations (:class:`Perturbations`): mass and thrust
coefficient scale (the controller keeps the nominal hover feed-forward, as
a real vehicle configured with nominal parameters would), gust speed, start
and duration, altitude noise (Gaussian, std per sample) and a sensor delay in
whole steps (the controller receives sample k - d with its own stamp; before
sample d it receives sample 0 again, a repeated stamp).

``derivatives_batch`` takes one ``QuadParams`` for all vehicles. A vehicle's
mass and thrust coefficient enter the equations as b/m (thrust) and 1/m
(drag): the thrust is exact by scaling the squared rotor speeds with
(b_i/m_i)/(b/m), the drag by adding (m/m_i - 1) times the nominal drag.
Scaling the squared speeds also scales the rotor *torques*; they are exactly
zero here (all four rotors get the same command) -- a batch for attitude
control would need per-vehicle constants in ``derivatives_batch``.

Controllers (vectorised copies of :mod:`.controllers`): :class:`BatchFuzzyPD`
(height defuzzification; per-vehicle sets allowed, which the tuner uses to
fly a whole population at once), :class:`BatchPD`, :class:`BatchPID`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Optional, Sequence, Union

import numpy as np

from quad_sim.core.dynamics import derivatives_batch, model_constants
from quad_sim.core.params import QuadParams, hover_rotor_speed_rad_s

from .controllers import (AUTHORITY_SCALE_LIMITS, FuzzyPDParams, PDParams, PIDParams,
                          braking_authority, build_fuzzy_parts)
from .headless import RunMetrics, evaluate, stamp_ns, stamp_seconds
from .observer import observer_gains, vertical_model
from .scenario import GustSpec, Scenario

__all__ = ["Perturbations", "BatchRate", "BatchObserver", "BatchFuzzyPD", "BatchPD", "BatchPID",
           "batch_controller", "BatchTrace", "simulate", "vehicle_scenario", "metrics_of",
           "saturation_switches", "throughput"]


# ------------------------------------------------------------------ perturbations
@dataclasses.dataclass(frozen=True)
class Perturbations:
    """Per-vehicle departures from the nominal vehicle and scenario; arrays (N,).

    ``None`` fields mean nominal. ``gust_*`` replace the scenario's gust
    (speed 0 = no gust); times in s, speeds in m/s (ENU, up positive).
    """

    mass_scale: Optional[np.ndarray] = None       # m_i / m [-]
    thrust_scale: Optional[np.ndarray] = None     # b_i / b [-]
    gust_speed_m_s: Optional[np.ndarray] = None
    gust_start_s: Optional[np.ndarray] = None
    gust_duration_s: Optional[np.ndarray] = None
    noise_std_m: Optional[np.ndarray] = None      # altitude noise std per sample [m]
    delay_steps: Optional[np.ndarray] = None      # sensor delay [steps], int >= 0

    def take(self, idx) -> "Perturbations":
        """The perturbations of the vehicles ``idx`` (a slice or index array)."""
        return Perturbations(**{f.name: (None if getattr(self, f.name) is None
                                         else np.asarray(getattr(self, f.name))[idx])
                                for f in dataclasses.fields(self)})


def _per_vehicle(value, n: int, default: float) -> np.ndarray:
    if value is None:
        return np.full(n, float(default))
    a = np.asarray(value, dtype=float)
    return np.broadcast_to(a, (n,)).copy()


# --------------------------------------------------------------------- controllers
class BatchRate:
    """Vectorised :class:`.derivative.RateEstimator` (finite samples only)."""

    def __init__(self, n: int, cutoff_hz: float, max_gap_s: float = 1.0) -> None:
        self.tau = (1.0 / (2.0 * math.pi * cutoff_hz) if 0.0 < cutoff_hz < math.inf else 0.0)
        self.max_gap_s = max_gap_s
        self.t = np.full(n, np.nan)
        self.x = np.zeros(n)
        self.rate = np.zeros(n)

    def update(self, t: np.ndarray, x: np.ndarray) -> np.ndarray:
        first = np.isnan(self.t)
        dt = t - self.t
        ok = ~first & (dt > 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            raw = (x - self.x) / dt
            if self.tau == 0.0:
                rate = raw
            else:
                rate = np.where(dt > self.max_gap_s, raw,
                                self.rate + (1.0 - np.exp(-dt / self.tau)) * (raw - self.rate))
        self.rate = np.where(ok, rate, self.rate)
        upd = ok | first
        self.t = np.where(upd, t, self.t)
        self.x = np.where(upd, x, self.x)
        return self.rate


class _BatchBase:
    """Hover feed-forward, clamping and the rate estimate, as ``_AltitudeController``."""

    def __init__(self, n: int, quad: Optional[QuadParams], rate_cutoff_hz: float,
                 hover_rad_s=None) -> None:
        self.n = n
        self.quad = quad if quad is not None else QuadParams()
        self.hover_rad_s = (np.full(n, hover_rotor_speed_rad_s(self.quad)) if hover_rad_s is None
                            else _per_vehicle(hover_rad_s, n, 0.0))
        self.min_rad_s = float(self.quad.min_rotor_speed_rad_s)
        self.max_rad_s = float(self.quad.max_rotor_speed_rad_s)
        self.cutoff_hz = rate_cutoff_hz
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
        w = np.where(raw < self.min_rad_s, self.min_rad_s,
                     np.where(raw > self.max_rad_s, self.max_rad_s, raw))
        sat = raw != w
        self._after(t, e, sat)
        self._sent(w)
        return w, sat


class BatchObserver:
    """Vectorised :class:`.observer.AltitudeObserver`, same model and gains.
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

    def applied(self, w) -> None:
        self.w_rad_s = np.clip(w, self.w_min_rad_s, self.w_max_rad_s)

    def update(self, t, z):
        first = np.isnan(self.t)
        dt = t - self.t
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
        zn = np.where(gap, z, zn)
        vn = np.where(gap, (z - self.z) / dts, vn)
        dn = np.where(gap, self.d, dn)
        self.z = np.where(first, z, np.where(new, zn, self.z))
        self.v = np.where(new, vn, self.v)
        self.d = np.where(new, dn, self.d)
        self.t = np.where(first | new, t, self.t)
        return self.z, self.v

    def hover_speed_rad_s(self):
        w2 = np.maximum((self.g - self.d) / self.thrust_per_w2, 0.0)
        return np.clip(np.sqrt(w2), self.w_min_rad_s, self.w_max_rad_s)


def _mu(x, a, b, c, d, inv_rise, inv_fall):
    """Vectorised ``MembershipFunction.mu`` (breakpoints may be +-inf)."""
    with np.errstate(invalid="ignore"):
        return np.where((x < a) | (x > d), 0.0,
                        np.where(x < b, (x - a) * inv_rise,
                                 np.where(x <= c, 1.0, (d - x) * inv_fall)))


class _HeightPart:
    """Vectorised height-defuzzified SISO Mamdani part; parameters (N,) or scalar."""

    def __init__(self, systems) -> None:
        cols = []
        for sm in systems:
            if sm.defuzz != "height":
                raise NotImplementedError("the batch implements height defuzzification only")
            ins = {s.name: s for s in sm.input_sets}
            rules = dict((o, i) for i, o in sm.rules)
            if len(rules) != len(sm.rules):
                raise NotImplementedError("the batch needs one rule per output set")
            row = [sm.input_range[0], sm.input_range[1]]
            for name, peak in zip(sm._out_names, sm._peaks):
                s = ins[rules[name]]
                row += [s.a, s.b, s.c, s.d, s._inv_rise, s._inv_fall, peak]
            cols.append(row)
        arr = np.array(cols, dtype=float).T           # (2 + 7 k, N)
        self.lo, self.hi = arr[0], arr[1]
        self.sets = [arr[2 + 7 * j: 9 + 7 * j] for j in range((arr.shape[0] - 2) // 7)]

    def __call__(self, x):
        x = np.where(x < self.lo, self.lo, np.where(x > self.hi, self.hi, x))
        num = 0.0
        den = 0.0
        for a, b, c, d, ir, if_, peak in self.sets:
            m = _mu(x, a, b, c, d, ir, if_)
            num = num + m * peak
            den = den + m
        return num / den


class BatchFuzzyPD(_BatchBase):
    """Vectorised :class:`.controllers.FuzzyPD` (height method). ``params`` is
    one FuzzyPDParams for all vehicles or a sequence of N (same rate cutoff)."""

    def __init__(self, n: int, params: Union[FuzzyPDParams, Sequence[FuzzyPDParams], None] = None,
                 quad: Optional[QuadParams] = None, hover_rad_s=None) -> None:
        plist = [params or FuzzyPDParams()] if not isinstance(params, (list, tuple)) \
            else list(params)
        if len(plist) not in (1, n):
            raise ValueError(f"need 1 or {n} FuzzyPDParams, got {len(plist)}")
        for name in ("rate_cutoff_hz", "observer_bandwidth_rad_s", "disturbance_feedforward",
                     "authority_scheduling"):
            if len({getattr(p, name) for p in plist}) != 1:
                raise ValueError(f"all vehicles of a batch need the same {name}")
        parts = [build_fuzzy_parts(p) for p in plist]
        self.p_part = _HeightPart([fp for fp, _ in parts])
        self.d_part = _HeightPart([fd for _, fd in parts])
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
        return self.p_part(e), self.d_part(edot), ui


class BatchPD(_BatchBase):
    """Vectorised :class:`.controllers.PD`."""

    def __init__(self, n: int, params: Optional[PDParams] = None,
                 quad: Optional[QuadParams] = None, hover_rad_s=None) -> None:
        p = params or PDParams()
        self.kp, self.kd = p.gains
        super().__init__(n, quad, p.rate_cutoff_hz, hover_rad_s)

    def _parts(self, t, e, edot):
        return self.kp * e, self.kd * edot, 0.0


class BatchPID(_BatchBase):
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
                     hover_rad_s=None) -> _BatchBase:
    """The vectorised controller ``kind`` ('fuzzy_pd', 'pd', 'pid') for n vehicles."""
    classes = {"fuzzy_pd": BatchFuzzyPD, "pd": BatchPD, "pid": BatchPID}
    if kind not in classes:
        raise ValueError(f"controller kind {kind!r} is not one of {tuple(classes)}")
    return classes[kind](n, params, quad, hover_rad_s)


# ------------------------------------------------------------------------- the loop
@dataclasses.dataclass
class BatchTrace:
    """Samples of N vehicles: times (n,) and arrays (n, N)."""

    t_s: np.ndarray
    altitude_m: np.ndarray
    command_rad_s: np.ndarray
    saturated: np.ndarray
    wall_time_s: float

    def vehicle(self, i: int):
        """A Trace-like view of vehicle i (``t_s``, ``altitude_m``, ...)."""
        return _VehicleTrace(self.t_s, self.altitude_m[:, i], self.command_rad_s[:, i],
                             self.saturated[:, i])


@dataclasses.dataclass
class _VehicleTrace:
    t_s: np.ndarray
    altitude_m: np.ndarray
    command_rad_s: np.ndarray
    saturated: np.ndarray


def simulate(scenario: Scenario, controller: _BatchBase, quad: Optional[QuadParams] = None,
             perturb: Optional[Perturbations] = None, *, dt_s: float = 0.002,
             seed: int = 0) -> BatchTrace:
    """Fly ``scenario`` with ``controller.n`` vehicles (see the module doc).

    ``quad`` is the nominal vehicle (default: the paper's); ``perturb`` the
    per-vehicle departures; ``seed`` seeds the altitude noise.
    """
    quad = quad if quad is not None else QuadParams()
    n_veh = controller.n
    pert = perturb or Perturbations()
    mass = _per_vehicle(pert.mass_scale, n_veh, 1.0)
    thrust = _per_vehicle(pert.thrust_scale, n_veh, 1.0)
    g = scenario.gust
    g_speed = _per_vehicle(pert.gust_speed_m_s, n_veh, g.speed_m_s if g else 0.0)
    g_start = _per_vehicle(pert.gust_start_s, n_veh, g.start_s if g else 0.0)
    g_end = g_start + _per_vehicle(pert.gust_duration_s, n_veh, g.duration_s if g else 0.0)
    if g is not None and g.shape != "constant":
        raise NotImplementedError("the batch models constant gusts only")
    noise = _per_vehicle(pert.noise_std_m, n_veh, 0.0)
    delay = _per_vehicle(pert.delay_steps, n_veh, 0.0).astype(int)
    if np.any(delay < 0):
        raise ValueError("delay_steps must be >= 0")
    rng = np.random.default_rng(seed)

    c = model_constants(quad)
    kxyz = np.array([c[8], c[8], c[9]])
    u_scale = (thrust / mass)[:, None]             # exact: (b_i/m_i) / (b/m) as b_i = b*s
    drag_fix = (1.0 / mass - 1.0)[:, None]
    exact = bool(np.all(u_scale == 1.0) and np.all(drag_fix == 0.0))

    def deriv(s, u, wind):
        if exact:
            return derivatives_batch(s, u, wind, quad)
        out = derivatives_batch(s, u * u_scale, wind, quad)
        rel = wind - s[:, 6:9]
        out[:, 6:9] += drag_fix * (rel * np.abs(rel) * kxyz)
        return out

    w_min, w_max = float(quad.min_rotor_speed_rad_s), float(quad.max_rotor_speed_rad_s)
    tau = float(quad.motor_time_constant_s)
    ground = bool(quad.ground_contact)

    # Reset: as QuadSim.reset (core frame z down), resting if on the ground.
    x0, y0, z0 = scenario.initial_position_m
    s = np.zeros((n_veh, 12))
    s[:, 0], s[:, 1], s[:, 2] = x0, -y0, -z0
    on_ground = np.full(n_veh, ground and -z0 >= 0.0)
    w_act = np.full((n_veh, 4), w_min)
    controller.reset()

    n = int(round(scenario.duration_s / dt_s)) + 1
    hist = int(delay.max()) + 1
    h_t = np.zeros(hist)
    h_z = np.zeros((hist, n_veh))
    ts = np.empty(n)
    alt = np.empty((n, n_veh))
    cmd = np.empty((n, n_veh))
    sat = np.empty((n, n_veh), dtype=bool)
    cols = np.arange(n_veh)
    sp = scenario.setpoint_m
    h = float(dt_s)
    h2, h6 = 0.5 * h, h / 6.0
    if tau > 0.0:
        lag_a, lag_ah = math.exp(-h / tau), math.exp(-0.5 * h / tau)
    wind = np.zeros((n_veh, 3))
    sim_time = 0.0
    start = time.perf_counter()
    for k in range(n):
        ns = stamp_ns(sim_time)
        t = stamp_seconds(ns)
        z = -s[:, 2]
        ts[k] = t
        alt[k] = z
        # The sensor: noise on the sample, then the delay line.
        zm = z + noise * rng.standard_normal(n_veh) if np.any(noise > 0.0) else z
        h_t[k % hist] = t
        h_z[k % hist] = zm
        j = np.maximum(k - delay, 0) % hist
        w, sat_k = controller.update(h_t[j], h_z[j, cols], sp)
        cmd[k] = w
        sat[k] = sat_k
        if k == n - 1:
            break
        tw = ns * 1e-9
        wind[:, 2] = -np.where((g_start <= tw) & (tw < g_end), g_speed, 0.0)
        # QuadSim.step: clamp, motor lag, ground contact, one RK4 substep.
        wc = np.where(w < w_min, w_min, np.where(w > w_max, w_max, w))[:, None] \
            * np.ones((1, 4))
        if tau > 0.0:
            wm = wc + (w_act - wc) * lag_ah
            w1 = wc + (w_act - wc) * lag_a
            u0, um, u1 = w_act * w_act, wm * wm, w1 * w1
        else:
            w1 = wc
            u0 = um = u1 = wc * wc
        k1 = deriv(s, u0, wind)
        resting = on_ground & (k1[:, 8] >= 0.0)     # net force not upward: stays put
        k2 = deriv(s + h2 * k1, um, wind)
        k3 = deriv(s + h2 * k2, um, wind)
        k4 = deriv(s + h * k3, u1, wind)
        new = s + h6 * (k1 + 2.0 * (k2 + k3) + k4)
        if ground:
            down = ~resting & (new[:, 2] >= 0.0)
            new[down, 2] = 0.0
            new[down, 6:] = 0.0
            on_ground = np.where(resting, on_ground, down)
        s = np.where(resting[:, None], s, new)
        w_act = w1
        sim_time += dt_s
    wall = time.perf_counter() - start
    return BatchTrace(ts, alt, cmd, sat, wall)


# ------------------------------------------------------------------------ metrics
def vehicle_scenario(scenario: Scenario, perturb: Optional[Perturbations], i: int) -> Scenario:
    """The scenario vehicle i flew (its own gust), for :func:`.headless.evaluate`."""
    if perturb is None or (perturb.gust_speed_m_s is None and perturb.gust_start_s is None
                           and perturb.gust_duration_s is None):
        return scenario
    g = scenario.gust or GustSpec()
    pick = lambda a, d: d if a is None else float(np.asarray(a)[i])  # noqa: E731
    gust = GustSpec(start_s=pick(perturb.gust_start_s, g.start_s),
                    duration_s=pick(perturb.gust_duration_s, g.duration_s),
                    speed_m_s=pick(perturb.gust_speed_m_s, g.speed_m_s), shape=g.shape)
    return dataclasses.replace(scenario, gust=gust)


def saturation_switches(saturated: np.ndarray, t_s: Optional[np.ndarray] = None,
                        after_s: float = -math.inf) -> np.ndarray:
    """Number of saturation on/off switches per vehicle (columns), counting
    only switches at samples later than ``after_s``."""
    sw = saturated[1:] != saturated[:-1]
    if t_s is not None and after_s > -math.inf:
        sw = sw & (t_s[1:] > after_s)[:, None] if sw.ndim == 2 else sw & (t_s[1:] > after_s)
    return sw.sum(axis=0)


def metrics_of(trace: BatchTrace, scenario: Scenario,
               perturb: Optional[Perturbations] = None) -> list[RunMetrics]:
    """:func:`.headless.evaluate` of every vehicle."""
    return [evaluate(trace.vehicle(i), vehicle_scenario(scenario, perturb, i))
            for i in range(trace.altitude_m.shape[1])]


# --------------------------------------------------------------------- throughput
def throughput(n: int, sim_seconds: float = 5.0, kind: str = "fuzzy_pd",
               dt_s: float = 0.002) -> float:
    """Speed of the batch: vehicle-sim-seconds per wall second for ``n``
    vehicles flying a 0 -> 8 m climb for ``sim_seconds`` (for the benchmarks)."""
    sc = Scenario(name="throughput", duration_s=sim_seconds, setpoint_m=8.0, gust=None)
    tr = simulate(sc, batch_controller(kind, n), dt_s=dt_s)
    return n * sim_seconds / tr.wall_time_s
