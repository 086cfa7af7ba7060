"""Item 6 of issue 14: the workspace's ``ros2 topic echo`` and ``hz`` on the 500 Hz streams.

The three nodes run as in ``ros_nodes.py`` (config/hover.yaml, the sim's
``timing:`` log every 2 s, a domain of their own). Three windows of the same
length, one after the other:

A. nothing attached (the baseline);
B. ``ros2 topic echo /altitude`` attached, its output to a file: messages
   printed per second, the ``A message was lost`` count it reported, its CPU
   share, and the sim's period p99 and rate meanwhile;
C. ``ros2 topic hz /pose`` attached: the rate it prints, its CPU share, the
   sim's timing.

    bash tools/with_env.sh python bench/ros2_cli.py [--window 20]   # -> bench/ros2_cli.json
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import tempfile
import time
from pathlib import Path

from common import BENCH, Domain, Proc, cpu_seconds, log, machine, parse_timing, summarize_windows
from ros_nodes import STATS_PERIOD_S, Listener, start_nodes


def _attached(name: str, args: list[str], dom: Domain, tmp: Path, window_s: float,
              warmup_s: float) -> tuple[Proc, dict]:
    ros2 = shutil.which("ros2")
    if ros2 is None:
        raise SystemExit("ros2 is not on PATH: run via `bash tools/with_env.sh python bench/...`")
    proc = Proc(name, [ros2, *args], dom.env(), tmp / f"{name}.log")
    deadline = time.monotonic() + 30
    while not proc.output().count("\n") and time.monotonic() < deadline:
        time.sleep(0.1)  # discovery, then its first output
    time.sleep(warmup_s)
    text0, c0, w0, m0 = proc.output(), cpu_seconds(proc.pid), time.time(), time.monotonic()
    time.sleep(window_s)
    text1, c1, w1, m1 = proc.output(), cpu_seconds(proc.pid), time.time(), time.monotonic()
    alive = proc.alive()
    proc.stop()
    span = m1 - m0
    return proc, {"t0": w0, "t1": w1, "window_s": round(span, 2), "alive": alive,
                  "cpu_pct": 100.0 * ((c1 or 0) - (c0 or 0)) / span,
                  "text0": text0, "text1": text1}


def _lost(text: str) -> int:
    counts = [int(c) for c in re.findall(r"total count: (\d+)", text)]
    return counts[-1] if counts else 0


def run(window_s: float = 20.0, warmup_s: float = 3.0) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="bench-ros2-cli-"))
    with Domain() as dom:
        procs = start_nodes(dom, tmp)
        lis = Listener(dom.id)
        try:
            lis.wait_graph()
            lis.close()  # nothing of ours stays attached in window A
            time.sleep(warmup_s)
            a0 = time.time()
            time.sleep(window_s)
            a1 = time.time()
            _, echo = _attached("echo", ["topic", "echo", "/altitude"], dom, tmp, window_s, warmup_s)
            _, hz = _attached("hz", ["topic", "hz", "/pose"], dom, tmp, window_s, warmup_s)
        finally:
            for p in procs.values():
                p.stop()
    lines = [w for w in parse_timing(procs["sim_node"].output()) if not w["at_exit"]]

    def sim(t0: float, t1: float) -> dict:
        inside = [w for w in lines if t0 + STATS_PERIOD_S * 0.9 <= w["wall"] <= t1 + 0.05]
        before = [w for w in lines if w["wall"] < t0 + STATS_PERIOD_S * 0.9]
        return summarize_windows(inside, STATS_PERIOD_S, before[-1]["missed"] if before else 0)

    printed = echo["text1"].count("altitude_m: ") - echo["text0"].count("altitude_m: ")
    rates = [float(r) for r in re.findall(r"average rate: ([\d.]+)", hz["text1"])]
    res = {
        "window_s": window_s,
        "A_nothing_attached": {"sim": sim(a0, a1)},
        "B_echo_altitude": {"sim": sim(echo["t0"], echo["t1"]), "echo_alive": echo["alive"],
                            "printed_per_s": printed / echo["window_s"],
                            "lost_reported_in_window": _lost(echo["text1"]) - _lost(echo["text0"]),
                            "echo_cpu_pct": echo["cpu_pct"]},
        "C_hz_pose": {"sim": sim(hz["t0"], hz["t1"]), "hz_alive": hz["alive"],
                      "hz_last_rate": rates[-1] if rates else float("nan"),
                      "hz_rate_min": min(rates) if rates else float("nan"),
                      "hz_cpu_pct": hz["cpu_pct"]},
        "logs": str(tmp),
    }
    log(f"ros2 cli: {json.dumps({k: v for k, v in res.items() if k != 'logs'}, default=str)}")
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--window", type=float, default=20.0, help="seconds per window (default 20)")
    ap.add_argument("--out", type=Path, default=BENCH / "ros2_cli.json")
    args = ap.parse_args()
    res = {"date": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "machine": machine(), **run(args.window)}
    args.out.write_text(json.dumps(res, indent=1, default=str))
    log(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
