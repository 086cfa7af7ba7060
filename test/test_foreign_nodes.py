"""A sim or a controller started by hand: a mission asked for its domain starts nothing.

Each of the suite's nodes holds its name on this host before its first log
line (quad_sim.ros.domains.hold_node_name), and ``hover_bringup`` asks for the
names of its nodes before it starts anything, however far discovery has got.
So the test waits for no more than the foreign node's first log line, then
runs ``hover_bringup`` with ``ROS_DOMAIN_ID`` set 20 times in a row: each is
refused with status 4, and no child process of it ever appears in the process
table, nor anything of a mission in the foreign node's log.

It takes one to four minutes: 40 ``hover_bringup`` processes, each about
1.5 s of CPU for its Python start-up and its checks, longer on two busy
cores; 20 runs a kind because the race it guards against was seen about once
in ten tries.
"""

from __future__ import annotations

import os
import re
import subprocess
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.dds, pytest.mark.slow]
RUNS = 20
FIRST_LINE = {"sim_node": "realtime at 500 Hz", "controller_node": "fuzzy_pd controller, setpoint"}
# What an idle hand-started node logs by itself: the sim its timing (it has no
# controller, so it does not hold t = 0); the controller nothing.
IDLE = {"sim_node": re.compile(r"\[sim_node\]: (real-time loop \d+ ms behind|timing: )"),
        "controller_node": re.compile(r"(?!)")}


def _children(pid: int) -> list[str]:
    """The command lines of the processes whose parent is ``pid``, from /proc."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(Path(f"/proc/{entry}/cmdline").read_text().replace("\0", " "))
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
    return found


def _refused_run(env: dict[str, str], out: Path) -> tuple[int, str, str, list[str]]:
    """One hover_bringup in the foreign node's domain: status, stdout, stderr and every
    child process seen while it ran (the table read every 20 ms)."""
    proc = subprocess.Popen(["hover_bringup", "--scenario", "step_1m", "--lockstep", "--out", str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen: list[str] = []
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        seen += _children(proc.pid)
        time.sleep(0.02)
    stdout, stderr = proc.communicate(timeout=30)
    return proc.returncode, stdout, stderr, seen


@pytest.mark.parametrize("foreign", ["sim_node", "controller_node"])
def test_a_hand_started_node_is_refused_every_time_before_anything_starts(ros, tmp_path, hover_yaml,
                                                                          foreign):
    node = ros.start(foreign, params_file=hover_yaml)
    ros.spin_until(lambda: FIRST_LINE[foreign] in node.output(), 60.0, f"{foreign}'s first line")
    env = dict(ros.env)  # ROS_DOMAIN_ID set: the user chose the foreign node's domain
    for run in range(RUNS):
        status, stdout, stderr, children = _refused_run(env, tmp_path / f"run{run}")
        assert status == 4, (run, stdout[-2000:], stderr[-2000:])
        assert stderr == (f"[hover_bringup] error: ROS_DOMAIN_ID={ros.domain_id} is in use: "
                          f"node /{foreign}. Run beside it with --namespace NS, another "
                          "ROS_DOMAIN_ID, or with ROS_DOMAIN_ID unset to let hover_bringup "
                          "take a free domain\n"), run
        assert children == [], (run, children)
        assert stdout == "", (run, stdout)  # no node's forwarded line, no "flying"
    assert node.alive()
    first, *later = node.output().splitlines()
    assert FIRST_LINE[foreign] in first
    assert [line for line in later if not IDLE[foreign].search(line)] == []
