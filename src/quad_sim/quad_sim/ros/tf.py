"""The messages of /tf, /tf_static and robot_description (the ROS side of quad_sim.vehicle_frames).

* :func:`make_body_tf`: the TFMessage of world -> base_link, made once; its
  header is the pose's own object, so the transform carries the pose's stamp
  with no copy, and :func:`fill_body_tf` sets its seven numbers per sample.
* :func:`static_tf`: base_link -> rotor_1..4 in one TFMessage (a latched
  writer keeps one message: every fixed frame of the vehicle in it).
* :func:`robot_description`: the URDF in a std_msgs/String.
"""

from __future__ import annotations

from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from std_msgs.msg import Header, String
from tf2_msgs.msg import TFMessage

from quad_sim.vehicle_frames import RotorFrame


def make_body_tf(header: Header, child_frame_id: str) -> tuple[TFMessage, TransformStamped]:
    """A TFMessage with one transform, header -> ``child_frame_id``, and that transform.

    ``header`` is shared, not copied (the pose's: its frame ``world`` and, sample by
    sample, its stamp); the rotation starts as the identity.
    """
    transform = TransformStamped()
    transform.header = header
    transform.child_frame_id = child_frame_id
    transform.transform.rotation.w = 1.0
    msg = TFMessage()
    msg.transforms = [transform]
    return msg, transform


def fill_body_tf(transform: TransformStamped, position_m: Sequence[float],
                 orientation_xyzw: Sequence[float]) -> None:
    """Set the translation [m] and the rotation (x, y, z, w) of ``transform``."""
    t, r = transform.transform.translation, transform.transform.rotation
    t.x, t.y, t.z = position_m
    r.x, r.y, r.z, r.w = orientation_xyzw


def static_tf(stamp: Time, parent_frame_id: str, frame_prefix: str,
              rotors: Sequence[RotorFrame]) -> TFMessage:
    """``parent_frame_id`` -> each rotor frame (named with ``frame_prefix``), unrotated."""
    msg = TFMessage()
    transforms = []
    for rotor in rotors:
        ts = TransformStamped()
        ts.header.stamp = stamp
        ts.header.frame_id = parent_frame_id
        ts.child_frame_id = frame_prefix + rotor.name
        t = ts.transform.translation
        t.x, t.y, t.z = (float(v) for v in rotor.position_flu_m)
        ts.transform.rotation.w = 1.0
        transforms.append(ts)
    msg.transforms = transforms
    return msg


def robot_description(urdf: str) -> String:
    return String(data=urdf)
