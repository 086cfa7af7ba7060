"""What the simulator node does between the physics steps, without ROS.

* :class:`SimSettings`: the node's own parameters (rate, time mode, start pose,
  command timeout and stale-command policy).
* :class:`CommandGate`: accepts or rejects rotor commands, keeps the last
  valid one, and applies the stale-command policy.
* :class:`WindGate`: accepts or rejects wind samples and forgets a wind not
  heard of for ``timeout_s`` (a dead disturbance node leaves no gust blowing).
* :class:`PeriodStats`: loop period statistics (percentiles, missed
  deadlines) for logs and benchmarks.
* :class:`AnswerWait`: while a published sample waits for its command (lockstep,
  and the real-time start gate): when to send it again, when to give up.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

from quad_sim.spec import NodeSpec, param, validate
from quad_sim.vehicle import QuadParams

TIME_MODES = ("realtime", "lockstep")
STALE_POLICIES = ("hover", "hold", "min")


@dataclasses.dataclass(frozen=True)
class SimSettings:
    """Parameters of ``sim_node`` beyond the vehicle's physics."""

    rate_hz: float = param(500.0, unit="Hz", doc="physics step and publishing rate", low=10.0, high=5000.0)
    substeps: int = param(1, unit="", doc="RK4 substeps per published step", low=1, high=100)
    time_mode: str = param("realtime", unit="-", doc="realtime: paced by the wall clock; lockstep: "
                           "the sim publishes /clock and steps when the command for the last "
                           "sample has arrived", choices=TIME_MODES)
    lockstep_timeout_s: float = param(1.0, unit="s", doc="lockstep: wall time to wait for a command "
                                      "before stepping with the last one", low=0.001, high=60.0)
    lockstep_wait_for_wind: bool = param(False, unit="-", doc="lockstep: also wait for the wind sample "
                                         "of each step (set when disturbance_node runs in lockstep)")
    command_timeout_s: float = param(0.5, unit="s", doc="a command older than this is stale",
                                     low=0.001, high=60.0)
    stale_command_policy: str = param("hover", unit="-", doc="rotor speeds while the command is stale: "
                                      "hover (open-loop hover speed), hold (last valid command), "
                                      "min (minimum speed: the vehicle sinks)", choices=STALE_POLICIES)
    wind_timeout_s: float = param(0.5, unit="s", doc="wind not heard of for this long is taken as "
                                  "zero (a dead disturbance node leaves no gust blowing)",
                                  low=0.001, high=60.0)
    initial_x_m: float = param(-1.0, unit="m", doc="start position x (world ENU); the paper: -1",
                               low=-1e4, high=1e4)
    initial_y_m: float = param(0.0, unit="m", doc="start position y (world ENU)", low=-1e4, high=1e4)
    initial_z_m: float = param(0.0, unit="m", doc="start altitude (0 = on the ground)", low=0.0, high=1e4)
    initial_yaw_rad: float = param(0.0, unit="rad", doc="start yaw about world z (ENU)",
                                   low=-math.pi, high=math.pi)
    initial_roll_rad: float = param(0.0, unit="rad", doc="start roll about body x (REP 103, ZYX)",
                                    low=-0.5, high=0.5)
    initial_pitch_rad: float = param(0.0, unit="rad", doc="start pitch about body y (REP 103, ZYX; "
                                     "positive: nose down)", low=-0.5, high=0.5)
    rotor_thrust_scale: tuple = param((1.0, 1.0, 1.0, 1.0), unit="",
                                      doc="plant fault: rotor i (Corke's order) gives this times its "
                                      "thrust and torque; four values; all 1 = nominal",
                                      low=0.0, high=2.0, low_open=True)
    start_on_first_command: bool = param(False, unit="-", doc="hold sim time at 0 (the sample "
                                         "re-sent every 0.1 s) until the first valid command "
                                         "arrives; lockstep always does")
    start_held: bool = param(False, unit="-", doc="hold sim time at 0 as start_on_first_command "
                             "does, and also until a message (std_msgs/Empty) on start; "
                             "hover_bringup sets it in real time and releases its sims together "
                             "once every controller has answered its sim's first sample")
    start_recorders: int = param(0, unit="", doc="while sim time is held at 0: also wait until this "
                                 "many recorders read the streams (pose, imu, altitude and odom each "
                                 "have that many readers besides the nodes commanding the sim); "
                                 "the sample is sent again once they have; in lockstep, each "
                                 "sample also waits while the recorder's record_progress is 1000 "
                                 "samples behind. The bringup sets it with --record and for "
                                 "position mode over DDS",
                                 low=0, high=100)
    end_time_s: float = param(0.0, unit="s", doc="stop stepping at this sim time (the last sample "
                              "answered, the state held; real time: that sample sent again every "
                              "0.1 s): readers catch up; 0 = run until stopped",
                              low=0.0, high=1e7)
    clock_decimation: int = param(5, unit="", doc="publish /clock every N-th step and at "
                                  "end_time_s (lockstep waiting for the wind: every step)", low=1, high=1000)
    odom_decimation: int = param(10, unit="", doc="publish odom every N-th step (pose and altitude "
                                 "go out every step)", low=1, high=1000)
    tf_rate_hz: float = param(100.0, unit="Hz", doc="publish /tf (world -> base_link: the pose, its "
                              "stamp) at this rate, on the steps that start each period; at or "
                              "above rate_hz: every step; 0 = off", low=0.0, high=5000.0)
    publish_imu: bool = param(True, unit="-", doc="publish imu (sensor_msgs/Imu, REP 145) with every "
                              "pose: what controller_node's position mode flies on")
    stats_period_s: float = param(10.0, unit="s", doc="log timing statistics this often (0 = only at exit)",
                                  low=0.0, high=3600.0)

    def __post_init__(self) -> None:
        validate(self)
        scale = self.rotor_thrust_scale
        if len(scale) != 4:   # each in (0, 2]: validate
            raise ValueError(f"parameter 'rotor_thrust_scale' = {list(scale)!r}: expected four "
                             "values, each in (0, 2]")

    @property
    def dt_s(self) -> float:
        return 1.0 / self.rate_hz


#: sim_node's parameters: the vehicle and its settings; these are read once at
#: start-up (a runtime change is refused rather than ignored).
SIM_NODE = NodeSpec("sim_node", {"quad": (QuadParams, ""), "sim": (SimSettings, "")},
                    read_only=("time_mode", "rate_hz", "clock_decimation", "start_on_first_command",
                               "start_held",
                               "publish_imu",
                               "start_recorders",
                               "initial_x_m", "initial_y_m", "initial_z_m", "initial_yaw_rad",
                               "initial_roll_rad", "initial_pitch_rad",
                               "tf_rate_hz"))


class CommandGate:
    """The rotor command the physics uses, guarded against bad input.

    A command is accepted only if it has exactly four finite, non-negative
    speeds; a rejected command leaves the last valid one in force and is
    counted. Speeds above or below the rotor limits are clamped by the
    dynamics, not here. When no command was accepted for ``timeout_s`` the
    policy applies: ``hover`` gives every rotor ``hover_rad_s``, ``hold``
    keeps the last valid command, ``min`` gives ``min_rad_s``.

    Lockstep asks for the command that answers a given sample
    (:meth:`command_for`): the first valid command carrying that sample's
    stamp, so a late duplicate or a controller's failsafe message sent in
    between never replaces it.
    """

    _KEEP_STAMPS = 16  # answers remembered for command_for

    def __init__(self, *, hover_rad_s: float, min_rad_s: float, timeout_s: float, policy: str) -> None:
        if policy not in STALE_POLICIES:
            raise ValueError(f"stale command policy {policy!r} is not one of {STALE_POLICIES}")
        self.hover_rad_s = hover_rad_s
        self.min_rad_s = min_rad_s
        self.timeout_s = timeout_s
        self.policy = policy
        self._last: Optional[tuple[float, float, float, float]] = None
        self._last_time_s = -math.inf
        self._answers: dict[int, tuple[float, float, float, float]] = {}
        self.rejected = 0
        self.accepted = 0
        self._stale_seen = False  # the staleness poll_change last reported

    def offer(self, speeds: Sequence[float], now_s: float, stamp_ns: Optional[int] = None) -> Optional[str]:
        """Offer a command received at ``now_s`` answering the sample ``stamp_ns``;
        returns None or why it was rejected."""
        reason = _command_problem(speeds)
        if reason is not None:
            self.rejected += 1
            return reason
        self._last = (float(speeds[0]), float(speeds[1]), float(speeds[2]), float(speeds[3]))
        self._last_time_s = now_s
        self.accepted += 1
        if stamp_ns is not None and stamp_ns not in self._answers:
            self._answers[stamp_ns] = self._last
            if len(self._answers) > self._KEEP_STAMPS:
                del self._answers[next(iter(self._answers))]
        return None

    def has_answer(self, stamp_ns: int) -> bool:
        return stamp_ns in self._answers

    def command_for(self, stamp_ns: int, now_s: float) -> tuple[float, float, float, float]:
        """The answer to sample ``stamp_ns`` if one arrived, else :meth:`command`."""
        answer = self._answers.get(stamp_ns)
        return answer if answer is not None else self.command(now_s)

    def is_stale(self, now_s: float) -> bool:
        return self._last is None or now_s - self._last_time_s > self.timeout_s

    def poll_change(self, now_s: float) -> Optional[str]:
        """"stale" the first time it is called once the command in force has
        gone stale, "fresh" once a command is in force again; None otherwise,
        and before the first valid command (the policy rules from the start,
        and that is no change)."""
        stale = self.is_stale(now_s)
        if self._last is None or stale == self._stale_seen:
            return None
        self._stale_seen = stale
        return "stale" if stale else "fresh"

    def command(self, now_s: float) -> tuple[float, float, float, float]:
        """The four rotor speeds [rad/s] to apply at ``now_s``."""
        if not self.is_stale(now_s):
            return self._last  # type: ignore[return-value]
        if self.policy == "hold" and self._last is not None:
            return self._last
        w = self.min_rad_s if self.policy == "min" else self.hover_rad_s
        return (w, w, w, w)


class ChangeLog:
    """Which of :meth:`CommandGate.poll_change`'s changes to log: each, but at
    most one line per ``period_s`` of wall time. A change inside the period
    is counted, not said; once the period is over the state then in force is
    said with that count, so the last line always tells what rules."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self.unsaid = 0              # changes since the last line
        self._said_at_s = -math.inf  # wall time of the last line [s]

    def offer(self, change: Optional[str], state: str, wall_s: float) -> Optional[tuple[str, int]]:
        """``change`` ("stale", "fresh" or None) and the ``state`` in force now:
        (what to say, changes left unsaid before it), or None."""
        if change is None and self.unsaid == 0:
            return None
        if wall_s - self._said_at_s < self.period_s:
            self.unsaid += change is not None
            return None
        said = (change if change is not None else state, self.unsaid)
        self.unsaid, self._said_at_s = 0, wall_s
        return said


def _command_problem(speeds: Sequence[float]) -> Optional[str]:
    if len(speeds) != 4:
        return f"expected 4 rotor speeds, got {len(speeds)}"
    for i, w in enumerate(speeds):
        if not math.isfinite(w):
            return f"rotor {i + 1} speed is not finite ({w})"
        if w < 0.0:
            return f"rotor {i + 1} speed is negative ({w} rad/s)"
    return None


CALM = (0.0, 0.0, 0.0)  # wind when none is known [m/s]


class WindGate:
    """The wind the physics uses, guarded against bad input and silence.

    A sample is accepted if its three components are finite and within
    ``+-limit_m_s``; a rejected one changes nothing. The last accepted sample
    applies while it is at most ``timeout_s`` old, then the wind is calm.
    """

    def __init__(self, *, timeout_s: float, limit_m_s: float = 200.0) -> None:
        self.timeout_s = timeout_s
        self.limit_m_s = limit_m_s
        self._wind = CALM
        self._time_s = -math.inf

    def offer(self, v: Sequence[float], now_s: float) -> Optional[str]:
        """Offer a wind sample (ENU, m/s) received at ``now_s``; None or why it was rejected."""
        if len(v) != 3 or not all(math.isfinite(c) and abs(c) <= self.limit_m_s for c in v):
            return (f"wind {tuple(v)}: needs 3 components, finite and within "
                    f"+-{self.limit_m_s:g} m/s")
        self._wind = (float(v[0]), float(v[1]), float(v[2]))
        self._time_s = now_s
        return None

    def wind(self, now_s: float) -> tuple[float, float, float]:
        """The wind [m/s] to apply at ``now_s``: the last sample, or calm once it is stale."""
        return self._wind if now_s - self._time_s <= self.timeout_s else CALM


class PeriodStats:
    """Loop period statistics over a window of samples [s]."""

    def __init__(self, nominal_s: float, window: int = 100_000) -> None:
        self.nominal_s = nominal_s
        self._window = window
        self._periods: list[float] = []
        self.count = 0
        self.missed = 0  # periods longer than 1.5 nominal periods

    def add(self, period_s: float) -> None:
        self.count += 1
        if period_s > 1.5 * self.nominal_s:
            self.missed += 1
        self._periods.append(period_s)
        if len(self._periods) > self._window:
            del self._periods[: len(self._periods) - self._window]

    def summary(self) -> dict[str, float]:
        """Rate and period percentiles of the current window (ms)."""
        p = sorted(self._periods)
        if not p:
            return {"count": 0}

        def pct(q: float) -> float:
            return p[min(len(p) - 1, int(q * (len(p) - 1) + 0.5))] * 1e3

        mean = sum(p) / len(p)
        return {"count": self.count, "rate_hz": 1.0 / mean if mean > 0 else math.nan,
                "p50_ms": pct(0.50), "p99_ms": pct(0.99), "max_ms": p[-1] * 1e3,
                "missed": self.missed}

    def reset_window(self) -> None:
        self._periods.clear()

    def text(self) -> str:
        s = self.summary()
        if not s.get("count"):
            return "no steps yet"
        return (f"{s['count']} steps, rate {s['rate_hz']:.2f} Hz, period p50 {s['p50_ms']:.3f} ms, "
                f"p99 {s['p99_ms']:.3f} ms, max {s['max_ms']:.3f} ms, missed {s['missed']}")


@dataclasses.dataclass(frozen=True)
class WaitAction:
    """What to do while a sample waits for its answer (:meth:`AnswerWait.poll`)."""

    resend: bool = False           # publish the waiting sample again
    give_up: bool = False          # step with the last command (warn)
    log_first_wait: bool = False   # say once that step 0 waits for the first command


class AnswerWait:
    """When a published sample that waits for its command is sent again, and
    when the wait is given up (ROS-free; times in s on any monotonic clock).

    * The sample goes out again every ``resend_s`` while unanswered: a reader
      that matched after it was published would otherwise never see it.
    * Step 0 waits as long as it takes (the controller may start late); the
      first time it has waited ``resend_s`` it is worth one log line.
    * A later step gives up after ``timeout_s`` from its first send: the sim
      then steps with the last command.

    Call :meth:`sent` with ``new=True`` when a sample goes out the first time,
    ``new=False`` when it is sent again; :meth:`poll` at any rate.
    """

    def __init__(self, resend_s: float, timeout_s: float) -> None:
        if not (resend_s > 0.0 and timeout_s > 0.0):
            raise ValueError(f"resend_s and timeout_s must be > 0 s, got {resend_s!r}, "
                             f"{timeout_s!r}")
        self.resend_s = float(resend_s)
        self.timeout_s = float(timeout_s)
        self._first_sent_s = self._sent_s = 0.0
        self._step = 0
        self._logged = False

    def sent(self, now_s: float, step: int, new: bool = True) -> None:
        """Sample ``step`` went out at ``now_s`` (first time if ``new``)."""
        self._sent_s = now_s
        if new:
            self._first_sent_s = now_s
            self._step = step

    @property
    def next_resend_s(self) -> float:
        """When the waiting sample is due again."""
        return self._sent_s + self.resend_s

    def poll(self, now_s: float) -> WaitAction:
        """The action due at ``now_s`` for the waiting sample (no answer yet)."""
        if now_s < self.next_resend_s:
            return WaitAction()
        if self._step == 0:
            first = not self._logged
            self._logged = True
            return WaitAction(resend=True, log_first_wait=first)
        if now_s - self._first_sent_s >= self.timeout_s:
            return WaitAction(give_up=True)
        return WaitAction(resend=True)
