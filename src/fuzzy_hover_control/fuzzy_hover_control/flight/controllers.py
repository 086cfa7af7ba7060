"""Altitude controllers: the paper's PD-like fuzzy controller, linear PD, PID.

All controllers share one interface::

    c.reset()
    out = c.update(t_s, altitude_m, setpoint_m)   # -> ControlOutput

Altitude is ENU (up positive), so the error ``e = z_ref - z`` > 0 asks for
more thrust. The command is one rotor speed for all four rotors,
``w = w_hover + u_P + u_D (+ u_I)`` clamped to the rotor limits, with
``w_hover = sqrt(m g / (4 b))`` from the same :class:`QuadParams` as the
simulator (870.3 rad/s; the paper quotes "1200 from Peter Corke's model",
but no Corke model file contains 1200 -- Corke's own hover speed is
861 rad/s with his b).

The error rate is the derivative *on the measurement*, ``de/dt = -dz/dt``
from :class:`RateEstimator` (sample stamps, low-pass filtered): the setpoint
is piecewise constant, and differentiating it would only add a derivative
kick at every step.

Non-finite ``t_s``, altitude or setpoint never yields a non-finite command:
``update`` returns the hover speed (clamped to the limits) with
``valid=False`` and zero error/parts, and leaves the controller state
untouched. The same safe output answers finite but absurd inputs whose
error, rate or parts overflow (e.g. altitudes of 1e308 m): every field of
every ``ControlOutput`` is finite.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, NamedTuple, Optional

from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s
from quad_sim.spec import from_mapping, param, validate

from fuzzy_hover_control.flight.derivative import RateEstimator
from fuzzy_hover_control.flight.observer import AltitudeObserver
from fuzzy_hover_control.fuzzy.mamdani import DEFUZZ_METHODS, PAPER_RULES, SisoMamdani
from fuzzy_hover_control.fuzzy.membership import DownLinear, Triangle, UpLinear

__all__ = ["ControlOutput", "FuzzyPDParams", "PDParams", "PIDParams", "FuzzyPD", "PD", "PID",
           "build_fuzzy_parts", "loop_shaping_gains", "altitude_gain", "make_controller",
           "PD_PRESETS", "CONTROLLER_KINDS", "braking_authority", "AUTHORITY_SCALE_LIMITS"]

CONTROLLER_KINDS = ("fuzzy_pd", "pd", "pid")


class ControlOutput(NamedTuple):
    """One controller step. Speeds in rad/s, error in m, error rate in m/s."""

    rotor_speed_rad_s: float  # common command for all four rotors, clamped
    error_m: float            # z_ref - z
    error_rate_m_s: float     # d(z_ref - z)/dt = -dz/dt (filtered)
    p_part_rad_s: float
    d_part_rad_s: float
    i_part_rad_s: float
    saturated: bool           # the unclamped command was outside the rotor limits
    valid: bool = True        # False: non-finite input, safe hover command returned


def altitude_gain(quad: QuadParams) -> float:
    """4 nu of the paper's G(s) = 4 nu / s^2 in ENU [m/s^2 per rad/s]:
    d(zdd)/dw at hover = 8 b w_hover / m (0.02254 with Table 1)."""
    return 8.0 * quad.thrust_coeff_n_s2 * hover_rotor_speed_rad_s(quad) / quad.mass_kg


#: Set names and rules by the number of breakpoints per variable.
SET_NAMES = {3: ("NS", "Z", "PS"), 5: ("NB", "NS", "Z", "PS", "PB")}
FIVE_SET_RULES = tuple((n, n) for n in SET_NAMES[5])


#: Bounds of the authority scale of ``FuzzyPDParams.authority_scheduling``.
#: At most 1: a vehicle that brakes harder than the nominal one keeps the
#: nominal sets. (Scaling up as well, to 10, made the P part of light
#: vehicles 2.4x steeper above the setpoint, where it pushes the command
#: down onto the rotor minimum they hover close to: 5 mm of altitude noise
#: then chattered on the limit in ~0.4 % of the Monte-Carlo draws.)
AUTHORITY_SCALE_LIMITS = (0.1, 1.0)


def _check_points(name: str, pts: tuple, rng: float) -> None:
    if len(pts) not in (0, 3, 5):
        raise ValueError(f"parameter '{name}': expected [] , 3 breakpoints [NS|Z, apex, Z|PS] "
                         f"or 5 breakpoints [NB|NS, NS apex, Z apex, PS apex, PS|PB], "
                         f"got {len(pts)}: {list(pts)!r}")
    if pts and not all(math.isfinite(float(v)) for v in pts):
        raise ValueError(f"parameter '{name}' = {list(pts)!r}: breakpoints must be finite")
    if pts and not (-rng <= pts[0] and pts[-1] <= rng
                    and all(a < b for a, b in zip(pts, pts[1:]))):
        raise ValueError(f"parameter '{name}' = {list(pts)!r}: breakpoints must be strictly "
                         f"increasing and inside [-{rng:g}, {rng:g}]")


@dataclasses.dataclass(frozen=True)
class FuzzyPDParams:
    """The paper's PD-like fuzzy controller (section 4, Figures 5-7).

    Each part is a SISO Mamdani system with the rules NS->NS, Z->Z, PS->PS and
    three sets given by three breakpoints ``(p0, p1, p2)``: NS = down_linear
    (p0, p1), Z = triangle (p0, p1, p2), PS = up_linear (p1, p2). An empty
    list means ``(-range, 0, +range)``, i.e. the sets span the universe.

    Beyond the paper, a ``*_points`` list may hold five breakpoints
    ``(p0, .., p4)``: sets NB = down_linear (p0, p1), NS = triangle (p0, p1,
    p2), Z = triangle (p1, p2, p3), PS = triangle (p2, p3, p4), PB = up_linear
    (p3, p4). A part with five sets uses the rules NB->NB, NS->NS, Z->Z,
    PS->PS, PB->PB, so its input *and* output lists must both have five
    breakpoints (an empty list stands for three). With height
    defuzzification the map then runs through (p0, (q0 - S)/2), (p1, q1),
    (p2, q2), (p3, q3), (p4, (q4 + S)/2): four linear segments.
    The paper's figures with the breakpoints are missing; the defaults are
    our choice (see the package notes / compare.py for the evaluation).
    """

    error_range_m: float = param(
        15.0, unit="m", doc="P input universe [-r, r] for e = z_ref - z (paper: 15)",
        low=1e-3, high=1e3)
    error_points_m: tuple = param(
        [], unit="m", doc="P input breakpoints [p0, p1, p2] or 5 (NB..PB); [] = [-r, 0, r]")
    p_output_range_rad_s: float = param(
        1000.0, unit="rad/s", doc="P output universe [-S, S] of the rotor-speed change",
        low=1.0, high=1e5)
    p_output_points_rad_s: tuple = param(
        [], unit="rad/s", doc="P output breakpoints, as many as the input's; [] = [-S, 0, S]")
    error_rate_range_m_s: float = param(
        5.0, unit="m/s", doc="D input universe [-dz, dz] for de/dt", low=1e-3, high=1e3)
    error_rate_points_m_s: tuple = param(
        [], unit="m/s", doc="D input breakpoints [p0, p1, p2] or 5 (NB..PB); [] = [-dz, 0, dz]")
    d_output_range_rad_s: float = param(
        500.0, unit="rad/s", doc="D output universe (paper: 500, half the P range)",
        low=1.0, high=1e5)
    d_output_points_rad_s: tuple = param(
        [], unit="rad/s", doc="D output breakpoints, as many as the input's; [] = [-D, 0, D]")
    defuzz: str = param(
        "height", unit="-", doc="defuzzification: 'height' (linear map) or 'centroid'",
        choices=DEFUZZ_METHODS)
    rate_cutoff_hz: float = param(
        10.0, unit="Hz", doc="low-pass cutoff of the altitude-rate estimate; 0 = unfiltered",
        low=0.0, high=1e4)
    observer_bandwidth_rad_s: float = param(
        0.0, unit="rad/s", doc="beyond the paper: > 0 replaces the differentiated rate by an "
        "altitude observer (flight/observer.py) with this bandwidth; the P part acts on its "
        "altitude, the D part on its climb rate. 0 = off (the paper)", low=0.0, high=1000.0)
    disturbance_feedforward: bool = param(
        False, unit="-", doc="beyond the paper: hover feed-forward from the observer's "
        "estimate of the unmodelled acceleration (mass, thrust coefficient, wind; the still-air "
        "drag is in its model) instead of the nominal hover speed; needs "
        "observer_bandwidth_rad_s > 0")
    authority_scheduling: bool = param(
        False, unit="-", doc="beyond the paper: scale the error by the vehicle's braking "
        "authority estimated from the observer's hover speed over the nominal one, clipped to "
        f"{AUTHORITY_SCALE_LIMITS[0]:g}..{AUTHORITY_SCALE_LIMITS[1]:g} (a weaker brake starts "
        "braking earlier, a stronger one changes nothing); needs observer_bandwidth_rad_s > 0")

    def __post_init__(self) -> None:
        validate(self)
        for name in ("disturbance_feedforward", "authority_scheduling"):
            if getattr(self, name) and self.observer_bandwidth_rad_s <= 0.0:
                raise ValueError(f"parameter '{name}' = true needs the observer: set "
                                 "'observer_bandwidth_rad_s' > 0 (e.g. 10.0, the tuned preset's)")
        _check_points("error_points_m", self.error_points_m, self.error_range_m)
        _check_points("p_output_points_rad_s", self.p_output_points_rad_s,
                      self.p_output_range_rad_s)
        _check_points("error_rate_points_m_s", self.error_rate_points_m_s,
                      self.error_rate_range_m_s)
        _check_points("d_output_points_rad_s", self.d_output_points_rad_s,
                      self.d_output_range_rad_s)
        for part, a, b in (("P", "error_points_m", "p_output_points_rad_s"),
                           ("D", "error_rate_points_m_s", "d_output_points_rad_s")):
            na, nb = len(getattr(self, a)) or 3, len(getattr(self, b)) or 3
            if na != nb:
                raise ValueError(f"{part} part: '{a}' has {na} breakpoints but '{b}' has {nb} "
                                 "('[]' counts as 3); input and output need the same number "
                                 "of sets (rules NS->NS, ... or NB->NB, ...)")


def _three_sets(pts: tuple, rng: float):
    p0, p1, p2 = pts if pts else (-rng, 0.0, rng)
    return [DownLinear("NS", p0, p1), Triangle("Z", p0, p1, p2), UpLinear("PS", p1, p2)]


def _sets(pts: tuple, rng: float):
    """NS, Z, PS (0 or 3 breakpoints) or NB, NS, Z, PS, PB (5 breakpoints)."""
    if len(pts) != 5:
        return _three_sets(pts, rng)
    p0, p1, p2, p3, p4 = pts
    return [DownLinear("NB", p0, p1), Triangle("NS", p0, p1, p2), Triangle("Z", p1, p2, p3),
            Triangle("PS", p2, p3, p4), UpLinear("PB", p3, p4)]


def _rules(pts: tuple):
    return FIVE_SET_RULES if len(pts) == 5 else PAPER_RULES


def build_fuzzy_parts(p: FuzzyPDParams) -> tuple[SisoMamdani, SisoMamdani]:
    """The (P, D) SISO Mamdani systems described by ``p``."""
    er, s = p.error_range_m, p.p_output_range_rad_s
    dz, dd = p.error_rate_range_m_s, p.d_output_range_rad_s
    fp = SisoMamdani(_sets(p.error_points_m, er), _sets(p.p_output_points_rad_s, s),
                     _rules(p.error_points_m), (-er, er), (-s, s), p.defuzz)
    fd = SisoMamdani(_sets(p.error_rate_points_m_s, dz), _sets(p.d_output_points_rad_s, dd),
                     _rules(p.error_rate_points_m_s), (-dz, dz), (-dd, dd), p.defuzz)
    return fp, fd


class _AltitudeController:
    """Shared plumbing: limits, hover feed-forward, rate estimate, NaN guard."""

    def __init__(self, quad: Optional[QuadParams], rate_cutoff_hz: float) -> None:
        self.quad = quad if quad is not None else QuadParams()
        self.hover_rad_s = hover_rotor_speed_rad_s(self.quad)
        self.min_rad_s = self.quad.min_rotor_speed_rad_s
        self.max_rad_s = self.quad.max_rotor_speed_rad_s
        self._rate = RateEstimator(rate_cutoff_hz)

    def reset(self) -> None:
        """Forget all history (rate estimate, integrator)."""
        self._rate.reset()

    def _estimate(self, t_s: float, altitude_m: float) -> tuple[float, float]:
        """(altitude [m], climb rate [m/s]) the parts act on: the measurement
        and its filtered derivative (the paper's)."""
        return altitude_m, self._rate.update(t_s, altitude_m)

    def _parts(self, t_s: float, e: float, edot: float) -> tuple[float, float, float]:
        raise NotImplementedError

    def _after(self, t_s: float, e: float, saturated: bool) -> None:
        pass

    def _sent(self, rotor_speed_rad_s: float) -> None:
        """The command that goes out (an observer needs it); every path calls it."""

    def safe_output(self) -> ControlOutput:
        w = min(max(self.hover_rad_s, self.min_rad_s), self.max_rad_s)
        self._sent(w)
        return ControlOutput(w, 0.0, 0.0, 0.0, 0.0, 0.0, False, False)

    def update(self, t_s: float, altitude_m: float, setpoint_m: float) -> ControlOutput:
        """One step at sample stamp ``t_s`` [s] with altitude and setpoint [m] (ENU up)."""
        if not (math.isfinite(t_s) and math.isfinite(altitude_m) and math.isfinite(setpoint_m)):
            return self.safe_output()
        z, rate = self._estimate(t_s, altitude_m)
        edot = -rate
        e = setpoint_m - z
        if not (math.isfinite(e) and math.isfinite(edot)):
            return self.safe_output()
        up, ud, ui = self._parts(t_s, e, edot)
        raw = self.hover_rad_s + up + ud + ui
        if not (math.isfinite(up) and math.isfinite(ud) and math.isfinite(raw)):
            return self.safe_output()  # overflow (absurd input or gains)
        w = self.min_rad_s if raw < self.min_rad_s else self.max_rad_s if raw > self.max_rad_s \
            else raw
        sat = raw != w
        self._after(t_s, e, sat)
        self._sent(w)
        return ControlOutput(w, e, edot, up, ud, ui, sat, True)


def braking_authority(quad: QuadParams, hover_rad_s: float) -> tuple[float, float]:
    """(down, up) acceleration [m/s^2] a vehicle that hovers at ``hover_rad_s``
    reaches at the rotor limits: g (1 - (w_min / w_h)^2), g ((w_max / w_h)^2 - 1)."""
    g = quad.gravity_m_s2
    return (g * (1.0 - (quad.min_rotor_speed_rad_s / hover_rad_s) ** 2),
            g * ((quad.max_rotor_speed_rad_s / hover_rad_s) ** 2 - 1.0))


class FuzzyPD(_AltitudeController):
    """PD-like fuzzy controller: w = w_hover + F_P(e) + F_D(de/dt), clamped.

    With ``observer_bandwidth_rad_s`` > 0 (beyond the paper) e and de/dt come
    from :class:`.observer.AltitudeObserver`; with ``disturbance_feedforward``
    the i part is the observer's hover speed minus the nominal one (the
    feed-forward correction); with ``authority_scheduling`` the P part sees
    ``e * a_est / a_nom`` (clipped to :data:`AUTHORITY_SCALE_LIMITS`), where
    a is the braking acceleration toward the setpoint (down for e > 0, up
    for e < 0; :func:`braking_authority`) of the observer's hover speed and
    of the nominal one: the switching curve of a time-optimal climb,
    e = v^2 / (2 a), stretched to the vehicle's own brake.
    """

    def __init__(self, params: Optional[FuzzyPDParams] = None,
                 quad: Optional[QuadParams] = None) -> None:
        self.params = params if params is not None else FuzzyPDParams()
        super().__init__(quad, self.params.rate_cutoff_hz)
        self.p_part, self.d_part = build_fuzzy_parts(self.params)
        bw = self.params.observer_bandwidth_rad_s
        self.observer = AltitudeObserver(bw, self.quad) if bw > 0.0 else None
        self._authority_nominal = braking_authority(self.quad, self.hover_rad_s)

    def reset(self) -> None:
        super().reset()
        if self.observer is not None:
            self.observer.reset()

    def _estimate(self, t_s, altitude_m):
        if self.observer is None:
            return super()._estimate(t_s, altitude_m)
        z, v, _ = self.observer.update(t_s, altitude_m)
        return z, v

    def _sent(self, rotor_speed_rad_s):
        if self.observer is not None:
            self.observer.applied(rotor_speed_rad_s)

    def _authority_scale(self, e: float, w_ff: float) -> float:
        """a_est / a_nom toward the setpoint, clipped; 1 if the nominal brake is 0
        or the observer's hover speed is 0 (a rotor minimum of 0 and a vehicle
        pushed up or resting: no estimate of its brake)."""
        k = 0 if e > 0.0 else 1
        nominal = self._authority_nominal[k]
        if nominal <= 0.0 or w_ff <= 0.0:
            return 1.0
        lo, hi = AUTHORITY_SCALE_LIMITS
        return min(max(braking_authority(self.quad, w_ff)[k] / nominal, lo), hi)

    def _parts(self, t_s, e, edot):
        p = self.params
        w_ff = self.observer.hover_speed_rad_s() if self.observer is not None else self.hover_rad_s
        e_in = e
        if p.authority_scheduling:
            e_in = e * self._authority_scale(e, w_ff)
        ui = w_ff - self.hover_rad_s if p.disturbance_feedforward else 0.0
        return self.p_part(e_in), self.d_part(edot), ui


def loop_shaping_gains(crossover_rad_s: float, phase_margin_deg: float,
                       quad: Optional[QuadParams] = None) -> tuple[float, float]:
    """PD gains (kp [rad/s per m], kd [rad/s per m/s]) that put the crossover of
    L(s) = 4 nu (kp + kd s) / s^2 at ``crossover_rad_s`` with the given phase
    margin: kp + j kd wc = (wc^2 / 4nu) exp(j PM)."""
    k = altitude_gain(quad if quad is not None else QuadParams())
    pm = math.radians(phase_margin_deg)
    return (crossover_rad_s ** 2 * math.cos(pm) / k, crossover_rad_s * math.sin(pm) / k)


#: Loop-shaping design point (crossover wc, phase margin PM of
#: L = 4 nu (kp + kd s) / s^2). The paper gives only the comparator's 0 -> 8 m
#: climb (rise 5.804 s, settling 13.9 s); (wc, PM) were fitted to those two
#: numbers by Nelder-Mead (compare.fit_loop_shaping) flying the climb with
#: headless.fly on the full QuadSim (drag, ground, rotor limits 700..1000
#: rad/s) at 500 Hz: wc = 0.6436 rad/s, PM = 65.62 deg, i.e. kp = 7.58
#: rad/s/m, kd = 26.0 rad/s/(m/s); rise 5.805 s, settling 13.90 s, overshoot
#: 2.6 % (a fit on a simpler plant does not carry over: docs/baselines.md).
LOOP_SHAPING_DESIGN = {"crossover_rad_s": 0.6436, "phase_margin_deg": 65.62}
PD_PRESETS = {
    # Corke RTB 9.x sl_quadrotor altitude loop: w = sat(w0 + 40 e - 40 hdot).
    "corke": (40.0, 40.0),
    "loop_shaping": loop_shaping_gains(LOOP_SHAPING_DESIGN["crossover_rad_s"],
                                       LOOP_SHAPING_DESIGN["phase_margin_deg"]),
}


@dataclasses.dataclass(frozen=True)
class PDParams:
    """Linear PD: w = w_hover + kp e + kd de/dt. Gains come from ``preset``
    unless it is 'custom'; kp/kd = 0 mean 'the preset's'."""

    preset: str = param("loop_shaping", unit="-", doc="gain set: 'corke', 'loop_shaping', "
                        "'custom' (use kp_rad_s_per_m, kd_rad_per_m)",
                        choices=("corke", "loop_shaping", "custom"))
    kp_rad_s_per_m: float = param(0.0, unit="rad/s/m", doc="proportional gain (custom only)",
                                  low=0.0, high=1e5)
    kd_rad_per_m: float = param(0.0, unit="rad/s/(m/s)", doc="derivative gain (custom only)",
                                low=0.0, high=1e5)
    rate_cutoff_hz: float = param(10.0, unit="Hz", doc="altitude-rate low-pass cutoff; 0 = off",
                                  low=0.0, high=1e4)

    def __post_init__(self) -> None:
        validate(self)
        given = self.kp_rad_s_per_m != 0.0 or self.kd_rad_per_m != 0.0
        if self.preset != "custom" and given:
            raise ValueError(f"parameter 'preset' = {self.preset!r} fixes the gains; set "
                             "preset 'custom' to use kp_rad_s_per_m / kd_rad_per_m")
        if self.preset == "custom" and self.kp_rad_s_per_m <= 0.0:
            raise ValueError("parameter 'kp_rad_s_per_m' must be > 0 with preset 'custom'")

    @property
    def gains(self) -> tuple[float, float]:
        """(kp [rad/s/m], kd [rad/s/(m/s)]) in effect."""
        if self.preset == "custom":
            return self.kp_rad_s_per_m, self.kd_rad_per_m
        return PD_PRESETS[self.preset]


class PD(_AltitudeController):
    """Linear PD with hover feed-forward, clamped to the rotor limits."""

    def __init__(self, params: Optional[PDParams] = None,
                 quad: Optional[QuadParams] = None) -> None:
        self.params = params if params is not None else PDParams()
        super().__init__(quad, self.params.rate_cutoff_hz)
        self.kp, self.kd = self.params.gains

    def _parts(self, t_s, e, edot):
        return self.kp * e, self.kd * edot, 0.0


@dataclasses.dataclass(frozen=True)
class PIDParams:
    """PID with conditional-integration anti-windup.

    Defaults: the P and D gains of the default fuzzy PD's linear map
    (kp = S / 15 m = 66.7 rad/s/m, kd = 500 / dz = 100 rad/s/(m/s)) plus a
    slow integral (ki = 5 rad/s^2/m, zero at ki/kp = 0.075 rad/s) that removes
    steady offsets (drag, thrust-coefficient mismatch, wind). With an exact
    hover feed-forward the integrator must return to ~0 after a step, so the
    error integral over the transient is ~0 and pure PID on a double
    integrator always overshoots; integrating only inside
    ``integral_zone_m`` of the setpoint keeps that small.
    """

    kp_rad_s_per_m: float = param(1000.0 / 15.0, unit="rad/s/m",
                                  doc="proportional gain", low=0.0, high=1e5)
    ki_rad_s2_per_m: float = param(5.0, unit="rad/s^2/m",
                                   doc="integral gain", low=0.0, high=1e5)
    kd_rad_per_m: float = param(100.0, unit="rad/s/(m/s)",
                                doc="derivative gain", low=0.0, high=1e5)
    integral_zone_m: float = param(0.25, unit="m", doc="integrate only while |e| <= this; "
                                   "0 = everywhere", low=0.0, high=1e3)
    integral_limit_rad_s: float = param(150.0, unit="rad/s",
                                        doc="bound on |i part|", low=0.0, high=1e4)
    rate_cutoff_hz: float = param(10.0, unit="Hz", doc="altitude-rate low-pass cutoff; 0 = off",
                                  low=0.0, high=1e4)

    def __post_init__(self) -> None:
        validate(self)


class PID(_AltitudeController):
    """PID; the integrator is frozen while the command saturates (the
    unclamped command is outside the rotor limits), so it cannot wind up
    during a climb at full speed, and outside ``integral_zone_m``. The
    integral uses the stamps of consecutive valid updates (repeated or
    out-of-order stamps add nothing)."""

    def __init__(self, params: Optional[PIDParams] = None,
                 quad: Optional[QuadParams] = None) -> None:
        self.params = params if params is not None else PIDParams()
        super().__init__(quad, self.params.rate_cutoff_hz)
        self.integral_rad_s = 0.0
        self._t_last: Optional[float] = None

    def reset(self) -> None:
        super().reset()
        self.integral_rad_s = 0.0
        self._t_last = None

    def _parts(self, t_s, e, edot):
        p = self.params
        return p.kp_rad_s_per_m * e, p.kd_rad_per_m * edot, self.integral_rad_s

    def _after(self, t_s, e, saturated):
        t_last = self._t_last
        if t_last is not None and t_s <= t_last:
            return  # repeated or out-of-order stamp: no time has passed
        self._t_last = t_s
        if t_last is None or saturated:
            return  # conditional integration: frozen while saturated
        zone = self.params.integral_zone_m
        if zone > 0.0 and abs(e) > zone:
            return
        lim = self.params.integral_limit_rad_s
        i = self.integral_rad_s + self.params.ki_rad_s2_per_m * e * (t_s - t_last)
        if math.isnan(i):
            return  # 0 * inf on absurd input: keep the integral
        self.integral_rad_s = -lim if i < -lim else lim if i > lim else i


def make_controller(kind: str, params: Any = None, quad: Optional[QuadParams] = None,
                    **overrides: Any) -> _AltitudeController:
    """Controller ``kind`` ('fuzzy_pd', 'pd', 'pid') from a params dataclass,
    a YAML-like mapping, or keyword overrides (e.g. ``preset='corke'``)."""
    classes: dict[str, tuple[Any, Any]] = {"fuzzy_pd": (FuzzyPD, FuzzyPDParams), "pd": (PD, PDParams),
                                           "pid": (PID, PIDParams)}
    if kind not in classes:
        raise ValueError(f"controller kind {kind!r} is not one of {CONTROLLER_KINDS}")
    cls, pcls = classes[kind]
    if params is None or isinstance(params, Mapping):
        values = dict(params or {})
        values.update(overrides)
        params = from_mapping(pcls, values)
    elif not isinstance(params, pcls):
        raise ValueError(f"controller {kind!r} needs {pcls.__name__}, got {type(params).__name__}")
    elif overrides:
        params = dataclasses.replace(params, **overrides)
    return cls(params, quad)
