"""goal_pose and clicked_point as setpoints: frames, ranges and the yaw (messages, no DDS)."""

import math

import pytest
from geometry_msgs.msg import PointStamped, PoseStamped

from fuzzy_hover_control.flight.position_supervisor import PositionSupervisor
from fuzzy_hover_control.flight.supervisor import ControllerSettings
from fuzzy_hover_control.nodes.steering import (clicked_point_problem, frame_problem,
                                                goal_pose_problem)
from quad_sim.physics.frames import quaternion_from_euler_zyx
from quad_sim.ros.convert import goal_pose_values
from quad_sim.vehicle import QuadParams


def supervisor() -> PositionSupervisor:
    """A supervisor whose controller is never asked: the setpoints are all these tests read."""
    settings = ControllerSettings(hold="position", target_x_m=0.0, target_y_m=0.0,
                                  target_altitude_m=5.0, target_yaw_rad=0.2)
    return PositionSupervisor(object(), settings, QuadParams())


def goal(x: float, y: float, yaw_rad: float, frame: str = "world", z: float = 0.0) -> PoseStamped:
    m = PoseStamped()
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    q = m.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_euler_zyx(0.0, 0.0, yaw_rad)
    return m


def point(x: float, y: float, z: float, frame: str = "world") -> PointStamped:
    m = PointStamped()
    m.header.frame_id = frame
    m.point.x, m.point.y, m.point.z = x, y, z
    return m


@pytest.mark.parametrize("yaw_rad", [0.0, 0.7, -2.5, math.pi - 1e-9])
def test_the_yaw_of_a_goal_pose_is_its_heading_about_world_z(yaw_rad):
    (x, y, z), yaw = goal_pose_values(goal(1.0, 2.0, yaw_rad, z=0.3))
    assert (x, y, z) == (1.0, 2.0, 0.3) and yaw == pytest.approx(yaw_rad, abs=1e-9)


def test_rviz_goal_quaternion_and_an_unnormalised_one():
    m = goal(0.0, 0.0, 0.0)
    q = m.pose.orientation
    q.x, q.y, q.z, q.w = 0.0, 0.0, 2.0, 2.0        # not normalised: 90 deg
    assert goal_pose_values(m)[1] == pytest.approx(math.pi / 2)
    q.z = q.w = 0.0
    assert goal_pose_values(m)[1] is None


def test_goal_pose_sets_x_y_and_yaw_and_keeps_z():
    sup = supervisor()
    assert goal_pose_problem(sup, goal(1.5, -0.5, 0.7, z=0.0)) is None
    assert sup.setpoint.position_enu_m == (1.5, -0.5, 5.0)
    assert sup.setpoint.yaw_rad == pytest.approx(0.7)
    assert goal_pose_problem(sup, goal(3.0, 3.0, 0.1, frame="")) is None   # empty: world


def test_clicked_point_sets_x_y_z_and_keeps_the_yaw():
    sup = supervisor()
    assert clicked_point_problem(sup, point(1.0, 2.0, 3.0)) is None
    assert sup.setpoint == ((1.0, 2.0, 3.0), 0.2)


def test_wrong_frames_and_out_of_range_goals_are_refused_and_change_nothing():
    sup = supervisor()
    before = sup.setpoint
    assert frame_problem("map") == "frame 'map' is not 'world' (no transforms here)"
    assert goal_pose_problem(sup, goal(1.0, 1.0, 0.0, frame="map")) == frame_problem("map")
    assert clicked_point_problem(sup, point(1.0, 1.0, 1.0, frame="base_link")) == frame_problem("base_link")
    assert "within +-10000 m" in goal_pose_problem(sup, goal(2e4, 0.0, 0.0))
    assert "z in [0, 100] m (max_altitude_m)" in clicked_point_problem(sup, point(0.0, 0.0, 150.0))
    m = goal(1.0, 1.0, 0.0)
    m.pose.orientation.w = 0.0
    assert "is no rotation" in goal_pose_problem(sup, m)
    assert sup.setpoint == before
