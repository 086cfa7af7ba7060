"""Position mode over DDS (issue 18), ROS-free: what the bringup tells the
controller node and the sim, and the trace of a run from the messages it left.

* :func:`controller_parameters`: the controller node's mode for a run kind: a
  position controller flies ``hold: position`` with ``position_controller``;
  the paper's altitude controllers (``fuzzy_pd``, ``pd``, ``pid``) fly
  ``hold: altitude`` (their own mode, unchanged: four equal speeds) while the
  sim's pose tells where the vehicle went.
* :func:`position_trace`: a :class:`.position_flight.PositionTrace` from the
  pose, motor_speeds, controller_state and wind samples of one vehicle (its
  recording's, :func:`traces_of_run`), one row per distinct
  pose stamp up to the scenario's end: position and attitude from the pose,
  the command answering that stamp (the first one: the sim steps with the
  first valid command stamped with its sample, quad_sim.runtime.CommandGate),
  the wind the sim held over the step (the last sample stamped at or before
  it), the setpoint as the headless run sets it. Over DDS the velocity,
  attitude setpoint and thrust are not sent: NaN.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from quad_sim.physics.frames import euler_zyx_from_quaternion

from fuzzy_hover_control.flight.position import POSITION_CONTROLLER_KINDS
from fuzzy_hover_control.mission.position_flight import PositionTrace, scenario_setpoints

_STAMP_TOL_S = 1e-9  # samples stamped up to this after the end still belong to the run [s]
# Vehicle i of a mission of several (--vehicles N) starts this much further along world +y
# than the scenario says, and in position mode holds its setpoint shifted alike: each flies
# the scenario, translated (the wind is the same everywhere), and its trace is shifted back.
FLEET_SPACING_Y_M = 2.0  # [m]


def fleet_offset_y_m(index: int) -> float:
    """World-y offset [m] of vehicle ``index`` (0 for the first, or the only one)."""
    return FLEET_SPACING_Y_M * index


def holds_position(kind: str) -> bool:
    """True if controller_node flies ``kind`` in ``hold: position``."""
    return kind in POSITION_CONTROLLER_KINDS


def sim_parameters(kind: str) -> dict[str, Any]:
    """sim_node's part of a run of ``kind``: the imu only when the controller flies on it.

    An imu sample costs the sim about twice a pose's publish (its three float64[9]
    covariances) plus the specific force, a few % of a core at 500 Hz (bench/README.md, "imu"):
    the paper's altitude missions, whose controller never reads it, do without it
    (README "Position mode")."""
    return {"publish_imu": holds_position(kind)}


def controller_parameters(scenario: Any, kind: str, offset_y_m: float = 0.0) -> dict[str, Any]:
    """controller_node's parameters that make it fly ``kind`` on ``scenario`` as the
    headless run does (see the module notes): the mode, the controller, the setpoint
    (and its step; position mode), shifted by ``offset_y_m`` along world y."""
    (x, y, z), step = scenario_setpoints(scenario)
    y += offset_y_m
    if not holds_position(kind):  # the paper's mode; said only where a position scenario asks
        mode = {"hold": "altitude"} if getattr(scenario, "hold", "altitude") != "altitude" else {}
        return {**mode, "controller": kind, "target_altitude_m": float(z)}
    out: dict[str, Any] = {"hold": "position", "position_controller": kind, "target_x_m": float(x),
                           "target_y_m": float(y), "target_altitude_m": float(z)}
    if step is not None:
        out.update(step_start_s=float(step[0]), step_offset_m=[float(v) for v in step[1]])
    return out


def traces_of_run(mcap: Any, namespaces: Sequence[str], scenario: Any) -> dict[str, Any]:
    """A :class:`PositionTrace` per vehicle ('/' for none) of a run over DDS, from its
    recording. Position mode over DDS always records: the trace needs every pose of the
    sim, and only a recorder is sure to have them (the sim holds t = 0 until the
    recorders read its streams, ``start_recorders``; the bringup's live monitor would
    match the sim's publishers only after the sim started, and miss the first samples,
    or all of a short run on a busy machine)."""
    from fuzzy_hover_control.mission.recorder import position_samples_from_mcap
    samples = position_samples_from_mcap(mcap, list(namespaces))
    return {ns or "/": position_trace(*samples[ns], scenario, offset_y_m=fleet_offset_y_m(i))
            for i, ns in enumerate(namespaces)}


def _flown_setpoints(ts: np.ndarray, state: Sequence[tuple], scenario: Any,
                     offset_y_m: float) -> np.ndarray:
    """(n, 3) setpoint of each sample time: the last controller state's at or before it
    (shifted back by the fleet offset), the scenario's before the first state."""
    base, step = scenario_setpoints(scenario)
    setpoint = np.tile(np.array(base, dtype=float), (len(ts), 1))
    if step is not None:
        setpoint[ts >= step[0]] += np.array(step[1], dtype=float)
    flown = sorted((s[0], s[4]) for s in state if len(s) > 4 and all(map(math.isfinite, s[4])))
    if flown:
        state_t = np.array([t for t, _ in flown])
        state_sp = np.array([sp for _, sp in flown], dtype=float).reshape(len(flown), 3)
        state_sp[:, 1] -= offset_y_m  # the scenario's frame, as the position
        idx = np.searchsorted(state_t, ts + _STAMP_TOL_S, side="right") - 1
        known = idx >= 0
        setpoint[known] = state_sp[idx[known]]
    return setpoint


def _first_by_stamp(samples: Sequence[tuple]) -> dict[float, tuple]:
    out: dict[float, tuple] = {}
    for s in samples:
        out.setdefault(s[0], s)
    return out


def position_trace(pose: Sequence[tuple], motor: Sequence[tuple], state: Sequence[tuple],
                   wind: Sequence[tuple], scenario: Any, offset_y_m: float = 0.0) -> PositionTrace:
    """The trace of one vehicle (see the module notes) from

    * ``pose``: (t [s], position ENU (3), orientation xyzw (4)),
    * ``motor``: (t, four rotor speeds [rad/s]),
    * ``state``: (t, command, saturated, mode, setpoint (x, y, z) [m]) of controller_state:
      each sample's setpoint is the one the controller flew it to (the last state stamped
      at or before it; before the first, the scenario's), so a setpoint published by hand
      mid-run is in the trace,
    * ``wind``: (t, wind ENU (3) [m/s]);

    ``offset_y_m`` is the vehicle's fleet offset, taken off its position.
    """
    poses = _first_by_stamp(pose)
    ts = np.array(sorted(t for t in poses if t <= scenario.duration_s + _STAMP_TOL_S))
    n = len(ts)
    cmd = _first_by_stamp(motor)
    states = _first_by_stamp(state)
    position = np.array([poses[t][1] for t in ts]).reshape(n, 3)
    position[:, 1] -= offset_y_m  # the scenario's frame (see FLEET_SPACING_Y_M)
    euler = np.array([euler_zyx_from_quaternion(poses[t][2]) for t in ts]).reshape(n, 3)
    nan4 = (math.nan,) * 4
    rotor = np.array([cmd[t][1] if t in cmd else nan4 for t in ts]).reshape(n, 4)
    saturated = np.array([bool(states[t][2]) if t in states else False for t in ts])
    valid = np.array([t in states and states[t][3] == "control" for t in ts])
    wind_enu = np.zeros((n, 3))
    if wind:
        wind_sorted = sorted(wind, key=lambda w: w[0])
        wind_t = np.array([w[0] for w in wind_sorted])
        wind_v = np.array([w[1] for w in wind_sorted]).reshape(len(wind_sorted), 3)
        idx = np.searchsorted(wind_t, ts + _STAMP_TOL_S, side="right") - 1
        held = idx >= 0  # before the first sample: calm
        wind_enu[held] = wind_v[idx[held]]
    setpoint = _flown_setpoints(ts, state, scenario, offset_y_m)
    nan3 = np.full((n, 3), math.nan)
    return PositionTrace(ts, position, nan3.copy(), euler, setpoint, rotor, wind_enu,
                         nan3.copy(), np.full(n, math.nan), saturated, valid)
