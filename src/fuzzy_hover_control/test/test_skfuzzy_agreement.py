"""Agreement of the exact centroid with scikit-fuzzy's sampled Mamdani.

skfuzzy evaluates the clipped output sets on a discrete universe (here step
h = 0.001 * range) and integrates the sampled aggregate piecewise-linearly.
Clip points and crossings fall between samples; the sampled aggregate then
cuts each kink's corner inside one cell, an area error of order
h^2 * (slope change) per kink, so the centroid error is second order in h
(about h^2 / range ~ 1e-3 h). The tolerance is 0.01 h; measured worst cases
are 2e-4 .. 5e-4 h. A coarser universe (or an error in our envelope) fails.
"""

import random

import numpy as np
import pytest

skfuzzy = pytest.importorskip("skfuzzy")
from skfuzzy import control as ctrl  # noqa: E402

from fuzzy_hover_control.flight.controllers import FuzzyPDParams, build_fuzzy_parts  # noqa: E402


def sk_terms(var, lo, hi, sets):
    u = var.universe
    for s in sets:
        if s.shape == "down_linear":
            var[s.name] = skfuzzy.trapmf(u, [lo, lo, s.c, s.d])
        elif s.shape == "up_linear":
            var[s.name] = skfuzzy.trapmf(u, [s.a, s.b, hi, hi])
        else:
            var[s.name] = skfuzzy.trimf(u, [s.a, s.b, s.d])


def sk_system(part):
    (ilo, ihi), (olo, ohi) = part.input_range, part.output_range
    hi_in, hi_out = 0.001 * (ihi - ilo), 0.001 * (ohi - olo)
    x = ctrl.Antecedent(np.linspace(ilo, ihi, 1001), "x")
    y = ctrl.Consequent(np.linspace(olo, ohi, 1001), "y", defuzzify_method="centroid")
    sk_terms(x, ilo, ihi, part.input_sets)
    sk_terms(y, olo, ohi, part.output_sets)
    rules = [ctrl.Rule(x[i], y[o]) for i, o in part.rules]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules)), hi_in, hi_out


@pytest.mark.parametrize("params", [FuzzyPDParams(defuzz="centroid"),
                                    FuzzyPDParams(defuzz="centroid", error_points_m=[-4, 1, 6],
                                                  p_output_points_rad_s=[-700, -100, 400])],
                         ids=["paper_sets", "asymmetric_sets"])
@pytest.mark.parametrize("which", [0, 1], ids=["P", "D"])
def test_exact_centroid_matches_skfuzzy(params, which):
    part = build_fuzzy_parts(params)[which]
    sim, _, h_out = sk_system(part)
    lo, hi = part.input_range
    rng = random.Random(42 + which)
    worst = 0.0
    for _ in range(1000):
        x = rng.uniform(lo, hi)
        sim.input["x"] = x
        sim.compute()
        diff = abs(sim.output["y"] - part(x))
        worst = max(worst, diff)
    print(f"\nworst |ours - skfuzzy| = {worst:.4g} rad/s (universe step {h_out:g})")
    assert worst <= 0.01 * h_out
