"""Metrics of a position-mode run (issue 18; ROS-free, numpy).

A run is given as arrays of its samples (what
:class:`~.position_flight.PositionTrace` holds): times ``t_s`` (n,), the
position and its setpoint ``position_enu_m``, ``setpoint_enu_m`` (n, 3) [m],
the attitude ``euler_rad`` (n, 3) (REP 103 roll, pitch, yaw), and
``saturated`` (n,) (a rotor command at a limit).

The definitions of every number are in :data:`DEFINITIONS`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["PositionMetrics", "position_metrics", "evaluate_position", "window_start_s",
           "tilt_rad", "settling_time_s", "setpoint_changes", "PositionStep", "COLUMNS",
           "HOLD_FROM_S", "SETTLE_BAND", "DEFINITIONS"]

#: The hold window starts here at the latest [s] (mission time).
HOLD_FROM_S = 10.0
#: Settling band, as a fraction of the step size.
SETTLE_BAND = 0.02
GROUND_M = 0.05       # "back on the ground" [m]
AIRBORNE_M = 0.5      # "had climbed" [m]

#: What each number of :class:`PositionMetrics` means.
DEFINITIONS = """\
the position error is the 3D distance
``|setpoint - position|`` [m]. Its RMS and maximum are taken over the *hold
window*, from :func:`window_start_s` (the earlier of 10 s, when every
controller has finished the climb to 8 m from the ground, and the first
disturbance or setpoint step of the scenario) to the end. Tilt, the angle of
the body z axis from the vertical, ``acos(cos(roll) cos(pitch))``, and the
share of samples at a rotor limit are taken over the whole mission.
Settling (scenarios with a ``position_step``): the time from the step to
the last (interpolated) entry into the band ``|error| <= 2 %`` of the step
size, nan if outside it at the end. A run has ``crashed`` if a sample is not
finite, the tilt passes 90 deg, or the vehicle is back on the ground
(altitude <= 5 cm) after it had climbed above 0.5 m. A setpoint the controller
flew to that is not the scenario's (published by hand mid-run, read from the
trace's setpoint columns) ends the error and settling numbers at its first
change, and each such change gets its own settling time (band 2 % of the
change's size) until the next; tilt, rotor limit and crash stay whole-mission.
"""

#: (attribute, column header) of the summary table, in order.
COLUMNS = (("rms_position_error_m", "rms position error [m]"),
           ("max_position_error_m", "max position error [m]"),
           ("max_tilt_deg", "max tilt [deg]"),
           ("settling_s", "settling [s]"),
           ("rotor_limit_pct", "rotor limit [%]"))


@dataclasses.dataclass(frozen=True)
class PositionStep:
    """A setpoint change during a run that the scenario did not make, and its settling."""

    t_s: float                    # when the controller flew to the new setpoint [s]
    from_enu_m: tuple             # the setpoint before (x, y, z) [m]
    to_enu_m: tuple               # the setpoint after (x, y, z) [m]
    settling_s: float             # from t_s into 2 % of the change's size; nan if not settled
    final_error_m: float          # |error| at the segment's last sample [m]


@dataclasses.dataclass(frozen=True)
class PositionMetrics:
    """The numbers of one position-mode run (see the module doc)."""

    rms_position_error_m: float   # over the hold window [m]
    max_position_error_m: float   # over the hold window [m]
    max_tilt_deg: float           # whole mission [deg]
    settling_s: float             # after the step [s]; nan without a step or if not settled
    rotor_limit_pct: float        # share of samples at a rotor limit, whole mission [%]
    crashed: bool
    window_start_s: float         # start of the hold window [s]
    final_error_m: float          # |error| at the last sample [m]
    later: tuple = ()             # PositionStep per setpoint change not the scenario's


def tilt_rad(euler_rad: ArrayLike) -> np.ndarray:
    """Angle between the body z axis and the vertical, per sample [rad]."""
    e = np.asarray(euler_rad, dtype=float).reshape(-1, 3)
    c = np.clip(np.cos(e[:, 0]) * np.cos(e[:, 1]), -1.0, 1.0)
    return np.arccos(c)


def settling_time_s(t_s: ArrayLike, error_m: ArrayLike, start_s: float, band_m: float) -> float:
    """Time from ``start_s`` to the last entry into ``error <= band_m``
    (linearly interpolated between the bracketing samples) [s]; 0 if the
    error never leaves the band from ``start_s`` on, nan if it is outside
    at the last sample."""
    t = np.asarray(t_s, dtype=float)
    e = np.asarray(error_m, dtype=float)
    keep = t >= start_s
    t, e = t[keep], e[keep]
    if len(t) == 0 or not np.all(np.isfinite(e)) or e[-1] > band_m:
        return math.nan
    out = np.flatnonzero(e > band_m)
    if len(out) == 0:
        return 0.0
    i = int(out[-1])                      # last sample outside; i + 1 is inside
    f = (e[i] - band_m) / (e[i] - e[i + 1])
    return float(t[i] + f * (t[i + 1] - t[i]) - start_s)


def position_metrics(t_s: ArrayLike, position_enu_m: ArrayLike, setpoint_enu_m: ArrayLike,
                     euler_rad: ArrayLike, saturated: ArrayLike, *, window_start_s: float,
                     step_start_s: Optional[float] = None, step_size_m: float = 0.0,
                     settle_band: float = SETTLE_BAND) -> PositionMetrics:
    """The metrics of one run (see the module doc).

    Parameters
    ----------
    t_s : (n,) sample times [s], increasing.
    position_enu_m, setpoint_enu_m : (n, 3) position and setpoint (ENU) [m].
    euler_rad : (n, 3) roll, pitch, yaw [rad].
    saturated : (n,) True where a rotor command is at a limit.
    window_start_s : start of the hold window [s].
    step_start_s, step_size_m : the setpoint step (None: no settling).
    settle_band : settling band as a fraction of ``step_size_m``.
    """
    t = np.asarray(t_s, dtype=float)
    p = np.asarray(position_enu_m, dtype=float).reshape(-1, 3)
    sp = np.asarray(setpoint_enu_m, dtype=float).reshape(-1, 3)
    if not (len(t) == len(p) == len(sp)) or len(t) < 2:
        raise ValueError(f"t_s, position_enu_m, setpoint_enu_m: need n >= 2 samples of each, got "
                         f"{len(t)}, {len(p)}, {len(sp)}")
    err = np.linalg.norm(sp - p, axis=1)
    tilt = tilt_rad(euler_rad)
    sat = np.asarray(saturated, dtype=bool)
    win = t >= window_start_s
    if not win.any():
        raise ValueError(f"window_start_s = {window_start_s:g} s: after the last sample")
    ew = err[win]
    finite = bool(np.all(np.isfinite(p)) and np.all(np.isfinite(tilt)))
    rms = float(np.sqrt(np.mean(ew ** 2))) if finite else math.inf
    mx = float(np.max(ew)) if finite else math.inf
    max_tilt = float(np.degrees(np.max(tilt))) if finite else math.inf
    z = p[:, 2]
    up = np.flatnonzero(z > AIRBORNE_M)
    landed = bool(len(up) and np.any(z[up[0]:] <= GROUND_M))
    crashed = (not finite) or max_tilt > 90.0 or landed
    settle = math.nan
    if step_start_s is not None and step_size_m > 0.0:
        settle = settling_time_s(t, err, step_start_s, settle_band * step_size_m)
    return PositionMetrics(rms_position_error_m=rms, max_position_error_m=mx,
                           max_tilt_deg=max_tilt, settling_s=settle,
                           rotor_limit_pct=float(100.0 * np.mean(sat)), crashed=bool(crashed),
                           window_start_s=float(window_start_s), final_error_m=float(err[-1]))


def window_start_s(scenario) -> float:
    """Start of the hold window of ``scenario`` (see the module doc) [s]."""
    events = [HOLD_FROM_S]
    if scenario.gust is not None:
        events.append(scenario.gust.start_s)
    if scenario.turbulence is not None:
        events.append(scenario.turbulence.start_s)
    if scenario.position_step is not None:
        events.append(scenario.position_step.start_s)
    return float(min(min(events), scenario.duration_s))


def setpoint_changes(t_s: ArrayLike, setpoint_enu_m: ArrayLike, scenario) -> list[tuple]:
    """(time [s], from (x, y, z), to (x, y, z)) of each change of the setpoint columns
    that is not the scenario's own step (its time, within half a sample, and offset)."""
    t = np.asarray(t_s, dtype=float)
    sp = np.asarray(setpoint_enu_m, dtype=float).reshape(-1, 3)
    st = scenario.position_step
    half_dt = 0.5 * float(np.min(np.diff(t))) if len(t) > 1 else 0.0
    out = []
    for i in np.flatnonzero(np.any(sp[1:] != sp[:-1], axis=1)) + 1:
        if not (np.all(np.isfinite(sp[i])) and np.all(np.isfinite(sp[i - 1]))):
            continue
        ours = (st is not None and abs(t[i] - st.start_s) <= half_dt
                and np.allclose(sp[i] - sp[i - 1], st.offset_m, rtol=0.0, atol=1e-9))
        if not ours:
            out.append((float(t[i]), tuple(map(float, sp[i - 1])), tuple(map(float, sp[i]))))
    return out


def evaluate_position(trace, scenario) -> PositionMetrics:
    """:func:`position_metrics` of a PositionTrace flying ``scenario``, with the
    setpoint changes that are not the scenario's measured apart (see the module doc)."""
    st = scenario.position_step
    setpoint = getattr(trace, "setpoint_enu_m", None)
    setpoint = trace.setpoint if setpoint is None else setpoint
    t = np.asarray(trace.t_s, dtype=float)
    p = np.asarray(trace.position_enu_m, dtype=float).reshape(-1, 3)
    sp = np.asarray(setpoint, dtype=float).reshape(-1, 3)
    euler, sat = np.asarray(trace.euler_rad), np.asarray(trace.saturated)
    start = window_start_s(scenario)
    step_start = None if st is None else st.start_s
    step_size = 0.0 if st is None else math.hypot(*st.offset_m)
    whole = position_metrics(t, p, sp, euler, sat, window_start_s=start,
                             step_start_s=step_start, step_size_m=step_size)
    changes = setpoint_changes(t, sp, scenario)
    if not changes:
        return whole
    before = t < changes[0][0]
    rms = mx = settle = math.nan  # the hold window begins after the first change
    if before.sum() >= 2 and np.any(t[before] >= start):
        cut = position_metrics(t[before], p[before], sp[before], euler[before], sat[before],
                               window_start_s=start, step_start_s=step_start, step_size_m=step_size)
        rms, mx, settle = cut.rms_position_error_m, cut.max_position_error_m, cut.settling_s
    err = np.linalg.norm(sp - p, axis=1)
    later = []
    for i, (t_c, a, b) in enumerate(changes):
        until = changes[i + 1][0] if i + 1 < len(changes) else math.inf
        seg = (t >= t_c) & (t < until)
        band = SETTLE_BAND * math.dist(a, b)
        later.append(PositionStep(t_c, a, b, settling_time_s(t[seg], err[seg], t_c, band),
                                  float(err[seg][-1])))
    return dataclasses.replace(whole, later=tuple(later), rms_position_error_m=rms,
                               max_position_error_m=mx, settling_s=settle)
