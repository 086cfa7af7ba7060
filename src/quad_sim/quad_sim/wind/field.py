"""The wind field (ROS-free): the profiles held, summed and clipped."""

from __future__ import annotations

import math
from typing import List, Optional, Tuple

from quad_sim.wind.profiles import Vec3, WindProfile, _inside
from quad_sim.wind.request import GustLimits, GustRequestError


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
