"""A ROS_DOMAIN_ID of one's own, for tests and benchmarks on a shared machine.

Each id in 1..100 is held by binding a loopback port (``LOCK_PORT_BASE + id``)
for as long as it is in use, so concurrent test runs and benchmarks never
share a domain. Plain sockets; the lock ends with the process at the latest.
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
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            s.bind(("127.0.0.1", LOCK_PORT_BASE + domain))
            return domain, s
        except OSError:
            s.close()
    raise RuntimeError("no free ROS domain id in 1..100")


def domain_env(domain: int) -> dict[str, str]:
    """This process's environment for children in ``domain``, discovery on localhost."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    return env
