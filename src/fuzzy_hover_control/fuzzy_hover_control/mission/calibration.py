"""Calibrate the default gust: the speed that pushes the paper's controller ~1 m.

The paper reports that its fuzzy PD is "shifted 1 meter only" by the 2 s
upward gust at t = 15 s, but gives neither the wind speed nor a drag model
(Corke's model has no vertical-wind force at all). We model the push with the
drag force of ``quad_sim.physics.dynamics`` and choose the gust speed for which
the default fuzzy PD peaks 1 m above the setpoint on ``hover_8m_gust``.
``python -m fuzzy_hover_control.mission.calibration`` reruns this.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

from scipy.optimize import brentq

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.flight.controllers import make_controller
from fuzzy_hover_control.mission.headless import evaluate, fly
from fuzzy_hover_control.mission.scenario import Scenario
from fuzzy_hover_control.mission.params_file import find_config_dir
from fuzzy_hover_control.mission.scenario import load_scenario


def gust_peak_m(scenario: Scenario, speed_m_s: float, kind: str = "fuzzy_pd",
                quad: Optional[QuadParams] = None) -> float:
    """Peak deviation [m] caused by the scenario's gust at ``speed_m_s``."""
    if scenario.gust is None:
        raise ValueError(f"scenario {scenario.name!r} has no gust to calibrate")
    sc = dataclasses.replace(scenario, gust=dataclasses.replace(scenario.gust, speed_m_s=speed_m_s))
    gust = evaluate(fly(sc, make_controller(kind, quad=quad), quad), sc).gust
    if gust is None:
        raise ValueError(f"scenario {scenario.name!r}: the gust left no deviation to measure")
    return gust.peak_deviation_m


def calibrate_gust_speed(scenario: Scenario, target_peak_m: float = 1.0,
                         quad: Optional[QuadParams] = None, bracket=(0.5, 20.0)) -> float:
    """Gust speed [m/s] for which the default fuzzy PD peaks ``target_peak_m`` off."""
    return brentq(lambda v: gust_peak_m(scenario, v, quad=quad) - target_peak_m, *bracket, xtol=1e-3)


def main() -> int:

    sc = load_scenario("hover_8m_gust", find_config_dir() / "scenarios")
    v = calibrate_gust_speed(sc)
    print(f"gust speed for a 1.0 m push of fuzzy_pd on {sc.name}: {v:.2f} m/s")
    for kind in ("fuzzy_pd", "pd", "pid"):
        print(f"  {kind:9s} peak {gust_peak_m(sc, round(v, 1), kind):.3f} m at {round(v, 1):.1f} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
