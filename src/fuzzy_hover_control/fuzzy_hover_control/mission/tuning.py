"""Tune the fuzzy PD's sets against the nonlinear plant (ROS-free).

What is tuned
-------------
With height defuzzification and the paper's three rules, each SISO part with
input breakpoints ``[p0, p1, p2]`` and output breakpoints ``[q0, q1, q2]``
(universe ``[-S, S]``) is the piecewise-linear map through

    (p0, yN), (p1, q1), (p2, yP),   yN = (q0 - S)/2,  yP = (q2 + S)/2,

flat outside ``[p0, p2]`` (the output peaks are NS: centre of ``[-S, q0]``,
Z: ``q1``, PS: centre of ``[q2, S]``). The input universe only clips, which
changes nothing once the breakpoints are inside it; one of ``q0, q2, S`` is
redundant. We keep the apexes at zero (``p1 = q1 = 0``: no output at zero
error / rate, so no steady offset from the sets) and search, per part, four
numbers: the negative and positive breakpoints and the two saturation levels
(given as the positive level and the ratio negative/positive, which the
peaks' geometry limits to (0.5, 2)). :data:`SPACE` gives the P part five
sets (four more numbers: the two knees and their outputs), 12 in all; see
it for the bounds.

Cost (per scenario, summed over the scenarios tuned; :class:`CostWeights`)
-------------------------------------------------------------------------
::

    J = settling_time / T_opt          (not settled: unsettled_penalty)
      + w_itae * ITAE / (|step| T_opt^2)
      + w_overshoot * max(0, overshoot_pct - overshoot_free_pct)
      + w_switch * saturation on/off switches (whole run)
      + w_gust * gust peak deviation / gust_ref_m     (scenarios with a gust)

T_opt is :func:`.metrics.time_optimal_climb_s` (3.116 s for 8 m, 1.102 s for
1 m); settling uses the 2 % band, ITAE and overshoot the step up to the gust.

The optimiser is differential evolution (:mod:`.evolution`, DE/best/1/bin,
stepped one generation at a time so that each generation can be reported and
checkpointed): fixed seed, deferred updating -- a whole generation is one
:func:`.fleet.simulate` call per scenario, one vehicle per candidate.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.flight.batch_controllers import BatchFuzzyPD
from fuzzy_hover_control.mission import robustness
from fuzzy_hover_control.mission.evolution import DifferentialEvolution
from fuzzy_hover_control.mission.fleet import metrics_of, saturation_switches, simulate
from fuzzy_hover_control.flight.controllers import FuzzyPDParams
from fuzzy_hover_control.mission.headless import evaluate
from fuzzy_hover_control.mission.params_file import load_preset, preset_text
from fuzzy_hover_control.mission.report import time_optimal_bound_s
from fuzzy_hover_control.mission.scenario import Scenario

__all__ = ["SPACE", "CostWeights", "params_from_vector", "scenario_cost", "evaluate_candidates",
           "Tuner", "TuneSettings", "yaml_text", "load_tuned", "PolishWeights",
           "PolishSettings", "polish_costs", "polish", "draw_penalty", "robust_penalty"]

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
    tr = simulate(scenario, ctl, quad, tiled, dt_s=dt_s, seed=weights.robust_seed)
    ms = metrics_of(tr, scenario, tiled)
    os_ = np.array([m.step.overshoot_pct for m in ms]).reshape(n, k)
    late = saturation_switches(tr.saturated, tr.t_s,
                               after_s=0.75 * scenario.duration_s).reshape(n, k)
    osc = late > robustness.OSCILLATION_SWITCHES
    pen = draw_penalty(os_, late, weights.robust_overshoot_pct)
    ok = (os_ <= robustness.CRITERION_OVERSHOOT_PCT) & ~osc
    return pen.mean(axis=1), ok.mean(axis=1)


def _shape_groups(params: Sequence[FuzzyPDParams]) -> list[list[int]]:
    """Indices of ``params`` grouped by the number of P and D sets (one
    :class:`.batch.BatchFuzzyPD` holds parts of one shape only: e.g. the
    paper-faithful 3-set default next to a 5-set tuned preset); in order of
    first appearance, so a homogeneous list is one group in its own order."""
    groups: dict[tuple, list[int]] = {}
    for i, p in enumerate(params):
        key = (len(p.error_points_m) or 3, len(p.error_rate_points_m_s) or 3)
        groups.setdefault(key, []).append(i)
    return list(groups.values())


def evaluate_candidates(params: Sequence[FuzzyPDParams], scenarios: Sequence[Scenario],
                        quad: Optional[QuadParams] = None, weights: CostWeights = CostWeights(),
                        dt_s: float = 0.002) -> tuple[np.ndarray, list[dict]]:
    """Total cost of each parameter set, and per-scenario numbers; one batch
    per scenario with one vehicle per set (plus one batch for the robustness
    term, if on)."""
    quad = quad if quad is not None else QuadParams()
    params = list(params)
    costs = np.zeros(len(params))
    info: list[dict] = [{} for _ in params]
    groups = _shape_groups(params)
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


# --------------------------------------------------------------------------- tuner
@dataclasses.dataclass(frozen=True)
class TuneSettings:
    """Differential-evolution settings (the defaults produced the preset)."""

    seed: int = 1
    popsize: int = 5              # population = popsize * len(SPACE) (12) candidates
    generations: int = 25
    mutation: tuple = (0.5, 1.0)
    recombination: float = 0.7
    strategy: str = "best1bin"
    tol: float = 0.0              # 0: always run every generation
    x0: Optional[tuple] = None    # a point of SPACE put into the initial population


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


class Tuner:
    """Differential evolution over :data:`SPACE` with a JSON checkpoint after
    every generation. ``run()`` continues from the checkpoint if ``resume``."""

    VERSION = 4   # 3: the base structure; 4: our own DE loop (mission.evolution)

    def __init__(self, scenarios: Sequence[Scenario], settings: TuneSettings = TuneSettings(),
                 quad: Optional[QuadParams] = None, weights: CostWeights = CostWeights(),
                 checkpoint: Optional[Path] = None, dt_s: float = 0.002,
                 log: Callable[[str], None] = print,
                 base: Optional[FuzzyPDParams] = None) -> None:
        self.scenarios = list(scenarios)
        #: Everything but the sets (observer, feed-forward, rate filter): the
        #: structure every candidate flies with (params_from_vector's base).
        self.base = base if base is not None else FuzzyPDParams()
        self.settings = settings
        self.quad = quad if quad is not None else QuadParams()
        self.weights = weights
        self.checkpoint = Path(checkpoint) if checkpoint is not None else None
        self.dt_s = dt_s
        self.log = log
        self._info: dict = {}
        self.generation = 0
        self.history: list[str] = []
        s = settings
        self.de = DifferentialEvolution(
            self._objective, BOUNDS, popsize=s.popsize, seed=s.seed, mutation=s.mutation,
            recombination=s.recombination, strategy=s.strategy, x0=s.x0)

    @property
    def population_size(self) -> int:
        return self.de.size

    # -- objective: the points of a generation, shape (S, D) --
    def _objective(self, x: np.ndarray) -> np.ndarray:
        cols = np.atleast_2d(x)
        params = [params_from_vector(c, self.base) for c in cols]
        costs, info = evaluate_candidates(params, self.scenarios, self.quad, self.weights,
                                          self.dt_s)
        for c, j, d in zip(cols, costs, info):
            self._info[tuple(float(v) for v in c)] = (float(j), d)
        return costs

    def _config(self) -> dict:
        return {"version": self.VERSION, "settings": dataclasses.asdict(self.settings),
                "weights": dataclasses.asdict(self.weights), "bounds": BOUNDS,
                "scenarios": [dataclasses.asdict(sc) for sc in self.scenarios],
                "quad": dataclasses.asdict(self.quad), "dt_s": self.dt_s,
                "base": dataclasses.asdict(self.base)}

    @property
    def best_x(self) -> np.ndarray:
        return self.de.x

    @property
    def best_params(self) -> FuzzyPDParams:
        return params_from_vector(self.best_x, self.base)

    @property
    def best_cost(self) -> float:
        return self.de.cost

    def best_info(self) -> dict:
        key = tuple(float(v) for v in self.best_x)
        if key not in self._info:
            self._objective(np.asarray(self.best_x)[None, :])
        return self._info[key][1]

    # -- checkpoint --
    def save(self) -> None:
        if self.checkpoint is None:
            return
        data = {"config": self._config(), "generation": self.generation, "de": self.de.state(),
                "history": self.history}
        tmp = self.checkpoint.with_suffix(".tmp")
        tmp.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(data))
        tmp.replace(self.checkpoint)

    def load(self) -> None:
        if self.checkpoint is None:
            raise ValueError("no checkpoint to resume from")
        data = json.loads(self.checkpoint.read_text())
        if json.loads(json.dumps(self._config())) != data.get("config"):
            raise ValueError(f"{self.checkpoint}: written by a tuning with other settings, "
                             "scenarios or bounds; delete it or drop --resume")
        self.de.restore(data["de"])
        self.generation = int(data["generation"])
        self.history = list(data["history"])

    # -- the loop --
    def run(self, resume: bool = False, stop_after: Optional[int] = None) -> FuzzyPDParams:
        """Run the generations left (up to ``stop_after`` more, for tests).
        KeyboardInterrupt stops after the last finished generation; the best
        so far is kept (and in the checkpoint)."""
        if resume and self.checkpoint is not None and self.checkpoint.is_file():
            self.load()
            self.log(f"resumed at generation {self.generation} from {self.checkpoint}")
        if self.generation == 0 and np.all(np.isinf(self.de.energies)):
            t0 = time.perf_counter()
            self.de.initialise()
            self._report(time.perf_counter() - t0)
            self.save()
        done = 0
        while self.generation < self.settings.generations:
            if stop_after is not None and done >= stop_after:
                break
            t0 = time.perf_counter()
            self.de.step()
            self.generation += 1
            done += 1
            self._report(time.perf_counter() - t0)
            self.save()
            if self.settings.tol > 0.0 and self.de.converged(self.settings.tol):
                self.log("converged")
                break
        return self.best_params

    def _report(self, wall_s: float) -> None:
        line = (f"gen {self.generation:3d}/{self.settings.generations}  best cost "
                f"{self.best_cost:8.4f}  {summary_line(self.best_info())}  [{wall_s:.1f} s]")
        self.history.append(line)
        self.log(line)


# ----------------------------------------------------------------------------- YAML
def yaml_text(params: FuzzyPDParams, comments: Sequence[str] = ()) -> str:
    """The preset params file of ``params`` (:func:`.params_file.preset_text`)."""
    return preset_text(params, comments)


def load_tuned(path: Path) -> FuzzyPDParams:
    """FuzzyPDParams from a preset file (:func:`.params_file.load_preset`)."""
    return load_preset(path)


# -------------------------------------------------------------------------- polish
@dataclasses.dataclass(frozen=True)
class PolishWeights:
    """Cost of the local refinement (:func:`polish`): the *worst* scenario's
    settling / bound plus heavy penalties for missing the hard limits, so
    that the search trades the scenarios against each other only inside the
    limits::

        J = max over scenarios of [ settling / T_opt   (not settled: unsettled_penalty)
                                    + w_overshoot * max(0, overshoot % - overshoot_pct)
                                    + w_gust * max(0, gust deviation - gust_m) / gust_m ]
            + tie * mean over scenarios of settling / T_opt
    """

    overshoot_pct: float = 1.0
    gust_m: float = 0.5
    w_overshoot: float = 100.0
    w_gust: float = 100.0
    unsettled_penalty: float = 5.0
    tie: float = 1e-3          # breaks ties of the max (moves the other scenario too)
    # Robustness term (0 draws = off), added to J: w_robust times the mean
    # robustness penalty of CostWeights (overshoot above robust_overshoot_pct
    # per %, plus 0.1 per late saturation switch, at most 1 per draw) over
    # robust_draws fixed draws (robustness.draw, seed robust_seed).
    robust_draws: int = 0
    robust_seed: int = 11
    w_robust: float = 10.0
    robust_overshoot_pct: float = 3.0


def polish_costs(params: Sequence[FuzzyPDParams], scenarios: Sequence[Scenario],
                 quad: Optional[QuadParams] = None, weights: PolishWeights = PolishWeights(),
                 dt_s: float = 0.002) -> tuple[np.ndarray, list[dict]]:
    """Polish cost (:class:`PolishWeights`) of each set; one batch per scenario."""
    quad = quad if quad is not None else QuadParams()
    params = list(params)
    worst = np.full(len(params), -np.inf)
    mean = np.zeros(len(params))
    _, info = evaluate_candidates(params, scenarios, quad, CostWeights(), dt_s)
    robust = np.zeros(len(params))
    gusty = [sc for sc in scenarios if sc.gust is not None]
    if weights.robust_draws > 0 and gusty:
        cw = CostWeights(robust_draws=weights.robust_draws, robust_seed=weights.robust_seed,
                         robust_overshoot_pct=weights.robust_overshoot_pct)
        for idx in _shape_groups(params):
            pen, ok = robust_penalty([params[i] for i in idx], gusty[0], quad, cw, dt_s)
            robust[idx] = weights.w_robust * pen
            for v, i in enumerate(idx):
                info[i]["robust"] = {"penalty": float(pen[v]), "criterion_frac": float(ok[v])}
    for i, d in enumerate(info):
        for sc in scenarios:
            s = d[sc.name]
            r = weights.unsettled_penalty if math.isnan(s["ratio"]) else s["ratio"]
            j = r + weights.w_overshoot * max(0.0, s["overshoot_pct"] - weights.overshoot_pct)
            if not math.isnan(s["gust_m"]):
                j += weights.w_gust * max(0.0, s["gust_m"] - weights.gust_m) / weights.gust_m
            worst[i] = max(worst[i], j)
            mean[i] += r / len(scenarios)
    return worst + weights.tie * mean + robust, info


@dataclasses.dataclass(frozen=True)
class PolishSettings:
    """Batched compass (pattern) search in :data:`SPACE`, scaled to the box:
    every iteration flies x +- step_i e_i for all 12 coordinates (24 sets) and,
    with ``pairs``, also the diagonals x +- step_i e_i +- step_j e_j of every
    pair (264 more; coupled moves such as a faster climb with a later brake
    that the axes alone miss), all in one batch per scenario; it moves to the
    best if that lowers the cost, else halves the step. Deterministic (no
    random numbers); points are clipped to the bounds of :data:`SPACE`."""

    step: float = 0.04            # initial step, as a fraction of each bound's width
    min_step: float = 0.001       # stop when the step falls below this
    iterations: int = 40          # batches at most (after the start point's)
    shrink: float = 0.5
    pairs: bool = True


def polish(x0: ArrayLike, scenarios: Sequence[Scenario],
           settings: PolishSettings = PolishSettings(), quad: Optional[QuadParams] = None,
           weights: PolishWeights = PolishWeights(), dt_s: float = 0.002,
           log: Callable[[str], None] = print, state: Optional[dict] = None,
           base: Optional[FuzzyPDParams] = None) -> dict:
    """Local refinement from ``x0`` (a point of :data:`SPACE`). Returns (and
    keeps up to date in ``state``, so a KeyboardInterrupt leaves the best so
    far there) ``{"x", "cost", "info", "iteration", "nfev", "step"}``."""
    lo = np.array([b[0] for b in BOUNDS])
    hi = np.array([b[1] for b in BOUNDS])
    width = hi - lo
    state = state if state is not None else {}
    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    c, info = polish_costs([params_from_vector(x, base)], scenarios, quad, weights, dt_s)
    state.update(x=x.copy(), cost=float(c[0]), info=info[0], iteration=0, nfev=1,
                 step=settings.step)
    log(f"polish start  cost {state['cost']:.4f}  {summary_line(info[0])}")
    step = settings.step
    for it in range(1, settings.iterations + 1):
        if step < settings.min_step:
            log(f"polish: step {step:.4g} < {settings.min_step:g}, stop")
            break
        t0 = time.perf_counter()
        dirs: list[tuple[tuple[int, float], ...]] = [((k, sgn),) for k in range(len(x))
                                                     for sgn in (1.0, -1.0)]
        if settings.pairs:
            dirs += [((k, a), (m, b)) for k in range(len(x)) for m in range(k + 1, len(x))
                     for a in (1.0, -1.0) for b in (1.0, -1.0)]
        cand = []
        for d in dirs:
            y = x.copy()
            for k, sgn in d:
                y[k] = np.clip(y[k] + sgn * step * width[k], lo[k], hi[k])
            if np.any(y != x):
                cand.append(y)
        costs, infos = polish_costs([params_from_vector(y, base) for y in cand], scenarios,
                                    quad, weights, dt_s)
        best = int(np.argmin(costs))             # first of equal costs: deterministic
        moved = costs[best] < state["cost"]
        if moved:
            x = cand[best]
            state.update(x=x.copy(), cost=float(costs[best]), info=infos[best])
        else:
            step *= settings.shrink
        state.update(iteration=it, nfev=state["nfev"] + len(cand), step=step)
        log(f"polish {it:3d}/{settings.iterations}  cost {state['cost']:.4f}  "
            f"{'moved' if moved else f'step -> {step:.4g}'}  {summary_line(state['info'])}  "
            f"[{time.perf_counter() - t0:.1f} s]")
    return state
