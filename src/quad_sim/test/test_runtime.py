"""Tests of the sim node's ROS-free runtime (quad_sim.runtime)."""

import dataclasses
import math

import pytest

from quad_sim.runtime import (CALM, STALE_POLICIES, TIME_MODES, AnswerWait, CommandGate,
                                   PeriodStats, SimSettings, WaitAction, WindGate)

HOVER, MIN = 870.26, 700.0


def gate(policy="hover", timeout_s=0.5):
    return CommandGate(hover_rad_s=HOVER, min_rad_s=MIN, timeout_s=timeout_s, policy=policy)


# --------------------------------------------------------------------------- CommandGate

def test_gate_accepts_a_valid_command_and_uses_it_while_fresh():
    g = gate()
    assert g.offer([900.0, 901.0, 902.0, 903.0], 1.0) is None
    assert g.command(1.0) == (900.0, 901.0, 902.0, 903.0)
    assert g.command(1.5) == (900.0, 901.0, 902.0, 903.0)  # exactly timeout_s old: still fresh
    assert (g.accepted, g.rejected) == (1, 0)
    assert not g.is_stale(1.5)


def test_gate_accepts_zero_and_huge_speeds_clamping_is_left_to_the_dynamics():
    g = gate()
    assert g.offer([0.0, 0.0, 0.0, 0.0], 0.0) is None
    assert g.offer([1e12] * 4, 0.0) is None
    assert g.command(0.0) == (1e12,) * 4


@pytest.mark.parametrize("speeds,words", [
    ([math.nan, 900.0, 900.0, 900.0], ("rotor 1", "not finite", "nan")),
    ([900.0, math.inf, 900.0, 900.0], ("rotor 2", "not finite", "inf")),
    ([900.0, 900.0, -math.inf, 900.0], ("rotor 3", "not finite", "-inf")),
    ([900.0, 900.0, 900.0, -1.0], ("rotor 4", "negative", "-1.0")),
    ([900.0, 900.0, 900.0], ("expected 4", "got 3")),
    ([900.0] * 5, ("expected 4", "got 5")),
    ([], ("expected 4", "got 0")),
])
def test_gate_rejects_bad_commands_with_a_reason_and_keeps_the_last_valid(speeds, words):
    g = gate()
    assert g.offer([910.0] * 4, 0.0) is None
    reason = g.offer(speeds, 0.1)
    assert reason is not None
    for w in words:
        assert w in reason
    assert g.command(0.2) == (910.0,) * 4
    assert (g.accepted, g.rejected) == (1, 1)
    # A rejected command does not refresh the command's age either.
    assert g.is_stale(0.51)


def test_gate_rejected_command_before_any_valid_one_leaves_the_policy_in_force():
    g = gate("min")
    assert g.offer([math.nan] * 4, 0.0) is not None
    assert g.is_stale(0.0)
    assert g.command(0.0) == (MIN,) * 4


@pytest.mark.parametrize("policy,expected", [
    ("hover", (HOVER,) * 4),
    ("hold", (950.0, 951.0, 952.0, 953.0)),
    ("min", (MIN,) * 4),
])
def test_gate_stale_policy_after_timeout(policy, expected):
    g = gate(policy, timeout_s=0.25)
    g.offer([950.0, 951.0, 952.0, 953.0], 2.0)
    assert g.command(2.25) == (950.0, 951.0, 952.0, 953.0)
    assert g.is_stale(2.2501)
    assert g.command(2.2501) == expected
    assert g.command(100.0) == expected
    # A new valid command ends the stale period at once.
    g.offer([800.0] * 4, 100.0)
    assert g.command(100.0) == (800.0,) * 4


@pytest.mark.parametrize("policy", STALE_POLICIES)
def test_gate_before_any_command(policy):
    g = gate(policy)
    # 'hold' has nothing to hold: it falls back to hover.
    assert g.command(0.0) == ((MIN,) * 4 if policy == "min" else (HOVER,) * 4)


def test_gate_reports_each_change_to_stale_and_back_once():
    g = gate("min", timeout_s=0.25)
    assert [g.poll_change(t) for t in (0.0, 1.0)] == [None, None]  # no command yet: no change
    g.offer([950.0] * 4, 2.0)
    assert g.poll_change(2.0) is None and g.poll_change(2.25) is None
    assert g.poll_change(2.2501) == "stale"
    assert g.poll_change(3.0) is None                  # said once
    g.offer([960.0] * 4, 3.0)
    assert g.poll_change(3.0) == "fresh"
    assert g.poll_change(3.1) is None
    g.offer([math.nan] * 4, 3.3)                        # a rejected command is no command
    assert g.poll_change(3.2501) == "stale"


def test_change_log_says_each_change_at_most_once_a_period_and_then_the_state_in_force():
    from quad_sim.runtime import ChangeLog
    log = ChangeLog(period_s=2.0)
    assert log.offer(None, "fresh", 0.0) is None                 # nothing changed
    assert log.offer("stale", "stale", 10.0) == ("stale", 0)
    assert log.offer("fresh", "fresh", 10.5) is None              # flapping inside the period:
    assert log.offer("stale", "stale", 11.0) is None              # counted, not said
    assert log.offer("fresh", "fresh", 11.5) is None
    assert log.offer(None, "fresh", 11.9) is None
    assert log.offer(None, "fresh", 12.0) == ("fresh", 3)         # then what rules, and how many
    assert log.offer(None, "fresh", 20.0) is None
    assert log.offer("stale", "stale", 20.0) == ("stale", 0)


def test_gate_policy_and_timeout_may_change_at_runtime():
    g = gate("hover", timeout_s=10.0)
    g.offer([950.0] * 4, 0.0)
    assert g.command(1.0) == (950.0,) * 4
    g.timeout_s, g.policy = 0.5, "min"
    assert g.command(1.0) == (MIN,) * 4


def test_gate_rejects_an_unknown_policy():
    with pytest.raises(ValueError, match="sideways"):
        gate("sideways")


# --------------------------------------------------------------------------- WindGate

def test_wind_gate_applies_a_sample_until_it_is_stale():
    w = WindGate(timeout_s=0.5)
    assert w.wind(0.0) == CALM
    assert w.offer((0.0, 0.0, 6.0), 1.0) is None
    assert w.wind(1.5) == (0.0, 0.0, 6.0)
    assert w.wind(1.5001) == CALM


@pytest.mark.parametrize("v", [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (0.0, 0.0, -math.inf),
                               (0.0, 0.0, 200.5), (0.0, 0.0)])
def test_wind_gate_rejects_bad_samples_and_keeps_the_last(v):
    w = WindGate(timeout_s=0.5, limit_m_s=200.0)
    w.offer((0.0, 0.0, 3.0), 0.0)
    assert w.offer(v, 0.1) is not None
    assert w.wind(0.2) == (0.0, 0.0, 3.0)
    assert w.wind(0.55) == CALM  # the rejected sample did not refresh it


# --------------------------------------------------------------------------- PeriodStats

def test_period_stats_summary_and_missed():
    s = PeriodStats(0.002)
    for ms in range(1, 102):  # 1 .. 101 ms
        s.add(ms * 1e-3)
    out = s.summary()
    assert out["count"] == 101
    assert out["p50_ms"] == pytest.approx(51.0)
    assert out["p99_ms"] == pytest.approx(100.0)
    assert out["max_ms"] == pytest.approx(101.0)
    assert out["rate_hz"] == pytest.approx(1.0 / 0.051)
    assert out["missed"] == 98  # 4 .. 101 ms: longer than 1.5 x 2 ms
    assert "101 steps" in s.text() and "missed 98" in s.text()


def test_period_stats_missed_threshold_is_one_and_a_half_periods():
    s = PeriodStats(0.002)
    for p in (0.002, 0.0029999, 0.003, 0.0030001, 0.010):
        s.add(p)
    assert s.missed == 2


def test_period_stats_window_and_reset():
    s = PeriodStats(0.002, window=10)
    for _ in range(10):
        s.add(0.1)
    for _ in range(10):
        s.add(0.002)
    out = s.summary()
    assert out["count"] == 20 and out["missed"] == 10
    assert out["max_ms"] == pytest.approx(2.0)  # only the last 10 periods are in the window
    s.reset_window()
    assert s.text() == "no steps yet"
    s.add(0.004)
    assert s.summary()["max_ms"] == pytest.approx(4.0)
    assert s.summary()["count"] == 21  # the count (and missed) are totals since start


def test_period_stats_empty():
    assert PeriodStats(0.002).summary() == {"count": 0}


# --------------------------------------------------------------------------- SimSettings

def test_sim_settings_defaults_are_valid():
    s = SimSettings()
    assert s.dt_s == 0.002
    assert s.time_mode in TIME_MODES and s.stale_command_policy in STALE_POLICIES


@pytest.mark.parametrize("field,value", [
    ("time_mode", "fast"), ("time_mode", "Lockstep"), ("stale_command_policy", "drop"),
    ("rate_hz", 9.99), ("rate_hz", 5000.1), ("rate_hz", math.nan), ("rate_hz", math.inf),
    ("rate_hz", "fast"), ("substeps", 0), ("substeps", 101), ("substeps", 1.5),
    ("command_timeout_s", 0.0), ("command_timeout_s", -5.0), ("wind_timeout_s", 61.0),
    ("lockstep_timeout_s", 0.0), ("initial_z_m", -0.1), ("initial_yaw_rad", 3.2),
    ("odom_decimation", 0), ("stats_period_s", -1.0), ("lockstep_wait_for_wind", 1),
    ("tf_rate_hz", -1.0), ("tf_rate_hz", 5001.0),
])
def test_sim_settings_refuses_bad_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=f"'{field}'"):
        SimSettings(**{field: value})


@pytest.mark.parametrize("field,value", [
    ("time_mode", "lockstep"), ("stale_command_policy", "min"), ("stale_command_policy", "hold"),
    ("rate_hz", 10.0), ("rate_hz", 5000), ("substeps", 100), ("initial_yaw_rad", -math.pi),
    ("stats_period_s", 0.0), ("tf_rate_hz", 0.0), ("tf_rate_hz", 5000.0),
])
def test_sim_settings_accepts_values_at_the_edges(field, value):
    s = SimSettings(**{field: value})
    assert getattr(s, field) == value


def test_sim_settings_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        SimSettings().rate_hz = 1.0  # type: ignore[misc]


# ------------------------------------------------------------------ AnswerWait
def test_answer_wait_resends_every_period_and_gives_up_after_the_timeout():
    w = AnswerWait(resend_s=0.1, timeout_s=0.35)
    w.sent(10.0, step=5, new=True)
    assert w.poll(10.05) == WaitAction()                      # not due yet
    assert w.poll(10.1) == WaitAction(resend=True)
    w.sent(10.1, step=5, new=False)
    assert w.next_resend_s == pytest.approx(10.2)
    w.sent(10.2, step=5, new=False)
    w.sent(10.3, step=5, new=False)
    assert w.poll(10.39) == WaitAction()
    assert w.poll(10.4) == WaitAction(give_up=True)           # 0.4 s since the first send
    w.sent(10.41, step=6, new=True)                           # the next sample: a new clock
    assert w.poll(10.52) == WaitAction(resend=True)


def test_answer_wait_step_zero_waits_forever_and_logs_once():
    w = AnswerWait(resend_s=0.25, timeout_s=0.5)
    w.sent(0.0, step=0)
    actions = []
    for i in range(1, 100):                                   # 25 s, 50x the timeout
        a = w.poll(i * 0.25)
        actions.append(a)
        w.sent(i * 0.25, step=0, new=False)
    assert actions[0] == WaitAction(resend=True, log_first_wait=True)
    assert all(a == WaitAction(resend=True) for a in actions[1:])


@pytest.mark.parametrize("resend, timeout", [(0.0, 1.0), (0.1, 0.0), (-1.0, 1.0)])
def test_answer_wait_refuses_non_positive_periods(resend, timeout):
    with pytest.raises(ValueError, match="must be > 0"):
        AnswerWait(resend, timeout)
