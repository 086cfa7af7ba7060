"""Monte-Carlo robustness of the altitude controllers (ROS-free).

Each draw perturbs one vehicle flying ``hover_8m_gust`` (:func:`draw`):

=====================  =====================================================
mass                   x U(0.8, 1.2)  (the controllers are configured with
                       the nominal vehicle: their hover feed-forward is the
                       nominal one, or the observer's estimate with
                       ``disturbance_feedforward``; ``feedforward="true"``
                       gives them the true hover speed instead)
thrust coefficient b   x U(0.9, 1.1)
gust speed             U(0, 1.5) x 6.5 m/s upward, 2 s
gust start             U(12, 18) s
altitude noise         Gaussian, std U(0, 5 mm) per sample (500 Hz)
sensor delay           0..3 steps of 2 ms (uniform integer)
=====================  =====================================================

Flyable vehicles only. A draw whose hover speed ``w_h sqrt(m/b)`` is above
``HOVER_MAX_FRAC`` x the maximum rotor speed (less than ~10 % thrust
margin: mass x1.2 with b x0.9 needs 1005 rad/s > 1000) or below the minimum
plus ``HOVER_MIN_MARGIN_RAD_S`` (it could not descend) is not a vehicle any
controller can fly; :func:`draw` rejects it and draws again from the same
generator (deterministic), and counts the rejections (``draw_stats``).

Noise: 5 mm std is a filtered barometer / a lidar or ultrasonic rangefinder
at short range (typ. 1-10 mm at these heights; raw barometers are ~10-50 cm
but are always fused/filtered before an altitude loop). The controllers
differentiate the altitude at 500 Hz through a 10 Hz first-order filter;
white noise of std s then gives a rate estimate with a std of about
60 s^-1 x s: ~0.3 m/s at 5 mm, ~1.2 m/s at 2 cm. The latter drives any
useful D slope (100-300 rad/s per m/s) into the rotor limits at every
sample, so a 0..2 cm range would test the rate filter, not the sets.

Every controller flies the same draws (common random numbers, the same noise
sequence) with :func:`.fleet.simulate`. Per draw: settling time (2 % band,
up to the gust; nan = never settles), overshoot, gust peak deviation and
``oscillating`` ("saturates into oscillation"): more than
:data:`OSCILLATION_SWITCHES` saturation on/off switches in the last quarter
of the mission (t > 22.5 s of 30 s, after the climb and the latest gust,
which ends by 20 s, have settled), i.e. the rotors keep hitting their
limits. The criterion of the issue is ``overshoot <= 5 % and not
oscillating`` (:func:`criterion`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

import numpy as np

from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

from fuzzy_hover_control.flight.batch_controllers import batch_controller
from fuzzy_hover_control.mission.params_file import load_preset
from fuzzy_hover_control.mission.parallel import Executor
from fuzzy_hover_control.mission.fleet import Perturbations, metrics_of, saturation_switches, simulate
from fuzzy_hover_control.flight.controllers import FuzzyPDParams
from fuzzy_hover_control.mission.scenario import GustSpec, Scenario
from fuzzy_hover_control.flight.controllers import PDParams, PIDParams

__all__ = ["RANGES", "draw", "sweep", "sweep_tasks", "fly_task", "join", "summarize",
           "default_scenario", "controllers",
           "report", "OSCILLATION_SWITCHES", "criterion", "feasible", "draw_stats"]

#: (low, high) of each perturbation (see the module doc).
RANGES = {"mass_scale": (0.8, 1.2), "thrust_scale": (0.9, 1.1), "gust_factor": (0.0, 1.5),
          "gust_start_s": (12.0, 18.0), "noise_std_m": (0.0, 0.005), "delay_steps": (0, 3)}
NOMINAL_GUST_M_S = 6.5
OSCILLATION_SWITCHES = 2
CRITERION_OVERSHOOT_PCT = 5.0
HOVER_MAX_FRAC = 0.95          # hover speed <= 0.95 x max rotor speed (thrust margin)
HOVER_MIN_MARGIN_RAD_S = 20.0  # hover speed >= min rotor speed + this (can descend)
CHUNK = 500  # vehicles per batch (memory: ~0.25 kB per vehicle and step)


def default_scenario() -> Scenario:
    """hover_8m_gust as in config/scenarios (climb to 8 m, gust at 15 s)."""
    return Scenario(name="hover_8m_gust", description="climb to 8 m, gust", duration_s=30.0,
                    initial_position_m=(-1.0, 0.0, 0.0), setpoint_m=8.0,
                    gust=GustSpec(start_s=15.0, duration_s=2.0, speed_m_s=NOMINAL_GUST_M_S))


def feasible(mass_scale, thrust_scale, quad: Optional[QuadParams] = None) -> np.ndarray:
    """Vehicles that can hover with margin (see the module doc)."""
    quad = quad if quad is not None else QuadParams()
    w = hover_rotor_speed_rad_s(quad) * np.sqrt(np.asarray(mass_scale) / np.asarray(thrust_scale))
    return (w <= HOVER_MAX_FRAC * quad.max_rotor_speed_rad_s) & \
        (w >= quad.min_rotor_speed_rad_s + HOVER_MIN_MARGIN_RAD_S)


#: Rejected (infeasible) and accepted draws of the last :func:`draw` call.
draw_stats = {"accepted": 0, "rejected": 0}


def _raw_draw(rng, n: int) -> dict:
    u = lambda key: rng.uniform(*RANGES[key], n)  # noqa: E731
    d = {k: u(k) for k in ("mass_scale", "thrust_scale", "gust_factor", "gust_start_s",
                           "noise_std_m")}
    lo, hi = RANGES["delay_steps"]
    d["delay_steps"] = rng.integers(lo, hi + 1, n)
    return d


def draw(n: int, seed: int, quad: Optional[QuadParams] = None,
         feasible_only: bool = True) -> Perturbations:
    """n perturbation draws (seeded, uniform over :data:`RANGES`); with
    ``feasible_only`` infeasible vehicles are rejected and redrawn."""
    rng = np.random.default_rng(seed)
    parts, got, rejected = [], 0, 0
    while got < n:
        d = _raw_draw(rng, n)
        ok = feasible(d["mass_scale"], d["thrust_scale"], quad) if feasible_only \
            else np.ones(n, bool)
        rejected += int((~ok).sum())
        parts.append({k: v[ok] for k, v in d.items()})
        got += int(ok.sum())
    d = {k: np.concatenate([p[k] for p in parts])[:n] for k in parts[0]}
    draw_stats.update(accepted=n, rejected=rejected)
    return Perturbations(mass_scale=d["mass_scale"], thrust_scale=d["thrust_scale"],
                         gust_speed_m_s=d["gust_factor"] * NOMINAL_GUST_M_S,
                         gust_start_s=d["gust_start_s"], noise_std_m=d["noise_std_m"],
                         delay_steps=d["delay_steps"])


def criterion(res: Mapping[str, np.ndarray]) -> np.ndarray:
    """Per draw: overshoot <= 5 % and no saturation oscillation (the issue's)."""
    return (res["overshoot_pct"] <= CRITERION_OVERSHOOT_PCT) & ~res["oscillating"]


def sweep_tasks(kind: str, params, perturb: Perturbations, scenario: Optional[Scenario] = None,
                quad: Optional[QuadParams] = None, *, feedforward: str = "nominal", seed: int = 0,
                chunk: int = CHUNK) -> list[tuple]:
    """The tasks of :func:`sweep`: one per ``chunk`` draws (a batch with its own
    noise seed ``seed + first draw``), whatever runs them."""
    scenario = scenario or default_scenario()
    quad = quad if quad is not None else QuadParams()
    n = len(perturb.values("mass_scale"))
    return [(kind, params, perturb.take(slice(a, min(n, a + chunk))), scenario, quad,
             feedforward, seed + a) for a in range(0, n, chunk)]


def fly_task(task: tuple) -> dict[str, np.ndarray]:
    """Fly one task of :func:`sweep_tasks`; its per-draw arrays and ``wall_s``."""
    kind, params, p, scenario, quad, feedforward, seed = task
    hover = None
    if feedforward == "true":   # the controller knows the vehicle's mass and b
        hover = hover_rotor_speed_rad_s(quad) * np.sqrt(p.values("mass_scale")
                                                        / p.values("thrust_scale"))
    ctl = batch_controller(kind, len(p.values("mass_scale")), params, quad, hover)
    tr = simulate(scenario, ctl, quad, p, seed=seed)
    ms = metrics_of(tr, scenario, p)
    return {"settling_s": np.array([m.step.settling_time_s for m in ms]),
            "overshoot_pct": np.array([m.step.overshoot_pct for m in ms]),
            "gust_m": np.array([m.gust.peak_deviation_m if m.gust else math.nan for m in ms]),
            "final_error_m": np.array([m.step.steady_state_error_m for m in ms]),
            "switches_late": np.asarray(saturation_switches(
                tr.saturated, tr.t_s, after_s=0.75 * scenario.duration_s), dtype=float),
            "wall_s": np.array(tr.wall_time_s)}


def join(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The per-draw arrays of a sweep from its tasks' (in order)."""
    keys = ("settling_s", "overshoot_pct", "gust_m", "final_error_m", "switches_late")
    out = {k: np.concatenate([p[k] for p in parts]).astype(float) for k in keys}
    out["oscillating"] = out["switches_late"] > OSCILLATION_SWITCHES
    out["wall_s"] = np.array(sum(float(p["wall_s"]) for p in parts))
    return out


def sweep(kind: str, params, perturb: Perturbations, scenario: Optional[Scenario] = None,
          quad: Optional[QuadParams] = None, *, feedforward: str = "nominal", seed: int = 0,
          chunk: int = CHUNK, executor: Optional[Executor] = None) -> dict[str, np.ndarray]:
    """Fly every draw with controller ``kind``/``params``; per-draw arrays.
    Batches of ``chunk`` draws (the tasks, on ``executor`` if given)."""
    tasks = sweep_tasks(kind, params, perturb, scenario, quad, feedforward=feedforward,
                        seed=seed, chunk=chunk)
    parts = [fly_task(t) for t in tasks] if executor is None else executor.map(fly_task, tasks)
    return join(parts)


def summarize(res: Mapping[str, np.ndarray]) -> dict[str, float]:
    """Median, p95 and worst of each metric (settling: never settled = inf)."""
    s = {}
    settle = np.where(np.isnan(res["settling_s"]), np.inf, res["settling_s"])
    for key, arr in (("settling_s", settle), ("overshoot_pct", res["overshoot_pct"]),
                     ("gust_m", res["gust_m"]), ("abs_final_error_m", np.abs(res["final_error_m"]))):
        s[f"{key}_median"] = float(np.median(arr))
        s[f"{key}_p95"] = float(np.percentile(arr, 95)) if np.all(np.isfinite(arr)) \
            else float(np.sort(arr)[int(math.ceil(0.95 * len(arr))) - 1])
        s[f"{key}_worst"] = float(np.max(arr))
    s["settled_frac"] = float(np.mean(np.isfinite(settle)))
    s["oscillating_frac"] = float(np.mean(res["oscillating"]))
    s["overshoot_le5_frac"] = float(np.mean(res["overshoot_pct"] <= 5.0))
    s["criterion_frac"] = float(np.mean(criterion(res)))
    return s


#: The paper's sets with the observer and its disturbance feed-forward (beyond
#: the paper): what the structure alone does, without tuning the sets.
PAPER_SETS_WITH_OBSERVER = FuzzyPDParams(observer_bandwidth_rad_s=10.0,
                                         disturbance_feedforward=True)


def controllers(tuned_path: Optional[Path]) -> dict[str, tuple[str, Any]]:
    """Label -> (kind, params) of the swept controllers."""
    out: dict[str, tuple[str, Any]] = {"fuzzy_pd (paper-faithful)": ("fuzzy_pd", FuzzyPDParams()),
           "fuzzy_pd (paper sets + observer)": ("fuzzy_pd", PAPER_SETS_WITH_OBSERVER)}
    if tuned_path is not None and Path(tuned_path).is_file():
        out["fuzzy_pd (tuned)"] = ("fuzzy_pd", load_preset(Path(tuned_path)))
    out["pd (loop shaping)"] = ("pd", PDParams())
    out["pid"] = ("pid", PIDParams())
    return out


def worst_case(res: Mapping[str, np.ndarray], perturb: Perturbations) -> str:
    """The draw with the largest gust deviation + overshoot, as text."""
    score = res["gust_m"] + res["overshoot_pct"] / 100.0 * 8.0
    i = int(np.nanargmax(score))
    v = {name: perturb.values(name) for name in ("mass_scale", "thrust_scale", "gust_speed_m_s",
                                                  "gust_start_s", "noise_std_m", "delay_steps")}
    return (f"draw {i}: mass x{v['mass_scale'][i]:.3f}, b x{v['thrust_scale'][i]:.3f}, "
            f"gust {v['gust_speed_m_s'][i]:.2f} m/s at {v['gust_start_s'][i]:.2f} s, "
            f"noise {100 * v['noise_std_m'][i]:.2f} cm, delay {int(v['delay_steps'][i])} "
            f"-> overshoot {res['overshoot_pct'][i]:.2f} %, gust {res['gust_m'][i]:.3f} m, "
            f"settling {res['settling_s'][i]:.3f} s, late switches {int(res['switches_late'][i])}")


def _f(x: float, d: int = 3) -> str:
    return "never" if math.isinf(x) else "-" if math.isnan(x) else f"{x:.{d}f}"


def report(draws: int = 1000, seed: int = 1, tuned_path: Optional[Path] = None,
           quad: Optional[QuadParams] = None, markdown: bool = False,
           feedforward: str = "nominal", log: Callable[[str], None] = print,
           executor: Optional[Executor] = None, scenario: Optional[Scenario] = None) -> str:
    """Sweep every controller over the same draws on ``scenario`` (default
    :func:`default_scenario`); the distribution table. The batches fly as
    tasks on ``executor`` (default: here, one by one)."""
    pert = draw(draws, seed, quad)
    sc = scenario or default_scenario()
    header = ["controller", "settled", "settling med / p95 / worst [s]",
              "overshoot med / p95 / worst [%]", "gust med / p95 / worst [m]",
              "|final error| p95 [m]", "oscillating", "os <= 5 % and not oscillating"]
    rows, worst = [], []
    # Every controller's batches as tasks of one map: the workers stay busy across controllers.
    swept = controllers(tuned_path)
    per = {label: sweep_tasks(kind, params, pert, sc, quad=quad, feedforward=feedforward, seed=seed)
           for label, (kind, params) in swept.items()}
    tasks = [t for ts in per.values() for t in ts]
    parts = [fly_task(t) for t in tasks] if executor is None else executor.map(fly_task, tasks)
    a = 0
    for label in swept:
        res = join(parts[a:a + len(per[label])])
        a += len(per[label])
        s = summarize(res)
        log(f"{label}: {draws} draws in {float(res['wall_s']):.1f} s")
        rows.append([label, f"{100 * s['settled_frac']:.1f} %",
                     " / ".join(_f(s[f"settling_s_{q}"]) for q in ("median", "p95", "worst")),
                     " / ".join(_f(s[f"overshoot_pct_{q}"], 2) for q in ("median", "p95", "worst")),
                     " / ".join(_f(s[f"gust_m_{q}"]) for q in ("median", "p95", "worst")),
                     _f(s["abs_final_error_m_p95"]), f"{100 * s['oscillating_frac']:.1f} %",
                     f"{100 * s['criterion_frac']:.1f} %"])
        worst.append(f"{label}: worst {worst_case(res, pert)}")
    title = (f"Monte-Carlo, {draws} draws (seed {seed}; {draw_stats['rejected']} infeasible "
             f"vehicles rejected and redrawn), {sc.name}"
             f"{'' if sc.duration_s == default_scenario().duration_s else f' cut to {sc.duration_s:g} s'}"
             ", hover speed given to the "
             f"controllers: {feedforward}")
    if markdown:
        lines = [title, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
    else:
        widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
        lines = [title] + ["  ".join(c.ljust(w) for c, w in zip(r, widths))
                           for r in [header] + rows]
    return "\n".join(lines + [""] + worst)


def _replace(p: Perturbations, **kw) -> Perturbations:
    return dataclasses.replace(p, **kw)
