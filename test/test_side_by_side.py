"""Runs side by side on one machine: never on each other's messages.

A mission (``hover_bringup``) looks at the graph before it starts its nodes:
with ``ROS_DOMAIN_ID`` unset it takes a free domain when domain 0 is in use;
with ``ROS_DOMAIN_ID`` set it refuses a busy domain in one line. The nodes
themselves notice a second publisher of what they read. The "other run" of
each test lives in the test's own reserved domain; the cases with
``ROS_DOMAIN_ID`` unset share domain 0 on purpose, as two users' runs would.
"""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter

from hover_msgs.msg import ControllerState
from quad_sim.ros import topics

pytestmark = pytest.mark.dds

COMMON = ["--scenario", "step_1m", "--duration", "2", "--quiet"]


def _altitude(path: Path) -> np.ndarray:
    with open(path) as f:
        return np.array([float(r["altitude_m"]) for r in csv.DictReader(f)])


def _headless(ros, tmp_path: Path) -> np.ndarray:
    out = subprocess.run(["hover_bringup", *COMMON, "--headless", "--out", str(tmp_path / "hl")],
                         env=ros.env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    return _altitude(tmp_path / "hl" / "altitude-fuzzy_pd.csv")


def _no_domain_env(ros) -> dict[str, str]:
    """The test's environment with ROS_DOMAIN_ID unset: the bringup picks (domain 0 first)."""
    return {k: v for k, v in ros.env.items() if k != "ROS_DOMAIN_ID"}


def test_two_missions_started_together_each_fly_their_own(ros, tmp_path):
    """Two bringups at the same moment with ROS_DOMAIN_ID unset, one of them with
    --vehicles 2: each flies its own vehicles, sample for sample the headless run."""
    alone = _headless(ros, tmp_path)
    env = _no_domain_env(ros)
    runs = {
        "a": subprocess.Popen(["hover_bringup", *COMMON, "--lockstep", "--out", str(tmp_path / "a")],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True),
        "b": subprocess.Popen(["hover_bringup", *COMMON, "--lockstep", "--vehicles", "2",
                               "--out", str(tmp_path / "b")],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True),
    }
    outputs = {name: p.communicate(timeout=240)[0] for name, p in runs.items()}
    for name, p in runs.items():
        assert p.returncode == 0, outputs[name][-3000:]
    moved = [name for name, text in outputs.items() if "flying in ROS_DOMAIN_ID=" in text]
    assert moved, "at most one run may keep domain 0"
    for name in moved:
        line = next(ln for ln in outputs[name].splitlines() if "flying in ROS_DOMAIN_ID=" in ln)
        assert "domain 0 is in use (" in line and "ros2 topic echo /altitude" in line
    np.testing.assert_array_equal(_altitude(tmp_path / "a" / "altitude-fuzzy_pd.csv"), alone)
    for ns in ("quad1", "quad2"):
        np.testing.assert_array_equal(_altitude(tmp_path / "b" / f"altitude-fuzzy_pd-{ns}.csv"), alone)


def test_a_busy_domain_that_was_asked_for_is_refused_in_one_line(ros, tmp_path, hover_yaml):
    """Hand-started nodes in ROS_DOMAIN_ID=D: a mission asked to fly in D refuses
    (exit 4, one line naming what it found and how to run beside it) and starts
    nothing; with --namespace it flies beside them, equal to the headless run."""
    alone = _headless(ros, tmp_path)
    sim = ros.start("sim_node", params_file=hover_yaml)
    ros.spin_until(lambda: ros.node.count_publishers(topics.ALTITUDE) >= 1, 15.0, "the hand-started sim")
    out = subprocess.run(["hover_bringup", *COMMON, "--lockstep", "--out", str(tmp_path / "x")],
                         env=ros.env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 4, out.stdout + out.stderr
    (line,) = out.stderr.strip().splitlines()
    assert line.startswith(f"[hover_bringup] error: ROS_DOMAIN_ID={ros.domain_id} is in use: ")
    # the name the hand-started sim holds on this host, found before anything starts
    assert "is in use: node /sim_node. " in line
    assert "--namespace" in line and "Traceback" not in out.stdout + out.stderr
    assert "flying" not in out.stdout  # the mission never flew

    beside = subprocess.run(["hover_bringup", *COMMON, "--lockstep", "--namespace", "quad7",
                             "--out", str(tmp_path / "ns")],
                            env=ros.env, capture_output=True, text=True, timeout=240)
    assert beside.returncode == 0, beside.stdout[-3000:] + beside.stderr[-3000:]
    np.testing.assert_array_equal(_altitude(tmp_path / "ns" / "altitude-fuzzy_pd.csv"), alone)
    assert sim.alive()


def _set(ros, node: str, name: str, value, kind) -> None:
    client = ros.node.create_client(SetParameters, f"/{node}/set_parameters")
    ros.spin_until(client.service_is_ready, 10.0, f"{node}'s parameter service")
    fut = client.call_async(SetParameters.Request(
        parameters=[Parameter(name, kind, value).to_parameter_msg()]))
    ros.spin_until(fut.done, 10.0, "the set_parameters reply")
    assert fut.result().results[0].successful, fut.result().results[0].reason


def test_controller_hearing_two_altitude_publishers_fails_safe_and_names_them(ros, hover_yaml):
    """A second sim in the controller's domain: a warning naming both and the failsafe
    (two vehicles' samples interleaved are no altitude); accept_multiple_altitude_publishers
    flies on them; control again once one is left."""
    states: list[ControllerState] = []
    ros.node.create_subscription(ControllerState, topics.CONTROLLER_STATE, states.append,
                                 topics.STREAM_QOS)
    ros.start("sim_node", params_file=hover_yaml)
    ctrl = ros.start("controller_node", params_file=hover_yaml)
    ros.spin_until(lambda: states and states[-1].mode == "control", 20.0, "the controller in control")
    other = ros.start("sim_node", "-r", "__node:=other_sim", params_file=hover_yaml, name="other_sim")
    ros.spin_until(lambda: "failsafe until one is left" in ctrl.output(), 15.0, "the warning")
    ros.spin_until(lambda: states[-1].mode == "failsafe", 5.0, "the failsafe")
    line = next(ln for ln in ctrl.output().splitlines() if "failsafe until one is left" in ln)
    assert "WARN" in line and "altitude from 2 publishers (/other_sim, /sim_node)" in line

    _set(ros, "controller_node", "accept_multiple_altitude_publishers", True, Parameter.Type.BOOL)
    ros.spin_until(lambda: "flown on as redundant sources" in ctrl.output(), 5.0, "the redundancy note")
    ros.spin_until(lambda: states[-1].mode == "control", 5.0, "control on both sources")
    _set(ros, "controller_node", "accept_multiple_altitude_publishers", False, Parameter.Type.BOOL)
    ros.spin_until(lambda: states[-1].mode == "failsafe", 5.0, "the failsafe again")

    other.stop()
    ros.spin_until(lambda: "control resumes with the next sample" in ctrl.output(), 15.0,
                   "the second publisher gone")
    ros.spin_until(lambda: states[-1].mode == "control", 5.0, "control with one publisher")
    assert ctrl.alive()


def test_sim_commanded_by_two_controllers_names_them(ros, hover_yaml):
    sim = ros.start("sim_node", params_file=hover_yaml)
    ros.start("controller_node", params_file=hover_yaml)
    ros.start("controller_node", "-r", "__node:=controller_b", params_file=hover_yaml,
              name="controller_b")
    ros.spin_until(lambda: "motor_speeds from 2 publishers" in sim.output(), 20.0, "the sim's warning")
    line = next(ln for ln in sim.output().splitlines() if "motor_speeds from 2 publishers" in ln)
    assert "WARN" in line and "/controller_b" in line and "/controller_node" in line
    assert sim.alive()
