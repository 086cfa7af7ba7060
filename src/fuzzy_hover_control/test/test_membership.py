"""Membership functions: hand-computed values, polygons, validation."""

import math

import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.fuzzy.membership import (DownLinear, Trapezoid, Triangle, UpLinear,
                                                 make_set)


def test_hand_values():
    ns, z, ps = DownLinear("NS", -15, 0), Triangle("Z", -15, 0, 15), UpLinear("PS", 0, 15)
    assert [ns.mu(x) for x in (-20, -15, -7.5, -3, 0, 4)] == [1, 1, 0.5, 0.2, 0, 0]
    assert_allclose([z.mu(x) for x in (-20, -15, -7.5, 0, 3, 15, 16)], [0, 0, 0.5, 1, 0.8, 0, 0])
    assert_allclose([ps.mu(x) for x in (-1, 0, 6, 15, 99)], [0, 0, 0.4, 1, 1])
    t = Trapezoid("T", 1, 2, 4, 8)
    assert_allclose([t(x) for x in (0, 1.5, 3, 6, 8)], [0, 0.5, 1, 0.5, 0])


def test_ruspini_partition_sums_to_one():
    sets = [DownLinear("NS", -2, 0), Triangle("Z", -2, 0, 2), UpLinear("PS", 0, 2)]
    for x in [-3 + 0.01 * i for i in range(601)]:
        assert math.isclose(sum(s.mu(x) for s in sets), 1.0)


def test_polygon_and_peak():
    assert DownLinear("NS", -10, 0).polygon(-15, 15) == [(-15, 1.0), (-10, 1.0), (0, 0.0),
                                                          (15, 0.0)]
    assert Triangle("Z", -1, 0, 1).polygon(-15, 15) == [(-15, 0), (-1, 0), (0, 1), (1, 0),
                                                         (15, 0)]
    # a set reaching beyond the universe is cut there
    assert Triangle("Z", -20, 0, 20).polygon(-10, 10) == [(-10, 0.5), (0, 1.0), (10, 0.5)]
    assert DownLinear("NS", -1000, 0).peak(-1000, 1000) == -1000
    assert DownLinear("NS", -5, 0).peak(-15, 15) == -10
    assert UpLinear("PS", 0, 5).peak(-15, 15) == 10
    assert Triangle("Z", -1, 0.5, 1).peak() == 0.5
    assert Trapezoid("T", 0, 1, 3, 4).peak() == 2


def test_vertical_edge_allowed():
    t = Triangle("R", 0, 0, 1)  # like skfuzzy trimf([0, 0, 1])
    assert t.mu(0) == 1 and t.mu(0.5) == 0.5 and t.mu(-1e-9) == 0


@pytest.mark.parametrize("bad", [
    lambda: Triangle("Z", 0, -1, 1), lambda: Triangle("Z", 1, 1, 1),
    lambda: DownLinear("NS", 0, 0), lambda: UpLinear("PS", 2, 1),
    lambda: Trapezoid("T", 0, 2, 1, 3), lambda: Triangle("Z", 0, math.nan, 1),
    lambda: UpLinear("PS", 0, math.inf)])
def test_invalid_breakpoints_name_the_set(bad):
    with pytest.raises(ValueError, match="fuzzy set '(Z|NS|PS|T)'"):
        bad()


def test_make_set():
    s = make_set({"name": "NS", "shape": "down_linear", "points": [-15, 0]})
    assert isinstance(s, DownLinear) and s.points == (-15, 0)
    assert isinstance(make_set({"name": "Z", "shape": "triangle", "points": [-1, 0, 1]}),
                      Triangle)
    for spec, msg in [({"name": "X", "shape": "gauss", "points": [0, 1]}, "shape"),
                      ({"name": "X", "shape": "triangle", "points": [0, 1]}, "3 breakpoints"),
                      ({"name": "X", "shape": "triangle", "points": [0, "a", 1]}, "finite"),
                      ({"shape": "triangle", "points": [0, 1, 2]}, "name"),
                      ({"name": "X", "shape": "up_linear", "points": [0, 1], "pts": 1}, "unknown")]:
        with pytest.raises(ValueError, match=msg):
            make_set(spec)
