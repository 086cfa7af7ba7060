"""The machine's own floor for a 500 Hz loop: a bare Python loop that sleeps to
absolute 2 ms deadlines (the sim's real-time loop without ROS, physics or a
second thread) and counts its missed cycles the way the sim does (a period
longer than 1.5 nominal periods, quad_sim.runtime.PeriodStats).

    python bench/sleep_floor.py --seconds 60     # prints one JSON line

A miss here is a late wake-up of the machine, not of our code: on a VM whose
idle vCPU halts (no guest halt polling), waking can take milliseconds when
the host is slow to run the vCPU again. soak.py runs this beside the three
nodes for the same window, so the sim's missed cycles can be given against
what the machine allows in that window.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time


def sleep_loop(seconds: float, period_s: float = 0.002, late_factor: float = 1.5) -> dict:
    """Sleep to absolute deadlines ``period_s`` apart for ``seconds``: cycles, missed
    (period > late_factor x period_s), the worst period [ms] and the CPU share [%]."""
    period = int(round(period_s * 1e9))
    late = late_factor * period
    c0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = last = time.monotonic_ns()
    end = t0 + int(seconds * 1e9)
    k = cycles = missed = worst = 0
    while last < end:
        k += 1
        delay = t0 + k * period - time.monotonic_ns()
        if delay > 0:
            time.sleep(delay * 1e-9)
        now = time.monotonic_ns()
        p, last = now - last, now
        cycles += 1
        missed += p > late
        worst = max(worst, p)
    c1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu_s = (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)
    return {"cycles": cycles, "missed": int(missed), "missed_pct": 100.0 * missed / cycles,
            "worst_ms": worst * 1e-6, "cpu_pct": 100.0 * cpu_s / ((last - t0) * 1e-9)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--period", type=float, default=0.002, help="loop period [s]")
    args = ap.parse_args(argv)
    print(json.dumps(sleep_loop(args.seconds, args.period)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
