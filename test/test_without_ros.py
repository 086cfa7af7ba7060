"""The command-line tools on a Python without rclpy (tools/no_ros blocks it),
and the headless path refusing a params file exactly as the node does."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NO_ROS = ROOT / "tools" / "no_ros"


def _no_ros_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{NO_ROS}{os.pathsep}{env.get('PYTHONPATH', '')}"
    return env


def _run(*cmd: str, cwd: Path = ROOT, env=None, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(list(cmd), cwd=cwd, env=env or _no_ros_env(), capture_output=True,
                          text=True, timeout=timeout)


def test_the_blocker_blocks_rclpy_and_the_interfaces():
    out = _run(sys.executable, "-c", "import rclpy")
    assert out.returncode != 0 and "No module named 'rclpy'" in out.stderr
    out = _run(sys.executable, "-c", "import hover_msgs.msg")
    assert out.returncode != 0 and "ROS blocked" in out.stderr


@pytest.mark.skipif(os.environ.get("HOVER_NO_ROS") != "1",
                    reason="only in the stage without ROS (make test runs it)")
def test_this_stage_has_no_rclpy():
    with pytest.raises(ModuleNotFoundError):
        import rclpy  # noqa: F401


def _ros_free_test_modules() -> set[str]:
    """The test modules conftest.py collects without ROS, by their path from the root."""
    sys.path.insert(0, str(ROOT))
    try:
        from conftest import _NEEDS_ROS, _imports_ros_at_module_level
    finally:
        sys.path.remove(str(ROOT))
    roots = [ROOT / "test", *sorted((ROOT / "src").glob("*/test"))]
    return {str(p.relative_to(ROOT)) for root in roots for p in sorted(root.glob("test_*.py"))
            if p.name not in _NEEDS_ROS and not _imports_ros_at_module_level(p)}


def test_every_ros_free_test_module_imports_without_ros():
    """Collecting the ROS-free suites with rclpy blocked imports each of their
    modules (and what they import) on a Python without ROS; running them there
    a second time would show nothing more, since test_architecture proves from
    the source where rclpy may be imported, at module top or inside."""
    expected = _ros_free_test_modules()
    out = _run(sys.executable, "-m", "pytest", "--collect-only", "-q",
               env={**_no_ros_env(), "HOVER_NO_ROS": "1"}, timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    collected = {line.split("::")[0] for line in out.stdout.splitlines() if "::" in line}
    assert len(expected) > 40
    assert collected == expected, (sorted(expected - collected), sorted(collected - expected))
    assert "error" not in out.stdout.splitlines()[-1].lower(), out.stdout[-2000:]


def test_hover_bringup_headless_without_ros(tmp_path):
    out = _run("hover_bringup", "--headless", "--scenario", "step_1m", "--duration", "2",
               "--out", str(tmp_path))
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert (tmp_path / "altitude-fuzzy_pd.csv").is_file()


def test_hover_tune_without_ros(tmp_path):
    preset = tmp_path / "tiny.yaml"
    out = _run("hover_tune", "--scenario", "step_1m", "--duration", "2", "--generations", "1",
               "--popsize", "1", "--out", str(preset), "--workers", "1")
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "fuzzy_pd:" in preset.read_text()


def test_hover_results_without_ros():
    out = _run("hover_results", "--help")
    assert out.returncode == 0 and "usage: hover_results" in out.stdout, out.stderr


BAD_PARAMS = {
    "misspelt": "    fuzzy_pd:\n      defuz: height\n",
    "wrong_type": "    fuzzy_pd:\n      error_range_m: wide\n",
    "out_of_range": "    pid:\n      kp_rad_s_per_m: -1.0\n",
}
EXPECTED = {
    "misspelt": "[controller_node] configuration error: unknown parameter 'fuzzy_pd.defuz' "
                "(did you mean 'fuzzy_pd.defuzz'?) for node 'controller_node'",
    "wrong_type": "[controller_node] configuration error: parameter 'fuzzy_pd.error_range_m': "
                  "expected a number [m], got 'wide'",
    "out_of_range": "[controller_node] configuration error: parameter 'pid.kp_rad_s_per_m' = -1.0 "
                    "is outside its range [0, 100000] rad/s/m",
}


def _bad_file(tmp_path: Path, kind: str) -> Path:
    path = tmp_path / f"{kind}.yaml"
    path.write_text("/**/controller_node:\n  ros__parameters:\n" + BAD_PARAMS[kind])
    return path


@pytest.mark.parametrize("kind", sorted(BAD_PARAMS))
def test_headless_refuses_controller_params_with_the_nodes_line(tmp_path, kind):
    out = _run("hover_bringup", "--headless", "--duration", "1", "--out", str(tmp_path / "run"),
               "--controller-params", str(_bad_file(tmp_path, kind)))
    assert out.returncode == 2
    assert out.stderr.strip().splitlines()[-1] == EXPECTED[kind]
    assert not (tmp_path / "run").exists()   # nothing flown


@pytest.mark.skipif(os.environ.get("HOVER_NO_ROS") == "1", reason="starts controller_node")
@pytest.mark.parametrize("kind", sorted(BAD_PARAMS))
def test_the_node_refuses_the_same_file_with_the_same_line(tmp_path, kind):
    from quad_sim.ros.domains import domain_env, reserve_domain
    domain, lock = reserve_domain()
    try:
        out = _run("controller_node", "--ros-args", "--params-file",
                   str(ROOT / "config" / "hover.yaml"), "--params-file", str(_bad_file(tmp_path, kind)),
                   env=domain_env(domain), timeout=60)
    finally:
        lock.close()
    assert out.returncode == 2
    assert out.stderr.strip().splitlines()[-1] == EXPECTED[kind]
