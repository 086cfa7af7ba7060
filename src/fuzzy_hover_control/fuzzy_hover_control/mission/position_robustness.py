"""Monte-Carlo robustness of position mode (issue 18; ROS-free).

Each draw (:func:`draw`, seeded) perturbs one vehicle flying
``position_hold_wind`` (its 5 m/s horizontal gust, moderate turbulence and
3 %-weak rotor 1 stay; the draw comes on top):

=========================  ==============================================
mass                       x U(0.8, 1.2) (the controllers keep the nominal
                           vehicle: their hover thrust is the nominal one)
thrust coefficient b_i     x U(0.9, 1.1) for each rotor on its own (with
                           its torque coefficient: the sim's rotor scale)
turbulence seed            an integer in [0, 10^9), the Dryden noise
position noise             Gaussian, std U(0, 5 mm) per axis and sample
sensor delay               0..3 steps of 2 ms (uniform integer): the
                           controller gets sample k - d (pose and imu)
=========================  ==============================================

The ranges are those of the altitude sweep (:mod:`.robustness`, which
explains the noise level); a vehicle that cannot hover with margin on its
weakest rotor (:func:`.robustness.feasible` with the smallest b_i) is
rejected and drawn again from the same generator (deterministic).

Every controller flies the same draws (common random numbers: the same
vehicles, turbulence and noise sequences), each draw one headless flight
(:func:`.position_mission.fly_run`), as tasks on the tuner's executor
(:mod:`.parallel`). Per draw: the metrics of :mod:`.position_metrics`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable, Mapping, Optional

import numpy as np

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission import robustness
from fuzzy_hover_control.mission.parallel import Executor
from fuzzy_hover_control.mission.position_metrics import evaluate_position
from fuzzy_hover_control.mission.scenario import Scenario
from fuzzy_hover_control.mission.position_mission import fly_run, make_run_controller, scenario_faults

__all__ = ["RANGES", "PositionDraws", "draw", "NoisyPose", "fly_draw", "sweep", "summarize",
           "table"]

#: (low, high) of each perturbation (see the module doc).
RANGES = {"mass_scale": robustness.RANGES["mass_scale"], "rotor_scale": (0.9, 1.1),
          "noise_std_m": robustness.RANGES["noise_std_m"], "delay_steps": robustness.RANGES["delay_steps"]}


@dataclasses.dataclass(frozen=True)
class PositionDraws:
    """n draws: arrays (n,), ``rotor_scale`` (n, 4)."""

    mass_scale: np.ndarray
    rotor_scale: np.ndarray
    turbulence_seed: np.ndarray
    noise_std_m: np.ndarray
    delay_steps: np.ndarray
    seed: int = 0
    rejected: int = 0

    def __len__(self) -> int:
        return len(self.mass_scale)

    def row(self, i: int) -> dict[str, Any]:
        return {"mass_scale": float(self.mass_scale[i]),
                "rotor_scale": tuple(float(v) for v in self.rotor_scale[i]),
                "turbulence_seed": int(self.turbulence_seed[i]),
                "noise_std_m": float(self.noise_std_m[i]), "delay_steps": int(self.delay_steps[i])}


def draw(n: int, seed: int, quad: Optional[QuadParams] = None) -> PositionDraws:
    """n feasible draws (see the module doc), reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    got: dict[str, list] = {k: [] for k in ("m", "b", "s", "noise", "d")}
    count, rejected = 0, 0
    while count < n:
        m = rng.uniform(*RANGES["mass_scale"], n)
        b = rng.uniform(*RANGES["rotor_scale"], (n, 4))
        s = rng.integers(0, 10**9, n)
        noise = rng.uniform(*RANGES["noise_std_m"], n)
        d = rng.integers(int(RANGES["delay_steps"][0]), int(RANGES["delay_steps"][1]) + 1, n)
        ok = robustness.feasible(m, b.min(axis=1), quad)
        rejected += int((~ok).sum())
        for key, v in zip(got, (m, b, s, noise, d)):
            got[key].append(v[ok])
        count += int(ok.sum())
    cat = {k: np.concatenate(v)[:n] for k, v in got.items()}
    return PositionDraws(cat["m"], cat["b"], cat["s"].astype(np.int64), cat["noise"],
                         cat["d"].astype(np.int64), seed=seed, rejected=rejected)


class NoisyPose:
    """A position controller that receives each pose sample ``delay_steps``
    samples late (with that sample's own stamp; the first samples repeat
    sample 0) and with Gaussian noise of ``noise_std_m`` on each position
    axis (seeded)."""

    def __init__(self, controller, noise_std_m: float, delay_steps: int, seed: int) -> None:
        if not (isinstance(delay_steps, int) and delay_steps >= 0):
            raise ValueError(f"delay_steps must be an int >= 0, got {delay_steps!r}")
        self.inner, self.noise_std_m, self.delay_steps, self.seed = \
            controller, float(noise_std_m), delay_steps, int(seed)
        for name in ("hover_rad_s", "min_rad_s", "max_rad_s", "quad"):
            if hasattr(controller, name):
                setattr(self, name, getattr(controller, name))
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self._rng = np.random.default_rng(self.seed)
        self._hist: list = []

    def safe_output(self):
        return self.inner.safe_output()

    def update(self, sample, setpoint):
        noise = self._rng.normal(0.0, 1.0, 3) * self.noise_std_m
        p = sample.position_enu_m
        self._hist.append(sample._replace(position_enu_m=(p[0] + noise[0], p[1] + noise[1],
                                                          p[2] + noise[2])))
        got = self._hist[max(0, len(self._hist) - 1 - self.delay_steps)]
        if len(self._hist) > self.delay_steps + 1:
            self._hist.pop(0)
        return self.inner.update(got, setpoint)


def fly_draw(task: tuple) -> dict[str, Any]:
    """One task: (kind, make, scenario, quad, draw row, draw index, seed) ->
    the run's metrics (a dict). ``make(quad)`` builds the controller
    (None: ``make_run_controller(kind, {}, quad)``)."""
    kind, make, scenario, quad, row, index, seed = task
    ctl = make(quad) if make is not None else make_run_controller(kind, {}, quad)
    noisy = NoisyPose(ctl, row["noise_std_m"], row["delay_steps"], seed * 1_000_003 + index)
    plant = dataclasses.replace(quad, mass_kg=quad.mass_kg * row["mass_scale"])
    faults = scenario_faults(scenario)
    faults = faults._replace(rotor_thrust_scale=tuple(
        min(2.0, a * b) for a, b in zip(faults.rotor_thrust_scale, row["rotor_scale"])))
    tr = fly_run(scenario, kind, quad, controller=noisy, plant=plant, faults=faults,
                 turbulence_seed=row["turbulence_seed"])
    return dataclasses.asdict(evaluate_position(tr, scenario))


def sweep(runs: Mapping[str, tuple[str, Optional[Callable]]], draws: PositionDraws,
          scenario: Scenario, quad: Optional[QuadParams] = None,
          executor: Optional[Executor] = None) -> dict[str, list[dict]]:
    """Fly every draw with every run (label -> (kind, make)); label -> per-draw metrics."""
    quad = quad if quad is not None else QuadParams()
    tasks = [(kind, make, scenario, quad, draws.row(i), i, draws.seed)
             for kind, make in runs.values() for i in range(len(draws))]
    res = [fly_draw(t) for t in tasks] if executor is None else executor.map(fly_draw, tasks)
    n = len(draws)
    return {label: res[j * n:(j + 1) * n] for j, label in enumerate(runs)}


def summarize(per_draw: list[dict], tilt_limit_deg: float = 35.0) -> dict[str, float]:
    """Median, p95 and worst of the RMS and max position error and the tilt;
    the shares of crashed runs and of runs within the tilt limit."""
    out: dict[str, float] = {}
    for key in ("rms_position_error_m", "max_position_error_m", "max_tilt_deg"):
        a = np.array([d[key] for d in per_draw], dtype=float)
        a = np.where(np.isfinite(a), a, np.inf)
        out[f"{key}_median"] = float(np.median(a))
        out[f"{key}_p95"] = float(np.sort(a)[max(0, int(math.ceil(0.95 * len(a))) - 1)])
        out[f"{key}_worst"] = float(np.max(a))
    out["crashed_frac"] = float(np.mean([d["crashed"] for d in per_draw]))
    out["tilt_ok_frac"] = float(np.mean([d["max_tilt_deg"] <= tilt_limit_deg for d in per_draw]))
    return out


def _f(x: float, d: int = 3) -> str:
    return "inf" if math.isinf(x) else f"{x:.{d}f}"


def table(results: Mapping[str, list[dict]], draws: PositionDraws, scenario_name: str,
          tilt_limit_deg: float = 35.0) -> str:
    """The distribution as a Markdown table."""
    header = ["controller", "rms position error med / p95 / worst [m]",
              "max position error med / p95 / worst [m]", "max tilt med / p95 / worst [deg]",
              "crashed", f"tilt <= {tilt_limit_deg:g} deg"]
    lines = [f"Monte-Carlo, {len(draws)} draws (seed {draws.seed}; {draws.rejected} infeasible "
             f"vehicles rejected and redrawn), {scenario_name}", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for label, per in results.items():
        s = summarize(per, tilt_limit_deg)
        q = ("median", "p95", "worst")
        lines.append("| " + " | ".join([
            label, " / ".join(_f(s[f"rms_position_error_m_{k}"]) for k in q),
            " / ".join(_f(s[f"max_position_error_m_{k}"]) for k in q),
            " / ".join(_f(s[f"max_tilt_deg_{k}"], 1) for k in q),
            f"{100 * s['crashed_frac']:.0f} %", f"{100 * s['tilt_ok_frac']:.0f} %"]) + " |")
    return "\n".join(lines)
