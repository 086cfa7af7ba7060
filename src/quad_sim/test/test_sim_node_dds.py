"""sim_node over real DDS: rate, physics, bad input, stale commands, lockstep, config, wind.

Each test starts ``sim_node`` as a process in a ROS domain of its own (the
``ros`` fixture) and talks to it only through its topics and services. The
test client plays the controller where one is needed: it answers each
``altitude`` sample with a ``motor_speeds`` command stamped with that sample.
Waits are on conditions; the only timed windows are measurements.

Float fields are always given Python floats: with the ROS wheels in use an
``int`` assigned to a float64 field is serialised as garbage (``3`` arrives
as ``5e-324``).
"""

from __future__ import annotations

import math
import re
import statistics
import time
from pathlib import Path
from typing import Callable, Optional

import pytest
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter, parameter_value_to_python

from geometry_msgs.msg import PoseStamped, Vector3Stamped
from hover_msgs.msg import Altitude, MotorSpeeds
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s, vehicle_constants
from quad_sim.ros import topics
from rosgraph_msgs.msg import Clock

pytestmark = pytest.mark.dds

P = QuadParams()
C = vehicle_constants(P)
W_MIN, W_MAX = P.min_rotor_speed_rad_s, P.max_rotor_speed_rad_s
HOVER_W = 870.26  # rad/s, the brief's hover speed for the PD law (the sim's is 870.3)
DT_NS = 2_000_000  # 500 Hz


def override(tmp_path: Path, name: str, node: str = "/**/sim_node", **values) -> Path:
    """A second params file with a node-specific section (wins over hover.yaml's)."""
    lines = [f"{node}:", "  ros__parameters:"]
    for k, v in values.items():
        lines.append(f"    {k}: {v!r}" if not isinstance(v, str) else f'    {k}: "{v}"')
    path = tmp_path / f"{name}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def pd_law(setpoint_m: float = 2.0, kp: float = 40.0, kd: float = 40.0):
    def law(stamp_ns: int, z: float, vz: float) -> float:
        return min(W_MAX, max(W_MIN, HOVER_W + kp * (setpoint_m - z) - kd * vz))
    return law


def ns_s(ns: int) -> float:
    return ns * 1e-9


class Vehicle:
    """The client's view of one sim: its altitude samples and, optionally, a controller."""

    def __init__(self, ros, prefix: str = "", law: Optional[Callable] = None):
        self.ros = ros
        self.law = law
        self.samples: list[tuple[int, float, float]] = []  # (stamp [ns], z [m], vz [m/s])
        self.pub = ros.node.create_publisher(MotorSpeeds, prefix + topics.MOTOR_SPEEDS,
                                             topics.STREAM_QOS)
        self.sub = ros.node.create_subscription(Altitude, prefix + topics.ALTITUDE, self._on,
                                                topics.STREAM_QOS)
        self.extra: Optional[Callable[[], None]] = None  # called after each answer

    def _on(self, m: Altitude) -> None:
        self.samples.append((m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                             m.altitude_m, m.vertical_velocity_m_s))
        if self.law is not None:
            w = self.law(self.samples[-1][0], m.altitude_m, m.vertical_velocity_m_s)
            if w is None:
                return
            w = float(w)
            cmd = MotorSpeeds()
            cmd.header.stamp = m.header.stamp
            cmd.header.frame_id = topics.BODY_FRAME
            cmd.rotor_speeds_rad_s = [w, w, w, w]
            self.pub.publish(cmd)
            if self.extra is not None:
                self.extra()

    def wait_connected(self, timeout_s: float = 15.0) -> None:
        self.ros.spin_until(lambda: self.pub.get_subscription_count() >= 1 and self.samples,
                            timeout_s, "sim_node matched and publishing altitude")

    @property
    def t_s(self) -> float:
        """Time of the last sample relative to the first [s]."""
        return ns_s(self.samples[-1][0] - self.samples[0][0])

    def since(self, t0_ns: int) -> list[tuple[int, float, float]]:
        return [s for s in self.samples if s[0] >= t0_ns]


def slope(samples, index: int = 2) -> float:
    """Least-squares d(sample[index])/dt over samples [per s]."""
    ts = [ns_s(s[0]) for s in samples]
    ys = [s[index] for s in samples]
    tm, ym = statistics.fmean(ts), statistics.fmean(ys)
    return (sum((t - tm) * (y - ym) for t, y in zip(ts, ys))
            / sum((t - tm) ** 2 for t in ts))


def log_of(proc) -> str:
    return proc.log_path.read_text(errors="replace")


def max_thrust_accel() -> float:
    return 4.0 * P.thrust_coeff_n_s2 * W_MAX ** 2 / P.mass_kg - P.gravity_m_s2


# ------------------------------------------------------------------ 1. rate floor

def test_realtime_rate_floor_exact_stamps_and_rest_on_the_ground(ros, hover_yaml):
    """Poses and altitudes keep coming in real time (a floor of 4,000 in 10 s: a host
    stall of up to 2 s costs its samples, since the sim re-anchors 50 ms behind instead of
    catching up; the 500 Hz target, within 0.2 %, is the benchmark's: make bench, item 1),
    altitude stamps exactly 2 ms apart; with no controller (stale 'hover' policy,
    exactly the weight) it never leaves the ground."""
    sim = ros.start("sim_node", params_file=hover_yaml)
    arrivals: list[float] = []
    ros.node.create_subscription(PoseStamped, topics.POSE, lambda m: arrivals.append(time.monotonic()),
                                 topics.STREAM_QOS)
    alt = Vehicle(ros)
    ros.spin_until(lambda: arrivals and alt.samples, 15.0, "the first pose and altitude")
    n0, a0 = len(arrivals), len(alt.samples)
    ros.spin_for(10.0)
    assert sim.alive()
    window = arrivals[n0:]
    samples = alt.samples[a0:]
    periods = sorted(b - a for a, b in zip(window, window[1:]))
    pct = lambda q: periods[int(q * (len(periods) - 1))] * 1e3  # noqa: E731
    print(f"\npose: {len(window)} in 10 s = {len(window) / 10.0:.1f} Hz; arrival period "
          f"p50 {pct(0.5):.3f} ms, p99 {pct(0.99):.3f} ms, max {periods[-1] * 1e3:.3f} ms; "
          f"altitude: {len(samples)}")
    assert len(window) >= 4000
    assert len(samples) >= 4000
    steps = [b[0] - a[0] for a, b in zip(samples, samples[1:])]
    bad = [d for d in steps if abs(d - DT_NS) > 1000]
    assert not bad, f"{len(bad)} altitude stamp steps differ from 2 ms by > 1 us: {bad[:5]}"
    assert all(z == 0.0 and vz == 0.0 for _, z, vz in samples), "the vehicle left the ground"


# ------------------------------------------------------------- 2. climb and hover

def test_pd_controller_over_dds_climbs_from_the_ground_to_2_m(ros, hover_yaml):
    ros.start("sim_node", params_file=hover_yaml)
    v = Vehicle(ros, law=pd_law(2.0))
    v.wait_connected()
    assert v.samples[0][1] == 0.0
    ros.spin_until(lambda: v.samples[-1][1] >= 1.9, 10.0, "the vehicle to reach 1.9 m")
    t_reach = v.t_s
    t1 = v.samples[-1][0]
    ros.spin_until(lambda: ns_s(v.samples[-1][0] - t1) >= 1.5, 5.0, "1.5 s more of samples")
    after = v.since(t1)
    zs = [z for _, z, _ in after]
    print(f"\nreached 1.9 m after {t_reach:.2f} s; next 1.5 s: z in [{min(zs):.3f}, {max(zs):.3f}] m")
    assert 1.5 < min(zs) and max(zs) < 2.6
    assert all(math.isfinite(z) for z in zs)


def test_realtime_end_time_holds_the_last_sample_and_sends_it_again(ros, hover_yaml, tmp_path):
    """At end_time_s the real-time sim stops stepping and sends its last sample
    again every 0.1 s (the same stamp and state) until stopped, so a
    controller's watchdog and a late reader see the present."""
    extra = override(tmp_path, "end", end_time_s=1.0)
    sim = ros.start("sim_node", "--params-file", str(extra), params_file=hover_yaml)
    v = Vehicle(ros, law=pd_law(2.0))
    v.wait_connected()
    end_ns = 1_000_000_000                          # sim time: stamps count from t = 0
    ros.spin_until(lambda: v.samples[-1][0] >= end_ns, 10.0, "the sample at end_time_s")
    n_end = next(i for i, s in enumerate(v.samples) if s[0] >= end_ns)
    ros.spin_for(0.65)
    held = v.samples[n_end:]
    assert sim.alive()
    assert {s[0] for s in held} == {end_ns}, "a step after end_time_s"
    assert len({s[1:] for s in held}) == 1, "the held state changed"
    assert 4 <= len(held) - 1 <= 8, f"{len(held) - 1} repeats in 0.65 s (0.1 s period)"
    assert "holding the state until stopped" in log_of(sim)


def test_realtime_stall_is_logged_and_sim_time_goes_on_without_a_burst(ros, hover_yaml):
    """A sim process stopped for 0.3 s (SIGSTOP, as a host stall would) logs how
    far behind it fell; then its stamps go on 2 ms apart from where they were
    (sim time paused, no gap) at 500 Hz, without a burst of catch-up steps."""
    import os
    import signal
    sim = ros.start("sim_node", params_file=hover_yaml)
    arrivals: list[float] = []
    v = Vehicle(ros)
    ros.node.create_subscription(Altitude, topics.ALTITUDE, lambda m: arrivals.append(time.monotonic()),
                                 topics.STREAM_QOS)
    ros.spin_until(lambda: len(arrivals) > 200 and len(v.samples) > 200, 15.0, "200 samples")
    os.kill(sim.pid, signal.SIGSTOP)
    time.sleep(0.3)
    os.kill(sim.pid, signal.SIGCONT)
    resumed = time.monotonic()
    ros.spin_for(1.0)
    assert sim.alive()
    steps = {b[0] - a[0] for a, b in zip(v.samples, v.samples[1:])}
    assert steps == {DT_NS}, f"stamp steps {sorted(steps)[:5]} (want only 2 ms)"
    first = sum(1 for t in arrivals if resumed <= t < resumed + 0.2)
    print(f"\n{first} samples in the first 0.2 s after the stall (500 Hz: 100; a catch-up burst: ~250)")
    assert first < 160
    ros.spin_until(lambda: "ms behind at t =" in log_of(sim), 5.0, "the stall's warning")


# --------------------------------------------------------------- 3. bad commands

BAD = ([math.nan] * 4, [math.inf] * 4, [-math.inf] * 4, [-1.0] * 4,
       [900.0, math.nan, 900.0, 900.0], [900.0, 900.0, 900.0, -0.5])


def _cmd(speeds, stamp=None) -> MotorSpeeds:
    m = MotorSpeeds()
    if stamp is not None:
        m.header.stamp = stamp
    m.rotor_speeds_rad_s = [float(w) for w in speeds]
    return m


def test_bad_commands_are_rejected_and_a_huge_one_is_clamped(ros, hover_yaml):
    sim = ros.start("sim_node", params_file=hover_yaml)
    poses: list[tuple[float, ...]] = []
    ros.node.create_subscription(
        PoseStamped, topics.POSE,
        lambda m: poses.append((m.pose.position.x, m.pose.position.y, m.pose.position.z,
                                m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                                m.pose.orientation.w)), topics.STREAM_QOS)
    v = Vehicle(ros)
    v.wait_connected()
    # Phase 1: a burst of bad commands only, as fast as the client publishes.
    sent = 0
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        v.pub.publish(_cmd(BAD[sent % len(BAD)]))
        sent += 1
        ros.executor.spin_once(timeout_sec=0.0)
    ros.spin_until(lambda: "rejected motor command" in sim.output(), 5.0, "the rejection warning")
    assert sim.alive()
    assert all(z == 0.0 for _, z, _ in v.samples), "a bad command moved the vehicle"
    warnings = sim.output().count("rejected motor command")
    print(f"\nphase 1: {sent} bad commands in 1 s ({sent:.0f}/s); {warnings} warning line(s)")
    assert warnings <= 2, "the warning is not throttled"

    # Phase 2: answer each sample with 1e12 rad/s, each followed by a NaN command.
    v.law = lambda stamp_ns, z, vz: 1e12
    v.extra = lambda: v.pub.publish(_cmd(BAD[0]))
    ros.spin_until(lambda: v.samples[-1][1] > 0.0, 5.0, "lift-off")
    lift = v.samples[-1][0]
    ros.spin_until(lambda: ns_s(v.samples[-1][0] - lift) >= 0.5, 5.0, "0.5 s of climbing")
    climb = v.since(lift)
    a = slope(climb)
    assert all(math.isfinite(z) and math.isfinite(vz) for _, z, vz in v.samples)
    assert len(poses) > 500 and all(all(map(math.isfinite, p)) for p in poses)
    print(f"phase 2: vertical acceleration {a:.3f} m/s^2 (max thrust, no drag: "
          f"{max_thrust_accel():.3f})")
    assert 0.9 * max_thrust_accel() < a <= 1.001 * max_thrust_accel()
    assert sim.alive()
    v.law = None
    assert sim.stop() == 0
    tail = log_of(sim)
    assert "commands accepted" in tail
    rejected = int(tail.split("rejected ")[-1].split(";")[0])
    print("sim: " + next(line for line in tail.splitlines() if "stopped at" in line))
    assert rejected >= 100


# ---------------------------------------------------------- 4. stale command policy

class ClimbThenSilence:
    """950 rad/s for ``climb_ns`` of sim time from the first sample answered, then nothing."""

    def __init__(self, climb_ns: int = 500_000_000):
        self.climb_ns, self.t0 = climb_ns, None
        self.last_sent_wall_s = math.inf  # monotonic time of the last command sent

    def __call__(self, stamp_ns, z, vz):
        self.t0 = stamp_ns if self.t0 is None else self.t0
        if stamp_ns - self.t0 >= self.climb_ns:
            return None
        self.last_sent_wall_s = time.monotonic()
        return 950.0


def test_stale_policy_hover_holds_vertical_speed_min_sinks_hold_keeps_climbing(ros, hover_yaml,
                                                                               tmp_path):
    """Three sims (one namespace each) start 5 m up; 0.5 s of climb commands, then silence.

    After command_timeout_s (0.2 s) the policy rules, and the sim says so with
    the sim time. The cheapest observable that tells the three apart is the
    vertical acceleration from then on: 'hover' ~0 (weight exactly balanced,
    only drag), 'min' ~-3.5 m/s^2, 'hold' ~+1.8 m/s^2 (950 rad/s kept).

    The window starts from the sim's own line, not from the last command
    sent: on a busy machine this client answers late, and the sim (which
    times a command from its arrival) goes stale later (CI once measured
    'min' at -1.9 m/s^2 with a window fixed 0.8 s after the first command).
    It is the sim's last line on the command, read once the throttle period
    (2 s) has passed since this client's last command: a client that stalls
    more than 0.2 s and then sends its backlog makes the sim go stale, fresh
    and stale again, and the first line then precedes a climbing stretch
    (CI once measured 'min' at +0.5 m/s^2 from the first line)."""
    policies = ("hover", "min", "hold")
    vehicles, laws, sims = {}, {}, {}
    for pol in policies:
        extra = override(tmp_path, pol, initial_z_m=5.0, command_timeout_s=0.2,
                         stale_command_policy=pol)
        sims[pol] = ros.start("sim_node", "-r", f"__ns:=/{pol}", "--params-file", str(extra),
                              params_file=hover_yaml, name=f"sim_{pol}")
        vehicles[pol] = Vehicle(ros, f"/{pol}/")
    for pol, v in vehicles.items():
        v.wait_connected()
        laws[pol] = v.law = ClimbThenSilence()
    stale_ns: dict[str, int] = {}
    said_rad_s: dict[str, float] = {}  # the rotor speed the line says the policy gives

    said_s = 2.0 + 0.2 + 0.1  # throttle period + command timeout + margin [s]

    def window_ready():
        for pol in policies:
            if time.monotonic() - laws[pol].last_sent_wall_s < said_s:
                continue
            lines = re.findall(r"no valid motor command for 0.2 s at t = ([0-9.]+) s: "
                               rf"stale_command_policy {pol}, rotors at ([0-9.]+) rad/s"
                               r"|(motor commands again)", sims[pol].output())
            if lines and not lines[-1][2]:  # the last word is 'stale', not 'fresh'
                stale_ns[pol] = int(round(float(lines[-1][0]) * 1e9))
                said_rad_s[pol] = float(lines[-1][1])
        return len(stale_ns) == 3 and all(
            vehicles[p].samples[-1][0] >= stale_ns[p] + 700_000_000 for p in policies)
    ros.spin_until(window_ready, 25.0, "each sim's last stale line and 0.7 s of samples after it")
    acc, model = {}, {}
    rotor_rad_s = {"hover": hover_rotor_speed_rad_s(P), "min": W_MIN, "hold": 950.0}
    for pol in policies:
        # the timeout counts from the last command's arrival, 0.5 s of climb after the first
        assert stale_ns[pol] >= laws[pol].t0 + 700_000_000 - 2_000_000, pol
        assert said_rad_s[pol] == round(rotor_rad_s[pol], 1), pol
        win = [s for s in vehicles[pol].samples
               if stale_ns[pol] + 100_000_000 <= s[0] <= stale_ns[pol] + 700_000_000]
        # 300 samples were sent in the window; a slope needs a few dozen, and this client's
        # reader (three vehicles in one process) got one in four on a loaded host
        assert len(win) >= 50
        assert all(math.isfinite(z) for _, z, _ in win)
        acc[pol] = slope(win)
        vz = statistics.fmean(v for _, _, v in win)
        # the model's vertical acceleration at the window's mean speed: thrust - g - drag
        model[pol] = (4.0 * C.thrust_per_mass * rotor_rad_s[pol] ** 2 - C.gravity_m_s2
                      - C.drag_z_per_m * vz * abs(vz))
    print("\nvertical acceleration after the command went stale (model): "
          + ", ".join(f"{p} {acc[p]:+.3f} ({model[p]:+.3f}) m/s^2" for p in policies))
    for pol in policies:  # 'hover' ~0, 'min' ~-3.5, 'hold' ~+1.8, each less its drag
        assert abs(acc[pol] - model[pol]) < 0.1, (pol, acc[pol], model[pol])


# ------------------------------------------------------------------- 5. lockstep

LOCKSTEP_STEPS = 1500  # 3 s of sim time


def _lockstep_run(ros, hover_yaml, tmp_path, run: str):
    extra = override(tmp_path, f"lockstep_{run}", time_mode="lockstep")
    sim = ros.start("sim_node", "-r", f"__ns:=/{run}", "--params-file", str(extra),
                    params_file=hover_yaml, name=f"sim_{run}")
    clock: list[int] = []
    ros.node.create_subscription(
        Clock, topics.CLOCK, lambda m: clock.append(m.clock.sec * 1_000_000_000 + m.clock.nanosec),
        topics.CLOCK_QOS)
    v = Vehicle(ros, f"/{run}/", law=pd_law(2.0))
    v.wait_connected()
    t0 = time.monotonic()
    last_ns = LOCKSTEP_STEPS * DT_NS
    # /clock of a step goes out after its altitude (the controller's input first): wait for both
    ros.spin_until(lambda: v.samples[-1][0] >= last_ns and clock and clock[-1] >= last_ns, 30.0,
                   f"{LOCKSTEP_STEPS} lockstep steps")
    wall = time.monotonic() - t0
    assert sim.stop() == 0
    # One value per step (a sample the sim sent again while waiting is a duplicate).
    trace = {}
    for stamp, z, vz in v.samples:
        if stamp <= last_ns:
            assert trace.setdefault(stamp, (z, vz)) == (z, vz), "a resent sample changed"
    assert sorted(trace) == [k * DT_NS for k in range(LOCKSTEP_STEPS + 1)]
    assert clock and clock[-1] >= last_ns and clock == sorted(clock)
    # No wind to wait for: /clock only keeps its readers' time, every clock_decimation steps
    # (hover.yaml: 5), each tick once or resent
    assert {c % (5 * DT_NS) for c in clock} == {0} and len(set(clock)) >= LOCKSTEP_STEPS // 5
    return [trace[k] for k in sorted(trace)], wall, log_of(sim)


def test_lockstep_is_bit_identical_across_runs(ros, hover_yaml, tmp_path):
    """Two lockstep runs of the same law give the same trace, bit for bit, with no step
    taken on a timeout. How much faster than real time is the benchmark's (make bench,
    item 4: >= 3x); here the factor is only printed."""
    a, wall_a, log_a = _lockstep_run(ros, hover_yaml, tmp_path, "run1")
    b, wall_b, log_b = _lockstep_run(ros, hover_yaml, tmp_path, "run2")
    sim_s = LOCKSTEP_STEPS * DT_NS * 1e-9
    print(f"\nlockstep {LOCKSTEP_STEPS} steps: real-time factor {sim_s / wall_a:.2f} and "
          f"{sim_s / wall_b:.2f}; final altitude {a[-1][0]:.6f} m")
    assert a[-1][0] > 1.0  # the PD law did climb
    assert a == b  # bit for bit
    for log in (log_a, log_b):
        assert "no command for" not in log, "lockstep stepped on a timeout"


def test_lockstep_resends_waits_at_t0_and_steps_on_after_its_timeout(ros, hover_yaml, tmp_path):
    """Nobody answers: sample 0 is sent again every 0.1 s and the sim waits at
    t = 0 (logged once). Then the client answers samples 0, 1 and 2 only: the
    sim resends sample 3, and after lockstep_timeout_s (0.3 s) steps with the
    last command, warns, and publishes sample 4."""
    extra = override(tmp_path, "lockstep_timeout", time_mode="lockstep", lockstep_timeout_s=0.3)
    sim = ros.start("sim_node", "--params-file", str(extra), params_file=hover_yaml)
    armed, answered = [False], []

    def law(stamp_ns, z, vz):
        if armed[0] and len(answered) < 3 and stamp_ns not in answered:
            answered.append(stamp_ns)
            return HOVER_W
        return None
    v = Vehicle(ros, law=law)
    v.wait_connected()
    ros.spin_until(lambda: len(v.samples) >= 4, 5.0, "sample 0 sent again while nobody answers")
    assert all(s[0] == 0 for s in v.samples)                 # held at t = 0
    assert log_of(sim).count("waiting for the first motor command at t = 0") == 1
    armed[0] = True
    ros.spin_until(lambda: any(s[0] >= 4 * DT_NS for s in v.samples), 5.0,
                   "sample 4, after the timeout step of the unanswered sample 3")
    assert answered == [0, DT_NS, 2 * DT_NS]
    assert [s[0] for s in v.samples].count(3 * DT_NS) >= 2   # sample 3 was sent again
    log = log_of(sim)
    assert "lockstep: no command for t=0.006 s within 0.3 s; stepping with the last one" in log
    assert sim.alive()


# ------------------------------------------------------------ 6. configuration errors

def _variant(tmp_path: Path, hover_yaml: Path, name: str, old: str, new: str) -> Path:
    """hover.yaml with one line changed, as a user would edit it (one file)."""
    text = hover_yaml.read_text()
    assert old in text
    path = tmp_path / f"{name}.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_configuration_errors_exit_with_status_2_and_one_line(ros, hover_yaml, tmp_path):
    cases = {
        "rate_hz": _variant(tmp_path, hover_yaml, "type", "rate_hz: 500.0", 'rate_hz: "fast"'),
        "mass_kg": _variant(tmp_path, hover_yaml, "range", "mass_kg: 4.0", "mass_kg: -1.0"),
        "mass_kgg": _variant(tmp_path, hover_yaml, "name", "mass_kg: 4.0", "mass_kgg: 4.0"),
        "missing.yaml": tmp_path / "missing.yaml",
    }
    t0 = time.monotonic()
    procs = {what: ros.start("sim_node", params_file=path, name=f"bad_{what}")
             for what, path in cases.items()}
    for what, proc in procs.items():
        status = proc.wait(15.0)
        took = time.monotonic() - t0
        out = proc.output()
        lines = [line for line in out.splitlines() if "configuration error" in line]
        print(f"\n{what}: status {status} after {took:.2f} s: {lines}")
        assert status == 2, out
        assert len(lines) == 1, out
        assert what in lines[0]
        assert "Traceback" not in out


def _set(ros, client, name, value, type_):
    req = SetParameters.Request(parameters=[Parameter(name, type_, value).to_parameter_msg()])
    fut = client.call_async(req)
    ros.spin_until(fut.done, 5.0, f"set_parameters {name}")
    return fut.result().results[0]


def _get(ros, client, name):
    fut = client.call_async(GetParameters.Request(names=[name]))
    ros.spin_until(fut.done, 5.0, f"get_parameters {name}")
    return parameter_value_to_python(fut.result().values[0])


def test_runtime_parameter_changes_are_checked(ros, hover_yaml):
    ros.start("sim_node", params_file=hover_yaml)
    set_client = ros.node.create_client(SetParameters, "/sim_node/set_parameters")
    get_client = ros.node.create_client(GetParameters, "/sim_node/get_parameters")
    ros.spin_until(lambda: set_client.service_is_ready() and get_client.service_is_ready(), 15.0,
                   "the parameter services")
    refused = [("command_timeout_s", -5.0, Parameter.Type.DOUBLE),
               ("command_timeout_s", "soon", Parameter.Type.STRING),
               ("stale_command_policy", "sideways", Parameter.Type.STRING),
               ("rate_hz", 100.0, Parameter.Type.DOUBLE)]  # read-only
    for name, value, type_ in refused:
        before = _get(ros, get_client, name)
        r = _set(ros, set_client, name, value, type_)
        print(f"\n{name} = {value!r}: successful={r.successful}, reason={r.reason!r}")
        assert not r.successful
        assert name in r.reason
        assert _get(ros, get_client, name) == before
    r = _set(ros, set_client, "command_timeout_s", 0.25, Parameter.Type.DOUBLE)
    assert r.successful, r.reason
    assert _get(ros, get_client, "command_timeout_s") == 0.25
    r = _set(ros, set_client, "stale_command_policy", "min", Parameter.Type.STRING)
    assert r.successful, r.reason
    assert _get(ros, get_client, "stale_command_policy") == "min"


# ------------------------------------------------------------------ 7. wind effect

@pytest.mark.parametrize("publisher", ["latched", "plain"])
def test_upward_wind_lifts_a_held_vehicle_and_ends_after_wind_timeout(ros, hover_yaml, tmp_path,
                                                                      publisher):
    """Wind from a latched publisher (the disturbance node's QoS) or from a plain one
    (`ros2 topic pub` with the command line's default QoS) lifts the vehicle alike."""
    extra = override(tmp_path, "wind", initial_z_m=2.0, wind_timeout_s=0.5)
    ros.start("sim_node", "--params-file", str(extra), params_file=hover_yaml)
    v = Vehicle(ros, law=pd_law(2.0, kp=100.0, kd=80.0))
    qos = topics.LATCHED_QOS if publisher == "latched" else topics.PLAIN_QOS
    wind_pub = ros.node.create_publisher(Vector3Stamped, topics.WIND, qos)
    v.wait_connected()
    ros.spin_until(lambda: wind_pub.get_subscription_count() >= 1, 10.0, "the sim's wind subscription")
    ros.spin_until(lambda: v.t_s >= 0.3, 5.0, "0.3 s of hover")
    assert all(abs(z - 2.0) < 0.01 for _, z, _ in v.samples)

    def blow(vz: float, duration_s: float) -> None:
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            msg = Vector3Stamped()
            msg.header.stamp = ros.node.get_clock().now().to_msg()
            msg.header.frame_id = topics.WORLD_FRAME
            msg.vector.z = float(vz)
            wind_pub.publish(msg)
            ros.spin_for(0.02)

    blow(6.0, 1.5)
    t_stop = v.samples[-1][0]
    peak = max(z for _, z, _ in v.samples)
    # Nothing published now: the last 6 m/s sample is the sim's last word on the wind.
    ros.spin_until(lambda: ns_s(v.samples[-1][0] - t_stop) >= 3.0, 10.0, "3 s after the wind stopped")
    after = v.since(t_stop)
    z_end = after[-1][1]
    t_top = max(after, key=lambda s: s[1])[0]
    print(f"\nwind 6 m/s up for 1.5 s: peak {peak:.3f} m; after the last wind message the vehicle "
          f"kept rising for {ns_s(t_top - t_stop):.3f} s, altitude 3 s later {z_end:.3f} m")
    assert peak > 2.3
    assert z_end < 2.15
    assert ns_s(t_top - t_stop) < 0.5 + 0.5  # no more lift than the wind timeout + inertia allow
