"""bench/rotorpy_se3.py: RotorPy's SE3 controller flies our plant through the adapter
(the bench peers: `make test` and `make bench` install them into bench/.peers)."""

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[1]
PEERS = ROOT / "bench" / ".peers"


@pytest.fixture(scope="module")
def se3():
    if PEERS.is_dir() and str(PEERS) not in sys.path:
        sys.path.append(str(PEERS))
    try:
        import rotorpy.controllers.quadrotor_control  # noqa: F401
    except Exception as exc:  # not installed, or an import-time dependency missing
        pytest.skip(f"rotorpy is not importable ({exc}); make bench installs it into bench/.peers")
    spec = importlib.util.spec_from_file_location("rotorpy_se3", ROOT / "bench" / "rotorpy_se3.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_allocation_of_rotorpy_equals_our_mixing(se3):
    from fuzzy_hover_control.flight.mixer import rotor_mixing_matrix
    from quad_sim.vehicle import QuadParams
    q = QuadParams()
    c = se3.SE3Position(q)
    f_to_tm = np.array(c.ctrl.f_to_TM)      # forces -> (T, tau) in RotorPy
    ours = np.array(rotor_mixing_matrix(q)) / q.thrust_coeff_n_s2   # per unit force
    assert_allclose(f_to_tm, ours, atol=1e-12)


def test_se3_holds_our_vehicle_at_the_setpoint(se3):
    from fuzzy_hover_control.mission.position_metrics import evaluate_position
    from fuzzy_hover_control.mission.position_mission import fly_run
    from fuzzy_hover_control.mission.scenario import Scenario
    sc = Scenario(name="hold", duration_s=3.0, hold="position", initial_position_m=(0.0, 0.0, 8.0),
                  position_setpoint_m=(0.5, 0.0, 8.0))
    tr = fly_run(sc, "rotorpy_se3", controller=se3.SE3Position())
    m = evaluate_position(tr, sc)
    assert not m.crashed
    assert m.final_error_m < 0.2                     # moved most of the 0.5 m in 3 s
    assert math.isfinite(m.max_tilt_deg) and m.max_tilt_deg < 30.0


@pytest.mark.slow
def test_the_tuned_fuzzy_preset_holds_closer_than_rotorpy_se3_with_its_bench_gains(se3):
    """Issue 18's target against RotorPy SE3 (README, docs/position_mode.md): on
    position_hold_wind SE3 with the gains make bench tuned (bench/rotorpy_se3.json)
    holds to the 0.210 m RMS the table quotes, and the tuned fuzzy_position preset
    holds closer; neither crashes."""
    from fuzzy_hover_control.mission.params_file import controller_gains, vehicle_params
    from fuzzy_hover_control.mission.position_metrics import evaluate_position
    from fuzzy_hover_control.mission.position_mission import fly_run
    from fuzzy_hover_control.mission.scenario import load_scenario
    config = ROOT / "config"
    quad = vehicle_params(config / "hover.yaml")
    sc = load_scenario("position_hold_wind", config / "scenarios")
    bench = json.loads((ROOT / "bench" / "rotorpy_se3.json").read_text())
    m_se3 = evaluate_position(fly_run(sc, "rotorpy_se3", quad,
                                      controller=se3.SE3Position(quad, bench["gains"])), sc)
    m_fuzzy = evaluate_position(fly_run(sc, "fuzzy_position", quad,
                                        gains=controller_gains(config / "fuzzy_position_tuned.yaml")), sc)
    print(f"\nposition_hold_wind rms: RotorPy SE3 {m_se3.rms_position_error_m:.4f} m, "
          f"fuzzy_position {m_fuzzy.rms_position_error_m:.4f} m")
    assert not m_se3.crashed and not m_fuzzy.crashed
    assert_allclose(m_se3.rms_position_error_m, 0.210, atol=0.0005)
    assert m_fuzzy.rms_position_error_m < m_se3.rms_position_error_m
