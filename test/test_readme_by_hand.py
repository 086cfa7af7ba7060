"""README "Using the nodes by hand": its code block, run verbatim, does what it says.

Each line is typed into a shell of its own ("each in its own terminal") that
has done the block's first line, ``source env.sh``, in a ROS domain of this
test's own. The three ``ros2 run`` keep running; the rest are checked for
their output and for what they change in the nodes.

The workspace's ``ros2`` runs as ROS 2's own does without a warm daemon
(``ROS2_WHEEL_AS_ROS2CLI=1``: a topic's type looked up in 0.5 s of discovery, a
node within ``--timeout``), with both cores kept busy by two spinning
processes: the block must not depend on a lucky discovery.
"""

from __future__ import annotations

import os
import re
import signal
import sys
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from quad_sim.ros.domains import domain_env, reserve_domain

pytestmark = [pytest.mark.dds, pytest.mark.slow]
ROOT = Path(__file__).resolve().parent.parent


def readme_block() -> list[str]:
    """The commands of the section's first ``bash`` block, continuation lines joined."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Using the nodes by hand", 1)[1]
    block = section.split("```bash\n", 1)[1].split("```", 1)[0]
    commands = []
    for line in block.replace("\\\n", " ").splitlines():
        if line.strip():
            commands.append(line.strip())
    return commands


class Terminal:
    """One shell running one line of the block after ``source env.sh``."""

    def __init__(self, line: str, env: dict[str, str], log: Path) -> None:
        self.line = line
        self.log = log
        self._out = open(log, "wb")
        self.proc = subprocess.Popen(["bash", "-c", f"source env.sh\n{line}"], cwd=ROOT, env=env,
                                     stdout=self._out, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def output(self) -> str:
        self._out.flush()
        return self.log.read_text(errors="replace")

    def wait_for(self, text: str, timeout_s: float = 30) -> str:
        deadline = time.monotonic() + timeout_s
        while text not in self.output():
            if time.monotonic() > deadline or self.proc.poll() is not None:
                pytest.fail(f"{self.line!r} did not print {text!r}:\n{self.output()[-3000:]}")
            time.sleep(0.05)
        return self.output()

    def finish(self, timeout_s: float = 60) -> tuple[int, str]:
        return self.proc.wait(timeout_s), self.output()

    def stop(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)
        self._out.close()


def test_the_block_is_the_one_this_test_knows():
    assert readme_block() == [
        "source env.sh",
        "ros2 run quad_sim sim_node --ros-args --params-file config/hover.yaml",
        "ros2 run fuzzy_hover_control controller_node --ros-args --params-file config/hover.yaml",
        "ros2 run quad_sim disturbance_node --ros-args --params-file config/hover.yaml",
        "ros2 topic echo /altitude hover_msgs/msg/Altitude",
        'ros2 topic pub --once /altitude_setpoint std_msgs/msg/Float64 "{data: 3.0}"',
        'ros2 service call /trigger_gust hover_msgs/srv/TriggerGust "{speed_m_s: 6.5, duration_s: 2.0}"',
        "ros2 service call /trigger_default_gust std_srvs/srv/Trigger",
        "ros2 param set --timeout 10 /controller_node controller pid",
        "ros2 param describe --timeout 10 /controller_node target_altitude_m",
    ]


def readme_describe_output() -> str:
    """The README's ``text`` block after the by-hand block: what the describe line prints."""
    text = (ROOT / "README.md").read_text()
    after = text.split("ros2 param describe --timeout 10 /controller_node target_altitude_m\n```", 1)[1]
    return after.split("```text\n", 1)[1].split("```", 1)[0]


def _first_message(echoed: str) -> dict:
    """The first message of ``ros2 topic echo`` (lost-message notices skipped)."""
    for chunk in echoed.split("---\n"):
        if chunk.strip() and not chunk.startswith("A message was lost"):
            return yaml.safe_load(chunk)
    raise AssertionError(f"no message in {echoed!r}")


AS_ROS2CLI = {"ROS2_WHEEL_AS_ROS2CLI": "1"}


def test_as_ros2cli_an_untyped_echo_gives_up_after_the_short_window():
    """What the block must not rely on: without a type, echo has 0.5 s of discovery."""
    domain, lock = reserve_domain()
    try:
        start = time.monotonic()
        out = subprocess.run(["ros2", "topic", "echo", "/not_published"],
                             env={**domain_env(domain), **AS_ROS2CLI}, capture_output=True,
                             text=True, timeout=60)
        elapsed_s = time.monotonic() - start
    finally:
        lock.close()
    assert (out.returncode, out.stdout, out.stderr) == (
        1, "WARNING: topic [/not_published] does not appear to be published yet\n",
        "Could not determine the type for the passed topic\n")
    assert elapsed_s < 5.0  # the workspace's own wait for a topic is 5 s


def test_readme_by_hand_verbatim(tmp_path):
    domain, lock = reserve_domain()
    env = {**domain_env(domain), **AS_ROS2CLI}
    lines = readme_block()
    assert lines[0] == "source env.sh"
    terminals: list[Terminal] = []
    # both cores busy for the whole block, as on the machine where the untyped echo failed
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"], start_new_session=True)
               for _ in range(2)]

    def run(line: str) -> Terminal:
        terminal = Terminal(line, env, tmp_path / f"terminal-{len(terminals)}.log")
        terminals.append(terminal)
        return terminal

    try:
        sim, controller, disturbance = (run(line) for line in lines[1:4])
        sim.wait_for("realtime at 500 Hz")
        controller.wait_for("mode control")  # the sim's altitude reaches the controller
        disturbance.wait_for("ready: wind at 50.0 Hz")

        echo = run(lines[4])
        echoed = echo.wait_for("vertical_velocity_m_s: ")
        message = _first_message(echo.wait_for("---\n"))
        assert list(message) == ["header", "altitude_m", "vertical_velocity_m_s"]
        assert message["header"]["frame_id"] == "world"
        assert re.search(r"header:\n  stamp:\n    sec: \d+\n    nanosec: \d+\n", echoed)

        code, out = run(lines[5]).finish()  # the plain setpoint pub, default QoS
        assert code == 0 and out.endswith(
            "publisher: beginning loop\npublishing #1: std_msgs.msg.Float64(data=3.0)\n\n"), out
        controller.wait_for("new setpoint 3 m")

        code, out = run(lines[6]).finish()
        assert code == 0, out
        assert re.search(r"requester: making request: hover_msgs.srv.TriggerGust_Request\("
                         r"speed_m_s=6.5, duration_s=2.0, shape='', start_delay_s=0.0, "
                         r"direction_enu=array\(\[0\., 0\., 0\.\]\)\)\n\n"
                         r"response:\nhover_msgs.srv.TriggerGust_Response\(accepted=True, "
                         r"message='accepted: upward gust of 6.5 m/s \(constant\) from t=", out), out

        code, out = run(lines[7]).finish()
        assert code == 0 and "response:\nstd_srvs.srv.Trigger_Response(success=True, " \
                              "message='accepted: upward gust of 6.5 m/s (constant)" in out, out

        code, out = run(lines[8]).finish()
        assert (code, out) == (0, "Set parameter successful\n")
        controller.wait_for("pid controller")

        code, out = run(lines[9]).finish()
        assert (code, out) == (0, readme_describe_output()), out
        for node in (sim, controller, disturbance, echo):
            assert node.proc.poll() is None, node.output()[-2000:]
    finally:
        for burner in burners:
            burner.kill()
            burner.wait(10)
        for terminal in reversed(terminals):
            terminal.stop()
        lock.close()
