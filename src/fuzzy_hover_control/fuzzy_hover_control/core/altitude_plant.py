"""A 1-D reference altitude plant and a headless closed loop (ROS-free).

``zdd = 4 b w^2 / m - g`` (ENU, up positive) with ``w`` clamped to the rotor
limits and the ground at z = 0 -- the vertical channel of the paper's model
(eqs. 37-38) at zero attitude, without drag or motor lag. Used by
:mod:`compare` and for quick design work; the full model is ``quad_sim``.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from quad_sim.core.params import QuadParams

__all__ = ["AltitudePlant1D", "QuadSimPlant", "run_step"]


class AltitudePlant1D:
    """Point mass lifted by four equal rotors; exact integration per step."""

    def __init__(self, quad: Optional[QuadParams] = None, z0_m: float = 0.0) -> None:
        self.quad = quad if quad is not None else QuadParams()
        self.altitude_m = float(z0_m)
        self.vertical_velocity_m_s = 0.0

    def step(self, rotor_rad_s: float, dt_s: float) -> None:
        q = self.quad
        w = min(max(rotor_rad_s, q.min_rotor_speed_rad_s), q.max_rotor_speed_rad_s)
        a = 4.0 * q.thrust_coeff_n_s2 * w * w / q.mass_kg - q.gravity_m_s2
        z, v = self.altitude_m, self.vertical_velocity_m_s
        if z <= 0.0 and v <= 0.0 and a <= 0.0:
            self.altitude_m, self.vertical_velocity_m_s = 0.0, 0.0
            return
        z += v * dt_s + 0.5 * a * dt_s * dt_s
        v += a * dt_s
        if z < 0.0:
            z, v = 0.0, 0.0
        self.altitude_m, self.vertical_velocity_m_s = z, v


class QuadSimPlant:
    """Adapter: the full ``quad_sim.core.dynamics.QuadSim`` driven with one
    common rotor speed and a constant ENU wind, behind the 1-D plant's API."""

    def __init__(self, quad: Optional[QuadParams] = None, z0_m: float = 0.0,
                 wind_enu_m_s=(0.0, 0.0, 0.0)) -> None:
        from quad_sim.core.dynamics import QuadSim  # the full 6-DOF model
        self.quad = quad if quad is not None else QuadParams()
        self.sim = QuadSim(self.quad)
        self.sim.reset(position_enu_m=(0.0, 0.0, float(z0_m)))
        self.wind_enu_m_s = tuple(wind_enu_m_s)

    @property
    def altitude_m(self) -> float:
        return self.sim.altitude_m

    def step(self, rotor_rad_s: float, dt_s: float) -> None:
        self.sim.step((rotor_rad_s,) * 4, self.wind_enu_m_s, dt_s)


def run_step(controller, setpoint_m: float, duration_s: float, z0_m: float = 0.0,
             plant=None, dt_s: float = 0.001, control_period_s: float = 0.005):
    """Closed loop from rest at ``z0_m`` with a constant setpoint.

    ``plant`` needs ``step(rotor_rad_s, dt_s)`` and ``.altitude_m`` (default:
    :class:`AltitudePlant1D`); the controller runs every ``control_period_s``
    with zero-order hold. Returns arrays ``(t_s, z_m, w_rad_s)``.
    """
    if plant is None:
        plant = AltitudePlant1D(controller.quad, z0_m)
    controller.reset()
    n = int(round(duration_s / dt_s))
    every = max(1, int(round(control_period_s / dt_s)))
    t = np.empty(n + 1)
    z = np.empty(n + 1)
    w = np.empty(n + 1)
    cmd = controller.update(0.0, plant.altitude_m, setpoint_m).rotor_speed_rad_s
    for k in range(n + 1):
        tk = k * dt_s
        if k % every == 0 and k:
            cmd = controller.update(tk, plant.altitude_m, setpoint_m).rotor_speed_rad_s
        t[k], z[k], w[k] = tk, plant.altitude_m, cmd
        plant.step(cmd, dt_s)
    return t, z, w
