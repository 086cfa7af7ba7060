"""Steering over DDS: RViz2's goal_pose and clicked_point, typed with a plain ``ros2 topic pub``.

A sim_node in lockstep and a controller_node, each test in its own ROS domain
(the ``ros`` fixture, localhost). Each goal is the workspace's ``ros2 topic pub
--once`` as a user types it (reliable, volatile: RViz2's tools offer the same);
the test waits for the controller's one log line and then for the vehicle's
pose inside the settling band of the step (position_metrics.SETTLE_BAND) for a
second of sim time. Every wait is on a condition, never a fixed sleep.
"""

from __future__ import annotations

import math
import subprocess

import pytest
import yaml
from geometry_msgs.msg import PoseStamped

from fuzzy_hover_control.mission.position_metrics import SETTLE_BAND
from hover_msgs.msg import ControllerState
from quad_sim.physics.frames import euler_zyx_from_quaternion
from quad_sim.ros import topics

pytestmark = [pytest.mark.dds, pytest.mark.slow]

START = (0.0, 0.0, 5.0)      # the sim starts there, the setpoint is there [m]
HOLD_SAMPLES = 500           # 1 s of sim time at 500 Hz inside the band
YAW_BAND_RAD = 0.02
SETTLE_WALL_S = 120.0        # lockstep on a loaded machine: a few times slower than real time


def params(ros, node: str, **values) -> str:
    path = ros.tmp_path / f"{node}-steering.yaml"
    path.write_text(yaml.safe_dump({node: {"ros__parameters": values}}))
    return str(path)


class Vehicle:
    """sim_node (lockstep, held in the air at START) and controller_node, and their streams."""

    def __init__(self, ros, hover_yaml, hold: str) -> None:
        self.ros = ros
        x, y, z = START
        ros.start("sim_node", "--params-file",
                  params(ros, "sim_node", time_mode="lockstep", initial_x_m=x, initial_y_m=y,
                         initial_z_m=z, stats_period_s=0.0),
                  params_file=hover_yaml)
        self.ctrl = ros.start("controller_node", "--params-file",
                              params(ros, "controller_node", hold=hold, target_x_m=x, target_y_m=y,
                                     target_altitude_m=z, altitude_timeout_s=0.5),
                              params_file=hover_yaml)
        self.poses: list[PoseStamped] = []
        self.state: ControllerState | None = None  # the latest
        ros.node.create_subscription(PoseStamped, topics.POSE, self.poses.append, topics.STREAM_QOS)
        ros.node.create_subscription(ControllerState, topics.CONTROLLER_STATE, self._on_state,
                                     topics.STREAM_QOS)
        ros.spin_until(lambda: len(self.poses) > 10 and "mode control" in self.ctrl.output(), 30.0,
                       "the sim stepping under control")

    def _on_state(self, msg: ControllerState) -> None:
        self.state = msg

    def pub(self, topic: str, msg_type: str, values: str) -> None:
        """``ros2 topic pub --once`` as typed (it waits for the controller's reader itself)."""
        out = subprocess.run(["ros2", "topic", "pub", "--once", f"/{topic}", msg_type, values],
                             env=self.ros.env, capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stdout + out.stderr

    def logged(self, line: str) -> None:
        self.ros.spin_until(lambda: line in self.ctrl.output(), 15.0, f"the log line {line!r}")
        assert self.ctrl.output().count(line) == 1, self.ctrl.output()[-3000:]

    def settles(self, goal_m: tuple[float, float, float], band_m: float,
                yaw_rad: float | None = None) -> None:
        """Waits for HOLD_SAMPLES poses in a row within ``band_m`` of ``goal_m`` (and the yaw)."""
        inside = 0

        def settled() -> bool:
            nonlocal inside
            for m in self.poses:
                p, q = m.pose.position, m.pose.orientation
                ok = math.dist((p.x, p.y, p.z), goal_m) <= band_m
                if yaw_rad is not None:
                    yaw = euler_zyx_from_quaternion((q.x, q.y, q.z, q.w))[2]
                    ok = ok and abs(math.remainder(yaw - yaw_rad, math.tau)) <= YAW_BAND_RAD
                inside = inside + 1 if ok else 0
            self.poses.clear()
            return inside >= HOLD_SAMPLES
        self.ros.spin_until(settled, SETTLE_WALL_S, f"the pose within {band_m:.4f} m of {goal_m}")


def band(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return SETTLE_BAND * math.dist(a, b)


def test_goal_pose_and_clicked_point_move_a_position_mode_vehicle_and_bad_goals_are_refused(
        ros, hover_yaml):
    v = Vehicle(ros, hover_yaml, "position")
    # "2D Goal Pose": x, y and a heading of 45 deg; z of the message (the ground) is not taken
    yaw = math.pi / 4
    v.pub(topics.GOAL_POSE, "geometry_msgs/msg/PoseStamped",
          "{header: {frame_id: world}, pose: {position: {x: 1.0, y: -0.5, z: 0.0}, "
          f"orientation: {{z: {math.sin(yaw / 2)!r}, w: {math.cos(yaw / 2)!r}}}}}}}")
    v.logged("new setpoint (1, -0.5, 5) m, yaw 0.785398 rad from goal_pose")
    goal = (1.0, -0.5, 5.0)
    v.settles(goal, band(START, goal), yaw_rad=yaw)

    keeping = "; keeping (1, -0.5, 5) m, yaw 0.785398 rad"
    v.pub(topics.GOAL_POSE, "geometry_msgs/msg/PoseStamped",
          "{header: {frame_id: map}, pose: {position: {x: 3.0}}}")
    v.logged(f"refused goal_pose: frame 'map' is not 'world' (no transforms here){keeping}")
    v.pub(topics.GOAL_POSE, "geometry_msgs/msg/PoseStamped",
          "{header: {frame_id: world}, pose: {position: {x: 20000.0}}}")
    v.logged("refused goal_pose: setpoint (20000.0, 0.0, 5.0) m: needs finite x, y within "
             f"+-10000 m and z in [0, 100] m (max_altitude_m){keeping}")

    # "Publish Point": x, y and z; the yaw stays. Empty frame: `ros2 topic pub`'s default
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{point: {x: -0.5, y: 0.5, z: 5.5}}")
    v.logged("new setpoint (-0.5, 0.5, 5.5) m, yaw 0.785398 rad from clicked_point")
    point = (-0.5, 0.5, 5.5)
    v.settles(point, band(goal, point), yaw_rad=yaw)

    keeping = "; keeping (-0.5, 0.5, 5.5) m, yaw 0.785398 rad"
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{header: {frame_id: base_link}, point: {x: 1.0}}")
    v.logged(f"refused clicked_point: frame 'base_link' is not 'world' (no transforms here){keeping}")
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{header: {frame_id: world}, point: {z: 150.0}}")
    v.logged("refused clicked_point: setpoint (0.0, 0.0, 150.0) m: needs finite x, y within "
             f"+-10000 m and z in [0, 100] m (max_altitude_m){keeping}")
    ros.spin_until(lambda: v.state is not None and v.state.setpoint_m == 5.5, 10.0,
                   "the setpoint kept at 5.5 m")
    assert v.ctrl.output().count("refused") == 4
    assert v.ctrl.alive()


def test_altitude_mode_takes_the_z_of_a_clicked_point_alone_and_refuses_a_goal_pose(ros, hover_yaml):
    v = Vehicle(ros, hover_yaml, "altitude")
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{header: {frame_id: world}, point: {x: 3.0, y: -2.0, z: 6.0}}")
    v.logged("new setpoint 6 m from clicked_point (altitude mode: z alone)")
    # the paper's mode flies z alone: x and y drift freely, so only the altitude is judged
    inside = 0

    def settled() -> bool:
        nonlocal inside
        for m in v.poses:
            inside = inside + 1 if abs(m.pose.position.z - 6.0) <= SETTLE_BAND * 1.0 else 0
        del v.poses[:]
        return inside >= HOLD_SAMPLES
    ros.spin_until(settled, SETTLE_WALL_S, "the altitude within the band of 6 m")

    v.pub(topics.GOAL_POSE, "geometry_msgs/msg/PoseStamped",
          "{header: {frame_id: world}, pose: {position: {x: 1.0, y: 1.0}}}")
    v.logged("refused goal_pose: altitude mode holds z alone and a goal pose carries none "
             "(use clicked_point or altitude_setpoint); keeping 6 m")
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{header: {frame_id: map}, point: {z: 3.0}}")
    v.logged("refused clicked_point: frame 'map' is not 'world' (no transforms here); keeping 6 m")
    v.pub(topics.CLICKED_POINT, "geometry_msgs/msg/PointStamped",
          "{header: {frame_id: world}, point: {z: -1.0}}")
    v.logged("refused clicked_point: setpoint -1.0 m is outside [0, 100] m (max_altitude_m); "
             "keeping 6 m")
    ros.spin_until(lambda: v.state is not None and v.state.setpoint_m == 6.0, 10.0,
                   "the setpoint kept")
    assert v.ctrl.alive()
