"""Linearisation at hover: numerical Jacobians vs. eq. (36); altitude subsystem (39)-(40)."""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from quad_sim.physics.dynamics import derivatives
from quad_sim.physics.linearize import (altitude_input_gain, altitude_state_space,
                                     altitude_transfer_function, analytic_jacobians,
                                     hover_input, hover_state, numerical_jacobians,
                                     output_matrices)
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

P = QuadParams()


def test_hover_is_an_equilibrium():
    f = derivatives(tuple(hover_state((1.0, -2.0, -3.0), 0.7)), tuple(hover_input(P)), (0, 0, 0), P)
    assert_allclose(f, np.zeros(12), atol=1e-12)


def test_paper_structure_of_analytic_jacobians():
    a, b = analytic_jacobians(P)
    g = P.gravity_m_s2
    assert_allclose(a[0:6, 6:12], np.eye(6))
    assert_allclose(a[6:8, 3:5], [[0.0, -g], [g, 0.0]])
    mask = np.ones((12, 12), bool)
    mask[0:6, 6:12] = False
    mask[6:8, 3:5] = False
    assert np.all(a[mask] == 0.0)
    assert np.all(b[0:8] == 0.0)
    bb, db, k = P.thrust_coeff_n_s2, P.arm_length_m * P.thrust_coeff_n_s2, P.torque_coeff_n_m_s2
    m = [[-bb / P.mass_kg] * 4,
         [0, -db / P.ixx_kg_m2, 0, db / P.ixx_kg_m2],
         [db / P.iyy_kg_m2, 0, -db / P.iyy_kg_m2, 0],
         [k / P.izz_kg_m2, -k / P.izz_kg_m2, k / P.izz_kg_m2, -k / P.izz_kg_m2]]
    assert_allclose(b[8:12], m, rtol=1e-15)


@pytest.mark.parametrize("yaw", [0.0, 0.6, -2.0])
def test_numerical_jacobians_equal_analytic(yaw):
    a_num, b_num = numerical_jacobians(P, state=hover_state((0.3, 0.2, -5.0), yaw))
    a, b = analytic_jacobians(P, yaw)
    assert_allclose(a_num, a, rtol=1e-6, atol=1e-6)
    # B entries are ~1e-6..1e-4: compare relative to each row's scale
    for i in range(8, 12):
        scale = np.max(np.abs(b[i]))
        assert_allclose(b_num[i] / scale, b[i] / scale, atol=1e-6)
    assert_allclose(b_num[:8], 0.0, atol=1e-12)


def test_numerical_jacobian_sees_drag_damping_in_wind():
    # a steady wind makes the state-velocity block non-zero: d(rel|rel|)/dv = -2|rel|
    wz = 2.0
    a_num, _ = numerical_jacobians(P, wind_core=(0.0, 0.0, wz))
    k = 0.5 * P.air_density_kg_m3 * P.drag_coeff * P.drag_area_z_m2 / P.mass_kg
    assert_allclose(a_num[8, 8], -2.0 * k * wz, rtol=1e-6)


def test_output_matrices_select_x_y_z_psi():
    c, d = output_matrices()
    x = np.arange(12.0)
    assert_allclose(c @ x, [0.0, 1.0, 2.0, 5.0])
    assert d.shape == (4, 4)


def test_altitude_subsystem_is_the_z_rows_of_the_full_model():
    a, b = analytic_jacobians(P)
    a_phi, b_phi, c_phi, d_phi = altitude_state_space(P)
    assert_allclose(a_phi, a[np.ix_([2, 8], [2, 8])])
    # one common input u on all four rotors: B_phi = B[[z, vz]] @ ones(4)
    assert_allclose(b_phi[:, 0], b[[2, 8]] @ np.ones(4), rtol=1e-14)
    assert_allclose(b_phi[1, 0], -4.0 * P.thrust_coeff_n_s2 / P.mass_kg)
    assert_allclose(c_phi, [[1.0, 0.0]])


def test_nu_in_both_input_units():
    wh = hover_rotor_speed_rad_s(P)
    nu_sq = altitude_input_gain(P, "speed_squared")
    nu_w = altitude_input_gain(P, "speed")
    assert_allclose(nu_sq, 3.23825e-6, rtol=1e-5)
    assert_allclose(nu_w, 2.0 * P.thrust_coeff_n_s2 * wh / P.mass_kg)
    # small common rotor-speed perturbation: zdd ~ -4 nu_w dw
    dw = 1e-3
    u = [(wh + dw) ** 2] * 4
    zdd = derivatives(tuple(hover_state()), u, (0, 0, 0), P)[8]
    assert_allclose(zdd, -4.0 * nu_w * dw, rtol=1e-5)
    with pytest.raises(ValueError, match="input"):
        altitude_input_gain(P, "thrust")


def test_altitude_transfer_function_step_response():
    num, den = altitude_transfer_function(P, "speed")
    sys = signal.TransferFunction(num, den)
    t = np.linspace(0.0, 2.0, 21)
    _, y = signal.step(sys, T=t)
    assert_allclose(y, -4.0 * altitude_input_gain(P, "speed") * t ** 2 / 2.0, rtol=1e-6, atol=1e-12)
    a_phi, b_phi, c_phi, d_phi = altitude_state_space(dataclasses.replace(P), "speed")
    num2, den2 = signal.ss2tf(a_phi, b_phi, c_phi, d_phi)
    assert_allclose(num2[0, -1], num[0], rtol=1e-12)
    assert_allclose(num2[0, :-1], 0.0, atol=1e-12)
    assert_allclose(den2, den)
