"""The workspace's ``ros2`` when a service's reply never comes.

A node of this module's own (run as ``python test_ros2_lost_replies.py MODE``)
offers a parameter service set and one ``std_srvs/srv/Trigger`` service, and
takes each request itself instead of spinning: ``mute`` answers none of them
(a reply lost for good, or a server that never answers), ``drop-first`` drops
the first request of every client and answers the others. Every param verb
must then end with one line and status 1 after its stated bound (mute), or
answer after asking again (drop-first), and Ctrl-C must end any verb at once.
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CALL_TIMEOUT_S = 10  # the bound the README states (ros2_wheel.graph.CALL_TIMEOUT_S)

pytestmark = [pytest.mark.dds, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("ros2") != str(ROOT / ".venv" / "bin" / "ros2"),
                                 reason="the stock install's own ros2 is in use")]
NODE = "/silent_node"
GAIN = 1.5
# Each param verb with what it prints once its services answer.
PARAM_VERBS = {
    "list": (("param", "list", NODE), "  gain\n"),
    "get": (("param", "get", NODE, "gain"), f"Double value is: {GAIN}\n"),
    "set": (("param", "set", NODE, "gain", "2.0"), "Set parameter successful\n"),
    "describe": (("param", "describe", NODE, "gain"),
                 "Parameter name: gain\n  Type: double\n  Description: a gain [1]\n  Constraints:\n"),
    "dump": (("param", "dump", NODE), f"{NODE}:\n  ros__parameters:\n    gain: {GAIN}\n\n"),
    "load": (("param", "load", NODE, "PARAMS"), "Set parameter gain successful\n"),
}
NO_REPLY = re.compile(rf"No reply from service '{NODE}/\w+' within {CALL_TIMEOUT_S:g} s "
                      r"\((asked \d+ times|asked once); a reply lost on the way or a server "
                      r"that does not answer\)\n")


def serve(mode: str) -> None:
    """The silent node: parameter services and /silent_node/trigger, requests taken by hand."""
    import rclpy
    from rcl_interfaces.msg import (ListParametersResult, ParameterDescriptor, ParameterType,
                                    ParameterValue, SetParametersResult)
    from rcl_interfaces.srv import (DescribeParameters, GetParameters, ListParameters,
                                    SetParameters)
    from std_srvs.srv import Trigger

    def answer(name: str, request, response):
        if name == "list_parameters":
            response.result = ListParametersResult(names=["gain"])
        elif name == "get_parameters":
            response.values = [ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=GAIN)
                               if n == "gain" else ParameterValue() for n in request.names]
        elif name == "set_parameters":
            response.results = [SetParametersResult(successful=True) for _ in request.parameters]
        elif name == "describe_parameters":
            response.descriptors = [ParameterDescriptor(name=n, type=ParameterType.PARAMETER_DOUBLE,
                                                        description="a gain [1]")
                                    for n in request.names if n == "gain"]
        else:
            response.success = True
        return response

    rclpy.init()
    node = rclpy.create_node(NODE[1:], start_parameter_services=False)
    services = {name: node.create_service(srv_type, f"{NODE}/{name}", lambda req, resp: resp)
                for name, srv_type in (("list_parameters", ListParameters),
                                       ("get_parameters", GetParameters),
                                       ("set_parameters", SetParameters),
                                       ("describe_parameters", DescribeParameters),
                                       ("trigger", Trigger))}
    print("ready", flush=True)
    while True:  # never spun: each request is taken here, and answered or dropped
        for name, srv in services.items():
            with srv.handle:
                taken = srv.handle.service_take_request(srv.srv_type.Request)
            if taken is None or taken[0] is None:
                continue
            request, header = taken
            first = header.request_id.sequence_number == 1
            if mode == "mute" or (mode == "drop-first" and first):
                print(f"dropped {name} #{header.request_id.sequence_number}", flush=True)
                continue
            srv.send_response(answer(name, request, srv.srv_type.Response()), header)
            print(f"answered {name} #{header.request_id.sequence_number}", flush=True)
        time.sleep(0.01)


class Server:
    def __init__(self, mode: str, env: dict[str, str], log: Path) -> None:
        self.log = log
        self._out = open(log, "wb")
        self.proc = subprocess.Popen([sys.executable, __file__, mode], env=env, stdout=self._out,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        self.wait_for("ready")

    def output(self) -> str:
        return self.log.read_text(errors="replace")

    def wait_for(self, text: str, count: int = 1, timeout_s: float = 30) -> None:
        deadline = time.monotonic() + timeout_s
        while self.output().count(text) < count:
            if time.monotonic() > deadline or self.proc.poll() is not None:
                pytest.fail(f"the silent node never printed {text!r} {count} time(s):\n{self.output()}")
            time.sleep(0.05)

    def stop(self) -> None:
        self.proc.kill()
        self.proc.wait(10)
        self._out.close()


@pytest.fixture
def server(request, ros):
    s = Server(request.param, ros.env, ros.tmp_path / f"silent-{request.param}.log")
    yield s
    s.stop()


def _ros2(env: dict[str, str], args: tuple[str, ...], params: Path) -> subprocess.Popen:
    args = tuple(str(params) if a == "PARAMS" else a for a in args)
    return subprocess.Popen(["ros2", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _params_file(tmp: Path) -> Path:
    path = tmp / "gain.yaml"
    path.write_text(f"{NODE}:\n  ros__parameters:\n    gain: 2.0\n")
    return path


@pytest.mark.parametrize("server", ["mute"], indirect=True)
def test_every_param_verb_gives_up_on_a_server_that_never_answers(ros, server):
    params = _params_file(ros.tmp_path)
    started = time.monotonic()
    procs = {verb: _ros2(ros.env, args, params) for verb, (args, _) in PARAM_VERBS.items()}
    procs["service call"] = _ros2(ros.env, ("service", "call", f"{NODE}/trigger",
                                            "std_srvs/srv/Trigger"), params)
    # the bound, plus discovery and start-up of six commands on two shared cores
    results = {verb: (*p.communicate(timeout=CALL_TIMEOUT_S + 50), p.returncode)
               for verb, p in procs.items()}
    assert time.monotonic() - started >= CALL_TIMEOUT_S
    for verb, (out, err, status) in results.items():
        assert status == 1, (verb, out, err)
        assert NO_REPLY.fullmatch(err), (verb, err)
    # the param verbs asked again, the service call (maybe not safe to repeat) only once
    assert all("asked once" not in results[v][1] for v in PARAM_VERBS)
    assert "requester: making request: " in results["service call"][0]
    assert "asked once" in results["service call"][1]


@pytest.mark.parametrize("server", ["drop-first"], indirect=True)
def test_every_param_verb_asks_again_when_its_first_request_is_lost(ros, server):
    params = _params_file(ros.tmp_path)
    procs = {verb: _ros2(ros.env, args, params) for verb, (args, _) in PARAM_VERBS.items()}
    results = {verb: (*p.communicate(timeout=CALL_TIMEOUT_S + 50), p.returncode)
               for verb, p in procs.items()}
    for verb, (out, err, status) in results.items():
        assert (status, out, err) == (0, PARAM_VERBS[verb][1], ""), verb
    log = server.output()
    for name in ("list_parameters", "get_parameters", "set_parameters", "describe_parameters"):
        assert f"dropped {name} #1" in log and f"answered {name} #2" in log, log


@pytest.mark.parametrize("server", ["mute"], indirect=True)
def test_ctrl_c_ends_any_waiting_verb_at_once(ros, server):
    params = _params_file(ros.tmp_path)
    commands = {**{verb: args for verb, (args, _) in PARAM_VERBS.items()},
                "service call": ("service", "call", f"{NODE}/trigger", "std_srvs/srv/Trigger"),
                "call, no service": ("service", "call", "/nobody/here", "std_srvs/srv/Trigger")}
    procs = {verb: _ros2(ros.env, args, params) for verb, args in commands.items()}
    # every command but the last waits for its reply once the node has dropped a first
    # request (#1) of each
    server.wait_for(" #1\n", count=len(commands) - 1)
    waiting = procs["call, no service"]
    assert waiting.stdout is not None
    assert waiting.stdout.readline() == "waiting for service to become available...\n"
    sent = time.monotonic()
    for p in procs.values():
        p.send_signal(signal.SIGINT)
    for verb, p in procs.items():
        out, err = p.communicate(timeout=30)
        assert (p.returncode, err) == (130, ""), (verb, out, err)
    # "at once": the shut-down of each command's DDS participant, not the 10 s bound
    assert time.monotonic() - sent < CALL_TIMEOUT_S / 2


if __name__ == "__main__":
    serve(sys.argv[1])
