"""hover_bringup end to end: real processes over DDS in the test's own domain."""

from __future__ import annotations

import csv
import os
import re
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


def _wait_for_sim_time(proc: subprocess.Popen, t_s: float, timeout_s: float) -> list[str]:
    """Read the bringup's lines until its progress line says sim time is past ``t_s``."""
    lines, deadline = [], time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        lines.append(proc.stdout.readline())
        m = re.search(r"t = +([0-9.]+) /", lines[-1])
        if m and float(m.group(1)) >= t_s:
            return lines
    pytest.fail(f"the flight did not pass t = {t_s:g} s within {timeout_s:g} s")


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


def test_a_stalled_recorder_holds_the_lockstep_sim_and_loses_no_sample(ros, tmp_path):
    """The recorder stopped (SIGSTOP) during a 6 s lockstep flight: the sim
    holds its next sample while the recorder is 1000 samples behind (its
    record_progress), instead of running on past the streams' depth (2000), so
    the recording and the trace from it still hold every sample, equal to the
    headless run's, and the sim says why it waited."""
    duration = 6.0
    ros_dir, hl_dir = tmp_path / "lockstep", tmp_path / "headless"
    common = ["--scenario", "position_step_x", "--controller", "fuzzy_position",
              "--duration", str(duration)]
    proc = _bringup(ros, *common, "--lockstep", "--record", "--out", str(ros_dir))
    try:
        _wait_for_line(proc, "flying", 120.0)
        _wait_for_sim_time(proc, 1.0, 120.0)
        res = subprocess.run(["pgrep", "-f", f"hover_record.*{ros_dir}"], capture_output=True,
                             text=True)
        (pid,) = [int(p) for p in res.stdout.split()]
        os.kill(pid, signal.SIGSTOP)
        try:   # stalled until the sim says it holds (at 1000 samples ahead, 1 s later), and
            # no longer: a hold of 3 s would be the controller's altitude_timeout_s (failsafe)
            held = _wait_for_line(proc, "for the recorder", 180.0)[-1]
        finally:
            os.kill(pid, signal.SIGCONT)
        rest, _ = proc.communicate(timeout=240.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest[-3000:]
    assert re.search(r"lockstep: t = [0-9.]+ s held [0-9.]+ s for the recorder \(1[0-9]{3} samples "
                     r"behind\)", held), held
    hl = subprocess.run(["hover_bringup", *common, "--quiet", "--headless", "--out", str(hl_dir)],
                        env=ros.env, capture_output=True, text=True, timeout=120)
    assert hl.returncode == 0, hl.stdout + hl.stderr
    a = _csv(ros_dir / "position-fuzzy_position.csv")
    b = _csv(hl_dir / "position-fuzzy_position.csv")
    assert len(a["t_s"]) == len(b["t_s"]) == int(round(duration / 0.002)) + 1
    for column in ("t_s", "x_m", "z_m", "w1_rad_s"):
        np.testing.assert_array_equal(a[column], b[column], err_msg=column)


def test_a_setpoint_published_mid_run_is_in_the_trace_and_measured_as_a_second_step(ros, tmp_path):
    """step_1m in lockstep; at t >= 2 s a plain publish (what `ros2 topic pub --once`
    sends) of 2 m on altitude_setpoint: the CSV's setpoint column is the controller's
    (controller_state) and changes once, 1 -> 2 m; the table has a row for that step
    with its rise and settling; no gust is reported."""
    from std_msgs.msg import Float64

    from quad_sim.ros import topics

    out_dir = tmp_path / "run"
    proc = _bringup(ros, "--scenario", "step_1m", "--duration", "8", "--lockstep",
                    "--out", str(out_dir))
    lines: list[str] = []
    try:
        lines = _wait_for_sim_time(proc, 2.0, 120.0)
        # made now: a publisher of the mission's topics before the start is refused (exit 4)
        pub = ros.node.create_publisher(Float64, f"/{topics.ALTITUDE_SETPOINT}", topics.PLAIN_QOS)
        ros.spin_until(lambda: pub.get_subscription_count() >= 1, 30.0, "the controller's reader")
        pub.publish(Float64(data=2.0))
        rest, _ = proc.communicate(timeout=240.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    lines.append(rest)
    assert proc.returncode == 0, rest[-3000:]
    assert "new setpoint 2 m" in rest, rest[-3000:]
    text = "".join(lines)
    trace = _csv(out_dir / "altitude-fuzzy_pd.csv")
    sp = trace["setpoint_m"]
    moved = np.flatnonzero(np.diff(sp)) + 1
    assert len(moved) == 1 and sp[0] == 1.0 and sp[-1] == 2.0, sp[moved[0] - 1: moved[0] + 1]
    t_c = trace["t_s"][moved[0]]
    assert 2.0 <= t_c < 8.0
    assert trace["altitude_m"][-1] > 1.5   # it flew to the new setpoint
    row = next(ln for ln in text.splitlines() if ln.startswith("  step at "))
    m = re.match(rf"\s+step at {t_c:.1f} s: 1 -> 2 m\s+([0-9.]+)\s+([0-9.-]+)\s+([0-9.]+)", row)
    assert m, row
    assert float(m.group(1)) > 0.0   # its rise time
    header = next(ln for ln in text.splitlines() if ln.startswith("run "))
    gust_at = header.index("gust peak [m]")
    fuzzy = next(ln for ln in text.splitlines() if ln.startswith("fuzzy_pd "))
    assert fuzzy[gust_at:gust_at + 13].strip() == "-", fuzzy


@pytest.mark.parametrize("mode", ["altitude", "position"])
def test_sigint_mid_flight_leaves_the_partial_csv_and_figure(ros, tmp_path, mode):
    """Ctrl-C at t >= 3 s of a 30 s flight (altitude mode in real time, position mode in
    lockstep, whose trace is the recording's: the recorder may be up to 1000 samples
    behind the sim, record_progress): exit 130, a CSV and a figure named -partial
    with the samples flown, and the last line says so."""
    out_dir = tmp_path / "run"
    args = (["--scenario", "step_1m"] if mode == "altitude" else
            ["--scenario", "position_step_x", "--controller", "fuzzy_position", "--lockstep"])
    proc = _bringup(ros, *args, "--duration", "30", "--plot", "--out", str(out_dir))
    try:
        _wait_for_sim_time(proc, 3.0, 120.0)
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, rest[-3000:]
    kind = "fuzzy_pd" if mode == "altitude" else "fuzzy_position"
    scenario = args[1]
    last = rest.strip().splitlines()[-1]
    m = re.fullmatch(rf"\[hover_bringup\] interrupted at t = ([0-9.]+) s of 30 s: partial CSV "
                     rf"and figure in {re.escape(str(out_dir))}; all nodes stopped", last)
    assert m, last
    trace = _csv(out_dir / f"{mode}-{kind}-partial.csv")
    assert trace["t_s"][0] == 0.0 and (3.0 if mode == "altitude" else 1.0) <= trace["t_s"][-1] < 30
    assert trace["t_s"][-1] == pytest.approx(float(m.group(1)), abs=0.06)   # the line: 0.1 s
    np.testing.assert_allclose(np.diff(trace["t_s"]), 0.002, atol=1e-9)   # no sample missing
    assert (out_dir / f"{scenario}-partial.png").stat().st_size > 10_000
    assert not (out_dir / f"{mode}-{kind}.csv").exists()   # no file claims a whole run
    assert _children_of(out_dir) == []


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
