"""Nonlinear dynamics, RK4, QuadSim (ground, drag, motor lag, input checks) and frames."""

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from quad_sim.physics import frames
from quad_sim.physics.dynamics import QuadSim, derivatives, rk4_step
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

P = QuadParams()
WH = hover_rotor_speed_rad_s(P)
UH = WH * WH
STILL = (0.0, 0.0, 0.0)
DT = 0.002  # s


def airborne(p=P, altitude=10.0, **kw):
    sim = QuadSim(p)
    sim.reset(position_enu_m=(0.0, 0.0, altitude), **kw)
    return sim


# ---------------------------------------------------------------- equilibrium
def test_hover_equilibrium_airborne():
    sim = airborne(yaw_enu_rad=0.4)
    for _ in range(1000):
        sim.step((WH,) * 4, STILL, DT)
    zdd = derivatives(sim.state, (UH,) * 4, STILL, P)[8]
    assert abs(zdd) < 1e-9
    assert_allclose(sim.state, (0, 0, -10.0, 0, 0, -0.4, 0, 0, 0, 0, 0, 0), atol=1e-9)
    assert not sim.on_ground
    assert_allclose(sim.time_s, 2.0, rtol=1e-12)


def test_free_fall_is_exact_with_rk4():
    p = QuadParams(min_rotor_speed_rad_s=0.0, drag_coeff=0.0)
    sim = airborne(p, altitude=100.0)
    n = 500
    for _ in range(n):
        sim.step((0.0,) * 4, (3.0, -1.0, 2.0), DT)  # wind irrelevant without drag
    t = n * DT
    assert_allclose(sim.altitude_m, 100.0 - 0.5 * p.gravity_m_s2 * t ** 2, atol=1e-9)
    assert_allclose(sim.vertical_velocity_m_s, -p.gravity_m_s2 * t, atol=1e-9)
    assert_allclose(sim.position_enu_m[:2], (0.0, 0.0), atol=0.0)
    # and through the pure functions, zero thrust
    s = (0.0, 0.0, -100.0) + (0.0,) * 9
    for _ in range(n):
        s = rk4_step(s, (0.0,) * 4, STILL, p, DT)
    assert_allclose(-s[2], 100.0 - 0.5 * p.gravity_m_s2 * t ** 2, atol=1e-9)


# ------------------------------------------------------------ rotor torques
DU = 2000.0  # (rad/s)^2 added to a rotor's w^2


DB = P.arm_length_m * P.thrust_coeff_n_s2  # N*m/(rad/s)^2
M_TORQUE_ROWS = np.array([  # rows p', q', r' of the paper's M matrix
    [0.0, -DB / P.ixx_kg_m2, 0.0, DB / P.ixx_kg_m2],
    [DB / P.iyy_kg_m2, 0.0, -DB / P.iyy_kg_m2, 0.0],
    [P.torque_coeff_n_m_s2 / P.izz_kg_m2 * s for s in (1, -1, 1, -1)]])


@pytest.mark.parametrize("rotor, p_sign, q_sign, r_sign", [
    (0, 0, 1, 1),    # rotor 1 (front): +q (nose up), +r
    (1, -1, 0, -1),  # rotor 2 (right): -p
    (2, 0, -1, 1),   # rotor 3 (back): -q
    (3, 1, 0, -1),   # rotor 4 (left): +p (right side down)
])
def test_single_rotor_gives_m_matrix_acceleration(rotor, p_sign, q_sign, r_sign):
    u = [UH] * 4
    u[rotor] += DU
    f = derivatives((0, 0, -5.0) + (0.0,) * 9, u, STILL, P)
    assert_allclose(f[9:12], M_TORQUE_ROWS[:, rotor] * DU, rtol=1e-12, atol=0.0)
    assert_allclose(np.sign(f[9:12]), (p_sign, q_sign, r_sign))
    assert_allclose(f[8], -P.thrust_coeff_n_s2 * DU / P.mass_kg, rtol=1e-9)
    assert_allclose(abs(f[9]), [0, DB / P.ixx_kg_m2][p_sign != 0] * DU, rtol=1e-12)
    assert_allclose(abs(f[10]), [0, DB / P.iyy_kg_m2][q_sign != 0] * DU, rtol=1e-12)
    assert_allclose(abs(f[11]), P.torque_coeff_n_m_s2 / P.izz_kg_m2 * DU, rtol=1e-12)


def test_differential_speeds_flu_signs():
    up, dn = math.sqrt(UH + DU), math.sqrt(UH - DU)  # equal and opposite w^2 changes
    cases = {  # command -> sign of FLU (roll, pitch, yaw) rate after one step
        (WH, dn, WH, up): (1, 0, 0),    # left rotor faster: roll right-side-down (+FLU x)
        (up, WH, dn, WH): (0, -1, 0),   # front faster: nose up (= -FLU pitch)
        (up, dn, up, dn): (0, 0, -1),   # 1,3 faster: yaw to the right (-FLU z)
    }
    for cmd, signs in cases.items():
        sim = airborne()
        sim.step(cmd, STILL, DT)
        rates = sim.body_rates_flu_rad_s
        assert_allclose(np.sign(np.round(rates, 12)), signs)
        core = sim.state[9:12]
        assert_allclose(rates, (core[0], -core[1], -core[2]))
    # magnitude of the roll case through the linear M row
    sim = airborne()
    sim.step((WH, dn, WH, up), STILL, DT)
    assert_allclose(sim.state[9], DB * 2 * DU / P.ixx_kg_m2 * DT, rtol=1e-12)


def test_gyroscopic_term_uses_correct_inertias():
    s = (0.0,) * 9 + (1.0, 2.0, 3.0)
    f = derivatives(s, (UH,) * 4, STILL, P)
    ix, iy, iz = P.ixx_kg_m2, P.iyy_kg_m2, P.izz_kg_m2
    w = np.array([1.0, 2.0, 3.0])
    expected = -np.cross(w, np.diag([ix, iy, iz]) @ w) / np.array([ix, iy, iz])
    assert_allclose(f[9:12], expected, rtol=1e-12)


def test_euler_kinematics_match_eq_19():
    phi, th = 0.3, -0.4
    s = (0, 0, 0, phi, th, 1.0, 0, 0, 0, 0.5, -0.7, 0.2)
    f = derivatives(s, (UH,) * 4, STILL, P)
    sp, cp, t, c = math.sin(phi), math.cos(phi), math.tan(th), math.cos(th)
    w_inv = np.array([[1, sp * t, cp * t], [0, cp, -sp], [0, sp / c, cp / c]])
    assert_allclose(f[3:6], w_inv @ np.array(s[9:12]), rtol=1e-12)


def test_translational_acceleration_is_thrust_along_body_minus_z():
    phi, th, psi = 0.2, -0.3, 0.9
    u = (UH * 1.1, UH * 0.9, UH * 1.05, UH)
    f = derivatives((0, 0, 0, phi, th, psi) + (0.0,) * 6, u, STILL, P)
    r = Rotation.from_euler("ZYX", [psi, th, phi]).as_matrix()  # body->world, core
    thrust = P.thrust_coeff_n_s2 * sum(u)
    expected = np.array([0, 0, P.gravity_m_s2]) + r @ np.array([0, 0, -thrust]) / P.mass_kg
    assert_allclose(f[6:9], expected, rtol=1e-12, atol=1e-12)


# -------------------------------------------------------- against solve_ivp
def _smooth_speeds(t):
    return (WH + 4.0 * math.sin(1.3 * t) + 3.0,
            WH + 4.0 * math.sin(1.1 * t + 1.0),
            WH + 4.0 * math.sin(1.7 * t + 2.0) + 3.0,
            WH + 4.0 * math.sin(0.9 * t + 3.0))


def _u(t):
    return tuple(w * w for w in _smooth_speeds(t))


def test_rk4_matches_solve_ivp_5_s():
    wind = (1.0, -0.5, -0.8)
    s0 = (0.0, 0.0, -50.0, 0.05, -0.02, 0.3, 0.5, 0.0, 0.0, 0.0, 0.01, 0.0)
    tf, n = 5.0, 2500
    h = tf / n
    s = s0
    for i in range(n):
        t = i * h
        s = rk4_step(s, _u(t), wind, P, h, _u(t + 0.5 * h), _u(t + h))
    sol = solve_ivp(lambda t, x: derivatives(x, _u(t), wind, P), (0.0, tf), s0,
                    method="DOP853", rtol=1e-10, atol=1e-12)
    assert sol.success
    ref = sol.y[:, -1]
    assert np.max(np.abs(ref[0:3] - np.array(s0[0:3]))) > 0.5  # it did move
    assert_allclose(s[0:3], ref[0:3], atol=1e-6)
    assert_allclose(s[3:6], ref[3:6], atol=1e-7)


def test_quadsim_step_is_rk4_step_when_airborne():
    sim = airborne(altitude=50.0)
    s = sim.state
    cmd = (WH + 3, WH - 2, WH + 1, WH)
    wind_enu = (0.4, 0.3, 1.2)
    for _ in range(50):
        sim.step(cmd, wind_enu, DT, substeps=2)
        for _ in range(2):
            s = rk4_step(s, [w * w for w in cmd], frames.vector_enu_to_core(wind_enu), P, DT / 2)
    assert_allclose(sim.state, s, rtol=0, atol=1e-14)


# ---------------------------------------------------------------------- ground
def test_resting_on_ground_at_min_speed_stays_exactly():
    sim = QuadSim(P)
    sim.reset()
    assert sim.on_ground
    for _ in range(1000):
        sim.step((P.min_rotor_speed_rad_s,) * 4, (2.0, 1.0, 0.0), DT)
    assert sim.altitude_m == 0.0
    assert sim.state == (0.0,) * 12
    assert sim.on_ground
    # a strong differential command on the ground neither tips nor yaws it
    sim.step((700.0, 800.0, 700.0, 800.0), STILL, DT)
    assert sim.state == (0.0,) * 12


def test_full_thrust_lifts_off():
    sim = QuadSim(P)
    sim.reset(position_enu_m=(1.0, 2.0, 0.0))
    for _ in range(250):
        sim.step((P.max_rotor_speed_rad_s,) * 4, STILL, DT)
    assert not sim.on_ground
    t = 250 * DT
    a_up = 4 * P.thrust_coeff_n_s2 * 1000.0 ** 2 / P.mass_kg - P.gravity_m_s2
    p = dataclasses.replace(P, drag_coeff=0.0)
    sim0 = QuadSim(p)
    sim0.reset()
    for _ in range(250):
        sim0.step((1000.0,) * 4, STILL, DT)
    assert_allclose(sim0.altitude_m, 0.5 * a_up * t ** 2, rtol=1e-9)
    assert 0.0 < sim.altitude_m < sim0.altitude_m  # drag slows the climb
    assert_allclose(sim.position_enu_m[:2], (1.0, 2.0), atol=1e-12)


def test_lift_off_needs_thrust_above_weight():
    sim = QuadSim(P)
    sim.reset()
    for _ in range(100):
        sim.step((WH - 1e-3,) * 4, STILL, DT)
    assert sim.on_ground and sim.altitude_m == 0.0
    # just below the weight with roll, pitch and yaw torques: still held exactly
    u = (UH - 1.0 + DU, UH - 1.0 - 2 * DU, UH - 1.0 - DU, UH - 1.0 + 2 * DU)
    for _ in range(100):
        sim.step([math.sqrt(v) for v in u], STILL, DT)
    assert sim.on_ground and sim.state == (0.0,) * 12
    sim.step((WH + 1.0,) * 4, STILL, DT)
    assert not sim.on_ground and sim.altitude_m > 0.0


@pytest.mark.parametrize("substeps", [1, 3])
def test_drop_onto_ground_never_below(substeps):
    sim = airborne(altitude=2.0)
    sim.set_state(sim.state[:3] + (0.2, -0.1, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.5))
    landed_at = None
    for i in range(1500):
        sim.step((P.min_rotor_speed_rad_s,) * 4, (0.0, 0.0, -1.0), DT, substeps)
        assert sim.altitude_m >= 0.0
        if sim.on_ground and landed_at is None:
            landed_at = i
    assert landed_at is not None
    assert sim.altitude_m == 0.0 and sim.on_ground
    assert sim.state[6:12] == (0.0,) * 6
    assert_allclose(sim.state[3:5], (0.2, -0.1), atol=0.5)  # attitude kept, not levelled
    assert sim.is_finite()


def test_ground_contact_can_be_disabled():
    p = QuadParams(ground_contact=False)
    sim = QuadSim(p)
    sim.reset()
    assert not sim.on_ground
    sim.step((700.0,) * 4, STILL, DT)
    assert sim.altitude_m < 0.0


def test_reset_below_ground_raises():
    with pytest.raises(ValueError, match="position_enu_m"):
        QuadSim(P).reset(position_enu_m=(0.0, 0.0, -1.0))


# ------------------------------------------------------------------------ drag
def test_upward_wind_gives_upward_drag_acceleration():
    v = 3.0  # m/s up
    expected = 0.5 * P.air_density_kg_m3 * P.drag_coeff * P.drag_area_z_m2 * v ** 2 / P.mass_kg
    f = derivatives((0, 0, -10.0) + (0.0,) * 9, (UH,) * 4, (0.0, 0.0, -v), P)
    assert_allclose(-f[8], expected, rtol=1e-12)
    sim = airborne()
    sim.step((WH,) * 4, (0.0, 0.0, v), DT)
    assert_allclose(sim.vertical_velocity_m_s, expected * DT, rtol=1e-3)
    # horizontal wind uses the xy area and the quadratic law per axis
    f = derivatives((0, 0, -10.0) + (0.0,) * 9, (UH,) * 4, (2.0, -1.0, 0.0), P)
    kxy = 0.5 * P.air_density_kg_m3 * P.drag_coeff * P.drag_area_xy_m2 / P.mass_kg
    assert_allclose(f[6:8], (kxy * 4.0, -kxy * 1.0), rtol=1e-12)


# ------------------------------------------------------------------ motor lag
def test_motor_lag_step_response():
    tau = 0.05
    p = QuadParams(motor_time_constant_s=tau)
    sim = airborne(p, altitude=100.0)
    w0, wc = p.min_rotor_speed_rad_s, 950.0
    for i in range(1, 101):
        sim.step((wc, wc, wc, 2000.0), STILL, DT)  # 2000 is clamped to 1000
        t = i * DT
        assert_allclose(sim.rotor_speeds_rad_s[:3], [wc + (w0 - wc) * math.exp(-t / tau)] * 3,
                        rtol=1e-12)
        assert_allclose(sim.rotor_speeds_rad_s[3], 1000 + (w0 - 1000) * math.exp(-t / tau),
                        rtol=1e-12)
    assert sim.rotor_commands_rad_s == (wc, wc, wc, 1000.0)


def test_motor_lag_dynamics_match_solve_ivp():
    tau = 0.05
    p = QuadParams(motor_time_constant_s=tau)
    sim = airborne(p, altitude=100.0)
    s0 = sim.state
    w0, wc = p.min_rotor_speed_rad_s, 900.0
    n = 500
    for _ in range(n):
        sim.step((wc,) * 4, STILL, DT)

    def f(t, x):
        w = wc + (w0 - wc) * math.exp(-t / tau)
        return derivatives(x, (w * w,) * 4, STILL, p)

    sol = solve_ivp(f, (0.0, n * DT), s0, method="DOP853", rtol=1e-10, atol=1e-12)
    assert_allclose(sim.state[2], sol.y[2, -1], atol=1e-6)
    assert_allclose(sim.state[8], sol.y[8, -1], atol=1e-6)


# --------------------------------------------------------------- input checks
@pytest.mark.parametrize("cmd", [
    (math.nan, WH, WH, WH), (WH, math.inf, WH, WH), (WH, WH, -1.0, WH), (WH, WH, WH),
    (WH,) * 5, ("a", WH, WH, WH), None,
])
def test_invalid_command_raises_and_keeps_state(cmd):
    sim = airborne()
    sim.step((WH + 1, WH, WH, WH), STILL, DT)
    before = (sim.state, sim.rotor_speeds_rad_s, sim.rotor_commands_rad_s, sim.time_s,
              sim.on_ground)
    with pytest.raises(ValueError, match="rotor_cmd_rad_s"):
        sim.step(cmd, STILL, DT)
    assert (sim.state, sim.rotor_speeds_rad_s, sim.rotor_commands_rad_s, sim.time_s,
            sim.on_ground) == before


@pytest.mark.parametrize("kwargs, name", [
    ({"wind_enu_m_s": (0.0, math.nan, 0.0)}, "wind_enu_m_s"),
    ({"dt_s": 0.0}, "dt_s"), ({"dt_s": math.inf}, "dt_s"), ({"substeps": 0}, "substeps"),
    ({"substeps": 1.5}, "substeps"),
])
def test_invalid_step_arguments_raise(kwargs, name):
    sim = airborne()
    args = {"rotor_cmd_rad_s": (WH,) * 4, "wind_enu_m_s": STILL, "dt_s": DT, "substeps": 1}
    args.update(kwargs)
    before = sim.state
    with pytest.raises(ValueError, match=name):
        sim.step(**args)
    assert sim.state == before and sim.time_s == 0.0


def test_enu_readouts():
    sim = QuadSim(P)
    sim.reset(position_enu_m=(1.0, 2.0, 3.0), yaw_enu_rad=0.5)
    assert_allclose(sim.state[0:3], (1.0, -2.0, -3.0))
    assert_allclose(sim.position_enu_m, (1.0, 2.0, 3.0))
    assert sim.altitude_m == 3.0
    assert_allclose(sim.orientation_enu_xyzw, (0.0, 0.0, math.sin(0.25), math.cos(0.25)))
    assert_allclose(sim.euler_enu_rad, (0.0, 0.0, 0.5))
    sim.step((WH * 1.01,) * 4, STILL, DT)
    assert sim.vertical_velocity_m_s > 0.0 and sim.velocity_enu_m_s[2] > 0.0
    assert sim.rotor_speeds_rad_s == (WH * 1.01,) * 4
    assert sim.is_finite()


def test_is_finite_detects_blow_up():
    sim = airborne()
    sim._s = sim._s[:11] + (math.nan,)
    assert not sim.is_finite()


# ---------------------------------------------------------------------- frames
ANGLES = [(0.0, 0.0, 0.0), (0.3, -0.2, 1.0), (-1.2, 0.7, -2.9), (2.5, -1.3, 3.0)]


@pytest.mark.parametrize("phi, theta, psi", ANGLES)
def test_frames_round_trip(phi, theta, psi):
    assert frames.euler_enu_to_core(*frames.euler_core_to_enu(phi, theta, psi)) == (phi, theta, psi)
    v = (1.5, -2.0, 0.25)
    assert frames.vector_enu_to_core(frames.vector_core_to_enu(v)) == v
    q = frames.orientation_enu_xyzw_from_core_euler(phi, theta, psi)
    assert_allclose(np.linalg.norm(q), 1.0, rtol=1e-15)
    assert_allclose(frames.core_euler_from_orientation_enu_xyzw(q), (phi, theta, psi), atol=1e-12)


@pytest.mark.parametrize("phi, theta, psi", ANGLES)
def test_quaternion_is_the_conjugated_core_rotation(phi, theta, psi):
    # R_enu = Rx(pi) R_core Rx(pi), independent implementation (scipy)
    r_core = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
    flip = np.diag([1.0, -1.0, -1.0])
    q = frames.orientation_enu_xyzw_from_core_euler(phi, theta, psi)
    assert_allclose(Rotation.from_quat(q).as_matrix(), flip @ r_core @ flip, atol=1e-12)


def test_quaternion_of_pure_yaw():
    q = frames.orientation_enu_xyzw_from_core_euler(0.0, 0.0, 0.3)  # core yaw 0.3 (to the right)
    assert_allclose(q, (0.0, 0.0, math.sin(-0.15), math.cos(-0.15)), atol=1e-15)
    assert_allclose(frames.quaternion_from_euler_zyx(0.0, 0.0, math.pi), (0, 0, 1, 0), atol=1e-15)


def test_bad_quaternion_raises():
    with pytest.raises(ValueError, match="quaternion"):
        frames.euler_zyx_from_quaternion((0.0, 0.0, 0.0, 0.0))


def test_batch_derivatives_equal_scalar():
    from quad_sim.physics.batch import derivatives_batch
    rng = np.random.default_rng(1)
    n = 16
    states = rng.normal(scale=0.5, size=(n, 12))
    u = UH * (1.0 + 0.05 * rng.normal(size=(n, 4)))
    wind = rng.normal(size=(n, 3))
    got = derivatives_batch(states, u, wind, P)
    ref = np.array([derivatives(states[i], u[i], wind[i], P) for i in range(n)])
    assert_allclose(got, ref, rtol=1e-12, atol=1e-12)
    assert_allclose(derivatives_batch(states[:2], (UH,) * 4, STILL, P)[1],
                    derivatives(states[1], (UH,) * 4, STILL, P), rtol=1e-12, atol=1e-15)
