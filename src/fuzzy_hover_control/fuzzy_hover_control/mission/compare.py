"""Closed-loop comparison of all controllers with the paper's numbers.

Run ``python -m fuzzy_hover_control.mission.compare`` (needs quad_sim on the
path). Every controller flies two scenarios with :func:`.headless.fly` -- the
loop the nodes run in lockstep, on the full ``QuadSim`` model at 500 Hz
(dt 2 ms) -- a 0 -> 1 m step and a 0 -> 8 m climb from the ground, without
gust. Rise (10-90 %), settling (2 % band) and overshoot come from
:func:`.metrics.step_metrics` and are printed next to the paper's section 5
values, followed by the fuzzy-part evaluation time.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.flight.controllers import FuzzyPD, FuzzyPDParams, loop_shaping_gains, make_controller
from fuzzy_hover_control.mission.headless import evaluate as evaluate_run
from fuzzy_hover_control.mission.headless import fly
from fuzzy_hover_control.fuzzy.mamdani import benchmark
from fuzzy_hover_control.mission.metrics import StepMetrics
from fuzzy_hover_control.mission.report import PAPER_RESULTS
from fuzzy_hover_control.mission.scenario import Scenario

__all__ = ["CASES", "PAPER", "DT_S", "SETPOINTS_M", "Row", "step_scenario", "evaluate", "table",
           "format_table", "report", "fit_loop_shaping", "main"]

DT_S = 0.002  # the sim's step at rate_hz = 500 [s]
SETPOINTS_M = (1.0, 8.0)

#: (label, kind, overrides)
CASES: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("fuzzy_pd (height, default)", "fuzzy_pd", {}),
    ("fuzzy_pd (centroid)", "fuzzy_pd", {"defuzz": "centroid"}),
    ("pd corke", "pd", {"preset": "corke"}),
    ("pd loop_shaping", "pd", {"preset": "loop_shaping"}),
    ("pid", "pid", {}),
)


def _paper_row(scenario: str, kind: str) -> tuple[float, float, float]:
    r = PAPER_RESULTS[(scenario, kind)]
    return r["rise_time_s"], r["settling_time_s"], r.get("overshoot_pct", math.nan)


#: Paper section 5, (setpoint, label) -> (rise s, settling s, overshoot %), from
#: the one definition in :data:`.report.PAPER_RESULTS`.
PAPER = {(1.0, "fuzzy_pd"): _paper_row("step_1m", "fuzzy_pd"),
         (8.0, "fuzzy_pd"): _paper_row("hover_8m_gust", "fuzzy_pd"),
         (8.0, "pd loop_shaping"): _paper_row("hover_8m_gust", "pd")}


def step_scenario(setpoint_m: float, duration_s: float = 30.0) -> Scenario:
    """A climb from rest on the ground at the paper's (x, y) = (-1, 0) to
    ``setpoint_m``, no gust."""
    return Scenario(name=f"step_{setpoint_m:g}m", duration_s=duration_s,
                    description=f"0 -> {setpoint_m:g} m from the ground, no gust",
                    initial_position_m=(-1.0, 0.0, 0.0), setpoint_m=setpoint_m, gust=None)


def evaluate(kind: str, overrides: dict, setpoint_m: float, duration_s: float = 30.0,
             quad: Optional[QuadParams] = None, dt_s: float = DT_S) -> StepMetrics:
    """Step metrics (2 % band) of ``kind`` flying :func:`step_scenario` headless."""
    sc = step_scenario(setpoint_m, duration_s)
    trace = fly(sc, make_controller(kind, quad=quad, **overrides), quad, dt_s=dt_s)
    return evaluate_run(trace, sc).step


class Row(NamedTuple):
    """One line of the comparison: a controller flying one step."""

    label: str
    kind: str
    setpoint_m: float
    metrics: StepMetrics
    paper: Optional[tuple]  # (rise s, settling s, overshoot %) of the paper, or None


def paper_numbers(label: str, setpoint_m: float) -> Optional[tuple]:
    """The paper's (rise, settling, overshoot) for a row of :data:`CASES`, if it has any."""
    return PAPER.get((setpoint_m, "fuzzy_pd" if label.startswith("fuzzy_pd (height") else label))


def table(cases=CASES, setpoints_m=SETPOINTS_M) -> list:
    """Fly every case at every setpoint: a list of :class:`Row`."""
    return [Row(label, kind, sp, evaluate(kind, ov, sp), paper_numbers(label, sp))
            for label, kind, ov in cases for sp in setpoints_m]


def _fmt(x: float) -> str:
    return "   -  " if math.isnan(x) else f"{x:6.2f}"


def format_table(rows) -> str:
    """Rows as text, the paper's numbers (where it gives them) beside ours."""
    lines = [f"QuadSim at {1.0 / DT_S:g} Hz, headless.fly  (rise 10-90 % [s], settling 2 % [s], "
             "overshoot [%])",
             f"{'controller':28s} {'step':>5s} {'rise':>6s} {'settle':>6s} {'ovs%':>6s}"
             f"   paper: {'rise':>6s} {'settle':>6s}"]
    for r in rows:
        m = r.metrics
        ref = f"   paper: {r.paper[0]:6.3f} {r.paper[1]:6.3f}" if r.paper else ""
        lines.append(f"{r.label:28s} {r.setpoint_m:5.0f} {_fmt(m.rise_time_s)} "
                     f"{_fmt(m.settling_time_s)} {m.overshoot_pct:6.2f}{ref}")
    return "\n".join(lines)


def report(cases=CASES) -> str:
    """The comparison table and the fuzzy-part evaluation times, as text."""
    lines = [format_table(table(cases)), ""]
    for name in ("height", "centroid"):
        c = FuzzyPD(FuzzyPDParams(defuzz=name))
        tp, td = benchmark(c.p_part), benchmark(c.d_part)
        lines.append(f"fuzzy {name}: P {tp * 1e6:.2f} us + D {td * 1e6:.2f} us per evaluation")
    return "\n".join(lines)


def fit_loop_shaping(x0=(0.6, 65.0)):
    """Fit (crossover rad/s, phase margin deg) of the loop-shaping PD to the
    paper's 8 m climb (rise 5.804 s, settling 13.9 s), flown headless on
    QuadSim at 500 Hz; returns the optimum ``[wc, pm]``."""
    from scipy.optimize import minimize

    def cost(x):
        kp, kd = loop_shaping_gains(x[0], x[1])
        if kp <= 0 or kd <= 0:
            return 1e3
        m = evaluate("pd", {"preset": "custom", "kp_rad_s_per_m": kp, "kd_rad_per_m": kd}, 8.0,
                     duration_s=40.0)
        if math.isnan(m.settling_time_s) or math.isnan(m.rise_time_s):
            return 1e3
        return ((m.rise_time_s - 5.804) / 5.804) ** 2 + ((m.settling_time_s - 13.9) / 13.9) ** 2

    return minimize(cost, x0, method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-8}).x


def main(argv: Optional[list] = None) -> int:
    print(report())
    return 0


if __name__ == "__main__":
    main()
