"""hover_bringup: start the three nodes, fly a scenario, report it.

Instead of ``ros2 launch`` (not on PyPI): ``sim_node``, ``disturbance_node``
and ``controller_node`` run as child processes with
``--ros-args --params-file config/hover.yaml --params-file <overrides>``,
where the overrides come from the scenario and the options below. Their logs
are forwarded with a ``[node]`` prefix. If a child exits, the others are
stopped and the bringup exits non-zero naming it; Ctrl-C or SIGTERM stops all
of them within 2 s.

``--headless`` flies the same scenario in this process on the cores (no DDS):
the same dynamics and controller code, step for step what lockstep does.

Examples::

    hover_bringup                                   # hover_8m_gust, fuzzy_pd, real time
    hover_bringup --scenario step_1m --controller all --lockstep --plot
    hover_bringup --headless --controller all --plot
    hover_bringup --vehicles 3 --duration 10
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Optional

from fuzzy_hover_control.flight.controllers import CONTROLLER_KINDS, make_controller
from fuzzy_hover_control.flight.position import POSITION_CONTROLLER_KINDS
from fuzzy_hover_control.mission import arguments, live_view, position_mission
from fuzzy_hover_control.mission.headless import Trace, evaluate, fly
from fuzzy_hover_control.mission.params_file import dump as params_file_text
from fuzzy_hover_control.mission.params_file import find_config_dir
from fuzzy_hover_control.mission import position_ros
from fuzzy_hover_control.mission.processes import ProcessGroup, write_line
from fuzzy_hover_control.mission.report import table
from fuzzy_hover_control.mission.rviz import NOT_INSTALLED, rviz_command
from fuzzy_hover_control.mission.scenario import Scenario
from fuzzy_hover_control.mission.start_checks import (EXIT_BAD_START, BadStart,
                                                      check_node_parameters, check_out_dir,
                                                      read_inputs)
from quad_sim.ros.stop import install_stop_handlers
from quad_sim.vehicle import QuadParams

EXIT_CHILD_FAILED = 3
EXIT_DOMAIN_IN_USE = 4
EXIT_INTERRUPTED = 130
# Start order: the sim last, once the monitor (and the recorder) read the
# controller's and the sim's topics, so no sample of the mission is missed;
# the sim then holds t = 0 until the controller answers its first sample.
_NODES = ("disturbance_node", "controller_node", "sim_node")
_PACKAGE_OF = {"disturbance_node": "quad_sim", "sim_node": "quad_sim",
               "controller_node": "fuzzy_hover_control", "hover_record": "fuzzy_hover_control",
               "hover_view": "fuzzy_hover_control"}
_START_TIMEOUT_S = 30.0  # wall time for the nodes to come up and the first sample [s]
_LOCKSTEP_WATCHDOG_S = 3.0  # controller's altitude timeout in lockstep, wall time [s]
_RECORDER_DRAIN_S = 60.0  # wall time the recorder gets to catch up after the end [s]
_CHECK_PERIOD_S = 0.05  # children, progress and the end are checked this often [s]
# The monitor takes its samples in batches this often [s] instead of waking for each
# (lockstep: ~1,700 states/s; it is no one's input): fewer wake-ups beside the 500 Hz
# path (its gain in lockstep speed: bench/README.md).
_MONITOR_BATCH_S = 0.005
_STALL_TIMEOUT_S = 10.0  # wall time without sim progress before giving up [s]
MAX_VEHICLES = 32  # --vehicles: each one three nodes on this machine
MAX_DURATION_S = 86400.0  # --duration: a day of sim time at most [s]


def find_executable(name: str) -> Optional[str]:
    """Where ``ros2 run PACKAGE name`` finds it (the ament index), else on PATH.

    After ``source install/setup.bash`` on a stock install the executables are
    in ``install/<pkg>/lib/<pkg>`` and not on PATH; env.sh puts them there too.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix
    try:
        path = Path(get_package_prefix(_PACKAGE_OF[name])) / "lib" / _PACKAGE_OF[name] / name
    except PackageNotFoundError:
        path = None
    if path is not None and os.access(path, os.X_OK):
        return str(path)
    return shutil.which(name)


#: Values that make no sense together, refused like a bad value (docs/arguments.md).
RULES = (
    arguments.Together("--namespace and --vehicles N > 1 exclude each other (the vehicles "
                       "fly in quad1..quadN)",
                       lambda a, argv: "--namespace and --vehicles N > 1 exclude each other"
                       if a.namespace and a.vehicles > 1 else None),
    arguments.Together("--rviz shows the DDS topics: not with --headless",
                       lambda a, argv: "--rviz shows the DDS topics: not with --headless"
                       if a.rviz and a.headless else None),
    arguments.Together("--headless flies one vehicle in this process: not with --vehicles N > 1 "
                       "or --namespace",
                       lambda a, argv: f"--headless flies one vehicle in this process: not with "
                       f"{'--vehicles N > 1' if a.vehicles > 1 else '--namespace'}"
                       if a.headless and (a.vehicles > 1 or a.namespace) else None),
    arguments.Together("--view serves the DDS topics: not with --headless",
                       lambda a, argv: "--view serves the DDS topics: not with --headless"
                       if a.view and a.headless else None),
    arguments.Together("--view-port needs --view",
                       lambda a, argv: "--view-port needs --view"
                       if arguments.given(argv, "--view-port") and not a.view else None),
)


def parse_args(argv: Optional[list[str]]) -> argparse.Namespace:
    ap = arguments.Parser(prog="hover_bringup", description=(__doc__ or "").split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=(__doc__ or "").partition("Examples::")[2])  # -OO: no __doc__
    ap.add_argument("--scenario", default="hover_8m_gust",
                    type=arguments.text("a name in config/scenarios/ or a path to a scenario YAML"),
                    help="name in config/scenarios/ or a path (default: %(default)s)")
    ap.add_argument("--controller", default="fuzzy_pd",
                    choices=(*CONTROLLER_KINDS, *POSITION_CONTROLLER_KINDS, "all"),
                    help="controller to fly; 'all' flies each in turn (on a position scenario: "
                         "fuzzy_position, cascade_pid and the altitude-only fuzzy_pd; default: "
                         "%(default)s)")
    ap.add_argument("--duration", type=arguments.number_in(0.0, MAX_DURATION_S, low_open=True,
                                                          unit="s"),
                    help="override the scenario's duration [s]")
    ap.add_argument("--lockstep", action="store_true",
                    help="the sim is the clock and waits for every command: repeatable, as fast as "
                         "the loop runs")
    ap.add_argument("--namespace", default="", type=arguments.ros_namespace,
                    help="namespace of the vehicle (e.g. quad1)")
    ap.add_argument("--vehicles", type=arguments.int_in(1, MAX_VEHICLES), default=1,
                    help="fly N vehicles, each in its own namespace quad1..quadN")
    ap.add_argument("--record", nargs="?", const="", metavar="MCAP",
                    type=arguments.or_default(arguments.writable_file,
                                              "`<out>/run-<controller>.mcap`"),
                    help="record every topic to an MCAP file (default: <out>/run-<controller>.mcap; "
                         "with --controller all, one file per controller)")
    ap.add_argument("--plot", action="store_true", help="write the Figure 8 style PNG")
    ap.add_argument("--headless", action="store_true", help="fly on the cores in this process, no DDS")
    ap.add_argument("--params-file", type=arguments.readable_file,
                    help="parameter YAML (default: config/hover.yaml)")
    ap.add_argument("--controller-params", type=arguments.readable_file, action="append",
                    default=[], metavar="YAML",
                    help="a second params file for controller_node only, e.g. "
                         "config/fuzzy_pd_tuned.yaml (repeatable; the scenario still picks "
                         "the controller and the setpoint)")
    ap.add_argument("--out", type=arguments.writable_dir,
                    help="output folder (default: runs/<scenario>-<time>)")
    ap.add_argument("--quiet", action="store_true", help="forward only warnings and errors of the nodes")
    ap.add_argument("--rviz", action="store_true",
                    help="start rviz2 -d config/hover.rviz beside the mission where rviz2 is "
                         "installed (a stock install); elsewhere one line, and the mission flies on")
    ap.add_argument("--view", action="store_true",
                    help="start hover_view beside the mission: the topics live in Foxglove "
                         "(ws://127.0.0.1:PORT)")
    ap.add_argument("--view-port", type=arguments.int_in(1, 65535),
                    default=live_view.ViewSettings().view_port,
                    help="TCP port of the view on 127.0.0.1 (default: %(default)s)")
    args = ap.parse_args(argv)
    arguments.check_together(ap, args, sys.argv[1:] if argv is None else argv, RULES)
    return args


_STOP = None  # set by main(): SIGINT/SIGTERM request a stop, checked between callbacks


def _check_view(port: int) -> None:
    """--view: the SDK and a free port, before anything starts."""
    problem = live_view.foxglove_missing()
    if problem is None and (busy := live_view.port_problem(port)) is not None:
        problem = f"{busy}: choose another with --view-port N"
    if problem is not None:
        raise BadStart(f"[hover_bringup] error: {problem}")


def _check_stop() -> None:
    if _STOP is not None and _STOP.is_set():
        raise KeyboardInterrupt


def say(msg: str) -> None:
    write_line(f"[hover_bringup] {msg}")


# ---------------------------------------------------------------- parameters
def node_overrides(scenario: Scenario, kind: str, namespaces: list[str], lockstep: bool,
                   recorders: int = 0) -> dict:
    """The parameters (section -> {name: value}) the scenario and options add on top of hover.yaml."""
    g = scenario.gust
    windy = g is not None or scenario.turbulence is not None  # some wind can blow
    out: dict[str, dict] = {"/**": {"use_sim_time": True}}
    for i, ns in enumerate(namespaces):
        x, y, z = scenario.initial_position_m
        prefix = f"/{ns}" if ns else ""
        out[f"{prefix}/sim_node"] = {
            "use_sim_time": False,  # the sim is the clock
            "time_mode": "lockstep" if lockstep else "realtime",
            # Lockstep waits for the wind of every step only when a gust can blow: without
            # one the wind is zero throughout, and the extra round trip costs a third of the speed.
            "lockstep_wait_for_wind": bool(lockstep and windy),
            "start_on_first_command": True,  # mission t = 0 is when the controller answers
            # real time: and when the bringup releases every sim at once (_release_sims)
            "start_held": not lockstep,
            # and, with --record, once the recorder reads the streams: the publishers keep
            # no history for a late joiner (quad_sim.ros.topics), so it must be there first
            "start_recorders": recorders,
            "end_time_s": float(scenario.duration_s),  # then hold, so readers catch up
            "initial_x_m": float(x), "initial_y_m": float(y) + position_ros.fleet_offset_y_m(i),
            "initial_z_m": float(z),
            **position_ros.sim_parameters(kind)}  # the imu only for a controller that reads it
        # mode, setpoint (in position mode shifted with the start: each flies the scenario)
        ctl: dict[str, Any] = position_ros.controller_parameters(
            scenario, kind, position_ros.fleet_offset_y_m(i))
        if lockstep:
            # A sim on a busy machine may pause between steps; a failsafe would reset the
            # controller and break repeatability. A sim that died still trips it.
            ctl["altitude_timeout_s"] = _LOCKSTEP_WATCHDOG_S
        out[f"{prefix}/controller_node"] = ctl
        dist: dict[str, Any] = {"publish_on_clock": bool(lockstep and windy),
                                "schedule_enabled": g is not None}
        if g is not None:
            dist.update({"schedule_start_s": g.start_s, "default_gust_speed_m_s": g.speed_m_s,
                         "default_gust_duration_s": g.duration_s, "default_gust_shape": g.shape})
        out[f"{prefix}/disturbance_node"] = dist
        for node, extra in position_mission.node_parameters(scenario).items():
            out[f"{prefix}/{node}"].update(extra)  # faults, turbulence, gust direction
    return out


# ------------------------------------------------------------------- domain
class DomainInUse(Exception):
    """The domain the user asked for already carries a mission's names."""


def choose_domain(namespaces: list[str], environ=os.environ) -> tuple[int, list, str]:
    """The ROS domain this mission flies in, the locks that hold it, and what to say.

    A mission never flies on messages that are not its own. Before any node
    starts it takes the domain's mission lock (so two bringups that look at
    the same moment never share it) and looks at the graph for nodes of its
    names and publishers of its topics (hand-started nodes, another run):
    first the names the suite's nodes hold on this host
    (:func:`quad_sim.ros.domains.node_name_held`, no discovery), then the graph.
    With ``ROS_DOMAIN_ID`` unset and domain 0 in use, it takes a free domain
    of its own and says which (``ROS_DOMAIN_ID=N ros2 topic echo ...`` reaches
    it): two ``make run`` side by side both fly. With ``ROS_DOMAIN_ID`` set,
    the user chose that domain, so a busy one is refused (:class:`DomainInUse`)
    rather than left silently.
    """
    from quad_sim.ros import domains, topics

    # Topics a mission publishes on: another publisher of any of them would mix into it.
    mission_topics = (topics.POSE, topics.IMU, topics.ALTITUDE, topics.ODOM, topics.MOTOR_SPEEDS,
                      topics.WIND, topics.CONTROLLER_STATE, topics.ALTITUDE_SETPOINT,
                      topics.POSITION_SETPOINT)
    raw = environ.get("ROS_DOMAIN_ID", "").strip()
    explicit = raw != ""
    if explicit and not (raw.isdigit() and 0 <= int(raw) <= 232):
        raise ValueError(f"ROS_DOMAIN_ID={raw!r}: must be an integer in 0..232 (0..101 on Linux)")
    wanted = int(raw) if explicit else 0
    node_names, topic_names = domains.mission_names(namespaces, _NODES, mission_topics, topics.CLOCK)

    def look(domain: int) -> tuple[list, list[str]]:
        lock = domains.hold_mission_domain(domain)
        if lock is None:
            return [], [f"another hover_bringup on this host flies in domain {domain}"]
        # the suite's nodes on this host say so themselves, seen by discovery or not yet
        found = [f"node {name}" for name in sorted(node_names) if domains.node_name_held(domain, name)]
        found = found or domains.graph_findings(domain, node_names, topic_names)
        if found:
            lock.close()
            return [], found
        return [lock], []

    locks, found = look(wanted)
    if not found:
        return wanted, locks, ""
    if explicit:
        raise DomainInUse(
            f"ROS_DOMAIN_ID={wanted} is in use: {'; '.join(found)}. Run beside it with "
            "--namespace NS, another ROS_DOMAIN_ID, or with ROS_DOMAIN_ID unset to let "
            "hover_bringup take a free domain")
    for domain in range(1, domains.MAX_DOMAIN_ID):
        held = domains.hold_test_domain(domain)  # not one a test run holds either
        if held is None:
            continue
        locks, busy = look(domain)
        if not busy:
            return domain, [held, *locks], (
                f"domain 0 is in use ({'; '.join(found)}): flying in ROS_DOMAIN_ID={domain} "
                f"(reach it with e.g. 'ROS_DOMAIN_ID={domain} ros2 topic echo /altitude')")
        held.close()
    raise DomainInUse(f"domain 0 is in use ({'; '.join(found)}) and no free domain was found "
                      f"in 1..{domains.MAX_DOMAIN_ID - 1}")


def _claim_domain(namespaces: list[str]) -> list:
    """Before a flight over DDS: security, discovery range and a domain of the
    mission's own (ROS_DOMAIN_ID set here, and said if it is not 0); the
    locks that hold it."""
    from quad_sim.ros.security import security_problem
    problem = security_problem()
    if problem is not None:
        raise BadStart(f"[hover_bringup] error: {problem}")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        domain, locks, note = choose_domain(namespaces)
    except (DomainInUse, ValueError) as exc:
        raise BadStart(f"[hover_bringup] error: {exc}",
                       EXIT_DOMAIN_IN_USE if isinstance(exc, DomainInUse) else EXIT_BAD_START) \
            from None
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    if note:
        say(note)
    return locks


def _claim(args: argparse.Namespace, scenario: Scenario, namespaces: list[str]) -> list:
    """The domain's locks for a flight over DDS (none headless)."""
    if args.headless:
        return []
    return _claim_domain(namespaces)


# --------------------------------------------------------------------- runs
def fly_headless(scenario: Scenario, kind: str, quad: QuadParams, gains: dict) -> Trace:
    controller = make_controller(kind, gains.get(kind, {}), quad)
    last = [-1.0]

    def progress(t_s: float, z_m: float) -> None:
        _check_stop()
        if t_s - last[0] >= 5.0:
            last[0] = t_s
            say(f"{kind}: t = {t_s:5.1f} s  altitude {z_m:6.3f} m")

    return fly(scenario, controller, quad, progress=progress)


class PartialRun(Exception):
    """A flight over DDS that stopped before the scenario's end (Ctrl-C, SIGTERM,
    a child that died): the traces of what was flown (vehicle -> trace, maybe
    empty), the exit status and what stopped it."""

    def __init__(self, traces: dict[str, Any], status: int, why: str) -> None:
        super().__init__(why)
        self.traces, self.status, self.why = traces, status, why


def _flown(monitor, mcap: Optional[Path], namespaces: list[str], scenario: Scenario,
           position: bool) -> dict[str, Any]:
    """The traces of the samples a run got (the recording's in position mode, else the
    monitor's); {} when there are none or the recording cannot be read."""
    try:
        if position:
            return position_ros.traces_of_run(mcap, namespaces, scenario) if mcap else {}
        return {ns or "/": _trace(monitor.altitude[ns], monitor.state[ns], monitor.wind[ns],
                                  scenario) for ns in namespaces if monitor.altitude[ns]}
    except Exception as exc:  # a recording cut short by the stop: say so, keep the exit status
        say(f"warning: no partial trace ({exc})")
        return {}


def fly_ros(scenario: Scenario, kind: str, args: argparse.Namespace, params_file: Path,
            out_dir: Path, namespaces: list[str], position: bool = False) -> dict[str, Any]:
    """Start the nodes, follow the run until the scenario's end, stop them; a Trace per
    vehicle, or with ``position`` a PositionTrace from the recording (position mode always
    records: mission/position_ros.py)."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    from fuzzy_hover_control.mission.recorder import RunMonitor
    from quad_sim.ros import topics

    mcap = None
    if args.record is not None:
        mcap = Path(args.record) if args.record else out_dir / f"run-{kind}.mcap"
        if args.record and args.controller == "all":
            mcap = mcap.with_name(f"{mcap.stem}-{kind}{mcap.suffix}")
    elif position:  # the trace needs every pose: the recorder's, which the sim waits for
        mcap = out_dir / f"run-{kind}.mcap"
    overrides = out_dir / f"params-{kind}.yaml"
    overrides.write_text(params_file_text(node_overrides(scenario, kind, namespaces, args.lockstep,
                                                         recorders=int(mcap is not None))))
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONUNBUFFERED"] = "1"
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # Ctrl-C: KeyboardInterrupt, our cleanup
    monitor = RunMonitor(namespaces)
    # what the controller reads: altitude, or (hold: position) pose and imu
    monitor.controller_reads = topics.IMU if position_ros.holds_position(kind) else topics.ALTITUDE
    # The monitor takes a controller_state per step (lockstep: ~1,500/s): rclpy's
    # EventsExecutor takes one for about a third of the SingleThreadedExecutor's CPU.
    executor = EventsExecutor()
    executor.add_node(monitor)
    group = ProcessGroup()
    echo = ((lambda line: "WARN" in line or "ERROR" in line or "FATAL" in line) if args.quiet
            else (lambda line: True))
    failed: Optional[str] = None
    interrupted = False
    flown: dict[str, Any] = {}
    try:
        try:
            failed = _start_and_follow(executor, monitor, group, scenario, kind, args, params_file,
                                       overrides, env, echo, namespaces, mcap)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            statuses = group.stop()
            executor.shutdown()
        if failed or interrupted:
            flown = _flown(monitor, mcap, namespaces, scenario, position)
    finally:
        monitor.destroy_node()
        rclpy.try_shutdown()
    if failed:
        say(f"error: {failed} exited (status {statuses.get(failed)}); stopped the others")
    if failed or interrupted:
        raise PartialRun(flown, EXIT_INTERRUPTED if interrupted else EXIT_CHILD_FAILED,
                         "interrupted" if interrupted else f"{failed} exited")
    if position:
        return position_ros.traces_of_run(mcap, namespaces, scenario)
    if mcap is not None:  # the recording is complete; the live monitor may have skipped samples
        from fuzzy_hover_control.mission.recorder import samples_from_mcap
        samples = samples_from_mcap(mcap, namespaces)
    else:
        samples = {ns: (monitor.altitude[ns], monitor.state[ns], monitor.wind[ns]) for ns in namespaces}
    return {ns or "/": _trace(*samples[ns], scenario) for ns in namespaces}


def _start_and_follow(executor, monitor, group, scenario, kind, args, params_file, overrides,
                      env, echo, namespaces, mcap) -> Optional[str]:
    """Start the nodes (see _NODES) and follow the run; a dead child's name or None."""
    from quad_sim.ros import topics
    readers = 1  # of each stream before the sim starts: the monitor, and the recorder if any
    try:
        if mcap is not None:
            cmd = [find_executable("hover_record") or "hover_record", str(mcap),
                   "--until-s", str(scenario.duration_s), "--namespaces", *namespaces]
            cmd += ["--clock"] if args.lockstep else []
            # lockstep with wind: a wind sample per /clock tick, every one of them recorded
            windy = scenario.gust is not None or scenario.turbulence is not None
            cmd += ["--until-wind"] if args.lockstep and windy else []
            group.start("hover_record", cmd, env, echo=echo, may_finish=True)
            readers += 1
        if args.view:  # waited for before the sim starts, so it shows the run from t = 0 (after
            # the recorder: children[0] is the recorder)
            group.start("hover_view", [find_executable("hover_view") or "hover_view", "--ros-args",
                                       "-p", f"view_port:={args.view_port}"]
                        + (["-p", f"namespaces:={','.join(namespaces)}"] if any(namespaces) else []),
                        env, echo=echo)
            readers += 1
        for node in _NODES:
            for ns in namespaces:
                exe = find_executable(node)
                if exe is None:
                    raise SystemExit(f"[hover_bringup] {node} is neither in the ament index nor "
                                     "on PATH: source install/setup.bash (or env.sh) first")
                cmd = [exe, "--ros-args", "--params-file", str(params_file)]
                if node == "controller_node":
                    for extra in args.controller_params:
                        cmd += ["--params-file", str(extra)]
                cmd += ["--params-file", str(overrides)]
                if ns:  # each vehicle its own topics, and its own sim clock
                    cmd += ["-r", f"__ns:=/{ns}", "-r", f"{topics.CLOCK}:=/{ns}{topics.CLOCK}"]
                group.start(f"{ns + '/' if ns else ''}{node}", cmd, env, echo=echo)
            if node == "controller_node":
                _wait_for_readers(executor, monitor, group, readers)
        rviz = getattr(args, "rviz_command", None)  # set by main() with --rviz
        if rviz is not None:  # closing RViz2 ends it, not the mission
            group.start("rviz2", rviz, env, echo=lambda line: False, may_finish=True)
        if not args.lockstep:
            _release_sims(executor, monitor, group)
    except _ChildExited as exc:
        return str(exc)
    say(f"flying {scenario.name} with {kind} "
        f"({'lockstep' if args.lockstep else 'real time'}, {len(namespaces)} vehicle(s), "
        f"{scenario.duration_s:g} s)")
    failed = _follow(executor, monitor, group, scenario)
    if failed is None and mcap is not None:
        recorder = group.children[0]
        try:
            _wait_or_stop(recorder.proc, _RECORDER_DRAIN_S)
        except subprocess.TimeoutExpired:
            say(f"warning: the recorder had not caught up {_RECORDER_DRAIN_S:g} s after the end")
    return failed


def _wait_for_readers(executor, monitor, group: ProcessGroup, readers: int) -> None:
    """Before the sim starts: every controller's state and every disturbance
    node's wind are read by ``readers`` subscribers (the monitor and the
    recorder), and the controller listens for altitude. (A disturbance node
    still starting when a short lockstep run ended left a recording without
    wind.)"""
    from quad_sim.ros import domains, topics

    def missing(ns: str) -> list[str]:
        base = f"/{ns}/" if ns else "/"
        out = [f"no {who} publishes {base + t}" for t, who in
               ((topics.CONTROLLER_STATE, "controller"), (topics.WIND, "disturbance node"))
               if monitor.count_publishers(base + t) < 1]
        out += [f"{base + t} has {n} of {readers} readers" for t in
                (topics.CONTROLLER_STATE, topics.WIND, monitor.controller_reads)
                if (n := monitor.count_subscribers(base + t)) < readers]
        return out

    _wait_for(executor, group, lambda: [m for ns in monitor.namespaces for m in missing(ns)],
              "the nodes did not come up")
    # Our sims are not started yet, so any publisher of their topics now is another's: a
    # second look at the graph, seconds after the first (discovery may have been slow then).
    sim_topics = {f"{'/' + ns if ns else ''}/{t}" for ns in monitor.namespaces
                  for t in (topics.ALTITUDE, topics.POSE, topics.IMU, topics.ODOM)}
    sim_topics |= {f"{'/' + ns if ns else ''}{topics.CLOCK}" for ns in monitor.namespaces}
    found = domains.findings(monitor, set(), sim_topics)
    if found:
        raise DomainInUse(f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')} is in use: "
                          f"{'; '.join(found)}; stopped before the sim started. Run beside it "
                          "with --namespace NS or another ROS_DOMAIN_ID")


def _release_sims(executor, monitor, group: ProcessGroup) -> None:
    """Real time: the sims hold t = 0 (start_held) until every controller has answered
    its sim's first sample, the mission's graph matched; then all are released at once
    (topics.START), so the start-up of nine processes on a busy machine costs waiting,
    not a failsafe, and the vehicles' t = 0 is one instant."""
    from rclpy.duration import Duration
    from std_msgs.msg import Empty

    from quad_sim.ros import topics
    pubs = [monitor.create_publisher(Empty, f"/{ns}/{topics.START}" if ns else f"/{topics.START}",
                                     topics.PLAIN_QOS) for ns in monitor.namespaces]

    def waiting() -> list[str]:
        out = [f"{'/' + ns if ns else ''}/{topics.CONTROLLER_STATE}: its sim's first sample "
               "not answered yet" for ns in monitor.namespaces if not monitor.state[ns]]
        return out + [f"no sim reads {p.topic_name}" for p in pubs if p.get_subscription_count() < 1]

    _wait_for(executor, group, waiting, "the sims were not ready to start")
    for pub in pubs:
        pub.publish(Empty())
    for pub in pubs:
        if not pub.wait_for_all_acked(Duration(seconds=_START_TIMEOUT_S)):
            raise SystemExit(f"[hover_bringup] error: {pub.topic_name}: the sim did not take the "
                             f"start within {_START_TIMEOUT_S:g} s")


def _wait_for(executor, group: ProcessGroup, missing, what: str) -> None:
    """Spin until ``missing()`` lists nothing, for _START_TIMEOUT_S at most; a child that
    exits meanwhile raises _ChildExited, the timeout ends the run naming what is missing."""
    deadline = time.monotonic() + _START_TIMEOUT_S
    while missing():
        executor.spin_once(timeout_sec=0.05)
        _check_stop()
        dead = group.first_exited()
        if dead is not None:
            raise _ChildExited(dead.name)
        if time.monotonic() > deadline:
            raise SystemExit(f"[hover_bringup] error: {what} within {_START_TIMEOUT_S:g} s: "
                             f"{'; '.join(missing())}")


class _ChildExited(Exception):
    pass


def _follow(executor, monitor, group: ProcessGroup, scenario: Scenario) -> Optional[str]:
    """Spin until sim time reaches the scenario's end; the name of a dead child, if any."""
    next_report = 0.0
    last_t, last_change = -1.0, time.monotonic()
    while True:
        batch_end = time.monotonic() + _CHECK_PERIOD_S
        while time.monotonic() < batch_end:  # callbacks first; the checks below are slower
            time.sleep(_MONITOR_BATCH_S)
            _drain(executor, monitor)
        _check_stop()
        dead = group.first_exited()
        if dead is not None:
            return dead.name
        t = monitor.sim_time_s()
        if t != last_t:
            last_t, last_change = t, time.monotonic()
        elif time.monotonic() - last_change > _STALL_TIMEOUT_S:
            raise SystemExit(f"[hover_bringup] error: sim time stuck at {t:.3f} s for "
                             f"{_STALL_TIMEOUT_S:g} s")
        if t >= next_report:
            _progress(monitor, scenario, t)
            next_report += 1.0
        if t >= scenario.duration_s:
            return None


def _drain(executor, monitor) -> None:
    """Take every sample waiting in the monitor's readers (they keep 2000 each)."""
    while True:
        n = monitor.received
        executor.spin_once(timeout_sec=0.0)
        if monitor.received == n:
            return


def _wait_or_stop(proc, timeout_s: float) -> None:
    """Wait for a process, but give way to Ctrl-C at once."""
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None:
        _check_stop()
        if time.monotonic() > deadline:
            raise subprocess.TimeoutExpired(proc.args, timeout_s)
        time.sleep(0.05)


def _phase(scenario: Scenario, t: float, z: float) -> str:
    g = scenario.gust
    if g is not None and g.start_s <= t < g.end_s:
        return "gust"
    band = 0.02 * abs(scenario.setpoint_m - scenario.initial_altitude_m)
    if abs(z - scenario.setpoint_m) <= band:
        return "hold"
    return "recover" if g is not None and t >= g.end_s else "climb"


def _progress(monitor, scenario: Scenario, t: float) -> None:
    parts = []
    for ns, samples in monitor.altitude.items():
        if samples:
            z = samples[-1][1]
            parts.append(f"{ns + ': ' if ns else ''}z {z:6.3f} m ({_phase(scenario, t, z)})")
    say(f"t = {t:5.1f} / {scenario.duration_s:g} s  " + "  ".join(parts))


def _trace(altitude, state, wind_samples, scenario: Scenario) -> Trace:
    """A Trace of one vehicle from (stamp, value) samples; one row per distinct stamp.
    Its setpoint is the one the controller flew to at each sample (controller_state),
    the last one before where a state is missing, the scenario's before the first."""
    import numpy as np
    alt: dict[float, float] = {}
    for t, z in altitude:
        alt.setdefault(t, z)
    ts = np.array(sorted(t for t in alt if t <= scenario.duration_s + 1e-9))
    z = np.array([alt[t] for t in ts])
    cmd = {s[0]: s[1] for s in state}
    sat = {s[0]: s[2] for s in state}
    flown = {s[0]: s[4] for s in state}
    setpoint, last = np.empty(len(ts)), scenario.setpoint_m
    for k, t in enumerate(ts):
        last = setpoint[k] = flown.get(t, last)
    wind_t = [w[0] for w in wind_samples]
    wind_v = [w[1] for w in wind_samples]
    nan = np.full(len(ts), np.nan)
    wind = np.interp(ts, wind_t, wind_v, left=0.0) if wind_t else np.zeros(len(ts))
    return Trace(ts, z, nan.copy(), setpoint,
                 np.array([cmd.get(t, np.nan) for t in ts]), wind, nan.copy(), nan.copy(), nan.copy(),
                 np.array([bool(sat.get(t, False)) for t in ts]))


# -------------------------------------------------------------------- output
def _partial(run: PartialRun, scenario: Scenario, out_dir: Path, plot: bool, position: bool) -> int:
    """What a flight stopped early leaves: a CSV per trace and, with ``plot``, the
    figure, each named ``...-partial``; the last line says what was written."""
    traces = {label: tr for label, tr in run.traces.items() if len(tr.t_s)}
    if not traces:
        say(f"{run.why}; nothing was flown; all nodes stopped")
        return run.status
    t_end = max(float(tr.t_s[-1]) for tr in traces.values())
    for label, tr in traces.items():
        name = label.replace(" ", "-").replace("/", "")
        if position:   # labels are file stems here (over_dds in _fly_position)
            position_mission.write_csv(tr, out_dir / f"position-{name}-partial.csv")
        else:
            write_csv(tr, out_dir / f"altitude-{name}-partial.csv")
    wrote = "partial CSV"
    if plot:
        from fuzzy_hover_control.mission import plots
        title = f"{scenario.name}: PARTIAL, {run.why} at t = {t_end:.1f} of {scenario.duration_s:g} s"
        draw = plots.plot_position if position else plots.plot_mission
        draw(traces, scenario, out_dir / f"{scenario.name}-partial.png", title=title)
        wrote = "partial CSV and figure"
    say(f"{run.why} at t = {t_end:.1f} s of {scenario.duration_s:g} s: {wrote} in {out_dir}; "
        "all nodes stopped")
    return run.status


def write_csv(trace: Trace, path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "altitude_m", "setpoint_m", "command_rad_s", "wind_z_m_s", "saturated"])
        for row in zip(trace.t_s, trace.altitude_m, trace.setpoint_m, trace.command_rad_s,
                       trace.wind_z_m_s, trace.saturated):
            w.writerow([f"{row[0]:.6f}", f"{row[1]:.6f}", f"{row[2]:.3f}", f"{row[3]:.3f}",
                        f"{row[4]:.3f}", int(row[5])])


def _fly_position(args: argparse.Namespace, scenario: Scenario, quad: QuadParams, gains: dict,
                  out_dir: Path, params_file: Path, namespaces: list[str], locks: list) -> int:
    """Position mode (mission/position_mission.py): fly (headless, or the nodes over DDS:
    mission/position_ros.py), write the CSVs, print the table."""
    done: dict[str, Any] = {}   # file stem (KIND or KIND-NS) -> trace of each flight so far

    def over_dds(kind: str) -> dict:
        partial: Optional[PartialRun] = None
        try:
            runs = fly_ros(scenario, kind, args, params_file, out_dir, namespaces, position=True)
        except PartialRun as exc:
            runs, partial = exc.traces, exc
        done.update({kind + ("" if len(runs) == 1 else f"-{ns}"): tr for ns, tr in runs.items()})
        if partial is not None:
            raise PartialRun(done, partial.status, partial.why) from None
        label = position_mission.label_of(kind)
        return {label if len(runs) == 1 else f"{label} {ns}": tr for ns, tr in runs.items()}

    try:
        _, text = position_mission.fly_and_report(
            scenario, position_mission.kinds_of(args.controller), quad, gains, out_dir,
            plot=args.plot, say=say, check_stop=_check_stop,
            fly=None if args.headless else over_dds)
    except PartialRun as exc:
        return _partial(exc, scenario, out_dir, args.plot, position=True)
    except KeyboardInterrupt:
        say("interrupted")
        return EXIT_INTERRUPTED
    except DomainInUse as exc:
        print(f"[hover_bringup] error: {exc}", file=sys.stderr)
        return EXIT_DOMAIN_IN_USE
    finally:
        for lock in locks:   # the domain is the mission's until its last flight has ended
            lock.close()
    print()
    print(text)
    print()
    say(f"CSV traces in {out_dir}")
    return 0


def main(argv: Optional[list[str]] = None) -> int:
    args = parse_args(argv)
    global _STOP
    _STOP = install_stop_handlers()
    config = find_config_dir()
    params_file = args.params_file or config / "hover.yaml"
    namespaces = [f"quad{i + 1}" for i in range(args.vehicles)] if args.vehicles > 1 else [args.namespace]
    locks: list = []
    try:
        scenario, quad, gains, notes = read_inputs(
            scenario=args.scenario, scenarios_dir=config / "scenarios", params_file=params_file,
            duration_s=args.duration, controller_params=args.controller_params,
            controller=args.controller, headless=args.headless, record=args.record)
        check_node_parameters(params_file, args.controller_params)
        out_dir = args.out or Path("runs") / f"{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
        check_out_dir(out_dir)
        if args.view:
            _check_view(args.view_port)
        locks = _claim(args, scenario, namespaces)
    except BadStart as exc:
        print(exc.line, file=sys.stderr)
        return exc.status
    except KeyboardInterrupt:
        say("interrupted; nothing was started")
        return EXIT_INTERRUPTED
    kinds = list(CONTROLLER_KINDS) if args.controller == "all" else [args.controller]
    for note in notes:
        say(note)
    args.rviz_command = rviz_command(config) if args.rviz else None
    if args.rviz and args.rviz_command is None:
        say(NOT_INSTALLED)
    say(f"scenario {scenario.name}: {scenario.description}; output in {out_dir}")
    if position_mission.is_position_run(scenario, args.controller):
        return _fly_position(args, scenario, quad, gains, out_dir, params_file, namespaces, locks)
    return _fly_altitude(args, scenario, kinds, quad, gains, out_dir, params_file, namespaces,
                         locks)


def _fly_altitude(args: argparse.Namespace, scenario: Scenario, kinds: list[str], quad: QuadParams,
                  gains: dict, out_dir: Path, params_file: Path, namespaces: list[str],
                  locks: list) -> int:
    """Altitude mode: fly each kind (headless or over DDS), write the CSVs (and the
    figure), print the table."""
    traces: dict[str, Trace] = {}
    partial: Optional[PartialRun] = None
    try:
        for kind in kinds:
            if args.headless:
                traces[kind] = fly_headless(scenario, kind, quad, gains)
            else:
                try:
                    runs = fly_ros(scenario, kind, args, params_file, out_dir, namespaces)
                except PartialRun as exc:
                    runs, partial = exc.traces, exc
                for ns, tr in runs.items():
                    traces[kind if len(namespaces) == 1 else f"{kind} {ns}"] = tr
                if partial is not None:
                    return _partial(PartialRun(traces, partial.status, partial.why), scenario,
                                    out_dir, args.plot, position=False)
    except KeyboardInterrupt:
        say("interrupted; all nodes stopped")
        return EXIT_INTERRUPTED
    except DomainInUse as exc:
        print(f"[hover_bringup] error: {exc}", file=sys.stderr)
        return EXIT_DOMAIN_IN_USE
    finally:
        for lock in locks:   # the domain is the mission's until its last flight has ended
            lock.close()
    metrics = {}
    empty = [label for label, tr in traces.items() if len(tr.t_s) == 0]
    if empty:  # e.g. every sample failsafe: nothing to report on
        print(f"[hover_bringup] error: no controlled altitude sample was recorded for "
              f"{', '.join(empty)}", file=sys.stderr)
        return EXIT_CHILD_FAILED
    for label, tr in traces.items():
        write_csv(tr, out_dir / f"altitude-{label.replace(' ', '-').replace('/', '')}.csv")
        metrics[label] = evaluate(tr, scenario)
    print()
    print(table(scenario, metrics, quad=quad))
    print()
    if args.plot:
        from fuzzy_hover_control.mission.plots import plot_mission
        png = plot_mission(traces, scenario, out_dir / f"{scenario.name}.png")
        say(f"figure: {png}")
    say(f"CSV traces in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
