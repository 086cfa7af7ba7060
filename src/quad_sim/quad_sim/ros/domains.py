"""A ROS_DOMAIN_ID of one's own, for tests, benchmarks and missions on a shared machine.

Each id in 1..100 is held by binding a loopback port (``LOCK_PORT_BASE + id``)
for as long as it is in use, so concurrent test runs and benchmarks never
share a domain. Plain sockets; the lock ends with the process at the latest.
Missions (``hover_bringup``) hold a lock of their own range and look at the
graph before they fly (:func:`hold_mission_domain`, :func:`graph_findings`).
Each of the suite's nodes holds a name of its own on this host for as long as
it runs (:func:`hold_node_name`), which a mission asks for before it starts
anything (:func:`node_name_held`): no discovery, so no discovery timing.
"""

from __future__ import annotations

import os
import random
import socket

LOCK_PORT_BASE = 39000  # loopback port of domain id 0; ids 1..100 use the next 100 ports


def reserve_domain() -> tuple[int, socket.socket]:
    """A free domain id and the socket that holds it (close it to release)."""
    ids = list(range(1, 101))
    random.shuffle(ids)
    for domain in ids:
        lock = hold_test_domain(domain)
        if lock is not None:
            return domain, lock
    raise RuntimeError("no free ROS domain id in 1..100")


def _hold(port: int) -> socket.socket | None:
    """A socket bound to the loopback ``port`` (the lock), or None if another process holds it."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind(("127.0.0.1", port))
    except OSError:
        s.close()
        return None
    return s


def hold_test_domain(domain: int) -> socket.socket | None:
    """The tests' reservation lock of ``domain``, or None if another process holds it."""
    return _hold(LOCK_PORT_BASE + domain)


def domain_env(domain: int) -> dict[str, str]:
    """This process's environment for children in ``domain``, discovery on localhost."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    return env


# ------------------------------------------------------------------ missions
# A mission (hover_bringup) holds MISSION_LOCK_PORT_BASE + id for the domain it
# flies in, so two missions that look at the same moment never pick the same
# one. A separate range from the tests' reservations above, so that a mission
# started by a test inside the test's reserved domain is not refused.
MISSION_LOCK_PORT_BASE = 39200
MAX_DOMAIN_ID = 101  # the highest id safe on Linux with the default DDS ports
GRAPH_LOOK_S = 2.0   # shortest look at a domain's graph before a mission starts [s]
GRAPH_SETTLE_S = 1.0  # the look goes on until nothing new has appeared for this long [s]
GRAPH_LOOK_MAX_S = 6.0  # ... but no longer than this [s]


def hold_mission_domain(domain: int) -> socket.socket | None:
    """The lock of ``domain`` for a mission on this host, or None if another mission holds it."""
    return _hold(MISSION_LOCK_PORT_BASE + domain)


def mission_names(namespaces: list[str], nodes: tuple[str, ...], topic_names: tuple[str, ...],
                  clock: str) -> tuple[set[str], set[str]]:
    """Fully qualified node and topic names a mission in ``namespaces`` would use."""
    node_names: set[str] = set()
    topics_used: set[str] = set()
    for ns in namespaces:
        base = f"/{ns}" if ns else ""
        node_names.update(f"{base}/{n}" for n in nodes)
        topics_used.update(f"{base}/{t}" for t in topic_names)
        topics_used.add(f"{base}{clock}")
    return node_names, topics_used


def graph_findings(domain: int, node_names: set[str], topic_names: set[str],
                   look_s: float = GRAPH_LOOK_S) -> list[str]:
    """What the graph of ``domain`` (this host) already has that would mix into a
    mission: nodes of its names and publishers of its topics, e.g.
    ['1 publisher of /altitude (/sim_node)', 'node /sim_node']. Discovery on a
    busy machine can take seconds: the look lasts at least ``look_s`` and goes
    on while the graph still changes (GRAPH_SETTLE_S, at most GRAPH_LOOK_MAX_S).

    Subscribers alone are not counted: they put nothing on the mission's
    topics, and a ``ros2 topic echo /altitude`` started before the mission is
    welcome to see it."""
    import time

    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node(f"hover_bringup_look_{os.getpid()}", context=context,
                                 start_parameter_services=False, enable_rosout=False)
        try:
            start = last_change = time.monotonic()
            seen: set[str] = set()
            while True:
                now = time.monotonic()
                graph = {*node.get_node_names(), *(t for t, _ in node.get_topic_names_and_types())}
                if graph - seen:
                    seen |= graph
                    last_change = now
                if (now - start >= look_s and now - last_change >= GRAPH_SETTLE_S) \
                        or now - start >= GRAPH_LOOK_MAX_S:
                    return findings(node, node_names, topic_names)
                time.sleep(0.05)
        finally:
            node.destroy_node()
    finally:
        context.try_shutdown()


def _node_address(domain: int, full_name: str) -> bytes:
    """The abstract Unix socket name (Linux: no file, gone with the process) of a
    node ``full_name`` (``/quad1/sim_node``) in ``domain`` on this host."""
    return f"\0fuzzy-hover/ros-domain-{domain}{full_name}".encode()


def hold_node_name(node) -> socket.socket | None:
    """Hold ``node``'s name in its domain on this host while the node runs (keep
    the socket); None where it cannot be held: a node of that name already runs
    in that domain here, or the platform has no abstract Unix sockets."""
    address = _node_address(node.context.get_domain_id(), node.get_fully_qualified_name())
    try:
        s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    except (AttributeError, OSError):
        return None
    try:
        s.bind(address)
    except OSError:
        s.close()
        return None
    return s


def node_name_held(domain: int, full_name: str) -> bool:
    """True if a node of the suite named ``full_name`` runs in ``domain`` on this
    host (it holds :func:`hold_node_name`), whether discovery has seen it yet or not."""
    try:
        s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    except (AttributeError, OSError):
        return False
    try:
        s.connect(_node_address(domain, full_name))  # refused unless someone holds the name
        return True
    except OSError:
        return False
    finally:
        s.close()


def findings(node, node_names: set[str], topic_names: set[str]) -> list[str]:
    """Nodes of ``node_names`` and publishers of ``topic_names`` in ``node``'s graph now."""
    found = []
    for name, ns in node.get_node_names_and_namespaces():
        full = f"{ns.rstrip('/')}/{name}"
        if full in node_names:
            found.append(f"node {full}")
    for topic, _types in node.get_topic_names_and_types():
        if topic in topic_names:
            pubs = node.get_publishers_info_by_topic(topic)
            if pubs:
                who = sorted({f"{p.node_namespace.rstrip('/')}/{p.node_name}" for p in pubs})
                found.append(f"{len(pubs)} publisher{'s' * (len(pubs) != 1)} of {topic} "
                             f"({', '.join(who)})")
    return sorted(found)

