"""Result tables: our metrics beside the paper's, and beside the physical bound.

The paper's numbers (Iswanto et al. 2016, section 5) are defined here once.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission.headless import RunMetrics
from fuzzy_hover_control.mission.metrics import time_optimal_climb_s
from fuzzy_hover_control.mission.scenario import Scenario

#: (scenario, controller) -> {metric: value} as printed in the paper.
PAPER_RESULTS = {
    ("step_1m", "fuzzy_pd"): {"rise_time_s": 1.15, "settling_time_s": 1.94, "overshoot_pct": 0.0},
    ("hover_8m_gust", "fuzzy_pd"): {"rise_time_s": 4.02, "settling_time_s": 8.975,
                                    "overshoot_pct": 0.0, "gust_peak_m": 1.0},
    ("hover_8m_gust", "pd"): {"rise_time_s": 5.804, "settling_time_s": 13.9},
}

COLUMNS = (("rise_time_s", "rise [s]"), ("settling_time_s", "settling [s]"),
           ("overshoot_pct", "overshoot [%]"), ("steady_state_error_m", "final error [m]"),
           ("gust_peak_m", "gust peak [m]"), ("gust_recovery_s", "recovery [s]"),
           ("settling_ratio", "settling / bound"))


def time_optimal_bound_s(scenario: Scenario, quad: Optional[QuadParams] = None) -> float:
    """Rest-to-rest bang-bang time of the scenario's climb under the rotor limits [s]."""
    q = quad if quad is not None else QuadParams()
    return time_optimal_climb_s(scenario.setpoint_m - scenario.initial_altitude_m, q.mass_kg,
                                q.thrust_coeff_n_s2, q.min_rotor_speed_rad_s,
                                q.max_rotor_speed_rad_s, q.gravity_m_s2)


def row(m: RunMetrics, bound_s: float) -> dict[str, float]:
    """One run's numbers under the names of :data:`COLUMNS`."""
    s = m.step
    out = {"rise_time_s": s.rise_time_s, "settling_time_s": s.settling_time_s,
           "overshoot_pct": s.overshoot_pct, "steady_state_error_m": s.steady_state_error_m,
           "gust_peak_m": math.nan, "gust_recovery_s": math.nan,
           "settling_ratio": s.settling_time_s / bound_s}
    if m.gust is not None:
        out["gust_peak_m"] = m.gust.peak_deviation_m
        out["gust_recovery_s"] = m.gust.recovery_time_s
    return out


def _fmt(x: float, digits: int = 3) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def table(scenario: Scenario, results: Mapping[str, RunMetrics], *,
          quad: Optional[QuadParams] = None, markdown: bool = False,
          paper_for: Optional[Mapping[str, str]] = None) -> str:
    """Text (or Markdown) table: each run, the paper's row for it, and the bound.

    ``paper_for`` maps a run label to the controller kind whose paper numbers
    follow it (default: the label itself, e.g. ``"fuzzy_pd"``).
    """
    bound = time_optimal_bound_s(scenario, quad)
    header = ["run"] + [c[1] for c in COLUMNS]
    rows = []
    for label, m in results.items():
        r = row(m, bound)
        rows.append([label] + [_fmt(r[key], 2 if key == "overshoot_pct" else 3) for key, _ in COLUMNS])
        kind = (paper_for or {}).get(label, label if paper_for is None else None)
        paper = PAPER_RESULTS.get((scenario.name, kind)) if kind is not None else None
        if paper:
            pr = {**{k: math.nan for k, _ in COLUMNS}, **paper}
            pr["settling_ratio"] = pr["settling_time_s"] / bound
            rows.append([f"  paper ({kind})"] + [_fmt(pr[key], 3) for key, _ in COLUMNS])
        for later in m.later:   # a setpoint changed during the run: its own step response
            lr = row(RunMetrics(later.step, None), math.nan)
            rows.append([f"  step at {later.t_s:.1f} s: {later.from_m:g} -> {later.to_m:g} m"]
                        + [_fmt(lr[key], 2 if key == "overshoot_pct" else 3) for key, _ in COLUMNS])
    rows.append(["time-optimal bound"] + ["-", _fmt(bound), "0.00", "-", "-", "-", "1.000"])
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    fmt = "  ".join(f"{{:{'<' if i == 0 else '>'}{w}}}" for i, w in enumerate(widths))
    return "\n".join([fmt.format(*header)] + [fmt.format(*r) for r in rows])
