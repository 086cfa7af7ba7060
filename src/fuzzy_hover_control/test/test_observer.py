"""The vertical-channel observer (flight/observer.py) and the fuzzy PD options
built on it: disturbance feed-forward and authority scheduling (no ROS)."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.mission.fleet import Perturbations, simulate
from fuzzy_hover_control.flight.batch_controllers import BatchFuzzyPD
from fuzzy_hover_control.flight.observer import BatchObserver
from fuzzy_hover_control.flight.controllers import (AUTHORITY_SCALE_LIMITS, FuzzyPD,
                                                  FuzzyPDParams, braking_authority)
from fuzzy_hover_control.mission.headless import SensorDelay, evaluate, fly
from fuzzy_hover_control.flight.observer import AltitudeObserver, observer_gains
from fuzzy_hover_control.mission.scenario import load_scenario
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

SCENARIOS = Path(__file__).resolve().parents[3] / "config" / "scenarios"
Q = QuadParams()
K = 4.0 * Q.thrust_coeff_n_s2 / Q.mass_kg      # m/s^2 per (rad/s)^2
W_H = hover_rotor_speed_rad_s(Q)               # 870.3 rad/s
OBS = dict(observer_bandwidth_rad_s=20.0)


@pytest.mark.parametrize("bw, dt", [(20.0, 0.002), (5.0, 0.01), (200.0, 0.05), (1.0, 0.9)])
def test_gains_put_all_three_error_poles_at_exp_minus_bandwidth_dt(bw, dt):
    a, b, c = observer_gains(bw, dt)
    A = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    L = np.array([a, b / dt, 2.0 * c / dt ** 2])
    err = (np.eye(3) - np.outer(L, [1.0, 0.0, 0.0])) @ A   # e_{k+1} = err @ e_k
    th = math.exp(-bw * dt)
    assert_allclose(np.poly(err), np.poly([th, th, th]), rtol=0, atol=1e-12)


def _feed(obs, times, z, w):
    for t, zi in zip(times, z):
        out = obs.update(t, zi)
        obs.applied(w)
    return out


def test_constant_disturbance_and_rate_are_recovered():
    """A vehicle 20 % heavier than the model at a constant 900 rad/s (no
    drag, in model and data): the true acceleration is K w^2 / 1.2 - g; the
    observer finds the rate and the unexplained part (K w^2 (1/1.2 - 1)) to
    1e-6 within 2 s at 20 rad/s."""
    w = 900.0
    acc = K * w * w / 1.2 - Q.gravity_m_s2
    t = np.arange(0, 2001) * 0.002
    z = 3.0 + 0.4 * t + 0.5 * acc * t * t
    obs = AltitudeObserver(20.0, dataclasses.replace(Q, drag_coeff=0.0))
    obs.update(t[0], z[0])
    obs.applied(w)
    zh, vh, dh = _feed(obs, t[1:], z[1:], w)
    assert_allclose([zh, vh, dh], [z[-1], 0.4 + acc * t[-1], K * w * w * (1 / 1.2 - 1)],
                    rtol=0, atol=1e-6)


@pytest.mark.parametrize("mass_scale, thrust_scale", [(1.2, 1.0), (0.8, 1.1), (1.0, 0.9)])
def test_hover_speed_of_a_hovering_vehicle_is_its_true_hover_speed(mass_scale, thrust_scale):
    """Altitude held still at the true hover speed sqrt(m/b) x 870.3 rad/s:
    the observer's hover speed converges to it (d = g - K w^2)."""
    w_true = W_H * math.sqrt(mass_scale / thrust_scale)
    obs = AltitudeObserver(20.0, Q)
    t = np.arange(0, 1501) * 0.002
    _feed(obs, t, np.full_like(t, 5.0), w_true)
    assert obs.hover_speed_rad_s() == pytest.approx(w_true, abs=1e-6)


def test_drag_is_modelled_so_a_nominal_climb_leaves_d_near_zero():
    """The nominal vehicle climbing 0 -> 8 m with the paper's sets: once off
    the ground |d| stays below 0.05 m/s^2 (measured 0.001) with the drag in
    the model; without it d is the drag, ~0.6 m/s^2 at the peak climb rate."""
    sc = dataclasses.replace(load_scenario("hover_8m_gust", SCENARIOS), duration_s=8.0,
                             gust=None)
    peaks = {}
    for label, quad_model in (("drag", Q), ("no drag", dataclasses.replace(Q, drag_coeff=0.0))):
        obs = AltitudeObserver(20.0, quad_model)
        c = FuzzyPD(FuzzyPDParams(), Q)
        tr = fly(sc, c, Q)
        d = []
        for t, z, w in zip(tr.t_s, tr.altitude_m, tr.command_rad_s):
            d.append(obs.update(t, z)[2])
            obs.applied(w)
        d = np.array(d)
        peaks[label] = float(np.abs(d[tr.t_s > 0.5]).max())
    print(f"\npeak |d| after take-off: {peaks}")
    assert peaks["drag"] < 0.05 and peaks["no drag"] > 0.3


def test_hover_speed_is_clamped_to_the_rotor_limits():
    obs = AltitudeObserver(20.0, Q)
    obs.d = 50.0            # pushed up hard: no thrust needed
    assert obs.hover_speed_rad_s() == Q.min_rotor_speed_rad_s
    obs.d = -50.0
    assert obs.hover_speed_rad_s() == Q.max_rotor_speed_rad_s


def test_sample_handling_matches_the_rate_estimator_rules():
    obs = AltitudeObserver(20.0, Q)
    assert obs.update(1.0, 2.0) == (2.0, 0.0, 0.0)           # first sample
    obs.applied(W_H)
    state = obs.update(1.002, 2.001)
    assert obs.update(1.002, 7.0) == state and obs.repeated == 1
    assert obs.update(1.001, 7.0) == state and obs.dropped == 1
    for bad in ((math.nan, 2.0), (1.004, math.inf), (1.004, math.nan)):
        assert obs.update(*bad) == state
    assert obs.rejected == 3
    assert obs.update(1.004, 1e308) == state and obs.rejected == 4   # overflow: held
    obs.applied(math.nan)                                   # ignored
    d = obs.d
    z, v, d2 = obs.update(3.5, 4.0)                          # gap > 1 s: restart, keep d
    assert (z, d2) == (4.0, d) and v == pytest.approx((4.0 - state[0]) / 2.498)
    obs.reset()
    assert not obs.initialized and (obs.z, obs.v, obs.d) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("bw", [0.0, -1.0, math.inf, math.nan, "20"])
def test_bad_bandwidth_is_refused(bw):
    with pytest.raises(ValueError, match="bandwidth"):
        AltitudeObserver(bw, Q)


@pytest.mark.parametrize("name", ["disturbance_feedforward", "authority_scheduling"])
def test_options_need_the_observer(name):
    with pytest.raises(ValueError, match=f"'{name}'.*observer_bandwidth_rad_s"):
        FuzzyPDParams(**{name: True})
    FuzzyPDParams(**{name: True}, **OBS)   # fine with it


def test_authority_scale():
    """1 at the nominal hover speed; a light vehicle (lower hover speed) has
    less braking downward (< 1 for e > 0: it brakes earlier) and more upward,
    which is clipped to 1 (a stronger brake changes nothing); at least 0.1."""
    c = FuzzyPD(FuzzyPDParams(authority_scheduling=True, **OBS))
    assert c._authority_scale(1.0, W_H) == pytest.approx(1.0)
    assert c._authority_scale(-1.0, W_H) == pytest.approx(1.0)
    dn, up = braking_authority(Q, 760.0)
    dn0, up0 = braking_authority(Q, W_H)
    assert c._authority_scale(2.0, 760.0) == pytest.approx(dn / dn0) and dn / dn0 < 0.5
    assert up / up0 > 2 and c._authority_scale(-2.0, 760.0) == 1.0
    assert AUTHORITY_SCALE_LIMITS == (0.1, 1.0)
    assert c._authority_scale(2.0, 701.0) == 0.1
    _, heavy_up = braking_authority(Q, 950.0)   # heavy: brakes harder going down, weaker up
    assert c._authority_scale(2.0, 950.0) == 1.0
    assert heavy_up / up0 < 0.5 and c._authority_scale(-2.0, 950.0) == pytest.approx(heavy_up / up0)


def _heavy_hover(params, mass_scale=1.15, duration_s=20.0):
    """Climb to 8 m with a vehicle heavier than the controller's model."""
    sc = dataclasses.replace(load_scenario("hover_8m_gust", SCENARIOS), duration_s=duration_s,
                             gust=None)
    true = dataclasses.replace(Q, mass_kg=Q.mass_kg * mass_scale)
    c = FuzzyPD(params, Q)
    return c, fly(sc, c, true), sc


def test_disturbance_feedforward_removes_the_offset_of_a_heavier_vehicle():
    """Paper sets, vehicle 15 % heavier than configured: with the nominal
    hover speed the PD parts leave a steady error of ~0.9 m; with the
    observer's feed-forward it is below 1 mm, and the i part is the hover
    speed correction (sqrt(1.15) - 1) x 870.3 = 62.98 rad/s."""
    _, tr, sc = _heavy_hover(FuzzyPDParams())
    plain = evaluate(tr, sc).step.steady_state_error_m
    c, tr, sc = _heavy_hover(FuzzyPDParams(disturbance_feedforward=True, **OBS))
    comp = evaluate(tr, sc).step.steady_state_error_m
    print(f"\nsteady error, mass x1.15: nominal feed-forward {plain:.3f} m, "
          f"observer feed-forward {comp * 1000:.3f} mm")
    assert abs(plain) > 0.5 and abs(comp) < 1e-3
    assert tr.i_part_rad_s[-1] == pytest.approx((math.sqrt(1.15) - 1.0) * W_H, abs=0.1)
    assert c.observer.hover_speed_rad_s() == pytest.approx(W_H * math.sqrt(1.15), abs=0.1)


def test_observer_rate_is_far_less_noisy_than_the_differentiated_rate():
    """5 mm of altitude noise at 500 Hz on a vehicle held at 5 m: the 10 Hz
    differentiator's rate has ~0.3 m/s std, the 20 rad/s observer's < 0.03 m/s."""
    rng = np.random.default_rng(4)
    t = np.arange(0, 5001) * 0.002
    z = 5.0 + 0.005 * rng.standard_normal(len(t))
    paper, obs = FuzzyPD(), FuzzyPD(FuzzyPDParams(**OBS))
    rates = {}
    for name, c in (("paper", paper), ("observer", obs)):
        r = []
        for ti, zi in zip(t, z):
            out = c.update(ti, zi, 5.0)
            r.append(out.error_rate_m_s)
        rates[name] = float(np.std(r[1000:]))
    print(f"\nrate noise std: {rates}")
    assert rates["paper"] > 0.2 and rates["observer"] < 0.03


def test_reset_forgets_the_observer():
    c, _, _ = _heavy_hover(FuzzyPDParams(disturbance_feedforward=True, **OBS), duration_s=5.0)
    assert c.observer.initialized and c.observer.d != 0.0
    c.reset()
    assert not c.observer.initialized and c.observer.d == 0.0


@pytest.mark.parametrize("opts", [OBS, dict(disturbance_feedforward=True, **OBS),
                                  dict(disturbance_feedforward=True, authority_scheduling=True,
                                       **OBS)])
def test_batch_observer_equals_scalar(opts):
    """hover_8m_gust with every observer option, three vehicles (one
    perturbed, one with a 3-step delay): each column equals its scalar run."""
    sc = load_scenario("hover_8m_gust", SCENARIOS)
    p = FuzzyPDParams(**opts)
    pert = Perturbations(mass_scale=np.array([1.0, 1.12, 1.0]),
                               thrust_scale=np.array([1.0, 0.95, 1.0]),
                               delay_steps=np.array([0, 0, 3]))
    tr = simulate(sc, BatchFuzzyPD(3, p), perturb=pert)
    for i, (m, b, d) in enumerate(zip(pert.mass_scale, pert.thrust_scale, pert.delay_steps)):
        true = dataclasses.replace(Q, mass_kg=Q.mass_kg * m,
                                   thrust_coeff_n_s2=Q.thrust_coeff_n_s2 * b)
        ref = fly(sc, SensorDelay(FuzzyPD(p, Q), int(d)), true)
        assert_allclose(tr.altitude_m[:, i], ref.altitude_m, rtol=0, atol=1e-8)
        assert_allclose(tr.command_rad_s[:, i], ref.command_rad_s, rtol=0, atol=1e-6)


def test_batch_observer_equals_scalar_on_every_kind_of_stamp():
    """First sample, steps, a repeated and an out-of-order stamp, a gap over
    max_gap_s, changing rotor speeds: BatchObserver == AltitudeObserver."""
    seq = [(0.0, 1.0, 900.0), (0.002, 1.001, 950.0), (0.004, 1.003, 800.0),
           (0.004, 9.0, 800.0), (0.003, 9.0, 870.0), (0.006, 1.004, 1000.0),
           (1.5, 3.0, 870.0), (1.502, 3.01, 700.0), (1.52, 3.02, 870.0)]
    ref = AltitudeObserver(20.0, Q)
    bat = BatchObserver(2, 20.0, Q)
    for t, z, w in seq:
        zr, vr, dr = ref.update(t, z)
        zb, vb = bat.update(np.array([t, t]), np.array([z, z]))
        assert_allclose([zb[0], vb[0], bat.d[0]], [zr, vr, dr], rtol=1e-12, atol=1e-12)
        assert bat.hover_speed_rad_s()[1] == pytest.approx(ref.hover_speed_rad_s(), abs=1e-9)
        ref.applied(w)
        bat.applied(np.array([w, w]))


def test_rotor_minimum_zero_and_a_vehicle_pushed_up_gives_finite_commands():
    """Rotor minimum 0 (allowed): a vehicle resting on a block 0.3 m up with
    the setpoint at 0 drives the observer's d above g, its hover speed to 0;
    the authority scale falls back to 1 and every command stays finite
    (scalar and batch)."""
    q0 = dataclasses.replace(Q, min_rotor_speed_rad_s=0.0)
    p = FuzzyPDParams(disturbance_feedforward=True, authority_scheduling=True,
                      observer_bandwidth_rad_s=10.0)
    c = FuzzyPD(p, q0)
    bc = BatchFuzzyPD(1, p, q0)
    rng = np.random.default_rng(2)
    zero_hover = 0
    for k in range(10000):
        t, z = k * 0.002, 0.3 + 0.001 * rng.standard_normal()
        out = c.update(t, z, 0.0)
        w, _ = bc.update(np.array([t]), np.array([z]), 0.0)
        assert math.isfinite(out.rotor_speed_rad_s) and np.isfinite(w).all()
        zero_hover += c.observer.hover_speed_rad_s() == 0.0
    assert zero_hover > 100                   # d >= g happened, many times
    assert c._authority_scale(1.0, 0.0) == 1.0


def test_batch_refuses_mixed_structures():
    with pytest.raises(ValueError, match="observer_bandwidth_rad_s"):
        BatchFuzzyPD(2, [FuzzyPDParams(), FuzzyPDParams(**OBS)])
