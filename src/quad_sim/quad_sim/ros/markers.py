"""The messages of ``markers`` and ``path`` (the ROS side of :mod:`quad_sim.scene`).

* :func:`marker_array`: visualization_msgs/MarkerArray of one drawing, every
  marker in frame ``world``, namespaced ``<vehicle prefix><shape name>`` (id 0),
  so a new drawing replaces the last and two vehicles never share a marker;
* :func:`path_message`: nav_msgs/Path of the trail, each pose stamped with its
  own sample's sim time, the identity orientation.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
from visualization_msgs.msg import Marker, MarkerArray

from quad_sim.ros.convert import ns_to_stamp
from quad_sim.scene import Shape, Vec3
from quad_sim.vehicle_frames import WORLD_FRAME

KINDS = {"sphere": Marker.SPHERE, "arrow": Marker.ARROW, "cylinder": Marker.CYLINDER,
         "text": Marker.TEXT_VIEW_FACING}


def marker(shape: Shape, stamp: Time, prefix: str = "") -> Marker:
    m = Marker()
    m.header.stamp = stamp
    m.header.frame_id = WORLD_FRAME
    m.ns = prefix + shape.name
    m.id = 0
    m.type = KINDS[shape.kind]
    m.action = Marker.ADD
    if shape.kind == "arrow":
        m.points = [Point(x=p[0], y=p[1], z=p[2]) for p in shape.points]
        m.pose.orientation.w = 1.0
    else:
        p = m.pose.position
        p.x, p.y, p.z = shape.position_m
        m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = shape.scale_m
    c = m.color
    c.r, c.g, c.b, c.a = shape.rgba
    m.text = shape.text
    m.frame_locked = False
    return m


def marker_array(shapes: Iterable[Shape], stamp: Time, prefix: str = "") -> MarkerArray:
    return MarkerArray(markers=[marker(s, stamp, prefix) for s in shapes])


def path_message(points: Sequence[tuple[int, Vec3]], stamp: Time) -> Path:
    """The trail ((stamp [ns], position [m]) oldest first) as a Path stamped ``stamp``."""
    msg = Path()
    msg.header.stamp = stamp
    msg.header.frame_id = WORLD_FRAME
    poses = []
    for t_ns, (x, y, z) in points:
        ps = PoseStamped()
        ps.header.stamp = ns_to_stamp(t_ns)
        ps.header.frame_id = WORLD_FRAME
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        ps.pose.orientation.w = 1.0
        poses.append(ps)
    msg.poses = poses
    return msg
