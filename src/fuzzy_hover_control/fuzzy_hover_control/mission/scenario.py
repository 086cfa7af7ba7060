"""Mission scenarios: what a run flies, read from ``config/scenarios/*.yaml``.

A scenario file has one section, ``mission``::

    mission:
      description: "the paper's Figure 8B"
      duration_s: 30.0
      initial_position_m: [-1.0, 0.0, 0.0]   # world ENU; z = 0 is on the ground
      setpoint_m: 8.0
      gust: {start_s: 15.0, duration_s: 2.0, speed_m_s: 5.0, shape: constant}   # or null

The bringup turns it into node parameters (one definition: nothing here is
repeated in ``hover.yaml``) and the headless runner flies it directly.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import yaml

from quad_sim.spec import from_mapping, param, validate
from quad_sim.wind import GUST_SHAPES


@dataclasses.dataclass(frozen=True)
class GustSpec:
    """A scheduled gust of a scenario (mission time, ENU vertical speed)."""

    start_s: float = param(15.0, unit="s", doc="mission time the gust starts", low=0.0, high=1e5)
    duration_s: float = param(2.0, unit="s", doc="gust length", low=0.01, high=3600.0)
    speed_m_s: float = param(5.0, unit="m/s", doc="vertical wind speed, positive up",
                             low=-100.0, high=100.0)
    shape: str = param("constant", unit="-", doc="gust shape", choices=GUST_SHAPES)

    def __post_init__(self) -> None:
        validate(self)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s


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

    def __post_init__(self) -> None:
        validate(self)
        if len(self.initial_position_m) != 3:
            raise ValueError("parameter 'initial_position_m': expected [x, y, z]")
        if self.initial_position_m[2] < 0.0:
            raise ValueError("parameter 'initial_position_m': z below the ground")
        if self.gust is not None and self.gust.start_s >= self.duration_s:
            raise ValueError(f"scenario '{self.name}': the gust starts at {self.gust.start_s:g} s, "
                             f"after the mission ends ({self.duration_s:g} s)")

    @property
    def initial_altitude_m(self) -> float:
        return float(self.initial_position_m[2])

    def with_duration(self, duration_s: float) -> "Scenario":
        """The same mission cut (or extended) to ``duration_s``; a gust that
        would start at or after the new end is dropped (callers tell the
        user: compare ``.gust``)."""
        gust = self.gust if self.gust is not None and self.gust.start_s < duration_s else None
        return dataclasses.replace(self, duration_s=duration_s, gust=gust)


def scenario_from_mapping(name: str, data: Mapping[str, Any]) -> Scenario:
    """Build a Scenario from the ``mission`` mapping of a scenario file."""
    values = dict(data)
    gust = values.pop("gust", None)
    if gust is not None and not isinstance(gust, Mapping):
        raise ValueError(f"scenario '{name}': 'gust' must be a mapping or null, got {gust!r}")
    values.setdefault("name", name)
    sc = from_mapping(Scenario, values)
    return dataclasses.replace(sc, gust=from_mapping(GustSpec, gust)) if gust is not None else sc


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
