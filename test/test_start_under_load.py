"""Start-up under load (issue 32): three vehicles in real time, both cores busy.

Nine nodes starting on a loaded 2-core machine take seconds to discover each
other. The sims hold t = 0 (``start_held``) until every controller has
answered its sim's first sample and the bringup releases them together
(``topics.START``); the controllers judge staleness only from the first
sample stamped after 0. So a slow start costs waiting, not a failsafe.
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.dds

RUNS = 5
VEHICLES = 3
DURATION_S = 5.0       # past the rise of the 8 m climb (rise 2.78 s, 90 % at about 3.1 s)
SETPOINT_M = 8.0
BUSY_LOOP = "while True: pass"


def _max_altitude_m(path) -> float:
    with open(path) as f:
        return max(float(row["altitude_m"]) for row in csv.DictReader(f))


@pytest.fixture
def busy_cores():
    """One busy loop per core for the length of the test."""
    loops = [subprocess.Popen([sys.executable, "-c", BUSY_LOOP]) for _ in range(os.cpu_count() or 2)]
    yield len(loops)
    for p in loops:
        p.kill()
        p.wait()


def test_three_vehicles_on_busy_cores_start_without_a_failsafe(ros, tmp_path, busy_cores):
    """No failsafe before every sim is released and flying; one in flight (a sim or a
    controller not scheduled for 0.2 s on the loaded cores) is said, not a failure:
    issue 32 stays open for it."""
    assert busy_cores >= 2
    in_flight: list[tuple[int, str]] = []
    for run in range(RUNS):
        out_dir = tmp_path / f"run{run}"
        res = subprocess.run(["hover_bringup", "--vehicles", str(VEHICLES), "--duration",
                              str(DURATION_S), "--out", str(out_dir)],
                             env=ros.env, capture_output=True, text=True, timeout=240)
        log = res.stdout + res.stderr
        assert res.returncode == 0, f"run {run}:\n{log[-4000:]}"
        lines = res.stdout.splitlines()  # the bringup's stdout: the nodes' lines as they came
        released_at = [k for k, ln in enumerate(lines) if "released: sim time starts" in ln]
        released = sorted(lines[k].split("]")[0] for k in released_at)
        assert released == [f"[quad{i}/sim_node" for i in range(1, VEHICLES + 1)], f"run {run}"
        failsafe_at = [k for k, ln in enumerate(lines) if "mode failsafe" in ln]
        # the start: no failsafe until every sim has been released
        assert not failsafe_at or failsafe_at[0] > released_at[-1], \
            f"run {run}: a failsafe at start:\n" + "\n".join(lines[:failsafe_at[0] + 1])[-4000:]
        if failsafe_at:  # in flight, a process starved for altitude_timeout_s still trips it
            in_flight.append((run, lines[failsafe_at[0]]))
        for i in range(1, VEHICLES + 1):
            peak = _max_altitude_m(out_dir / f"altitude-fuzzy_pd-quad{i}.csv")
            assert peak >= 0.9 * SETPOINT_M, f"run {run}: quad{i} reached only {peak:.3f} m"
    print(f"failsafes in flight (a process starved for 0.2 s), not at start: {in_flight}")
