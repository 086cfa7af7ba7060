"""Gust requests (ROS-free): an untrusted request (service call, parameter) made a
profile by :func:`make_gust`, or refused with :class:`GustRequestError` naming the
field and its range; the bounds are :class:`GustLimits`; :func:`describe` says a
profile in one line for logs and service replies."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional, Sequence

import numpy as np

from quad_sim.spec import param, validate
from quad_sim.wind.profiles import GUST_SHAPES, ConstantGust, Gust, OneMinusCosineGust, Vec3, WindProfile


@dataclasses.dataclass(frozen=True)
class GustLimits:
    """Bounds on what a gust request may ask for (and on the summed wind)."""

    max_gust_speed_m_s: float = param(
        20.0, unit="m/s", low=0.1, high=100.0,
        doc="largest wind speed of one gust, in any direction, and the clip of each ENU component "
            "of the summed wind")
    max_gust_duration_s: float = param(
        60.0, unit="s", low=0.01, high=3600.0, doc="longest gust a request may ask for")
    max_start_delay_s: float = param(
        3600.0, unit="s", low=0.0, high=86400.0,
        doc="latest a requested gust may start, counted from the request time")
    max_active_gusts: int = param(
        16, unit="-", low=1, high=1000,
        doc="most gusts a WindField holds at once (bounds memory and per-step cost); the "
            "turbulence has a slot of its own")

    def __post_init__(self) -> None:
        validate(self)


class GustRequestError(ValueError):
    """A gust request was refused. ``field`` names the offending input."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


def _request_number(field: str, value: Any, unit: str, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise GustRequestError(field, f"{field}: expected a number [{unit}], got {value!r}; "
                                      f"allowed {allowed}")
    value = float(value)
    if math.isnan(value):
        raise GustRequestError(field, f"{field} is NaN; allowed {allowed}")
    if math.isinf(value):
        raise GustRequestError(field, f"{field} is {value!r} (not finite); allowed {allowed}")
    return value


def _request_direction(direction_enu: Any) -> Optional[Vec3]:
    """The unit vector of a requested direction; None for the zero vector (vertical)."""
    allowed = "3 finite numbers, ENU; [0, 0, 0] = vertical"
    try:
        items = [direction_enu[i] for i in range(len(direction_enu))]
    except TypeError:
        raise GustRequestError("direction_enu", f"direction_enu: expected {allowed}, "
                                                f"got {direction_enu!r}") from None
    if len(items) != 3:
        raise GustRequestError("direction_enu", f"direction_enu: expected {allowed}, "
                                                f"got {len(items)} numbers")
    d = [_request_number(f"direction_enu[{i}]", c, "-", allowed) for i, c in enumerate(items)]
    scale = max(abs(c) for c in d)
    if scale == 0.0:
        return None
    d = [c / scale for c in d]          # no overflow or underflow in the norm
    n = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    unit = (d[0] / n, d[1] / n, d[2] / n)
    return None if unit == (0.0, 0.0, 1.0) else unit


def make_gust(speed_m_s: float, duration_s: float, shape: str = "constant",
              start_delay_s: float = 0.0, now_s: float = 0.0,
              limits: Optional[GustLimits] = None,
              direction_enu: Sequence[float] = (0.0, 0.0, 0.0)) -> Gust:
    """Validate a gust request and build its profile.

    Parameters
    ----------
    speed_m_s : float
        Speed [m/s] along ``direction_enu`` (vertical: ENU, positive upward);
        peak speed for ``"one_minus_cosine"``.
        ``|speed_m_s| <= limits.max_gust_speed_m_s``.
    duration_s : float
        Gust length [s], ``0 < duration_s <= limits.max_gust_duration_s``.
    shape : str
        One of :data:`GUST_SHAPES`: ``"constant"`` or ``"one_minus_cosine"``.
    start_delay_s : float
        Delay from ``now_s`` to the gust start [s],
        ``0 <= start_delay_s <= limits.max_start_delay_s``.
    now_s : float
        Current simulation time [s], finite.
    limits : GustLimits, optional
        Defaults to ``GustLimits()``.
    direction_enu : sequence of 3 float
        Direction of the wind, ENU, any length (normalised): the wind is
        ``speed_m_s`` times the unit vector. ``(0, 0, 0)``, the default (what
        a request without a direction gives), is vertical, the paper's gust; so is
        ``(0, 0, c)`` for c > 0. Non-finite entries are refused.

    Returns
    -------
    ConstantGust or OneMinusCosineGust
        Starting at ``now_s + start_delay_s``.

    Raises
    ------
    GustRequestError
        (a ``ValueError``) whose message names the wrong field and its allowed
        range, and whose ``field`` attribute is that field's name. The
        function is pure: a refused request changes nothing.
    """
    lim = GustLimits() if limits is None else limits
    vmax, dmax, delay_max = lim.max_gust_speed_m_s, lim.max_gust_duration_s, lim.max_start_delay_s

    speed_range = f"[-{vmax:g}, {vmax:g}] m/s (max_gust_speed_m_s)"
    speed = _request_number("speed_m_s", speed_m_s, "m/s", speed_range)
    if abs(speed) > vmax:
        raise GustRequestError("speed_m_s", f"speed_m_s = {speed:g} m/s is outside the allowed "
                                            f"range {speed_range}")

    duration_range = f"(0, {dmax:g}] s (max_gust_duration_s)"
    duration = _request_number("duration_s", duration_s, "s", duration_range)
    if duration <= 0.0:
        raise GustRequestError("duration_s", f"duration_s = {duration:g} s must be > 0; "
                                             f"allowed {duration_range}")
    if duration > dmax:
        raise GustRequestError("duration_s", f"duration_s = {duration:g} s is longer than allowed; "
                                             f"allowed {duration_range}")

    delay_range = f"[0, {delay_max:g}] s (max_start_delay_s)"
    delay = _request_number("start_delay_s", start_delay_s, "s", delay_range)
    if delay < 0.0:
        raise GustRequestError("start_delay_s", f"start_delay_s = {delay:g} s would start the gust "
                                                f"in the past; allowed {delay_range}")
    if delay > delay_max:
        raise GustRequestError("start_delay_s", f"start_delay_s = {delay:g} s is too far ahead; "
                                                f"allowed {delay_range}")

    now = _request_number("now_s", now_s, "s", "a finite simulation time")
    start = now + delay
    # Only for absurd clocks (|now_s| >~ 1e17 s): the float window would be empty.
    # (It cannot overflow: duration and delay are bounded far below max float.)
    if start + duration <= start:
        raise GustRequestError("duration_s", f"duration_s = {duration:g} s is below the time "
                                             f"resolution at t = {start!r} s; allowed "
                                             f"{duration_range}")

    allowed_shapes = ", ".join(repr(s) for s in GUST_SHAPES)
    if not isinstance(shape, str) or shape not in GUST_SHAPES:
        raise GustRequestError("shape", f"shape = {shape!r} is unknown; allowed: {allowed_shapes}")
    direction = _request_direction(direction_enu)
    cls = ConstantGust if shape == "constant" else OneMinusCosineGust
    return cls(start_s=start, duration_s=duration, speed_m_s=speed, direction_enu=direction)


def _describe_speed(gust: WindProfile) -> str:
    speed = float(getattr(gust, "speed_m_s", 0.0))
    shape = getattr(gust, "shape", type(gust).__name__)
    direction = "upward " if speed > 0 else "downward " if speed < 0 else ""
    toward = ""
    unit = getattr(gust, "direction_enu", None)
    if unit is not None:   # where the wind blows to (a negative speed blows against the vector)
        direction = ""
        sign = -1.0 if speed < 0 else 1.0
        toward = " toward ENU ({:.3g}, {:.3g}, {:.3g})".format(*(sign * c + 0.0 for c in unit))
    duration = gust.end_s - gust.start_s
    length = "indefinitely" if math.isinf(duration) else f"for {duration:.2f} s"
    text = (f"{direction}gust of {abs(speed):.1f} m/s{toward} ({_SHAPE_TEXT.get(shape, shape)}) "
            f"from t={gust.start_s:.2f} s {length}")
    return text


_SHAPE_TEXT = {"constant": "constant", "one_minus_cosine": "1-cosine, peak"}


def describe(gust: WindProfile, now_s: Optional[float] = None) -> str:
    """One-line human description of a profile, for logs and service replies.

    ``describe(ConstantGust(15, 2, 6))`` is
    ``"upward gust of 6.0 m/s (constant) from t=15.00 s for 2.00 s"``; a gust
    with a direction says ``"gust of 5.0 m/s toward ENU (1, 0, 0) (constant) ..."``;
    a profile with a ``summary()`` method (Dryden turbulence) describes itself.
    With ``now_s`` [s] the time relative to now is appended:
    ``", starts in 3.00 s"``, ``", active"`` or ``", ended"``.
    """
    summary = getattr(gust, "summary", None)
    if callable(summary):
        text = str(summary())
    else:
        text = _describe_speed(gust)
    if now_s is not None and math.isfinite(now_s):
        if now_s < gust.start_s:
            text += f", starts in {gust.start_s - now_s:.2f} s"
        elif now_s < gust.end_s:
            text += ", active"
        else:
            text += ", ended"
    return text
