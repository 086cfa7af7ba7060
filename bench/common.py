"""Shared helpers of the benchmarks: machine facts, ROS domains, processes, /proc.

Nothing here is imported by the workspace; the benchmarks import it with
``bench/`` on ``sys.path`` (run_all.py and soak.py put it there).
"""

from __future__ import annotations

import os
import platform
import re
import shutil
import signal
import subprocess
import sys
import time
import timeit
from pathlib import Path
from typing import Optional

from quad_sim.ros.domains import domain_env, reserve_domain

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"
CONFIG = ROOT / "config"
HOVER_YAML = CONFIG / "hover.yaml"
PEERS = BENCH / ".peers"
CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


def add_peers_to_path() -> None:
    """Peers (pyfuzzylite, rotorpy, py-spy) live in bench/.peers, seen only by benchmark processes.

    Appended, not prepended: the workspace's numpy/scipy stay the ones in use.
    """
    p = str(PEERS)
    if PEERS.is_dir() and p not in sys.path:
        sys.path.append(p)


def peers_env(env: Optional[dict] = None) -> dict:
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = os.pathsep.join(x for x in (env.get("PYTHONPATH", ""), str(PEERS)) if x)
    return env


def machine() -> dict:
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"nproc": os.cpu_count(), "cpu_model": model, "python": platform.python_version(),
            "platform": platform.platform(), "load_avg_at_start": os.getloadavg(),
            "python_loop_ms": python_loop_ms()}


def python_loop_ms() -> float:
    """The host's speed for one Python thread now: ``sum(range(10**6))``, best of 5 [ms].

    A shared VM's speed can move from day to day: the numbers of runs on different
    days compare only beside this one."""
    return 1e3 * min(timeit.repeat("sum(range(10**6))", number=1, repeat=5))


# ------------------------------------------------------------------ domains
class Domain:
    """A ROS_DOMAIN_ID held while in use (quad_sim.ros.domains, the tests' scheme too)."""

    def __init__(self) -> None:
        self.id, self._sock = reserve_domain()

    def env(self) -> dict:
        return domain_env(self.id)

    def close(self) -> None:
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# ---------------------------------------------------------------- processes
class Proc:
    """A child process (own session), output to a log file."""

    def __init__(self, name: str, cmd: list[str], env: dict, log: Path) -> None:
        self.name, self.cmd, self.log_path = name, cmd, log
        self._log = open(log, "wb")
        self.t_start = time.monotonic()
        self.proc = subprocess.Popen(cmd, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True, cwd=str(ROOT))

    @property
    def pid(self) -> int:
        return self.proc.pid

    def alive(self) -> bool:
        return self.proc.poll() is None

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")

    def wait(self, timeout_s: float) -> Optional[int]:
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, timeout_s: float = 5.0) -> Optional[int]:
        if self.alive():
            os.killpg(self.proc.pid, signal.SIGINT)
            if self.wait(timeout_s) is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.wait(timeout_s)
        self._log.close()
        return self.proc.returncode


def node_cmd(exe: str, *param_files: Path, ns: str = "") -> list[str]:
    path = shutil.which(exe)
    if path is None:
        raise SystemExit(f"{exe} is not on PATH: run via `bash tools/with_env.sh python bench/...`")
    cmd = [path, "--ros-args"]
    for f in param_files:
        cmd += ["--params-file", str(f)]
    if ns:
        cmd += ["-r", f"__ns:=/{ns}"]
    return cmd


def write_overrides(path: Path, sim: dict, extra: Optional[dict] = None) -> Path:
    import yaml
    data = {"/**/sim_node": {"ros__parameters": sim}}
    data.update(extra or {})
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# ---------------------------------------------------------------------- /proc
def cpu_seconds(pid: int) -> Optional[float]:
    """utime + stime of a process [s], or None if it is gone."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = raw[raw.rindex(")") + 2:].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def rss_mb(pid: int) -> Optional[float]:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def machine_busy() -> tuple[int, int]:
    """(busy, total) jiffies of all CPUs from /proc/stat."""
    v = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return sum(v) - idle, sum(v)


def descendants(pid: int) -> list[int]:
    """All live descendants of ``pid`` (from /proc/*/stat ppid)."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                raw = (d / "stat").read_text()
                parent[int(d.name)] = int(raw[raw.rindex(")") + 2:].split()[1])
            except (OSError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


# ------------------------------------------------------------- sim timing log
_TIMING = re.compile(
    r"\[(?P<wall>\d+\.\d+)\] \[(?P<logger>[^\]]+)\]: (?P<stopped>stopped at .*?; )?timing: "
    r"(?P<count>\d+) steps, rate (?P<rate>[\d.naninf]+) Hz, period p50 (?P<p50>[\d.]+) ms, "
    r"p99 (?P<p99>[\d.]+) ms, max (?P<max>[\d.]+) ms, missed (?P<missed>\d+)")


def parse_timing(text: str) -> list[dict]:
    """Every ``timing:`` line of a sim log: wall (ROS log time), logger, window stats, at_exit."""
    out = []
    for m in _TIMING.finditer(text):
        out.append({"wall": float(m["wall"]), "logger": m["logger"], "at_exit": bool(m["stopped"]),
                    "count": int(m["count"]), "rate_hz": float(m["rate"]), "p50_ms": float(m["p50"]),
                    "p99_ms": float(m["p99"]), "max_ms": float(m["max"]), "missed": int(m["missed"])})
    return out


def summarize_windows(lines: list[dict], period_s: float, baseline_missed: int = 0) -> dict:
    """Combine periodic timing windows: step-weighted rate, worst p99/max, missed in them.

    ``missed`` of the log is cumulative; ``baseline_missed`` is its value at
    the start of the first window (from the line before it).
    """
    lines = [w for w in lines if not w["at_exit"]]
    if not lines:
        return {"windows": 0}
    rates = [w["rate_hz"] for w in lines]
    return {"windows": len(lines), "rate_hz": sum(rates) / len(rates),
            "worst_rate_hz": max(rates, key=lambda r: abs(r - 500.0)),
            "p50_ms": pct([w["p50_ms"] for w in lines], 0.5),
            "p99_ms_worst": max(w["p99_ms"] for w in lines),
            "p99_ms_median": pct([w["p99_ms"] for w in lines], 0.5),
            "max_ms": max(w["max_ms"] for w in lines),
            "missed": lines[-1]["missed"] - baseline_missed,
            "steps": int(round(sum(rates) * period_s))}


def pct(values, q: float) -> float:
    v = sorted(values)
    if not v:
        return float("nan")
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


def log(msg: str) -> None:
    print(f"[bench] {msg}", flush=True)
