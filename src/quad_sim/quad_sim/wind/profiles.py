"""Wind profiles: the gusts (ROS-free).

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

    :class:`ConstantGust`        the paper's step gust (at t = 15 s, 2 s upward)
    :class:`OneMinusCosineGust`  the standard discrete "1 - cosine" gust

Turbulence is :class:`quad_sim.turbulence.DrydenTurbulence`, another profile.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional, Protocol, Tuple, Union


from quad_sim.turbulence import _number

Vec3 = Tuple[float, float, float]

_ZERO: Vec3 = (0.0, 0.0, 0.0)

#: Shapes accepted by :func:`quad_sim.wind.make_gust`.
GUST_SHAPES: Tuple[str, ...] = ("constant", "one_minus_cosine")


class WindProfile(Protocol):
    """What :class:`~quad_sim.wind.WindField` needs from a profile (read-only)."""

    @property
    def start_s(self) -> float: ...  # pragma: no cover - protocol

    @property
    def end_s(self) -> float: ...  # pragma: no cover - protocol

    def velocity_at(self, t_s: float) -> Vec3:  # pragma: no cover - protocol
        ...


_check_finite = _number  # a finite number, or ValueError naming the field (as Dryden's inputs)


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


Gust = Union[ConstantGust, OneMinusCosineGust]
