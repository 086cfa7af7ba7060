"""Closed loop against the paper's section 5, headless (no ROS).

Each controller flies a 0 -> 1 m step and a 0 -> 8 m climb from the ground
with :func:`headless.fly` on the full QuadSim at 500 Hz, the loop the nodes
run in lockstep; :func:`metrics.step_metrics` measures rise (10-90 %),
settling (2 % band) and overshoot. ``pytest -s`` prints the table next to the
paper's numbers. Only what our model and design choices make meaningful is
asserted: the paper's fuzzy times depend on membership breakpoints it does
not give, so they are printed, not asserted.
"""

import math

import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.mission import compare
from fuzzy_hover_control.flight.controllers import make_controller
from fuzzy_hover_control.mission.headless import fly

CASES = tuple(c for c in compare.CASES
              if c[0] in ("fuzzy_pd (height, default)", "pd loop_shaping", "pd corke", "pid"))


@pytest.fixture(scope="module")
def rows():
    return {(r.label, r.setpoint_m): r for r in compare.table(CASES)}


def test_print_table_next_to_paper(rows):
    text = compare.format_table(rows.values())
    print("\n" + text)
    assert len(rows) == 2 * len(CASES) == 8
    assert "paper:  5.804 13.900" in text
    assert "4.020  8.975" in text


@pytest.mark.parametrize("setpoint_m", compare.SETPOINTS_M)
def test_fuzzy_pd_settles_in_2_percent_without_overshoot(rows, setpoint_m):
    m = rows[("fuzzy_pd (height, default)", setpoint_m)].metrics
    assert math.isfinite(m.settling_time_s) and m.settling_time_s < 10.0
    assert m.overshoot_pct <= 1.0
    # and it stays inside the band to the end of the 30 s run
    sc = compare.step_scenario(setpoint_m)
    tr = fly(sc, make_controller("fuzzy_pd"), dt_s=compare.DT_S)
    after = tr.t_s >= m.settling_time_s + 1e-9
    assert abs(tr.altitude_m[after] - setpoint_m).max() <= 0.02 * setpoint_m


def test_pd_corke_overshoots_12_to_25_percent(rows):
    """Corke's gains (40, 40) are underdamped on this vehicle (small-signal 1 m step)."""
    assert 12.0 <= rows[("pd corke", 1.0)].metrics.overshoot_pct <= 25.0


def test_pd_loop_shaping_climb_near_paper(rows):
    m = rows[("pd loop_shaping", 8.0)].metrics
    assert_allclose(m.rise_time_s, 5.804, rtol=0.15)
    assert math.isfinite(m.settling_time_s)


@pytest.mark.parametrize("setpoint_m", compare.SETPOINTS_M)
def test_pid_settles(rows, setpoint_m):
    m = rows[("pid", setpoint_m)].metrics
    assert math.isfinite(m.settling_time_s) and m.overshoot_pct < 5.0


def test_shortened_mission_drops_a_gust_it_no_longer_reaches(tmp_path, capsys):
    """hover_8m_gust cut to 10 s: the 15 s gust is dropped (and the user told),
    not refused; cut to 20 s it stays. The headless bring-up flies the 10 s."""
    from pathlib import Path

    from fuzzy_hover_control.cli import bringup
    from fuzzy_hover_control.mission.scenario import load_scenario
    sc = load_scenario("hover_8m_gust", Path(__file__).resolve().parents[3] / "config" / "scenarios")
    assert sc.with_duration(10.0).gust is None and sc.with_duration(10.0).duration_s == 10.0
    assert sc.with_duration(20.0).gust == sc.gust
    assert bringup.main(["--scenario", "hover_8m_gust", "--duration", "10", "--headless",
                         "--out", str(tmp_path)]) == 0
    assert "ends before the gust at 15 s: flying without the gust" in capsys.readouterr().out
