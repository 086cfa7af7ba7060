"""Item 7: how cost grows -- headless wall time vs simulated duration, batch wall time vs N."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from common import BENCH, CONFIG, log


def headless_curve(durations) -> list[dict]:
    from fuzzy_hover_control.flight.controllers import make_controller
    from fuzzy_hover_control.mission.headless import fly
    from fuzzy_hover_control.mission.scenario import load_scenario
    base = load_scenario("hover_8m_gust", CONFIG / "scenarios")
    rows = []
    for d in durations:
        keep = base.gust is not None and base.gust.end_s < d
        sc = dataclasses.replace(base, duration_s=float(d), gust=base.gust if keep else None)
        w = min(fly(sc, make_controller("fuzzy_pd"), dt_s=0.002).wall_time_s for _ in range(2))
        rows.append({"sim_s": float(d), "wall_s": w, "rtf": d / w})
    return rows


def plot(headless_rows, batch: dict, path: Path = BENCH / "cost_growth.png") -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    xs = [r["sim_s"] for r in headless_rows]
    ys = [r["wall_s"] for r in headless_rows]
    a.plot(xs, ys, "o-", label="headless fly (QuadSim + fuzzy PD, 2 ms)")
    a.plot(xs, xs, "--", color="gray", label="real time")
    a.set_xlabel("simulated duration [s]")
    a.set_ylabel("wall time [s]")
    a.set_xscale("log")
    a.set_yscale("log")
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=8)
    a.set_title("headless: wall time vs duration")
    if batch.get("status") == "measured":
        rows = batch["rows"]
        b.plot([r["n"] for r in rows], [r["wall_s"] for r in rows], "o-",
               label=f"batch, {rows[0]['sim_seconds']:g} sim-s per vehicle")
        b.set_xscale("log")
        b.set_yscale("log")
        b.legend(fontsize=8)
    else:
        b.text(0.5, 0.5, "mission/fleet.py: pending\n(not available at run time)", ha="center",
               va="center", transform=b.transAxes)
    b.set_xlabel("vehicles N")
    b.set_ylabel("wall time [s]")
    b.grid(True, which="both", alpha=0.3)
    b.set_title("batch: wall time vs N")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    log(f"plot: {path}")
    return str(path)
