"""Step-response and disturbance-rejection metrics of an altitude trace (ROS-free, numpy).

Three functions, all pure and independent of ROS:

* :func:`step_metrics` -- rise time, settling time, overshoot, peak,
  steady-state error, IAE and ITAE of the response to a setpoint step;
* :func:`disturbance_metrics` -- peak deviation, recovery time and IAE of a
  hover disturbed over a time window (e.g. a wind gust);
* :func:`time_optimal_climb_s` -- the bang-bang lower bound on the time of a
  rest-to-rest altitude change under the rotor-speed limits.

Conventions (close to ``control.step_info`` of python-control, but with
linear interpolation between samples instead of "first sample at/after"):

* Traces are given as sample times ``t`` [s], shape (N,), strictly increasing,
  and altitudes ``y`` [m], shape (N,), all finite, N >= 2.
* Threshold crossings (rise levels, entry into a band) are interpolated
  linearly between the two samples that bracket them; extremal values
  (peak, overshoot, peak deviation) are taken from the samples.
* Integrals (IAE, ITAE, mean errors) use the trapezoidal rule on the samples,
  with the integrand interpolated linearly at interval ends that fall between
  samples.
* Times that cannot be determined from the trace (a level never reached, a
  band not re-entered by the end) are ``nan``, never an exception.
* Invalid arguments raise :class:`ValueError` whose message starts with the
  name of the offending argument.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["StepMetrics", "DisturbanceMetrics", "step_metrics", "disturbance_metrics",
           "time_optimal_climb_s", "STEP_DEFINITIONS", "DISTURBANCE_DEFINITIONS"]

#: Fraction of the trace duration (from ``t_start``) averaged for the steady-state error.
STEADY_STATE_WINDOW_FRACTION = 0.05

STEP_DEFINITIONS = """\
Step response from `initial` to `setpoint`, evaluated on the normalised trace
x = (y - initial) / (setpoint - initial), so a step down behaves like a step up.
Times are measured from t_start (default: the first sample); samples before
t_start are ignored (a sample is interpolated at t_start if it falls between samples).
rise_time_s: time from the first crossing of x = rise_low to the first crossing
  of x = rise_high (default 10 % -> 90 %), crossings interpolated linearly [s];
  nan if either level is never reached.
settling_time_s: interpolated time of the last entry into the band
  |x - 1| <= settle_band (a fraction of the step size), from t_start [s];
  0 if the trace never leaves the band, nan if it is outside the band at the end.
overshoot_pct: 100 * max(0, max(x) - 1) over the samples [% of the step].
peak_m: y at the sample of maximum x (the lowest y for a step down) [m].
peak_time_s: time of that sample from t_start [s].
steady_state_error_m: setpoint - y, time-weighted mean over the last 5 % of the
  duration from t_start to the last sample [m] (signed).
iae: integral of |setpoint - y| dt from t_start, trapezoidal [m s].
itae: integral of (t - t_start) |setpoint - y| dt from t_start, trapezoidal [m s^2].
"""

DISTURBANCE_DEFINITIONS = """\
Hover at `setpoint` disturbed over [disturbance_start_s, disturbance_end_s];
deviation e = y - setpoint (positive = above the setpoint). Only samples at or
after disturbance_start_s are considered.
peak_deviation_m: max |e| over the samples from the disturbance start to the end of the trace [m].
peak_deviation_signed_m: e at that sample [m].
peak_time_after_start_s: time of that sample after disturbance_start_s [s].
recovery_time_s: time from disturbance_end_s to the last (interpolated) entry
  into the band |e| <= band_m, i.e. the end of the last excursion [s];
  0 if the trace never left the band or was back in it for good by the
  disturbance end; nan if it is outside the band at the end of the trace.
left_band: True if any sample from the disturbance start on has |e| > band_m.
iae_during_m_s: integral of |e| dt over [disturbance_start_s, disturbance_end_s] [m s].
iae_after_m_s: integral of |e| dt from disturbance_end_s to the last sample [m s].
"""


@dataclasses.dataclass(frozen=True)
class StepMetrics:
    """Metrics of a step response (see :data:`STEP_DEFINITIONS`).

    Attributes
    ----------
    rise_time_s : float
        Time from the ``rise_low`` to the ``rise_high`` crossing [s]; nan if not reached.
    settling_time_s : float
        Last entry into the settling band, from ``t_start`` [s]; 0 if never left,
        nan if outside at the end.
    overshoot_pct : float
        Overshoot beyond the setpoint [% of the step size], >= 0.
    peak_m : float
        Altitude at the extreme sample in the step direction [m].
    peak_time_s : float
        Time of that sample from ``t_start`` [s].
    steady_state_error_m : float
        ``setpoint - y`` averaged over the last 5 % of the duration [m].
    iae : float
        Integral of the absolute error [m s].
    itae : float
        Integral of the time-weighted absolute error [m s^2].
    definitions : str
        Text definitions of all fields (not part of ``repr`` or equality).
    """

    rise_time_s: float
    settling_time_s: float
    overshoot_pct: float
    peak_m: float
    peak_time_s: float
    steady_state_error_m: float
    iae: float
    itae: float
    definitions: str = dataclasses.field(default=STEP_DEFINITIONS, repr=False, compare=False)


@dataclasses.dataclass(frozen=True)
class DisturbanceMetrics:
    """Metrics of a disturbed hover (see :data:`DISTURBANCE_DEFINITIONS`).

    Attributes
    ----------
    peak_deviation_m : float
        Largest ``|y - setpoint|`` from the disturbance start on [m].
    peak_deviation_signed_m : float
        ``y - setpoint`` at that sample [m] (positive = above the setpoint).
    peak_time_after_start_s : float
        Time of that sample after the disturbance start [s].
    recovery_time_s : float
        Time from the disturbance end to the last entry into the band [s];
        0 if not outside the band after the end, nan if not recovered.
    left_band : bool
        Whether the trace left the band from the disturbance start on.
    iae_during_m_s : float
        Integral of ``|y - setpoint|`` during the disturbance [m s].
    iae_after_m_s : float
        Integral of ``|y - setpoint|`` from the disturbance end to the last sample [m s].
    definitions : str
        Text definitions of all fields (not part of ``repr`` or equality).
    """

    peak_deviation_m: float
    peak_deviation_signed_m: float
    peak_time_after_start_s: float
    recovery_time_s: float
    left_band: bool
    iae_during_m_s: float
    iae_after_m_s: float
    definitions: str = dataclasses.field(default=DISTURBANCE_DEFINITIONS, repr=False,
                                         compare=False)


# --------------------------------------------------------------------------- validation

def _finite(name: str, value) -> float:
    """``value`` as a float; ValueError naming ``name`` unless a finite real number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return float(value)


def _trace(t: ArrayLike, y: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
    """Validated float copies of a trace: 1-D, same length, >= 2 samples,
    finite, ``t`` strictly increasing."""
    arrays = []
    for name, v in (("t", t), ("y", y)):
        try:
            a = np.array(v, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be a 1-D array of real numbers ({exc})") from None
        if a.ndim != 1:
            raise ValueError(f"{name} must be 1-D, got shape {a.shape}")
        arrays.append(a)
    ta, ya = arrays
    if ta.size != ya.size:
        raise ValueError(f"t and y must have the same length, got {ta.size} and {ya.size}")
    if ta.size < 2:
        raise ValueError(f"t must have at least 2 samples, got {ta.size}")
    if not np.all(np.isfinite(ta)):
        raise ValueError("t must be finite")
    if not np.all(np.diff(ta) > 0.0):
        raise ValueError("t must be strictly increasing")
    if not np.all(np.isfinite(ya)):
        raise ValueError("y must be finite")
    return ta, ya


# --------------------------------------------------------------------------- helpers

def _integral(t: np.ndarray, f: np.ndarray, a: float, b: float) -> float:
    """Trapezoidal integral over [a, b] (inside [t[0], t[-1]]) of the
    piecewise-linear interpolant of the samples ``f(t)``."""
    if b <= a:
        return 0.0
    inner = t[(t > a) & (t < b)]
    grid = np.concatenate(([a], inner, [b]))
    vals = np.interp(grid, t, f)
    return float(np.sum(0.5 * (vals[1:] + vals[:-1]) * np.diff(grid)))


def _first_crossing(t: np.ndarray, x: np.ndarray, level: float) -> float:
    """Interpolated time at which ``x`` first reaches ``level`` from below
    (``t[0]`` if it starts at or above it); nan if never."""
    idx = np.flatnonzero(x >= level)
    if idx.size == 0:
        return math.nan
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    frac = (level - x[i - 1]) / (x[i] - x[i - 1])
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def _last_entry(t: np.ndarray, e: np.ndarray, half_width: float,
                first: int = 0) -> Optional[float]:
    """Interpolated time of the last entry of ``e[first:]`` into
    ``|e| <= half_width``: None if never outside, nan if outside at the end."""
    outside = np.flatnonzero(np.abs(e[first:]) > half_width)
    if outside.size == 0:
        return None
    j = first + int(outside[-1])
    if j == e.size - 1:
        return math.nan
    level = half_width if e[j] > 0.0 else -half_width
    frac = (level - e[j]) / (e[j + 1] - e[j])
    return float(t[j] + frac * (t[j + 1] - t[j]))


# --------------------------------------------------------------------------- step response

def step_metrics(t: ArrayLike, y: ArrayLike, *, initial: float, setpoint: float,
                 rise_low: float = 0.1, rise_high: float = 0.9, settle_band: float = 0.02,
                 t_start: Optional[float] = None) -> StepMetrics:
    """Metrics of the response ``y(t)`` to a setpoint step ``initial -> setpoint``.

    The trace is normalised to ``x = (y - initial) / (setpoint - initial)``
    (0 before the step, 1 at the setpoint), so steps down and steps from a
    non-zero altitude are handled like a 0 -> 1 step. Definitions of every
    field are in :data:`STEP_DEFINITIONS` (also ``result.definitions``).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], finite and strictly increasing, N >= 2.
    y : array_like, shape (N,)
        Altitude samples [m], finite.
    initial : float
        Altitude before the step [m].
    setpoint : float
        Commanded altitude after the step [m], different from ``initial``.
    rise_low, rise_high : float, optional
        Rise-time levels as fractions of the step, ``0 <= rise_low < rise_high <= 1``
        (default 0.1 and 0.9).
    settle_band : float, optional
        Half-width of the settling band as a fraction of the step size,
        ``0 < settle_band < 1`` (default 0.02, i.e. 2 %).
    t_start : float, optional
        Time of the step [s], ``t[0] <= t_start < t[-1]``; default ``t[0]``.
        Earlier samples are ignored; if ``t_start`` falls between two samples,
        a sample is interpolated linearly at ``t_start``. All reported times
        are measured from ``t_start``.

    Returns
    -------
    StepMetrics
        ``rise_time_s`` [s], ``settling_time_s`` [s], ``overshoot_pct`` [%],
        ``peak_m`` [m], ``peak_time_s`` [s], ``steady_state_error_m`` [m],
        ``iae`` [m s], ``itae`` [m s^2]. Levels never reached give nan.

    Raises
    ------
    ValueError
        If an argument is invalid; the message starts with its name.

    Notes
    -----
    Compared with ``control.step_info(y, t, yfinal=setpoint)`` (for
    ``initial = 0`` and ``t[0] = 0``): overshoot, peak and peak time are
    identical (sample based); rise and settling times here are interpolated
    crossings, whereas ``step_info`` uses the first sample at/after each
    crossing, so they differ by less than one sample interval.
    """
    t_arr, y_arr = _trace(t, y)
    initial = _finite("initial", initial)
    setpoint = _finite("setpoint", setpoint)
    if setpoint == initial:
        raise ValueError(f"setpoint must differ from initial (zero step), got {setpoint!r}")
    rise_low = _finite("rise_low", rise_low)
    if not 0.0 <= rise_low < 1.0:
        raise ValueError(f"rise_low must be in [0, 1), got {rise_low!r}")
    rise_high = _finite("rise_high", rise_high)
    if not rise_low < rise_high <= 1.0:
        raise ValueError(f"rise_high must be in (rise_low, 1] = ({rise_low!r}, 1], "
                         f"got {rise_high!r}")
    settle_band = _finite("settle_band", settle_band)
    if not 0.0 < settle_band < 1.0:
        raise ValueError(f"settle_band must be in (0, 1) (a fraction of the step), "
                         f"got {settle_band!r}")
    if t_start is None:
        t0 = float(t_arr[0])
    else:
        t0 = _finite("t_start", t_start)
        if not t_arr[0] <= t0 < t_arr[-1]:
            raise ValueError(f"t_start must be in [t[0], t[-1]) = [{t_arr[0]!r}, {t_arr[-1]!r}), "
                             f"got {t0!r}")

    # Keep the samples from t_start on, with an interpolated one at t_start.
    k = int(np.searchsorted(t_arr, t0, side="left"))
    if t_arr[k] == t0:
        ts, ys = t_arr[k:], y_arr[k:]
    else:
        ts = np.concatenate(([t0], t_arr[k:]))
        ys = np.concatenate(([np.interp(t0, t_arr, y_arr)], y_arr[k:]))
    tau = ts - t0                                   # time since the step [s]
    step = setpoint - initial
    x = (ys - initial) / step                       # normalised response
    err = setpoint - ys                             # tracking error [m]

    t_lo = _first_crossing(tau, x, rise_low)
    t_hi = _first_crossing(tau, x, rise_high)
    rise = t_hi - t_lo                              # nan if either is nan

    entry = _last_entry(tau, x - 1.0, settle_band)
    settling = 0.0 if entry is None else entry

    i_pk = int(np.argmax(x))
    overshoot = max(0.0, float(x[i_pk]) - 1.0) * 100.0

    duration = float(tau[-1])
    a = duration - STEADY_STATE_WINDOW_FRACTION * duration
    sse = _integral(tau, err, a, duration) / (duration - a)

    abs_err = np.abs(err)
    dtau = np.diff(tau)
    iae = float(np.sum(0.5 * (abs_err[1:] + abs_err[:-1]) * dtau))
    w = tau * abs_err
    itae = float(np.sum(0.5 * (w[1:] + w[:-1]) * dtau))

    return StepMetrics(rise_time_s=float(rise), settling_time_s=float(settling),
                       overshoot_pct=overshoot, peak_m=float(ys[i_pk]),
                       peak_time_s=float(tau[i_pk]), steady_state_error_m=float(sse),
                       iae=iae, itae=itae)


# --------------------------------------------------------------------------- disturbance

def disturbance_metrics(t: ArrayLike, y: ArrayLike, *, setpoint: float,
                        disturbance_start_s: float, disturbance_end_s: float,
                        band_m: float) -> DisturbanceMetrics:
    """Disturbance-rejection metrics of a hover at ``setpoint``.

    The disturbance (e.g. a gust) acts over ``[disturbance_start_s,
    disturbance_end_s]``; the deviation is ``e = y - setpoint`` and only the
    samples from the disturbance start on are considered. Definitions of
    every field are in :data:`DISTURBANCE_DEFINITIONS`.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], finite and strictly increasing, N >= 2.
    y : array_like, shape (N,)
        Altitude samples [m], finite.
    setpoint : float
        Hover altitude [m].
    disturbance_start_s, disturbance_end_s : float
        Disturbance window [s], ``t[0] <= start <= end <= t[-1]``.
    band_m : float
        Half-width of the recovery band around the setpoint [m], > 0.

    Returns
    -------
    DisturbanceMetrics
        ``peak_deviation_m`` [m], ``peak_deviation_signed_m`` [m],
        ``peak_time_after_start_s`` [s], ``recovery_time_s`` [s] (nan if not
        back in the band at the end), ``left_band`` (bool),
        ``iae_during_m_s`` [m s], ``iae_after_m_s`` [m s].

    Raises
    ------
    ValueError
        If an argument is invalid; the message starts with its name.
    """
    t_arr, y_arr = _trace(t, y)
    setpoint = _finite("setpoint", setpoint)
    start = _finite("disturbance_start_s", disturbance_start_s)
    if not t_arr[0] <= start <= t_arr[-1]:
        raise ValueError(f"disturbance_start_s must be in [t[0], t[-1]] = "
                         f"[{t_arr[0]!r}, {t_arr[-1]!r}], got {start!r}")
    end = _finite("disturbance_end_s", disturbance_end_s)
    if not start <= end <= t_arr[-1]:
        raise ValueError(f"disturbance_end_s must be in [disturbance_start_s, t[-1]] = "
                         f"[{start!r}, {t_arr[-1]!r}], got {end!r}")
    band = _finite("band_m", band_m)
    if band <= 0.0:
        raise ValueError(f"band_m must be > 0 m, got {band!r}")

    e = y_arr - setpoint
    k = int(np.searchsorted(t_arr, start, side="left"))   # first sample at/after the start
    i_pk = k + int(np.argmax(np.abs(e[k:])))

    entry = _last_entry(t_arr, e, band, first=k)
    left = entry is not None
    if entry is None:
        recovery = 0.0
    elif math.isnan(entry):
        recovery = math.nan                                  # outside the band at the end
    else:
        recovery = max(0.0, entry - end)

    abs_e = np.abs(e)
    return DisturbanceMetrics(
        peak_deviation_m=float(abs_e[i_pk]),
        peak_deviation_signed_m=float(e[i_pk]),
        peak_time_after_start_s=float(t_arr[i_pk] - start),
        recovery_time_s=float(recovery),
        left_band=bool(left),
        iae_during_m_s=_integral(t_arr, abs_e, start, end),
        iae_after_m_s=_integral(t_arr, abs_e, end, float(t_arr[-1])),
    )


# --------------------------------------------------------------------------- time-optimal bound

def time_optimal_climb_s(distance_m: float, mass_kg: float, thrust_coeff: float,
                         min_rotor_speed_rad_s: float, max_rotor_speed_rad_s: float,
                         gravity_m_s2: float = 9.81) -> float:
    """Minimum time [s] of a rest-to-rest vertical move of ``distance_m``.

    A lower bound for any altitude controller under the rotor-speed limits
    (point mass, four equal rotors with thrust ``b w^2`` each, no drag, no
    motor lag).

    Parameters
    ----------
    distance_m : float
        Altitude change [m], either sign (a descent takes the same time).
    mass_kg : float
        Vehicle mass [kg], > 0.
    thrust_coeff : float
        Rotor thrust coefficient ``b`` [N s^2/rad^2] (thrust ``b w^2`` per rotor), > 0.
    min_rotor_speed_rad_s, max_rotor_speed_rad_s : float
        Rotor-speed limits [rad/s], ``0 <= min < max``.
    gravity_m_s2 : float, optional
        Gravitational acceleration [m/s^2], > 0 (default 9.81).

    Returns
    -------
    float
        ``T = sqrt(2 |d| (1/a_up + 1/a_dn))`` [s]; 0 for ``distance_m = 0``.

    Raises
    ------
    ValueError
        If an argument is invalid (message starts with its name), if
        ``4 b wmax^2 <= m g`` (cannot climb: ``max_rotor_speed_rad_s``) or
        ``4 b wmin^2 >= m g`` (cannot brake/descend: ``min_rotor_speed_rad_s``).

    Notes
    -----
    With all rotors at the limits, the extreme vertical accelerations are

        a_up = 4 b wmax^2 / m - g   (full thrust),
        a_dn = g - 4 b wmin^2 / m   (minimum thrust).

    By Pontryagin's principle the time-optimal rest-to-rest move of a double
    integrator with bounded acceleration is bang-bang with one switch. For a
    climb: accelerate at ``a_up`` for ``t1``, then decelerate at ``a_dn`` for
    ``t2``. Rest at the end requires ``v = a_up t1 = a_dn t2``, and the
    distance is the area of the velocity triangle,

        d = v (t1 + t2) / 2 = (v^2 / 2) (1/a_up + 1/a_dn).

    With ``T = t1 + t2 = v (1/a_up + 1/a_dn)``, eliminating ``v`` gives

        T^2 = 2 d (1/a_up + 1/a_dn),   t1 = T a_dn / (a_up + a_dn).

    A descent swaps the phases (minimum thrust first, then full thrust) and
    gives the same ``T``. Example: m = 4 kg, b = 1.2953e-5, w in [700, 1000]
    rad/s gives a_up = 3.143 m/s^2, a_dn = 3.463 m/s^2 and T = 1.102 s for
    1 m, 3.116 s for 8 m.
    """
    d = _finite("distance_m", distance_m)
    m = _finite("mass_kg", mass_kg)
    if m <= 0.0:
        raise ValueError(f"mass_kg must be > 0 kg, got {m!r}")
    b = _finite("thrust_coeff", thrust_coeff)
    if b <= 0.0:
        raise ValueError(f"thrust_coeff must be > 0, got {b!r}")
    w_min = _finite("min_rotor_speed_rad_s", min_rotor_speed_rad_s)
    if w_min < 0.0:
        raise ValueError(f"min_rotor_speed_rad_s must be >= 0 rad/s, got {w_min!r}")
    w_max = _finite("max_rotor_speed_rad_s", max_rotor_speed_rad_s)
    if w_max <= w_min:
        raise ValueError(f"max_rotor_speed_rad_s must be > min_rotor_speed_rad_s = {w_min!r}, "
                         f"got {w_max!r}")
    g = _finite("gravity_m_s2", gravity_m_s2)
    if g <= 0.0:
        raise ValueError(f"gravity_m_s2 must be > 0 m/s^2, got {g!r}")
    a_up = 4.0 * b * w_max ** 2 / m - g
    if a_up <= 0.0:
        raise ValueError(f"max_rotor_speed_rad_s = {w_max!r} cannot climb: full thrust "
                         f"4 b w^2 = {4.0 * b * w_max ** 2:.4g} N <= m g = {m * g:.4g} N")
    a_dn = g - 4.0 * b * w_min ** 2 / m
    if a_dn <= 0.0:
        raise ValueError(f"min_rotor_speed_rad_s = {w_min!r} cannot brake a climb: minimum "
                         f"thrust 4 b w^2 = {4.0 * b * w_min ** 2:.4g} N >= m g = {m * g:.4g} N")
    if d == 0.0:
        return 0.0
    return math.sqrt(2.0 * abs(d) * (1.0 / a_up + 1.0 / a_dn))
