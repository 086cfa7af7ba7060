"""Recording and live monitoring of a run.

:class:`RunMonitor` is an rclpy node that subscribes the topics of one or more
vehicles as serialized CDR (``raw=True``), writes every message to an MCAP
file (ros2msg schemas, cdr encoding: what ``ros2 bag`` with mcap storage and
Foxglove read), and decodes the few it needs to follow the run (altitude,
controller state, wind). :func:`message_definition` builds the schema text
the way rosbag2 does: the ``.msg`` file followed by each nested type.
"""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Optional

from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from hover_msgs.msg import Altitude, ControllerState, MotorSpeeds
from quad_sim.ros import topics
from quad_sim.ros.convert import stamp_to_ns

# (topic, type, QoS) recorded for every vehicle namespace.
VEHICLE_TOPICS = (
    (topics.ALTITUDE, Altitude, topics.STREAM_QOS),
    (topics.POSE, PoseStamped, topics.STREAM_QOS),
    (topics.ODOM, Odometry, topics.STREAM_QOS),
    (topics.MOTOR_SPEEDS, MotorSpeeds, topics.STREAM_QOS),
    (topics.CONTROLLER_STATE, ControllerState, topics.STREAM_QOS),
    (topics.WIND, Vector3Stamped, topics.LATCHED_QOS),
    (topics.ALTITUDE_SETPOINT, Float64, topics.LATCHED_QOS),
)
_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string", "wstring"}
_SEPARATOR = "=" * 80


def type_name(msg_type) -> str:
    """'pkg/msg/Name' of a message class."""
    module = msg_type.__module__.split(".")[0]
    return f"{module}/msg/{msg_type.__name__}"


def _msg_text(full_name: str) -> str:
    pkg, _, name = full_name.split("/")
    return (Path(get_package_share_directory(pkg)) / "msg" / f"{name}.msg").read_text()


def _nested(pkg: str, text: str) -> list[str]:
    """Full names of the non-primitive field types of a .msg text."""
    out = []
    for raw in text.splitlines():
        fields = raw.split("#", 1)[0].split()
        if len(fields) < 2:
            continue
        base = re.sub(r"(<=\d+)?(\[.*\])?$", "", fields[0])  # drop bounds and array suffixes
        if base in _PRIMITIVES:
            continue  # constants are always primitive, so they end here too
        if "/" in base:
            p, n = base.split("/")[0], base.split("/")[-1]
        else:
            p, n = ("std_msgs", "Header") if base == "Header" else (pkg, base)
        out.append(f"{p}/msg/{n}")
    return out


def message_definition(msg_type) -> str:
    """The ros2msg schema text of a message class, nested types appended."""
    root = type_name(msg_type)
    parts, seen, queue = [_msg_text(root)], {root}, _nested(root.split("/")[0], _msg_text(root))
    while queue:
        name = queue.pop(0)
        if name in seen:
            continue
        seen.add(name)
        text = _msg_text(name)
        pkg, _, short = name.split("/")
        parts.append(f"{_SEPARATOR}\nMSG: {pkg}/{short}\n{text}")
        queue.extend(_nested(pkg, text))
    return "\n".join(parts)


class RunMonitor(Node):
    """Follows (and optionally records) the topics of the given namespaces."""

    def __init__(self, namespaces: list[str], mcap_path: Optional[Path] = None,
                 record_clock: bool = False) -> None:
        super().__init__("hover_monitor")
        self.namespaces = namespaces
        self.altitude: dict[str, list[tuple[float, float]]] = {ns: [] for ns in namespaces}
        self.state: dict[str, list[tuple[float, float, bool, str]]] = {ns: [] for ns in namespaces}
        self.wind: dict[str, list[tuple[float, float]]] = {ns: [] for ns in namespaces}
        self.counts: dict[str, int] = {}
        self._writer = None
        self._file = None
        self._channels: dict[str, int] = {}
        if mcap_path is not None:
            self._open(mcap_path)
        self._subs = []
        for ns in namespaces:
            for name, msg_type, qos in VEHICLE_TOPICS:
                self._subscribe(f"{ns}/{name}" if ns else name, msg_type, qos, ns)
        if record_clock:
            self._subscribe(topics.CLOCK, Clock, topics.CLOCK_QOS, None)

    def _open(self, path: Path) -> None:
        from mcap.writer import CompressionType, Writer
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(path, "wb")
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="fuzzy_hover_control")
        self._schemas: dict[str, int] = {}

    def _channel(self, topic: str, msg_type) -> int:
        if topic not in self._channels:
            name = type_name(msg_type)
            if name not in self._schemas:
                self._schemas[name] = self._writer.register_schema(
                    name=name, encoding="ros2msg", data=message_definition(msg_type).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=self._schemas[name])
        return self._channels[topic]

    def _subscribe(self, topic: str, msg_type, qos, ns: Optional[str]) -> None:
        full = topic if topic.startswith("/") else "/" + topic
        decode = {Altitude: self._on_altitude, ControllerState: self._on_state,
                  Vector3Stamped: self._on_wind}.get(msg_type)
        channel = self._channel(full, msg_type) if self._writer is not None else None
        self.counts[full] = 0

        def callback(data: bytes) -> None:
            self.counts[full] += 1
            if channel is not None:
                now = time.time_ns()
                self._writer.add_message(channel, log_time=now, data=data, publish_time=now,
                                         sequence=self.counts[full])
            if decode is not None:
                decode(ns, deserialize_message(data, msg_type))

        self._subs.append(self.create_subscription(msg_type, full, callback, qos, raw=True))

    def _on_altitude(self, ns: str, m: Altitude) -> None:
        self.altitude[ns].append((stamp_to_ns(m.header.stamp) * 1e-9, m.altitude_m))

    def _on_state(self, ns: str, m: ControllerState) -> None:
        self.state[ns].append((stamp_to_ns(m.header.stamp) * 1e-9, m.command_rad_s, m.saturated, m.mode))

    def _on_wind(self, ns: str, m: Vector3Stamped) -> None:
        self.wind[ns].append((stamp_to_ns(m.header.stamp) * 1e-9, m.vector.z))

    def sim_time_s(self) -> float:
        """Latest sample time seen over all vehicles (the slowest one)."""
        latest = [a[-1][0] for a in self.altitude.values() if a]
        return min(latest) if len(latest) == len(self.altitude) else 0.0

    def close(self) -> None:
        if self._writer is not None:
            self._writer.finish()
            self._file.close()
            self._writer = None
