"""Recording and live monitoring of a run.

:class:`RunMonitor` is an rclpy node that subscribes the topics of one or more
vehicles as serialized CDR (``raw=True``), writes every message to an MCAP
file (ros2msg schemas, cdr encoding: what ``ros2 bag`` with mcap storage and
Foxglove read), and decodes the few it needs to follow the run (altitude,
controller state, wind). :func:`message_definition` builds the schema text
the way rosbag2 does: the ``.msg`` file followed by each nested type.
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import re
import time
from typing import Any, Optional
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import PointStamped, PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64, String, UInt64
from tf2_msgs.msg import TFMessage

from hover_msgs.msg import Altitude, ControllerState, MotorSpeeds
from fuzzy_hover_control.mission import arguments
from quad_sim.ros import topics
from quad_sim.ros.convert import stamp_to_ns
from quad_sim.ros.inputs import subscribe_input

MAX_UNTIL_S = 86400.0  # --until-s: a day of sim time at most [s]

# (topic, type, QoS) recorded for every vehicle namespace.
VEHICLE_TOPICS = (
    (topics.ALTITUDE, Altitude, topics.RECORD_QOS),
    (topics.POSE, PoseStamped, topics.RECORD_QOS),
    (topics.IMU, Imu, topics.RECORD_QOS),
    (topics.ODOM, Odometry, topics.RECORD_QOS),
    (topics.MOTOR_SPEEDS, MotorSpeeds, topics.RECORD_QOS),
    (topics.CONTROLLER_STATE, ControllerState, topics.RECORD_QOS),
    (topics.WIND, Vector3Stamped, topics.RECORD_LATCHED_QOS),  # the latched value too
    (topics.ALTITUDE_SETPOINT, Float64, None),  # None: latched and plain publishers (subscribe_input)
    (topics.POSITION_SETPOINT, PointStamped, None),
    (topics.ROBOT_DESCRIPTION, String, topics.RECORD_LATCHED_QOS),  # latched: sent once at start
)
# (topic, type, QoS) recorded once: every vehicle's sim publishes on them (namespaced frame
# ids), so that a recording shows the vehicles in 3D (Foxglove, any MCAP player).
SHARED_TOPICS = (
    (topics.TF, TFMessage, topics.RECORD_QOS),
    (topics.TF_STATIC, TFMessage, topics.RECORD_LATCHED_QOS),  # latched: sent once at start
)
_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string", "wstring"}
_SEPARATOR = "=" * 80


MCAP_INSTALL = "pip install mcap mcap-ros2-support"


def mcap_missing() -> Optional[str]:
    """None when recording can work; else one line saying what is missing and how to get it.

    The mcap packages are on PyPI only (no apt package, no rosdep key), so a
    stock install that followed ``rosdep install`` flies but cannot record.
    """
    missing = [name for name in ("mcap", "mcap_ros2") if importlib.util.find_spec(name) is None]
    if not missing:
        return None
    return (f"recording to MCAP needs the Python packages mcap and mcap-ros2-support "
            f"({' and '.join(missing)} not found; apt has neither): {MCAP_INSTALL}")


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


class Recorder(Node):
    """Writes every message of the vehicles' topics (and /clock) to an MCAP file.

    Runs as its own process (``hover_record``), so recording never slows the
    bringup's monitor: a Python process has one core's worth of callbacks.
    """

    # Topics whose stamps tell that the recording is complete up to --until-s.
    _STREAMS = (topics.ALTITUDE, topics.POSE, topics.MOTOR_SPEEDS, topics.CONTROLLER_STATE)

    def __init__(self, namespaces: list[str], mcap_path: Path, record_clock: bool = False,
                 until_s: float = 0.0, until_wind: bool = False) -> None:
        super().__init__("hover_record")
        self._until_ns: Optional[int] = int(round(until_s * 1e9)) if until_s > 0 else None
        streams = (*self._STREAMS, topics.WIND) if until_wind else self._STREAMS
        self._pending = {f"/{ns}/{t}" if ns else f"/{t}" for ns in namespaces for t in streams}
        self.exit_status = 0
        from mcap.writer import CompressionType, Writer
        mcap_path.parent.mkdir(parents=True, exist_ok=True)
        self.path = mcap_path
        self._file = open(mcap_path, "wb")
        writer = Writer(self._file, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="fuzzy_hover_control")
        self._writer: Optional[Writer] = writer   # None once stopped (closed or a write error)
        self._schemas: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self._subs: list[Any] = []
        # pose topic -> its vehicle's record_progress (the lockstep sim waits on it)
        self._progress = {(f"/{ns}/{topics.POSE}" if ns else f"/{topics.POSE}"): self.create_publisher(
            UInt64, f"/{ns}/{topics.RECORD_PROGRESS}" if ns else f"/{topics.RECORD_PROGRESS}",
            topics.PLAIN_QOS) for ns in namespaces}
        self._progress_msg = UInt64()
        for ns in namespaces:
            for name, msg_type, qos in VEHICLE_TOPICS:
                self._record(f"/{ns}/{name}" if ns else f"/{name}", msg_type, qos)
        for name, msg_type, qos in SHARED_TOPICS:
            self._record(name, msg_type, qos)
        if record_clock:  # each vehicle's sim publishes its own clock (see bringup)
            for ns in namespaces:
                self._record(f"/{ns}{topics.CLOCK}" if ns else topics.CLOCK, Clock, topics.CLOCK_QOS)
        self.get_logger().info(f"recording {len(self.counts)} topics to {mcap_path}")

    def _record(self, topic: str, msg_type, qos) -> None:
        name = type_name(msg_type)
        writer = self._writer
        if writer is None:
            return
        if name not in self._schemas:
            self._schemas[name] = writer.register_schema(
                name=name, encoding="ros2msg", data=message_definition(msg_type).encode())
        channel = writer.register_channel(topic=topic, message_encoding="cdr",
                                          schema_id=self._schemas[name])
        self.counts[topic] = 0

        watch = self._until_ns is not None and topic in self._pending
        progress = self._progress.get(topic)

        def callback(data: bytes) -> None:
            writer = self._writer
            if writer is None:
                return  # stopped by a write error
            self.counts[topic] += 1
            now = time.time_ns()
            good = self._file.tell()  # the end of the last complete record
            try:
                writer.add_message(channel, log_time=now, data=data, publish_time=now,
                                         sequence=self.counts[topic])
            except OSError as exc:
                self._write_failed(exc, good)
                return
            if progress is not None and self.counts[topic] % topics.RECORD_PROGRESS_EVERY == 0:
                self._progress_msg.data = self.counts[topic]
                progress.publish(self._progress_msg)
            if watch and topic in self._pending:
                self._check_done(topic, deserialize_message(data, msg_type).header.stamp)

        if qos is None:
            self._subs.extend(subscribe_input(self, msg_type, topic, callback, raw=True))
        else:
            self._subs.append(self.create_subscription(msg_type, topic, callback, qos, raw=True))

    def _check_done(self, topic: str, stamp) -> None:
        """With --until-s: finish once every stream has a sample that late."""
        if self._until_ns is not None and stamp_to_ns(stamp) >= self._until_ns:
            self._pending.discard(topic)
            if not self._pending:
                self.get_logger().info(f"every stream recorded up to {self._until_ns * 1e-9:g} s")
                self.context.try_shutdown()

    def _write_failed(self, exc: OSError, good: Optional[int] = None) -> None:
        """A full disk (or any write error): stop recording, keep what is on disk, exit 1.

        The part of a record that did not fit is cut off (at ``good``, the end
        of the last complete record), so the file is a recording cut short:
        no summary, every record before readable (:func:`read_messages`)."""
        self._writer = None
        try:
            if good is not None:
                self._file.truncate(good)
            self._file.close()
        except OSError:
            pass  # the data that did not fit is lost either way
        self.exit_status = 1
        self.get_logger().fatal(
            f"cannot write {self.path}: {exc.strerror or exc}; recording stopped after "
            f"{sum(self.counts.values())} messages (the file keeps what was written before)")
        self.context.try_shutdown()

    def close(self) -> None:
        """Finish the file (its summary and index) so readers can open it."""
        if self._writer is not None:
            try:
                self._writer.finish()
            except OSError as exc:
                self._write_failed(exc)
                return
            self._file.close()
            self._writer = None
            total = sum(self.counts.values())
            self.get_logger().info(f"recorded {total} messages on {len(self.counts)} topics to {self.path}")


class RunMonitor(Node):
    """Follows each vehicle through its ``controller_state``, for progress and metrics.

    One topic per vehicle keeps this in-process reader light: every state
    carries the stamp, the altitude it answered and the command sent. (The
    complete record of every topic is the recorder's job: position mode's
    traces come from it, mission/position_ros.py.)
    """

    def __init__(self, namespaces: list[str]) -> None:
        super().__init__("hover_monitor")
        self.namespaces = namespaces
        self.controller_reads = topics.ALTITUDE  # the controller's input (the bringup's start check)
        self.altitude: dict[str, list[tuple[float, float]]] = {ns: [] for ns in namespaces}
        self.state: dict[str, list[tuple[float, float, bool, str, float]]] = {ns: [] for ns in namespaces}
        self.wind: dict[str, list[tuple[float, float]]] = {ns: [] for ns in namespaces}
        self.received = 0  # samples taken so far (the bringup takes them in batches)
        for ns in namespaces:
            base = f"/{ns}/" if ns else "/"
            self.create_subscription(ControllerState, base + topics.CONTROLLER_STATE,
                                     functools.partial(self._on_state, ns), topics.RECORD_QOS)
            self.create_subscription(Vector3Stamped, base + topics.WIND,
                                     functools.partial(self._on_wind, ns), topics.RECORD_LATCHED_QOS)

    def _on_wind(self, ns: str, m: Vector3Stamped) -> None:
        self.received += 1
        self.wind[ns].append(wind_sample(m))

    def _on_state(self, ns: str, m: ControllerState) -> None:
        self.received += 1
        t = stamp_to_ns(m.header.stamp) * 1e-9
        if m.mode == "control":
            self.altitude[ns].append((t, m.altitude_m))
        self.state[ns].append(state_sample(m))

    def sim_time_s(self) -> float:
        """Latest controlled sample time over all vehicles (the slowest one)."""
        latest = [a[-1][0] for a in self.altitude.values() if a]
        return min(latest) if len(latest) == len(self.altitude) else 0.0


def altitude_sample(m: Altitude) -> tuple[float, float]:
    return stamp_to_ns(m.header.stamp) * 1e-9, m.altitude_m


def state_sample(m: ControllerState) -> tuple[float, float, bool, str, float]:
    """(stamp [s], command [rad/s], saturated, mode, the setpoint flown to [m])."""
    return stamp_to_ns(m.header.stamp) * 1e-9, m.command_rad_s, m.saturated, m.mode, m.setpoint_m


def position_state_sample(m: ControllerState) -> tuple[float, float, bool, str, tuple]:
    """(stamp [s], command [rad/s], saturated, mode, the setpoint flown to (x, y, z) ENU [m])."""
    return (stamp_to_ns(m.header.stamp) * 1e-9, m.command_rad_s, m.saturated, m.mode,
            (m.setpoint_x_m, m.setpoint_y_m, m.setpoint_m))


def wind_sample(m: Vector3Stamped) -> tuple[float, float]:
    return stamp_to_ns(m.header.stamp) * 1e-9, m.vector.z


def wind_vector_sample(m: Vector3Stamped) -> tuple[float, tuple]:
    return stamp_to_ns(m.header.stamp) * 1e-9, (m.vector.x, m.vector.y, m.vector.z)


def pose_sample(m: PoseStamped) -> tuple[float, tuple, tuple]:
    p, q = m.pose.position, m.pose.orientation
    return stamp_to_ns(m.header.stamp) * 1e-9, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)


def motor_sample(m: MotorSpeeds) -> tuple[float, tuple]:
    return stamp_to_ns(m.header.stamp) * 1e-9, tuple(float(w) for w in m.rotor_speeds_rad_s)


def position_samples_from_mcap(path: Path, namespaces: list[str]) -> dict[str, tuple[list, list, list, list]]:
    """(pose, motor, controller state, wind vector) samples per namespace, from a recording."""
    out: dict[str, tuple[list, list, list, list]] = {ns: ([], [], [], []) for ns in namespaces}
    kinds = {topics.POSE: (0, pose_sample), topics.MOTOR_SPEEDS: (1, motor_sample),
             topics.CONTROLLER_STATE: (2, position_state_sample), topics.WIND: (3, wind_vector_sample)}
    for ns in namespaces:
        base = f"/{ns}/" if ns else "/"
        wanted = {base + name: kind for name, kind in kinds.items()}
        for channel, msg in read_messages(path, list(wanted)):
            index, convert = wanted[channel]
            out[ns][index].append(convert(msg))
    return out


def samples_from_mcap(path: Path, namespaces: list[str]) -> dict[str, tuple[list, list, list]]:
    """(altitude, controller state, wind) samples per namespace, read back from a recording."""
    out: dict[str, tuple[list, list, list]] = {ns: ([], [], []) for ns in namespaces}
    kinds = {topics.ALTITUDE: (0, altitude_sample), topics.CONTROLLER_STATE: (1, state_sample),
             topics.WIND: (2, wind_sample)}
    for ns in namespaces:
        base = f"/{ns}/" if ns else "/"
        wanted = {base + name: kind for name, kind in kinds.items()}
        for channel, msg in read_messages(path, list(wanted)):
            index, convert = wanted[channel]
            out[ns][index].append(convert(msg))
    return out


def read_messages(path: Path, topic_names=None):
    """(topic, decoded message) of every message in a recording, in log order; a
    recording cut short (a full disk, a killed recorder) is read up to where it ends."""
    from mcap.exceptions import EndOfFile, McapError
    from mcap.reader import NonSeekingReader, make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        complete = True
        try:
            reader.get_summary()
        except McapError:  # no footer: a recording cut short, read from the start
            f.seek(0)
            reader = NonSeekingReader(f, decoder_factories=[DecoderFactory()])
            complete = False  # in file order (the recorder's log order): sorting reads to the end first
        try:
            for _, channel, _, msg in reader.iter_decoded_messages(topics=topic_names,
                                                                   log_time_order=complete):
                yield channel.topic, msg
        except EndOfFile:
            return  # the end of a recording cut short: everything before it was read


#: Values that make no sense together, refused like a bad value (docs/arguments.md).
RULES = (
    arguments.Together("--until-wind needs --until-s > 0",
                       lambda a, argv: "--until-wind needs --until-s > 0 (the time to wait to)"
                       if a.until_wind and a.until_s <= 0 else None),
    arguments.Together("--namespaces: each vehicle once",
                       lambda a, argv: f"--namespaces: {dup!r} given twice"
                       if (dup := next((n for i, n in enumerate(a.namespaces)
                                        if n in a.namespaces[:i]), None)) is not None else None),
)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """hover_record's options (the part of the command line before ``--ros-args``)."""
    ap = arguments.Parser(prog="hover_record", description=main.__doc__)
    ap.add_argument("mcap", type=arguments.writable_file, help="output file (.mcap)")
    ap.add_argument("--namespaces", nargs="+", default=[""], type=arguments.ros_namespace,
                    help="vehicle namespaces ('' for none; default: none)")
    ap.add_argument("--clock", action="store_true", help="record /clock too")
    ap.add_argument("--until-s", type=arguments.number_in(0.0, MAX_UNTIL_S, unit="s"), default=0.0,
                    help="exit by itself once altitude, pose, motor_speeds and controller_state "
                         "have samples stamped this late (sim time) [s]; 0: record until Ctrl-C")
    ap.add_argument("--until-wind", action="store_true",
                    help="with --until-s: wait for wind stamped that late too (lockstep, the "
                         "disturbance node answering every /clock tick)")
    args = ap.parse_args(argv)
    arguments.check_together(ap, args, argv, RULES)
    return args


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """(hover_record's options, ``--ros-args ...``) of a command line."""
    if "--ros-args" in argv:
        i = argv.index("--ros-args")
        return argv[:i], argv[i:]
    return argv, []


def main(args=None) -> None:
    """hover_record: record the vehicles' topics to MCAP until Ctrl-C."""
    import sys

    from quad_sim.ros.runner import run_node

    argv, ros_args = split_ros_args(list(sys.argv[1:] if args is None else args))
    opts = parse_args(argv)
    problem = mcap_missing()
    if problem is not None:
        print(f"[hover_record] error: {problem}", file=sys.stderr, flush=True)
        sys.exit(2)
    sys.exit(run_node(lambda: Recorder(opts.namespaces, opts.mcap, opts.clock, opts.until_s,
                                               opts.until_wind),
                      "hover_record",
                      [sys.argv[0], *ros_args]))
