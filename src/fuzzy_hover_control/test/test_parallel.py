"""The tuner and the Monte-Carlo sweep on Dask (mission/parallel.py): the
same seed gives byte-identical files on one worker, two local workers and an
existing cluster; a killed worker costs a retry; Ctrl-C stops the cluster we
started and keeps the best so far (no ROS)."""

import dataclasses
import json
import logging
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fuzzy_hover_control.cli import tune
from fuzzy_hover_control.mission import parallel, robustness, tuning
from fuzzy_hover_control.mission.scenario import GustSpec, Scenario

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[3]
TUNED = ROOT / "config" / "fuzzy_pd_tuned.yaml"
# A short gusty mission: the robustness term (noise, draws) is in every cost.
SHORT = Scenario(name="short_gust", duration_s=3.0, setpoint_m=1.0,
                 gust=GustSpec(start_s=1.5, duration_s=0.5, speed_m_s=3.0))


@pytest.fixture(scope="module")
def cluster():
    """A local cluster of 2 worker processes on 127.0.0.1 (no dashboard): the
    'existing scheduler' of --scheduler."""
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 host="127.0.0.1", silence_logs=logging.ERROR, **parallel.NO_DASHBOARD)
    yield c
    c.close()


SHORT_YAML = """mission:
  duration_s: 3.0
  setpoint_m: 1.0
  gust: {start_s: 1.5, duration_s: 0.5, speed_m_s: 3.0}
"""


def _tune(tmp_path: Path, *where: str, polish: bool = False) -> tuple[bytes, bytes]:
    """A tiny tuning (or polish) with the robustness term on a 3 s gusty
    mission: its preset YAML and checkpoint, always at the same paths."""
    scenario = tmp_path / "short_gust.yaml"
    scenario.write_text(SHORT_YAML)
    out = tmp_path / "tiny.yaml"
    ckpt = out.with_name(out.name + ".checkpoint.json")
    for f in (out, ckpt):
        f.unlink(missing_ok=True)
    if polish:
        argv = ["--polish", "--start-from", str(TUNED), "--scenario", str(scenario),
                "--polish-iterations", "1", "--polish-robust-draws", "2", "--out", str(out), *where]
    else:
        argv = ["--scenario", str(scenario), "--popsize", "1", "--generations", "1",
                "--robust-draws", "2", "--seed", "7", "--out", str(out), *where]
    assert tune.main(argv) == 0
    return out.read_bytes(), (ckpt.read_bytes() if ckpt.is_file() else b"")


def test_split_covers_every_item_once_in_order():
    assert parallel.split(7, 3) == [slice(0, 3), slice(3, 5), slice(5, 7)]
    assert parallel.split(2, 5) == [slice(0, 1), slice(1, 2)]
    assert parallel.split(4, 1) == [slice(0, 4)]


def test_costs_are_bit_identical_however_the_candidates_are_cut():
    """The premise of the tasks: a vehicle's flight (and its noise) does not
    depend on the others in its batch."""
    rng = np.random.default_rng(0)
    lo, hi = np.array(tuning.BOUNDS).T
    params = [tuning.params_from_vector(lo + rng.uniform(size=len(lo)) * (hi - lo))
              for _ in range(5)]
    weights = tuning.CostWeights(robust_draws=3)
    whole, info = tuning.evaluate_candidates(params, [SHORT], weights=weights)

    class ThreeTasks(parallel.SerialMap):
        workers = 3
    cut, info_cut = tuning.evaluate_candidates(params, [SHORT], weights=weights,
                                               executor=ThreeTasks())
    assert cut.tobytes() == whole.tobytes() and repr(info_cut) == repr(info)


def test_tuning_is_byte_identical_on_1_and_2_workers_and_a_scheduler(tmp_path, cluster):
    serial = _tune(tmp_path, "--workers", "1")
    # The checkpoint was written, and the robustness term (2 draws) is in each generation's best cost.
    checkpoint = json.loads(serial[1])
    assert checkpoint["config"]["weights"]["robust_draws"] == 2
    history = checkpoint["history"]
    assert len(history) == 2, history                  # generation 0 and 1
    for line in history:
        assert re.search(r"\| robust: penalty \d+\.\d{3}, criterion met in \d+ % of the draws$", line), line
    assert _tune(tmp_path, "--workers", "2") == serial
    assert _tune(tmp_path, "--scheduler", cluster.scheduler_address) == serial


def test_polish_is_byte_identical_on_1_worker_and_a_scheduler(tmp_path, cluster):
    serial = _tune(tmp_path, "--workers", "1", polish=True)
    assert _tune(tmp_path, "--scheduler", cluster.scheduler_address, polish=True) == serial


def test_robustness_table_is_identical_on_1_worker_and_a_scheduler(cluster, capsys):
    def table(*where):
        assert tune.main(["--robustness", "--draws", "4", "--seed", "3",
                          "--markdown", "--tuned", str(TUNED), *where]) == 0
        out = capsys.readouterr().out
        return [ln for ln in out.splitlines() if not ln.startswith("[hover_tune]")]
    serial = table("--workers", "1")
    assert any(ln.startswith("| fuzzy_pd (tuned)") for ln in serial)
    assert table("--scheduler", cluster.scheduler_address) == serial


def test_resume_on_a_cluster_equals_an_uninterrupted_serial_run(tmp_path, cluster):
    settings = tuning.TuneSettings(seed=7, popsize=1, generations=2)
    weights = tuning.CostWeights(robust_draws=2)
    quiet = lambda s: None  # noqa: E731
    whole = tuning.Tuner([SHORT], settings, weights=weights, checkpoint=tmp_path / "a.json",
                         log=quiet)
    whole.run()
    with parallel.make_executor(scheduler=cluster.scheduler_address) as ex:
        part = tuning.Tuner([SHORT], settings, weights=weights, checkpoint=tmp_path / "b.json",
                            log=quiet, executor=ex)
        part.run(stop_after=1)
    resumed = tuning.Tuner([SHORT], settings, weights=weights, checkpoint=tmp_path / "b.json",
                           log=quiet)
    resumed.run(resume=True)
    assert (tmp_path / "b.json").read_bytes() == (tmp_path / "a.json").read_bytes()
    assert resumed.best_params == whole.best_params


def test_a_killed_worker_costs_a_retry_not_the_run(cluster):
    """Kill one worker process while the sweep's tasks fly: they are sent again
    (the nanny starts a new worker) and the answer is the serial one."""
    pert = robustness.draw(40, seed=5)
    pert = dataclasses.replace(pert, gust_start_s=np.full(40, 1.5))   # within SHORT's 3 s
    sc = SHORT
    tasks = robustness.sweep_tasks("pd", {}, pert, sc, chunk=10)
    serial = robustness.join([robustness.fly_task(t) for t in tasks])
    client = distributed.Client(cluster.scheduler_address)
    pids = client.run(os.getpid)
    killed = []

    def kill_one(done, total):
        if not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)
    try:
        with parallel.make_executor(scheduler=cluster.scheduler_address,
                                    progress=kill_one) as ex:
            tasks = robustness.sweep_tasks("pd", {}, pert, sc, chunk=10)
            got = robustness.join(ex.map(robustness.fly_task, tasks * 3)[:len(tasks)])
        assert killed
        for key in ("settling_s", "overshoot_pct", "gust_m", "final_error_m", "switches_late"):
            assert got[key].tobytes() == serial[key].tobytes(), key
        client.wait_for_workers(2, timeout=60)
        assert killed[0] not in client.run(os.getpid).values()
    finally:
        client.close()


def test_ctrl_c_stops_the_cluster_we_started_and_keeps_the_best(tmp_path):
    psutil = pytest.importorskip("psutil")
    out = tmp_path / "tiny.yaml"
    cmd = [sys.executable, "-m", "fuzzy_hover_control.cli.tune", "--scenario", "hover_8m_gust",
           "--duration", "3.0", "--popsize", "1", "--generations", "50", "--seed", "7",
           "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=ROOT)
    try:
        lines = []
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            if "gen   1/" in line:
                break
        else:
            pytest.fail("no generation line:\n" + "".join(lines))
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 2                       # the local cluster's processes
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == tune.EXIT_INTERRUPTED, "".join(lines) + rest
    assert "keeping the best so far" in rest and "fuzzy_pd:" in out.read_text()
    deadline = time.monotonic() + 30
    while any(c.is_running() and c.status() != psutil.STATUS_ZOMBIE for c in children) \
            and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [c.pid for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]


def test_bad_workers_and_an_unreachable_scheduler_are_one_line_and_run_nothing(
        tmp_path, capsys, monkeypatch):
    out = tmp_path / "never.yaml"
    with pytest.raises(SystemExit) as exc:
        tune.main(["--workers", "0", "--out", str(out)])
    assert exc.value.code == 2
    assert "argument --workers: invalid value: '0' (an integer >= 1)" in capsys.readouterr().err
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT_S", 1.0)
    assert tune.main(["--scheduler", "tcp://127.0.0.1:9", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        "[hover_tune] error: cannot reach the Dask scheduler at tcp://127.0.0.1:9"), err
    assert not out.exists()


def test_one_worker_is_the_serial_path_without_dask(tmp_path):
    out = tmp_path / "tiny.yaml"
    code = ("import sys; from fuzzy_hover_control.cli import tune; "
            f"rc = tune.main(['--scenario', 'step_1m', '--duration', '1.0', '--popsize', '1', "
            f"'--generations', '0', '--out', {str(out)!r}, '--workers', '1']); "
            "print(rc, sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert res.stdout.strip().splitlines()[-1] == "0 []", res.stdout + res.stderr


def test_the_default_workers_without_dask_fly_on_one_core_and_say_so(monkeypatch, capsys):
    """A plain stock install has no Dask: the default (every core) becomes one, said in one
    line; asking for workers explicitly still needs Dask."""
    import argparse

    from fuzzy_hover_control.cli import tune
    from fuzzy_hover_control.mission import parallel

    monkeypatch.setattr(parallel, "dask_installed", lambda: False)
    monkeypatch.setattr(parallel, "default_workers", lambda: 2)
    ex = tune.open_executor(argparse.Namespace(workers=None, scheduler=None))
    assert isinstance(ex, parallel.SerialMap)
    assert capsys.readouterr().err == ("[hover_tune] dask and distributed are not installed: flying "
                                       "on one core (pip install dask distributed for --workers N)\n")
    assert isinstance(tune.open_executor(argparse.Namespace(workers=1, scheduler=None)),
                      parallel.SerialMap)
    assert capsys.readouterr().err == ""


def _loads(plan, n, scenarios, weights):
    """The estimated load of each task of a plan (the model plan_tasks balances):
    scenario batches of n vehicles, and the robustness slices with their
    candidates' nominal flights of scenario 0 (k + 1 vehicles per candidate)."""
    from fuzzy_hover_control.mission.tuning.cost import BATCH_OVERHEAD_VEHICLES as A
    g, k = scenarios[0], weights.robust_draws
    out = []
    for units, sl in plan:
        load = sum(scenarios[s].duration_s * (A + n) for s in units)
        if sl is not None:
            load += g.duration_s * (A + (k + 1) * (sl.stop - sl.start))
        out.append(load)
    return out


def test_a_generation_is_cut_into_balanced_tasks_of_whole_batches():
    """60 candidates of the default tuning (a 30 s gusty mission, a 10 s step,
    16 robust draws) on 2 workers: the step batch whole in one task, the gusty
    mission's nominal flights with the robustness batch, its candidates in
    contiguous slices covering all 60 once, the estimated loads within one
    candidate's share of each other."""
    hover = Scenario(name="hover", duration_s=30.0, setpoint_m=8.0, gust=GustSpec())
    step = Scenario(name="step", duration_s=10.0, setpoint_m=1.0, gust=None)
    weights = tuning.CostWeights(robust_draws=16)
    plan = tuning.plan_tasks(60, [hover, step], weights, 2)
    assert len(plan) == 2
    assert sorted(s for units, _ in plan for s in units) == [1]
    slices = sorted((sl.start, sl.stop) for _, sl in plan if sl is not None)
    assert slices[0][0] == 0 and slices[-1][1] == 60
    assert all(a[1] == b[0] for a, b in zip(slices, slices[1:]))
    loads = _loads(plan, 60, [hover, step], weights)
    assert max(loads) - min(loads) <= hover.duration_s * 17   # one candidate's share
    # the estimate of this plan against the serial one: a split robustness batch
    # pays its fixed cost twice (see bench/README.md, "What a 2-way split of a generation allows")
    serial = tuning.plan_tasks(60, [hover, step], weights, 1)
    assert serial == [([1], slice(0, 60))]
    assert 1.5 < _loads(serial, 60, [hover, step], weights)[0] / max(loads) < 1.7
    # without the robustness term every scenario is a batch of its own
    plain = tuning.plan_tasks(60, [hover, step], tuning.CostWeights(), 2)
    assert sorted(units for units, _ in plain) == [[0], [1]] and all(sl is None for _, sl in plain)


def test_more_workers_than_work_gives_no_empty_task():
    sc = Scenario(name="s", duration_s=3.0, setpoint_m=1.0, gust=None)
    plan = tuning.plan_tasks(2, [sc], tuning.CostWeights(robust_draws=0), 4)
    assert plan == [([0], None)]
    plan = tuning.plan_tasks(2, [SHORT], tuning.CostWeights(robust_draws=3), 4)
    assert all(units or sl is not None for units, sl in plan) and len(plan) <= 3


def _square(x):
    return x * x


def test_the_progress_line_counts_finished_tasks(cluster, monkeypatch):
    """Each executor reports (finished tasks, tasks) after every task of a map,
    up to all of them; hover_tune prints that as one line on a terminal, and
    nothing when stderr is not one."""
    import io
    for make in (lambda p: parallel.SerialMap(p),
                 lambda p: parallel.make_executor(scheduler=cluster.scheduler_address, progress=p)):
        seen: list[tuple[int, int]] = []
        with make(lambda done, total: seen.append((done, total))) as ex:
            assert ex.map(_square, [1, 2, 3, 4]) == [1, 4, 9, 16]
        assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)], seen

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    for stream, want in ((Terminal(), "\r[hover_tune]   tasks 1/2\r[hover_tune]   tasks 2/2\n"),
                         (io.StringIO(), "")):
        monkeypatch.setattr(sys, "stderr", stream)
        tune._progress(1, 2)
        tune._progress(2, 2)
        assert stream.getvalue() == want
