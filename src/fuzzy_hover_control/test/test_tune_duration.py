"""hover_tune --duration cuts every scenario the run flies, or refuses in one
line (issue 33; docs/tuning.md, "--duration"): altitude tuning, position
tuning with its guard, and both robustness sweeps. Each test records the
scenarios the flights were given (the simulators are wrapped, not replaced)."""

from pathlib import Path

import pytest
import yaml

from fuzzy_hover_control.cli import tune
from fuzzy_hover_control.mission import position_mission, position_robustness, robustness
from fuzzy_hover_control.mission.scenario import load_scenario
from fuzzy_hover_control.mission.tuning import cost
from fuzzy_hover_control.mission.tuning import position as tuning_position

CONFIG = Path(__file__).resolve().parents[3] / "config"


@pytest.fixture
def flown(monkeypatch):
    """(name, duration_s) of every scenario flown, by any of the simulators."""
    seen: list[tuple[str, float]] = []

    def spy(module, name):
        real = getattr(module, name)

        def wrapper(scenario, *a, **kw):
            seen.append((scenario.name, scenario.duration_s))
            return real(scenario, *a, **kw)
        monkeypatch.setattr(module, name, wrapper)

    # fly_run where each caller looks it up: position tuning and its guards, the position sweep
    for module in (position_mission, tuning_position, position_robustness):
        spy(module, "fly_run")
    spy(cost, "simulate")                # the altitude tuner's batches
    spy(tune, "fly")                     # the altitude preset's verification lines
    spy(robustness, "simulate")          # the altitude sweep
    return seen


def _one_error_line(capsys) -> str:
    """The refusal: one error line on stderr (beside any progress notes there), no data."""
    out = capsys.readouterr()
    err = [line for line in out.err.strip().splitlines() if line.startswith("[hover_tune] error")]
    assert len(err) == 1 and out.out == "", (err, out.out)
    return err[0]


def test_events_not_flown_are_those_at_or_after_the_end():
    step = load_scenario("position_step_x", CONFIG / "scenarios")
    wind = load_scenario("position_hold_wind", CONFIG / "scenarios")
    assert step.events_not_flown(4.0) == [("position step", 10.0)]
    assert step.events_not_flown(10.5) == []
    assert wind.events_not_flown(16.0) == [("turbulence", 17.0)]
    assert wind.events_not_flown(15.0) == [("gust", 15.0), ("turbulence", 17.0)]


def test_altitude_tuning_flies_every_scenario_cut(tmp_path, flown, capsys):
    out = tmp_path / "sets.yaml"
    assert tune.main(["--scenario", "hover_8m_gust", "--scenario", "step_1m", "--duration", "1.5",
                      "--popsize", "1", "--generations", "0", "--out", str(out),
                      "--workers", "1"]) == 0
    assert {name for name, _ in flown} == {"hover_8m_gust", "step_1m"}
    assert {d for _, d in flown} == {1.5}
    assert "--duration 1.5 s cuts hover_8m_gust (30 s) before its gust at 15 s: flown without it" \
        in capsys.readouterr().err


def test_altitude_robust_term_refuses_a_cut_before_its_drawn_gusts(tmp_path, flown, capsys):
    argv = ["--scenario", "hover_8m_gust", "--duration", "4", "--robust-draws", "2",
            "--out", str(tmp_path / "s.yaml"), "--workers", "1"]
    assert tune.main(argv) == 2
    assert _one_error_line(capsys) == (
        "[hover_tune] error: --duration 4: --robust-draws flies hover_8m_gust with its gust drawn "
        "to start up to 18 s; --duration must be > 18 s (or --robust-draws 0)")
    assert flown == []


def test_position_tuning_cuts_the_guard(tmp_path, flown, capsys):
    guard = tmp_path / "early_step.yaml"     # a step inside the cut: the guard keeps it
    guard.write_text(yaml.safe_dump({"mission": {
        "duration_s": 20.0, "hold": "position", "initial_position_m": [0.0, 0.0, 0.5],
        "setpoint_m": 1.0, "position_step": {"start_s": 0.5, "offset_m": [0.2, 0.0, 0.0]}}}))
    out = tmp_path / "pid.yaml"
    assert tune.main(["--controller", "cascade_pid", "--budget", "5", "--population", "5",
                      "--duration", "1.0", "--guard", str(guard), "--out", str(out),
                      "--workers", "1"]) == 0
    assert {name for name, _ in flown} == {"position_hold_wind", "early_step"}
    assert {d for _, d in flown} == {1.0}
    header = out.read_text()
    assert "tuned on position_hold_wind (1 s) (guard: early_step, 1 s)" in header
    assert "early_step (1 s): settling" in header
    assert "cuts position_hold_wind (30 s) before its gust at 15 s" in capsys.readouterr().err


def test_position_tuning_refuses_a_cut_before_the_guards_step(tmp_path, flown, capsys):
    argv = ["--controller", "fuzzy_position", "--budget", "5", "--population", "5",
            "--duration", "4", "--out", str(tmp_path / "f.yaml"), "--workers", "1"]
    assert tune.main(argv) == 2
    assert _one_error_line(capsys) == (
        "[hover_tune] error: --duration 4: the guard position_step_x steps its setpoint at 10 s; "
        "--duration must be > 10 s (or --guard none)")
    assert flown == [] and not (tmp_path / "f.yaml").exists()


def test_altitude_sweep_refuses_a_cut_before_its_drawn_gusts(flown, capsys):
    assert tune.main(["--robustness", "--draws", "2", "--duration", "4", "--workers", "1"]) == 2
    assert _one_error_line(capsys) == (
        "[hover_tune] error: --duration 4: the sweep flies hover_8m_gust with gusts drawn to "
        "start at 12..18 s; --duration must be > 18 s")
    assert flown == []


def test_altitude_sweep_flies_the_cut_scenario(flown, capsys):
    assert tune.main(["--robustness", "--draws", "1", "--duration", "18.5", "--workers", "1",
                      "--tuned", str(CONFIG / "fuzzy_pd_tuned.yaml")]) == 0
    assert flown and {f for f in flown} == {("hover_8m_gust", 18.5)}
    out = capsys.readouterr()
    assert "hover_8m_gust cut to 18.5 s" in out.out  # the table's header
    # stdout is the table alone (`--markdown > table.md`); progress went to stderr
    assert "[hover_tune]" not in out.out and "[hover_tune] pid: 1 draws in" in out.err


def test_position_sweep_flies_the_cut_scenario(flown, capsys):
    assert tune.main(["--robustness", "--controller", "position", "--draws", "1",
                      "--duration", "0.5", "--workers", "1"]) == 0
    assert flown and {f for f in flown} == {("position_hold_wind", 0.5)}
    assert "cuts position_hold_wind (30 s) before its gust at 15 s" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf"])
def test_duration_must_be_positive(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        tune.parse_args(["--duration", bad])
    assert exc.value.code == 2
    assert (f"argument --duration: invalid value: '{bad}' (a number in (0, 86400] s)"
            in capsys.readouterr().err)
