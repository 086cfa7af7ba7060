"""Child processes of the bringup: start, prefix their output, watch, stop.

Plain ``subprocess``; no ROS. Each child runs in its own process group so a
stop reaches everything it started. Output lines are forwarded with a
``[name]`` prefix by one reader thread per child.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from typing import Callable, Optional, TextIO


_SINK_LOCK = threading.Lock()  # the children's reader threads and the bringup share a sink


def write_line(text: str, sink: Optional[TextIO] = None) -> None:
    """Write one whole line and flush: print() writes the text and the newline apart,
    so lines printed from several threads could run together."""
    out = sink if sink is not None else sys.stdout
    with _SINK_LOCK:
        out.write(text + "\n")
        out.flush()


class Child:
    """One running executable whose output is forwarded line by line."""

    def __init__(self, name: str, cmd: list[str], env: dict[str, str], *,
                 sink: Optional[TextIO] = None, echo: Callable[[str], bool] = lambda line: True,
                 may_finish: bool = False) -> None:
        self.name = name
        self.may_finish = may_finish  # a clean exit (status 0) is its job done, not a failure
        self.cmd = cmd
        self.proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True, text=True,
                                     bufsize=1)
        self.lines: list[str] = []
        self._sink = sink if sink is not None else sys.stdout
        self._echo = echo
        self._reader = threading.Thread(target=self._forward, name=f"log-{name}", daemon=True)
        self._reader.start()

    def _forward(self) -> None:
        assert self.proc.stdout is not None  # created with stdout=PIPE
        for line in self.proc.stdout:
            line = line.rstrip("\n")
            self.lines.append(line)
            if self._echo(line):
                write_line(f"[{self.name}] {line}", self._sink)

    @property
    def pid(self) -> int:
        return self.proc.pid

    def poll(self) -> Optional[int]:
        return self.proc.poll()

    def send(self, sig: int) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, sig)
            except ProcessLookupError:
                pass

    def join_output(self, timeout_s: float = 1.0) -> None:
        self._reader.join(timeout=timeout_s)


class ProcessGroup:
    """Several children that live and die together."""

    def __init__(self) -> None:
        self.children: list[Child] = []

    def start(self, name: str, cmd: list[str], env: dict[str, str], **kw) -> Child:
        child = Child(name, cmd, env, **kw)
        self.children.append(child)
        return child

    def first_exited(self) -> Optional[Child]:
        """The first child that stopped unexpectedly, or None.

        A child started with ``may_finish`` that exited with status 0 is done, not failed.
        """
        for c in self.children:
            status = c.poll()
            if status is not None and not (c.may_finish and status == 0):
                return c
        return None

    def stop(self, timeout_s: float = 1.5) -> dict[str, Optional[int]]:
        """SIGTERM to all, SIGKILL to those still running after ``timeout_s``.

        SIGTERM, not SIGINT: a node that is up stops cleanly on either (its
        stop handlers), and one still importing ends quietly instead of
        printing a KeyboardInterrupt traceback. Returns each child's exit
        status. Finishes within about ``timeout_s`` plus a few tenths of a second.
        """
        for c in self.children:
            c.send(signal.SIGTERM)
        deadline = time.monotonic() + timeout_s
        for c in self.children:
            remaining = max(0.0, deadline - time.monotonic())
            try:
                c.proc.wait(timeout=remaining)
            except subprocess.TimeoutExpired:
                c.send(signal.SIGKILL)
        for c in self.children:
            try:
                c.proc.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass
            c.join_output(0.5)
        return {c.name: c.proc.returncode for c in self.children}
