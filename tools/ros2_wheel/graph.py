"""An rclpy node for one command, discovery waits, QoS options and names.

There is no daemon: each command joins the graph itself and waits for
discovery (at least ``--spin-time`` seconds, 0.5 by default as the real
command line without its daemon, longer while the graph still grows).
"""

from __future__ import annotations

import argparse
import os
import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Optional

import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.task import Future
from rclpy.qos import (QoSDurabilityPolicy, QoSHistoryPolicy, QoSLivelinessPolicy,
                       QoSPresetProfiles, QoSProfile, QoSReliabilityPolicy)

from ros2_wheel.errors import CommandError  # noqa: F401  (re-exported)
from ros2_wheel import arguments

DISCOVERY_S = 0.5      # least time to listen to the graph before answering
FIRST_S = 3.0          # how long an empty graph is waited for (others appear after 0 to 2 s)
SETTLE_S = 1.0         # after the first news, until the graph has not changed for this long
MAX_DISCOVERY_S = 6.0  # ... but no longer than this
POLL_S = 0.02
SPIN_SLICE_S = 0.1     # the longest one spin waits in C: Python sees Ctrl-C between slices
REPLY_WAIT_S = 2.0     # a request unanswered this long is sent again (when that is safe)
CALL_TIMEOUT_S = 10.0  # a service call without a reply for this long gives up
# ROS2_WHEEL_AS_ROS2CLI=1: look a topic's type or a node up as ROS 2's own command line
# does when no daemon has heard the graph yet: in what a direct node heard within
# DISCOVERY_S (its spin time), a node within --timeout, and no longer. The README's
# by-hand test runs its block so, on busy cores: a line that works only after a lucky
# discovery fails there as it does on a stock install.
AS_ROS2CLI = os.environ.get("ROS2_WHEEL_AS_ROS2CLI") == "1"


@contextmanager
def command_node(name: str, *, args: Optional[list[str]] = None) -> Iterator[Node]:
    """A node of our own in its own context, shut down on leaving."""
    context = rclpy.Context()
    rclpy.init(context=context, args=args)
    node = rclpy.create_node(f"_ros2cli_{name}_{os.getpid()}", context=context,
                             start_parameter_services=False, enable_rosout=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def executor_of(node: Node) -> Executor:
    """The executor :func:`command_node` gave ``node``."""
    executor = node.executor
    if executor is None:
        raise RuntimeError(f"node {node.get_name()} has no executor: make it with command_node()")
    return executor


def spin_until_done(node: Node, future: Future, timeout_s: Optional[float] = None) -> bool:
    """Spin until ``future`` is done (True) or ``timeout_s`` has passed (False).

    In slices of SPIN_SLICE_S: a wait inside rcl does not return to Python
    until something arrives, so one unbounded wait would not see Ctrl-C."""
    executor = executor_of(node)
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    while not future.done():
        left = SPIN_SLICE_S if deadline is None else min(SPIN_SLICE_S, deadline - time.monotonic())
        if left <= 0:
            return False
        executor.spin_until_future_complete(future, timeout_sec=left)
    return True


def call_service(node: Node, client: Any, request: Any, *, resend: bool) -> Future:
    """The done future of ``request`` to ``client``'s service, or CommandError
    after CALL_TIMEOUT_S without a reply.

    A reply can be lost for good on DDS (the server's response writer not yet
    matched with our reader when it answers is a known way), so with
    ``resend`` an unanswered request is sent again every REPLY_WAIT_S; only
    for requests that may be carried out twice (parameter services: the same
    value set again). Without it the one request is waited for."""
    deadline = time.monotonic() + CALL_TIMEOUT_S
    sent = 0
    while True:
        future = client.call_async(request)
        sent += 1
        left = deadline - time.monotonic()
        if spin_until_done(node, future, min(REPLY_WAIT_S, left) if resend else left):
            return future
        client.remove_pending_request(future)
        if time.monotonic() >= deadline:
            asked = f"asked {sent} times" if sent > 1 else "asked once"
            raise CommandError(f"No reply from service '{client.srv_name}' within "
                               f"{CALL_TIMEOUT_S:g} s ({asked}; a reply lost on the way "
                               "or a server that does not answer)")


def _others(node: Node) -> list[tuple[str, str]]:
    return [nn for nn in node.get_node_names_and_namespaces() if nn[0] != node.get_name()]


def _snapshot(node: Node) -> tuple[Any, ...]:
    return (tuple(_others(node)),
            tuple((n, tuple(t)) for n, t in node.get_topic_names_and_types()),
            tuple((n, tuple(t)) for n, t in node.get_service_names_and_types()))


def discover(node: Node, spin_time: float = DISCOVERY_S) -> None:
    """Listen to the graph until it settles (see the module's docstring)."""
    start = time.monotonic()
    last = _snapshot(node)
    changed = time.monotonic() if last[0] else None
    while True:
        elapsed = time.monotonic() - start
        if elapsed >= MAX_DISCOVERY_S:
            return
        if changed is None and elapsed >= max(spin_time, FIRST_S):
            return
        if changed is not None and elapsed >= spin_time and time.monotonic() - changed >= SETTLE_S:
            return
        time.sleep(POLL_S)
        snap = _snapshot(node)
        if snap != last and snap[0]:  # our own entities are no news
            changed = time.monotonic()
        last = snap


def wait_for(predicate: Callable[[], bool], timeout_s: float) -> bool:
    """Poll the graph until ``predicate()`` holds; False after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(POLL_S)
    return True


def absolute(name: str) -> str:
    return name if name.startswith("/") else "/" + name


def node_full_names(node: Node, include_hidden: bool = False) -> list[str]:
    names = []
    for name, ns in node.get_node_names_and_namespaces():
        if not include_hidden and name.startswith("_"):
            continue
        names.append(ns.rstrip("/") + "/" + name)
    return sorted(names)


def find_node(node: Node, full_name: str, timeout_s: float) -> bool:
    """Wait up to ``timeout_s`` for the node ``full_name`` to be discovered."""
    full = absolute(full_name)
    return wait_for(lambda: full in node_full_names(node, include_hidden=True), timeout_s)


def split_node_name(full_name: str) -> tuple[str, str]:
    """``/ns/name`` -> (``name``, ``/ns``)."""
    full = absolute(full_name)
    ns, _, name = full.rpartition("/")
    return name, ns or "/"


# --- QoS options (--qos-profile, --qos-depth, --qos-history, --qos-reliability, ...)

MAX_QOS_DEPTH = 10000  # --qos-depth: the queue DDS keeps for each reader or writer

def add_qos_arguments(parser: argparse.ArgumentParser, verb: str, default_profile: str) -> None:
    parser.add_argument("--qos-profile", choices=QoSPresetProfiles.short_keys(),
                        default=default_profile,
                        help=f"Quality of service preset profile to {verb} with "
                             f"(default: {default_profile})")
    parser.add_argument("--qos-depth", metavar="N", type=arguments.int_in(0, MAX_QOS_DEPTH),
                        help=f"Queue size setting to {verb} with "
                             "(overrides depth value of --qos-profile option)")
    parser.add_argument("--qos-history", choices=QoSHistoryPolicy.short_keys(),
                        help=f"History of samples setting to {verb} with "
                             "(overrides history value of --qos-profile option)")
    adapted = ", default: compatible with the running endpoints" if verb == "subscribe" else ""
    parser.add_argument("--qos-reliability", choices=QoSReliabilityPolicy.short_keys(),
                        help=f"Quality of service reliability setting to {verb} with "
                             f"(overrides reliability value of --qos-profile option{adapted})")
    parser.add_argument("--qos-durability", choices=QoSDurabilityPolicy.short_keys(),
                        help=f"Quality of service durability setting to {verb} with "
                             f"(overrides durability value of --qos-profile option{adapted})")
    parser.add_argument("--qos-liveliness", choices=QoSLivelinessPolicy.short_keys(),
                        help=f"Quality of service liveliness setting to {verb} with "
                             "(overrides liveliness value of --qos-profile option)")


def qos_overridden(args: argparse.Namespace) -> bool:
    return any(getattr(args, k) is not None for k in
               ("qos_depth", "qos_history", "qos_reliability", "qos_durability", "qos_liveliness"))


def qos_from_args(args: argparse.Namespace) -> QoSProfile:
    """The preset profile with the given overrides (depth with keep_last if none is set)."""
    profile = QoSPresetProfiles.get_from_short_key(args.qos_profile)
    if args.qos_history is not None:
        profile.history = QoSHistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_reliability is not None:
        profile.reliability = QoSReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_durability is not None:
        profile.durability = QoSDurabilityPolicy.get_from_short_key(args.qos_durability)
    if args.qos_liveliness is not None:
        profile.liveliness = QoSLivelinessPolicy.get_from_short_key(args.qos_liveliness)
    if args.qos_depth is not None and args.qos_depth >= 0:
        profile.depth = args.qos_depth
    return profile


def add_spin_time(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spin-time", type=arguments.number_in(0.0, 3600.0, low_open=True, unit="s"),
                        default=DISCOVERY_S,
                        help="Spin time in seconds to wait for discovery "
                             f"(default: {DISCOVERY_S})")
    parser.add_argument("--no-daemon", action="store_true",
                        help="Accepted for compatibility: this ros2 has no daemon")
