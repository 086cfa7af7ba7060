"""The tuner's cost of a candidate set: one run's settling, ITAE, overshoot,
saturation switches and gust deviation, and the robustness term over fixed
Monte-Carlo draws (see the package doc, "Cost")."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np

from fuzzy_hover_control.flight.batch_controllers import BatchFuzzyPD
from fuzzy_hover_control.flight.controllers import FuzzyPDParams
from fuzzy_hover_control.mission import robustness
from fuzzy_hover_control.mission.fleet import metrics_of, saturation_switches, simulate
from fuzzy_hover_control.mission.headless import evaluate
from fuzzy_hover_control.mission.parallel import Executor, split
from fuzzy_hover_control.mission.report import time_optimal_bound_s
from fuzzy_hover_control.mission.scenario import Scenario
from quad_sim.vehicle import QuadParams

__all__ = ["CostWeights", "scenario_cost", "draw_penalty", "robust_penalty", "shape_groups",
           "evaluate_candidates", "in_tasks", "summary_line"]


@dataclasses.dataclass(frozen=True)
class CostWeights:
    """Weights of the cost (see the module doc); all dimensionless."""

    w_itae: float = 0.5
    w_overshoot: float = 10.0        # per % of overshoot above overshoot_free_pct
    overshoot_free_pct: float = 1.0
    w_switch: float = 0.05           # per saturation on/off switch
    w_gust: float = 0.25
    gust_ref_m: float = 0.5          # half the paper-faithful sets' ~1.0 m
    unsettled_penalty: float = 5.0   # settling term of a run that never settles
    # Robustness term (0 draws = off): every candidate also flies the first
    # gust scenario on ``robust_draws`` fixed draws of robustness.draw(seed
    # ``robust_seed``; gust start and speed as multiples of that scenario's
    # gust, see robust_penalty); per draw the penalty is the overshoot above
    # ``robust_overshoot_pct`` (per %) plus 0.1 per saturation on/off switch
    # in the last quarter of the mission, at most 1 (more than 2 switches is
    # "saturates into oscillation"); w_robust times the mean over the draws
    # is added.
    robust_draws: int = 0
    robust_seed: int = 11
    w_robust: float = 2.0
    robust_overshoot_pct: float = 3.0


def scenario_cost(trace_vehicle, scenario: Scenario, quad: QuadParams,
                  weights: CostWeights = CostWeights()) -> tuple[float, dict]:
    """Cost of one run and its numbers (settling_s, ratio, overshoot_pct, itae,
    switches, gust_m)."""
    m = evaluate(trace_vehicle, scenario)
    bound = time_optimal_bound_s(scenario, quad)
    step = abs(scenario.setpoint_m - scenario.initial_altitude_m)
    settle = m.step.settling_time_s
    ratio = settle / bound
    sw = int(saturation_switches(trace_vehicle.saturated))
    gust = m.gust.peak_deviation_m if m.gust is not None else math.nan
    j = weights.unsettled_penalty if math.isnan(ratio) else ratio
    j += weights.w_itae * m.step.itae / (step * bound ** 2)
    j += weights.w_overshoot * max(0.0, m.step.overshoot_pct - weights.overshoot_free_pct)
    j += weights.w_switch * sw
    if m.gust is not None:
        j += weights.w_gust * gust / weights.gust_ref_m
    return float(j), {"settling_s": settle, "ratio": ratio, "overshoot_pct": m.step.overshoot_pct,
                      "itae": m.step.itae, "switches": sw, "gust_m": gust}


def draw_penalty(overshoot_pct, late_switches, overshoot_free_pct: float = 3.0) -> np.ndarray:
    """Robustness penalty of each draw: the overshoot above ``overshoot_free_pct``
    (per %) plus 0.1 per saturation switch in the last quarter of the mission,
    at most 1. Smooth in the switch count: a step at "oscillating" (> 2
    switches) would leave a local search nothing to follow."""
    return (np.maximum(0.0, np.asarray(overshoot_pct, float) - overshoot_free_pct)
            + np.minimum(1.0, np.asarray(late_switches, float) / 10.0))


def robust_penalty(params: Sequence[FuzzyPDParams], scenario: Scenario, quad: QuadParams,
                   weights: CostWeights, dt_s: float = 0.002) -> tuple[np.ndarray, np.ndarray]:
    """Mean robustness penalty of each set over the fixed draws (see
    :class:`CostWeights`) and the fraction of draws meeting the issue's
    criterion (overshoot <= 5 %, no oscillation)."""
    k, n = weights.robust_draws, len(params)
    pert = robustness.draw(k, weights.robust_seed, quad)
    # The draws' gusts are those of robustness.default_scenario() (start U(12, 18) s
    # around its 15 s, speed U(0, 1.5) x its 6.5 m/s): absolute times that only
    # fit a 30 s mission. Carry them over to this scenario's gust as the same
    # multiples of its start and speed (exactly the draws for hover_8m_gust).
    nominal, g = robustness.default_scenario().gust, scenario.gust
    if g is None or nominal is None:
        raise ValueError(f"scenario {scenario.name!r}: the robustness term needs a gust")
    pert = dataclasses.replace(
        pert, gust_start_s=pert.values("gust_start_s") * (g.start_s / nominal.start_s),
        gust_speed_m_s=pert.values("gust_speed_m_s") * (g.speed_m_s / nominal.speed_m_s))
    idx = np.tile(np.arange(k), n)                     # vehicle j = candidate j // k, draw j % k
    tiled = pert.take(idx)
    ctl = BatchFuzzyPD(n * k, [p for p in params for _ in range(k)], quad)
    # Draw d's noise is the same for every candidate (common random numbers), and
    # so the same whichever candidates share the batch (a generation split into tasks).
    tr = simulate(scenario, ctl, quad, tiled, dt_s=dt_s, seed=weights.robust_seed,
                  noise_stream=idx)
    ms = metrics_of(tr, scenario, tiled)
    os_ = np.array([m.step.overshoot_pct for m in ms]).reshape(n, k)
    late = saturation_switches(tr.saturated, tr.t_s,
                               after_s=0.75 * scenario.duration_s).reshape(n, k)
    osc = late > robustness.OSCILLATION_SWITCHES
    pen = draw_penalty(os_, late, weights.robust_overshoot_pct)
    ok = (os_ <= robustness.CRITERION_OVERSHOOT_PCT) & ~osc
    return pen.mean(axis=1), ok.mean(axis=1)


def shape_groups(params: Sequence[FuzzyPDParams]) -> list[list[int]]:
    """Indices of ``params`` grouped by the number of P and D sets (one
    :class:`~.batch_controllers.BatchFuzzyPD` holds parts of one shape only: e.g. the
    paper-faithful 3-set default next to a 5-set tuned preset); in order of
    first appearance, so a homogeneous list is one group in its own order."""
    groups: dict[tuple, list[int]] = {}
    for i, p in enumerate(params):
        key = (len(p.error_points_m) or 3, len(p.error_rate_points_m_s) or 3)
        groups.setdefault(key, []).append(i)
    return list(groups.values())


def evaluate_candidates(params: Sequence[FuzzyPDParams], scenarios: Sequence[Scenario],
                        quad: Optional[QuadParams] = None, weights: CostWeights = CostWeights(),
                        dt_s: float = 0.002, executor: Optional[Executor] = None
                        ) -> tuple[np.ndarray, list[dict]]:
    """Total cost of each parameter set, and per-scenario numbers; one batch
    per scenario with one vehicle per set (plus one batch for the robustness
    term, if on). With an ``executor`` of several workers the sets are cut
    into one task per worker (:func:`in_tasks`); the answer is the same."""
    quad = quad if quad is not None else QuadParams()
    return in_tasks(_evaluate_task, list(params), (scenarios, quad, weights, dt_s), executor)


def in_tasks(fn, params: list, rest: tuple, executor: Optional[Executor]
             ) -> tuple[np.ndarray, list[dict]]:
    """``fn((params, *rest)) -> (costs, info)`` over ``params`` cut into one
    contiguous task per worker of ``executor`` (none: one task here), joined
    in order. Every vehicle's flight is independent of the others in its
    batch (the noise too, see robust_penalty), so the cut changes no bit."""
    if executor is None or executor.workers == 1 or len(params) <= 1:
        tasks = [(params, *rest)]
    else:
        tasks = [(params[sl], *rest) for sl in split(len(params), executor.workers)]
    results = [fn(t) for t in tasks] if executor is None else executor.map(fn, tasks)
    costs = np.concatenate([np.asarray(c, dtype=float) for c, _ in results])
    info = [d for _, part in results for d in part]
    return costs, info


def _evaluate_task(task: tuple) -> tuple[np.ndarray, list[dict]]:
    """One task of :func:`evaluate_candidates`: (params, scenarios, quad, weights, dt_s)."""
    params, scenarios, quad, weights, dt_s = task
    costs = np.zeros(len(params))
    info: list[dict] = [{} for _ in params]
    groups = shape_groups(params)
    for sc in scenarios:
        for idx in groups:
            tr = simulate(sc, BatchFuzzyPD(len(idx), [params[i] for i in idx], quad), quad,
                          dt_s=dt_s)
            for v, i in enumerate(idx):
                j, d = scenario_cost(tr.vehicle(v), sc, quad, weights)
                costs[i] += j
                info[i][sc.name] = d
    gusty = [sc for sc in scenarios if sc.gust is not None]
    if weights.robust_draws > 0 and gusty:
        pen, ok = np.zeros(len(params)), np.zeros(len(params))
        for idx in groups:
            pen[idx], ok[idx] = robust_penalty([params[i] for i in idx], gusty[0], quad,
                                               weights, dt_s)
        costs += weights.w_robust * pen
        for i in range(len(params)):
            info[i]["robust"] = {"penalty": float(pen[i]), "criterion_frac": float(ok[i])}
    return costs, info


def summary_line(info: dict) -> str:
    """One-line text of a candidate's per-scenario numbers."""
    parts = []
    for name, d in info.items():
        if name == "robust":
            parts.append(f"robust: penalty {d['penalty']:.3f}, criterion met in "
                         f"{100 * d['criterion_frac']:.0f} % of the draws")
            continue
        s = (f"{name}: settle {d['settling_s']:.3f} s ({d['ratio']:.3f}x) "
             f"os {d['overshoot_pct']:.2f} % sw {d['switches']}")
        if not math.isnan(d["gust_m"]):
            s += f" gust {d['gust_m']:.3f} m"
        parts.append(s)
    return " | ".join(parts)
