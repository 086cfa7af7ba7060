"""Every preset flies over DDS as it does headless, and rcl reads it as we do.

The presets are the controller params files of ``config/`` and the ones
``hover_tune`` writes, one generated per controller kind it tunes (its own
writers, from points of its own search spaces). Two checks:

* rcl (a node's parameter overrides, read in-process from ``--params-file``)
  and the suite's reader (``mission.params_file``) get the same value of the
  same type for every parameter of every node section, an empty list ``[]``
  included (rcl: a parameter without a value; ours: ``quad_sim.spec.UNSET``),
  and both build the same validated parameters.
* ``hover_bringup --lockstep`` with the preset (three nodes over DDS) gives
  the headless trace sample for sample.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzy_hover_control.flight.controllers import FuzzyPDParams
from fuzzy_hover_control.flight.supervisor import position_params
from fuzzy_hover_control.mission import params_file
from fuzzy_hover_control.mission.registry import NODES
from fuzzy_hover_control.mission.tuning import position_space, space
from quad_sim import spec

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
SCENARIOS = CONFIG / "scenarios"
PRESETS = sorted(p.name for p in CONFIG.glob("*_tuned.yaml"))
KINDS = ("fuzzy_pd", "fuzzy_position", "cascade_pid")   # what hover_tune --controller tunes


def _point(bounds, rng: np.random.Generator) -> np.ndarray:
    return np.array([rng.uniform(lo, hi) for lo, hi in bounds])


def generated_preset(kind: str, seed: int) -> str:
    """The params file hover_tune writes for ``kind`` at a point of its search
    space drawn with ``seed`` (seed 0: the defaults of the kind, with every
    breakpoint list left empty)."""
    rng = np.random.default_rng(seed)
    if kind == "fuzzy_pd":
        base = dataclasses.replace(FuzzyPDParams(), observer_bandwidth_rad_s=10.0,
                                   disturbance_feedforward=True, authority_scheduling=True)
        params = base if seed == 0 else space.params_from_vector(_point(space.BOUNDS, rng), base)
        return params_file.preset_text(params, [f"generated, seed {seed}"])
    sp = position_space.space_of(kind)
    values = (position_space.preset_values(
        position_space.FUZZY_BASE if kind == "fuzzy_position"
        else position_space.pid_params(sp.x0)) if seed == 0
        else sp.params(_point(sp.bounds, rng)))
    return position_space.preset_text(kind, values, [f"generated, seed {seed}"])


def _preset_path(which: str, tmp_path: Path) -> Path:
    if which in PRESETS:
        return CONFIG / which
    kind, seed = which.rsplit("-", 1)
    path = tmp_path / f"{kind}_generated_{seed}.yaml"
    path.write_text(generated_preset(kind, int(seed)))
    return path


GENERATED = [f"{kind}-{seed}" for kind in KINDS for seed in (0, 1, 2)]


def test_every_kind_hover_tune_tunes_is_generated_and_the_generated_differ():
    """The generated presets are the tuner's: one writer per kind, distinct points."""
    assert set(KINDS) == {"fuzzy_pd", *position_space.SPACES}   # the tuner's search spaces
    for kind in KINDS:
        texts = {generated_preset(kind, seed) for seed in (0, 1, 2)}
        assert len(texts) == 3, kind
    assert "[]" in generated_preset("fuzzy_position", 1)    # yaw is never tuned: its lists stay []


def _same(a, b) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return type(a) is type(b) and a == b


def _rcl_overrides(path: Path, node_name: str, domain_id: int) -> dict:
    """What rcl's params parser gives node ``node_name`` from ``path``: name ->
    value, None for a parameter set without a value."""
    import rclpy
    from rclpy.node import Node

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id, args=["--ros-args", "--params-file", str(path)])
    try:
        node = Node(node_name, context=context)
        out = {name: p.value for name, p in node._parameter_overrides.items()}
        node.destroy_node()
    finally:
        context.try_shutdown()
    return out


@pytest.mark.ros
@pytest.mark.parametrize("which", ["hover.yaml", *PRESETS, *GENERATED])
def test_rcl_and_our_reader_read_every_preset_value_for_value(ros, tmp_path, which):
    path = CONFIG / which if which == "hover.yaml" else _preset_path(which, tmp_path)
    seen_unset = False
    for node_name, node_spec in NODES.items():
        rcl = _rcl_overrides(path, node_name, ros.domain_id)
        ours = params_file.node_values([path], node_name)
        assert set(rcl) == set(ours), node_name
        for name, value in ours.items():
            if value is spec.UNSET:
                assert rcl[name] is None, (node_name, name, rcl[name])
                seen_unset = True
            else:
                assert _same(rcl[name], value), (node_name, name, rcl[name], value)
        # the same values build the same parameters, as the node and the bringup check them
        as_node = node_spec.build({k: spec.UNSET if v is None else v for k, v in rcl.items()})
        assert as_node == params_file.node_config([path], node_name), node_name
    if which in ("fuzzy_pd-0", "fuzzy_position-0", "fuzzy_position-1",
                 "fuzzy_position_tuned.yaml"):
        assert seen_unset, "no empty list in a preset that has them"


def test_a_generated_preset_reads_back_as_the_tuned_parameters(tmp_path):
    """What the writer wrote is what the controller gets (the writers keep 6
    significant digits of the search's numbers, as the tuner flies them)."""
    for kind in KINDS:
        path = tmp_path / f"{kind}.yaml"
        path.write_text(generated_preset(kind, 1))
        group = params_file.node_config([path], "controller_node")
        if kind == "fuzzy_pd":
            rng = np.random.default_rng(1)
            want = space.params_from_vector(_point(space.BOUNDS, rng), dataclasses.replace(
                FuzzyPDParams(), observer_bandwidth_rad_s=10.0, disturbance_feedforward=True,
                authority_scheduling=True))
            assert group["fuzzy_pd"] == want
        else:
            sp = position_space.space_of(kind)
            rng = np.random.default_rng(1)
            want = sp.params(_point(sp.bounds, rng))
            got = position_space.preset_values(position_params(group, kind))
            _assert_close(got, want, kind)


def _assert_close(got, want, where: str) -> None:
    if isinstance(want, dict):
        assert set(got) == set(want), where
        for k in want:
            _assert_close(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, (tuple, list)):
        assert len(got) == len(want), where
        for i, (a, b) in enumerate(zip(got, want)):
            _assert_close(a, b, f"{where}[{i}]")
    elif isinstance(want, float):
        assert got == pytest.approx(want, rel=1e-5, abs=1e-12), where
    else:
        assert got == want, where


# ----------------------------------------------------------------- over DDS
def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _mode_of(path: Path) -> tuple[str, str]:
    """(mode, controller kind) a preset selects for controller_node."""
    section = params_file.node_values([path], "controller_node")
    if section.get("hold") == "position":
        return "position", section["position_controller"]
    return "altitude", section.get("controller", "fuzzy_pd")


def _early_wind_scenario(tmp_path: Path) -> Path:
    """position_hold_wind with its gust at 0.5 s and its turbulence from 1 s."""
    data = yaml.safe_load((SCENARIOS / "position_hold_wind.yaml").read_text())
    m = data["mission"]
    m["gust"]["start_s"], m["gust"]["duration_s"] = 0.5, 1.0
    m["turbulence"]["start_s"] = 1.0
    path = tmp_path / "position_hold_wind_early.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize("which", [*PRESETS, *(f"{kind}-1" for kind in KINDS)])
def test_every_preset_over_dds_in_lockstep_equals_headless(ros, tmp_path, which):
    """Each preset of config/ and one generated per kind: the three nodes in
    lockstep fly the headless run sample for sample (a 2 s flight: the altitude
    presets on step_1m, the position ones through a horizontal gust and the
    turbulence)."""
    path = _preset_path(which, tmp_path)
    mode, kind = _mode_of(path)
    scenario = "step_1m" if mode == "altitude" else str(_early_wind_scenario(tmp_path))
    duration = 2.0
    common = ["--scenario", scenario, "--controller", kind, "--duration", str(duration),
              "--quiet", "--controller-params", str(path)]
    ros_dir, hl_dir = tmp_path / "lockstep", tmp_path / "headless"
    out = subprocess.run(["hover_bringup", *common, "--lockstep", "--out", str(ros_dir)],
                         env=ros.env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert f"controller_node also reads {path}" in out.stdout
    hl = subprocess.run(["hover_bringup", *common, "--headless", "--out", str(hl_dir)],
                        env=ros.env, capture_output=True, text=True, timeout=120)
    assert hl.returncode == 0, hl.stdout + hl.stderr
    name = f"{mode}-{kind}.csv"
    a, b = _csv(ros_dir / name), _csv(hl_dir / name)
    steps = int(round(duration / 0.002)) + 1
    assert len(a["t_s"]) == len(b["t_s"]) == steps
    exact = (("t_s", "altitude_m", "command_rad_s") if mode == "altitude" else
             ("t_s", "x_m", "y_m", "z_m", "w1_rad_s", "w2_rad_s", "w3_rad_s", "w4_rad_s"))
    for column in exact:
        np.testing.assert_array_equal(a[column], b[column], err_msg=column)
    if mode == "position":
        for column in ("roll_rad", "pitch_rad", "yaw_rad"):   # from the quaternion over DDS
            np.testing.assert_allclose(a[column], b[column], atol=2e-6, err_msg=column)
    if which == "fuzzy_pd_tuned.yaml":   # the tuned step: settled by 1.2 s
        settled = np.abs(b["altitude_m"][b["t_s"] >= 1.2] - 1.0) <= 0.02
        assert settled.all()
