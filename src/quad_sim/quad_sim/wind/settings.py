"""The disturbance node's settings and parameter spec (ROS-free)."""

from __future__ import annotations

import dataclasses
from typing import Optional, Tuple

from quad_sim.spec import NodeSpec, param, validate
from quad_sim.turbulence import DrydenTurbulence
from quad_sim.vehicle import QuadParams
from quad_sim.wind.profiles import GUST_SHAPES, WindProfile
from quad_sim.wind.request import GustLimits

#: disturbance_node's turbulence_intensity values (quad_sim.turbulence.DRYDEN_INTENSITIES and off).
TURBULENCE_CHOICES: Tuple[str, ...] = ("off", "light", "moderate")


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
