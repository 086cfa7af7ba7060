"""RViz2 for a stock install: config/hover.rviz and ``hover_bringup --rviz``.

The .rviz file is read as YAML (RViz2 writes and reads it as such) and must name
the suite's topics as quad_sim.ros.topics defines them. The bringup starts
``rviz2 -d config/hover.rviz`` where rviz2 is on PATH (here a stand-in that
writes down its arguments) and says in one line where it is not (the wheel
set-up), flying on either way.
"""

from __future__ import annotations

import os
import stat
import subprocess
from pathlib import Path

import pytest
import yaml

from fuzzy_hover_control.mission.rviz import NOT_INSTALLED, RVIZ_CONFIG, rviz_command
from quad_sim.ros import topics

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "config"


def _rviz() -> dict:
    return yaml.safe_load((CONFIG / RVIZ_CONFIG).read_text())


def _topic_names() -> set[str]:
    """Every topic name topics.py defines, absolute as RViz2 (in the root namespace) sees them."""
    return {"/" + v.lstrip("/") for k, v in vars(topics).items()
            if k.isupper() and isinstance(v, str) and k not in ("WORLD_FRAME", "BODY_FRAME")}


def _topic_values(tree) -> list[str]:
    """The Value of every Topic (and Description Topic) entry in the file."""
    found: list[str] = []
    if isinstance(tree, dict):
        for key, value in tree.items():
            if key in ("Topic", "Description Topic") and isinstance(value, dict):
                found.append(value["Value"])
            else:
                found += _topic_values(value)
    elif isinstance(tree, list):
        for item in tree:
            found += _topic_values(item)
    return found


def test_the_rviz_file_parses_and_names_existing_topics():
    vm = _rviz()["Visualization Manager"]
    assert vm["Global Options"]["Fixed Frame"] == topics.WORLD_FRAME
    displays = {d["Class"].split("/")[-1]: d for d in vm["Displays"]}
    assert {"RobotModel", "TF", "Path", "MarkerArray", "Odometry"} <= set(displays)
    robot = displays["RobotModel"]
    assert robot["Description Source"] == "Topic"
    assert robot["Description Topic"]["Value"] == "/" + topics.ROBOT_DESCRIPTION
    assert robot["Description Topic"]["Durability Policy"] == "Transient Local"  # it is latched
    assert displays["Path"]["Topic"]["Value"] == "/" + topics.PATH
    assert displays["MarkerArray"]["Topic"]["Value"] == "/" + topics.MARKERS
    assert displays["Odometry"]["Topic"]["Value"] == "/" + topics.ODOM
    tools = {t["Class"].split("/")[-1]: t for t in vm["Tools"]}
    assert tools["SetGoal"]["Topic"]["Value"] == "/" + topics.GOAL_POSE
    assert tools["PublishPoint"]["Topic"]["Value"] == "/" + topics.CLICKED_POINT
    for t in (tools["SetGoal"], tools["PublishPoint"]):   # what the controller's plain reader takes
        assert (t["Topic"]["Reliability Policy"], t["Topic"]["Durability Policy"]) == ("Reliable", "Volatile")
    values = _topic_values(vm)
    assert values and set(values) <= _topic_names(), set(values) - _topic_names()


def test_rviz_command_where_rviz2_is_and_is_not():
    assert rviz_command(CONFIG, which=lambda name: f"/opt/ros/jazzy/bin/{name}") == [
        "/opt/ros/jazzy/bin/rviz2", "-d", str(CONFIG / "hover.rviz")]
    assert rviz_command(CONFIG, which=lambda name: None) is None
    assert "\n" not in NOT_INSTALLED and "rviz2 is not installed" in NOT_INSTALLED


def _fly(ros, tmp_path: Path, path: str) -> subprocess.CompletedProcess:
    env = {**ros.env, "PATH": path}
    return subprocess.run(["hover_bringup", "--scenario", "step_1m", "--duration", "0.5", "--lockstep",
                           "--quiet", "--rviz", "--out", str(tmp_path / "out")],
                          env=env, capture_output=True, text=True, timeout=180)


@pytest.mark.dds
def test_bringup_rviz_where_rviz2_is_not_says_one_line_and_flies(ros, tmp_path):
    path = os.pathsep.join(p for p in ros.env["PATH"].split(os.pathsep)
                           if not (Path(p) / "rviz2").exists())
    out = _fly(ros, tmp_path, path)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert out.stdout.count(f"[hover_bringup] {NOT_INSTALLED}\n") == 1, out.stdout[-3000:]
    assert [line for line in out.stdout.splitlines() if "rviz" in line.replace(str(tmp_path), "")] == [
        f"[hover_bringup] {NOT_INSTALLED}"]


@pytest.mark.dds
def test_bringup_rviz_starts_rviz2_with_the_config(ros, tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    seen = tmp_path / "rviz2-args"
    fake = bin_dir / "rviz2"   # stands in for a stock install's: writes down how it was started
    fake.write_text(f"#!/bin/sh\necho \"$@\" > {seen}\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    out = _fly(ros, tmp_path, f"{bin_dir}{os.pathsep}{ros.env['PATH']}")
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert NOT_INSTALLED not in out.stdout
    assert seen.read_text().split() == ["-d", str(CONFIG / "hover.rviz")]
