"""Every hover_msgs interface crosses real DDS intact.

A publisher in one DDS participant (the test's client context) sends each
message to a subscriber in a second participant of the same domain; a client
calls a TriggerGust server the same way. Field values are compared exactly.
"""

from __future__ import annotations

import math

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from hover_msgs.msg import Altitude, ControllerState, MotorSpeeds
from hover_msgs.srv import TriggerGust
from quad_sim.ros import topics
from quad_sim.ros.convert import s_to_stamp, stamp_to_s

pytestmark = pytest.mark.dds


@pytest.fixture
def peer(ros):
    """A second DDS participant in the test's domain."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros.domain_id)
    node = rclpy.create_node("peer", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    yield node, ex
    ex.shutdown()
    node.destroy_node()
    ctx.try_shutdown()


def _spin_both(ros, ex, predicate, what):
    def step():
        ex.spin_once(timeout_sec=0.0)
        return predicate()
    ros.spin_until(step, 10.0, what)


def _altitude():
    m = Altitude()
    m.header.stamp = s_to_stamp(12.345678901)
    m.header.frame_id = topics.WORLD_FRAME
    m.altitude_m = 7.98765
    m.vertical_velocity_m_s = -0.125
    return m


def _motor_speeds():
    m = MotorSpeeds()
    m.header.stamp = s_to_stamp(3.5)
    m.header.frame_id = topics.BODY_FRAME
    m.rotor_speeds_rad_s = [700.0, 870.25, 999.5, 1000.0]
    return m


def _controller_state():
    m = ControllerState()
    m.header.stamp = s_to_stamp(1.0)
    m.controller = "fuzzy_pd"
    m.mode = "control"
    m.setpoint_m = 8.0
    m.altitude_m = 7.5
    m.error_m = 0.5
    m.error_rate_m_s = -0.25
    m.p_part_rad_s = 33.0
    m.d_part_rad_s = -12.5
    m.i_part_rad_s = 0.0
    m.hover_speed_rad_s = 870.2
    m.command_rad_s = 890.7
    m.saturated = False
    return m


@pytest.mark.parametrize("msg_type,make,topic", [
    (Altitude, _altitude, topics.ALTITUDE),
    (MotorSpeeds, _motor_speeds, topics.MOTOR_SPEEDS),
    (ControllerState, _controller_state, topics.CONTROLLER_STATE),
])
def test_message_round_trip(ros, peer, msg_type, make, topic):
    node, ex = peer
    received = []
    node.create_subscription(msg_type, topic, received.append, topics.STREAM_QOS)
    pub = ros.node.create_publisher(msg_type, topic, topics.STREAM_QOS)
    _spin_both(ros, ex, lambda: pub.get_subscription_count() >= 1, f"a subscriber on {topic}")
    sent = make()
    pub.publish(sent)
    _spin_both(ros, ex, lambda: len(received) >= 1, f"a {msg_type.__name__} on {topic}")
    got = received[0]
    assert got == sent
    # A few fields spelled out, so a broken __eq__ could not hide a loss.
    for field in msg_type.get_fields_and_field_types():
        a, b = getattr(got, field), getattr(sent, field)
        if isinstance(a, float):
            assert a == b, field
    assert stamp_to_s(got.header.stamp) == pytest.approx(stamp_to_s(sent.header.stamp), abs=1e-9)


def test_rotor_speeds_array_is_exact(ros, peer):
    node, ex = peer
    received = []
    node.create_subscription(MotorSpeeds, topics.MOTOR_SPEEDS, received.append, topics.STREAM_QOS)
    pub = ros.node.create_publisher(MotorSpeeds, topics.MOTOR_SPEEDS, topics.STREAM_QOS)
    _spin_both(ros, ex, lambda: pub.get_subscription_count() >= 1, "a subscriber")
    pub.publish(_motor_speeds())
    _spin_both(ros, ex, lambda: received, "motor speeds")
    assert list(received[0].rotor_speeds_rad_s) == [700.0, 870.25, 999.5, 1000.0]
    assert received[0].header.frame_id == "base_link"


def test_trigger_gust_service_round_trip(ros, peer):
    node, ex = peer
    seen = []

    def handle(request, response):
        seen.append((request.speed_m_s, request.duration_s, request.shape, request.start_delay_s))
        response.accepted = math.isfinite(request.speed_m_s)
        response.message = f"gust of {request.speed_m_s} m/s"
        response.start_time_s = 15.0
        response.end_time_s = 15.0 + request.duration_s
        return response

    node.create_service(TriggerGust, topics.TRIGGER_GUST, handle)
    client = ros.node.create_client(TriggerGust, topics.TRIGGER_GUST)
    _spin_both(ros, ex, client.service_is_ready, "the trigger_gust service")
    future = client.call_async(TriggerGust.Request(speed_m_s=6.5, duration_s=2.0,
                                                   shape="one_minus_cosine", start_delay_s=0.25))
    _spin_both(ros, ex, future.done, "the service response")
    response = future.result()
    assert seen == [(6.5, 2.0, "one_minus_cosine", 0.25)]
    assert response.accepted is True
    assert response.message == "gust of 6.5 m/s"
    assert (response.start_time_s, response.end_time_s) == (15.0, 17.0)
