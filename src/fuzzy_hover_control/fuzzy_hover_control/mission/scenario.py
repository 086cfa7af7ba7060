"""Mission scenarios: what a run flies, read from ``config/scenarios/*.yaml``.

A scenario file has one section, ``mission``::

    mission:
      description: "the paper's Figure 8B"
      duration_s: 30.0
      initial_position_m: [-1.0, 0.0, 0.0]   # world ENU; z = 0 is on the ground
      setpoint_m: 8.0
      gust: {start_s: 15.0, duration_s: 2.0, speed_m_s: 5.0, shape: constant}   # or null

Position mode (issue 18; every field optional, the defaults are the paper's
altitude mission, so older files mean what they meant)::

      hold: position                          # altitude (default) | position
      position_setpoint_m: [-1.0, 0.0, 8.0]   # default [initial x, initial y, setpoint_m]
      position_step: {start_s: 10.0, offset_m: [2.0, 0.0, 0.0]}   # or null
      gust: {..., direction_enu: [1.0, 0.0, 0.0]}   # [0, 0, 0] (default) = vertical
      turbulence: {intensity: moderate, seed: 1, start_s: 17.0}   # Dryden, or null
      faults: {rotor_thrust_scale: [0.97, 1, 1, 1], initial_roll_rad: 0.0,
               initial_pitch_rad: 0.0}        # or null

In position mode the altitude setpoint is ``position_setpoint_m[2]``
(:attr:`Scenario.target_position_m`); a gust with a direction blows
``speed_m_s`` along the normalised direction (a negative speed against it).

The bringup turns it into node parameters (one definition: nothing here is
repeated in ``hover.yaml``) and the headless runner flies it directly
(:mod:`.position_mission` for the wind and faults of position mode).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import yaml

from quad_sim.spec import from_mapping, param, validate
from quad_sim.turbulence import DrydenTurbulence
from quad_sim.wind import GUST_SHAPES, GustLimits, WindField, make_gust


@dataclasses.dataclass(frozen=True)
class GustSpec:
    """A scheduled gust of a scenario (mission time, ENU vertical speed)."""

    start_s: float = param(15.0, unit="s", doc="mission time the gust starts", low=0.0, high=1e5)
    duration_s: float = param(2.0, unit="s", doc="gust length", low=0.01, high=3600.0)
    speed_m_s: float = param(5.0, unit="m/s", doc="vertical wind speed, positive up",
                             low=-100.0, high=100.0)
    shape: str = param("constant", unit="-", doc="gust shape", choices=GUST_SHAPES)
    direction_enu: tuple = param([0.0, 0.0, 0.0], unit="-", low=-1e3, high=1e3,
                                 doc="direction the gust blows to (ENU, normalised); "
                                     "[0, 0, 0] = vertical (the paper's)")

    def __post_init__(self) -> None:
        validate(self)
        if len(self.direction_enu) != 3:
            raise ValueError("parameter 'direction_enu': expected [x, y, z]")

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    @property
    def vertical(self) -> bool:
        """True for the paper's vertical gust (no direction given)."""
        return all(v == 0.0 for v in self.direction_enu)

    @property
    def velocity_enu_m_s(self) -> tuple[float, float, float]:
        """The wind of the gust at full strength (ENU) [m/s]."""
        if self.vertical:
            return (0.0, 0.0, float(self.speed_m_s))
        n = math.sqrt(sum(v * v for v in self.direction_enu))
        return tuple(float(self.speed_m_s * v / n) for v in self.direction_enu)  # type: ignore[return-value]


#: Turbulence intensities of the Dryden model (quad_sim.turbulence).
TURBULENCE_INTENSITIES = ("light", "moderate")


@dataclasses.dataclass(frozen=True)
class TurbulenceSpec:
    """Dryden turbulence from ``start_s`` to the end of the mission
    (MIL-F-8785C low-altitude model at the target altitude)."""

    intensity: str = param("moderate", unit="-", doc="Dryden intensity (W20 15 kt light, 30 kt "
                           "moderate)", choices=TURBULENCE_INTENSITIES)
    seed: int = param(1, unit="-", doc="seed of the turbulence's white noise", low=0, high=10**9)
    start_s: float = param(0.0, unit="s", doc="mission time the turbulence starts", low=0.0, high=1e5)

    def __post_init__(self) -> None:
        validate(self)


@dataclasses.dataclass(frozen=True)
class PositionStepSpec:
    """A step of the position setpoint at ``start_s`` by ``offset_m`` (ENU)."""

    start_s: float = param(10.0, unit="s", doc="mission time of the step", low=0.0, high=1e5)
    offset_m: tuple = param([2.0, 0.0, 0.0], unit="m", doc="setpoint change (ENU)",
                            low=-1e4, high=1e4)

    def __post_init__(self) -> None:
        validate(self)
        if len(self.offset_m) != 3:
            raise ValueError("parameter 'offset_m': expected [dx, dy, dz]")


@dataclasses.dataclass(frozen=True)
class FaultSpec:
    """Plant faults: per-rotor thrust scale (rotor order of MotorSpeeds), initial tilt."""

    rotor_thrust_scale: tuple = param([1.0, 1.0, 1.0, 1.0], unit="-", low=0.01, high=2.0,
                                      doc="thrust (and torque) scale of each rotor")
    initial_roll_rad: float = param(0.0, unit="rad", doc="roll at t = 0 (REP 103)",
                                    low=-0.5, high=0.5)
    initial_pitch_rad: float = param(0.0, unit="rad", doc="pitch at t = 0 (REP 103)",
                                     low=-0.5, high=0.5)

    def __post_init__(self) -> None:
        validate(self)
        if len(self.rotor_thrust_scale) != 4:
            raise ValueError("parameter 'rotor_thrust_scale': expected 4 numbers")
        if any(v <= 0.0 for v in self.rotor_thrust_scale):
            raise ValueError("parameter 'rotor_thrust_scale': every scale must be > 0")


#: What a scenario holds.
HOLD_MODES = ("altitude", "position")


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One mission: start, setpoint, optional gust, duration."""

    name: str = param("custom", unit="-", doc="scenario name")
    description: str = param("", unit="-", doc="one line for humans")
    duration_s: float = param(30.0, unit="s", doc="mission length", low=0.1, high=1e5)
    initial_position_m: tuple = param([-1.0, 0.0, 0.0], unit="m",
                                      doc="start position (world ENU)", low=-1e4, high=1e4)
    setpoint_m: float = param(8.0, unit="m", doc="altitude setpoint", low=0.0, high=1e4)
    gust: Optional[GustSpec] = None
    hold: str = param("altitude", unit="-", doc="what the mission holds", choices=HOLD_MODES)
    position_setpoint_m: tuple = param([], unit="m", low=-1e4, high=1e4,
                                       doc="position setpoint (ENU); [] = [initial x, initial y, "
                                           "setpoint_m]")
    position_step: Optional[PositionStepSpec] = None
    turbulence: Optional[TurbulenceSpec] = None
    faults: Optional[FaultSpec] = None

    def __post_init__(self) -> None:
        validate(self)
        if len(self.initial_position_m) != 3:
            raise ValueError("parameter 'initial_position_m': expected [x, y, z]")
        if self.initial_position_m[2] < 0.0:
            raise ValueError("parameter 'initial_position_m': z below the ground")
        if self.gust is not None and self.gust.start_s >= self.duration_s:
            raise ValueError(f"scenario '{self.name}': the gust starts at {self.gust.start_s:g} s, "
                             f"after the mission ends ({self.duration_s:g} s)")
        if len(self.position_setpoint_m) not in (0, 3):
            raise ValueError("parameter 'position_setpoint_m': expected [x, y, z] or []")
        if self.position_setpoint_m and self.position_setpoint_m[2] < 0.0:
            raise ValueError("parameter 'position_setpoint_m': z below the ground")
        if self.position_step is not None and \
                self.target_position_m[2] + self.position_step.offset_m[2] < 0.0:
            raise ValueError("parameter 'offset_m': the step goes below the ground")

    @property
    def target_position_m(self) -> tuple[float, float, float]:
        """The position setpoint before any step (ENU) [m]."""
        if self.position_setpoint_m:
            return tuple(float(v) for v in self.position_setpoint_m)  # type: ignore[return-value]
        x, y, _ = self.initial_position_m
        return (float(x), float(y), float(self.setpoint_m))

    def position_setpoint_at(self, t_s: float) -> tuple[float, float, float]:
        """The position setpoint at mission time ``t_s`` (the step included) [m]."""
        p = self.target_position_m
        st = self.position_step
        if st is not None and t_s >= st.start_s:
            return (p[0] + st.offset_m[0], p[1] + st.offset_m[1], p[2] + st.offset_m[2])
        return p

    @property
    def initial_altitude_m(self) -> float:
        return float(self.initial_position_m[2])

    def events(self) -> list[tuple[str, float]]:
        """(what, mission time [s]) of each scheduled event, in time order:
        the gust's start, the position step, the turbulence's start."""
        ev = []
        if self.gust is not None:
            ev.append(("gust", float(self.gust.start_s)))
        if self.position_step is not None:
            ev.append(("position step", float(self.position_step.start_s)))
        if self.turbulence is not None and self.turbulence.start_s > 0.0:
            ev.append(("turbulence", float(self.turbulence.start_s)))
        return sorted(ev, key=lambda e: e[1])

    def events_not_flown(self, duration_s: float) -> list[tuple[str, float]]:
        """The :meth:`events` a flight cut to ``duration_s`` would not reach
        (those at or after its end)."""
        return [(what, t) for what, t in self.events() if t >= duration_s]

    def with_duration(self, duration_s: float) -> "Scenario":
        """The same mission cut (or extended) to ``duration_s``; a gust that
        would start at or after the new end is dropped (callers tell the
        user: compare ``.gust``)."""
        gust = self.gust if self.gust is not None and self.gust.start_s < duration_s else None
        return dataclasses.replace(self, duration_s=duration_s, gust=gust)


def scenario_from_mapping(name: str, data: Mapping[str, Any]) -> Scenario:
    """Build a Scenario from the ``mission`` mapping of a scenario file."""
    values = dict(data)
    nested: dict[str, Any] = {}
    for key, cls in _SECTIONS.items():
        sub = values.pop(key, None)
        if sub is not None and not isinstance(sub, Mapping):
            raise ValueError(f"scenario '{name}': '{key}' must be a mapping or null, got {sub!r}")
        if sub is not None:
            nested[key] = from_mapping(cls, sub)
    values.setdefault("name", name)
    return from_mapping(Scenario, {**values, **nested})


#: The nested sections of a scenario file and their classes.
_SECTIONS: dict[str, type] = {"gust": GustSpec, "position_step": PositionStepSpec,
                              "turbulence": TurbulenceSpec, "faults": FaultSpec}


def load_scenario(path_or_name: Union[str, Path], search_dir: Optional[Path] = None) -> Scenario:
    """Read a scenario file, or ``<search_dir>/<name>.yaml`` for a bare name."""
    path = Path(path_or_name)
    if not path.suffix and search_dir is not None:
        path = search_dir / f"{path_or_name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in search_dir.glob("*.yaml")) if search_dir else []
        raise FileNotFoundError(f"scenario '{path_or_name}' not found ({path}); known: "
                                f"{', '.join(known) or 'none'}")
    data = yaml.safe_load(path.read_text()) or {}
    if "mission" not in data:
        raise ValueError(f"{path}: no 'mission' section")
    return scenario_from_mapping(path.stem, data["mission"])


def dryden_of(scenario: Scenario, dt_s: float = 0.002,
              seed: Optional[int] = None) -> Optional[DrydenTurbulence]:
    """The scenario's Dryden turbulence profile (None without one); ``seed``
    overrides the scenario's (the Monte-Carlo draws)."""
    tb = scenario.turbulence
    if tb is None:
        return None
    return DrydenTurbulence(tb.intensity, int(tb.seed if seed is None else seed), start_s=tb.start_s,
                            altitude_m=max(1.0, scenario.target_position_m[2]), dt_s=dt_s)


def wind_of(scenario: Scenario, dt_s: float = 0.002, limits: Optional[GustLimits] = None,
            turbulence_seed: Optional[int] = None) -> WindField:
    """The whole wind of ``scenario`` as the disturbance node blows it, for the headless
    flights of either mode (headless.fly, position_flight.fly_position): its
    gust along its direction (``make_gust(..., direction_enu=...)``; none given:
    vertical, the paper's) and, from ``turbulence.start_s`` on, Dryden turbulence at
    the target altitude, seeded; summed and clipped by :class:`~quad_sim.wind.WindField`."""
    field = WindField(limits)
    g = scenario.gust
    if g is not None:
        kw = {} if g.vertical else {"direction_enu": tuple(float(v) for v in g.direction_enu)}
        field.add(make_gust(g.speed_m_s, g.duration_s, g.shape, start_delay_s=g.start_s,
                            now_s=0.0, limits=field.limits, **kw))
    dryden = dryden_of(scenario, dt_s, turbulence_seed)
    if dryden is not None:
        field.add(dryden)
    return field
