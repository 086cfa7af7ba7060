"""``ros2 topic``: list, type, info, echo, pub, hz."""

from __future__ import annotations

import argparse
import math
import time
from collections import deque
from typing import Any, Optional

import yaml
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSPresetProfiles, QoSProfile, QoSReliabilityPolicy

from ros2_wheel import convert
from ros2_wheel import arguments
from ros2_wheel.graph import (AS_ROS2CLI, DISCOVERY_S, CommandError, add_qos_arguments,
                              add_spin_time, command_node, discover, executor_of, qos_from_args,
                              qos_overridden, wait_for)
from ros2_wheel.typenames import UnknownType, message_class
from ros2_wheel.verbs import VERBS as ALL_VERBS

VERBS = ALL_VERBS["topic"]
PUB_QUIET_WAIT_S = 2.0  # pub waits this long for its readers before it says so
TOPIC_WAIT_S = 5.0  # how long echo/info/type wait for a topic not yet discovered
MAX_WAIT_S = 86400.0  # --timeout, --max-wait-time-secs, --keep-alive: a day at most [s]
MAX_WINDOW = 10_000_000  # hz --window: the gaps it keeps [messages]
#: -r/--rate [Hz]: a period from 1000 s to 1 us
RATE = arguments.number_in(0.001, 1e6, unit="Hz")


def _listing_arguments(p: argparse.ArgumentParser) -> None:
    """What ``list`` and ``find`` share: -c, --include-hidden-topics, --spin-time."""
    p.add_argument("-c", "--count-topics", action="store_true",
                   help="Only display the number of topics discovered")
    p.add_argument("--include-hidden-topics", action="store_true",
                   help="Consider hidden topics as well")
    add_spin_time(p)


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.add_argument("-t", "--show-types", action="store_true",
                   help="Additionally show the topic type")
    _listing_arguments(p)
    p.set_defaults(run=run_list)

    p = sub.add_parser("find", help=VERBS["find"], description=VERBS["find"])
    p.add_argument("topic_type", type=arguments.interface_type,
                   help="Name of the ROS topic type to filter for (e.g. 'std_msg/msg/String')")
    _listing_arguments(p)
    p.set_defaults(run=run_find)

    p = sub.add_parser("type", help=VERBS["type"], description=VERBS["type"])
    p.add_argument("topic_name", type=arguments.ros_name("topic"),
                   help="Name of the ROS topic to get type (e.g. '/chatter')")
    add_spin_time(p)
    p.set_defaults(run=run_type)

    p = sub.add_parser("info", help=VERBS["info"], description=VERBS["info"])
    p.add_argument("topic_name", type=arguments.ros_name("topic"),
                   help="Name of the ROS topic to get info (e.g. '/chatter')")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="Prints detailed information like the node name, node namespace, "
                        "topic type, GUID and QoS Profile of the publishers and subscribers "
                        "to this topic")
    add_spin_time(p)
    p.set_defaults(run=run_info)

    p = sub.add_parser("echo", help=VERBS["echo"], description=VERBS["echo"])
    p.add_argument("topic_name", type=arguments.ros_name("topic"),
                   help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument("message_type", nargs="?", type=arguments.interface_type,
                   help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    add_qos_arguments(p, "subscribe", "sensor_data")
    p.add_argument("--field", default=None,
                   type=arguments.text("field names joined by ., e.g. pose.position",
                                       r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*"),
                   help="Echo a selected field of a message. Use '.' to select sub-fields. "
                        "For example, to echo the position field of a nav_msgs/msg/Odometry "
                        "message: 'ros2 topic echo /odom --field pose.pose.position'")
    p.add_argument("--full-length", "-f", action="store_true",
                   help="Output all elements for arrays, bytes, and string with a length > "
                        "'--truncate-length', by default they are truncated after "
                        "'--truncate-length' elements with '...'")
    p.add_argument("--truncate-length", "-l", type=arguments.int_in(0), default=128,
                   help="The length to truncate arrays, bytes, and string to (default: 128)")
    p.add_argument("--no-arr", action="store_true", help="Don't print array fields of messages")
    p.add_argument("--no-str", action="store_true", help="Don't print string fields of messages")
    p.add_argument("--flow-style", action="store_true",
                   help="Print collections in the flow style")
    p.add_argument("--no-lost-messages", action="store_true",
                   help="Don't report when a message is lost")
    p.add_argument("--once", action="store_true",
                   help="Print the first message received and then exit.")
    p.add_argument("--timeout", metavar="N", default=None,
                   type=arguments.number_in(0.0, MAX_WAIT_S, low_open=True, unit="s"),
                   help="Set a timeout in seconds for waiting")
    add_spin_time(p)
    p.set_defaults(run=run_echo)

    p = sub.add_parser("pub", help=VERBS["pub"], description=VERBS["pub"])
    p.add_argument("topic_name", type=arguments.ros_name("topic"),
                   help="Name of the ROS topic to publish to (e.g. '/chatter')")
    p.add_argument("message_type", type=arguments.interface_type,
                   help="Type of the ROS message (e.g. 'std_msgs/String')")
    p.add_argument("values", nargs="?", default="{}", type=arguments.yaml_text,
                   help="Values to fill the message with in YAML format (e.g. 'data: Hello "
                        "World'), otherwise the message will be published with default values")
    p.add_argument("-r", "--rate", metavar="N", type=RATE, default=1.0,
                   help="Publishing rate in Hz (default: 1)")
    p.add_argument("-p", "--print", metavar="N", type=arguments.int_in(1), default=1,
                   help="Only print every N-th published message (default: 1)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("-1", "--once", action="store_true", help="Publish one message and exit")
    group.add_argument("-t", "--times", type=arguments.int_in(0), default=0,
                       help="Publish this number of times and then exit")
    p.add_argument("-w", "--wait-matching-subscriptions", type=arguments.int_in(0), default=None,
                   help="Wait until finding the specified number of matching subscriptions. "
                        'Defaults to 1 when using "-1"/"--once"/"--times", otherwise 0.')
    p.add_argument("--max-wait-time-secs", default=None,
                   type=arguments.number_in(0.0, MAX_WAIT_S, low_open=True, unit="s"),
                   help="The maximum wait time in seconds for the matching subscriptions "
                        "(default: wait endlessly)")
    p.add_argument("--keep-alive", metavar="N", default=0.1,
                   type=arguments.number_in(0.0, MAX_WAIT_S, unit="s"),
                   help="Keep publishing node alive for N seconds after the last msg "
                        "(default: 0.1)")
    add_qos_arguments(p, "publish", "default")
    p.set_defaults(run=run_pub, rules=PUB_RULES, verb_parser=p)

    p = sub.add_parser("hz", help=VERBS["hz"], description=VERBS["hz"])
    p.add_argument("topic_name", type=arguments.ros_name("topic"),
                   help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument("--window", "-w", dest="window_size", type=arguments.int_in(1, MAX_WINDOW),
                   default=10000,
                   help="window size, in # of messages, for calculating rate (default: 10000)")
    p.set_defaults(run=run_hz)


def _topics(node: Node, include_hidden: bool = True) -> dict[str, list[str]]:
    found = {}
    for name, types in node.get_topic_names_and_types():
        hidden = any(part.startswith("_") for part in name.split("/"))
        if include_hidden or not hidden:
            found[name] = list(types)
    return found


def _await_topic(node: Node, topic: str) -> Optional[list[str]]:
    """The topic's types once discovered (waiting up to TOPIC_WAIT_S; as ROS 2's command
    line, graph.AS_ROS2CLI: DISCOVERY_S), else None."""
    wait_for(lambda: topic in _topics(node), DISCOVERY_S if AS_ROS2CLI else TOPIC_WAIT_S)
    return _topics(node).get(topic)


def _listed(args: argparse.Namespace, verb: str) -> dict[str, list[str]]:
    """The graph's topics and their types, after discovery (``list`` and ``find``)."""
    with command_node(f"topic_{verb}") as node:
        discover(node, args.spin_time)
        return _topics(node, args.include_hidden_topics)


def run_list(args: argparse.Namespace) -> int:
    topics = _listed(args, "list")
    if args.count_topics:
        print(len(topics))
        return 0
    for name in sorted(topics):
        print(f"{name} [{', '.join(topics[name])}]" if args.show_types else name)
    return 0


def run_find(args: argparse.Namespace) -> int:
    """The topics carrying ``topic_type`` (exactly that name), sorted."""
    found = sorted(name for name, types in _listed(args, "find").items() if args.topic_type in types)
    if args.count_topics:
        print(len(found))
        return 0
    for name in found:
        print(name)
    return 0


def run_type(args: argparse.Namespace) -> int:
    with command_node("topic_type") as node:
        types = _await_topic(node, args.topic_name)
    if types is None:
        return 1
    for t in types:
        print(t)
    return 0


def run_info(args: argparse.Namespace) -> int:
    with command_node("topic_info") as node:
        types = _await_topic(node, args.topic_name)
        if types is None:
            raise CommandError(f"Unknown topic '{args.topic_name}'")
        discover(node, args.spin_time)
        end = "\n\n" if args.verbose else "\n"
        print(f"Type: {types[0] if len(types) == 1 else types}", end=end)
        print(f"Publisher count: {node.count_publishers(args.topic_name)}", end=end)
        if args.verbose:
            for info in node.get_publishers_info_by_topic(args.topic_name):
                print(info, end=end)
        print(f"Subscription count: {node.count_subscribers(args.topic_name)}", end=end)
        if args.verbose:
            for info in node.get_subscriptions_info_by_topic(args.topic_name):
                print(info, end=end)
    return 0


def echo_qos(node: Node, topic: str, args: argparse.Namespace) -> QoSProfile:
    """The subscription's QoS: the options if any, else adapted to the publishers.

    Reliable if every publisher is, transient-local if every publisher is, so
    the echo matches them all (Jazzy's rule); otherwise best effort / volatile.
    """
    if qos_overridden(args):
        return qos_from_args(args)
    profile = QoSPresetProfiles.get_from_short_key(args.qos_profile)
    pubs = node.get_publishers_info_by_topic(topic)
    if not pubs:
        return profile
    reliable = sum(p.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE for p in pubs)
    latched = sum(p.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
    if reliable == len(pubs):
        profile.reliability = QoSReliabilityPolicy.RELIABLE
    else:
        if reliable:
            print("Some, but not all, publishers are offering QoSReliabilityPolicy.RELIABLE. "
                  "Falling back to QoSReliabilityPolicy.BEST_EFFORT as it will connect "
                  "to all publishers")
        profile.reliability = QoSReliabilityPolicy.BEST_EFFORT
    if latched == len(pubs):
        profile.durability = QoSDurabilityPolicy.TRANSIENT_LOCAL
    else:
        if latched:
            print("Some, but not all, publishers are offering QoSDurabilityPolicy.TRANSIENT_LOCAL. "
                  "Falling back to QoSDurabilityPolicy.VOLATILE as it will connect "
                  "to all publishers")
        profile.durability = QoSDurabilityPolicy.VOLATILE
    return profile


def _message_type(node: Node, topic: str, given: Optional[str]) -> Any:
    if given is not None:
        try:
            return message_class(given)
        except UnknownType:
            raise CommandError("The passed message type is invalid") from None
    types = _await_topic(node, topic)
    if not types:
        print(f"WARNING: topic [{topic}] does not appear to be published yet")
        raise CommandError("Could not determine the type for the passed topic")
    try:
        return message_class(types[0])
    except UnknownType:
        raise CommandError(f"The message type '{types[0]}' is not installed") from None


def _lost(status: Any) -> None:
    print("A message was lost!!!\n\ttotal count change:"
          f"{status.total_count_change}\n\ttotal count: {status.total_count}", end="---\n")


def run_echo(args: argparse.Namespace) -> int:
    field = None
    if args.field is not None:
        field = [part for part in args.field.split(".") if part]
        if not field:
            raise CommandError(f"Invalid field value '{args.field}'")
    truncate = None if args.full_length else args.truncate_length
    done = False

    def on_message(msg: Any) -> None:
        nonlocal done
        value = msg
        for part in field or ():
            try:
                value = getattr(value, part)
            except AttributeError as exc:
                raise CommandError(f"Invalid field '{'.'.join(field or ())}': {exc}") from None
        if not convert.is_message(value):
            print(value, end="\n---\n")
        else:
            print(convert.message_to_yaml(value, truncate_length=truncate, no_arr=args.no_arr,
                                          no_str=args.no_str, flow_style=args.flow_style),
                  end="---\n")
        done = done or args.once

    with command_node("topic_echo") as node:
        msg_type = _message_type(node, args.topic_name, args.message_type)
        qos = echo_qos(node, args.topic_name, args)
        callbacks = None if args.no_lost_messages else SubscriptionEventCallbacks(message_lost=_lost)
        node.create_subscription(msg_type, args.topic_name, on_message, qos,
                                 event_callbacks=callbacks)
        deadline = None if args.timeout is None else time.monotonic() + args.timeout
        executor = executor_of(node)
        while not done and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1 if deadline is None
                               else max(0.0, min(0.1, deadline - time.monotonic())))
    return 0


def pub_message(type_name: str, text: str) -> tuple[Any, Any, list[convert.TimeSetter]]:
    """(class, message filled from the YAML ``text``, stampers); CommandError if bad."""
    try:
        msg_type = message_class(type_name)
    except UnknownType:
        raise CommandError("The passed message type is invalid") from None
    try:
        values = convert.parse_yaml_values(text)
    except yaml.YAMLError as exc:
        raise CommandError(convert.yaml_error_text(exc)) from None
    except convert.FieldError as exc:
        raise CommandError(str(exc)) from None
    msg = msg_type()
    try:
        stampers = convert.set_fields(msg, values, expand_auto=True)
    except convert.FieldError as exc:
        raise CommandError(f"Failed to populate field: {exc}") from None
    return msg_type, msg, stampers


def _wait_for_readers(pub: Any, wanted: int, max_wait_s: Optional[float]) -> None:
    started = time.monotonic()
    # Discovery first (the real one spins 0.5 s with its daemon's graph at hand).
    wait_for(lambda: pub.get_subscription_count() >= wanted, PUB_QUIET_WAIT_S)
    if pub.get_subscription_count() >= wanted:
        return
    print(f"Waiting for at least {wanted} matching subscription(s)...")
    while pub.get_subscription_count() < wanted:
        if max_wait_s is not None and time.monotonic() - started >= max_wait_s:
            raise CommandError(
                f"Timed out waiting for subscribers: Expected {wanted} subcribers "
                f"but only got {pub.get_subscription_count()} subscribers")
        time.sleep(0.02)


def _readers_to_wait_for(args: argparse.Namespace) -> int:
    """-w, else 1 with --once or --times, else 0."""
    if args.wait_matching_subscriptions is not None:
        return int(args.wait_matching_subscriptions)
    return int(args.once or args.times != 0)


def _max_wait_without_wait(args: argparse.Namespace) -> Optional[str]:
    if args.max_wait_time_secs is not None and _readers_to_wait_for(args) == 0:
        return ("--max-wait-time-secs option is only effective with "
                "--wait-matching-subscriptions, --once or --times")
    return None


#: ``topic pub``'s values that make no sense together, refused like a bad value
#: (ros2_wheel.cli; docs/arguments.md): (what the docs say, the check).
PUB_RULES = (("--max-wait-time-secs needs readers to wait for: -w N > 0, --once or --times",
              _max_wait_without_wait),)


def run_pub(args: argparse.Namespace) -> int:
    """Checks everything before it publishes: bad input changes nothing."""
    msg_type, msg, stampers = pub_message(args.message_type, args.values)
    times = 1 if args.once else args.times
    wait_subs = _readers_to_wait_for(args)
    qos = qos_from_args(args)
    with command_node("topic_pub") as node:
        pub = node.create_publisher(msg_type, args.topic_name, qos)
        _wait_for_readers(pub, wait_subs, args.max_wait_time_secs)
        print("publisher: beginning loop")
        count = 0
        next_time = time.monotonic()
        while times == 0 or count < times:
            stamp = node.get_clock().now().to_msg()
            for set_stamp in stampers:
                set_stamp(stamp)
            count += 1
            if args.print and count % args.print == 0:
                print(f"publishing #{count}: {msg!r}\n")
            pub.publish(msg)
            if times != 0 and count >= times:
                break
            next_time += 1.0 / args.rate
            time.sleep(max(0.0, next_time - time.monotonic()))
        if qos.reliability == QoSReliabilityPolicy.RELIABLE:
            pub.wait_for_all_acked()  # every matched reader has it before we leave
        time.sleep(args.keep_alive)
    return 0


class RateMeter:
    """Arrival-time statistics as ``ros2 topic hz`` prints them, once a second."""

    def __init__(self, window: int) -> None:
        self.window = window
        self.gaps: deque[int] = deque(maxlen=window)
        self.last_ns: Optional[int] = None
        self.printed_ns = 0

    def add(self, now_ns: int) -> None:
        if self.last_ns is not None:
            self.gaps.append(now_ns - self.last_ns)
        self.last_ns = now_ns

    def report(self) -> Optional[str]:
        """The lines to print now (a second after the last report), else None."""
        if not self.gaps or self.last_ns is None:
            return None
        if self.printed_ns == 0:
            self.printed_ns = self.last_ns
            return None
        if self.last_ns < self.printed_ns + 1_000_000_000:
            return None
        self.printed_ns = self.last_ns
        n = len(self.gaps)
        mean = sum(self.gaps) / n
        rate = 1e9 / mean if mean > 0 else 0.0
        std = math.sqrt(sum((g - mean) ** 2 for g in self.gaps) / n)
        return (f"average rate: {rate:.3f}\n\tmin: {min(self.gaps) * 1e-9:.3f}s "
                f"max: {max(self.gaps) * 1e-9:.3f}s std dev: {std * 1e-9:.5f}s window: {n}")


def run_hz(args: argparse.Namespace) -> int:
    meter = RateMeter(args.window_size)
    with command_node("topic_hz") as node:
        if _await_topic(node, args.topic_name) is None:
            print(f"WARNING: topic [{args.topic_name}] does not appear to be published yet")
            while not wait_for(lambda: args.topic_name in _topics(node), 1.0):
                pass
        msg_type = message_class(_topics(node)[args.topic_name][0])
        clock = node.get_clock()
        # Raw: only the arrival time matters, so nothing is deserialized.
        node.create_subscription(msg_type, args.topic_name,
                                 lambda _raw: meter.add(clock.now().nanoseconds),
                                 QoSPresetProfiles.SENSOR_DATA.value, raw=True)
        executor = executor_of(node)
        while True:
            executor.spin_once(timeout_sec=0.1)
            lines = meter.report()
            if lines is not None:
                print(lines)

