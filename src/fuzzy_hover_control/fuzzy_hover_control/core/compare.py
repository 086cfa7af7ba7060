"""Closed-loop comparison of all controllers with the paper's numbers.

Run ``python -m fuzzy_hover_control.core.compare`` (needs quad_sim on the
path). Prints rise (10-90 %), settling (2 % band) and overshoot for a
0 -> 1 m step and a 0 -> 8 m climb from the ground, on the 1-D plant and on
the full ``QuadSim`` model, next to the paper's section 5 values, plus the
fuzzy-part evaluation time.
"""

from __future__ import annotations

import math
from typing import Optional

from .altitude_plant import AltitudePlant1D, QuadSimPlant, run_step
from .controllers import loop_shaping_gains, make_controller
from .mamdani import benchmark
from .step_response import StepMetrics, step_metrics

__all__ = ["CASES", "PAPER", "evaluate", "report", "fit_loop_shaping", "main"]

#: (label, kind, overrides)
CASES = (
    ("fuzzy_pd (height, default)", "fuzzy_pd", {}),
    ("fuzzy_pd (centroid)", "fuzzy_pd", {"defuzz": "centroid"}),
    ("pd corke", "pd", {"preset": "corke"}),
    ("pd loop_shaping", "pd", {"preset": "loop_shaping"}),
    ("pid", "pid", {}),
)
#: Paper section 5: (setpoint, controller) -> (rise s, settling s, overshoot %)
PAPER = {(1.0, "fuzzy_pd"): (1.15, 1.94, 0.0), (8.0, "fuzzy_pd"): (4.02, 8.975, 0.0),
         (8.0, "pd loop_shaping"): (5.804, 13.9, float("nan"))}


def evaluate(kind: str, overrides: dict, setpoint_m: float, plant: str = "1d",
             duration_s: float = 30.0) -> StepMetrics:
    """Metrics of one closed-loop run from rest on the ground (plant '1d' or 'quadsim')."""
    c = make_controller(kind, **overrides)
    p = AltitudePlant1D(c.quad) if plant == "1d" else QuadSimPlant(c.quad)
    t, z, _ = run_step(c, setpoint_m, duration_s, plant=p, dt_s=0.001 if plant == "1d" else 0.005,
                       control_period_s=0.005)
    return step_metrics(t, z, 0.0, setpoint_m)


def _fmt(x: float) -> str:
    return "   -  " if math.isnan(x) else f"{x:6.2f}"


def report(plants=("1d", "quadsim")) -> str:
    """The comparison table as text."""
    lines = []
    for plant in plants:
        lines.append(f"plant: {plant}   (rise 10-90 % [s], settling 2 % [s], overshoot [%])")
        lines.append(f"{'controller':28s} {'step':>5s} {'rise':>6s} {'settle':>6s} {'ovs%':>6s}"
                     f"   paper: {'rise':>6s} {'settle':>6s}")
        for label, kind, ov in CASES:
            for sp in (1.0, 8.0):
                m = evaluate(kind, ov, sp, plant)
                key = (sp, "fuzzy_pd" if label.endswith("default)") else label)
                pr = PAPER.get(key)
                ref = f"   paper: {_fmt(pr[0])} {_fmt(pr[1])}" if pr else ""
                lines.append(f"{label:28s} {sp:5.0f} {_fmt(m.rise_s)} {_fmt(m.settling_s)} "
                             f"{m.overshoot_pct:6.2f}{ref}")
        lines.append("")
    c = make_controller("fuzzy_pd")
    for name in ("height", "centroid"):
        c = make_controller("fuzzy_pd", defuzz=name)
        tp, td = benchmark(c.p_part), benchmark(c.d_part)
        lines.append(f"fuzzy {name}: P {tp * 1e6:.2f} us + D {td * 1e6:.2f} us per evaluation")
    return "\n".join(lines)


def fit_loop_shaping(x0=(0.5, 60.0)):
    """Fit (crossover rad/s, phase margin deg) of the loop-shaping PD to the
    paper's 8 m climb (rise 5.804 s, settling 13.9 s) on the 1-D plant."""
    from scipy.optimize import minimize

    def cost(x):
        kp, kd = loop_shaping_gains(x[0], x[1])
        if kp <= 0 or kd <= 0:
            return 1e3
        m = evaluate("pd", {"preset": "custom", "kp_rad_s_per_m": kp, "kd_rad_per_m": kd}, 8.0,
                     duration_s=40.0)
        if math.isnan(m.settling_s):
            return 1e3
        return ((m.rise_s - 5.804) / 5.804) ** 2 + ((m.settling_s - 13.9) / 13.9) ** 2

    return minimize(cost, x0, method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-8}).x


def main(argv: Optional[list] = None) -> int:
    print(report())
    return 0


if __name__ == "__main__":
    main()
