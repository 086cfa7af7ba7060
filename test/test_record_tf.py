"""A recording made with hover_bringup --record holds what a 3D view needs.

/tf (world -> base_link at tf_rate_hz, from t = 0: the sim waits for the
recorder on it as on the streams), /tf_static (the rotor frames) and
robot_description (the URDF), so a recording opened in Foxglove or any MCAP
player shows the vehicle flying.
"""

from __future__ import annotations

import subprocess
import xml.etree.ElementTree as ET

import pytest

pytestmark = pytest.mark.dds


def test_a_lockstep_recording_holds_tf_tf_static_and_robot_description(ros, tmp_path):
    from fuzzy_hover_control.mission.recorder import read_messages

    out_dir = tmp_path / "run"
    run = subprocess.run(["hover_bringup", "--scenario", "step_1m", "--duration", "1", "--lockstep",
                          "--record", "--quiet", "--out", str(out_dir)],
                         env=ros.env, capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    messages = list(read_messages(out_dir / "run-fuzzy_pd.mcap",
                                  ["/tf", "/tf_static", "/robot_description", "/pose"]))
    tf = [m for topic, m in messages if topic == "/tf"]
    static = [m for topic, m in messages if topic == "/tf_static"]
    urdf = [m for topic, m in messages if topic == "/robot_description"]

    stamps = {t.header.stamp.sec * 10**9 + t.header.stamp.nanosec for m in tf for t in m.transforms}
    assert set(range(0, 1_000_000_001, 10_000_000)) <= stamps  # 100 Hz of sim time from t = 0
    frames = {(t.header.frame_id, t.child_frame_id) for m in tf for t in m.transforms}
    assert frames == {("world", "base_link")}
    poses = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m.pose.position
             for topic, m in messages if topic == "/pose"}
    for m in tf:
        t = m.transforms[0]
        p = poses[t.header.stamp.sec * 10**9 + t.header.stamp.nanosec]
        assert (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z) == (
            p.x, p.y, p.z)

    assert len(static) == 1
    assert sorted(t.child_frame_id for t in static[0].transforms) == [f"rotor_{i}" for i in range(1, 5)]
    assert len(urdf) == 1
    root = ET.fromstring(urdf[0].data)
    assert [link.get("name") for link in root.findall("link")] == [
        "base_link", "rotor_1", "rotor_2", "rotor_3", "rotor_4"]
