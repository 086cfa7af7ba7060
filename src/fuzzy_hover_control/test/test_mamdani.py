"""SISO Mamdani: exact centroids computed by hand, properties, validation."""

import math
import random

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fuzzy_hover_control.flight.controllers import FuzzyPDParams, build_fuzzy_parts
from fuzzy_hover_control.fuzzy.mamdani import (PAPER_RULES, SisoMamdani, clip_polygon, envelope,
                                              integrate)
from fuzzy_hover_control.fuzzy.membership import DownLinear, Trapezoid, Triangle, UpLinear


def unit_sets():
    return [DownLinear("NS", -1, 0), Triangle("Z", -1, 0, 1), UpLinear("PS", 0, 1)]


def unit_system(defuzz="centroid"):
    return SisoMamdani(unit_sets(), unit_sets(), PAPER_RULES, (-1, 1), (-1, 1), defuzz)


def test_single_clipped_triangle_by_hand():
    # Triangle (0, 1, 4) clipped at 0.5: trapezoid (0,0) (0.5,.5) (2.5,.5) (4,0)
    poly = clip_polygon(Triangle("T", 0, 1, 4).polygon(0, 4), 0.5)
    assert poly == [(0, 0.0), (0.5, 0.5), (1, 0.5), (2.5, 0.5), (4, 0.0)]
    area, moment = integrate(poly)
    assert_allclose((area, moment / area), (1.5, 16 / 9))
    # the same through the inference system (one rule, closed form)
    s = SisoMamdani([UpLinear("A", 0, 1)], [Triangle("T", 0, 1, 4)], [("A", "T")], (0.25, 1), (0, 4))
    assert s.uses_closed_form
    assert_allclose(s(0.5), 16 / 9)


def test_two_overlapping_clipped_sets_by_hand():
    s = unit_system()
    assert_allclose(s(0.0), 0.0, atol=1e-15)
    assert_allclose(s(1.0), 2 / 3)  # PS alone: triangle (0,0) (1,1) on [0, 1]
    assert_allclose(s(0.5), 5 / 42)  # Z and PS both clipped at 0.5
    assert_allclose(s(0.75), 27 / 92)  # Z at 0.25, PS at 0.75
    assert_allclose(s.centroid_general(s.strengths(0.75)), 27 / 92)
    assert_allclose(s(-0.75), -27 / 92)


def test_envelope_includes_crossings():
    a = [(0, 0.0), (1, 1.0), (2, 0.0)]
    b = [(0, 0.5), (2, 0.5)]
    env = envelope([a, b])
    assert (0.5, 0.5) in env and (1.5, 0.5) in env and (1, 1.0) in env
    assert_allclose(integrate(env)[0], 0.5 * 0.5 + 0.5 * (0.5 + 1) * 0.5 * 2 + 0.5 * 0.5)


def test_input_clipped_to_universe_and_nonfinite_raises():
    s = unit_system()
    assert s(5.0) == s(1.0) and s(-5.0) == s(-1.0)
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="finite"):
            s(bad)


@pytest.mark.parametrize("defuzz", ["centroid", "height"])
def test_symmetry_and_monotonicity(defuzz):
    for fp in build_fuzzy_parts(FuzzyPDParams(defuzz=defuzz)):
        lo, hi = fp.input_range
        xs = np.linspace(lo, hi, 2001)
        u = np.array([fp(x) for x in xs])
        assert_allclose(u, -u[::-1], atol=1e-9)
        assert np.all(np.diff(u) >= -1e-9)
        assert u[-1] > 0


def test_height_is_linear_centroid_tops_out_at_two_thirds():
    h, _ = build_fuzzy_parts(FuzzyPDParams(defuzz="height"))
    c, _ = build_fuzzy_parts(FuzzyPDParams(defuzz="centroid"))
    for e in (-15, -7, -1, 0.3, 2, 15):
        assert_allclose(h(e), 1000 / 15 * e, atol=1e-9)
    assert_allclose(c(15), 2000 / 3)
    assert abs(c(1.0)) < 0.05 * h(1.0)  # the centroid curve is almost flat near zero


def test_fast_path_matches_general_envelope_random():
    rng = random.Random(1)
    for trial in range(20):
        w = rng.uniform(0.5, 15)
        s_out = rng.uniform(10, 1000)
        sets_in = [DownLinear("NS", -w, 0), Triangle("Z", -w, 0, w), UpLinear("PS", 0, w)]
        q = rng.uniform(0.2, 1.0) * s_out
        sets_out = [DownLinear("NS", -q, 0), Triangle("Z", -q, 0, q), UpLinear("PS", 0, q)]
        s = SisoMamdani(sets_in, sets_out, PAPER_RULES, (-15, 15), (-s_out, s_out))
        assert s.uses_closed_form
        for _ in range(50):
            x = rng.uniform(-16, 16)
            assert_allclose(s(x), s.centroid_general(s.strengths(x)), rtol=1e-9, atol=1e-9)


def test_general_path_against_fine_numeric_integration():
    # overlapping plateaus: not the closed-form layout
    out = [Trapezoid("A", -10, -6, 2, 5), Triangle("B", -3, 4, 9), UpLinear("C", 1, 2)]
    ins = unit_sets()
    s = SisoMamdani(ins, out, [("NS", "A"), ("Z", "B"), ("PS", "C"), ("Z", "A")], (-1, 1),
                    (-10, 10))
    assert not s.uses_closed_form
    grid = np.linspace(-10, 10, 200001)
    mus = [np.array([m.mu(x) for x in grid]) for m in out]
    for x in (-0.9, -0.3, 0.0, 0.4, 0.95):
        a = s.strengths(x)
        agg = np.max([np.minimum(mu, h) for mu, h in zip(mus, a)], axis=0)
        ref = np.trapezoid(agg * grid, grid) / np.trapezoid(agg, grid)
        assert_allclose(s(x), ref, atol=1e-6)


def test_validation_errors():
    ok = dict(input_sets=unit_sets(), output_sets=unit_sets(), input_range=(-1, 1),
              output_range=(-1, 1))
    with pytest.raises(ValueError, match="unknown input set 'ZZ'"):
        SisoMamdani(rules=[("ZZ", "Z")], **ok)
    with pytest.raises(ValueError, match="unknown output set 'Q'"):
        SisoMamdani(rules=[("Z", "Q")], **ok)
    with pytest.raises(ValueError, match="empty"):
        SisoMamdani(unit_sets(), unit_sets(), PAPER_RULES, (1, 1), (-1, 1))
    with pytest.raises(ValueError, match="empty"):
        SisoMamdani(unit_sets(), unit_sets(), PAPER_RULES, (-1, 1), (2, -2))
    with pytest.raises(ValueError, match="no rule fires"):
        SisoMamdani(rules=[("NS", "NS"), ("PS", "PS")], **ok)  # gap at 0
    with pytest.raises(ValueError, match="no area"):
        SisoMamdani(unit_sets(), [Triangle("Z", 5, 6, 7)], [("Z", "Z"), ("NS", "Z"),
                                                            ("PS", "Z")], (-1, 1), (-1, 1))
    with pytest.raises(ValueError, match="defuzz"):
        SisoMamdani(rules=PAPER_RULES, defuzz="mom", **ok)
    with pytest.raises(ValueError, match="ordered|increasing"):
        SisoMamdani.from_config({"input_range": [-1, 1], "output_range": [-1, 1],
                                 "input_sets": [{"name": "Z", "shape": "triangle",
                                                 "points": [1, 0, -1]}],
                                 "output_sets": [{"name": "Z", "shape": "triangle",
                                                  "points": [-1, 0, 1]}], "rules": [["Z", "Z"]]})


def test_from_config_default_rules():
    sets = [{"name": "NS", "shape": "down_linear", "points": [-15, 0]},
            {"name": "Z", "shape": "triangle", "points": [-15, 0, 15]},
            {"name": "PS", "shape": "up_linear", "points": [0, 15]}]
    s = SisoMamdani.from_config({"input_range": [-15, 15], "output_range": [-15, 15],
                                 "input_sets": sets, "output_sets": sets, "defuzz": "height"})
    assert s.rules == list(PAPER_RULES)
    assert_allclose(s(6.0), 6.0)
    with pytest.raises(ValueError, match="unknown keys"):
        SisoMamdani.from_config({"input_range": [-1, 1], "outputs": []})
