"""Tuning of the position controllers (issue 18) with the tuner's DE.

The same differential evolution as the altitude sets (:mod:`.evolution`),
over a :class:`PositionSpace` (the searched numbers of one controller and
how they make its parameters; :mod:`.position_space` has those of
``fuzzy_position`` and ``cascade_pid``, ``bench/rotorpy_se3.py`` that of
RotorPy's SE3 controller), with the cost :func:`position_cost` of one run of
the scenario (``position_hold_wind``), flown headless by
:func:`..position_mission.fly_run` on the same plant, wind and faults.

Equal budgets: a run is given a number of evaluations (candidates, each
flown on the scenario and its guards), the same
for every controller; the population is fixed (:attr:`PositionTuneSettings.population`),
so the generations are ``budget // population - 1`` whatever the dimension.

Cost (:class:`PositionCostWeights`) of one evaluation (a candidate flown on
the scenario and on each *guard* scenario, e.g. ``position_step_x``)::

    J = min(RMS position error over the hold window, rms_cap_m)     [m]
      + crash_penalty_m                        if it crashed or flipped
      + w_tilt * max(0, max tilt - tilt_limit_deg) / tilt_limit_deg
      + for each guard: the same penalties (crash, tilt), and
        unsettled_penalty_m if its step does not settle (2 % band)
      + the robustness term (``robust``, on by default): the same scenario
        flown once more by a perturbed vehicle (``robust_*``: 6 ms sensor
        delay, 5 mm position noise, mass x 1.15, rotors 1 and 2 at x 0.9 and
        x 1.1 of their thrust, another turbulence seed: a corner of the
        Monte-Carlo sweep's draws),
        its RMS position error and penalties, as for the nominal flight

A guard counts only as a constraint: gains fitted to the centimetres of a
hold alone may be stiff enough to flip the vehicle on the first large error
(a 2 m step asks for the full tilt), which no preset may do. The robustness
term keeps the tuner from a relay-like attitude loop that holds the
noiseless, delay-free nominal run to a centimetre and chatters at the tilt
limit with a few milliseconds of delay (the Monte-Carlo sweep's draws).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, Callable, NamedTuple, Optional, Sequence

import numpy as np

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission.parallel import Executor, split
from fuzzy_hover_control.mission.position_metrics import PositionMetrics, evaluate_position
from fuzzy_hover_control.mission.scenario import Scenario
from fuzzy_hover_control.mission.tuning.evolution import DifferentialEvolution
from fuzzy_hover_control.mission.position_mission import fly_run, scenario_faults
from fuzzy_hover_control.mission.position_robustness import NoisyPose

__all__ = ["PositionSpace", "PositionCostWeights", "PositionTuneSettings", "position_cost",
           "evaluate_points", "tune_position"]


class PositionSpace(NamedTuple):
    """The searched numbers of one controller.

    ``dims``: (name, low, high, meaning) per number (``log10_*`` searched on a
    log scale: :meth:`values` returns them as they are, the factory decodes);
    ``make(x, quad)``: the controller (``reset``/``update(sample, setpoint)``)
    of point ``x``; ``params(x)``: its parameters as {field: value} (the
    preset file); ``x0``: the point of the defaults (put into the initial
    population, so the tuned is never worse than the defaults)."""

    kind: str
    dims: tuple
    make: Callable[[np.ndarray, QuadParams], Any]
    params: Callable[[np.ndarray], dict]
    x0: Optional[tuple] = None

    @property
    def bounds(self) -> list[tuple[float, float]]:
        return [(lo, hi) for _, lo, hi, _ in self.dims]


@dataclasses.dataclass(frozen=True)
class PositionCostWeights:
    """Weights of the position cost (see the module doc)."""

    crash_penalty_m: float = 100.0
    rms_cap_m: float = 50.0         # a run that left: its RMS counts as at most this
    tilt_limit_deg: float = 35.0    # the controllers' default tilt limit (30 deg) + 5 deg
    w_tilt: float = 10.0
    unsettled_penalty_m: float = 1.0
    robust: bool = True
    robust_delay_steps: int = 3           # 6 ms at 500 Hz: the sweep's worst delay
    robust_noise_std_m: float = 0.005     # the sweep's largest position noise
    robust_mass_scale: float = 1.15
    robust_rotor_scale: tuple = (0.9, 1.1, 1.0, 1.0)   # on top of the scenario's faults
    robust_turbulence_seed: int = 2


def guard_cost(m: PositionMetrics, weights: PositionCostWeights = PositionCostWeights(),
               step: bool = False) -> float:
    """The penalties of a guard run (see the module doc)."""
    j = weights.crash_penalty_m if m.crashed else 0.0
    tilt = m.max_tilt_deg if math.isfinite(m.max_tilt_deg) else 180.0
    j += weights.w_tilt * max(0.0, tilt - weights.tilt_limit_deg) / weights.tilt_limit_deg
    if step and not math.isfinite(m.settling_s):
        j += weights.unsettled_penalty_m
    return float(j)


def position_cost(m: PositionMetrics, weights: PositionCostWeights = PositionCostWeights()) -> float:
    """J of one run (see the module doc)."""
    rms = m.rms_position_error_m
    j = min(rms, weights.rms_cap_m) if math.isfinite(rms) else weights.rms_cap_m
    if m.crashed:
        j += weights.crash_penalty_m
    tilt = m.max_tilt_deg if math.isfinite(m.max_tilt_deg) else 180.0
    j += weights.w_tilt * max(0.0, tilt - weights.tilt_limit_deg) / weights.tilt_limit_deg
    return float(j)


@dataclasses.dataclass(frozen=True)
class PositionTuneSettings:
    """DE settings of a position tuning; ``budget`` evaluations in all."""

    budget: int = 240
    population: int = 16
    seed: int = 1
    mutation: tuple = (0.5, 1.0)
    recombination: float = 0.7
    strategy: str = "best1bin"

    @property
    def generations(self) -> int:
        return max(0, self.budget // self.population - 1)


def _fly_points(task: tuple) -> list[tuple[float, dict]]:
    """One task: (space, points, scenario, guards, quad, weights, dt_s) -> [(cost, numbers)]."""
    space, points, scenario, guards, quad, weights, dt_s = task
    out = []
    for x in points:
        try:
            tr = fly_run(scenario, space.kind, quad, controller=space.make(np.asarray(x), quad),
                         dt_s=dt_s)
            m = evaluate_position(tr, scenario)
            j, info = position_cost(m, weights), dataclasses.asdict(m)
            if weights.robust and not m.crashed:
                mr = _robust_run(space, x, scenario, quad, weights, dt_s)
                j += position_cost(mr, weights)
                info["robust"] = dataclasses.asdict(mr)
            for g in guards if not m.crashed else ():
                tg = fly_run(g, space.kind, quad, controller=space.make(np.asarray(x), quad),
                             dt_s=dt_s)
                mg = evaluate_position(tg, g)
                st = g.position_step
                j += guard_cost(mg, weights, step=st is not None and st.start_s < g.duration_s)
                info.setdefault("guards", {})[g.name] = dataclasses.asdict(mg)
        except (ValueError, FloatingPointError, ZeroDivisionError) as exc:  # an unflyable point
            out.append((weights.crash_penalty_m + weights.rms_cap_m, {"error": str(exc)}))
            continue
        out.append((j, info))
    return out


def _robust_run(space: PositionSpace, x, scenario: Scenario, quad: QuadParams,
                weights: PositionCostWeights, dt_s: float) -> PositionMetrics:
    """The robustness term's flight (see the module doc)."""
    import dataclasses as dc

    ctl = NoisyPose(space.make(np.asarray(x), quad), weights.robust_noise_std_m,
                    weights.robust_delay_steps, seed=weights.robust_turbulence_seed)
    plant = dc.replace(quad, mass_kg=quad.mass_kg * weights.robust_mass_scale)
    f = scenario_faults(scenario)
    f = f._replace(rotor_thrust_scale=tuple(a * b for a, b in zip(f.rotor_thrust_scale,
                                                                    weights.robust_rotor_scale)))
    tr = fly_run(scenario, space.kind, quad, controller=ctl, plant=plant, dt_s=dt_s, faults=f,
                 turbulence_seed=weights.robust_turbulence_seed if scenario.turbulence else None)
    return evaluate_position(tr, scenario)


def evaluate_points(space: PositionSpace, points: np.ndarray, scenario: Scenario,
                    quad: Optional[QuadParams] = None,
                    weights: PositionCostWeights = PositionCostWeights(), dt_s: float = 0.002,
                    executor: Optional[Executor] = None, guards: Sequence[Scenario] = ()
                    ) -> tuple[np.ndarray, list[dict]]:
    """Cost and metrics of each point (an evaluation each: the scenario and
    the guards), in one task per worker."""
    quad = quad if quad is not None else QuadParams()
    pts = [tuple(float(v) for v in p) for p in np.atleast_2d(points)]
    g = tuple(guards)
    if executor is None or executor.workers == 1 or len(pts) <= 1:
        tasks = [(space, pts, scenario, g, quad, weights, dt_s)]
    else:
        tasks = [(space, pts[sl], scenario, g, quad, weights, dt_s)
                 for sl in split(len(pts), executor.workers)]
    parts = [_fly_points(t) for t in tasks] if executor is None else executor.map(_fly_points, tasks)
    res = [r for part in parts for r in part]
    return np.array([c for c, _ in res]), [d for _, d in res]


def tune_position(space: PositionSpace, scenario: Scenario,
                  settings: PositionTuneSettings = PositionTuneSettings(),
                  quad: Optional[QuadParams] = None,
                  weights: PositionCostWeights = PositionCostWeights(), dt_s: float = 0.002,
                  executor: Optional[Executor] = None,
                  log: Callable[[str], None] = print, guards: Sequence[Scenario] = ()) -> dict:
    """Differential evolution over ``space`` on ``scenario`` (and ``guards``)
    within ``settings.budget`` evaluations. Ctrl-C stops after the last finished
    generation. Returns {x, cost, metrics, params, nfev, generations, wall_s,
    default_cost, default_metrics, interrupted}."""
    quad = quad if quad is not None else QuadParams()
    seen: dict[tuple, tuple[float, dict]] = {}

    def objective(x: np.ndarray) -> np.ndarray:
        costs, info = evaluate_points(space, x, scenario, quad, weights, dt_s, executor, guards)
        for p, c, d in zip(np.atleast_2d(x), costs, info):
            seen[tuple(float(v) for v in p)] = (float(c), d)
        return costs

    de = DifferentialEvolution(objective, space.bounds, popsize=1, size=settings.population,
                               seed=settings.seed, mutation=settings.mutation,
                               recombination=settings.recombination, strategy=settings.strategy,
                               x0=space.x0)
    t0 = time.perf_counter()
    interrupted, gen = False, 0

    def report() -> None:
        m = seen[tuple(float(v) for v in de.x)][1]
        log(f"{space.kind} gen {gen:3d}/{settings.generations}  best cost {de.cost:.4f}  "
            f"rms {m.get('rms_position_error_m', math.nan):.3f} m  max tilt "
            f"{m.get('max_tilt_deg', math.nan):.1f} deg  perturbed rms "
            f"{m.get('robust', {}).get('rms_position_error_m', math.nan):.3f} m  [{de.nfev} evaluations, "
            f"{time.perf_counter() - t0:.0f} s]")

    try:
        de.initialise()
        report()
        for gen in range(1, settings.generations + 1):
            de.step()
            report()
    except KeyboardInterrupt:
        interrupted = True
        log(f"{space.kind}: interrupted after {de.nfev} evaluations; keeping the best so far")
    if not np.isfinite(de.cost):
        raise KeyboardInterrupt
    best = tuple(float(v) for v in de.x)
    default = seen.get(tuple(float(v) for v in de.scaled(de._unit(np.asarray(space.x0))))) \
        if space.x0 is not None else None
    return {"x": np.asarray(best), "cost": de.cost, "metrics": seen[best][1],
            "params": space.params(np.asarray(best)), "nfev": de.nfev,
            "generations": gen if not interrupted else gen - 1, "wall_s": time.perf_counter() - t0,
            "default_cost": default[0] if default else math.nan,
            "default_metrics": default[1] if default else {}, "interrupted": interrupted}


def points_of(space: PositionSpace, xs: Sequence[Sequence[float]]) -> np.ndarray:
    """Points clipped into the space's box."""
    lo = np.array([b[0] for b in space.bounds])
    hi = np.array([b[1] for b in space.bounds])
    return np.clip(np.atleast_2d(np.asarray(xs, dtype=float)), lo, hi)


def run_and_write(space: PositionSpace, scenario: Scenario, settings: PositionTuneSettings,
                  quad: QuadParams, out, command: str, preset_text: Callable[..., str],
                  executor: Optional[Executor] = None, log: Callable[[str], None] = print,
                  weights: PositionCostWeights = PositionCostWeights(),
                  guards: Sequence[Scenario] = ()) -> dict:
    """:func:`tune_position`, then the preset file ``out`` (``preset_text(kind,
    values, comments)``) with a header saying how it was made and what it does."""
    res = tune_position(space, scenario, settings, quad, weights, executor=executor, log=log,
                        guards=guards)
    m, d = res["metrics"], res["default_metrics"]
    flown_s = {g.name: g.duration_s for g in guards}   # what each guard flew, in its lines

    def line(mm: dict) -> str:
        return (f"rms position error {mm.get('rms_position_error_m', math.nan):.4f} m, max "
                f"{mm.get('max_position_error_m', math.nan):.3f} m, max tilt "
                f"{mm.get('max_tilt_deg', math.nan):.1f} deg, rotor limit "
                f"{mm.get('rotor_limit_pct', math.nan):.1f} %, crashed {mm.get('crashed')}"
                + (f"; perturbed: rms {mm['robust']['rms_position_error_m']:.4f} m, max tilt "
                   f"{mm['robust']['max_tilt_deg']:.1f} deg" if "robust" in mm else "")
                + "".join(f"; {name} ({flown_s.get(name, math.nan):g} s): settling "
                          f"{g['settling_s']:.3f} s, max tilt "
                          f"{g['max_tilt_deg']:.1f} deg, crashed {g['crashed']}"
                          for name, g in mm.get("guards", {}).items()))

    on = f"{scenario.name} ({scenario.duration_s:g} s)" + "".join(
        f" (guard: {g.name}, {g.duration_s:g} s)" for g in guards)
    comments = [f"{space.kind} tuned on {on} (headless, QuadSim at 2 ms) by the "
                "tuner's differential evolution; see docs/position_mode.md.",
                "Use: hover_bringup --scenario position_hold_wind --headless "
                f"--controller {space.kind} --controller-params {out}",
                f"Produced by: {command}",
                f"  budget {settings.budget} evaluations (population {settings.population}, "
                f"{res['generations']} generations, seed {settings.seed}): {res['nfev']} flown, "
                f"{res['wall_s']:.0f} s{', interrupted' if res['interrupted'] else ''}; "
                f"cost {res['cost']:.4f} (defaults {res['default_cost']:.4f})",
                f"  tuned:    {line(m)}", f"  defaults: {line(d)}"]
    from pathlib import Path
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(preset_text(space.kind, res["params"], comments))
    log(f"tuned: {line(m)}")
    log(f"defaults: {line(d)}")
    log(f"wrote {out}")
    return res
