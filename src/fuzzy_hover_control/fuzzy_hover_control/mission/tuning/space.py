"""The tuning space: the numbers that the tuner searches and the fuzzy sets
they stand for (see the package doc, "What is tuned")."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from fuzzy_hover_control.flight.controllers import FuzzyPDParams

__all__ = ["SPACE", "SPACE_3SET", "BOUNDS", "params_from_vector", "vector_from_params"]

#: (name, low, high, meaning) of each searched number of the paper's three
#: sets per part (the first preset); ``log10_*`` are searched on a log scale
#: (gains and breakpoints span decades). :func:`params_from_vector` still
#: accepts these 8-vectors.
SPACE_3SET = (
    ("log10_p_neg_m", -1.3, 0.9, "P input breakpoint -p0 (NS full: above the setpoint), 0.05..8 m"),
    ("log10_p_pos_m", -1.3, 0.9, "P input breakpoint p2 (PS full: below the setpoint), 0.05..8 m"),
    ("log10_p_level_rad_s", 1.7, 2.78, "P output for e >= p2 (PS peak), 50..600 rad/s"),
    ("p_ratio", 0.55, 1.8, "P output for e <= p0 (NS peak), as a multiple of -p_level [-]"),
    ("log10_d_neg_m_s", -1.3, 0.9, "D input breakpoint -p0 of de/dt (climbing), 0.05..8 m/s"),
    ("log10_d_pos_m_s", -1.3, 0.9, "D input breakpoint p2 of de/dt (sinking), 0.05..8 m/s"),
    ("log10_d_level_rad_s", 1.3, 2.78, "D output for de/dt >= p2 (PS peak), 20..600 rad/s"),
    ("d_ratio", 0.55, 1.8, "D output for de/dt <= p0 (NS peak), as a multiple of -d_level [-]"),
)
#: The searched space: five sets NB..PB in the P part (a knee on each side,
#: so P(e) can bend like the sqrt of the time-optimal switching curve),
#: three sets in the D part.
SPACE = SPACE_3SET[:4] + (
    ("log10_p_neg_knee", -1.7, -0.1, "P knee -p1 as a fraction of -p0 (NS apex), 0.02..0.8"),
    ("log10_p_pos_knee", -1.7, -0.1, "P knee p3 as a fraction of p4 (PS apex), 0.02..0.8"),
    ("p_neg_knee_out", 0.1, 0.95, "P output at -p1 as a fraction of the NB level [-]"),
    ("p_pos_knee_out", 0.1, 0.95, "P output at p3 as a fraction of p_level [-]"),
) + SPACE_3SET[4:]
BOUNDS = [(lo, hi) for _, lo, hi, _ in SPACE]


def _is_log(space) -> np.ndarray:
    return np.array([name.startswith("log10_") for name, *_ in space])


_LOG = _is_log(SPACE)
_LOG3 = _is_log(SPACE_3SET)


def _sig(x: float, digits: int = 6) -> float:
    return float(f"{x:.{digits}g}")


def _part(neg: float, pos: float, level: float, ratio: float):
    """(range, points, out_range, out_points) of a part with apexes at 0."""
    l_pos, l_neg = level, ratio * level
    s = max(l_pos, l_neg)
    rng = max(neg, pos)
    return (_sig(rng), (_sig(-neg), 0.0, _sig(pos)), _sig(s),
            (_sig(s - 2.0 * l_neg), 0.0, _sig(2.0 * l_pos - s)))


def _part5(neg: float, pos: float, level: float, ratio: float, kn: float, kp: float,
           on: float, op: float):
    """Five sets NB..PB with the Z apex at 0: the map through (-neg, -l_neg),
    (-kn neg, -on l_neg), (0, 0), (kp pos, op l_pos), (pos, l_pos). The knee
    outputs are capped so that the output breakpoints stay increasing
    (q0 = S - 2 l_neg < q1 needs on < 2 - S / l_neg)."""
    l_pos, l_neg = level, ratio * level
    s = max(l_pos, l_neg)
    on = min(on, 2.0 - s / l_neg - 0.02)
    op = min(op, 2.0 - s / l_pos - 0.02)
    rng = max(neg, pos)
    return (_sig(rng), (_sig(-neg), _sig(-kn * neg), 0.0, _sig(kp * pos), _sig(pos)), _sig(s),
            (_sig(s - 2.0 * l_neg), _sig(-on * l_neg), 0.0, _sig(op * l_pos),
             _sig(2.0 * l_pos - s)))


def params_from_vector(point: ArrayLike, base: Optional[FuzzyPDParams] = None) -> FuzzyPDParams:
    """FuzzyPDParams (6 significant digits) from a point of :data:`SPACE`
    (12 numbers) or of :data:`SPACE_3SET` (8 numbers)."""
    x = np.asarray(point, dtype=float)
    if len(x) == len(SPACE_3SET):
        x = np.where(_LOG3, 10.0 ** x, x)
        er, ep, pr, pp = _part(*x[0:4])
        dr, dp, dor, dop = _part(*x[4:8])
    elif len(x) == len(SPACE):
        x = np.where(_LOG, 10.0 ** x, x)
        er, ep, pr, pp = _part5(*x[0:8])
        dr, dp, dor, dop = _part(*x[8:12])
    else:
        raise ValueError(f"expected {len(SPACE)} or {len(SPACE_3SET)} numbers, got {len(x)}")
    return dataclasses.replace(base or FuzzyPDParams(), error_range_m=er, error_points_m=ep,
                               p_output_range_rad_s=pr, p_output_points_rad_s=pp,
                               error_rate_range_m_s=dr, error_rate_points_m_s=dp,
                               d_output_range_rad_s=dor, d_output_points_rad_s=dop,
                               defuzz="height")


def vector_from_params(p: FuzzyPDParams) -> np.ndarray:
    """The point of :data:`SPACE` of a height-defuzzified set with the Z apexes
    at 0 (P: 3 or 5 sets, D: 3 sets); three P sets become five on the same
    line (knees halfway), so the map is unchanged. Used to start a tuning
    from an earlier preset (``TuneSettings.x0``)."""
    def levels(q, s):
        return -(q[0] - s) / 2.0, (q[-1] + s) / 2.0   # (l_neg, l_pos)

    ep, pp, s = p.error_points_m, p.p_output_points_rad_s, p.p_output_range_rad_s
    dp, dq, sd = p.error_rate_points_m_s, p.d_output_points_rad_s, p.d_output_range_rad_s
    if len(ep) not in (3, 5) or len(dp) != 3:
        raise ValueError("need explicit P points (3 or 5) and 3 D points")
    ln, lp = levels(pp, s)
    if len(ep) == 3:
        kn = kp = on = op = 0.5
    else:
        kn, kp = ep[1] / ep[0], ep[3] / ep[4]
        on, op = -pp[1] / ln, pp[3] / lp
    dln, dlp = levels(dq, sd)
    x = [math.log10(-ep[0]), math.log10(ep[-1]), math.log10(lp), ln / lp,
         math.log10(kn), math.log10(kp), on, op,
         math.log10(-dp[0]), math.log10(dp[-1]), math.log10(dlp), dln / dlp]
    return np.clip(np.array(x), [b[0] for b in BOUNDS], [b[1] for b in BOUNDS])
