"""tools/bootstrap.py: what it says when something is missing, and what its check judges.

The whole stock path (a fresh clone, make build, tests, a flight) runs in
test/test_stock_jazzy.py against an emulated install; these are the cheap
checks of the pieces, with the environment faked.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def b():
    spec = importlib.util.spec_from_file_location("bootstrap_under_test", ROOT / "tools" / "bootstrap.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


ROS_BASICS = ("rclpy", "ament_cmake", "rosidl_default_generators", "tf2_msgs")


def _fake_stock_prefix(root: Path, python: str, packages=ROS_BASICS):
    index = root / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    for pkg in packages:
        (index / pkg).write_text("")
    (root / "lib" / python / "site-packages").mkdir(parents=True)
    return root


def _this_python() -> str:
    return f"python3.{sys.version_info[1]}"


def test_a_complete_stock_install_has_no_missing_prerequisite(b, monkeypatch, tmp_path):
    prefix = _fake_stock_prefix(tmp_path / "jazzy", _this_python())
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    monkeypatch.setattr(b, "colcon_command", lambda stock: ["colcon"])
    monkeypatch.setattr(b.shutil, "which", lambda name: f"/usr/bin/{name}")
    assert b.stock_mode() is True
    assert b.missing_prerequisites(stock=True) == []


def test_each_missing_prerequisite_is_one_line_naming_its_apt_package(b, monkeypatch, tmp_path):
    prefix = _fake_stock_prefix(tmp_path / "jazzy", "python3.99", packages=("rclpy",))
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    monkeypatch.setattr(b, "colcon_command", lambda stock: None)
    monkeypatch.setattr(b.shutil, "which", lambda name: None if name == "cmake" else f"/usr/bin/{name}")
    missing = b.missing_prerequisites(stock=True)
    assert all("\n" not in m for m in missing)
    text = "\n".join(missing)
    assert "colcon: sudo apt install python3-colcon-common-extensions" in text
    assert "cmake: sudo apt install cmake" in text
    assert "sudo apt install ros-jazzy-ament-cmake" in text
    assert "sudo apt install ros-jazzy-rosidl-default-generators" in text
    assert "sudo apt install ros-jazzy-tf2-msgs" in text  # the workspace builds it on the wheels only
    assert not any(m.startswith("rclpy") for m in missing)  # the fake prefix has it
    assert f"is for python3.99, not {_this_python()}" in text and "PYTHON=python3.99" in text
    assert len(missing) == 6


def test_vendored_interfaces_are_built_on_the_wheels_only(b):
    """tf2_msgs (vendor/, upstream's files) joins the build where the wheels lack it; on a
    stock install the install's own is used, never overlaid. A plain `colcon build` from the
    root skips vendor/ (COLCON_IGNORE)."""
    assert b.vendored_packages(stock=False) == [ROOT / "vendor" / "tf2_msgs"]
    assert b.vendored_packages(stock=True) == []
    assert (ROOT / "vendor" / "COLCON_IGNORE").is_file()
    assert (ROOT / "vendor" / "tf2_msgs" / "package.xml").is_file()


def test_the_wheel_set_up_needs_no_ros_nor_colcon(b, monkeypatch):
    monkeypatch.delenv("ROS_DISTRO", raising=False)
    monkeypatch.setattr(b.shutil, "which", lambda name: None if name in ("cmake", "colcon") else "/x")
    assert b.missing_prerequisites(stock=False) == []
    monkeypatch.setattr(b.shutil, "which", lambda name: None if name in ("cc", "gcc") else "/x")
    assert b.missing_prerequisites(stock=False) == [
        "a C and C++ compiler (cc, c++): sudo apt install build-essential"]


def test_a_missing_prerequisite_stops_make_before_anything_changes(b, monkeypatch, tmp_path, capsys):
    venv = tmp_path / ".venv"
    monkeypatch.setattr(b, "VENV", venv)
    monkeypatch.setattr(b, "STAMP", venv / ".hover-env-stamp")
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(_fake_stock_prefix(tmp_path / "jazzy", _this_python())))
    monkeypatch.setattr(b, "colcon_command", lambda stock: None)
    assert b.main([]) == 1
    err = capsys.readouterr().err.splitlines()
    assert "[bootstrap] error: missing colcon: sudo apt install python3-colcon-common-extensions" in err
    assert not any("delete .venv" in line for line in err)
    assert not venv.exists()


def test_stock_colcon_is_the_systems_run_by_the_venvs_python(b, monkeypatch, tmp_path):
    """The venv sees the system site-packages, so its interpreter runs the system's colcon."""
    monkeypatch.setattr(b, "VENV", tmp_path / ".venv")
    cmd = b.colcon_command(stock=True)
    try:
        import colcon_core  # noqa: F401  (the wheel set-up has it in .venv)
    except ImportError:
        pytest.skip("no colcon importable here")
    assert cmd == [str(tmp_path / ".venv" / "bin" / "python"), "-c", b.COLCON_MAIN]
    assert b.colcon_command(stock=False) == [str(tmp_path / ".venv" / "bin" / "colcon")]


def _dist(site: Path, name: str, version: str, requires: tuple[str, ...] = ()) -> None:
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    lines = ["Metadata-Version: 2.1", f"Name: {name}", f"Version: {version}",
             *(f"Requires-Dist: {r}" for r in requires)]
    (info / "METADATA").write_text("\n".join(lines) + "\n")


def test_the_check_ignores_a_system_package_with_a_debian_version(b, monkeypatch, tmp_path):
    """pip check fails on Ubuntu's distro-info 1.7build1; the bootstrap's check does not judge it."""
    env_site = tmp_path / "venv" / "lib" / "site-packages"
    system_site = tmp_path / "usr" / "lib" / "python3" / "dist-packages"
    _dist(env_site, "hover-pin", "1.0", requires=("hover-dep>=2", "distro-info"))
    _dist(env_site, "hover-dep", "2.1")
    _dist(system_site, "distro-info", "1.7build1")
    _dist(system_site, "system-only", "1.0", requires=("not-installed-anywhere",))
    monkeypatch.setattr(sys, "path", [str(env_site), str(system_site), *sys.path])
    monkeypatch.setattr(sys, "prefix", str(tmp_path / "venv"))
    reqs = tmp_path / "reqs.txt"
    reqs.write_text("hover-pin==1.0\nhover-dep==2.1\n")
    assert b.installed_problems(reqs) == []


def test_the_check_names_a_wrong_pin_and_an_unmet_requirement(b, monkeypatch, tmp_path):
    env_site = tmp_path / "venv" / "lib" / "site-packages"
    system_site = tmp_path / "usr" / "dist-packages"
    _dist(env_site, "hover-pin", "1.0", requires=("hover-dep>=3", "hover-missing", "distro-info>=2"))
    _dist(env_site, "hover-dep", "2.1")
    _dist(system_site, "distro-info", "1.7build1")
    monkeypatch.setattr(sys, "path", [str(env_site), str(system_site), *sys.path])
    monkeypatch.setattr(sys, "prefix", str(tmp_path / "venv"))
    reqs = tmp_path / "reqs.txt"
    reqs.write_text("hover-pin==1.1\nhover-dep==2.1\nhover-absent==1\n")
    problems = b.installed_problems(reqs)
    assert problems[0].startswith("hover-pin 1.0 is what ") and problems[0].endswith("pins 1.1")
    assert problems[1] == f"hover-absent 1 is not installed in {tmp_path / 'venv'}"
    assert "hover-pin 1.0 requires hover-dep>=3, but hover-dep 2.1 is installed" in problems
    assert ("hover-pin 1.0 requires hover-missing, which is not installed: add a pin of "
            "hover-missing to requirements.txt") in problems
    assert "hover-pin 1.0 requires distro-info>=2, but distro-info 1.7build1 is installed" in problems
    assert len(problems) == 5


def test_the_workspace_venv_passes_the_check():
    """What make build ran: the pins it installed, judged by the venv's own interpreter."""
    reqs = ROOT / ".venv" / "requirements.effective.txt"
    if not reqs.is_file():
        pytest.skip("no .venv here: run through make test")
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "bootstrap.py"), "--verify", str(reqs)],
                         capture_output=True, text=True)
    assert (out.returncode, out.stderr) == (0, "")


def test_a_venv_that_is_a_link_is_replaced_not_followed(b, monkeypatch, tmp_path):
    """A .venv link (e.g. committed by mistake) is unlinked; what it points to stays intact."""
    other = tmp_path / "other-checkout" / ".venv"
    (other / "bin").mkdir(parents=True)
    (other / "bin" / "python").write_text("")
    venv = tmp_path / "clone" / ".venv"
    venv.parent.mkdir()
    venv.symlink_to(other)
    monkeypatch.setattr(b, "VENV", venv)
    monkeypatch.setattr(b, "STAMP", venv / ".hover-env-stamp")
    monkeypatch.setattr(b, "missing_prerequisites", lambda stock: [])
    monkeypatch.setattr(b, "run", lambda cmd, helps, **kw: pytest.fail("stop after the link"))
    with pytest.raises(pytest.fail.Exception):
        b.ensure_env()
    assert not venv.is_symlink() and (other / "bin" / "python").is_file()
