"""Wind gusts for the quadrotor simulator (ROS-free).

World frame ENU (z up, REP 103); every velocity is in m/s, every time in s of
simulation time. A *profile* is a small immutable object with one method,
``velocity_at(t_s) -> (vx, vy, vz)``, and the attributes ``start_s`` and
``end_s`` (like rotorpy's wind models). A gust blows vertically unless it is
given a direction: then the wind is ``speed_m_s`` times the unit vector
``direction_enu`` (any direction in 3D). A positive ``speed_m_s`` of a
vertical gust blows upward.

Windows are half-open: a profile acts for ``start_s <= t < end_s`` and is
exactly zero outside, so two back-to-back gusts never count twice at the
shared instant. A NaN time is outside every window (wind zero).

Profiles
    :class:`ConstantGust`        the paper's step gust (at t = 15 s, 2 s upward)
    :class:`OneMinusCosineGust`  the standard discrete "1 - cosine" gust
    :class:`Turbulence`          seeded, band-limited, bounded vertical noise
    :class:`quad_sim.turbulence.DrydenTurbulence`
                                 3D Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797
                                 low-altitude model), seeded; in its own module

:class:`WindField` holds the active profiles (up to ``max_active_gusts`` gusts,
and the turbulence in a slot of its own), sums them and clips the sum (each
ENU component to ``+-max_gust_speed_m_s``).
:func:`make_gust` turns an untrusted request (service call, parameter) into a
profile or raises :class:`GustRequestError` naming the field and its range.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, List, Optional, Protocol, Sequence, Tuple, Union

import numpy as np

from quad_sim.spec import NodeSpec, param, validate
from quad_sim.turbulence import DrydenTurbulence
from quad_sim.vehicle import QuadParams

Vec3 = Tuple[float, float, float]

_ZERO: Vec3 = (0.0, 0.0, 0.0)

#: Shapes accepted by :func:`make_gust`.
GUST_SHAPES: Tuple[str, ...] = ("constant", "one_minus_cosine")
#: disturbance_node's turbulence_intensity values (quad_sim.turbulence.DRYDEN_INTENSITIES and off).
TURBULENCE_CHOICES: Tuple[str, ...] = ("off", "light", "moderate")


class WindProfile(Protocol):
    """What :class:`WindField` needs from a profile (read-only)."""

    @property
    def start_s(self) -> float: ...  # pragma: no cover - protocol

    @property
    def end_s(self) -> float: ...  # pragma: no cover - protocol

    def velocity_at(self, t_s: float) -> Vec3:  # pragma: no cover - protocol
        ...


def _check_finite(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return value


def _check_window(start_s: Any, duration_s: Any) -> None:
    start = _check_finite("start_s", start_s)
    duration = _check_finite("duration_s", duration_s)
    if duration <= 0.0:
        raise ValueError(f"duration_s: must be > 0 s, got {duration!r}")
    if not math.isfinite(start + duration):
        raise ValueError(f"start_s + duration_s overflows: {start!r} + {duration!r}")
    if start + duration <= start:
        raise ValueError(f"duration_s: {duration!r} s is below the time resolution at "
                         f"start_s = {start!r} s (empty window)")


def _inside(t_s: float, start_s: float, end_s: float) -> bool:
    # NaN compares False, so a NaN time is outside every window.
    return start_s <= t_s < end_s


# ---------------------------------------------------------------------------
# Profiles


@dataclasses.dataclass(frozen=True)
class _WindowGust:
    """What every gust with a speed and a half-open window [start, start + duration) shares."""

    start_s: float     # start time [s], simulation time
    duration_s: float  # length of the window [s], > 0
    speed_m_s: float   # wind speed [m/s] along direction_enu (vertical: positive blows upward)
    direction_enu: Optional[Vec3] = None  # unit vector, ENU; None = vertical (the paper's gust)

    def __post_init__(self) -> None:
        _check_window(self.start_s, self.duration_s)
        _check_finite("speed_m_s", self.speed_m_s)
        d = self.direction_enu
        if d is not None:
            if len(d) != 3:
                raise ValueError(f"direction_enu: expected 3 numbers, got {d!r}")
            n = math.sqrt(sum(_check_finite("direction_enu", c) ** 2 for c in d))
            if abs(n - 1.0) > 1e-9:
                raise ValueError(f"direction_enu: expected a unit vector, got {d!r} (norm {n!r})")

    @property
    def end_s(self) -> float:
        """End of the (half-open) window [s]."""
        return self.start_s + self.duration_s

    @property
    def peak_m_s(self) -> float:
        """Largest wind speed of the profile [m/s] (along its direction; vertical if none)."""
        return abs(self.speed_m_s)


@dataclasses.dataclass(frozen=True)
class ConstantGust(_WindowGust):
    """A vertical step gust: ``speed_m_s`` for ``start_s <= t < start_s + duration_s``.

    Parameters
    ----------
    start_s : float
        Start time [s], simulation time.
    duration_s : float
        Length of the window [s], > 0.
    speed_m_s : float
        Wind speed [m/s] along ``direction_enu``; vertical (ENU): positive
        blows upward.
    direction_enu : (float, float, float) or None
        Unit vector of the wind's direction, ENU; None (the default): vertical.

    The window is half-open; the wind is exactly 0 outside it. The integral
    of the speed over time is ``speed_m_s * duration_s`` [m].
    """

    shape = "constant"

    def velocity_at(self, t_s: float) -> Vec3:
        """ENU wind velocity (vx, vy, vz) [m/s] at simulation time ``t_s`` [s]."""
        if _inside(t_s, self.start_s, self.end_s):
            d = self.direction_enu
            v = float(self.speed_m_s)
            if d is None:
                return (0.0, 0.0, v)
            return (v * d[0], v * d[1], v * d[2])
        return _ZERO


@dataclasses.dataclass(frozen=True)
class OneMinusCosineGust(_WindowGust):
    """The standard discrete gust ``v = (V/2) (1 - cos(2 pi (t - t0) / T))``.

    Parameters
    ----------
    start_s : float
        Start time ``t0`` [s].
    duration_s : float
        Gust length ``T`` [s], > 0.
    speed_m_s : float
        Peak speed ``V`` [m/s] along ``direction_enu`` (vertical: ENU,
        positive upward), reached at ``t0 + T/2``.
    direction_enu : (float, float, float) or None
        Unit vector of the wind's direction, ENU; None (the default): vertical.

    The speed is 0 at both ends with zero slope (smooth ramps), always lies
    between 0 and ``V``, and integrates to ``V T / 2`` [m]. Half-open window
    ``t0 <= t < t0 + T``; 0 outside.
    """

    shape = "one_minus_cosine"

    def velocity_at(self, t_s: float) -> Vec3:
        """ENU wind velocity (vx, vy, vz) [m/s] at simulation time ``t_s`` [s]."""
        if not _inside(t_s, self.start_s, self.end_s):
            return _ZERO
        phase = 2.0 * math.pi * (t_s - self.start_s) / self.duration_s
        # 1 - cos lies in [0, 2], so the speed lies in [0, V] (no overshoot).
        v = 0.5 * self.speed_m_s * (1.0 - math.cos(phase))
        d = self.direction_enu
        if d is None:
            return (0.0, 0.0, v)
        return (v * d[0], v * d[1], v * d[2])


@dataclasses.dataclass(frozen=True)
class Turbulence:
    """Seeded, band-limited, bounded vertical turbulence.

    ``vz(t) = sum_i a_i sin(2 pi f_i (t - start_s) + phi_i)`` with
    ``n_components`` frequencies ``f_i`` drawn uniformly in
    ``[f_low_hz, f_high_hz]``, phases ``phi_i`` uniform in ``[0, 2 pi)`` and
    positive weights ``a_i`` normalised so that ``sum_i a_i = intensity_m_s``.

    Bound: ``|vz(t)| <= intensity_m_s`` for every t (triangle inequality);
    the RMS is ``sqrt(sum a_i^2 / 2) <= intensity_m_s / sqrt(2)``.

    Deterministic: the same ``seed`` gives the same signal, independent of how
    and how often it is sampled (it is a closed-form function of time, not a
    state advanced per call). Band-limited: no content above ``f_high_hz``.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``.
    intensity_m_s : float
        Bound on ``|vz|`` [m/s], >= 0.
    start_s, duration_s : float
        Half-open window [s]; ``duration_s`` may be ``math.inf`` (never ends).
    n_components : int
        Number of sinusoids, >= 1.
    f_low_hz, f_high_hz : float
        Frequency band [Hz], ``0 < f_low_hz <= f_high_hz``.
    """

    seed: int
    intensity_m_s: float
    start_s: float = 0.0
    duration_s: float = math.inf
    n_components: int = 8
    f_low_hz: float = 0.05
    f_high_hz: float = 1.0
    _amps: Tuple[float, ...] = dataclasses.field(init=False, repr=False, compare=False)
    _freqs: Tuple[float, ...] = dataclasses.field(init=False, repr=False, compare=False)
    _phases: Tuple[float, ...] = dataclasses.field(init=False, repr=False, compare=False)

    shape = "turbulence"

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise ValueError(f"seed: expected an integer, got {self.seed!r}")
        intensity = _check_finite("intensity_m_s", self.intensity_m_s)
        if intensity < 0.0:
            raise ValueError(f"intensity_m_s: must be >= 0 m/s, got {intensity!r}")
        _check_finite("start_s", self.start_s)
        if not (isinstance(self.duration_s, (int, float)) and self.duration_s > 0.0):
            raise ValueError(
                f"duration_s: must be > 0 s (math.inf allowed), got {self.duration_s!r}")
        if isinstance(self.n_components, bool) or not isinstance(self.n_components, int) \
                or self.n_components < 1:
            raise ValueError(f"n_components: expected an integer >= 1, got {self.n_components!r}")
        f_lo = _check_finite("f_low_hz", self.f_low_hz)
        f_hi = _check_finite("f_high_hz", self.f_high_hz)
        if not 0.0 < f_lo <= f_hi:
            raise ValueError(
                f"f_low_hz, f_high_hz: need 0 < f_low_hz <= f_high_hz, got {f_lo!r}, {f_hi!r}")
        rng = np.random.default_rng(int(self.seed))
        freqs = rng.uniform(f_lo, f_hi, self.n_components)
        phases = rng.uniform(0.0, 2.0 * math.pi, self.n_components)
        weights = rng.uniform(0.5, 1.0, self.n_components)
        amps = intensity * weights / weights.sum()
        object.__setattr__(self, "_amps", tuple(float(a) for a in amps))
        object.__setattr__(self, "_freqs", tuple(float(f) for f in freqs))
        object.__setattr__(self, "_phases", tuple(float(p) for p in phases))

    @property
    def end_s(self) -> float:
        """End of the (half-open) window [s]; ``math.inf`` if it never ends."""
        return self.start_s + self.duration_s

    @property
    def peak_m_s(self) -> float:
        """Guaranteed bound on ``|vz|`` [m/s] (``intensity_m_s``)."""
        return float(self.intensity_m_s)

    def velocity_at(self, t_s: float) -> Vec3:
        """ENU wind velocity (vx, vy, vz) [m/s] at simulation time ``t_s`` [s]."""
        if not _inside(t_s, self.start_s, self.end_s):
            return _ZERO
        tau = t_s - self.start_s
        vz = math.fsum(a * math.sin(2.0 * math.pi * f * tau + p)
                       for a, f, p in zip(self._amps, self._freqs, self._phases))
        # Rounding cannot push the sum measurably past the bound; clip anyway so
        # the documented bound holds exactly.
        bound = float(self.intensity_m_s)
        return (0.0, 0.0, min(bound, max(-bound, vz)))


Gust = Union[ConstantGust, OneMinusCosineGust]


# ---------------------------------------------------------------------------
# Limits and requests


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
    speed = float(getattr(gust, "speed_m_s", getattr(gust, "intensity_m_s", 0.0)))
    shape = getattr(gust, "shape", type(gust).__name__)
    direction = "upward " if speed > 0 else "downward " if speed < 0 else ""
    toward = ""
    unit = getattr(gust, "direction_enu", None)
    if shape == "turbulence" or unit is not None:
        direction = ""
    if unit is not None:   # where the wind blows to (a negative speed blows against the vector)
        sign = -1.0 if speed < 0 else 1.0
        toward = " toward ENU ({:.3g}, {:.3g}, {:.3g})".format(*(sign * c + 0.0 for c in unit))
    duration = gust.end_s - gust.start_s
    length = "indefinitely" if math.isinf(duration) else f"for {duration:.2f} s"
    text = (f"{direction}gust of {abs(speed):.1f} m/s{toward} ({_SHAPE_TEXT.get(shape, shape)}) "
            f"from t={gust.start_s:.2f} s {length}")
    if shape == "turbulence":
        text = text.replace("gust of", "turbulence of", 1)
    return text


_SHAPE_TEXT = {"constant": "constant", "one_minus_cosine": "1-cosine, peak",
               "turbulence": "turbulence, bound"}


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


# ---------------------------------------------------------------------------
# The field


class WindField:
    """The set of scheduled wind profiles and their summed velocity.

    Rule: the velocities of all profiles whose window contains t add, and
    each component of the sum is clipped to
    ``[-limits.max_gust_speed_m_s, +limits.max_gust_speed_m_s]``.

    Two kinds of slot: the gusts (:meth:`add`, at most
    ``limits.max_active_gusts`` at once) and one turbulence
    (:meth:`set_turbulence`), which never takes a gust's place; both are
    summed and clipped alike.

    Not thread-safe; a node calls it from one callback group.
    """

    def __init__(self, limits: Optional[GustLimits] = None) -> None:
        self.limits = GustLimits() if limits is None else limits
        self._profiles: List[WindProfile] = []          # the gusts, counted
        self._turbulence: Optional[WindProfile] = None  # its own slot, not counted

    def __len__(self) -> int:
        return len(self.profiles)

    @property
    def profiles(self) -> Tuple[WindProfile, ...]:
        """Every held profile (active, future or finished but not pruned): the
        gusts in insertion order, then the turbulence if any."""
        turbulence = () if self._turbulence is None else (self._turbulence,)
        return tuple(self._profiles) + turbulence

    @property
    def turbulence(self) -> Optional[WindProfile]:
        """The profile of the turbulence slot (:meth:`set_turbulence`), or None."""
        return self._turbulence

    def add(self, gust: WindProfile) -> None:
        """Hold ``gust``. Raises GustRequestError (nothing added) when the field
        already holds ``limits.max_active_gusts`` gusts (the turbulence is not
        one of them); call :meth:`prune` first to drop finished ones."""
        if len(self._profiles) >= self.limits.max_active_gusts:
            raise GustRequestError(
                "max_active_gusts",
                f"already {len(self._profiles)} gusts scheduled, the most allowed "
                f"(max_active_gusts = {self.limits.max_active_gusts}); wait or clear")
        self._profiles.append(gust)

    def set_turbulence(self, turbulence: Optional[WindProfile]) -> None:
        """Hold ``turbulence`` (e.g. a :class:`~quad_sim.turbulence.DrydenTurbulence`)
        in the field's turbulence slot, replacing the one before; None empties
        it. It does not count against ``max_active_gusts``, so it never makes a
        gust request wait."""
        self._turbulence = turbulence

    def velocity_at(self, t_s: float) -> Vec3:
        """Summed, clipped ENU wind velocity (vx, vy, vz) [m/s] at ``t_s`` [s]."""
        vx = vy = vz = 0.0
        for p in self.profiles:
            if _inside(t_s, p.start_s, p.end_s):
                x, y, z = p.velocity_at(t_s)
                vx, vy, vz = vx + x, vy + y, vz + z
        lim = self.limits.max_gust_speed_m_s
        return tuple(min(lim, max(-lim, v)) for v in (vx, vy, vz))  # type: ignore[return-value]

    def active(self, t_s: float) -> List[WindProfile]:
        """Profiles whose half-open window contains ``t_s``: the gusts in insertion
        order, then the turbulence."""
        return [p for p in self.profiles if _inside(t_s, p.start_s, p.end_s)]

    def prune(self, t_s: float) -> int:
        """Drop profiles that have ended (``end_s <= t_s``), the turbulence too;
        return how many."""
        keep = [p for p in self._profiles if not p.end_s <= t_s]
        dropped = len(self._profiles) - len(keep)
        self._profiles = keep
        if self._turbulence is not None and self._turbulence.end_s <= t_s:
            self._turbulence = None
            dropped += 1
        return dropped

    def clear(self) -> None:
        """Drop every profile, the turbulence too."""
        self._profiles = []
        self._turbulence = None

    def transitions(self, after_s: Optional[float] = None) -> List[float]:
        """Sorted distinct finite start and end times [s] of the held profiles
        (strictly after ``after_s`` if given): the instants at which the summed
        wind may jump, so a node publishes at them instead of waiting for its
        next periodic tick."""
        times = {float(x) for p in self.profiles for x in (p.start_s, p.end_s)
                 if math.isfinite(x)}
        if after_s is not None:
            times = {x for x in times if x > after_s}
        return sorted(times)

    def next_transition(self, t_s: float) -> Optional[float]:
        """The first transition strictly after ``t_s`` [s], or None."""
        later = self.transitions(after_s=t_s)
        return later[0] if later else None


__all__: Sequence[str] = (
    "ConstantGust", "OneMinusCosineGust", "Turbulence", "GustLimits", "GustRequestError",
    "WindField", "WindProfile", "make_gust", "describe", "GUST_SHAPES",
)


# ---------------------------------------------------------------------------
# The disturbance node's own settings


@dataclasses.dataclass(frozen=True)
class DisturbanceSettings:
    """Parameters of ``disturbance_node`` beyond :class:`GustLimits`.

    Times are on the node's mission clock: seconds since the sim started when
    the node runs on sim time (``use_sim_time``, lockstep), seconds since the
    node started otherwise.
    """

    publish_rate_hz: float = param(
        50.0, unit="Hz", low=1.0, high=1000.0,
        doc="rate of the wind topic (it is also sent at once when a gust starts or ends)")
    publish_on_clock: bool = param(
        False, unit="-",
        doc="lockstep: send one wind sample per /clock tick, stamped with it, instead of a timer")
    default_gust_speed_m_s: float = param(
        6.5, unit="m/s", low=-100.0, high=100.0,
        doc="speed of the gust that trigger_default_gust and the schedule start, along "
            "default_gust_direction_enu (vertical: positive up)")
    default_gust_duration_s: float = param(
        2.0, unit="s", low=0.01, high=3600.0, doc="duration of the default gust (the paper: 2 s)")
    default_gust_shape: str = param(
        "constant", unit="-", choices=GUST_SHAPES, doc="shape of the default gust")
    default_gust_direction_enu: tuple = param(
        (0.0, 0.0, 0.0), unit="-",
        doc="direction of the default gust, ENU: three numbers, any length (normalised); "
            "[0, 0, 0] = vertical (the paper)")
    schedule_enabled: bool = param(
        False, unit="-", doc="start the default gust by itself at schedule_start_s")
    schedule_start_s: float = param(
        15.0, unit="s", low=0.0, high=86400.0,
        doc="mission time of the scheduled gust (the paper: 15 s)")
    turbulence_intensity: str = param(
        "off", unit="-", choices=TURBULENCE_CHOICES,
        doc="Dryden turbulence (MIL-F-8785C low altitude, quad_sim/turbulence.py) added to the "
            "gusts: off (quote it in YAML, a bare off is false), light (W20 = 15 kt) or moderate (30 kt)")
    turbulence_seed: int = param(
        0, unit="-", low=0, high=10 ** 9, doc="seed of the turbulence (same seed, same wind)")
    turbulence_start_s: float = param(
        0.0, unit="s", low=0.0, high=86400.0, doc="mission time the turbulence starts (it never ends)")
    turbulence_altitude_m: float = param(
        8.0, unit="m", low=0.1, high=300.0,
        doc="altitude of the turbulence's intensities and scale lengths (the model's h < 1000 ft)")

    def __post_init__(self) -> None:
        validate(self)
        if len(self.default_gust_direction_enu) != 3:
            raise ValueError(f"parameter 'default_gust_direction_enu' = "
                             f"{list(self.default_gust_direction_enu)!r}: expected 3 numbers (ENU)")

    def turbulence(self) -> Optional[WindProfile]:
        """The configured Dryden turbulence (sampled every 0.002 s, the sim's default
        step), or None when ``turbulence_intensity`` is off. The sim gets every
        sample only with ``publish_on_clock`` (lockstep, one message per /clock
        tick); on the ``publish_rate_hz`` timer (50 Hz by default) it holds the
        sample of each message until the next."""
        if self.turbulence_intensity == "off":
            return None
        return DrydenTurbulence(self.turbulence_intensity, self.turbulence_seed,
                                start_s=self.turbulence_start_s,
                                altitude_m=self.turbulence_altitude_m)


#: disturbance_node's parameters; it also accepts the vehicle section that a
#: params file gives every node.
DISTURBANCE_NODE = NodeSpec(
    "disturbance_node", {"limits": (GustLimits, ""), "settings": (DisturbanceSettings, "")},
    read_only=("publish_on_clock", "publish_rate_hz", "schedule_enabled", "schedule_start_s",
               "turbulence_intensity", "turbulence_seed", "turbulence_start_s",
               "turbulence_altitude_m"),
    accepts=(QuadParams,))
