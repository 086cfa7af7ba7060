"""`make test`'s pytest run, in two stages, each timed.

1. The tests that start no DDS traffic (``-m "not dds"``), spread over one
   pytest-xdist worker per core (at most ``MAX_WORKERS``, or
   ``HOVER_TEST_WORKERS``), a module's tests on one worker (``--dist
   loadfile``) so a module's fixtures are built once.
2. The DDS tests (``-m dds``), one at a time: they run nodes in real time
   and time watchdogs, and a second test on the same two cores is load they
   were not written for.

Arguments after the script go to both stages (``make test TEST_ARGS=...``).
A stage that selects no test (pytest's exit 5) is not a failure as long as
the other one ran something. Both stages run even if the first fails, so one
run shows every failure; the exit status is the first stage's failure, else
the second's.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
import time

MAX_WORKERS = 4
NO_TESTS = 5  # pytest's exit status when nothing was selected


def workers() -> int:
    wanted = os.environ.get("HOVER_TEST_WORKERS", "")
    if wanted:
        if not wanted.isdigit() or int(wanted) < 1:
            raise SystemExit(f"run_tests: HOVER_TEST_WORKERS={wanted!r} is not a whole number >= 1")
        return int(wanted)
    return max(1, min(MAX_WORKERS, os.cpu_count() or 1))


def main(argv: list[str]) -> int:
    n = workers()
    parallel = ["-n", str(n), "--dist", "loadfile"] if n > 1 else []
    stages = [(f"without DDS, {n} worker{'s' if n > 1 else ''}", ["-m", "not dds", *parallel]),
              ("DDS, one test at a time", ["-m", "dds"])]
    statuses, times = [], []
    for what, args in stages:
        print(f"\n[test] {what}: pytest {shlex.join(args + argv)}", flush=True)
        t0 = time.monotonic()
        statuses.append(subprocess.call([sys.executable, "-m", "pytest", *args, *argv]))
        times.append(time.monotonic() - t0)
    for (what, _), status, took in zip(stages, statuses, times):
        said = "nothing selected" if status == NO_TESTS else f"exit {status}"
        print(f"[test] {what}: {said} after {took:.0f} s", flush=True)
    if all(s == NO_TESTS for s in statuses):
        return NO_TESTS
    return next((s for s in statuses if s not in (0, NO_TESTS)), 0)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
