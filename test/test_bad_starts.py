"""Every bad start is one line, no traceback, a non-zero exit status, and starts nothing."""

from __future__ import annotations

import os
import re
import resource
import signal
import subprocess
import time
from pathlib import Path

import pytest

from quad_sim.ros import topics

pytestmark = pytest.mark.dds

NODES = ("sim_node", "controller_node", "disturbance_node")


def _one_line(out: subprocess.CompletedProcess) -> str:
    """The single line a refused start prints (stdout and stderr together)."""
    text = (out.stdout + out.stderr).strip()
    assert "Traceback" not in text, text
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 1, text
    return lines[0]


def _bringup(ros, *args: str, env=None, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run(["hover_bringup", *args], env=env or ros.env, capture_output=True,
                          text=True, timeout=timeout_s)


@pytest.mark.parametrize("where", ["a file", "under /proc"])
def test_output_folder_that_cannot_be_created(ros, tmp_path, where):
    target = tmp_path / "plain-file" if where == "a file" else Path("/proc/hover-out")
    if where == "a file":
        target.write_text("not a folder")
    out = _bringup(ros, "--headless", "--duration", "1", "--out", str(target))
    assert out.returncode == 2
    line = _one_line(out)
    if where == "a file":  # refused by the argument's own check, before anything is read
        assert line == (f"hover_bringup: error: argument --out: invalid value: '{target}' (a folder "
                        f"that is writable or can be made: {target} is not a folder)")
    else:  # a place that looks writable until a folder is made there
        assert line.startswith(f"[hover_bringup] error: output folder {target} cannot be written: ")


@pytest.mark.parametrize("problem", ["missing", "a folder"])
def test_params_file_missing_or_unreadable(ros, tmp_path, problem):
    path = tmp_path / "nope.yaml"
    if problem == "a folder":
        path.mkdir()
    out = _bringup(ros, "--headless", "--duration", "1", "--params-file", str(path),
                   "--out", str(tmp_path / "o"))
    assert out.returncode == 2
    assert str(path) in _one_line(out)


def test_unknown_scenario_is_named_with_the_known_ones(ros, tmp_path):
    out = _bringup(ros, "--headless", "--scenario", "no_such_scenario", "--out", str(tmp_path / "o"))
    assert out.returncode == 2
    line = _one_line(out)
    assert "scenario 'no_such_scenario' not found" in line and "hover_8m_gust" in line


def test_scenario_with_a_wrong_field(ros, tmp_path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text("mission:\n  description: a typo\n  duration_s: 5.0\n"
                        "  initial_position_m: [0.0, 0.0, 0.0]\n  setpont_m: 3.0\n  gust: null\n")
    out = _bringup(ros, "--headless", "--scenario", str(scenario), "--out", str(tmp_path / "o"))
    assert out.returncode == 2
    assert "setpont_m" in _one_line(out)


def test_a_list_rcl_cannot_read_is_named_alike_by_the_node_and_the_bringup(ros, tmp_path):
    """rotor_thrust_scale: [1, 1, 1, 0.9] (integers and floats): rcl's own parser
    refuses it in two lines that name no parameter; the node and the bringup
    check the file first and say which parameter, in the same words."""
    text = (Path(__file__).resolve().parents[1] / "config" / "hover.yaml").read_text()
    assert "    rotor_thrust_scale: [1.0, 1.0, 1.0, 1.0]" in text
    path = tmp_path / "mixed.yaml"
    path.write_text(text.replace("    rotor_thrust_scale: [1.0, 1.0, 1.0, 1.0]",
                                 "    rotor_thrust_scale: [1, 1, 1, 0.9]"))
    node = subprocess.run(["sim_node", "--ros-args", "--params-file", str(path)], env=ros.env,
                          capture_output=True, text=True, timeout=30)
    assert node.returncode == 2
    line = _one_line(node)
    assert line == (f"[sim_node] configuration error: params file {path}: parameter "
                    "'rotor_thrust_scale' (section '/**/sim_node') mixes integers and floats in "
                    "one list ([1, 1, 1, 0.9]): a ROS list parameter holds items of one type; "
                    "write every number with a decimal point (1.0, not 1)")
    out = _bringup(ros, "--headless", "--duration", "1", "--params-file", str(path),
                   "--out", str(tmp_path / "o"))
    assert out.returncode == 2
    assert _one_line(out) == "[hover_bringup] error: " + line.split("configuration error: ", 1)[1]
    assert not (tmp_path / "o").exists()       # refused before anything, the output folder too


@pytest.mark.parametrize("text, words", [
    ("/**/sim_node:\n  rate_hz: 250.0\n",          # ros__parameters forgotten
     "'rate_hz' is outside 'ros__parameters'"),
    ("/**/sim_node:\n  ros__parameters:\n", "'ros__parameters' is not a map of parameters"),
    ("- rate_hz\n", "expected a map of node sections"),
    # a nested namespace, which rcl reads as /**/sim_node: the bringup's check reads it too
    ("/**:\n  sim_node:\n    ros__parameters:\n      rate_hz: -5.0\n",
     "parameter 'rate_hz' = -5.0 is outside its range [10, 5000] Hz"),
    # an empty value: rcl refuses the file ("No value at line 3")
    ("/**/sim_node:\n  ros__parameters:\n    rate_hz:\n",
     "parameter 'rate_hz' (section '/**/sim_node') has no value"),
    # an alias: rcl refuses the file ("Will not support aliasing"), PyYAML reads it
    ("/**/sim_node:\n  ros__parameters:\n    rate_hz: &r 250.0\n    stats_period_s: *r\n",
     "an alias (*r), which rcl's parser refuses (line 4, column 21)"),
    # rcl reads 1_000 as a string (YAML 1.1 as 1000: the bringup's check passed it before)
    ("/**/sim_node:\n  ros__parameters:\n    rate_hz: 1_000\n",
     "parameter 'rate_hz': expected a number [Hz], got '1_000'"),
    # an empty list: rcl sets the parameter without a value (NOT_SET), which only a list
    # whose default is [] takes (the breakpoints); the node and the check refuse it alike
    ("/**/sim_node:\n  ros__parameters:\n    rotor_thrust_scale: []\n",
     "parameter 'rotor_thrust_scale': [] is no value to rcl (an empty list in a params file "
     "reads as unset); give its list of values, or leave 'rotor_thrust_scale' out for its "
     "default [1.0, 1.0, 1.0, 1.0]"),
    ("/**/sim_node:\n  ros__parameters:\n    rate_hz: []\n",
     "parameter 'rate_hz': [] is no value to rcl (an empty list in a params file reads as "
     "unset); give a value, or leave 'rate_hz' out for its default 500.0"),
])
def test_a_params_file_shape_rcl_refuses_is_one_line_alike_from_the_node_and_the_bringup(
        ros, tmp_path, text, words):
    path = tmp_path / "shape.yaml"
    path.write_text(text)
    node = subprocess.run(["sim_node", "--ros-args", "--params-file", str(path)], env=ros.env,
                          capture_output=True, text=True, timeout=30)
    assert node.returncode == 2
    line = _one_line(node)
    assert line.startswith("[sim_node] configuration error: ") and words in line
    out = _bringup(ros, "--headless", "--duration", "1", "--params-file", str(path),
                   "--out", str(tmp_path / "o"))
    assert out.returncode == 2
    said = _one_line(out)
    assert said.split("error: ", 1)[1] == line.split("configuration error: ", 1)[1]


def test_a_number_in_e_notation_is_read_alike_by_the_node_and_the_bringup(ros, tmp_path):
    """torque_coeff_n_m_s2: 1e-7 (no decimal point): rcl reads a float and the node
    runs with it; the bringup's check reads the same float (YAML 1.1 would make a
    string of it, and the check refused what the node ran with)."""
    from fuzzy_hover_control.mission.params_file import node_config, vehicle_params
    text = (Path(__file__).resolve().parents[1] / "config" / "hover.yaml").read_text()
    path = tmp_path / "e.yaml"
    path.write_text(re.sub(r"(?m)^(    torque_coeff_n_m_s2:) \S+", r"\1 1e-7", text))
    assert "torque_coeff_n_m_s2: 1e-7\n" in path.read_text()
    assert vehicle_params(path).torque_coeff_n_m_s2 == 1e-7
    node_config([path], "sim_node")                            # the bringup's check passes
    proc = ros.start("sim_node", params_file=path)
    try:
        ros.spin_until(lambda: "realtime at 500 Hz" in proc.output() or not proc.alive(), 20.0,
                       "the sim's start line")
        assert proc.alive() and "configuration error" not in proc.output(), proc.output()
    finally:
        proc.stop()


SECURITY = {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Permissive"}


@pytest.mark.parametrize("exe", [*NODES, "hover_record", "hover_bringup"])
def test_dds_security_asked_for_on_the_wheels_is_refused(ros, tmp_path, exe, hover_yaml):
    """The wheels' Fast DDS has no DDS Security: asked for, every executable refuses
    in one line (status 2) instead of running unsecured, as Permissive would."""
    env = {**ros.env, **SECURITY}
    if exe == "hover_bringup":
        cmd = ["hover_bringup", "--duration", "1", "--out", str(tmp_path / "o")]
    elif exe == "hover_record":
        cmd = ["hover_record", str(tmp_path / "r.mcap")]
    else:
        cmd = [exe, "--ros-args", "--params-file", str(hover_yaml)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2, out.stdout + out.stderr
    line = _one_line(out)
    assert "ROS_SECURITY_ENABLE=true" in line and "built without DDS Security" in line
    assert "stock ROS 2 Jazzy install has DDS Security" in line
    assert ros.node.get_node_names() == [ros.node.get_name()]  # nothing joined the graph
    assert not (tmp_path / "r.mcap").exists()


def _children_of(out_dir: Path) -> list[int]:
    res = subprocess.run(["pgrep", "-f", str(out_dir)], capture_output=True, text=True)
    return [int(p) for p in res.stdout.split()]


# When the SIGINT comes: a fixed time after the start (while the bringup loads or looks at
# the graph), or a time after one of its lines (its children importing, starting, flying).
MOMENTS = [("start", 1.0), ("start", 1.6), ("output in", 0.0), ("output in", 0.4),
           ("output in", 1.2), ("flying", 0.0)]


@pytest.mark.parametrize("after,delay_s", MOMENTS)
def test_ctrl_c_at_any_moment_of_start_up(ros, tmp_path, after, delay_s):
    """SIGINT (a terminal's Ctrl-C) while the bringup loads, looks at the graph,
    starts its children or waits for them: one line, exit 130, nobody left.
    (The interpreter's own first few hundred ms, before any code of ours runs,
    are Python's: "start" moments begin after them.)"""
    out_dir = tmp_path / "run"
    proc = subprocess.Popen(["hover_bringup", "--duration", "30", "--out", str(out_dir)],
                            env=ros.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    seen = []
    if after != "start":
        for line in proc.stdout:
            seen.append(line)
            if after in line:
                break
    time.sleep(delay_s)  # the moment of the interrupt is the test's input, not a wait for a state
    os.killpg(proc.pid, signal.SIGINT)
    rest, _ = proc.communicate(timeout=30)
    text = "".join(seen) + rest
    assert proc.returncode == 130, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert "interrupted" in text.strip().splitlines()[-1]
    deadline = time.monotonic() + 5.0
    while _children_of(out_dir) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _children_of(out_dir) == []


def test_full_disk_while_recording_keeps_what_was_written(ros, tmp_path, hover_yaml):
    """The recorder's file stops growing (RLIMIT_FSIZE stands in for a full disk):
    one fatal line, status 1, and the file reads back up to where it stopped."""
    from fuzzy_hover_control.mission.recorder import read_messages

    ros.start("sim_node", params_file=hover_yaml)
    ros.spin_until(lambda: ros.node.count_publishers(topics.ALTITUDE) >= 1, 15.0, "the sim")
    limit = 250_000  # bytes: a chunk or two of the 500 Hz streams

    def small_disk() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    path = tmp_path / "full.mcap"
    out = subprocess.run(["hover_record", str(path)], env=ros.env, preexec_fn=small_disk,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 1, out.stdout + out.stderr
    text = out.stdout + out.stderr
    assert "Traceback" not in text
    fatal = [ln for ln in text.splitlines() if "FATAL" in ln]
    assert len(fatal) == 1 and f"cannot write {path}: File too large" in fatal[0], text
    assert "the file keeps what was written before" in fatal[0]
    assert 0 < path.stat().st_size <= limit
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for t, m in read_messages(path) if t == "/altitude"]
    assert len(stamps) > 100 and stamps == sorted(stamps)
    steps = sorted(set(stamps))
    assert steps == list(range(steps[0], steps[-1] + 1, 2_000_000))  # no gap in what was kept
