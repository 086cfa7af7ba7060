"""SIGINT and SIGTERM as a stop request (plain ``signal``: importable without rclpy).

The node runner and the bringup use it: a signal only sets an event, and the
loop that spins (or waits) ends at its next turn, so clean-up runs with a
live context and no exception is thrown into the middle of a callback.
"""

from __future__ import annotations

import signal
import threading

__all__ = ["install_stop_handlers"]


def install_stop_handlers() -> threading.Event:
    """SIGINT and SIGTERM set the returned event (and do nothing else)."""
    stop = threading.Event()

    def request_stop(signum, frame) -> None:
        stop.set()

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    return stop
