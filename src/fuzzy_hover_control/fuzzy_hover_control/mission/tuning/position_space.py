"""The tuning spaces of the position controllers (issue 18).

``fuzzy_position`` (:data:`FUZZY_DIMS`, 16 numbers): per axis group the
sets of the altitude tuner (:mod:`.space`; height defuzzification, apexes at
0, symmetric: the vehicle is), each part given by its slope at 0 (the gain
of the straight map) and its breakpoint (where the output saturates; level =
slope x breakpoint), searched on a log scale. The horizontal P part has five
sets, i.e. a knee (its position as a fraction of the breakpoint and its
output as a fraction of the level): P(e) may bend, steep near the setpoint
and flatter outside or the other way round, which a linear gain cannot.
Vertical and tilt have three sets per part (a saturating linear map); yaw
keeps its defaults (the scenarios do not excite it). And the optional I
parts beyond the PD-like engine (``horizontal_ki_1_s3``, ``vertical_ki_1_s3``;
0 = off, the default): the cascade PID has integrators, so the fuzzy
controller may use them too.

``cascade_pid`` (:data:`PID_DIMS`, 9 numbers): the gains of the four loops
of the PX4 / Crazyflie cascade, log scale; the D gains stay 0 and yaw keeps
its defaults, as in those autopilots' default tunings.

The fuzzy controller is tuned with the structure of :data:`FUZZY_BASE`, as the
altitude tuner's preset is (``--observer-bandwidth``, ``--disturbance-feedforward``):
the 3-axis observer (10 rad/s) gives the P and D parts their position and
velocity, and its estimates of the unmodelled acceleration and angular
acceleration (the weak rotor, the wind) are fed forward. That is how a PD-like
controller answers a steady disturbance; the I parts stay in the space for the
tuner to use or not. Without it the same budget found 0.07-0.08 m against the
cascade PID's 0.03 m (docs/position_mode.md, "Earlier runs").

The limits (tilt, rates, speeds, headroom, velocity filter) are not searched:
every controller flies with the same ones. The point of the defaults is each
space's ``x0``, so the tuned controller can only be better than the default.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from quad_sim.vehicle import QuadParams

from fuzzy_hover_control.mission.tuning.position import PositionSpace
from fuzzy_hover_control.mission.tuning.space import _part, _part5
from fuzzy_hover_control.flight.position import (CascadePIDParams, FuzzyPositionParams,
                                                 HorizontalFuzzyParams, TiltFuzzyParams,
                                                 VerticalFuzzyParams, make_position_controller)

__all__ = ["FUZZY_DIMS", "FUZZY_BASE", "PID_DIMS", "SPACES", "fuzzy_params", "pid_params", "space_of",
           "preset_values", "preset_text"]

FUZZY_DIMS = (
    ("log10_h_kp_1_s2", -0.5, 1.7, "horizontal P slope at 0, 0.3..50 m/s^2 per m"),
    ("log10_h_p_break_m", -1.3, 0.7, "horizontal P breakpoint (full output beyond), 0.05..5 m"),
    ("log10_h_p_knee", -1.3, -0.05, "horizontal P knee as a fraction of the breakpoint, 0.05..0.9"),
    ("h_p_knee_out", 0.05, 0.95, "horizontal P output at the knee as a fraction of the level"),
    ("log10_h_kd_1_s", -0.5, 1.5, "horizontal D slope, 0.3..30 m/s^2 per m/s"),
    ("log10_h_d_break_m_s", -1.3, 1.0, "horizontal D breakpoint, 0.05..10 m/s"),
    ("log10_v_kp_1_s2", -0.5, 1.7, "vertical P slope, 0.3..50 m/s^2 per m"),
    ("log10_v_p_break_m", -1.3, 0.7, "vertical P breakpoint, 0.05..5 m"),
    ("log10_v_kd_1_s", -0.5, 1.5, "vertical D slope, 0.3..30 m/s^2 per m/s"),
    ("log10_v_d_break_m_s", -1.3, 1.0, "vertical D breakpoint, 0.05..10 m/s"),
    ("log10_t_kp_1_s2", 1.0, 3.5, "tilt P slope, 10..3162 rad/s^2 per rad"),
    ("log10_t_p_break_rad", -2.3, 0.0, "tilt P breakpoint, 0.005..1 rad"),
    ("log10_t_kd_1_s", 0.0, 2.5, "tilt D slope, 1..316 rad/s^2 per rad/s"),
    ("log10_t_d_break_rad_s", -1.3, 1.0, "tilt D breakpoint, 0.05..10 rad/s"),
    ("h_ki_1_s3", 0.0, 10.0, "horizontal I part (beyond the PD-like engine), 0 = off"),
    ("v_ki_1_s3", 0.0, 10.0, "vertical I part, 0 = off"),
)
def _fuzzy_base():
    """:data:`FUZZY_BASE`: the defaults with the observer and both feed-forwards on."""
    return dataclasses.replace(FuzzyPositionParams(), observer_bandwidth_rad_s=10.0,
                               disturbance_feedforward=True,
                               torque_feedforward_bandwidth_rad_s=10.0)


#: The structure every fuzzy_position candidate flies with (see the module doc).
FUZZY_BASE = _fuzzy_base()

#: The largest output level of each kind of part (the params' upper bounds).
_LEVEL_CAP = {"h": 100.0, "v": 100.0, "t": 1e4}

PID_DIMS = (
    ("log10_pos_kp_xy_1_s", -1.0, 1.0, "position P, x and y, 0.1..10 1/s"),
    ("log10_pos_kp_z_1_s", -1.0, 1.0, "position P, z, 0.1..10 1/s"),
    ("log10_vel_kp_xy_1_s", -1.0, 1.3, "velocity P, x and y, 0.1..20 1/s"),
    ("log10_vel_ki_xy_1_s2", -2.0, 1.0, "velocity I, x and y, 0.01..10 1/s^2"),
    ("log10_vel_kp_z_1_s", -1.0, 1.3, "velocity P, z, 0.1..20 1/s"),
    ("log10_vel_ki_z_1_s2", -2.0, 1.0, "velocity I, z, 0.01..10 1/s^2"),
    ("log10_att_kp_tilt_1_s", 0.0, 1.7, "attitude P, roll and pitch, 1..50 1/s"),
    ("log10_rate_kp_tilt_1_s", 0.3, 2.0, "rate P, roll and pitch, 2..100 1/s"),
    ("log10_rate_ki_tilt_1_s2", -1.0, 2.0, "rate I, roll and pitch, 0.1..100 1/s^2"),
)


def _decode(dims, x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if len(x) != len(dims):
        raise ValueError(f"expected {len(dims)} numbers, got {len(x)}")
    return np.array([10.0 ** v if name.startswith("log10_") else v
                     for (name, *_), v in zip(dims, x)])


def _group(cls, part_p, part_d):
    """A group instance from the (range, points, out range, out points) of its P and D part."""
    names = [f.name for f in dataclasses.fields(cls)]
    return cls(**dict(zip(names, (*part_p, *part_d))))


def fuzzy_params(x, base=None):
    """FuzzyPositionParams of a point of :data:`FUZZY_DIMS` (``base``: the rest)."""
    v = _decode(FUZZY_DIMS, x)
    hkp, hb, kn, ko, hkd, hdb, vkp, vb, vkd, vdb, tkp, tb, tkd, tdb, hki, vki = v

    def level(kind: str, slope: float, brk: float) -> float:
        return min(slope * brk, _LEVEL_CAP[kind])

    base = base if base is not None else FuzzyPositionParams()
    # the knee's output fraction: below the line through the origin it makes P(e)
    # flatter near 0, above it steeper (kp is the slope of the straight map)
    return dataclasses.replace(
        base, defuzz="height", horizontal_ki_1_s3=float(f"{hki:.6g}"),
        vertical_ki_1_s3=float(f"{vki:.6g}"),
        horizontal=_group(HorizontalFuzzyParams,
                          _part5(hb, hb, level("h", hkp, hb), 1.0, kn, kn, ko, ko),
                          _part(hdb, hdb, level("h", hkd, hdb), 1.0)),
        vertical=_group(VerticalFuzzyParams, _part(vb, vb, level("v", vkp, vb), 1.0),
                        _part(vdb, vdb, level("v", vkd, vdb), 1.0)),
        tilt=_group(TiltFuzzyParams, _part(tb, tb, level("t", tkp, tb), 1.0),
                    _part(tdb, tdb, level("t", tkd, tdb), 1.0)))


def _fuzzy_x0() -> tuple:
    """The defaults' point: each part's universe r and S (three spanning sets,
    the linear map S/r: slope S/r, breakpoint r); the horizontal knee halfway
    on the same line; no I parts."""
    p = FuzzyPositionParams()
    h, v, t = p.horizontal.parts(), p.vertical.parts(), p.tilt.parts()
    lg = math.log10
    x = (lg(h[2] / h[0]), lg(h[0]), lg(0.5), 0.5, lg(h[6] / h[4]), lg(h[4]),
         lg(v[2] / v[0]), lg(v[0]), lg(v[6] / v[4]), lg(v[4]),
         lg(t[2] / t[0]), lg(t[0]), lg(t[6] / t[4]), lg(t[4]),
         p.horizontal_ki_1_s3, p.vertical_ki_1_s3)
    return tuple(float(np.clip(a, lo, hi)) for a, (_, lo, hi, _) in zip(x, FUZZY_DIMS))


def pid_params(x, base=None):
    """CascadePIDParams of a point of :data:`PID_DIMS` (``base``: the rest)."""
    v = _decode(PID_DIMS, x)
    names = [name[len("log10_"):] for name, *_ in PID_DIMS]
    return dataclasses.replace(base if base is not None else CascadePIDParams(),
                               **{n: float(f"{a:.6g}") for n, a in zip(names, v)})


def _pid_x0() -> tuple:
    p = CascadePIDParams()
    x = [math.log10(getattr(p, name[len("log10_"):])) for name, *_ in PID_DIMS]
    return tuple(float(np.clip(a, lo, hi)) for a, (_, lo, hi, _) in zip(x, PID_DIMS))


def _make_fuzzy(x, quad: QuadParams):
    return make_position_controller("fuzzy_position", fuzzy_params(x, FUZZY_BASE), quad)


def _make_pid(x, quad: QuadParams):
    return make_position_controller("cascade_pid", pid_params(x), quad)


def _fuzzy_values(x) -> dict:
    return preset_values(fuzzy_params(x, FUZZY_BASE))


def _pid_values(x) -> dict:
    return preset_values(pid_params(x))


def space_of(kind: str) -> PositionSpace:
    """The tuning space of ``kind`` (``fuzzy_position`` or ``cascade_pid``)."""
    if kind == "fuzzy_position":
        return PositionSpace(kind, FUZZY_DIMS, _make_fuzzy, _fuzzy_values, _fuzzy_x0())
    if kind == "cascade_pid":
        return PositionSpace(kind, PID_DIMS, _make_pid, _pid_values, _pid_x0())
    raise ValueError(f"no tuning space for {kind!r}; known: {', '.join(SPACES)}")


SPACES = ("fuzzy_position", "cascade_pid")


def preset_values(params: Any) -> dict:
    """{field: value} of a params object, nested groups as nested dicts
    (what a params file holds under the controller's name)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        out[f.name] = preset_values(v) if dataclasses.is_dataclass(v) else v
    return out


def _yaml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(float(f"{v:.6g}"))
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_yaml(float(a)) for a in v) + "]"
    return str(v)


def preset_text(kind: str, values: dict, comments=()) -> str:
    """A params file for controller_node: ``hold: position``,
    ``position_controller: kind`` and ``kind``'s parameters (a second ``--params-file`` after
    config/hover.yaml, or ``hover_bringup --controller-params``)."""
    lines = [f"# {c}" if c else "#" for c in comments]
    lines += ["/**/controller_node:", "  ros__parameters:", "    hold: position",
              f"    position_controller: {kind}", f"    {kind}:"]

    def emit(d: dict, indent: int) -> None:
        for k, v in d.items():
            if isinstance(v, dict):
                lines.append(" " * indent + f"{k}:")
                emit(v, indent + 2)
            else:
                lines.append(" " * indent + f"{k}: {_yaml(v)}")

    emit(values, 6)
    return "\n".join(lines) + "\n"
