"""disturbance_node: wind gusts on request, on a schedule, or both, and Dryden turbulence.

Services ``trigger_gust`` (hover_msgs/srv/TriggerGust; vertical unless the
request gives ``direction_enu``) and ``trigger_default_gust``
(std_srvs/srv/Trigger, the gust configured in the YAML); with
``turbulence_intensity`` light or moderate, seeded Dryden turbulence
(quad_sim.turbulence) from ``turbulence_start_s`` on, added to the gusts.
Publishes ``wind`` (geometry_msgs/Vector3Stamped, world ENU, m/s) at
``publish_rate_hz`` and at once when a gust starts or ends. A refused request
changes nothing and says which field is wrong. On shutdown the node sends a
zero wind, and the sim drops wind it has not heard of for a while, so a dead
disturbance node never leaves a gust blowing.
"""

from __future__ import annotations

import math

import rclpy.logging
from geometry_msgs.msg import Vector3Stamped
from rclpy.clock import Clock as _RclpyClock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from hover_msgs.srv import TriggerGust
from quad_sim.wind import (DISTURBANCE_NODE, DisturbanceSettings, GustRequestError, WindField,
                                describe, make_gust)
from quad_sim.ros import domains, topics
from quad_sim.ros.convert import stamp_to_ns
from quad_sim.ros.params import SpecParameters
from quad_sim.ros.runner import main_for


class DisturbanceNode(Node):
    FAST_EXECUTOR = True  # /clock and, in lockstep, a wind answer per tick: rclpy's EventsExecutor

    def __init__(self) -> None:
        super().__init__("disturbance_node")
        # before its topics and first log line: hover_bringup asks for it (domains.py)
        self._name_lock = domains.hold_node_name(self)
        self.params = SpecParameters(self, DISTURBANCE_NODE, on_change=self._on_params)
        self.settings: DisturbanceSettings = self.params.values["settings"]
        self.field = WindField(self.params.values["limits"])
        self._epoch_ns = 0 if self._on_sim_time() else self.get_clock().now().nanoseconds
        self._pub = self.create_publisher(Vector3Stamped, topics.WIND, topics.WIND_PUB_QOS)
        self.create_service(TriggerGust, topics.TRIGGER_GUST, self._on_trigger)
        self.create_service(Trigger, topics.TRIGGER_DEFAULT_GUST, self._on_trigger_default)
        if self.settings.publish_on_clock:
            self.create_subscription(Clock, topics.CLOCK, self._on_clock, topics.CLOCK_QOS)
            # A steady-clock timer wakes the spin, so a signal is seen even while /clock is silent.
            self.create_timer(0.1, lambda: None, clock=_RclpyClock(clock_type=ClockType.STEADY_TIME))
        else:
            self.create_timer(1.0 / self.settings.publish_rate_hz, self._publish_now)
        self._edge_timers: list = []
        if self.settings.schedule_enabled:
            s = self.settings
            self._schedule(make_gust(s.default_gust_speed_m_s, s.default_gust_duration_s,
                                     s.default_gust_shape, start_delay_s=s.schedule_start_s,
                                     now_s=0.0, limits=self.field.limits,
                                     direction_enu=s.default_gust_direction_enu))
        turbulence = self.settings.turbulence()
        if turbulence is not None:   # its own slot: it never takes one of max_active_gusts
            self.field.set_turbulence(turbulence)
            self._publish_at_edges(turbulence)
        rate = ("every /clock tick" if self.settings.publish_on_clock
                else f"{self.settings.publish_rate_hz} Hz")
        self.get_logger().info(
            f"ready: wind at {rate}, "
            f"gusts up to {self.field.limits.max_gust_speed_m_s:g} m/s for up to "
            f"{self.field.limits.max_gust_duration_s:g} s"
            + "".join(f", scheduled: {describe(p)}" for p in self.field.profiles))

    # ------------------------------------------------------------ mission clock
    def _on_sim_time(self) -> bool:
        return bool(self.get_parameter("use_sim_time").value)

    def now_s(self) -> float:
        """Mission time [s] on the node's clock."""
        return (self.get_clock().now().nanoseconds - self._epoch_ns) * 1e-9

    # ----------------------------------------------------------------- gusts
    def _on_trigger(self, request: TriggerGust.Request, response: TriggerGust.Response):
        shape = request.shape or "constant"
        return self._request(response, request.speed_m_s, request.duration_s, shape,
                             request.start_delay_s, request.direction_enu)

    def _on_trigger_default(self, request: Trigger.Request, response: Trigger.Response):
        s = self.settings
        reply = self._request(TriggerGust.Response(), s.default_gust_speed_m_s,
                              s.default_gust_duration_s, s.default_gust_shape, 0.0,
                              s.default_gust_direction_enu)
        response.success, response.message = reply.accepted, reply.message
        return response

    def _request(self, response, speed, duration, shape, delay, direction):
        now = self.now_s()
        try:
            gust = make_gust(speed, duration, shape, start_delay_s=delay, now_s=now,
                             limits=self.field.limits, direction_enu=direction)
            self.field.prune(now)
            self._schedule(gust)
        except GustRequestError as exc:
            response.accepted, response.message = False, f"refused: {exc}"
            self.get_logger().warning(f"gust request refused: {exc}")
            return response
        response.accepted = True
        response.message = f"accepted: {describe(gust, now)}"
        response.start_time_s, response.end_time_s = gust.start_s, gust.end_s
        self.get_logger().info(response.message)
        return response

    def _schedule(self, gust) -> None:
        self.field.add(gust)
        self._publish_at_edges(gust)

    def _publish_at_edges(self, profile) -> None:
        if self.settings.publish_on_clock:
            return  # every tick is published anyway
        now = self.now_s()
        for edge in (profile.start_s, profile.end_s):
            if math.isfinite(edge):   # the turbulence never ends
                self._at(edge - now)

    def _at(self, delay_s: float) -> None:
        """Publish once, ``delay_s`` from now (at once if <= 0)."""
        if delay_s <= 0.0:
            self._publish_now()
            return
        timer = None

        def fire():
            timer.cancel()
            self.destroy_timer(timer)
            self._edge_timers.remove(timer)
            self._publish_now()

        timer = self.create_timer(delay_s, fire)
        self._edge_timers.append(timer)

    # --------------------------------------------------------------- publish
    def _publish_now(self) -> None:
        self._publish(self.get_clock().now().to_msg(), self.now_s())

    def _on_clock(self, msg: Clock) -> None:
        self._publish(msg.clock, (stamp_to_ns(msg.clock) - self._epoch_ns) * 1e-9)

    def _publish(self, stamp, t_s: float) -> None:
        msg = Vector3Stamped()
        msg.header.stamp = stamp
        msg.header.frame_id = topics.WORLD_FRAME
        msg.vector.x, msg.vector.y, msg.vector.z = self.field.velocity_at(t_s)
        self._pub.publish(msg)

    def _on_params(self, group: str, value) -> None:
        if group == "limits":
            self.field.limits = value
        else:
            self.settings = value

    def close(self) -> None:
        """Leave no gust blowing: a last zero wind, if the context still allows it."""
        self.field.clear()
        if self.context.ok():
            self._publish_now()
            self._pub.wait_for_all_acked(Duration(seconds=0.5))
        rclpy.logging.get_logger(self.get_name()).info("stopped; wind set to zero")


main = main_for(DisturbanceNode, "disturbance_node")

if __name__ == "__main__":
    main()
