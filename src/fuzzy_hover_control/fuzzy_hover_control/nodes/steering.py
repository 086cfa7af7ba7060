"""Steering from RViz2: ``goal_pose`` and ``clicked_point`` as the controller's setpoints.

RViz2's "2D Goal Pose" tool publishes geometry_msgs/PoseStamped on
``goal_pose`` (a point on the ground plane and a heading), its "Publish Point"
tool geometry_msgs/PointStamped on ``clicked_point``. Both are read with
:func:`quad_sim.ros.inputs.subscribe_input`, so RViz2, a latched writer and a
plain ``ros2 topic pub --once`` reach the controller alike.

* Position mode: ``goal_pose`` sets x, y and the yaw (from the quaternion,
  about world z, REP 103 ENU); z stays the current setpoint's, since the tool
  draws on the ground. ``clicked_point`` sets x, y and z; the yaw is kept.
* Altitude mode (the paper's): ``clicked_point`` sets z alone; a goal pose
  holds no altitude, so it is refused, naming the topics that do.

A frame other than ``world`` (or empty, ``ros2 topic pub``'s default) is
refused: the controller has no transforms. A goal outside the setpoint ranges
is refused with the supervisor's line naming the range. Each answer is one
log line, and a refused goal leaves the setpoint as it was.
"""

from __future__ import annotations

from typing import Callable, Optional

from geometry_msgs.msg import PointStamped, PoseStamped
from rclpy.node import Node

from fuzzy_hover_control.flight.position_supervisor import PositionSupervisor
from fuzzy_hover_control.flight.supervisor import AltitudeSupervisor
from quad_sim.ros import topics
from quad_sim.ros.convert import goal_pose_values, point_values
from quad_sim.ros.inputs import subscribe_input

GOAL_FRAMES = ("", topics.WORLD_FRAME)  # world ENU; empty: `ros2 topic pub`'s default


def frame_problem(frame_id: str) -> Optional[str]:
    """Why a goal in ``frame_id`` is refused, or None for world ENU."""
    if frame_id in GOAL_FRAMES:
        return None
    return f"frame {frame_id!r} is not {topics.WORLD_FRAME!r} (no transforms here)"


def goal_pose_problem(sup: PositionSupervisor, msg: PoseStamped) -> Optional[str]:
    """Position mode: apply a goal pose (x, y, yaw; z kept); why it was refused, or None."""
    problem = frame_problem(msg.header.frame_id)
    if problem is not None:
        return problem
    (x, y, _), yaw_rad = goal_pose_values(msg)
    if yaw_rad is None:
        q = msg.pose.orientation
        return f"orientation ({q.x!r}, {q.y!r}, {q.z!r}, {q.w!r}) is no rotation (zero or not finite)"
    return sup.set_setpoint((x, y, sup.setpoint.position_enu_m[2]), yaw_rad)


def clicked_point_problem(sup: PositionSupervisor, msg: PointStamped) -> Optional[str]:
    """Position mode: apply a clicked point (x, y, z; yaw kept); why it was refused, or None."""
    problem = frame_problem(msg.header.frame_id)
    return problem if problem is not None else sup.set_setpoint(point_values(msg))


def steer_position(node: Node, sup: Callable[[], PositionSupervisor],
                   log: Callable[[Optional[str], str], None]) -> None:
    """Subscribe ``goal_pose`` and ``clicked_point`` for position mode; ``log(problem,
    topic)`` writes the one line of each answer."""
    subscribe_input(node, PoseStamped, topics.GOAL_POSE,
                    lambda msg: log(goal_pose_problem(sup(), msg), topics.GOAL_POSE))
    subscribe_input(node, PointStamped, topics.CLICKED_POINT,
                    lambda msg: log(clicked_point_problem(sup(), msg), topics.CLICKED_POINT))


def steer_altitude(node: Node, sup: Callable[[], AltitudeSupervisor]) -> None:
    """Subscribe ``goal_pose`` and ``clicked_point`` for altitude mode: a clicked point's z
    is the new setpoint; a goal pose, which carries no altitude, is refused."""
    logger = node.get_logger()

    def on_point(msg: PointStamped) -> None:
        problem = frame_problem(msg.header.frame_id)
        if problem is None:
            problem = sup().set_setpoint(msg.point.z)
        if problem is None:
            logger.info(f"new setpoint {sup().setpoint_m:g} m from {topics.CLICKED_POINT} "
                        "(altitude mode: z alone)")
        else:
            logger.warning(f"refused {topics.CLICKED_POINT}: {problem}; keeping {sup().setpoint_m:g} m")

    def on_pose(_msg: PoseStamped) -> None:
        logger.warning(f"refused {topics.GOAL_POSE}: altitude mode holds z alone and a goal pose "
                       f"carries none (use {topics.CLICKED_POINT} or {topics.ALTITUDE_SETPOINT}); "
                       f"keeping {sup().setpoint_m:g} m")

    subscribe_input(node, PointStamped, topics.CLICKED_POINT, on_point)
    subscribe_input(node, PoseStamped, topics.GOAL_POSE, on_pose)
