"""hover_bringup in position mode over DDS: lockstep equals headless, sample for sample.

The same scenario, controller and code flown twice: by the three nodes in
lockstep (the controller answering each stamp once its pose and its imu are
in) and by the headless loop (mission/position_flight.py). Each test in its
own ROS domain (the ``ros`` fixture), waits on the processes only.
"""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.dds

SCENARIOS = Path(__file__).resolve().parents[1] / "config" / "scenarios"


def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _early_wind_scenario(tmp_path: Path) -> Path:
    """position_hold_wind with its gust at 1 s and its turbulence from 2 s: everything the
    scenario has (horizontal gust, Dryden turbulence, the weak rotor) within 3 s."""
    data = yaml.safe_load((SCENARIOS / "position_hold_wind.yaml").read_text())
    m = data["mission"]
    m["gust"]["start_s"], m["gust"]["duration_s"] = 1.0, 1.0
    m["turbulence"]["start_s"] = 2.0
    m["duration_s"] = 3.0
    path = tmp_path / "position_hold_wind_early.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _early_step_scenario(tmp_path: Path) -> Path:
    """position_step_x with its 2 m step in x at 1 s."""
    data = yaml.safe_load((SCENARIOS / "position_step_x.yaml").read_text())
    data["mission"]["position_step"]["start_s"] = 1.0
    path = tmp_path / "position_step_x_early.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# (scenario, controller, --record): without --record the bringup records all the same (the
# position trace over DDS is the recording's, mission/position_ros.py)
CASES = {"position_hold_wind": ("position_hold_wind", "fuzzy_position", True),
         "early_wind": (_early_wind_scenario, "fuzzy_position", True),
         "early_wind_cascade_pid": (_early_wind_scenario, "cascade_pid", True),
         "early_step_unrecorded": (_early_step_scenario, "fuzzy_position", False)}


@pytest.mark.parametrize("which", sorted(CASES))
def test_position_lockstep_over_dds_equals_headless(ros, tmp_path, which):
    duration = 3.0
    scenario, kind, record = CASES[which]
    scenario = scenario if isinstance(scenario, str) else str(scenario(tmp_path))
    common = ["--scenario", scenario, "--controller", kind, "--duration", str(duration), "--quiet"]
    ros_dir, hl_dir = tmp_path / "lockstep", tmp_path / "headless"
    out = subprocess.run(["hover_bringup", *common, "--lockstep", *(["--record"] if record else []),
                          "--out", str(ros_dir)],
                         env=ros.env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    hl = subprocess.run(["hover_bringup", *common, "--headless", "--out", str(hl_dir)],
                        env=ros.env, capture_output=True, text=True, timeout=120)
    assert hl.returncode == 0, hl.stdout + hl.stderr

    a = _csv(ros_dir / f"position-{kind}.csv")
    b = _csv(hl_dir / f"position-{kind}.csv")
    steps = int(round(duration / 0.002)) + 1
    assert len(a["t_s"]) == len(b["t_s"]) == steps
    for column in ("t_s", "x_m", "y_m", "z_m", "w1_rad_s", "w2_rad_s", "w3_rad_s", "w4_rad_s",
                   "setpoint_x_m", "setpoint_y_m", "setpoint_z_m"):
        np.testing.assert_array_equal(a[column], b[column], err_msg=column)
    for column in ("roll_rad", "pitch_rad", "yaw_rad"):  # from the quaternion over DDS
        np.testing.assert_allclose(a[column], b[column], atol=2e-6, err_msg=column)
    rotors = np.stack([b[f"w{i}_rad_s"] for i in range(1, 5)], axis=1)
    assert (np.ptp(rotors, axis=1) > 0.0).any()  # four distinct speeds, not the altitude mode's
    assert b["z_m"][-1] > 1.0  # it flew
    if which.startswith("early_step"):
        assert b["setpoint_x_m"][0] == -1.0 and b["setpoint_x_m"][-1] == 1.0  # the step, in both
    if which.startswith("early_wind"):
        wind = np.stack([b[f"wind_{c}_m_s"] for c in "xyz"], axis=1)
        assert np.abs(wind[:, 0]).max() > 4.0  # the horizontal gust blew in the window
        np.testing.assert_allclose(np.stack([a[f"wind_{c}_m_s"] for c in "xyz"], axis=1), wind,
                                   atol=1e-3)


def test_several_vehicles_in_position_mode_each_fly_the_scenario_as_headless(ros, tmp_path):
    """--vehicles 2: vehicle 2 starts 2 m further along y and holds its setpoint shifted
    alike (the wind is the same everywhere), so each flies the scenario translated; its
    trace, shifted back, is the headless run's. A CSV per vehicle, a row each in the table."""
    duration = 2.0
    common = ["--scenario", str(_early_wind_scenario(tmp_path)), "--controller", "fuzzy_position",
              "--duration", str(duration), "--quiet"]
    out = subprocess.run(["hover_bringup", *common, "--lockstep", "--vehicles", "2",
                          "--out", str(tmp_path / "fleet")],
                         env=ros.env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    hl = subprocess.run(["hover_bringup", *common, "--headless", "--out", str(tmp_path / "hl")],
                        env=ros.env, capture_output=True, text=True, timeout=120)
    assert hl.returncode == 0, hl.stdout + hl.stderr
    b = _csv(tmp_path / "hl" / "position-fuzzy_position.csv")
    rows = [line for line in out.stdout.splitlines() if line.startswith("fuzzy_position ")]
    assert [r.split()[1] for r in rows] == ["quad1", "quad2"]
    assert rows[0].split()[2:] == rows[1].split()[2:]          # the same numbers
    for vehicle in ("quad1", "quad2"):
        a = _csv(tmp_path / "fleet" / f"position-fuzzy_position-{vehicle}.csv")
        assert len(a["t_s"]) == len(b["t_s"]) == int(round(duration / 0.002)) + 1
        for column in ("x_m", "y_m", "z_m", "w1_rad_s", "w4_rad_s", "setpoint_y_m", "wind_x_m_s"):
            # a translation by 2 m: the same to the last digit of the CSV (1e-6 m) here
            np.testing.assert_allclose(a[column], b[column], atol=2e-6, err_msg=f"{vehicle} {column}")
    assert sorted(p.name for p in (tmp_path / "fleet").glob("position-*.csv")) == [
        "position-fuzzy_position-quad1.csv", "position-fuzzy_position-quad2.csv"]


def test_a_position_setpoint_published_mid_run_is_in_the_trace_and_measured_apart(ros, tmp_path):
    """position_step_x cut to 8 s (before its step at 10 s), lockstep; at t >= 2 s a plain
    publish (what `ros2 topic pub --once` sends) of (-1, 1, 8) m on position_setpoint: the
    CSV's setpoint columns are the controller's (controller_state) and change once, at one
    sample, y 0 -> 1 m; the table has a row for that change with its settling."""
    import re
    import time

    from geometry_msgs.msg import PointStamped

    from quad_sim.ros import topics

    out_dir = tmp_path / "run"
    proc = subprocess.Popen(["hover_bringup", "--scenario", "position_step_x", "--controller",
                             "fuzzy_position", "--duration", "8", "--lockstep", "--out", str(out_dir)],
                            env=ros.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    lines: list[str] = []
    try:
        deadline = time.monotonic() + 180.0
        while time.monotonic() < deadline:  # the bringup's progress line past t = 2 s
            lines.append(proc.stdout.readline())
            m = re.search(r"t = +([0-9.]+) /", lines[-1])
            if (m and float(m.group(1)) >= 2.0) or not lines[-1]:
                break
        if not (m and float(m.group(1)) >= 2.0):
            pytest.fail("the flight did not pass t = 2 s:\n" + "".join(lines)[-3000:])
        # (made now: a publisher of the mission's topics before the start is refused)
        pub = ros.node.create_publisher(PointStamped, f"/{topics.POSITION_SETPOINT}", topics.PLAIN_QOS)
        ros.spin_until(lambda: pub.get_subscription_count() >= 1, 30.0, "the controller's reader")
        msg = PointStamped()
        msg.header.frame_id = topics.WORLD_FRAME
        msg.point.x, msg.point.y, msg.point.z = -1.0, 1.0, 8.0  # 1 m in y off the scenario's
        pub.publish(msg)
        rest, _ = proc.communicate(timeout=240.0)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest[-3000:]
    assert "new setpoint (-1, 1, 8) m" in rest, rest[-3000:]
    trace = _csv(out_dir / "position-fuzzy_position.csv")
    sp = np.stack([trace["setpoint_x_m"], trace["setpoint_y_m"], trace["setpoint_z_m"]], axis=1)
    moved = np.flatnonzero(np.any(np.diff(sp, axis=0) != 0.0, axis=1)) + 1
    assert len(moved) == 1, sp[moved]
    assert tuple(sp[0]) == (-1.0, 0.0, 8.0) and tuple(sp[-1]) == (-1.0, 1.0, 8.0)
    t_c = trace["t_s"][moved[0]]
    assert 2.0 <= t_c < 8.0
    assert trace["y_m"][-1] > 0.5   # it flew towards the new setpoint
    row = next(ln for ln in rest.splitlines() if ln.startswith("  step at "))
    assert row.startswith(f"  step at {t_c:.1f} s: (-1, 0, 8) -> (-1, 1, 8) m"), row
