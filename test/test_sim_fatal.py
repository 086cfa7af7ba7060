"""A sim whose state stops being finite says so and stops; it never publishes it.

Bounded inputs cannot drive the model to NaN (test_reliability.py shows that
for any clamped command and strong wind), so the fault is injected: the
physics step is wrapped to corrupt the state once, as a bug would.
"""

from __future__ import annotations

import math

import pytest
import rclpy

from hover_msgs.msg import Altitude
from quad_sim.ros import topics

pytestmark = pytest.mark.dds


def test_non_finite_state_stops_the_node_with_status_1(ros):
    from quad_sim.nodes.sim_node import SimNode

    rclpy.init(domain_id=ros.domain_id)  # the node lives in this process's default context
    node = None
    try:
        node = SimNode()
        samples = []
        ros.node.create_subscription(Altitude, topics.ALTITUDE, lambda m: samples.append(m.altitude_m),
                                     topics.STREAM_QOS)
        ros.spin_until(lambda: len(samples) > 50, 15.0, "altitude from the in-process sim")
        step = node.sim.step

        def corrupting_step(*args, **kwargs):
            step(*args, **kwargs)
            node.sim._s = (math.nan,) * 12  # noqa: SLF001 -- the injected fault

        node.sim.step = corrupting_step
        ros.spin_until(lambda: not rclpy.ok(), 5.0, "the sim to shut its context down")
        ros.spin_for(0.3)
        assert node.exit_status == 1
        assert samples and all(math.isfinite(z) for z in samples)
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
