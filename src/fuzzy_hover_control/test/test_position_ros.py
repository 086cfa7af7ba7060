"""mission/position_ros.py without DDS: the controller's parameters of a run, the trace from samples."""

import math
import types

import numpy as np
import pytest

from fuzzy_hover_control.flight.supervisor import CONTROLLER_NODE
from fuzzy_hover_control.mission.position_ros import controller_parameters, position_trace
from quad_sim.physics.frames import quaternion_from_euler_zyx


def scenario(**kw):
    base = dict(duration_s=0.006, initial_position_m=(-1.0, 0.0, 0.0), setpoint_m=8.0, hold="position",
                position_setpoint_m=(-1.0, 0.0, 8.0), position_step=None)
    base.update(kw)
    return types.SimpleNamespace(**base)


def test_position_kinds_fly_position_mode_the_papers_fly_altitude():
    sc = scenario(position_step={"start_s": 10.0, "offset_m": (2.0, 0.0, 0.0)})
    p = controller_parameters(sc, "fuzzy_position")
    assert p == {"hold": "position", "position_controller": "fuzzy_position", "target_x_m": -1.0,
                 "target_y_m": 0.0, "target_altitude_m": 8.0, "step_start_s": 10.0,
                 "step_offset_m": [2.0, 0.0, 0.0]}
    CONTROLLER_NODE.build(p)  # names and values the node accepts
    assert controller_parameters(sc, "fuzzy_pd") == {"hold": "altitude", "controller": "fuzzy_pd",
                                                     "target_altitude_m": 8.0}
    # the paper's scenarios: exactly what the bringup always gave
    paper = scenario(hold="altitude", position_setpoint_m=(), setpoint_m=1.0)
    assert controller_parameters(paper, "pid") == {"controller": "pid", "target_altitude_m": 1.0}


def test_trace_one_row_per_pose_stamp_first_answer_and_held_wind():
    q = quaternion_from_euler_zyx(0.1, -0.2, 0.3)
    pose = [(0.0, (-1.0, 0.0, 0.0), q), (0.002, (-1.0, 0.0, 0.01), q), (0.002, (9.0, 9.0, 9.0), q),
            (0.004, (-1.0, 0.0, 0.02), q), (0.006, (-1.0, 0.0, 0.03), q), (0.008, (0.0, 0.0, 0.0), q)]
    motor = [(0.0, (800.0, 801.0, 802.0, 803.0)), (0.002, (810.0, 811.0, 812.0, 813.0)),
             (0.002, (850.0,) * 4), (0.004, (820.0, 821.0, 822.0, 823.0))]
    state = [(0.0, 801.5, False, "control"), (0.002, 811.5, True, "control"),
             (0.004, 850.0, False, "failsafe")]
    wind = [(0.002, (5.0, 0.0, 0.0)), (0.006, (1.0, 2.0, 3.0))]
    tr = position_trace(pose, motor, state, wind, scenario())
    np.testing.assert_array_equal(tr.t_s, [0.0, 0.002, 0.004, 0.006])   # up to the end
    np.testing.assert_array_equal(tr.position_enu_m[:, 2], [0.0, 0.01, 0.02, 0.03])  # first per stamp
    np.testing.assert_allclose(tr.euler_rad[0], (0.1, -0.2, 0.3), atol=1e-12)
    np.testing.assert_array_equal(tr.rotor_cmd_rad_s[1], [810.0, 811.0, 812.0, 813.0])
    assert math.isnan(tr.rotor_cmd_rad_s[3, 0])  # no answer recorded
    np.testing.assert_array_equal(tr.wind_enu_m_s, [[0, 0, 0], [5, 0, 0], [5, 0, 0], [1, 2, 3]])
    assert list(tr.saturated) == [False, True, False, False]
    assert list(tr.valid) == [True, True, False, False]
    np.testing.assert_array_equal(tr.setpoint_enu_m, [[-1.0, 0.0, 8.0]] * 4)


def test_trace_setpoint_steps_as_the_headless_run_steps_it():
    q = (0.0, 0.0, 0.0, 1.0)
    pose = [(k * 0.002, (0.0, 0.0, 1.0), q) for k in range(4)]
    tr = position_trace(pose, [], [], [], scenario(position_step={"start_s": 0.004,
                                                                  "offset_m": (0.0, 2.0, 0.0)}))
    np.testing.assert_array_equal(tr.setpoint_enu_m[:, 1], [0.0, 0.0, 2.0, 2.0])
    np.testing.assert_array_equal(tr.wind_enu_m_s, np.zeros((4, 3)))


@pytest.mark.parametrize("kind", ["cascade_pid", "fuzzy_position"])
def test_every_position_kind_is_what_the_node_builds_from_its_parameters(kind):
    """The node, given the run's parameters, holds position with ``kind`` at the
    scenario's setpoint and step (shifted 4 m along y for a fleet vehicle)."""
    sc = scenario(position_setpoint_m=(2.0, -3.0, 6.0),
                  position_step={"start_s": 12.0, "offset_m": (0.5, 0.0, -1.0)})
    settings = CONTROLLER_NODE.build(controller_parameters(sc, kind, 4.0))["settings"]
    assert (settings.hold, settings.position_controller) == ("position", kind)
    assert (settings.target_x_m, settings.target_y_m, settings.target_altitude_m) == (2.0, 1.0, 6.0)
    assert (settings.step_start_s, settings.step_offset_m) == (12.0, (0.5, 0.0, -1.0))


def test_a_fleet_vehicle_holds_a_shifted_setpoint_and_its_trace_is_shifted_back():
    from fuzzy_hover_control.mission.position_ros import FLEET_SPACING_Y_M, fleet_offset_y_m
    assert [fleet_offset_y_m(i) for i in range(3)] == [0.0, FLEET_SPACING_Y_M, 2 * FLEET_SPACING_Y_M]
    sc = scenario()
    assert controller_parameters(sc, "cascade_pid", 4.0)["target_y_m"] == 4.0
    assert "target_y_m" not in controller_parameters(sc, "fuzzy_pd", 4.0)  # altitude: no y to hold
    q = (0.0, 0.0, 0.0, 1.0)
    pose = [(k * 0.002, (-1.0, 4.0 + 0.1 * k, 1.0), q) for k in range(4)]
    tr = position_trace(pose, [], [], [], sc, offset_y_m=4.0)
    np.testing.assert_allclose(tr.position_enu_m[:, 1], [0.0, 0.1, 0.2, 0.3], atol=1e-12)
    np.testing.assert_array_equal(tr.setpoint_enu_m[:, 1], [0.0] * 4)  # the scenario's
