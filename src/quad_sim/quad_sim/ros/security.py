"""DDS Security asked for, on a middleware built without it: refuse, in one line.

rcl reads ``ROS_SECURITY_ENABLE`` and ``ROS_SECURITY_STRATEGY`` itself. On a
Fast DDS built without DDS Security (``HAVE_SECURITY 0``: the PyPI wheels'
build) a node then either dies in ``create_node`` with a traceback
(``Enforce``) or, with ``Permissive`` and no enclave, runs unsecured after one
warning. Neither is what a user who asked for security should get, so every
node and the bringup check first and refuse to start. A stock ROS 2 Jazzy
install (the Debian packages) has DDS Security.

No rclpy here: the answer comes from the environment and the Fast DDS
build configuration header of the ROS prefixes in ``AMENT_PREFIX_PATH``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Mapping, Optional

# RMW implementations whose Fast DDS build this check can read.
_FASTDDS_RMWS = ("rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")
_HAVE_SECURITY = re.compile(r"^#define\s+HAVE_SECURITY\s+(\d+)", re.MULTILINE)


def fastdds_has_security(environ: Mapping[str, str]) -> Optional[bool]:
    """Whether the Fast DDS of the ROS prefixes was built with DDS Security (None: unknown)."""
    for prefix in environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        header = Path(prefix) / "include" / "fastrtps" / "config.h"
        if prefix and header.is_file():
            found = _HAVE_SECURITY.search(header.read_text(errors="replace"))
            if found:
                return found.group(1) != "0"
    return None


def security_problem(environ: Mapping[str, str] = os.environ) -> Optional[str]:
    """Why this process must not start with the security settings of ``environ``, or None."""
    if environ.get("ROS_SECURITY_ENABLE", "").strip().lower() != "true":
        return None
    rmw = environ.get("RMW_IMPLEMENTATION", "") or "rmw_fastrtps_cpp"
    if rmw not in _FASTDDS_RMWS or fastdds_has_security(environ) is not False:
        return None  # a build with security (or one we cannot read): rcl applies the settings
    return ("ROS_SECURITY_ENABLE=true, but this ROS 2's Fast DDS is built without DDS Security "
            "(the PyPI wheels' build): refusing to run unsecured. A stock ROS 2 Jazzy install has "
            "DDS Security (see 'ros2 security'); unset ROS_SECURITY_ENABLE to run without it")
