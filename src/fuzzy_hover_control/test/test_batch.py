"""The vectorised batch loop against the scalar headless loop (no ROS)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.mission.fleet import Perturbations, simulate, throughput
from fuzzy_hover_control.flight.batch_controllers import BatchFuzzyPD, batch_controller
from fuzzy_hover_control.flight.controllers import make_controller
from fuzzy_hover_control.mission.headless import SensorDelay, fly
from fuzzy_hover_control.mission.scenario import load_scenario
from quad_sim.vehicle import QuadParams

SCENARIOS = Path(__file__).resolve().parents[3] / "config" / "scenarios"


@pytest.fixture(scope="module")
def gust():
    return load_scenario("hover_8m_gust", SCENARIOS)


@pytest.mark.parametrize("kind", ["fuzzy_pd", "pd", "pid"])
def test_batch_equals_headless_for_one_vehicle(gust, kind):
    """The whole mission for the fuzzy PD; climb and gust (17.5 s) for the others."""
    sc = gust if kind == "fuzzy_pd" else dataclasses.replace(gust, duration_s=17.5)
    ref = fly(sc, make_controller(kind))
    tr = simulate(sc, batch_controller(kind, 1))
    assert_allclose(tr.t_s, ref.t_s, rtol=0, atol=0)
    assert_allclose(tr.altitude_m[:, 0], ref.altitude_m, rtol=0, atol=1e-9)
    assert_allclose(tr.command_rad_s[:, 0], ref.command_rad_s, rtol=0, atol=1e-6)
    assert np.array_equal(tr.saturated[:, 0], ref.saturated)


def test_batch_vehicles_are_independent_and_perturbations_match_scalar(gust):
    """Three vehicles, two perturbed in mass and b (controller keeps the nominal
    feed-forward): each column equals its own scalar run."""
    q0 = QuadParams()
    mass, thrust = np.array([1.0, 1.17, 0.83]), np.array([1.0, 0.93, 1.08])
    sc = dataclasses.replace(gust, duration_s=12.0, gust=None)
    tr = simulate(sc, batch_controller("pid", 3),
                        perturb=Perturbations(mass_scale=mass, thrust_scale=thrust))
    for i in range(3):
        q = dataclasses.replace(q0, mass_kg=q0.mass_kg * mass[i],
                                thrust_coeff_n_s2=q0.thrust_coeff_n_s2 * thrust[i])
        ref = fly(sc, make_controller("pid", quad=q0), q)
        assert_allclose(tr.altitude_m[:, i], ref.altitude_m, rtol=0, atol=1e-9)


def test_batch_delay_and_gust_match_scalar(gust):
    """Delay 3 steps and a gust moved to 13.3 s, 8 m/s (per-vehicle overrides)."""
    short = dataclasses.replace(gust, duration_s=16.0)
    sc = dataclasses.replace(short, gust=dataclasses.replace(gust.gust, start_s=13.3,
                                                             speed_m_s=8.0))
    tr = simulate(short, batch_controller("fuzzy_pd", 1),
                        perturb=Perturbations(delay_steps=np.array([3]),
                                                    gust_start_s=np.array([13.3]),
                                                    gust_speed_m_s=np.array([8.0])))
    ref = fly(sc, SensorDelay(make_controller("fuzzy_pd"), 3))
    assert_allclose(tr.altitude_m[:, 0], ref.altitude_m, rtol=0, atol=1e-9)


def test_throughput_reports_vehicle_seconds_per_second():
    for n in (1, 10):
        v = throughput(n, 0.5)
        print(f"\nbatch N={n}: {v:.0f} vehicle-sim-s per wall-s")
        assert v > 0


def test_batch_five_sets_equal_scalar(gust):
    """Five sets NB..PB in the P part (and the D part): batch == headless."""
    from fuzzy_hover_control.flight.controllers import FuzzyPDParams
    p = FuzzyPDParams(error_range_m=6.0, error_points_m=(-2.0, -0.3, 0.0, 0.8, 6.0),
                      p_output_range_rad_s=300.0,
                      p_output_points_rad_s=(-300.0, -150.0, 0.0, 120.0, 250.0),
                      error_rate_range_m_s=3.0, error_rate_points_m_s=(-3.0, -1.0, 0.0, 0.5, 3.0),
                      d_output_range_rad_s=200.0,
                      d_output_points_rad_s=(-200.0, -120.0, 0.0, 100.0, 200.0))
    sc = dataclasses.replace(gust, duration_s=17.0)
    ref = fly(sc, make_controller("fuzzy_pd", p))
    tr = simulate(sc, BatchFuzzyPD(2, [p, p]))
    for i in range(2):
        assert_allclose(tr.altitude_m[:, i], ref.altitude_m, rtol=0, atol=1e-9)
    assert np.array_equal(tr.saturated[:, 0], ref.saturated)
