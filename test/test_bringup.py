"""hover_bringup end to end: real processes over DDS in the test's own domain."""

from __future__ import annotations

import csv
import signal
import subprocess
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.dds


def _bringup(ros, *args: str) -> subprocess.Popen:
    return subprocess.Popen(["hover_bringup", *args], env=ros.env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _children_of(out_dir: Path) -> list[int]:
    """PIDs of processes started with a parameter file from this run's folder."""
    res = subprocess.run(["pgrep", "-f", str(out_dir)], capture_output=True, text=True)
    return [int(p) for p in res.stdout.split()]


def _wait_for_line(proc: subprocess.Popen, text: str, timeout_s: float) -> list[str]:
    lines, deadline = [], time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    pytest.fail(f"no line with {text!r} within {timeout_s} s:\n{''.join(lines)[-3000:]}")


def test_lockstep_run_equals_headless_and_its_recording_is_complete(ros, tmp_path):
    """Same scenario, same code: the lockstep trace over DDS is the headless one,
    sample for sample, and the MCAP file holds every topic with every sample."""
    from fuzzy_hover_control.mission.recorder import VEHICLE_TOPICS, read_messages

    duration = 3.0
    ros_dir, hl_dir = tmp_path / "lockstep", tmp_path / "headless"
    common = ["--scenario", "step_1m", "--duration", str(duration), "--quiet"]
    out = subprocess.run(["hover_bringup", *common, "--lockstep", "--record", "--out", str(ros_dir)],
                         env=ros.env, capture_output=True, text=True, timeout=180)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    hl = subprocess.run(["hover_bringup", *common, "--headless", "--out", str(hl_dir)],
                        env=ros.env, capture_output=True, text=True, timeout=60)
    assert hl.returncode == 0, hl.stdout + hl.stderr

    a, b = _csv(ros_dir / "altitude-fuzzy_pd.csv"), _csv(hl_dir / "altitude-fuzzy_pd.csv")
    steps = int(round(duration / 0.002)) + 1
    assert len(a["t_s"]) == len(b["t_s"]) == steps
    np.testing.assert_array_equal(a["t_s"], b["t_s"])
    np.testing.assert_array_equal(a["altitude_m"], b["altitude_m"])
    np.testing.assert_array_equal(a["command_rad_s"], b["command_rad_s"])
    assert a["altitude_m"][-1] > 0.8  # it flew

    messages = list(read_messages(ros_dir / "run-fuzzy_pd.mcap"))
    topics = Counter(topic for topic, _ in messages)
    unsent = {"/altitude_setpoint", "/position_setpoint", "/imu"}  # imu: position mode only
    assert {f"/{name}" for name, _, _ in VEHICLE_TOPICS} - unsent <= set(topics)
    assert "/clock" in topics
    stamps = {t: set() for t in ("/altitude", "/pose", "/motor_speeds", "/controller_state")}
    for topic, msg in messages:
        if topic in stamps:
            stamps[topic].add(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    for topic, seen in stamps.items():
        # every step of the run is there (the sim may have run a few steps past the end)
        assert set(range(0, steps * 2_000_000, 2_000_000)) <= seen, topic


def test_sigint_stops_every_child_within_two_seconds(ros, tmp_path):
    """Every node is gone within 2 s of the Ctrl-C (the bringup sends SIGTERM and a
    SIGKILL 1.5 s later to any left); then the bringup exits with status 130."""
    out_dir = tmp_path / "run"
    proc = _bringup(ros, "--duration", "120", "--out", str(out_dir))
    try:
        _wait_for_line(proc, "flying", 60.0)
        nodes = [p for p in _children_of(out_dir) if p != proc.pid]   # its command names out_dir too
        assert len(nodes) >= 3, nodes  # sim, disturbance, controller
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        while (left := [p for p in _children_of(out_dir) if p != proc.pid]) \
                and time.monotonic() - t0 < 10.0:
            time.sleep(0.02)
        stopped = time.monotonic() - t0
        status = proc.wait(timeout=10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not left, left
    assert stopped < 2.0, f"nodes stopped {stopped:.2f} s after SIGINT"
    assert status == 130
    assert _children_of(out_dir) == []


def test_a_dead_child_stops_the_others_and_is_named(ros, tmp_path):
    out_dir = tmp_path / "run"
    proc = _bringup(ros, "--duration", "120", "--out", str(out_dir))
    try:
        _wait_for_line(proc, "flying", 60.0)
        res = subprocess.run(["pgrep", "-f", f"controller_node.*{out_dir}"], capture_output=True, text=True)
        (pid,) = [int(p) for p in res.stdout.split()]
        subprocess.run(["kill", "-9", str(pid)], check=True)
        rest, _ = proc.communicate(timeout=20.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3
    assert "controller_node exited" in rest
    assert _children_of(out_dir) == []
