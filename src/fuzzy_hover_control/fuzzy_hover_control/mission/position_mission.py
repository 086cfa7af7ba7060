"""Position-mode missions (issue 18): a scenario's wind and faults, the
controllers that fly it, the summary table (ROS-free).

One definition of what a position scenario means, used by
``hover_bringup --headless`` (:func:`fly_run`), by the bringup's node
parameters over DDS (:func:`node_parameters`: the same gust, turbulence and
faults as sim and disturbance parameters), by the tuner and by the
Monte-Carlo sweep:

* the wind (:func:`.scenario.wind_of`): the scenario's gust along its direction
  (``make_gust(..., direction_enu=...)``; none given: vertical, the paper's)
  and, from ``turbulence.start_s`` to the end, Dryden turbulence
  (``quad_sim.turbulence.DrydenTurbulence``) at the target altitude, seeded;
  summed and clipped by :class:`quad_sim.wind.WindField` as the disturbance
  node does;
* the faults (:func:`scenario_faults`): per-rotor thrust scale and initial
  roll and pitch of the sim;
* the runs (:data:`RUNS`): ``fuzzy_position`` and ``cascade_pid`` (the
  position controllers of ``flight/position.py``) and the paper's
  ``fuzzy_pd``, which holds altitude only (four equal rotor speeds) and so
  drifts away in a horizontal wind.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission.position_flight import Faults, PositionTrace, fly_position
from fuzzy_hover_control.mission.position_metrics import COLUMNS, PositionMetrics, evaluate_position
from fuzzy_hover_control.mission.scenario import Scenario, wind_of
from fuzzy_hover_control.flight import position
from fuzzy_hover_control.flight.controllers import make_controller
from fuzzy_hover_control.flight.position import POSITION_CONTROLLER_KINDS
from fuzzy_hover_control.mission.position_flight import AltitudeHold

__all__ = ["RUNS", "ALTITUDE_ONLY", "label_of", "scenario_faults", "make_run_controller",
           "fly_run", "table", "write_csv", "node_parameters", "nest", "evaluate_all",
           "is_position_run", "kinds_of", "fly_and_report"]

#: The altitude-only controller flown beside the position controllers.
ALTITUDE_ONLY = "fuzzy_pd"
#: What ``--controller all`` flies on a position scenario, in order.
RUNS = ("fuzzy_position", "cascade_pid", ALTITUDE_ONLY)
_LABELS = {ALTITUDE_ONLY: "fuzzy_pd (altitude only)"}


def label_of(kind: str) -> str:
    """The table's row label of a run kind."""
    return _LABELS.get(kind, kind)


def scenario_faults(scenario: Scenario) -> Faults:
    """The faults of ``scenario`` (none: a healthy, level start)."""
    return Faults.of(scenario.faults)


def nest(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted parameter names as nested mappings (``tilt.error_range_rad: v`` ->
    ``{'tilt': {'error_range_rad': v}}``), as a params file's groups are read."""
    out: dict[str, Any] = {}
    for name, value in flat.items():
        *groups, leaf = name.split(".")
        d = out
        for g in groups:
            d = d.setdefault(g, {})
        d[leaf] = value
    return out


def make_run_controller(kind: str, gains: Mapping[str, Any], quad: QuadParams):
    """The controller of a run: a position controller, or an altitude
    controller (``fuzzy_pd``, ``pd``, ``pid``) in the altitude-only adapter.
    ``gains`` maps a kind to its parameters (field values as a params file
    gives them, :func:`.params_file.controller_gains`; or the params object)."""
    if kind in position.POSITION_CONTROLLER_KINDS:
        g = gains.get(kind)
        return position.make_position_controller(
            kind, nest(g) if isinstance(g, Mapping) and g else g if g else None, quad)
    return AltitudeHold(make_controller(kind, gains.get(kind, {}), quad))


def fly_run(scenario: Scenario, kind: str, quad: Optional[QuadParams] = None,
            gains: Optional[Mapping[str, Any]] = None, *, dt_s: float = 0.002,
            controller=None, plant: Optional[QuadParams] = None, faults: Optional[Faults] = None,
            turbulence_seed: Optional[int] = None,
            progress: Optional[Callable[[float, tuple], None]] = None) -> PositionTrace:
    """Fly ``scenario`` headless with controller ``kind`` (or ``controller``):
    a :class:`~.position_flight.PositionTrace`. ``plant`` is the simulated
    vehicle when it differs from the one the controller is configured for
    (``quad``); ``faults`` and ``turbulence_seed`` override the scenario's."""
    quad = quad if quad is not None else QuadParams()
    ctl = controller if controller is not None else make_run_controller(kind, gains or {}, quad)
    wind = wind_of(scenario, dt_s, turbulence_seed=turbulence_seed)
    f = faults if faults is not None else scenario_faults(scenario)
    return fly_position(scenario, ctl, plant if plant is not None else quad, dt_s=dt_s, wind=wind,
                        faults=f, progress=progress)


def _point(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def _fmt(x: float, digits: int = 3) -> str:
    return "-" if math.isnan(x) else "inf" if math.isinf(x) else f"{x:.{digits}f}"


def table(scenario: Scenario, results: Mapping[str, PositionMetrics], *,
          markdown: bool = False) -> str:
    """The summary table of a position scenario: a row per run (the columns
    of :data:`.position_metrics.COLUMNS`), then a line naming crashed runs."""
    header = ["run"] + [c[1] for c in COLUMNS]
    rows = []
    for label, m in results.items():
        rows.append([label] + [_fmt(getattr(m, key), 1 if key in ("max_tilt_deg", "rotor_limit_pct")
                                    else 3) for key, _ in COLUMNS])
        for step in m.later:  # a setpoint changed during the run: its own settling
            rows.append([f"  step at {step.t_s:.1f} s: {_point(step.from_enu_m)} -> "
                         f"{_point(step.to_enu_m)} m"]
                        + [_fmt(step.settling_s) if key == "settling_s" else "-" for key, _ in COLUMNS])
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
    else:
        widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
        fmt = "  ".join(f"{{:{'<' if i == 0 else '>'}{w}}}" for i, w in enumerate(widths))
        lines = [fmt.format(*header)] + [fmt.format(*r) for r in rows]
    start = next(iter(results.values())).window_start_s if results else 0.0
    notes = [f"position error over t >= {start:g} s (the hold window); tilt and rotor limit over "
             f"the whole {scenario.duration_s:g} s"]
    if any(m.later for m in results.values()):
        notes.append("a setpoint changed during the run: error and settling until its first change, "
                     "each change's settling on its own row")
    crashed = [label for label, m in results.items() if m.crashed]
    if crashed:
        notes.append("crashed or flipped: " + ", ".join(crashed))
    return "\n".join(lines + [""] + notes)


def evaluate_all(traces: Mapping[str, Any], scenario: Scenario) -> dict[str, PositionMetrics]:
    """:func:`.position_metrics.evaluate_position` of every trace."""
    return {label: evaluate_position(tr, scenario) for label, tr in traces.items()}


def write_csv(trace, path: Path) -> None:
    """One row per sample: time, position, setpoint, roll/pitch/yaw, rotor commands, wind."""
    sp = getattr(trace, "setpoint_enu_m", None)
    sp = trace.setpoint if sp is None else sp
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "x_m", "y_m", "z_m", "setpoint_x_m", "setpoint_y_m", "setpoint_z_m",
                    "roll_rad", "pitch_rad", "yaw_rad", "w1_rad_s", "w2_rad_s", "w3_rad_s",
                    "w4_rad_s", "wind_x_m_s", "wind_y_m_s", "wind_z_m_s", "saturated"])
        for k in range(len(trace.t_s)):
            w.writerow([f"{trace.t_s[k]:.6f}"]
                       + [f"{v:.6f}" for v in trace.position_enu_m[k]]
                       + [f"{v:.3f}" for v in sp[k]]
                       + [f"{v:.6f}" for v in trace.euler_rad[k]]
                       + [f"{v:.3f}" for v in trace.rotor_cmd_rad_s[k]]
                       + [f"{v:.3f}" for v in trace.wind_enu_m_s[k]]
                       + [int(trace.saturated[k])])


def node_parameters(scenario: Scenario) -> dict[str, dict[str, Any]]:
    """What a scenario adds to the sim's and the disturbance node's parameters
    (node name -> {parameter: value}) so that the nodes blow and fail what
    :func:`fly_run` does: the sim's faults, the disturbance node's turbulence
    and gust direction (the controller's mode and setpoint:
    :func:`.position_ros.controller_parameters`). Empty for the paper's
    scenarios (their files give exactly what they gave)."""
    out: dict[str, dict[str, Any]] = {"sim_node": {}, "disturbance_node": {}}
    f = scenario.faults
    if f is not None:
        out["sim_node"].update(rotor_thrust_scale=[float(v) for v in f.rotor_thrust_scale],
                               initial_roll_rad=float(f.initial_roll_rad),
                               initial_pitch_rad=float(f.initial_pitch_rad))
    tb = scenario.turbulence
    if tb is not None:
        out["disturbance_node"].update(
            turbulence_intensity=tb.intensity, turbulence_seed=int(tb.seed),
            turbulence_start_s=float(tb.start_s),
            turbulence_altitude_m=float(max(1.0, scenario.target_position_m[2])))
    g = scenario.gust
    if g is not None and not g.vertical:
        out["disturbance_node"]["default_gust_direction_enu"] = [float(v) for v in g.direction_enu]
    return out


def is_position_run(scenario: Scenario, controller: str) -> bool:
    """A position-mode report: the scenario holds position, or a position controller was asked for."""
    return scenario.hold == "position" or controller in POSITION_CONTROLLER_KINDS


def kinds_of(controller: str) -> list[str]:
    """The runs of ``--controller`` on a position scenario (``all``: :data:`RUNS`)."""
    return list(RUNS) if controller == "all" else [controller]


def fly_and_report(scenario: Scenario, kinds, quad: QuadParams, gains: Mapping[str, Any],
                   out_dir: Path, *, plot: bool = False, fly: Optional[Callable] = None,
                   say: Callable[[str], None] = print, check_stop: Callable[[], None] = lambda: None
                   ) -> tuple[dict, str]:
    """Fly each kind (headless :func:`fly_run`, or ``fly(kind) -> {label: trace}``,
    e.g. lockstep over DDS), write a CSV per run (and the figure with
    ``plot``); the traces by label and the summary table."""
    traces: dict[str, Any] = {}
    files: dict[str, str] = {}  # label -> CSV name: position-KIND.csv, position-KIND-NS.csv
    for kind in kinds:
        if fly is not None:
            for label, tr in fly(kind).items():  # label_of(kind), or with ' NS' per vehicle
                vehicle = label[len(label_of(kind)):].strip().replace("/", "")
                traces[label] = tr
                files[label] = f"position-{kind}{'-' + vehicle if vehicle else ''}.csv"
            continue
        last = [-1.0]

        def progress(t_s: float, position: tuple, kind: str = kind) -> None:
            check_stop()
            if t_s - last[0] >= 5.0:
                last[0] = t_s
                say(f"{label_of(kind)}: t = {t_s:5.1f} s  position ({position[0]:6.2f}, "
                    f"{position[1]:6.2f}, {position[2]:6.2f}) m")

        traces[label_of(kind)] = fly_run(scenario, kind, quad, gains, progress=progress)
        files[label_of(kind)] = f"position-{kind}.csv"
    for label, tr in traces.items():
        write_csv(tr, out_dir / files[label])
    text = table(scenario, evaluate_all(traces, scenario))
    if plot:
        from fuzzy_hover_control.mission.plots import plot_position
        png = plot_position(traces, scenario, out_dir / f"{scenario.name}.png")
        say(f"figure: {png}")
    return traces, text
