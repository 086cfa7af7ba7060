"""Item 3: headless closed loop (QuadSim + fuzzy PD) against RotorPy, same step, same machine.

Ours: fuzzy_hover_control.mission.headless.fly, the step_1m scenario (1 m climb
then hover) with make_controller('fuzzy_pd'), dt = 2 ms; best of a few runs.
RotorPy: Multirotor (its default crazyflie parameters, scipy RK45 per step)
+ SE3Control + HoverTraj, 500 Hz, a plain step loop (no plotting/logging);
run in a subprocess that sees bench/.peers.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

from common import CONFIG, log, peers_env


def ours(sim_s: float, repeat: int = 3) -> dict:
    from fuzzy_hover_control.flight.controllers import make_controller
    from fuzzy_hover_control.mission.headless import fly
    from fuzzy_hover_control.mission.scenario import load_scenario
    sc = dataclasses.replace(load_scenario("step_1m", CONFIG / "scenarios"), duration_s=sim_s)
    walls = []
    for _ in range(repeat):
        tr = fly(sc, make_controller("fuzzy_pd"), dt_s=0.002)
        walls.append(tr.wall_time_s)
    w = min(walls)
    return {"sim_s": sim_s, "wall_s": w, "wall_s_all": walls, "rtf": sim_s / w,
            "final_altitude_m": float(tr.altitude_m[-1]), "steps": len(tr.t_s)}


ROTORPY_SCRIPT = r"""
import json, sys, time
import numpy as np
from rotorpy.vehicles.multirotor import Multirotor
from rotorpy.vehicles.crazyflie_params import quad_params
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.trajectories.hover_traj import HoverTraj
sim_s, dt = float(sys.argv[1]), 0.002
x0 = np.array([0.0, 0.0, 1.0])
state = {'x': x0.copy(), 'v': np.zeros(3), 'q': np.array([0, 0, 0, 1.0]), 'w': np.zeros(3),
         'wind': np.zeros(3), 'rotor_speeds': np.ones(4) * 1788.53}
vehicle = Multirotor(quad_params, initial_state=state)
ctrl = SE3Control(quad_params)
traj = HoverTraj(x0=x0)
n = int(round(sim_s / dt))
t0 = time.perf_counter()
t = 0.0
for k in range(n):
    flat = traj.update(t)
    u = ctrl.update(t, state, flat)
    state = vehicle.step(state, u, dt)
    t += dt
wall = time.perf_counter() - t0
print(json.dumps({"sim_s": sim_s, "wall_s": wall, "rtf": sim_s / wall, "steps": n,
                  "final_z_m": float(state['x'][2])}))
"""


def rotorpy(sim_s: float) -> dict:
    r = subprocess.run([sys.executable, "-c", ROTORPY_SCRIPT, str(sim_s)], env=peers_env(),
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        return {"error": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "failed"}
    return json.loads(r.stdout.strip().splitlines()[-1])


def run(sim_s: float = 10.0, rotorpy_s: float = 10.0) -> dict:
    o = ours(sim_s)
    p = rotorpy(rotorpy_s)
    res = {"ours": o, "rotorpy": p, "breakdown_us": breakdown()}
    res["breakdown_us"]["fly_total_per_step_us"] = o["wall_s"] / o["steps"] * 1e6
    if "rtf" in p:
        res["speedup_vs_rotorpy"] = o["rtf"] / p["rtf"]
    log(f"headless: ours {o['rtf']:.1f}x real time, rotorpy {p.get('rtf', float('nan')):.3f}x, "
        f"ratio {res.get('speedup_vs_rotorpy', float('nan')):.1f}")
    return res


if __name__ == "__main__":
    print(json.dumps(run(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0,
                         float(sys.argv[2]) if len(sys.argv) > 2 else 2.0), indent=1))


def breakdown(n: int = 5000) -> dict:
    """Per-step cost of the parts of fly's loop [us]: dynamics step, controller, wind, the rest."""
    import timeit
    from fuzzy_hover_control.flight.controllers import make_controller
    from fuzzy_hover_control.mission.scenario import wind_of
    from fuzzy_hover_control.mission.scenario import load_scenario
    from quad_sim.physics.dynamics import QuadSim
    from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s
    q = QuadParams()
    w = hover_rotor_speed_rad_s(q)
    sim = QuadSim(q)
    sim.reset((0.0, 0.0, 5.0), 0.0)
    c = make_controller("fuzzy_pd")
    field = wind_of(load_scenario("hover_8m_gust", CONFIG / "scenarios"))
    ts = [k * 0.002 for k in range(n)]
    it = iter(ts * 20)
    out = {
        "quadsim_step_us": min(timeit.repeat(lambda: sim.step((w, w, w, w), (0.0, 0.0, 0.0), 0.002),
                                             number=n, repeat=3)) / n * 1e6,
        "controller_update_us": min(timeit.repeat(lambda: c.update(next(it), 5.0, 8.0),
                                                  number=n, repeat=3)) / n * 1e6,
        "wind_velocity_at_us": min(timeit.repeat(lambda: field.velocity_at(16.0), number=n,
                                                 repeat=3)) / n * 1e6,
    }
    return out
