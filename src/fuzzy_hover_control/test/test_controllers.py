"""Controllers: a few closed-loop findings (headless.fly on QuadSim, metrics.step_metrics),
PD presets, PID anti-windup, derivative estimation, non-finite inputs. The paper
comparison (fuzzy PD settling, Corke overshoot, ...) is in test_closed_loop.py."""

import math

import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.flight.controllers import (PD, PID, ControlOutput, FuzzyPD,
                                                  FuzzyPDParams, PDParams, PIDParams,
                                                  make_controller)
from fuzzy_hover_control.mission.compare import DT_S, step_scenario
from fuzzy_hover_control.flight.derivative import RateEstimator
from fuzzy_hover_control.mission.headless import evaluate, fly

M, B, G = 4.0, 1.2953e-5, 9.81  # kg, N s^2, m/s^2


def climb(controller, setpoint_m, duration_s=30.0):
    """Step metrics of ``controller`` climbing from the ground to ``setpoint_m``,
    flown by the one headless loop (QuadSim at 500 Hz) and measured by
    :func:`metrics.step_metrics` (2 % band)."""
    sc = step_scenario(setpoint_m, duration_s)
    trace = fly(sc, controller, controller.quad, dt_s=DT_S)
    return evaluate(trace, sc).step


def test_centroid_variant_does_not_settle():
    """Finding: with the paper's literal sets the centroid curve has ~zero
    slope at e = 0 (P and D), so the loop has no stiffness/damping there."""
    m = climb(FuzzyPD(FuzzyPDParams(defuzz="centroid")), 1.0)
    assert m.overshoot_pct > 5.0 or not math.isfinite(m.settling_time_s)


def test_pd_corke_preset_gains():
    c = PD(PDParams(preset="corke"))
    assert (c.kp, c.kd) == (40.0, 40.0)


def test_pd_loop_shaping_reproduces_paper_climb():
    """LOOP_SHAPING_DESIGN was fitted to the paper's 0 -> 8 m climb on this loop."""
    m = climb(PD(), 8.0, duration_s=40.0)
    assert_allclose((m.rise_time_s, m.settling_time_s), (5.804, 13.9), atol=0.15)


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


@pytest.mark.parametrize("kind,params", [
    ("fuzzy_pd", {}), ("fuzzy_pd", {"defuzz": "centroid"}), ("pd", {}),
    ("pd", {"preset": "custom", "kp_rad_s_per_m": 1e5, "kd_rad_per_m": 1e5}),
    ("pid", {}), ("pid", {"integral_zone_m": 0.0, "ki_rad_s2_per_m": 0.0})])
def test_absurd_finite_inputs_never_give_nonfinite_output(kind, params):
    """Huge finite altitudes and stamps overflow e, de/dt or kp e: the safe
    command answers, every field stays finite, and control resumes."""
    c = make_controller(kind, params)
    seq = [(0.0, 0.0), (1e-9, 1e308), (2e-9, -1e308), (3e-9, 1e308), (1e9, -1e308),
           (1e9 + 1e-9, 1.7e308), (2e9, 1e6), (2e9 + 0.002, -5.0)]
    for t, z in seq:
        out = c.update(t, z, 8.0)
        assert all(math.isfinite(v) for v in out[:6]), (t, z, out)
        assert c.min_rad_s <= out.rotor_speed_rad_s <= c.max_rad_s
    assert c.update(2e9 + 0.004, 1.0, 8.0).valid


def test_rate_estimator_rejects_overflow():
    r = RateEstimator(cutoff_hz=0.0)
    r.update(0.0, 0.0)
    assert r.update(1e-300, 1e10) == 0.0 and r.rejected == 1  # quotient overflows
    assert_allclose(r.update(1.0, 2.0), 2.0)  # history kept from (0, 0)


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


# ---------------------------------------------------------------- five sets per part
FIVE = dict(error_range_m=5.0, error_points_m=(-4.0, -1.0, 0.0, 0.5, 3.0),
            p_output_range_rad_s=300.0, p_output_points_rad_s=(-200.0, -150.0, 0.0, 100.0, 200.0))


def test_five_set_height_map_is_piecewise_linear_through_the_points():
    """NB, NS, Z, PS, PB with rules NB->NB .. PB->PB: under height defuzz the P
    map runs through (p0, (q0 - S)/2), (p1, q1), (p2, q2), (p3, q3),
    (p4, (q4 + S)/2), linear in between and flat outside [p0, p4]."""
    import numpy as np
    from fuzzy_hover_control.flight.controllers import build_fuzzy_parts
    fp, _ = build_fuzzy_parts(FuzzyPDParams(**FIVE))
    assert [s.name for s in fp.input_sets] == ["NB", "NS", "Z", "PS", "PB"]
    xp = [-4.0, -1.0, 0.0, 0.5, 3.0]
    yp = [(-200.0 - 300.0) / 2, -150.0, 0.0, 100.0, (200.0 + 300.0) / 2]
    xs = np.linspace(-5.0, 5.0, 401)
    assert_allclose([fp(x) for x in xs], np.interp(xs, xp, yp), atol=1e-9)
    # centroid defuzzification also runs on five sets (monotone, odd-ish)
    fc, _ = build_fuzzy_parts(FuzzyPDParams(**FIVE, defuzz="centroid"))
    vals = [fc(x) for x in xs]
    assert all(np.diff(vals) >= -1e-9)


def test_five_set_symmetric_map_is_odd_and_concave_on_each_side():
    import numpy as np
    from fuzzy_hover_control.flight.controllers import build_fuzzy_parts
    p = FuzzyPDParams(error_range_m=4.0, error_points_m=(-4.0, -0.5, 0.0, 0.5, 4.0),
                      p_output_range_rad_s=250.0,
                      p_output_points_rad_s=(-250.0, -150.0, 0.0, 150.0, 250.0),
                      error_rate_range_m_s=2.0, error_rate_points_m_s=(-2.0, -0.4, 0.0, 0.4, 2.0),
                      d_output_range_rad_s=100.0,
                      d_output_points_rad_s=(-100.0, -60.0, 0.0, 60.0, 100.0))
    fp, fd = build_fuzzy_parts(p)
    xs = np.linspace(0.0, 4.0, 81)
    assert_allclose([fp(-x) for x in xs], [-fp(x) for x in xs], atol=1e-9)
    assert fp(0.0) == 0.0 and fp(0.5) == pytest.approx(150.0) and fp(4.0) == pytest.approx(250.0)
    slopes = np.diff([fp(x) for x in xs]) / np.diff(xs)
    assert slopes[0] == pytest.approx(300.0) and slopes[-1] == pytest.approx(100.0 / 3.5)
    assert fd(0.4) == pytest.approx(60.0) and fd(-2.0) == pytest.approx(-100.0)


def test_paper_defaults_unchanged_by_five_set_support():
    from fuzzy_hover_control.flight.controllers import build_fuzzy_parts
    fp, fd = build_fuzzy_parts(FuzzyPDParams())
    assert [s.name for s in fp.input_sets] == ["NS", "Z", "PS"]
    assert fp(7.5) == pytest.approx(500.0) and fd(-2.5) == pytest.approx(-250.0)
    assert fp(20.0) == pytest.approx(1000.0)


@pytest.mark.parametrize("field,value,match", [
    ("error_points_m", (-1.0, 0.0, 1.0, 2.0), "expected"),
    ("error_points_m", (-1.0, 0.0), "expected"),
    ("error_points_m", (-1.0, 0.5, 0.0, 0.5, 1.0), "strictly increasing"),
    ("error_points_m", (-6.0, -1.0, 0.0, 1.0, 2.0), "inside"),
    ("p_output_points_rad_s", (-200.0, -150.0, 0.0, 100.0, 400.0), "inside"),
])
def test_five_set_validation(field, value, match):
    with pytest.raises(ValueError, match=match):
        FuzzyPDParams(**{**FIVE, field: value})


def test_five_set_input_needs_five_set_output():
    with pytest.raises(ValueError, match="same number of sets"):
        FuzzyPDParams(error_range_m=5.0, error_points_m=(-4.0, -1.0, 0.0, 0.5, 3.0))
    with pytest.raises(ValueError, match="same number of sets"):
        FuzzyPDParams(p_output_points_rad_s=(-900.0, -100.0, 0.0, 100.0, 900.0))
