"""Item 5: per-call cost of our P-plus-D fuzzy evaluation against scikit-fuzzy and pyfuzzylite.

The same sets as make_controller('fuzzy_pd') (config defaults): P on e in
[-15, 15] m -> [-1000, 1000] rad/s, D on de/dt in [-5, 5] m/s -> [-500, 500]
rad/s; NS = down-linear, Z = triangle, PS = up-linear spanning each universe;
rules NS->NS, Z->Z, PS->PS; min implication, max aggregation; inputs clipped
to the universe.

* centroid: ours (exact closed form) vs scikit-fuzzy ControlSystemSimulation
  (sampled universe, ``SKF_POINTS`` points) vs pyfuzzylite Mamdani with
  Centroid (its default resolution).
* height: ours (weighted peaks) vs pyfuzzylite with the same rule base and
  constant terms at the peaks, WeightedAverage (the identical formula);
  scikit-fuzzy has no weighted-peak defuzzifier, so the height row is timed
  against its centroid (what a user of scikit-fuzzy would run for this
  controller), and its output difference is not meaningful there.
"""

from __future__ import annotations

import time

import numpy as np

from common import add_peers_to_path, log

SKF_POINTS = 2001  # universe samples per variable for scikit-fuzzy
N_INPUTS = 301     # inputs for the output comparison and the timing
P_IN, P_OUT, D_IN, D_OUT = 15.0, 1000.0, 5.0, 500.0


def _inputs(rng_in: float) -> np.ndarray:
    return np.linspace(-1.1 * rng_in, 1.1 * rng_in, N_INPUTS)  # a few outside: clipping


def _time_pairs(f_p, f_d, es, eds, min_time_s=0.3) -> float:
    """Mean seconds of one P call plus one D call over the input lists."""
    pairs = list(zip(es.tolist(), eds.tolist()))
    reps, best = 1, float("inf")
    while True:
        t0 = time.perf_counter()
        for _ in range(reps):
            for e, ed in pairs:
                f_p(e)
                f_d(ed)
        dt = time.perf_counter() - t0
        if dt >= min_time_s:
            best = dt / (reps * len(pairs))
            break
        reps *= 4
    # one more repeat, keep the better
    t0 = time.perf_counter()
    for _ in range(reps):
        for e, ed in pairs:
            f_p(e)
            f_d(ed)
    return min(best, (time.perf_counter() - t0) / (reps * len(pairs)))


def _skfuzzy(rin, rout):
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl
    x = ctrl.Antecedent(np.linspace(-rin, rin, SKF_POINTS), "x")
    y = ctrl.Consequent(np.linspace(-rout, rout, SKF_POINTS), "y", defuzzify_method="centroid")
    for v, r in ((x, rin), (y, rout)):
        v["NS"] = fuzz.trimf(v.universe, [-r, -r, 0.0])
        v["Z"] = fuzz.trimf(v.universe, [-r, 0.0, r])
        v["PS"] = fuzz.trimf(v.universe, [0.0, r, r])
    rules = [ctrl.Rule(x[n], y[n]) for n in ("NS", "Z", "PS")]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), clip_to_bounds=True,
                                     cache=False)  # its cache would answer repeated inputs

    def f(v):
        sim.input["x"] = v
        sim.compute()
        return sim.output["y"]
    return f


def _fuzzylite(rin, rout, height: bool):
    import fuzzylite as fl
    inp = fl.InputVariable(name="x", minimum=-rin, maximum=rin, lock_range=True, terms=[
        fl.Triangle("NS", -2 * rin, -rin, 0.0), fl.Triangle("Z", -rin, 0.0, rin),
        fl.Triangle("PS", 0.0, rin, 2 * rin)])
    if height:
        out = fl.OutputVariable(name="y", minimum=-rout, maximum=rout, lock_range=False,
                                aggregation=None, defuzzifier=fl.WeightedAverage(), terms=[
                                    fl.Constant("NS", -rout), fl.Constant("Z", 0.0),
                                    fl.Constant("PS", rout)])
        impl = None
    else:
        out = fl.OutputVariable(name="y", minimum=-rout, maximum=rout, lock_range=False,
                                aggregation=fl.Maximum(), defuzzifier=fl.Centroid(), terms=[
                                    fl.Triangle("NS", -2 * rout, -rout, 0.0),
                                    fl.Triangle("Z", -rout, 0.0, rout),
                                    fl.Triangle("PS", 0.0, rout, 2 * rout)])
        impl = fl.Minimum()
    engine = fl.Engine(name="siso", input_variables=[inp], output_variables=[out])
    engine.rule_blocks = [fl.RuleBlock(name="rules", conjunction=None, disjunction=None,
                                       implication=impl, activation=fl.General(),
                                       rules=[fl.Rule.create(f"if x is {n} then y is {n}", engine)
                                              for n in ("NS", "Z", "PS")])]
    iv, ov = engine.input_variables[0], engine.output_variables[0]

    def f(v):
        iv.value = v
        engine.process()
        return float(np.ravel(ov.value)[0])
    return f


def run() -> dict:
    add_peers_to_path()
    from fuzzy_hover_control.flight.controllers import make_controller
    es, eds = _inputs(P_IN), _inputs(D_IN)
    res = {"inputs": N_INPUTS, "skfuzzy_universe_points": SKF_POINTS}
    peers = {"skfuzzy": (_skfuzzy(P_IN, P_OUT), _skfuzzy(D_IN, D_OUT))}
    try:
        import fuzzylite
        res["pyfuzzylite_version"] = fuzzylite.__version__
        peers_h = {"pyfuzzylite": (_fuzzylite(P_IN, P_OUT, True), _fuzzylite(D_IN, D_OUT, True))}
        peers["pyfuzzylite"] = (_fuzzylite(P_IN, P_OUT, False), _fuzzylite(D_IN, D_OUT, False))
    except ImportError as exc:
        res["pyfuzzylite_error"] = str(exc)
        peers_h = {}
    import skfuzzy
    res["skfuzzy_version"] = skfuzzy.__version__
    peer_times = {name: _time_pairs(fp, fd, es, eds, 0.5) for name, (fp, fd) in peers.items()}
    for name, (fp, fd) in peers_h.items():
        peer_times[name + "_weighted_average"] = _time_pairs(fp, fd, es, eds, 0.5)
    res["peer_us"] = {k: v * 1e6 for k, v in peer_times.items()}
    for defuzz in ("height", "centroid"):
        c = make_controller("fuzzy_pd", defuzz=defuzz)
        fp, fd = c.p_part, c.d_part
        t = _time_pairs(fp, fd, es, eds)
        row = {"ours_us": t * 1e6,
               "x_faster_than_skfuzzy_centroid": peer_times["skfuzzy"] / t}
        compare = {"skfuzzy": peers["skfuzzy"]} if defuzz == "centroid" else {}
        if "pyfuzzylite" in peers:
            if defuzz == "centroid":
                compare["pyfuzzylite"] = peers["pyfuzzylite"]
                row["x_faster_than_pyfuzzylite"] = peer_times["pyfuzzylite"] / t
            else:
                compare["pyfuzzylite"] = peers_h["pyfuzzylite"]
                row["x_faster_than_pyfuzzylite"] = peer_times["pyfuzzylite_weighted_average"] / t
        for name, (pp, pd) in compare.items():
            dp = max(abs(fp(e) - pp(e)) for e in es.tolist())
            dd = max(abs(fd(e) - pd(e)) for e in eds.tolist())
            row[f"max_abs_diff_vs_{name}_rad_s"] = {"P": float(dp), "D": float(dd)}
        res[defuzz] = row
    log(f"fuzzy: {res}")
    return res


if __name__ == "__main__":
    import json
    print(json.dumps(run(), indent=1))
