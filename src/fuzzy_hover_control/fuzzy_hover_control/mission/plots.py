"""Figures (matplotlib, PNG, no display needed).

* :func:`plot_mission`: the paper's Figure 8 style: altitude, setpoint and the
  gust window over time, rotor speed below; several runs overlaid.
* :func:`plot_position`: position mode (issue 18): x, y, z and tilt over
  time of several runs, setpoints dashed, gust and turbulence marked.
* :func:`plot_linear_analysis`: the paper's Figures 3 and 4: root locus and
  step response of the linearised altitude loop G(s) = 4 nu / s^2 under P and
  PD control (ENU sign convention: more rotor speed, more height).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional

import matplotlib

matplotlib.use("Agg")  # files only; never a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

from quad_sim.vehicle import QuadParams  # noqa: E402

from fuzzy_hover_control.mission.headless import Trace  # noqa: E402
from fuzzy_hover_control.mission.scenario import Scenario  # noqa: E402
from fuzzy_hover_control.flight.controllers import altitude_gain
from fuzzy_hover_control.mission.position_metrics import tilt_rad, window_start_s


def plot_mission(runs: Mapping[str, Trace], scenario: Scenario, path: Path,
                 title: Optional[str] = None) -> Path:
    """Altitude (top) and rotor command (bottom) of each run against time."""
    fig, (ax_z, ax_w) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True,
                                     gridspec_kw={"height_ratios": [2.2, 1]})
    g = scenario.gust
    for ax in (ax_z, ax_w):
        if g is not None:
            ax.axvspan(g.start_s, g.end_s, color="tab:orange", alpha=0.15,
                       label=f"gust {g.speed_m_s:+.1f} m/s" if ax is ax_z else None)
        ax.grid(True, alpha=0.3)
    first = next(iter(runs.values()))
    ax_z.plot(first.t_s, first.setpoint_m, "k--", lw=1.0, label="setpoint")
    styles = ("-", "--", "-.", ":")
    for i, (label, tr) in enumerate(runs.items()):
        ls = styles[i % len(styles)]
        ax_z.plot(tr.t_s, tr.altitude_m, ls, lw=1.6, label=label)
        ax_w.plot(tr.t_s, tr.command_rad_s, ls, lw=1.0, label=label)
    band = 0.02 * abs(scenario.setpoint_m - scenario.initial_altitude_m)
    ax_z.axhspan(scenario.setpoint_m - band, scenario.setpoint_m + band, color="0.5", alpha=0.12,
                 label="2 % band")
    ax_z.set_ylabel("altitude [m]")
    ax_z.legend(loc="lower right", fontsize=8)
    ax_w.set_ylabel("rotor speed [rad/s]")
    ax_w.set_xlabel("time [s]")
    ax_z.set_title(title or f"{scenario.name}: {scenario.description}")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _axis_limits(values: list, setpoint: np.ndarray, min_half_m: float) -> tuple[float, float]:
    """Limits around the setpoint that show the runs that stay near it; a run
    that drifts away leaves the plot (see the legend) instead of flattening
    the others."""
    dev = [float(np.nanmax(np.abs(v - setpoint))) for v in values]
    near = [d for d in dev if np.isfinite(d) and d < 5.0] or [min_half_m]
    half = max(min_half_m, 1.3 * max(near))
    return float(np.nanmin(setpoint) - half), float(np.nanmax(setpoint) + half)


def plot_position(runs: Mapping, scenario: Scenario, path: Path,
                  title: Optional[str] = None) -> Path:
    """x, y, z, tilt and the position error (from the hold window on) of each
    run (a PositionTrace) against time."""
    fig, axes = plt.subplots(5, 1, figsize=(9, 11.5), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1, 1, 1.2]})
    g, tb = scenario.gust, scenario.turbulence
    for i, ax in enumerate(axes):
        if g is not None:
            ax.axvspan(g.start_s, g.end_s, color="tab:orange", alpha=0.15,
                       label=f"gust {g.speed_m_s:g} m/s" if i == 0 else None)
        if tb is not None:
            ax.axvspan(tb.start_s, scenario.duration_s, color="tab:purple", alpha=0.06,
                       label=f"{tb.intensity} turbulence" if i == 0 else None)
        ax.grid(True, alpha=0.3)
    styles = ("-", "--", "-.", ":")
    first = next(iter(runs.values()))
    sp = getattr(first, "setpoint_enu_m", None)
    sp = np.asarray(first.setpoint if sp is None else sp)
    for j, name in enumerate(("x", "y", "z")):
        ax = axes[j]
        ax.plot(first.t_s, sp[:, j], "k--", lw=1.0, label="setpoint" if j == 0 else None)
        values = []
        for i, (label, tr) in enumerate(runs.items()):
            v = np.asarray(tr.position_enu_m)[:, j]
            values.append(v)
            ax.plot(tr.t_s, v, styles[i % len(styles)], lw=1.4, label=label if j == 0 else None)
        lo, hi = _axis_limits(values, sp[:, j], 0.5 if j < 2 else 1.0)
        ax.set_ylim(min(lo, -0.3) if j == 2 else lo, hi)
        ax.set_ylabel(f"{name} [m]")
    tilts = []
    for i, (label, tr) in enumerate(runs.items()):
        tilt = np.degrees(tilt_rad(tr.euler_rad))
        tilts.append(tilt)
        axes[3].plot(tr.t_s, tilt, styles[i % len(styles)], lw=1.2, label=label)
    shown = [float(np.nanmax(t)) for t in tilts if np.nanmax(t) < 60.0] or [10.0]
    axes[3].set_ylim(0.0, max(5.0, 1.3 * max(shown)))
    axes[3].set_ylabel("tilt [deg]")
    t0 = window_start_s(scenario)
    errs = []
    for i, (label, tr) in enumerate(runs.items()):
        keep = np.asarray(tr.t_s) >= t0
        e = 100.0 * np.linalg.norm(np.asarray(tr.setpoint_enu_m) - np.asarray(tr.position_enu_m),
                                   axis=1)[keep]
        errs.append(float(np.nanmax(e)) if e.size else 0.0)
        axes[4].plot(np.asarray(tr.t_s)[keep], e, styles[i % len(styles)], lw=1.2, label=label)
    near = [e for e in errs if np.isfinite(e) and e < 100.0] or [10.0]
    axes[4].set_ylim(0.0, 1.2 * max(near))
    axes[4].set_ylabel("position error [cm]")
    axes[4].set_xlabel("time [s]")
    axes[0].legend(loc="upper left", fontsize=8, ncol=2)
    axes[0].set_title(title or f"{scenario.name}: {scenario.description}", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_linear_analysis(path: Path, quad: Optional[QuadParams] = None,
                         kp_rad_s_per_m: float = 66.7, kd_rad_per_m: float = 100.0) -> Path:
    """Root locus and unit-step response of P and PD on G(s) = 4 nu / s^2."""

    k = altitude_gain(quad if quad is not None else QuadParams())  # 4 nu [m/s^2 per rad/s]
    gains = np.linspace(0.0, 2.0 * kp_rad_s_per_m, 400)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    t = np.linspace(0.0, 15.0, 1500)
    for col, (name, ratio) in enumerate((("P", 0.0), ("PD", kd_rad_per_m / kp_rad_s_per_m))):
        # closed-loop characteristic polynomial: s^2 + k*Kd*s + k*Kp, with Kd = ratio*Kp
        poles = np.array([np.roots([1.0, k * ratio * g, k * g]) for g in gains])
        ax = axes[0, col]
        ax.plot(poles.real, poles.imag, ".", ms=2, color="tab:blue")
        at = np.roots([1.0, k * ratio * kp_rad_s_per_m, k * kp_rad_s_per_m])
        ax.plot(at.real, at.imag, "rx", ms=9, label=f"Kp = {kp_rad_s_per_m:g}")
        ax.plot([0], [0], "ko", mfc="none", label="open-loop poles (double)")
        ax.axvline(0.0, color="k", lw=0.6)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"root locus, {name} control" + (f" (Kd/Kp = {ratio:.2f} s)" if ratio else ""))
        ax.set_xlabel("real [1/s]")
        ax.set_ylabel("imaginary [1/s]")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        num = [k * ratio * kp_rad_s_per_m, k * kp_rad_s_per_m] if ratio else [k * kp_rad_s_per_m]
        den = [1.0, k * ratio * kp_rad_s_per_m, k * kp_rad_s_per_m]
        tt, y = signal.step(signal.TransferFunction(num, den), T=t)
        ax = axes[1, col]
        ax.plot(tt, y, lw=1.5)
        ax.axhline(1.0, color="k", ls="--", lw=0.8)
        ax.set_title(f"unit step, {name} control")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("altitude [m]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"Linearised altitude loop G(s) = 4 nu / s^2, 4 nu = {k:.4g} m/s^2 per rad/s "
                 "(paper Figures 3 and 4)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
