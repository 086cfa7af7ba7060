"""The names the suite's nodes hold on this host (quad_sim.ros.domains), without ROS."""

from __future__ import annotations

import random
from types import SimpleNamespace

from quad_sim.ros import domains


def _node(domain: int, full_name: str) -> SimpleNamespace:
    """What hold_node_name reads of an rclpy node."""
    return SimpleNamespace(context=SimpleNamespace(get_domain_id=lambda: domain),
                           get_fully_qualified_name=lambda: full_name)


def test_a_held_name_is_seen_in_its_domain_only_and_freed_when_let_go():
    domain = random.randrange(150, 230)  # above the ids tests and missions reserve
    name = f"/test_domains_{random.randrange(10**9)}/sim_node"
    assert not domains.node_name_held(domain, name)
    lock = domains.hold_node_name(_node(domain, name))
    assert lock is not None
    try:
        assert domains.node_name_held(domain, name)
        assert not domains.node_name_held(domain + 1, name)
        assert not domains.node_name_held(domain, name + "_b")
        assert domains.hold_node_name(_node(domain, name)) is None  # a second node of that name
        assert domains.node_name_held(domain, name)  # asking does not take it
    finally:
        lock.close()
    assert not domains.node_name_held(domain, name)
