"""Tests of the ROS-free metrics core (fuzzy_hover_control.mission.metrics)."""

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.mission.metrics import (
    DisturbanceMetrics, StepMetrics, disturbance_metrics, step_metrics, time_optimal_climb_s)

TAU = 0.7  # [s]
DT = 1e-3  # [s]


def first_order(t, tau=TAU):
    return 1.0 - np.exp(-t / tau)


def second_order(t, zeta, wn):
    wd = wn * math.sqrt(1.0 - zeta ** 2)
    phi = math.acos(zeta)
    return 1.0 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1.0 - zeta ** 2)


def analytic_overshoot_pct(zeta):
    return 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta ** 2))


# --------------------------------------------------------------------------- step_metrics

def test_first_order_exact_rise_and_settling():
    t = np.arange(0.0, 10.0 * TAU, DT)
    m = step_metrics(t, first_order(t), initial=0.0, setpoint=1.0)
    assert isinstance(m, StepMetrics)
    # Linear interpolation of a curve with |y''| <= 1/tau^2: error << DT.
    assert_allclose(m.rise_time_s, TAU * math.log(9.0), atol=1e-6)
    assert_allclose(m.settling_time_s, TAU * math.log(50.0), atol=1e-6)
    assert m.overshoot_pct == 0.0
    assert_allclose(m.peak_m, first_order(t[-1]))
    assert_allclose(m.peak_time_s, t[-1])
    # IAE of exp(-t/tau) over [0, T] = tau (1 - exp(-T/tau))
    assert_allclose(m.iae, TAU * (1.0 - math.exp(-t[-1] / TAU)), rtol=1e-6)
    # ITAE = tau^2 (1 - (1 + T/tau) exp(-T/tau))
    T = t[-1]
    assert_allclose(m.itae, TAU ** 2 * (1.0 - (1.0 + T / TAU) * math.exp(-T / TAU)), rtol=1e-5)
    # mean of exp(-t/tau) over the last 5 % of the duration
    a = T - 0.05 * T
    expected_sse = TAU * (math.exp(-a / TAU) - math.exp(-T / TAU)) / (T - a)
    assert_allclose(m.steady_state_error_m, expected_sse, rtol=1e-3)
    assert "rise_time_s" in m.definitions and "settling_time_s" in m.definitions


def test_ramp_interpolates_between_coarse_samples():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.0, 0.5, 1.0, 1.0])  # ramp 0.5 m/s reaching 1 at t=2
    m = step_metrics(t, y, initial=0.0, setpoint=1.0)
    assert_allclose(m.rise_time_s, 1.8 - 0.2)  # crossings of 0.1 and 0.9 at 0.2 s, 1.8 s
    assert_allclose(m.settling_time_s, 1.96)  # |y - 1| <= 0.02 from y = 0.98
    assert m.overshoot_pct == 0.0
    assert m.steady_state_error_m == 0.0


def test_second_order_overshoot_matches_analytic():
    zeta, wn = 0.4, 3.0
    t = np.arange(0.0, 8.0, DT)
    m = step_metrics(t, second_order(t, zeta, wn), initial=0.0, setpoint=1.0)
    assert_allclose(m.overshoot_pct, analytic_overshoot_pct(zeta), rtol=1e-6)
    assert_allclose(m.peak_time_s, math.pi / (wn * math.sqrt(1 - zeta ** 2)), atol=DT)
    assert_allclose(m.peak_m, 1.0 + analytic_overshoot_pct(zeta) / 100.0, rtol=1e-6)


def test_step_down_with_offset_initial_is_the_mirror_image():
    t = np.arange(0.0, 8.0, DT)
    up = second_order(t, 0.5, 2.0)
    ref = step_metrics(t, up, initial=0.0, setpoint=1.0)
    # from 10 m down to 7 m: y = 10 - 3 * up
    down = step_metrics(t, 10.0 - 3.0 * up, initial=10.0, setpoint=7.0)
    assert_allclose(down.rise_time_s, ref.rise_time_s, rtol=1e-9)
    assert_allclose(down.settling_time_s, ref.settling_time_s, rtol=1e-9)
    assert_allclose(down.overshoot_pct, ref.overshoot_pct, rtol=1e-9)
    assert_allclose(down.peak_m, 10.0 - 3.0 * ref.peak_m, rtol=1e-12)
    assert down.peak_m < 7.0  # the overshoot of a step down is below the setpoint
    assert_allclose(down.peak_time_s, ref.peak_time_s)
    assert_allclose(down.iae, 3.0 * ref.iae, rtol=1e-9)
    assert_allclose(down.itae, 3.0 * ref.itae, rtol=1e-9)
    assert_allclose(down.steady_state_error_m, -3.0 * ref.steady_state_error_m, atol=1e-12)


def test_offset_initial_up_and_t_start():
    # Hover at 2 m until t = 1 s, then a first-order climb to 10 m.
    t = np.arange(0.0, 1.0 + 10 * TAU, DT)
    y = np.where(t < 1.0, 2.0, 2.0 + 8.0 * first_order(np.maximum(t - 1.0, 0.0)))
    m = step_metrics(t, y, initial=2.0, setpoint=10.0, t_start=1.0)
    assert_allclose(m.rise_time_s, TAU * math.log(9.0), atol=1e-6)
    assert_allclose(m.settling_time_s, TAU * math.log(50.0), atol=1e-6)  # from t_start
    # t_start between samples works too
    m2 = step_metrics(t, y, initial=2.0, setpoint=10.0, t_start=1.0 - DT / 3)
    assert_allclose(m2.settling_time_s, TAU * math.log(50.0) + DT / 3, atol=1e-6)


def test_never_reached_gives_nan_not_exception():
    t = np.linspace(0.0, 1.0, 101)
    y = 0.5 * t  # reaches only 50 % of the step
    m = step_metrics(t, y, initial=0.0, setpoint=1.0)
    assert math.isnan(m.rise_time_s)
    assert math.isnan(m.settling_time_s)  # outside the band at the end
    assert m.overshoot_pct == 0.0
    assert_allclose(m.steady_state_error_m, 1.0 - 0.5 * 0.975, rtol=1e-9)
    # moving the wrong way: even the 10 % level is never reached
    m = step_metrics(t, -y, initial=0.0, setpoint=1.0)
    assert math.isnan(m.rise_time_s)


def test_settling_zero_when_never_left_band():
    t = np.linspace(0.0, 1.0, 11)
    y = np.full_like(t, 1.0)  # already at the setpoint (a degenerate trace)
    m = step_metrics(t, y, initial=0.0, setpoint=1.0)
    assert m.settling_time_s == 0.0
    assert m.rise_time_s == 0.0


@pytest.mark.parametrize("kwargs, name", [
    (dict(t=[0.0, 1.0, 2.0], y=[0.0, 1.0]), "t and y"),
    (dict(t=[0.0], y=[0.0]), "t"),
    (dict(t=[0.0, 2.0, 1.0], y=[0.0, 1.0, 1.0]), "t"),
    (dict(t=[0.0, 0.0, 1.0], y=[0.0, 1.0, 1.0]), "t"),
    (dict(t=[0.0, 1.0], y=[0.0, float("nan")]), "y"),
    (dict(t=[[0.0, 1.0]], y=[[0.0, 1.0]]), "t"),
    (dict(setpoint=0.0), "setpoint"),
    (dict(initial=float("nan")), "initial"),
    (dict(settle_band=0.0), "settle_band"),
    (dict(rise_low=0.9, rise_high=0.1), "rise_high"),
    (dict(rise_low=-0.1), "rise_low"),
    (dict(t_start=5.0), "t_start"),
])
def test_step_metrics_validation_names_the_argument(kwargs, name):
    args = dict(t=[0.0, 1.0, 2.0], y=[0.0, 0.5, 1.0], initial=0.0, setpoint=1.0)
    args.update(kwargs)
    t, y = args.pop("t"), args.pop("y")
    with pytest.raises(ValueError) as err:
        step_metrics(t, y, **args)
    assert str(err.value).startswith(name)


# --------------------------------------------------------------------------- python-control

def _compare_with_step_info(t, y, setpoint):
    ours = step_metrics(t, y, initial=0.0, setpoint=setpoint)
    info = control.step_info(y, t, yfinal=setpoint, SettlingTimeThreshold=0.02,
                             RiseTimeLimits=(0.1, 0.9))
    dt = float(np.max(np.diff(t)))
    # step_info takes the first sample at/after each rise threshold (each late
    # by [0, dt)), so the difference of the two differs from ours by < dt.
    assert abs(info["RiseTime"] - ours.rise_time_s) < dt
    # step_info's settling time is the first sample after the last one outside
    # the band; ours is the interpolated crossing inside that interval.
    assert 0.0 <= info["SettlingTime"] - ours.settling_time_s <= dt + 1e-12
    # Overshoot and peak are sample-based in both.
    assert_allclose(ours.overshoot_pct, info["Overshoot"], rtol=1e-9, atol=1e-12)
    assert_allclose(ours.peak_m, info["Peak"], rtol=1e-12)
    assert_allclose(ours.peak_time_s, info["PeakTime"], rtol=1e-12)
    return ours, info


@pytest.mark.parametrize("dt", [1e-3, 1e-2, 0.05])
def test_agrees_with_python_control_first_order(dt):
    t = np.arange(0.0, 10.0 * TAU, dt)
    _compare_with_step_info(t, 3.0 * first_order(t), 3.0)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
@pytest.mark.parametrize("dt", [1e-3, 2e-2])
def test_agrees_with_python_control_second_order(zeta, dt):
    wn = 2.0
    sys = control.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2])
    t = np.arange(0.0, 15.0, dt)
    resp = control.step_response(sys, t)
    ours, info = _compare_with_step_info(t, np.squeeze(resp.outputs), 1.0)
    assert_allclose(ours.overshoot_pct, analytic_overshoot_pct(zeta), rtol=2e-3)


def test_agrees_with_python_control_on_a_ramp():
    t = np.linspace(0.0, 4.0, 41)
    y = np.clip(t / 2.0, 0.0, 1.0) * 5.0
    _compare_with_step_info(t, y, 5.0)


# --------------------------------------------------------------------------- disturbance

def test_disturbance_metrics_on_a_synthetic_gust_response():
    # Hold 5 m; an upward gust from 15 s to 17 s pushes the vehicle up, which
    # then recovers exponentially: d = A (1 - exp(-(t-15)/tau)) during the
    # gust, d(17) exp(-(t-17)/tau) after it.
    A, tau, t1, t2 = 0.5, 0.4, 15.0, 17.0
    t = np.arange(0.0, 30.0, DT)
    d = np.where(t < t1, 0.0, A * (1.0 - np.exp(-(np.minimum(t, t2) - t1) / tau)))
    d_end = A * (1.0 - math.exp(-(t2 - t1) / tau))
    d = np.where(t > t2, d_end * np.exp(-(t - t2) / tau), d)
    m = disturbance_metrics(t, 5.0 + d, setpoint=5.0, disturbance_start_s=t1,
                            disturbance_end_s=t2, band_m=0.05)
    assert isinstance(m, DisturbanceMetrics)
    assert_allclose(m.peak_deviation_m, d_end, rtol=1e-9)
    assert_allclose(m.peak_deviation_signed_m, d_end, rtol=1e-9)
    assert_allclose(m.peak_time_after_start_s, t2 - t1, atol=DT)
    assert_allclose(m.recovery_time_s, tau * math.log(d_end / 0.05), atol=1e-6)
    assert m.left_band
    iae_during = A * ((t2 - t1) - tau * (1.0 - math.exp(-(t2 - t1) / tau)))
    assert_allclose(m.iae_during_m_s, iae_during, rtol=1e-6)
    iae_after = d_end * tau * (1.0 - math.exp(-(t[-1] - t2) / tau))
    assert_allclose(m.iae_after_m_s, iae_after, rtol=1e-6)
    assert "recovery_time_s" in m.definitions

    # Mirror image: a downward push gives a negative signed peak, same rest.
    mm = disturbance_metrics(t, 5.0 - d, setpoint=5.0, disturbance_start_s=t1,
                             disturbance_end_s=t2, band_m=0.05)
    assert_allclose(mm.peak_deviation_signed_m, -d_end, rtol=1e-9)
    assert_allclose(mm.recovery_time_s, m.recovery_time_s, rtol=1e-12)


def test_disturbance_not_recovered_and_never_left():
    t = np.linspace(0.0, 10.0, 1001)
    drift = np.where(t < 2.0, 0.0, 0.1 * (t - 2.0))
    m = disturbance_metrics(t, drift, setpoint=0.0, disturbance_start_s=2.0,
                            disturbance_end_s=4.0, band_m=0.05)
    assert math.isnan(m.recovery_time_s)
    assert_allclose(m.peak_deviation_m, 0.8)
    small = disturbance_metrics(t, 0.01 * np.sin(t), setpoint=0.0, disturbance_start_s=2.0,
                                disturbance_end_s=4.0, band_m=0.05)
    assert small.recovery_time_s == 0.0 and not small.left_band


@pytest.mark.parametrize("kwargs, name", [
    (dict(disturbance_start_s=-1.0), "disturbance_start_s"),
    (dict(disturbance_end_s=1.0), "disturbance_end_s"),
    (dict(disturbance_end_s=11.0), "disturbance_end_s"),
    (dict(band_m=0.0), "band_m"),
    (dict(setpoint=float("inf")), "setpoint"),
])
def test_disturbance_validation_names_the_argument(kwargs, name):
    args = dict(setpoint=0.0, disturbance_start_s=2.0, disturbance_end_s=4.0, band_m=0.1)
    args.update(kwargs)
    t = np.linspace(0.0, 10.0, 11)
    with pytest.raises(ValueError) as err:
        disturbance_metrics(t, np.zeros_like(t), **args)
    assert str(err.value).startswith(name)


# --------------------------------------------------------------------------- time-optimal

PLANT = dict(mass_kg=4.0, thrust_coeff=1.2953e-5, min_rotor_speed_rad_s=700.0,
             max_rotor_speed_rad_s=1000.0)


def test_time_optimal_climb_paper_values():
    a_up = 4 * 1.2953e-5 * 1000.0 ** 2 / 4.0 - 9.81
    a_dn = 9.81 - 4 * 1.2953e-5 * 700.0 ** 2 / 4.0
    assert_allclose(time_optimal_climb_s(1.0, **PLANT),
                    math.sqrt(2.0 * (1 / a_up + 1 / a_dn)), rtol=1e-12)
    assert_allclose(time_optimal_climb_s(1.0, **PLANT), 1.10, atol=0.005)
    assert_allclose(time_optimal_climb_s(8.0, **PLANT), 3.12, atol=0.005)
    assert_allclose(time_optimal_climb_s(-8.0, **PLANT), time_optimal_climb_s(8.0, **PLANT))
    assert time_optimal_climb_s(0.0, **PLANT) == 0.0


def test_time_optimal_climb_is_a_rest_to_rest_move():
    # Integrate the bang-bang profile with the switch time implied by the formula.
    d = 8.0
    a_up = 4 * 1.2953e-5 * 1000.0 ** 2 / 4.0 - 9.81
    a_dn = 9.81 - 4 * 1.2953e-5 * 700.0 ** 2 / 4.0
    T = time_optimal_climb_s(d, **PLANT)
    t1 = T * a_dn / (a_up + a_dn)  # a_up t1 = a_dn (T - t1)
    v_peak = a_up * t1
    z = 0.5 * a_up * t1 ** 2 + v_peak * (T - t1) - 0.5 * a_dn * (T - t1) ** 2
    assert_allclose(v_peak - a_dn * (T - t1), 0.0, atol=1e-12)
    assert_allclose(z, d, rtol=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    (dict(max_rotor_speed_rad_s=800.0), "max_rotor_speed_rad_s"),  # 4 b w^2 < m g
    (dict(min_rotor_speed_rad_s=900.0, max_rotor_speed_rad_s=1000.0), "min_rotor_speed_rad_s"),
    (dict(max_rotor_speed_rad_s=600.0), "max_rotor_speed_rad_s"),  # below min
    (dict(mass_kg=0.0), "mass_kg"),
    (dict(thrust_coeff=-1.0), "thrust_coeff"),
    (dict(mass_kg=float("nan")), "mass_kg"),
])
def test_time_optimal_climb_validation(kwargs, name):
    with pytest.raises(ValueError) as err:
        time_optimal_climb_s(1.0, **{**PLANT, **kwargs})
    assert str(err.value).startswith(name)
    with pytest.raises(ValueError, match="distance_m"):
        time_optimal_climb_s(float("inf"), **PLANT)
