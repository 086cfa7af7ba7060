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


def test_rotor_fault_tilted_start_and_accelerometer_equal_quadsim_per_vehicle():
    """Per-rotor commands, a rotor thrust fault per vehicle, a tilted start, mass and
    thrust scales: vehicle i flies QuadSim with its own m_i, b_i and fault."""
    p = QuadParams()
    mass, thrust = np.array([1.0, 1.1, 0.95]), np.array([1.0, 1.05, 1.0])
    faults = np.array([[1.0, 1.0, 1.0, 0.97], [0.9, 1.0, 1.1, 1.0], [1.0, 1.0, 1.0, 1.0]])
    batch = BatchQuadSim(p, 3, mass_scale=mass, thrust_scale=thrust)
    batch.set_rotor_thrust_scale(faults)
    batch.reset((0.0, 0.0, 5.0), 0.3, roll_rad=0.1, pitch_rad=-0.05)
    sims = []
    for m, b, f in zip(mass, thrust, faults):
        sim = QuadSim(dataclasses.replace(p, mass_kg=p.mass_kg * m,
                                          thrust_coeff_n_s2=p.thrust_coeff_n_s2 * b))
        sim.set_rotor_thrust_scale(f)
        sim.reset((0.0, 0.0, 5.0), 0.3, roll_rad=0.1, pitch_rad=-0.05)
        sims.append(sim)
    assert_allclose(batch.state, [s.state for s in sims], atol=0.0)
    assert_allclose(batch.specific_force_flu_m_s2, [s.specific_force_flu_m_s2 for s in sims],
                    rtol=1e-12, atol=1e-12)
    cmd = np.array([880.0, 860.0, 875.0, 870.0])
    wind = np.array([[1.0, -0.5, 0.3]] * 3)
    for _ in range(500):
        batch.step(np.tile(cmd, (3, 1)), wind, DT)
        for s in sims:
            s.step(cmd, (1.0, -0.5, 0.3), DT)
    assert_allclose(batch.state, [s.state for s in sims], rtol=1e-9, atol=1e-9)
    assert_allclose(batch.specific_force_flu_m_s2, [s.specific_force_flu_m_s2 for s in sims],
                    rtol=1e-9, atol=1e-9)
    assert abs(sims[0].euler_enu_rad[0] - 0.1) > 1e-3          # the fault did tilt it
    with pytest.raises(ValueError, match="rotor_thrust_scale"):
        batch.set_rotor_thrust_scale((1.0, 0.0, 1.0, 1.0))


def test_batch_accelerometer_at_rest_on_the_ground_and_in_hover():
    p = QuadParams()
    batch = BatchQuadSim(p, 2)
    batch.reset((0.0, 0.0, 0.0))
    assert_allclose(batch.specific_force_flu_m_s2, [[0.0, 0.0, p.gravity_m_s2]] * 2, atol=1e-12)
    batch.reset((0.0, 0.0, 3.0))
    batch.step(np.full(2, hover_rotor_speed_rad_s(p)), np.zeros((2, 3)), DT)
    assert_allclose(batch.specific_force_flu_m_s2, [[0.0, 0.0, p.gravity_m_s2]] * 2, atol=1e-9)


class _AlwaysFull(BatchQuadSim):
    """A BatchQuadSim that never takes the vertical-flight path (the reference)."""

    def _set_state_t(self, s):
        super()._set_state_t(s)
        self._level = False


def _bits(a) -> bytes:
    return np.ascontiguousarray(a).tobytes()


@pytest.mark.parametrize("tau_s, scaled, start_z_m", [(0.0, False, 0.0), (0.05, False, 2.0),
                                                      (0.05, True, 0.0), (0.0, True, 3.0)])
def test_vertical_flight_path_gives_the_full_equations_bits(tau_s, scaled, start_z_m):
    """Level, still vehicles in vertical wind step on rows 2 and 8 only: every bit
    of the state (signed zeros too), the contact flags, rotor speeds and the
    accelerometer equal the full 12-state RK4's, through lift-off, a gust, a
    touch-down, then a side gust and a per-rotor command (which leave it)."""
    p = dataclasses.replace(QuadParams(), motor_time_constant_s=tau_s)
    n = 4
    kw = dict(mass_scale=np.array([1.0, 1.1, 0.93, 1.0]),
              thrust_scale=np.array([1.0, 0.97, 1.04, 1.02])) if scaled else {}
    fast, full = BatchQuadSim(p, n, **kw), _AlwaysFull(p, n, **kw)
    for sim in (fast, full):
        sim.reset((-1.0, 0.0, start_z_m), yaw_enu_rad=0.3)
    rng = np.random.default_rng(7)
    hover = hover_rotor_speed_rad_s(p)
    vertical_steps = 0
    for k in range(2400):
        w = hover * (1.08 if k < 600 else 0.9 if k < 1200 else 1.0) + 20.0 * rng.standard_normal(n)
        wind = np.zeros((n, 3))
        if 300 <= k < 700:
            wind[:, 2] = np.linspace(-4.0, 4.0, n)
        if k >= 2000:
            wind[:, 0] = 1.5                          # leaves vertical flight
        if k >= 2200:
            w = np.repeat(w[:, None], 4, axis=1) + np.array([3.0, 0.0, -3.0, 0.0])
        vertical_steps += fast._level and k < 2000
        fast.step(w, wind, DT)
        full.step(w, wind, DT)
        assert _bits(fast.state) == _bits(full.state), f"step {k}"
        assert _bits(fast.on_ground) == _bits(full.on_ground), f"step {k}"
    assert vertical_steps == 2000                     # it did fly the vertical path
    assert not fast._level                            # and left it with the side gust
    assert _bits(fast.rotor_speeds_rad_s) == _bits(full.rotor_speeds_rad_s)
    assert _bits(fast.specific_force_flu_m_s2) == _bits(full.specific_force_flu_m_s2)


def test_batch_state_is_a_read_only_view_and_setting_it_is_checked_for_level():
    sim = BatchQuadSim(QuadParams(), 2)
    with pytest.raises(ValueError):
        sim.state[0, 2] = -1.0                        # read-only: set the whole state
    s = np.array(sim.state)
    s[1, 3] = 0.1                                     # vehicle 1 rolled
    sim.state = s
    assert not sim._level
    assert sim.state[1, 3] == 0.1
    sim.reset()
    assert sim._level
