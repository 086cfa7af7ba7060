"""controller_node's position mode and sim_node's imu, as real processes over DDS.

The test plays the sim (publishes pose and imu, stamps of its own) and reads
motor_speeds and controller_state; or it reads a real sim_node's imu. Each
test has its own ROS domain; every wait is on a condition (matched endpoints,
a received message, a log line), never a fixed sleep.
"""

from __future__ import annotations

import subprocess

import pytest
import yaml
from geometry_msgs.msg import PointStamped, PoseStamped
from rclpy.duration import Duration
from sensor_msgs.msg import Imu

from builtin_interfaces.msg import Time
from hover_msgs.msg import ControllerState, MotorSpeeds
from quad_sim.physics.frames import quaternion_from_euler_zyx
from quad_sim.ros import topics
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

pytestmark = pytest.mark.dds

FAILSAFE = hover_rotor_speed_rad_s(QuadParams()) - 20.0  # hover.yaml: failsafe_margin_rad_s = 20
DT_NS = 2_000_000


def overrides(ros, node: str, name: str = "overrides", **values) -> str:
    """A second params file for ``node`` (its section beats hover.yaml's)."""
    path = ros.tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({node: {"ros__parameters": values}}))
    return str(path)


def start_position_controller(ros, hover_yaml, **values):
    # altitude_timeout_s 0.5 s: a loaded machine's pause between two test samples is no failsafe
    values = {"hold": "position", "target_x_m": 0.0, "target_y_m": 0.0, "target_altitude_m": 5.0,
              "altitude_timeout_s": 0.5, **values}
    return ros.start("controller_node", "--params-file", overrides(ros, "controller_node", **values),
                     params_file=hover_yaml)


def key(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Listener:
    def __init__(self, ros, msg_type, topic, qos=topics.STREAM_QOS):
        self.msgs: list = []
        self.sub = ros.node.create_subscription(msg_type, topic, self.msgs.append, qos)


class PoseImuFeed:
    """The test as the sim: pose and imu samples of a stamp, and the answers to them."""

    def __init__(self, ros):
        self.ros = ros
        self.pose_pub = ros.node.create_publisher(PoseStamped, topics.POSE, topics.STREAM_PUB_QOS)
        self.imu_pub = ros.node.create_publisher(Imu, topics.IMU, topics.STREAM_PUB_QOS)
        self.cmds = Listener(ros, MotorSpeeds, topics.MOTOR_SPEEDS)
        self.state = Listener(ros, ControllerState, topics.CONTROLLER_STATE)
        ros.spin_until(lambda: self.pose_pub.get_subscription_count() >= 1
                       and self.imu_pub.get_subscription_count() >= 1
                       and self.cmds.sub.get_publisher_count() >= 1
                       and self.state.sub.get_publisher_count() >= 1, 15.0,
                       "controller_node matched on pose, imu, motor_speeds and controller_state")

    def pose(self, stamp_ns: int, position=(0.2, -0.1, 4.9), yaw_rad: float = 0.1) -> None:
        m = PoseStamped()
        m.header.stamp = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        m.header.frame_id = topics.WORLD_FRAME
        m.pose.position.x, m.pose.position.y, m.pose.position.z = position
        q = m.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_euler_zyx(0.0, 0.0, yaw_rad)
        self.pose_pub.publish(m)

    def imu(self, stamp_ns: int, yaw_rad: float = 0.1, rates=(0.0, 0.0, 0.0)) -> None:
        m = Imu()
        m.header.stamp = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        m.header.frame_id = topics.BODY_FRAME
        q = m.orientation
        q.x, q.y, q.z, q.w = quaternion_from_euler_zyx(0.0, 0.0, yaw_rad)
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = rates
        m.linear_acceleration.z = 9.81
        self.imu_pub.publish(m)

    def answers(self, stamp_ns: int) -> list:
        return [c for c in self.cmds.msgs if key(c.header.stamp) == stamp_ns]

    def states(self, stamp_ns: int) -> list:
        return [s for s in self.state.msgs if key(s.header.stamp) == stamp_ns]

    def send(self, stamp_ns: int, timeout_s: float = 5.0, **pose) -> MotorSpeeds:
        """Pose and imu of one stamp; waits for the command and the state answering it."""
        self.pose(stamp_ns, **pose)
        self.imu(stamp_ns)
        self.ros.spin_until(lambda: self.answers(stamp_ns) and self.states(stamp_ns), timeout_s,
                            f"the command answering stamp {stamp_ns} ns")
        return self.answers(stamp_ns)[0]

    def probe(self, base_ns: int) -> int:
        """Pairs until the first answer (the controller reads both for sure); the next stamp."""
        k = 0
        while not self.cmds.msgs:
            assert k < 200, "no answer to probe samples"
            self.pose(base_ns + k * DT_NS)
            self.imu(base_ns + k * DT_NS)
            self.ros.spin_for(0.05)
            k += 1
        return base_ns + k * DT_NS


def test_pose_and_imu_in_four_distinct_rotor_speeds_out_once_both_are_in(ros, hover_yaml):
    """Off the setpoint in x, y and yaw: four different speeds, stamped with the sample's
    stamp, each stamp answered once and only once its pose and its imu are both in."""
    ctrl = start_position_controller(ros, hover_yaml)
    feed = PoseImuFeed(ros)
    t = feed.probe(10 * 10**9)
    lonely = t                     # a pose whose imu never comes: never answered
    feed.pose(lonely)
    sent = []
    for k in range(1, 21):
        stamp = t + k * DT_NS
        cmd = feed.send(stamp)
        sent.append(stamp)
        speeds = list(cmd.rotor_speeds_rad_s)
        assert len(set(speeds)) == 4, speeds
        assert all(700.0 <= w <= 1000.0 for w in speeds)
        assert cmd.header.frame_id == topics.BODY_FRAME
        s = feed.states(stamp)[0]
        assert s.mode == "control" and s.controller == "fuzzy_position"
        assert s.altitude_m == 4.9 and s.setpoint_m == 5.0
    # answers go out in order: the later stamps' answers came, so the lonely pose's never will
    assert feed.answers(lonely) == []
    assert all(len(feed.answers(s)) == 1 for s in sent)
    # the imu first, then the pose: answered as well
    stamp = sent[-1] + DT_NS
    feed.imu(stamp)
    feed.pose(stamp)
    ros.spin_until(lambda: feed.answers(stamp), 5.0, "the answer to an imu-first pair")
    assert "position mode: fuzzy_position controller" in ctrl.output()
    assert ctrl.alive()


@pytest.mark.parametrize("stale", ["imu", "pose"])
def test_failsafe_when_the_imu_or_the_pose_goes_stale_and_recovery(ros, hover_yaml, stale):
    ctrl = start_position_controller(ros, hover_yaml)
    feed = PoseImuFeed(ros)
    t = feed.probe(20 * 10**9)
    for k in range(5):
        feed.send(t + k * DT_NS)
    t += 5 * DT_NS
    i_cmd = len(feed.cmds.msgs)
    other = feed.pose if stale == "imu" else feed.imu
    k = 0

    def failsafe_seen() -> bool:
        nonlocal k
        other(t + k * DT_NS)  # only the other input keeps coming, a sample per spin
        k += 1
        return any(s.mode == "failsafe" for s in feed.state.msgs[i_cmd:])
    ros.spin_until(failsafe_seen, 5.0, f"failsafe with the {stale} stale")
    ros.spin_until(lambda: f"mode failsafe: no {stale} for" in ctrl.output(), 5.0,
                   "the failsafe logged naming the stale input")
    n = len(feed.cmds.msgs)
    ros.spin_until(lambda: len(feed.cmds.msgs) - n >= 3, 2.0, "failsafe commands at watchdog rate")
    for c in feed.cmds.msgs[n:]:
        assert list(c.rotor_speeds_rad_s) == pytest.approx([FAILSAFE] * 4, abs=1e-9)
    t += (k + 1) * DT_NS
    feed.send(t)
    ros.spin_until(lambda: feed.states(t) and feed.states(t)[-1].mode == "control", 5.0,
                   "control again with both inputs")
    ros.spin_until(lambda: "mode control: fresh pose and imu again" in ctrl.output(), 5.0,
                   "the recovery logged")
    assert ctrl.output().count("mode failsafe") == 1
    assert ctrl.alive()


def test_position_setpoint_reached_by_ros2_topic_pub_and_a_default_qos_publisher(ros, hover_yaml):
    ctrl = start_position_controller(ros, hover_yaml)
    feed = PoseImuFeed(ros)
    t = feed.probe(30 * 10**9)
    out = subprocess.run(["ros2", "topic", "pub", "--once", "/position_setpoint",
                          "geometry_msgs/msg/PointStamped",
                          "{header: {frame_id: world}, point: {x: 1.0, y: 2.0, z: 3.0}}"],
                         env=ros.env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    ros.spin_until(lambda: "new setpoint (1, 2, 3) m" in ctrl.output(), 10.0,
                   "the ros2 topic pub setpoint applied")
    assert feed.states(t) == [] and feed.send(t) is not None
    assert feed.states(t)[0].setpoint_m == 3.0

    plain = ros.node.create_publisher(PointStamped, topics.POSITION_SETPOINT, topics.PLAIN_QOS)
    ros.spin_until(lambda: plain.get_subscription_count() >= 1, 10.0,
                   "the controller matched by a default-QoS publisher")
    m = PointStamped()
    m.point.x, m.point.y, m.point.z = -1.0, 0.5, 6.0  # frame '' is taken as world
    plain.publish(m)
    assert plain.wait_for_all_acked(Duration(seconds=5.0))
    ros.spin_until(lambda: "new setpoint (-1, 0.5, 6) m" in ctrl.output(), 5.0,
                   "the default-QoS setpoint applied")
    m.header.frame_id = "map"
    plain.publish(m)
    ros.spin_until(lambda: "refused setpoint: frame 'map'" in ctrl.output(), 5.0,
                   "a setpoint in another frame refused")
    t += DT_NS
    feed.send(t)
    assert feed.states(t)[0].setpoint_m == 6.0
    assert ctrl.alive()


def test_sim_imu_at_hover_reads_plus_g_in_base_link_with_the_pose_stamps(ros, hover_yaml):
    """No controller: the stale-command policy 'hover' holds the vehicle at 5 m, so the
    accelerometer reads the specific force of hover, (0, 0, +9.81) m/s^2 in base_link."""
    imu = Listener(ros, Imu, topics.IMU)
    pose = Listener(ros, PoseStamped, topics.POSE)
    ros.start("sim_node", "--params-file",
              overrides(ros, "sim_node", initial_z_m=5.0, stale_command_policy="hover"),
              params_file=hover_yaml)
    ros.spin_until(lambda: len(imu.msgs) >= 200 and len(pose.msgs) >= 200, 20.0,
                   "200 imu and pose samples")
    pose_stamps = {key(p.header.stamp) for p in pose.msgs}
    m = imu.msgs[-1]
    assert m.header.frame_id == "base_link"
    assert m.linear_acceleration.z == pytest.approx(9.81, abs=1e-6)
    assert m.linear_acceleration.x == pytest.approx(0.0, abs=1e-9)
    assert m.linear_acceleration.y == pytest.approx(0.0, abs=1e-9)
    assert (m.orientation.x, m.orientation.y, m.orientation.z) == pytest.approx((0, 0, 0), abs=1e-12)
    assert m.orientation.w == pytest.approx(1.0)
    assert (m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z) == (0.0, 0.0, 0.0)
    assert list(m.orientation_covariance) == [0.0] * 9  # "covariance unknown"
    # every imu sample has a pose of the same stamp. The two listeners match the sim at
    # different moments and the streams are volatile, so only the stamps both of them
    # were matched for count: the first poses may come after the first imu samples, and
    # the last poses may still be in flight.
    lo, hi = min(pose_stamps), max(pose_stamps)
    stamps = [key(i.header.stamp) for i in imu.msgs if lo <= key(i.header.stamp) <= hi]
    assert stamps and all(s in pose_stamps for s in stamps)
    assert len(set(stamps)) == len(stamps)  # one per step
