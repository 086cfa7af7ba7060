"""The built workspace: what `ros2 run` and `ros2 interface` would find."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXECUTABLES = {
    "quad_sim": ["sim_node", "disturbance_node"],
    "fuzzy_hover_control": ["controller_node", "hover_bringup", "hover_results", "hover_record",
                            "hover_tune"],
}


@pytest.mark.parametrize("package,exe", [(p, e) for p, exes in EXECUTABLES.items() for e in exes])
def test_executables_land_where_ros2_run_looks(package, exe):
    path = ROOT / "install" / package / "lib" / package / exe
    assert path.is_file() and os.access(path, os.X_OK), path


def test_every_package_is_in_the_ament_index():
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    for package in ("hover_msgs", "quad_sim", "fuzzy_hover_control"):
        assert Path(get_package_prefix(package)) == ROOT / "install" / package
        assert (Path(get_package_share_directory(package)) / "package.xml").is_file()
    share = Path(get_package_share_directory("fuzzy_hover_control"))
    assert (share / "config" / "hover.yaml").is_file()
    assert (share / "config" / "scenarios" / "hover_8m_gust.yaml").is_file()
    assert (share / "config" / "hover.rviz").is_file()  # hover_bringup --rviz from any folder
    # the default vehicle's URDF, for tools that read a file (quad_sim.urdf writes it)
    assert (Path(get_package_share_directory("quad_sim")) / "urdf" / "quad.urdf").is_file()


@pytest.mark.ros
def test_interfaces_are_generated_with_their_definitions():
    from ament_index_python.packages import get_package_share_directory

    share = Path(get_package_share_directory("hover_msgs"))
    for name in ("msg/Altitude.msg", "msg/MotorSpeeds.msg", "msg/ControllerState.msg",
                 "srv/TriggerGust.srv"):
        assert (share / name).is_file(), name
    from hover_msgs.msg import MotorSpeeds
    assert MotorSpeeds.get_fields_and_field_types()["rotor_speeds_rad_s"] == "double[4]"


def _bootstrap():
    import importlib.util
    spec = importlib.util.spec_from_file_location("bootstrap", ROOT / "tools" / "bootstrap.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_env_sh_is_not_mistaken_for_a_stock_install(monkeypatch):
    """`source env.sh` sets ROS_DISTRO=jazzy for the wheels: make must keep .venv."""
    b = _bootstrap()
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{ROOT / 'install' / 'quad_sim'}:{ROOT / '.venv'}")
    assert b.stock_mode() is False
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{ROOT / 'install' / 'quad_sim'}:/opt/ros/jazzy")
    assert b.stock_mode() is True
    monkeypatch.delenv("ROS_DISTRO")
    assert b.stock_mode() is False


def test_requirement_markers_follow_the_interpreter():
    b = _bootstrap()
    wanted = b.wanted_requirements(stock=False)
    numpy = [r for r in wanted if r.startswith("numpy==")]
    assert len(numpy) == 1  # exactly one pin applies to this Python
    assert all(";" not in r for r in wanted)
    stock = b.wanted_requirements(stock=True)
    assert not any(r.startswith(("ros-", "colcon-", "cmake==")) for r in stock)
    assert any(r.startswith("scipy==") for r in stock)
