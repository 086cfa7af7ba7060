"""Wind for the quadrotor simulator (ROS-free), one module per concept:

* :mod:`.profiles`: what a wind profile is, and the gusts
  (:class:`ConstantGust`, the paper's step; :class:`OneMinusCosineGust`);
  turbulence is :class:`quad_sim.turbulence.DrydenTurbulence` (MIL-F-8785C /
  MIL-HDBK-1797 low-altitude model, 3D, seeded), the one turbulence model;
* :mod:`.request`: an untrusted gust request made a profile (:func:`make_gust`)
  or refused (:class:`GustRequestError`) within :class:`GustLimits`, and
  :func:`describe`;
* :mod:`.field`: :class:`WindField`, the profiles held (up to
  ``max_active_gusts`` gusts, and the turbulence in a slot of its own), summed,
  each ENU component clipped to ``+-max_gust_speed_m_s``;
* :mod:`.settings`: the disturbance node's settings and parameter spec.

World frame ENU (z up, REP 103), m/s, s of simulation time; windows half-open.
"""

from quad_sim.wind.field import WindField
from quad_sim.wind.profiles import GUST_SHAPES, ConstantGust, Gust, OneMinusCosineGust, Vec3, WindProfile
from quad_sim.wind.request import GustLimits, GustRequestError, describe, make_gust
from quad_sim.wind.settings import DISTURBANCE_NODE, TURBULENCE_CHOICES, DisturbanceSettings

__all__ = [
    "ConstantGust", "OneMinusCosineGust", "Gust", "GustLimits", "GustRequestError", "WindField",
    "WindProfile", "Vec3", "make_gust", "describe", "GUST_SHAPES", "TURBULENCE_CHOICES",
    "DisturbanceSettings", "DISTURBANCE_NODE",
]
