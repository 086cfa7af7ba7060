"""Inputs that both a latched publisher and a plain ``ros2 topic pub`` reach.

A subscription is either TRANSIENT_LOCAL, and then receives the last value of
a latched (transient-local) publisher that published before it started, but
matches no VOLATILE publisher; or VOLATILE, and then matches every publisher
but receives no history. :func:`subscribe_input` creates one of each on the
same topic: a latched setpoint still reaches a controller that starts later,
and ``ros2 topic pub --once /altitude_setpoint std_msgs/msg/Float64 "{data: 3.0}"``,
typed with the command line's default QoS, reaches it too.

A sample of a latched publisher arrives on both subscriptions; it is handed
to the callback once. Two deliveries are the same sample when their source
timestamp and publication sequence number agree (rclpy's MessageInfo of
Jazzy carries no publisher id; two publishers giving one sample the same
nanosecond and the same sequence number is not a case to plan for).
"""

from __future__ import annotations

from collections import deque
from typing import Any, Callable, Hashable, Mapping

from rclpy.node import Node
from rclpy.subscription import Subscription

from quad_sim.ros import topics

_REMEMBERED = 32  # recent samples remembered to drop their second delivery


class SeenSamples:
    """Remembers the last few samples so that a second delivery is dropped."""

    def __init__(self, size: int = _REMEMBERED) -> None:
        self._order: deque[Hashable] = deque()
        self._keys: set[Hashable] = set()
        self._size = size

    def __len__(self) -> int:
        return len(self._order)

    @staticmethod
    def key(info: Mapping[str, Any]) -> Hashable:
        """The identity of one sample from its MessageInfo."""
        return (info.get("source_timestamp"), info.get("publication_sequence_number"))

    def first_time(self, info: Mapping[str, Any]) -> bool:
        """True the first time a sample is seen, False for a repeat delivery."""
        key = self.key(info)
        if key in self._keys:
            return False
        self._keys.add(key)
        self._order.append(key)
        if len(self._order) > self._size:
            self._keys.discard(self._order.popleft())
        return True


def subscribe_input(node: Node, msg_type: Any, topic: str, callback: Callable[[Any], None],
                    raw: bool = False) -> tuple[Subscription, Subscription]:
    """Subscribe ``topic`` so that latched and plain publishers both reach ``callback``,
    each sample once; returns the (latched, plain) subscriptions."""
    seen = SeenSamples()

    def deliver(msg: Any, info: Mapping[str, Any]) -> None:
        if seen.first_time(info):
            callback(msg)

    latched = node.create_subscription(msg_type, topic, deliver, topics.LATCHED_QOS, raw=raw)
    plain = node.create_subscription(msg_type, topic, deliver, topics.PLAIN_QOS, raw=raw)
    return latched, plain
