"""Controllers: closed loop against a local 1-D plant (and QuadSim), PD presets,
PID anti-windup, derivative estimation, non-finite inputs."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.core.controllers import (PD, PID, ControlOutput, FuzzyPD,
                                                  FuzzyPDParams, PDParams, PIDParams,
                                                  make_controller)
from fuzzy_hover_control.core.derivative import RateEstimator

M, B, G = 4.0, 1.2953e-5, 9.81  # kg, N s^2, m/s^2


def plant_1d(controller, setpoint, duration=25.0, dt=0.001, period=0.005):
    """zdd = 4 b w^2 / m - g, w in [700, 1000] rad/s, ground at 0."""
    z = v = 0.0
    ts, zs = [], []
    controller.reset()
    w = controller.update(0.0, z, setpoint).rotor_speed_rad_s
    every = int(round(period / dt))
    for k in range(int(duration / dt) + 1):
        t = k * dt
        if k and k % every == 0:
            w = controller.update(t, z, setpoint).rotor_speed_rad_s
        ts.append(t)
        zs.append(z)
        w_c = min(max(w, 700.0), 1000.0)
        a = 4 * B * w_c ** 2 / M - G
        if z <= 0.0 and v <= 0.0 and a <= 0.0:
            z = v = 0.0
            continue
        z, v = z + v * dt + 0.5 * a * dt * dt, v + a * dt
        if z < 0.0:
            z = v = 0.0
    return np.array(ts), np.array(zs)


def metrics(t, z, sp):
    frac = z / sp
    overshoot = max(0.0, frac.max() - 1.0) * 100
    outside = np.flatnonzero(np.abs(frac - 1.0) > 0.02)
    settled = outside.size == 0 or outside[-1] < len(t) - 1
    settle = t[outside[-1] + 1] if outside.size and settled else (0.0 if settled else math.nan)
    rise = t[np.argmax(frac >= 0.9)] - t[np.argmax(frac >= 0.1)]
    return rise, settle, overshoot


@pytest.mark.parametrize("setpoint", [1.0, 8.0])
def test_fuzzy_pd_default_settles_without_overshoot(setpoint):
    t, z = plant_1d(FuzzyPD(), setpoint)
    rise, settle, ovs = metrics(t, z, setpoint)
    print(f"\nfuzzy_pd 0->{setpoint:g} m: rise {rise:.2f} s, settling {settle:.2f} s, "
          f"overshoot {ovs:.2f} % (paper: {'1.15/1.94' if setpoint == 1 else '4.02/8.975'} s, 0 %)")
    assert math.isfinite(settle) and settle < 10.0
    assert ovs <= 1.0
    assert abs(z[-1] - setpoint) < 0.02 * setpoint


@pytest.mark.parametrize("setpoint", [1.0, 8.0])
def test_fuzzy_pd_on_quadsim(setpoint):
    dyn = pytest.importorskip("quad_sim.core.dynamics")
    from quad_sim.core.params import QuadParams
    sim = dyn.QuadSim(QuadParams())
    c = FuzzyPD()
    ts, zs = [], []
    for k in range(int(25 / 0.005)):
        t = k * 0.005
        w = c.update(t, sim.altitude_m, setpoint).rotor_speed_rad_s
        ts.append(t)
        zs.append(sim.altitude_m)
        sim.step((w,) * 4, (0.0, 0.0, 0.0), 0.005)
    rise, settle, ovs = metrics(np.array(ts), np.array(zs), setpoint)
    print(f"\nQuadSim fuzzy_pd 0->{setpoint:g} m: rise {rise:.2f} s, settling {settle:.2f} s, "
          f"overshoot {ovs:.2f} %")
    assert math.isfinite(settle) and ovs <= 1.0


def test_centroid_variant_does_not_settle():
    """Finding: with the paper's literal sets the centroid curve has ~zero
    slope at e = 0 (P and D), so the loop has no stiffness/damping there."""
    t, z = plant_1d(FuzzyPD(FuzzyPDParams(defuzz="centroid")), 1.0)
    rise, settle, ovs = metrics(t, z, 1.0)
    assert ovs > 5.0 or not math.isfinite(settle)


def test_pd_corke_overshoots_about_18_percent():
    c = PD(PDParams(preset="corke"))
    assert (c.kp, c.kd) == (40.0, 40.0)
    _, _, ovs = metrics(*plant_1d(c, 1.0), 1.0)
    assert 12.0 <= ovs <= 25.0


def test_pd_loop_shaping_reproduces_paper_climb():
    t, z = plant_1d(PD(), 8.0, duration=40.0)
    rise, settle, _ = metrics(t, z, 8.0)
    assert_allclose((rise, settle), (5.804, 13.9), atol=0.15)


def test_command_is_hover_plus_parts_and_clamped():
    c = PD(PDParams(preset="custom", kp_rad_s_per_m=10.0, kd_rad_per_m=0.0))
    out = c.update(0.0, 1.0, 3.0)
    assert_allclose(out.rotor_speed_rad_s, c.hover_rad_s + 20.0)
    assert not out.saturated and out.error_m == 2.0 and out.valid
    out = c.update(0.01, 1.0, 100.0)
    assert out.rotor_speed_rad_s == 1000.0 and out.saturated
    assert isinstance(out, ControlOutput)
    assert_allclose(c.hover_rad_s, math.sqrt(M * G / (4 * B)))


def test_pid_integrator_frozen_while_saturated():
    c = PID(PIDParams(ki_rad_s2_per_m=50.0, integral_zone_m=0.0))
    for k in range(100):  # 0 m on the ground, setpoint 8 m: saturated at max
        out = c.update(0.01 * k, 0.0, 8.0)
        assert out.saturated and out.i_part_rad_s == 0.0
    assert c.integral_rad_s == 0.0
    # unsaturated: it integrates ki * e * dt
    c2 = PID(PIDParams(ki_rad_s2_per_m=50.0, integral_zone_m=0.0))
    c2.update(0.0, 0.0, 0.1)
    c2.update(0.1, 0.0, 0.1)
    assert_allclose(c2.integral_rad_s, 50.0 * 0.1 * 0.1)
    c2.update(0.1, 0.0, 0.1)  # repeated stamp: no time, no integration
    c2.update(0.05, 0.0, 0.1)  # out of order: ignored
    assert_allclose(c2.integral_rad_s, 50.0 * 0.1 * 0.1)


def test_rate_estimator_repeated_out_of_order_nonfinite():
    r = RateEstimator(cutoff_hz=0.0)  # unfiltered: exact difference quotients
    assert r.update(0.0, 0.0) == 0.0
    assert_allclose(r.update(0.1, 0.2), 2.0)
    assert_allclose(r.update(0.1, 5.0), 2.0)  # repeated stamp: held
    assert_allclose(r.update(0.05, -3.0), 2.0)  # out of order: dropped
    assert_allclose(r.update(0.2, math.nan), 2.0)  # rejected
    assert_allclose(r.update(0.2, 0.5), 3.0)  # from the last accepted (0.1, 0.2)
    assert (r.repeated, r.dropped, r.rejected) == (1, 1, 1)


def test_rate_estimator_filter_converges_on_ramp():
    r = RateEstimator(cutoff_hz=5.0)
    for k in range(400):
        est = r.update(0.005 * k, 1.5 * 0.005 * k)
    assert_allclose(est, 1.5, rtol=1e-6)
    r2 = RateEstimator(cutoff_hz=5.0)
    r2.update(0.0, 0.0)
    first = r2.update(0.005, 1.5 * 0.005)
    assert_allclose(first, 1.5 * (1 - math.exp(-0.005 * 2 * math.pi * 5.0)))


@pytest.mark.parametrize("kind", ["fuzzy_pd", "pd", "pid"])
@pytest.mark.parametrize("bad", [(math.nan, 1.0), (1.0, math.inf), (math.nan, math.nan)])
def test_nonfinite_inputs_give_safe_command(kind, bad):
    c = make_controller(kind)
    c.update(0.0, 1.0, 1.0)
    out = c.update(0.01, *bad)
    assert not out.valid and math.isfinite(out.rotor_speed_rad_s)
    assert_allclose(out.rotor_speed_rad_s, c.hover_rad_s)
    assert all(math.isfinite(v) for v in out[:6])
    assert make_controller(kind).update(math.nan, 1.0, 1.0).valid is False
    assert c.update(0.02, 1.0, 1.0).valid


def test_params_validation_and_factory():
    with pytest.raises(ValueError, match="error_points_m"):
        FuzzyPDParams(error_points_m=(1.0, 0.0, 2.0))
    with pytest.raises(ValueError, match="defuzz"):
        FuzzyPDParams(defuzz="mom")
    with pytest.raises(ValueError, match="preset"):
        PDParams(preset="corke", kp_rad_s_per_m=3.0)
    with pytest.raises(ValueError, match="kind"):
        make_controller("lqr")
    with pytest.raises(ValueError, match="unknown parameter"):
        make_controller("fuzzy_pd", {"error_rang_m": 3})
    c = make_controller("fuzzy_pd", {"defuzz": "centroid", "error_points_m": [-5, 0, 5]})
    assert c.params.error_points_m == (-5, 0, 5) and c.p_part.defuzz == "centroid"


def test_print_comparison_table():
    """pytest -s prints every controller next to the paper's numbers."""
    from fuzzy_hover_control.core.compare import report
    text = report(plants=("1d", "quadsim"))
    print("\n" + text)
    assert "fuzzy_pd" in text
