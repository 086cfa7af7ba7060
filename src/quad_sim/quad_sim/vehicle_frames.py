"""The vehicle's coordinate frames as /tf names them, and how often /tf goes out (ROS-free).

* :func:`frame_prefix`: a namespaced vehicle's frames carry its namespace
  (``/quad1`` -> ``quad1/base_link``), so the vehicles of a fleet share one
  ``/tf`` tree under ``world``; the root namespace gives the plain names.
* :func:`rotor_frames`: the four rotor frames, fixed in ``base_link`` (FLU,
  REP 103): positions and spin directions read from the model's own mixing
  matrix (:func:`quad_sim.vehicle.rotor_mixing`), so what /tf_static and the
  URDF draw is what the physics flies, in Corke's rotor order.
* :class:`RateDecimator`: which samples of the sim's stream (every physics
  step) also go out on ``/tf`` at ``tf_rate_hz``: the loop only tests a number
  on the others.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from quad_sim.vehicle import QuadParams, rotor_mixing

WORLD_FRAME = "world"      # REP 103 ENU, z up; shared by every vehicle
BODY_FRAME = "base_link"   # REP 103 FLU body of one vehicle
ROTOR_COUNT = 4

__all__ = ["WORLD_FRAME", "BODY_FRAME", "ROTOR_COUNT", "RotorFrame", "frame_prefix", "rotor_frames",
           "rotor_frame_name", "rotor_radius_m", "RateDecimator"]


def frame_prefix(namespace: str) -> str:
    """What a vehicle's frame ids start with: ``"/quad1"`` -> ``"quad1/"``, ``"/"`` -> ``""``."""
    inner = namespace.strip("/")
    return f"{inner}/" if inner else ""


def rotor_frame_name(index: int) -> str:
    """Rotor ``index`` (1..4, Corke's order as in hover_msgs/MotorSpeeds) -> its frame name."""
    if not 1 <= index <= ROTOR_COUNT:
        raise ValueError(f"rotor index {index} is not in 1..{ROTOR_COUNT}")
    return f"rotor_{index}"


class RotorFrame(NamedTuple):
    """One rotor frame, fixed in the body frame (FLU, REP 103)."""

    number: int                              # 1..4, Corke's order (hover_msgs/MotorSpeeds)
    name: str                                # frame and URDF link name, without prefix
    position_flu_m: tuple[float, float, float]
    spin: int                                # +1: turns counter-clockwise seen from above (+z), -1: clockwise


def rotor_frames(p: QuadParams) -> tuple[RotorFrame, ...]:
    """The rotor frames of ``p`` in Corke's order: 1 front (+x), 2 right (-y), 3 back, 4 left.

    Read from :func:`quad_sim.vehicle.rotor_mixing` (FLU): a rotor at (x, y) with
    thrust T gives the torques tau_x = y T and tau_y = -x T, so its column holds
    x = -M[2][i] / b and y = M[1][i] / b (taken as directions, times the arm length,
    so the positions are the parameter's value exactly); and a rotor turning
    counter-clockwise about +z drags the body clockwise, so M[3][i] < 0 marks a
    counter-clockwise rotor.
    """
    mix = rotor_mixing(p)
    db = max(abs(v) for v in mix[1] + mix[2])  # d b
    d = p.arm_length_m
    out = []
    for i in range(ROTOR_COUNT):
        x, y = d * (-mix[2][i] / db), d * (mix[1][i] / db)
        spin = 1 if mix[3][i] < 0.0 else -1
        out.append(RotorFrame(i + 1, rotor_frame_name(i + 1), (x + 0.0, y + 0.0, 0.0), spin))
    return tuple(out)


def rotor_radius_m(p: QuadParams) -> float:
    """The radius of a rotor disc: the drag model's vertical area is the four discs
    (``drag_area_z_m2`` = 4 pi r^2, r = 0.165 m with the defaults, Corke's rotor radius);
    half the arm length where that area is 0 (drag off), so the discs still show."""
    area = p.drag_area_z_m2
    return math.sqrt(area / (4.0 * math.pi)) if area > 0.0 else 0.5 * p.arm_length_m


class RateDecimator:
    """Which samples of a stream at ``rate_hz`` start a period of ``out_rate_hz`` (<= ``rate_hz``).

    A sample stamped t [ns] is due when it is the first one in its output period:
    floor(t * out_rate_hz) is larger than at the sample before it, t - 1/rate_hz. So
    over sim time exactly ``out_rate_hz`` samples a second are due, also when
    ``rate_hz`` is no multiple of it; the answer depends on the stamp alone, so a
    sample sent again (sample 0 while the sim waits, the held last one) is due again,
    as its pose goes out again. Half a step of slack keeps a stamp rounded to the
    nanosecond on the side of the boundary it meant. ``out_rate_hz`` 0: never due.
    """

    def __init__(self, rate_hz: float, out_rate_hz: float) -> None:
        if not rate_hz > 0.0:
            raise ValueError(f"rate_hz = {rate_hz!r} must be above 0")
        if not 0.0 <= out_rate_hz <= rate_hz:
            raise ValueError(f"out_rate_hz = {out_rate_hz!r} must be in [0, rate_hz = {rate_hz:g}] Hz")
        self.rate_hz = rate_hz
        self.out_rate_hz = out_rate_hz
        self._step_ns = 1e9 / rate_hz
        self._slack_ns = 0.5 * self._step_ns

    def _period(self, t_ns: float) -> int:
        return math.floor((t_ns + self._slack_ns) * self.out_rate_hz * 1e-9)

    def due(self, stamp_ns: int) -> bool:
        """True if the sample stamped ``stamp_ns`` is the first of its output period."""
        if self.out_rate_hz == 0.0:
            return False
        return self._period(stamp_ns) > self._period(stamp_ns - self._step_ns)
