"""Step-response metrics used by compare.py and the controller tests (ROS-free, numpy)."""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

__all__ = ["StepMetrics", "step_metrics"]


class StepMetrics(NamedTuple):
    """Rise time (10 -> 90 % of the step) [s], settling time into the band
    [s, from the step], overshoot [% of the step], final error [m]."""

    rise_s: float
    settling_s: float
    overshoot_pct: float
    final_error_m: float


def step_metrics(t_s: Sequence[float], z_m: Sequence[float], z0_m: float, z_ref_m: float,
                 band: float = 0.02, t_step_s: float = 0.0) -> StepMetrics:
    """Metrics of the response ``z_m(t_s)`` to a setpoint step ``z0 -> z_ref`` at
    ``t_step_s``. ``band`` is the settling band as a fraction of the step.
    Times not reached are ``nan``."""
    t = np.asarray(t_s, dtype=float)
    z = np.asarray(z_m, dtype=float)
    keep = t >= t_step_s
    t, z = t[keep] - t_step_s, z[keep]
    step = z_ref_m - z0_m
    if step == 0.0 or t.size == 0:
        raise ValueError("step_metrics: zero step or empty trace")
    frac = (z - z0_m) / step
    def first(cond):
        idx = np.flatnonzero(cond)
        return float(t[idx[0]]) if idx.size else float("nan")
    rise = first(frac >= 0.9) - first(frac >= 0.1)
    outside = np.flatnonzero(np.abs(frac - 1.0) > band)
    if outside.size == 0:
        settling = 0.0
    elif outside[-1] == t.size - 1:
        settling = float("nan")
    else:
        settling = float(t[outside[-1] + 1])
    overshoot = max(0.0, float(np.max(frac) - 1.0)) * 100.0
    return StepMetrics(rise, settling, overshoot, float(z_ref_m - z[-1]))
