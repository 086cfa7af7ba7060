"""Tests of the ROS-free wind core (quad_sim.wind)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import quad

from quad_sim.spec import specs
from quad_sim.turbulence import DrydenTurbulence
from quad_sim.wind import (
    GUST_SHAPES, ConstantGust, GustLimits, GustRequestError, OneMinusCosineGust,
    WindField, describe, make_gust)


def vz(profile, t):
    return profile.velocity_at(t)[2]


# --------------------------------------------------------------------------- profiles

def test_constant_gust_shape_half_open_window():
    g = ConstantGust(start_s=15.0, duration_s=2.0, speed_m_s=6.0)
    assert g.end_s == 17.0
    assert g.velocity_at(15.0) == (0.0, 0.0, 6.0)  # start included
    assert vz(g, 16.0) == 6.0
    assert vz(g, 16.999999) == 6.0
    assert g.velocity_at(17.0) == (0.0, 0.0, 0.0)  # end excluded
    assert g.velocity_at(14.999999) == (0.0, 0.0, 0.0)
    assert g.velocity_at(100.0) == (0.0, 0.0, 0.0)
    assert g.velocity_at(float("nan")) == (0.0, 0.0, 0.0)


def test_constant_gust_integral_is_speed_times_duration():
    g = ConstantGust(15.0, 2.0, 6.0)
    area, _ = quad(lambda t: vz(g, t), 10.0, 20.0, points=[15.0, 17.0], limit=200)
    assert_allclose(area, 6.0 * 2.0, rtol=1e-9)


def test_one_minus_cosine_shape():
    g = OneMinusCosineGust(start_s=10.0, duration_s=4.0, speed_m_s=8.0)
    assert vz(g, 10.0) == 0.0
    assert_allclose(vz(g, 11.0), 4.0, rtol=1e-12)  # quarter: V/2
    assert_allclose(vz(g, 12.0), 8.0, rtol=1e-12)  # middle: peak V
    assert_allclose(vz(g, 13.0), 4.0, rtol=1e-12)
    assert_allclose(vz(g, 14.0 - 1e-9), 0.0, atol=1e-12)  # ramps to 0 at the end
    assert vz(g, 14.0) == 0.0 and vz(g, 9.0) == 0.0 and vz(g, 20.0) == 0.0
    ts = np.linspace(10.0, 14.0, 2001, endpoint=False)
    vs = np.array([vz(g, t) for t in ts])
    assert vs.min() >= 0.0 and vs.max() <= 8.0
    # smooth: no jump at the ends (slope zero), unlike the constant gust
    assert abs(vz(g, 10.001)) < 1e-4


def test_one_minus_cosine_integral_is_half_speed_times_duration():
    g = OneMinusCosineGust(10.0, 4.0, -8.0)
    area, _ = quad(lambda t: vz(g, t), 0.0, 30.0, points=[10.0, 14.0], limit=200)
    assert_allclose(area, -8.0 * 4.0 / 2.0, rtol=1e-9)


@pytest.mark.parametrize("cls", [ConstantGust, OneMinusCosineGust])
@pytest.mark.parametrize("kwargs", [
    dict(start_s=0.0, duration_s=0.0, speed_m_s=1.0),
    dict(start_s=0.0, duration_s=-1.0, speed_m_s=1.0),
    dict(start_s=float("nan"), duration_s=1.0, speed_m_s=1.0),
    dict(start_s=0.0, duration_s=float("inf"), speed_m_s=1.0),
    dict(start_s=0.0, duration_s=1.0, speed_m_s=float("nan")),
])
def test_profiles_reject_invalid_construction(cls, kwargs):
    with pytest.raises(ValueError):
        cls(**kwargs)


def test_profiles_are_immutable():
    g = ConstantGust(0.0, 1.0, 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.speed_m_s = 5.0  # type: ignore[misc]


# --------------------------------------------------------------------------- field

def test_field_overlap_adds_and_clips():
    field = WindField(GustLimits(max_gust_speed_m_s=10.0))
    field.add(ConstantGust(0.0, 10.0, 6.0))
    field.add(ConstantGust(5.0, 10.0, 3.0))
    assert vz(field, 2.0) == 6.0
    assert vz(field, 7.0) == 9.0  # overlap: speeds add
    assert vz(field, 12.0) == 3.0
    field.add(ConstantGust(6.0, 2.0, 8.0))
    assert vz(field, 7.0) == 10.0  # 17 clipped to +max
    field.add(ConstantGust(6.5, 1.0, -30.0))
    assert vz(field, 7.0) == -10.0  # -13 clipped to -max
    assert vz(field, 20.0) == 0.0
    assert field.velocity_at(7.0)[:2] == (0.0, 0.0)


def test_field_active_prune_clear_transitions():
    field = WindField()
    g1 = ConstantGust(15.0, 2.0, 6.0)
    g2 = OneMinusCosineGust(16.0, 4.0, 3.0)
    field.add(g1)
    field.add(g2)
    assert field.active(14.0) == []
    assert field.active(16.5) == [g1, g2]
    assert field.active(17.0) == [g2]
    assert field.transitions() == [15.0, 16.0, 17.0, 20.0]
    assert field.transitions(after_s=16.0) == [17.0, 20.0]
    assert field.next_transition(0.0) == 15.0
    assert field.next_transition(20.0) is None
    assert field.prune(16.9) == 0
    assert field.prune(17.0) == 1  # g1 ended at 17 (half-open)
    assert field.profiles == (g2,)
    field.clear()
    assert len(field) == 0 and vz(field, 18.0) == 0.0


def test_field_transitions_skip_infinite_end():
    field = WindField()
    field.add(DrydenTurbulence("moderate", seed=0, start_s=2.0))
    assert field.transitions() == [2.0]
    assert field.prune(1e9) == 0


def test_field_capacity_refusal_changes_nothing():
    field = WindField(GustLimits(max_active_gusts=2))
    field.add(ConstantGust(0.0, 1.0, 1.0))
    field.add(ConstantGust(0.0, 1.0, 1.0))
    with pytest.raises(GustRequestError, match="max_active_gusts") as err:
        field.add(ConstantGust(0.0, 1.0, 1.0))
    assert err.value.field == "max_active_gusts"
    assert len(field) == 2


def test_the_turbulence_has_a_slot_of_its_own_and_never_takes_a_gusts():
    """max_active_gusts 1 with turbulence on: a gust is still accepted (in either order of
    the node's start-up), the two are summed and clipped, and the gust count refuses
    as before."""
    limits = GustLimits(max_gust_speed_m_s=10.0, max_active_gusts=1)
    turb = DrydenTurbulence("moderate", seed=3)
    gust = make_gust(9.0, 2.0, direction_enu=(1.0, 0.0, 0.0), now_s=1.0, limits=limits)
    first = WindField(limits)             # the node's order: the scheduled gust, then the turbulence
    first.add(gust)
    first.set_turbulence(turb)
    field = WindField(limits)
    field.set_turbulence(turb)
    field.add(gust)
    for f in (first, field):
        assert f.turbulence is turb and f.profiles == (gust, turb) and len(f) == 2
    times = np.arange(0.0, 4.0, 0.01)
    expected = np.clip([np.add(turb.velocity_at(t), gust.velocity_at(t)) for t in times], -10.0, 10.0)
    got = np.array([field.velocity_at(t) for t in times])
    assert_allclose(got, expected, atol=1e-12)
    assert np.any(got[:, 0] == 10.0)                                   # the sum was clipped
    assert field.active(0.5) == [turb] and field.active(2.0) == [gust, turb]
    assert field.transitions() == [0.0, 1.0, 3.0]
    with pytest.raises(GustRequestError, match="max_active_gusts") as err:
        field.add(make_gust(1.0, 1.0, now_s=1.5, limits=limits))
    assert err.value.field == "max_active_gusts"
    assert "already 1 gusts scheduled" in str(err.value)              # the turbulence not counted
    assert field.profiles == (gust, turb)
    assert field.prune(3.0) == 1 and field.profiles == (turb,)         # the turbulence never ends
    late = make_gust(1.0, 1.0, now_s=3.0, limits=limits)
    field.add(late)
    field.set_turbulence(None)
    assert field.profiles == (late,) and field.velocity_at(3.5) == (0.0, 0.0, 1.0)
    field.set_turbulence(turb)
    field.clear()
    assert len(field) == 0 and field.turbulence is None and field.velocity_at(3.5) == (0.0, 0.0, 0.0)


# --------------------------------------------------------------------------- requests

def test_make_gust_paper_case_and_describe():
    g = make_gust(6.0, 2.0, "constant", start_delay_s=5.0, now_s=10.0)
    assert isinstance(g, ConstantGust)
    assert (g.start_s, g.end_s, g.speed_m_s) == (15.0, 17.0, 6.0)
    assert describe(g) == "upward gust of 6.0 m/s (constant) from t=15.00 s for 2.00 s"
    assert describe(g, now_s=10.0) == \
        "upward gust of 6.0 m/s (constant) from t=15.00 s for 2.00 s, starts in 5.00 s"
    assert describe(g, now_s=16.0).endswith(", active")
    assert describe(g, now_s=17.0).endswith(", ended")
    c = make_gust(-4.0, 3.0, "one_minus_cosine")
    assert isinstance(c, OneMinusCosineGust)
    assert describe(c) == "downward gust of 4.0 m/s (1-cosine, peak) from t=0.00 s for 3.00 s"
    assert "turbulence" in describe(DrydenTurbulence("moderate", seed=0))


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("kwargs, field, fragment", [
    (dict(speed_m_s=NAN), "speed_m_s", "NaN"),
    (dict(speed_m_s=INF), "speed_m_s", "not finite"),
    (dict(speed_m_s=-INF), "speed_m_s", "not finite"),
    (dict(speed_m_s=20.5), "speed_m_s", "[-20, 20] m/s"),
    (dict(speed_m_s=-21.0), "speed_m_s", "[-20, 20] m/s"),
    (dict(speed_m_s="6"), "speed_m_s", "expected a number"),
    (dict(speed_m_s=True), "speed_m_s", "expected a number"),
    (dict(duration_s=NAN), "duration_s", "NaN"),
    (dict(duration_s=INF), "duration_s", "not finite"),
    (dict(duration_s=0.0), "duration_s", "> 0"),
    (dict(duration_s=-1.0), "duration_s", "> 0"),
    (dict(duration_s=61.0), "duration_s", "(0, 60] s"),
    (dict(start_delay_s=NAN), "start_delay_s", "NaN"),
    (dict(start_delay_s=-0.5), "start_delay_s", "in the past"),
    (dict(start_delay_s=3601.0), "start_delay_s", "[0, 3600] s"),
    (dict(now_s=INF), "now_s", "not finite"),
    (dict(shape="sine"), "shape", "'constant', 'one_minus_cosine'"),
    (dict(shape=None), "shape", "'constant', 'one_minus_cosine'"),
])
def test_make_gust_refusals_name_the_field(kwargs, field, fragment):
    request = dict(speed_m_s=6.0, duration_s=2.0, shape="constant", start_delay_s=1.0, now_s=0.0)
    request.update(kwargs)
    wind = WindField()
    before = wind.profiles
    with pytest.raises(GustRequestError) as err:
        wind.add(make_gust(**request))
    message = str(err.value)
    assert err.value.field == field
    assert field in message
    assert fragment in message
    assert isinstance(err.value, ValueError)
    assert wind.profiles == before  # a refused request changes nothing


def test_make_gust_limits_are_respected_at_the_boundary():
    lim = GustLimits(max_gust_speed_m_s=5.0, max_gust_duration_s=10.0, max_start_delay_s=2.0)
    g = make_gust(-5.0, 10.0, "one_minus_cosine", start_delay_s=2.0, now_s=1.0, limits=lim)
    assert (g.start_s, g.duration_s, g.speed_m_s) == (3.0, 10.0, -5.0)
    with pytest.raises(GustRequestError, match=r"\[-5, 5\] m/s"):
        make_gust(5.01, 1.0, limits=lim)


def test_gust_limits_use_spec_ranges():
    names = set(specs(GustLimits))
    assert {"max_gust_speed_m_s", "max_gust_duration_s", "max_start_delay_s"} <= names
    with pytest.raises(ValueError, match="max_gust_speed_m_s"):
        GustLimits(max_gust_speed_m_s=0.0)
    with pytest.raises(ValueError, match="max_gust_speed_m_s"):
        GustLimits(max_gust_speed_m_s=101.0)
    with pytest.raises(ValueError, match="max_gust_duration_s"):
        GustLimits(max_gust_duration_s=float("nan"))
    assert GUST_SHAPES == ("constant", "one_minus_cosine")


any_float = st.floats(allow_nan=True, allow_infinity=True)
# Mix arbitrary floats with ones near the limits so acceptances are common too.
speeds = st.one_of(any_float, st.floats(-25.0, 25.0))
durations = st.one_of(any_float, st.floats(-1.0, 70.0))
delays = st.one_of(any_float, st.floats(-10.0, 4000.0))
nows = st.one_of(any_float, st.floats(0.0, 1e6))
shapes = st.one_of(st.sampled_from(GUST_SHAPES + ("sine", "", "CONSTANT")), st.text(max_size=5))


@settings(max_examples=400, deadline=None)
@given(speed=speeds, duration=durations, shape=shapes, delay=delays, now=nows,
       vmax=st.floats(0.1, 100.0))
def test_make_gust_property_accept_valid_or_refuse_clearly(speed, duration, shape, delay, now,
                                                           vmax):
    lim = GustLimits(max_gust_speed_m_s=vmax)
    try:
        g = make_gust(speed, duration, shape, start_delay_s=delay, now_s=now, limits=lim)
    except GustRequestError as err:
        assert str(err).strip()
        assert err.field in str(err)
        return
    assert g.shape == shape
    assert 0.0 < g.duration_s <= lim.max_gust_duration_s
    assert g.start_s >= now and g.end_s > g.start_s
    probes = [g.start_s, g.end_s, g.start_s - 1.0, g.end_s + 1.0, float("nan")]
    probes += list(np.linspace(g.start_s, g.end_s, 33))
    for t in probes:
        v = g.velocity_at(float(t))
        assert len(v) == 3 and all(math.isfinite(c) for c in v)
        assert abs(v[2]) <= lim.max_gust_speed_m_s
        assert v[0] == 0.0 and v[1] == 0.0
    assert vz(g, g.end_s) == 0.0


def test_make_gust_refuses_windows_that_float_cannot_represent():
    with pytest.raises(GustRequestError) as err:
        make_gust(1.0, 1e-300, now_s=1e10)
    assert err.value.field == "duration_s"
    with pytest.raises(GustRequestError) as err:
        make_gust(1.0, 60.0, now_s=1.7976931348623157e308)
    assert err.value.field == "duration_s"
    with pytest.raises(ValueError, match="duration_s"):
        ConstantGust(1e10, 1e-300, 1.0)
