"""The observer bandwidth trade-off of the tuned preset (docs/tuning.md).

    bash tools/with_env.sh python bench/observer_bandwidth.py [--tuned config/fuzzy_pd_tuned.yaml]

For each bandwidth: the nominal scenarios (headless.fly: settling / bound,
overshoot, gust deviation), the rotor-command noise of a light vehicle
(mass x0.82, b x1.08: hovers 58 rad/s above the rotor minimum) holding 8 m
with 5 mm of altitude noise (std over the last 5 s of 10 s, 4 seeds of
noise), and the Monte-Carlo criterion (1000 draws, seed 1). Prints a
Markdown table (~2 min). Not part of the default run.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from fuzzy_hover_control.mission import robustness
from fuzzy_hover_control.mission.fleet import Perturbations, simulate
from fuzzy_hover_control.flight.batch_controllers import BatchFuzzyPD
from fuzzy_hover_control.flight.controllers import FuzzyPD
from fuzzy_hover_control.mission.headless import evaluate, fly
from fuzzy_hover_control.mission.report import time_optimal_bound_s
from fuzzy_hover_control.mission.scenario import Scenario, load_scenario
from fuzzy_hover_control.mission.tuning import load_tuned

ROOT = Path(__file__).resolve().parents[1]
BANDWIDTHS_RAD_S = (5.0, 10.0, 20.0, 40.0)


def command_noise_rad_s(params) -> float:
    """Rotor-command std of a light vehicle holding 8 m with 5 mm of noise."""
    hold = Scenario(name="hold", duration_s=10.0, initial_position_m=(0.0, 0.0, 8.0),
                    setpoint_m=8.0, gust=None)
    n = 4
    pert = Perturbations(mass_scale=np.full(n, 0.82), thrust_scale=np.full(n, 1.08),
                               noise_std_m=np.full(n, 0.005))
    tr = simulate(hold, BatchFuzzyPD(n, params), perturb=pert, seed=3)
    return float(tr.command_rad_s[2500:].std(axis=0).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tuned", type=Path, default=ROOT / "config" / "fuzzy_pd_tuned.yaml")
    args = ap.parse_args()
    base = load_tuned(args.tuned)
    scenarios = [load_scenario(n, ROOT / "config" / "scenarios")
                 for n in ("hover_8m_gust", "step_1m")]
    draws = robustness.draw(1000, 1)
    print("| observer bandwidth [rad/s] | hover_8m_gust settling / bound | overshoot [%] | "
          "gust [m] | step_1m settling / bound | overshoot [%] | rotor command noise at "
          "hover [rad/s] | criterion met (1000 draws, seed 1) |")
    print("|---|---|---|---|---|---|---|---|")
    for bw in BANDWIDTHS_RAD_S:
        p = dataclasses.replace(base, observer_bandwidth_rad_s=bw)
        row = [f"{bw:g}"]
        for sc in scenarios:
            m = evaluate(fly(sc, FuzzyPD(p)), sc)
            row += [f"{m.step.settling_time_s / time_optimal_bound_s(sc):.3f}",
                    f"{m.step.overshoot_pct:.2f}"]
            if m.gust is not None:
                row.append(f"{m.gust.peak_deviation_m:.3f}")
        row.append(f"{command_noise_rad_s(p):.1f}")
        res = robustness.sweep("fuzzy_pd", p, draws, seed=1)
        row.append(f"{100 * robustness.criterion(res).mean():.1f} %")
        print("| " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()
