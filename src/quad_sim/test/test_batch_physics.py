"""The batch stepper (quad_sim.physics.batch) against the scalar QuadSim: the same step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from quad_sim.physics.batch import BatchQuadSim
from quad_sim.physics.dynamics import QuadSim
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

DT = 0.002


def _fly_both(params: QuadParams, commands, wind_up_m_s: float = 0.0):
    """Altitudes and rotor speeds of QuadSim and a 3-vehicle BatchQuadSim, same inputs."""
    scalar, batch = QuadSim(params), BatchQuadSim(params, 3)
    scalar.reset((1.0, -2.0, 0.0))
    batch.reset((1.0, -2.0, 0.0))
    wind = np.zeros((3, 3))
    wind[:, 2] = wind_up_m_s
    z_s, z_b, w_s, w_b = [], [], [], []
    for w in commands:
        scalar.step((w,) * 4, (0.0, 0.0, wind_up_m_s), DT)
        batch.step(np.full(3, w), wind, DT)
        z_s.append(scalar.altitude_m)
        z_b.append(batch.altitude_m.copy())
        w_s.append(scalar.rotor_speeds_rad_s[0])
        w_b.append(batch.rotor_speeds_rad_s[:, 0].copy())
    return np.array(z_s), np.array(z_b), np.array(w_s), np.array(w_b)


def _climb_hold_drop(params: QuadParams) -> list[float]:
    hover = hover_rotor_speed_rad_s(params)
    return [650.0] * 50 + [1100.0] * 400 + [hover] * 300 + [params.min_rotor_speed_rad_s] * 1500


@pytest.mark.parametrize("wind_up_m_s", [0.0, 3.0])
def test_batch_step_equals_the_scalar_step_with_clamp_ground_and_wind(wind_up_m_s):
    """Resting on the ground below hover, clamped commands, lift-off, wind and
    (still air) a touch-down: every vehicle of the batch flies QuadSim's trajectory."""
    p = QuadParams()
    z_s, z_b, _, _ = _fly_both(p, _climb_hold_drop(p), wind_up_m_s=wind_up_m_s)
    assert z_s.max() > 1.0
    if wind_up_m_s == 0.0:
        assert z_s[-1] == 0.0 and z_b[-1].tolist() == [0.0] * 3    # landed again
    assert_allclose(z_b, np.repeat(z_s[:, None], 3, axis=1), atol=1e-9)


def test_batch_motor_lag_equals_the_scalar_one():
    p = dataclasses.replace(QuadParams(), motor_time_constant_s=0.05)
    z_s, z_b, w_s, w_b = _fly_both(p, _climb_hold_drop(p))
    assert_allclose(w_b, np.repeat(w_s[:, None], 3, axis=1), rtol=1e-12)
    assert_allclose(z_b, np.repeat(z_s[:, None], 3, axis=1), atol=1e-9)


def test_a_heavier_vehicle_of_the_batch_equals_a_heavier_quadsim():
    """mass_scale / thrust_scale: vehicle i flies as QuadSim with m_i and b_i."""
    p = QuadParams()
    heavy = dataclasses.replace(p, mass_kg=p.mass_kg * 1.1, thrust_coeff_n_s2=p.thrust_coeff_n_s2 * 1.05)
    batch = BatchQuadSim(p, 2, mass_scale=np.array([1.0, 1.1]), thrust_scale=np.array([1.0, 1.05]))
    sims = [QuadSim(p), QuadSim(heavy)]
    wind = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 2.0]])
    for w in [1000.0] * 500:
        batch.step(np.full(2, w), wind, DT)
        for s in sims:
            s.step((w,) * 4, (0.0, 0.0, 2.0), DT)
    assert_allclose(batch.altitude_m, [s.altitude_m for s in sims], atol=1e-9)
