"""The workspace's ``ros2`` over DDS against the suite's own nodes.

One set of the three nodes (config/hover.yaml) in a domain of this module's
own, discovery on localhost; every command is the installed ``ros2`` run as a
user runs it. Waits are on conditions (the nodes' endpoints matched, a
command's output), never fixed sleeps.
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from quad_sim.ros.domains import domain_env, reserve_domain

ROOT = Path(__file__).resolve().parent.parent
pytestmark = [pytest.mark.dds, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("ros2") != str(ROOT / ".venv" / "bin" / "ros2"),
                                 reason="the stock install's own ros2 is in use")]
HOVER = ROOT / "config" / "hover.yaml"
NODES = (("quad_sim", "sim_node"), ("fuzzy_hover_control", "controller_node"),
         ("quad_sim", "disturbance_node"))


class Graph:
    """The nodes' domain, and ``ros2`` run in it."""

    def __init__(self, env: dict[str, str], tmp: Path) -> None:
        self.env = env
        self.tmp = tmp
        self.procs: list[subprocess.Popen] = []

    def ros2(self, *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
        return subprocess.run(["ros2", *args], env=self.env, capture_output=True, text=True,
                              timeout=timeout)

    def many(self, *commands: tuple[str, ...], timeout: float = 60) -> list[subprocess.CompletedProcess]:
        """Independent commands at once (each waits for discovery by itself)."""
        procs = [self.popen(*args) for args in commands]
        results = []
        for args, proc in zip(commands, procs):
            out, err = proc.communicate(timeout=timeout)
            results.append(subprocess.CompletedProcess(["ros2", *args], proc.returncode, out, err))
        return results

    def popen(self, *args: str) -> subprocess.Popen:
        return subprocess.Popen(["ros2", *args], env=self.env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)

    def log(self, exe: str) -> str:
        return (self.tmp / f"{exe}.log").read_text(errors="replace")

    def wait_log(self, exe: str, text: str, timeout_s: float = 20) -> None:
        deadline = time.monotonic() + timeout_s
        while text not in self.log(exe):
            if time.monotonic() > deadline:
                pytest.fail(f"{exe} never logged {text!r}:\n{self.log(exe)[-2000:]}")
            time.sleep(0.05)


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    domain, lock = reserve_domain()
    tmp = tmp_path_factory.mktemp("ros2_dds")
    g = Graph(domain_env(domain), tmp)
    try:
        for pkg, exe in NODES:
            log = open(tmp / f"{exe}.log", "wb")
            g.procs.append(subprocess.Popen(
                ["ros2", "run", pkg, exe, "--ros-args", "--params-file", str(HOVER)],
                env=g.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True))
        g.wait_log("controller_node", "mode control")  # the sim's altitude reaches it
        g.wait_log("disturbance_node", "ready")
        yield g
    finally:
        for p in g.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in g.procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
        lock.close()


def test_topic_list_type_info(graph):
    listed_out, out, info, verbose_out = graph.many(
        ("topic", "list", "-t", "--spin-time", "4"), ("topic", "type", "/pose"),
        ("topic", "info", "/altitude", "--spin-time", "3"),
        ("topic", "info", "-v", "/altitude", "--spin-time", "3"))
    listed = listed_out.stdout.splitlines()
    for line in ("/altitude [hover_msgs/msg/Altitude]", "/altitude_setpoint [std_msgs/msg/Float64]",
                 "/pose [geometry_msgs/msg/PoseStamped]", "/odom [nav_msgs/msg/Odometry]",
                 "/wind [geometry_msgs/msg/Vector3Stamped]", "/clock [rosgraph_msgs/msg/Clock]",
                 "/motor_speeds [hover_msgs/msg/MotorSpeeds]",
                 "/controller_state [hover_msgs/msg/ControllerState]"):
        assert line in listed
    assert listed == sorted(listed)
    assert (out.returncode, out.stdout) == (0, "geometry_msgs/msg/PoseStamped\n")
    assert info.stdout == "Type: hover_msgs/msg/Altitude\nPublisher count: 1\nSubscription count: 1\n"
    verbose = verbose_out.stdout
    assert verbose.startswith("Type: hover_msgs/msg/Altitude\n\nPublisher count: 1\n\n"
                              "Node name: sim_node\nNode namespace: /\n"
                              "Topic type: hover_msgs/msg/Altitude\n")
    assert "Endpoint type: PUBLISHER\n" in verbose and "Endpoint type: SUBSCRIPTION\n" in verbose
    assert "  Reliability: RELIABLE\n" in verbose and "  Durability: VOLATILE\n" in verbose


def test_topic_find_lists_the_topics_of_a_type(graph):
    found, count, none = graph.many(
        ("topic", "find", "geometry_msgs/msg/Vector3Stamped", "--spin-time", "3"),
        ("topic", "find", "-c", "hover_msgs/msg/Altitude", "--spin-time", "3"),
        ("topic", "find", "nope_msgs/msg/Nope", "--spin-time", "1"))
    assert (found.returncode, found.stdout) == (0, "/wind\n")
    assert count.stdout == "1\n"
    assert (none.returncode, none.stdout, none.stderr) == (0, "", "")


def test_topic_unknown_and_bad_type(graph):
    typ, info, echo, bad = graph.many(("topic", "type", "/nope"), ("topic", "info", "/nope"),
                                      ("topic", "echo", "/nope"),
                                      ("topic", "echo", "/altitude", "std_msgs/msg/Nope"))
    assert (typ.returncode, typ.stdout, typ.stderr) == (1, "", "")
    assert (info.returncode, info.stderr) == (1, "Unknown topic '/nope'\n")
    assert (echo.returncode, echo.stdout, echo.stderr) == (
        1, "WARNING: topic [/nope] does not appear to be published yet\n",
        "Could not determine the type for the passed topic\n")
    assert (bad.returncode, bad.stderr) == (1, "The passed message type is invalid\n")


def test_echo_once_prints_yaml_then_dashes(graph):
    out, field, odom_out, bad = graph.many(
        ("topic", "echo", "--once", "--no-lost-messages", "/altitude"),
        ("topic", "echo", "--once", "--no-lost-messages", "/controller_state", "--field",
         "controller"),
        ("topic", "echo", "--once", "--no-lost-messages", "--no-arr", "/odom"),
        ("topic", "echo", "--once", "/pose", "--field", "pose.nope"))
    assert out.returncode == 0, out.stderr
    assert re.fullmatch(r"header:\n  stamp:\n    sec: \d+\n    nanosec: \d+\n  frame_id: world\n"
                        r"altitude_m: \S+\nvertical_velocity_m_s: \S+\n---\n", out.stdout), out.stdout
    assert field.stdout == "fuzzy_pd\n---\n"
    odom = odom_out.stdout
    assert "child_frame_id: base_link\n" in odom
    assert odom.count("  covariance: '<array type: double[36]>'\n") == 2
    assert (bad.returncode, bad.stderr) == (1, "Invalid field 'pose.nope': 'Pose' object has no "
                                               "attribute 'nope'\n")


def test_echo_qos_can_be_given(graph):
    """Best effort matches the reliable publisher; the history is not asked for."""
    out = graph.ros2("topic", "echo", "--once", "--qos-reliability", "best_effort",
                     "--qos-durability", "volatile", "/pose", "--field", "header.frame_id")
    assert (out.returncode, out.stdout) == (0, "world\n---\n")


def _setpoint(graph) -> str:
    """The setpoint of the controller's next state (volatile: no history)."""
    return graph.ros2("topic", "echo", "--once", "--qos-durability", "volatile",
                      "--qos-reliability", "reliable", "/controller_state",
                      "--field", "setpoint_m").stdout


def test_pub_default_qos_reaches_the_controller(graph):
    out = graph.ros2("topic", "pub", "--once", "/altitude_setpoint", "std_msgs/msg/Float64",
                     "{data: 3.0}")
    assert out.returncode == 0, out.stderr
    assert out.stdout.endswith("publisher: beginning loop\n"
                               "publishing #1: std_msgs.msg.Float64(data=3.0)\n\n")
    graph.wait_log("controller_node", "new setpoint 3 m")
    assert _setpoint(graph) == "3.0\n---\n"
    # At a rate, a given number of times, the latched QoS too:
    out = graph.ros2("topic", "pub", "-t", "3", "-r", "20", "--qos-durability", "transient_local",
                     "/altitude_setpoint", "std_msgs/msg/Float64", "{data: 8.0}")
    assert out.returncode == 0 and out.stdout.count("publishing #") == 3
    assert "publishing #3: std_msgs.msg.Float64(data=8.0)\n" in out.stdout
    assert _setpoint(graph) == "8.0\n---\n"


def test_pub_wind_reaches_the_sim(graph):
    """The sim is the one reader of wind: --once waits for it (default QoS, volatile)."""
    out = graph.ros2("topic", "pub", "--once", "/wind", "geometry_msgs/msg/Vector3Stamped",
                     "{header: auto, vector: {z: 0.0}}")
    assert out.returncode == 0, out.stderr
    assert "publishing #1: geometry_msgs.msg.Vector3Stamped(header=std_msgs.msg.Header(stamp=" \
           "builtin_interfaces.msg.Time(sec=" in out.stdout


@pytest.mark.parametrize("args, message", [
    (("std_msgs/msg/Float64", "{data: 3.0"),
     "yaml.parser.ParserError: while parsing a flow mapping\n"
     "  in \"<unicode string>\", line 1, column 1:\n    {data: 3.0\n    ^\n"
     "expected ',' or '}', but got '<stream end>'\n"
     "  in \"<unicode string>\", line 1, column 11:\n    {data: 3.0\n              ^\n"),
    (("std_msgs/msg/Nope", "{data: 3.0}"), "The passed message type is invalid\n"),
    (("std_msgs/msg/Float64", "{nope: 3.0}"),
     "Failed to populate field: 'Float64' object has no attribute 'nope'\n"),
    (("std_msgs/msg/Float64", "{data: abc}"),
     "Failed to populate field: field 'data': expected a number, got 'abc'\n"),
    (("std_msgs/msg/Float64", "[3.0]"), "The passed value needs to be a dictionary in YAML format\n"),
])
def test_pub_bad_input_changes_nothing(graph, args, message):
    out = graph.ros2("topic", "pub", "--once", "/altitude_setpoint", *args)
    assert (out.returncode, out.stdout, out.stderr) == (1, "", message)


def test_hz_of_pose(graph):
    proc = graph.popen("topic", "hz", "/pose", "--window", "200")
    lines: list[str] = []
    assert proc.stdout is not None
    while len([line for line in lines if line.startswith("average rate")]) < 4:
        line = proc.stdout.readline()
        assert line, proc.stderr.read() if proc.stderr else ""
        lines.append(line)
    proc.send_signal(signal.SIGINT)
    proc.wait(10)
    rates = [float(line.split()[2]) for line in lines if line.startswith("average rate")]
    details = [line for line in lines if line.startswith("\tmin: ")]
    assert re.fullmatch(r"\tmin: \d\.\d{3}s max: \d\.\d{3}s std dev: \d\.\d{5}s window: \d+\n",
                        details[-1])
    assert details[-1].endswith("window: 200\n")
    # 500 Hz (the benchmark measures it, bench/README.md). The sim shares two cores with
    # this module's ros2 processes and falls 50-180 ms behind every few seconds here (its
    # log says so): one 200-sample window can hold such a pause, so the best of four counts.
    assert 250 < max(rates) < 750, rates


def test_service_list_type_call(graph):
    listed_out, out = graph.many(("service", "list", "-t", "--spin-time", "4"),
                                 ("service", "type", "/trigger_gust"))
    listed = listed_out.stdout.splitlines()
    assert "/trigger_gust [hover_msgs/srv/TriggerGust]" in listed
    assert "/trigger_default_gust [std_srvs/srv/Trigger]" in listed
    assert "/controller_node/set_parameters [rcl_interfaces/srv/SetParameters]" in listed
    assert out.stdout == "hover_msgs/srv/TriggerGust\n"
    out = graph.ros2("service", "call", "/trigger_gust", "hover_msgs/srv/TriggerGust",
                     "{speed_m_s: 6.5, duration_s: 2.0}")
    assert out.returncode == 0, out.stderr
    assert re.fullmatch(
        r"(waiting for service to become available...\n)?"
        r"requester: making request: hover_msgs.srv.TriggerGust_Request\(speed_m_s=6.5, "
        r"duration_s=2.0, shape='', start_delay_s=0.0, direction_enu=array\(\[0\., 0\., 0\.\]\)\)\n\n"
        r"response:\nhover_msgs.srv.TriggerGust_Response\(accepted=True, message='accepted: "
        r"upward gust of 6.5 m/s \(constant\) from t=[\d.]+ s for 2.00 s, active', "
        r"start_time_s=[\d.]+, end_time_s=[\d.]+\)\n\n", out.stdout), out.stdout
    refused = graph.ros2("service", "call", "/trigger_gust", "hover_msgs/srv/TriggerGust",
                         "{speed_m_s: 99.0, duration_s: 2.0}")
    assert "response:\nhover_msgs.srv.TriggerGust_Response(accepted=False, message='" in refused.stdout
    out = graph.ros2("service", "call", "/trigger_default_gust", "std_srvs/srv/Trigger")
    assert "requester: making request: std_srvs.srv.Trigger_Request()\n\n" in out.stdout
    assert "response:\nstd_srvs.srv.Trigger_Response(success=True, message='accepted: upward " \
           "gust of 6.5 m/s (constant)" in out.stdout


@pytest.mark.parametrize("args, message", [
    (("hover_msgs/srv/Nope",), "The passed service type is invalid\n"),
    (("hover_msgs/srv/TriggerGust", "{nope: 1}"),
     "Failed to populate field: 'TriggerGust_Request' object has no attribute 'nope'\n"),
    (("hover_msgs/srv/TriggerGust", "{speed_m_s: [1]}"),
     "Failed to populate field: field 'speed_m_s': expected a number, got [1]\n"),
])
def test_service_call_bad_input(graph, args, message):
    out = graph.ros2("service", "call", "/trigger_gust", *args)
    assert (out.returncode, out.stdout, out.stderr) == (1, "", message)


def test_param_list_get_set_dump(graph):
    names_out, *gets = graph.many(("param", "list", "/controller_node"), *(
        ("param", "get", "/disturbance_node", name)
        for name in ("default_gust_shape", "default_gust_speed_m_s", "max_active_gusts",
                     "schedule_enabled")))
    names = names_out.stdout.splitlines()
    assert {"  controller", "  target_altitude_m", "  pid.kp_rad_s_per_m", "  use_sim_time"} <= set(names)
    assert names == sorted(names)
    assert [out.stdout for out in gets] == ["String value is: constant\n", "Double value is: 6.5\n",
                   "Integer value is: 16\n", "Boolean value is: False\n"]
    out = graph.ros2("param", "set", "/controller_node", "controller", "pid")
    assert (out.returncode, out.stdout, out.stderr) == (0, "Set parameter successful\n", "")
    graph.wait_log("controller_node", "pid controller")
    assert graph.ros2("param", "get", "/controller_node", "controller").stdout == \
        "String value is: pid\n"
    dump = graph.ros2("param", "dump", "/controller_node")
    assert dump.stdout.startswith("/controller_node:\n  ros__parameters:\n")
    params = yaml.safe_load(dump.stdout)["/controller_node"]["ros__parameters"]
    assert params["controller"] == "pid" and params["pid"]["integral_zone_m"] == 0.25
    graph.ros2("param", "set", "/controller_node", "controller", "fuzzy_pd")


REFUSALS = [
    (("controller", "nope"),
     "Setting parameter failed: parameter 'controller' = 'nope' is not one of 'fuzzy_pd', 'pd', 'pid'\n"),
    (("target_altitude_m", "abc"),
     "Setting parameter failed: parameter 'target_altitude_m': expected a number [m], got 'abc'\n"),
    (("target_altitude_m", "100000.0"),
     "Setting parameter failed: Parameter target_altitude_m out of range Min: 0.0, Max: 10000.0, "
     "value: 100000.0\n"),
]


def test_param_refused_and_unknown(graph):
    """A refusal is said on stderr with the node's reason; as with the real command
    line its exit status is 0. An unknown parameter or node: status 1."""
    outs = graph.many(*(("param", "set", "/controller_node", *args) for args, _ in REFUSALS),
                      ("param", "get", "/controller_node", "nope"), ("param", "list", "/nope"),
                      ("param", "set", "/nope", "x", "1"))
    for out, (_, stderr) in zip(outs, REFUSALS):
        assert (out.returncode, out.stdout, out.stderr) == (0, "", stderr)
    get, listed, set_ = outs[len(REFUSALS):]
    assert (get.returncode, get.stderr) == (1, "Parameter not set\n")
    assert (listed.returncode, listed.stderr) == (1, "Node not found\n")
    assert (set_.returncode, set_.stderr) == (1, "Node not found\n")


def test_param_describe_shows_the_specs_description_range_and_choices(graph):
    """The descriptors the nodes declare from their specs, as the real command line
    prints them; a name the node never declared prints nothing (status 0, as there)."""
    # (not target_altitude_m: test_param_refused_and_unknown set it to 'abc', refused, and rclpy
    # keeps a dynamically typed descriptor's type of a refused value: 'Type: string')
    target, kinds, unknown, no_node = graph.many(
        ("param", "describe", "/controller_node", "max_altitude_m"),
        ("param", "describe", "/controller_node", "controller", "fuzzy_pd.defuzz"),
        ("param", "describe", "/sim_node", "nope"), ("param", "describe", "/nope", "x"))
    assert (target.returncode, target.stderr) == (0, "")
    assert target.stdout == (
        "Parameter name: max_altitude_m\n"
        "  Type: double\n"
        "  Description: setpoints above this are refused [m]; range [0.1, 10000] m\n"
        "  Constraints:\n"
        "    Min value: 0.1\n"
        "    Max value: 10000.0\n")
    described = kinds.stdout.split("Parameter name: ")[1:]
    assert [d.splitlines()[0] for d in described] == ["controller", "fuzzy_pd.defuzz"]
    assert "  Type: string\n" in described[0]
    assert described[0].endswith("    Additional constraints: one of: fuzzy_pd, pd, pid\n")
    assert (unknown.returncode, unknown.stdout, unknown.stderr) == (0, "", "")
    assert (no_node.returncode, no_node.stderr) == (1, "Node not found\n")


def test_param_load_sets_each_parameter_and_says_each_refusal(graph, tmp_path):
    before = graph.ros2("param", "get", "/controller_node", "max_altitude_m", "--hide-type").stdout
    path = tmp_path / "live.yaml"
    path.write_text("/controller_node:\n  ros__parameters:\n    max_altitude_m: 50.0\n"
                    "    controller: nope\n")
    out = graph.ros2("param", "load", "/controller_node", str(path))
    assert (out.returncode, out.stdout) == (0, "Set parameter max_altitude_m successful\n")
    assert out.stderr == ("Set parameter controller failed: parameter 'controller' = 'nope' is "
                          "not one of 'fuzzy_pd', 'pd', 'pid'\n")
    after, kind = graph.many(("param", "get", "/controller_node", "max_altitude_m"),
                             ("param", "get", "/controller_node", "controller"))
    assert after.stdout == "Double value is: 50.0\n"
    assert kind.stdout == "String value is: fuzzy_pd\n"          # the refused one unchanged
    graph.ros2("param", "set", "/controller_node", "max_altitude_m", before.strip())
    missing = graph.ros2("param", "load", "/controller_node", str(tmp_path / "nope.yaml"))
    assert missing.returncode == 1 and missing.stderr.startswith(
        f"cannot load {tmp_path / 'nope.yaml'}: "), missing.stderr


def test_node_list_and_info(graph):
    listed_out, info_out, out, relative = graph.many(
        ("node", "list", "--spin-time", "4"), ("node", "info", "/controller_node"),
        ("node", "info", "/nope"), ("node", "info", "controller_node"))
    listed = listed_out.stdout.splitlines()
    assert {"/controller_node", "/disturbance_node", "/sim_node"} <= set(listed)
    info = info_out.stdout
    assert info.startswith("/controller_node\n  Subscribers:\n    /altitude: hover_msgs/msg/Altitude\n"
                           "    /altitude_setpoint: std_msgs/msg/Float64\n"
                           "    /clicked_point: geometry_msgs/msg/PointStamped\n"
                           "    /clock: rosgraph_msgs/msg/Clock\n"
                           "    /goal_pose: geometry_msgs/msg/PoseStamped\n"
                           "    /odom: nav_msgs/msg/Odometry\n"
                           "    /wind: geometry_msgs/msg/Vector3Stamped\n  Publishers:\n"
                           "    /controller_state: hover_msgs/msg/ControllerState\n"
                           "    /markers: visualization_msgs/msg/MarkerArray\n"
                           "    /motor_speeds: hover_msgs/msg/MotorSpeeds\n"), info
    assert "  Service Servers:\n    /controller_node/describe_parameters: " in info
    assert info.endswith("  Service Clients:\n\n  Action Servers:\n\n  Action Clients:\n\n")
    assert (out.returncode, out.stderr) == (1, "Unable to find node '/nope'\n")
    # the real one wants the full name too
    assert (relative.returncode, relative.stderr) == (1, "Unable to find node 'controller_node'\n")
