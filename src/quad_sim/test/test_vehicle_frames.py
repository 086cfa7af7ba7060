"""The vehicle's frames, the /tf decimation and the URDF, without ROS (plain pytest)."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from quad_sim.urdf import main as urdf_main
from quad_sim.urdf import vehicle_urdf
from quad_sim.vehicle import QuadParams, rotor_mixing
from quad_sim.vehicle_frames import (BODY_FRAME, RateDecimator, frame_prefix, rotor_frame_name,
                                     rotor_frames, rotor_radius_m)

P = QuadParams()
INSTALLED_URDF = Path(__file__).resolve().parent.parent / "urdf" / "quad.urdf"
DT_NS = 2_000_000  # 500 Hz


@pytest.mark.parametrize("namespace,prefix", [("/", ""), ("", ""), ("/quad1", "quad1/"),
                                              ("/fleet/quad2", "fleet/quad2/"), ("quad3/", "quad3/")])
def test_frame_prefix_carries_the_namespace(namespace, prefix):
    assert frame_prefix(namespace) == prefix
    assert frame_prefix(namespace) + BODY_FRAME == (f"{prefix}base_link")


def test_rotor_frames_are_corkes_plus_layout_at_the_arm_length():
    frames = rotor_frames(P)
    d = P.arm_length_m
    assert [f.name for f in frames] == ["rotor_1", "rotor_2", "rotor_3", "rotor_4"]
    assert [f.position_flu_m for f in frames] == [(d, 0.0, 0.0), (0.0, -d, 0.0), (-d, 0.0, 0.0),
                                                  (0.0, d, 0.0)]  # front, right, back, left
    assert [f.spin for f in frames] == [1, -1, 1, -1]  # 1 and 3 counter-clockwise seen from above


def test_rotor_frames_follow_the_mixing_for_another_vehicle():
    """Positions and spins are the mixing matrix's: tau = r x (0, 0, T) for each rotor,
    and the drag torque opposes the spin."""
    p = dataclasses.replace(P, arm_length_m=0.4, torque_coeff_n_m_s2=2e-7)
    mix = rotor_mixing(p)
    for i, f in enumerate(rotor_frames(p)):
        x, y, z = f.position_flu_m
        assert z == 0.0 and math.hypot(x, y) == pytest.approx(0.4, abs=1e-15)
        b = mix[0][i]
        assert mix[1][i] == pytest.approx(y * b) and mix[2][i] == pytest.approx(-x * b)
        assert math.copysign(1, mix[3][i]) == -f.spin


def test_rotor_radius_is_the_drag_models_disc():
    assert 4 * math.pi * rotor_radius_m(P) ** 2 == pytest.approx(P.drag_area_z_m2)
    assert rotor_radius_m(dataclasses.replace(P, drag_area_z_m2=0.0)) == 0.5 * P.arm_length_m


def test_rotor_frame_names_are_checked():
    assert rotor_frame_name(4) == "rotor_4"
    with pytest.raises(ValueError, match="rotor index 5"):
        rotor_frame_name(5)


def _count(decimator: RateDecimator, steps: int, dt_ns: int = DT_NS) -> list[int]:
    return [k for k in range(steps + 1) if decimator.due(k * dt_ns)]


@pytest.mark.parametrize("out_hz", [100.0, 500.0, 50.0, 300.0, 1.0, 499.0])
def test_decimator_gives_exactly_the_rate_over_sim_time(out_hz):
    due = _count(RateDecimator(500.0, out_hz), 5000)  # 10 s of sim time
    assert due[0] == 0  # the first sample goes out
    assert len(due) == round(10 * out_hz) + 1
    gaps = {b - a for a, b in zip(due, due[1:])}
    assert max(gaps) - min(gaps) <= 1  # spread evenly


def test_decimator_every_fifth_step_at_100_hz_a_resent_sample_again():
    d = RateDecimator(500.0, 100.0)
    out = [k for k in range(21) if d.due(k * DT_NS)]
    assert out == [0, 5, 10, 15, 20]
    assert d.due(0) and d.due(0) and not d.due(DT_NS)  # by the stamp alone: a resend goes out too


def test_decimator_tolerates_a_stamp_off_by_a_nanosecond():
    d = RateDecimator(500.0, 100.0)
    assert [k for k in range(11) if d.due(k * DT_NS + (-1 if k % 2 else 1))] == [0, 5, 10]


def test_decimator_off_and_out_of_range():
    assert _count(RateDecimator(500.0, 0.0), 100) == []
    with pytest.raises(ValueError, match=r"out_rate_hz = 600.0 must be in \[0, rate_hz = 500\] Hz"):
        RateDecimator(500.0, 600.0)
    with pytest.raises(ValueError, match="rate_hz"):
        RateDecimator(0.0, 0.0)


def _rotor_joints(root: ET.Element) -> list[tuple[str, str, tuple[float, ...]]]:
    return [(j.find("parent").get("link"), j.find("child").get("link"),
             tuple(float(v) for v in j.find("origin").get("xyz").split()))
            for j in root.findall("joint")]


def test_urdf_parses_with_four_rotor_links_at_the_arm_length_in_order():
    root = ET.fromstring(vehicle_urdf(P))
    assert root.tag == "robot"
    links = [link.get("name") for link in root.findall("link")]
    assert links == ["base_link", "rotor_1", "rotor_2", "rotor_3", "rotor_4"]
    joints = _rotor_joints(root)
    d = P.arm_length_m
    assert joints == [("base_link", "rotor_1", (d, 0.0, 0.0)), ("base_link", "rotor_2", (0.0, -d, 0.0)),
                      ("base_link", "rotor_3", (-d, 0.0, 0.0)), ("base_link", "rotor_4", (0.0, d, 0.0))]
    assert {j.get("type") for j in root.findall("joint")} == {"fixed"}
    inertia = root.find("link/inertial/inertia")
    assert float(root.find("link/inertial/mass").get("value")) == P.mass_kg
    assert [float(inertia.get(k)) for k in ("ixx", "iyy", "izz")] == [P.ixx_kg_m2, P.iyy_kg_m2, P.izz_kg_m2]


def test_urdf_rotor_colours_are_their_spins():
    root = ET.fromstring(vehicle_urdf(P))
    colours = {m.get("name"): m.find("color").get("rgba") for m in root.findall("material")}
    assert colours["rotor_ccw"] != colours["rotor_cw"]
    rotors = root.findall("link")[1:]
    materials = [r.find("visual/material").get("name") for r in rotors]
    assert materials == ["rotor_ccw", "rotor_cw", "rotor_ccw", "rotor_cw"]
    radii = {float(r.find("visual/geometry/cylinder").get("radius")) for r in rotors}
    assert radii == {rotor_radius_m(P)}


def test_urdf_of_a_fleet_vehicle_carries_its_prefix_and_its_arm_length():
    p = dataclasses.replace(P, arm_length_m=0.25)
    root = ET.fromstring(vehicle_urdf(p, frame_prefix="quad2/"))
    assert [link.get("name") for link in root.findall("link")] == [
        "quad2/base_link", "quad2/rotor_1", "quad2/rotor_2", "quad2/rotor_3", "quad2/rotor_4"]
    assert [math.hypot(*xyz[:2]) for _, _, xyz in _rotor_joints(root)] == [0.25] * 4
    assert {parent for parent, _, _ in _rotor_joints(root)} == {"quad2/base_link"}


def test_the_installed_urdf_is_the_generated_one(tmp_path):
    """src/quad_sim/urdf/quad.urdf (installed to share/quad_sim/urdf/) is regenerated,
    never edited: python -m quad_sim.urdf --out src/quad_sim/urdf/quad.urdf"""
    assert INSTALLED_URDF.read_text() == vehicle_urdf(P)
    out = tmp_path / "quad.urdf"
    assert urdf_main(["--out", str(out)]) == 0
    assert out.read_text() == vehicle_urdf(P)
