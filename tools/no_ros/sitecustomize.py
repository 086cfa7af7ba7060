"""A Python without ROS: put this folder first on PYTHONPATH and rclpy, the
ROS interface packages (``*_msgs``, ``*_srvs``, ``rcl_interfaces``,
``builtin_interfaces``) and mcap's ROS 2 decoder cannot be imported, as on
a machine with no ROS installed. ``make test`` runs the ROS-free suites and
the command-line tools this way (see CONTRIBUTING.md, "Tests").
"""

import importlib.abc
import os
import sys

BLOCKED = ("rclpy", "rcl_interfaces", "builtin_interfaces", "rosidl_runtime_py", "mcap_ros2")


def blocked(name: str) -> bool:
    top = name.split(".")[0]
    return top in BLOCKED or top.endswith("_msgs") or top.endswith("_srvs")


class _NoRos(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        if blocked(fullname):
            raise ModuleNotFoundError(f"No module named '{fullname}' (ROS blocked by "
                                      "tools/no_ros/sitecustomize.py)", name=fullname)
        return None


sys.meta_path.insert(0, _NoRos())
os.environ["HOVER_NO_ROS"] = "1"
