"""Monte-Carlo robustness of the tuned sets (no ROS)."""

from pathlib import Path

import numpy as np
import pytest

from fuzzy_hover_control.mission import robustness, tuning

TUNED = Path(__file__).resolve().parents[3] / "config" / "fuzzy_pd_tuned.yaml"

#: Measured with the committed preset: fraction of 200 draws (seed 3) with
#: overshoot <= 5 % and no saturation oscillation (docs/tuning.md).
MEASURED_CRITERION_FRAC = 0.990
FLOOR_MARGIN = 0.01


@pytest.fixture(scope="module")
def tuned_sweep():
    pert = robustness.draw(200, seed=3)
    return pert, robustness.sweep("fuzzy_pd", tuning.load_tuned(TUNED), pert, seed=3)


def test_tuned_sets_regression_floor_in_a_small_monte_carlo(tuned_sweep):
    pert, res = tuned_sweep
    frac = float(robustness.criterion(res).mean())
    print(f"\ntuned, 200 draws: overshoot <= 5 % and no oscillation in {100 * frac:.1f} %;"
          f" worst {robustness.worst_case(res, pert)}")
    assert np.isfinite(res["overshoot_pct"]).all()
    assert frac >= MEASURED_CRITERION_FRAC - FLOOR_MARGIN


@pytest.mark.slow
def test_tuned_sets_meet_the_99_percent_criterion_in_1000_draws():
    """The issue's criterion on the sweep docs/tuning.md reports (1000 draws,
    seed 1): overshoot <= 5 % and no saturation oscillation in >= 99 % of
    the draws (measured 99.4 %); what the README and docs/tuning.md add:
    overshoot <= 0.53 % in every draw (worst 0.5306 %) and settled in every
    draw. The worst case is printed."""
    pert = robustness.draw(1000, seed=1)
    res = robustness.sweep("fuzzy_pd", tuning.load_tuned(TUNED), pert, seed=1)
    frac = float(robustness.criterion(res).mean())
    print(f"\ntuned, 1000 draws (seed 1): criterion met in {100 * frac:.1f} %, overshoot <= 5 % "
          f"in {100 * float(np.mean(res['overshoot_pct'] <= 5.0)):.1f} %; worst "
          f"{robustness.worst_case(res, pert)}")
    assert frac >= 0.99
    assert (res["overshoot_pct"] <= robustness.CRITERION_OVERSHOOT_PCT).all()
    assert res["overshoot_pct"].max() < 0.535      # 0.53 % to the two decimals quoted
    assert np.isfinite(res["settling_s"]).all()    # nan: never settled


def test_draws_are_seeded_flyable_and_inside_the_ranges():
    a, b = robustness.draw(300, 1), robustness.draw(300, 1)
    assert np.array_equal(a.mass_scale, b.mass_scale)
    assert np.array_equal(a.noise_std_m, b.noise_std_m)
    assert a.mass_scale.min() >= 0.8 and a.mass_scale.max() <= 1.2
    assert a.thrust_scale.min() >= 0.9 and a.thrust_scale.max() <= 1.1
    assert set(np.unique(a.delay_steps)) <= {0, 1, 2, 3}
    assert a.noise_std_m.max() <= 0.005
    assert robustness.feasible(a.mass_scale, a.thrust_scale).all()
    assert robustness.draw_stats["rejected"] > 0          # heavy/weak vehicles were redrawn
    raw = robustness.draw(300, 1, feasible_only=False)
    assert not robustness.feasible(raw.mass_scale, raw.thrust_scale).all()
    # the vehicle that needs 1005 rad/s to hover is infeasible; nominal is feasible
    assert not robustness.feasible(1.2, 0.9) and robustness.feasible(1.0, 1.0)


def test_oscillation_definition_counts_late_switches_only():
    res = {"overshoot_pct": np.array([1.0, 1.0, 6.0]),
           "oscillating": np.array([2, 3, 0]) > robustness.OSCILLATION_SWITCHES}
    assert robustness.OSCILLATION_SWITCHES == 2
    assert list(robustness.criterion(res)) == [True, False, False]
