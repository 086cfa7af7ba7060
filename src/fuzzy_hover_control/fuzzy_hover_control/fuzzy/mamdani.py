"""Single-input single-output Mamdani inference with exact defuzzification.

Inference: the firing strength of a rule ``(input set -> output set)`` is the
input set's membership of the (universe-clipped) input; each output set is
clipped at the largest strength of the rules naming it (min implication, max
aggregation). Defuzzification:

``centroid``
    Centre of area of the aggregated set, computed exactly: the clipped
    output polygons' upper envelope is integrated analytically (area and first
    moment of a piecewise-linear function). When the output sets are
    trapezoids inside the universe that overlap only neighbour-to-neighbour
    on their slopes (the usual NS/Z/PS partition), a closed form is used:
    area(max(f_1..f_n)) = sum area(f_k) - sum area(min(f_k, f_k+1)), each term
    a clipped trapezoid or triangle (a few dozen float operations). Any other
    layout uses the general envelope sweep (:func:`envelope`).
``height``
    Firing-strength-weighted mean of the output sets' peaks (plateau centres
    inside the output universe). With a Ruspini input partition and peaks at
    -S, 0, +S this is a piecewise-linear (for three sets: linear) map.

Non-finite inputs raise ValueError: the controller layer rejects NaN/inf
before calling the fuzzy parts. Everything that does not depend on the input
is precomputed at construction; :func:`benchmark` measures one evaluation.
"""

from __future__ import annotations

import math
import timeit
from typing import Any, Mapping, Sequence

from fuzzy_hover_control.fuzzy.membership import MembershipFunction, make_set

__all__ = ["SisoMamdani", "clip_polygon", "envelope", "integrate", "PAPER_RULES",
           "DEFUZZ_METHODS", "benchmark"]

DEFUZZ_METHODS = ("centroid", "height")
#: The paper's rule base (section 4): NS -> NS, Z -> Z, PS -> PS.
PAPER_RULES = (("NS", "NS"), ("Z", "Z"), ("PS", "PS"))

Vertices = list  # list[tuple[float, float]]


# --- exact piecewise-linear geometry (general path, also the test oracle) ---

def clip_polygon(verts: Vertices, h: float) -> Vertices:
    """Vertices of ``min(f, h)`` for the piecewise-linear ``f`` given by ``verts``."""
    out = []
    for i, (x, y) in enumerate(verts):
        if i:
            x0, y0 = verts[i - 1]
            if (y0 - h) * (y - h) < 0.0:  # strict crossing of the level h
                out.append((x0 + (h - y0) * (x - x0) / (y - y0), h))
        out.append((x, min(y, h)))
    return out


def integrate(verts: Vertices) -> tuple[float, float]:
    """Exact ``(area, first moment)`` of the piecewise-linear function ``verts``."""
    area = moment = 0.0
    for (x0, y0), (x1, y1) in zip(verts, verts[1:]):
        w = x1 - x0
        area += 0.5 * w * (y0 + y1)
        moment += w * (y0 * (2.0 * x0 + x1) + y1 * (x0 + 2.0 * x1)) / 6.0
    return area, moment


def _value_on(verts: Vertices, j: int, x0: float, x1: float):
    """Advance ``j`` to the segment covering ``[x0, x1]``; values at both ends."""
    n = len(verts) - 1
    while j < n - 1 and verts[j + 1][0] <= x0:
        j += 1
    (xa, ya), (xb, yb) = verts[j], verts[j + 1]
    if xb == xa:
        return j, ya, yb
    s = (yb - ya) / (xb - xa)
    return j, ya + s * (x0 - xa), ya + s * (x1 - xa)


def envelope(polys: Sequence[Vertices]) -> Vertices:
    """Upper envelope ``max_k f_k`` of piecewise-linear functions on one universe.

    Every polygon must start at the same ``lo`` and end at the same ``hi``
    (as :meth:`MembershipFunction.polygon` does). The result includes every
    breakpoint and every crossing point, so :func:`integrate` of it is exact.
    """
    xs = sorted({x for p in polys for x, _ in p})
    ptr = [0] * len(polys)
    out: Vertices = []
    for x0, x1 in zip(xs, xs[1:]):
        lines = []
        for k, p in enumerate(polys):
            ptr[k], left, right = _value_on(p, ptr[k], x0, x1)
            lines.append((left, right - left))  # value at t = 0 and slope in t in [0, 1]
        cur = max(range(len(lines)), key=lambda k: lines[k])
        t = 0.0
        while True:
            lc, sc = lines[cur]
            best, best_t = None, 1.0
            for j, (lj, sj) in enumerate(lines):
                if sj > sc:
                    tj = (lc - lj) / (sj - sc)
                    if t < tj < best_t or (best is not None and tj == best_t
                                           and sj > lines[best][1]):
                        best, best_t = j, tj
            out.append((x0 + t * (x1 - x0), lc + sc * t))
            if best is None:
                out.append((x1, lc + sc))
                break
            t, cur = best_t, best
    return out


def _clipped_trap(a: float, rise: float, fall: float, d: float, h: float):
    """(area, moment) of the trapezoid with feet a, d, slopes' widths rise and
    fall (membership 1 reached after ``rise``), clipped at height h."""
    a2 = a + h * rise
    d2 = d - h * fall
    area = h * (0.5 * (a2 - a) + (d2 - a2) + 0.5 * (d - d2))
    moment = h * ((a2 - a) * (a + 2.0 * a2) / 6.0 + 0.5 * (d2 * d2 - a2 * a2)
                  + (d - d2) * (2.0 * d2 + d) / 6.0)
    return area, moment


# --- the inference system ---

def _as_sets(sets: Any, what: str) -> list[MembershipFunction]:
    if isinstance(sets, Mapping):
        sets = list(sets.values())
    out = []
    for s in sets:
        out.append(s if isinstance(s, MembershipFunction) else make_set(s))
    if not out:
        raise ValueError(f"{what}: no fuzzy sets given")
    names = [s.name for s in out]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ValueError(f"{what}: duplicate set names {sorted(dup)}")
    return out


def _as_range(r: Any, what: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in r)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected [lo, hi], got {r!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
        raise ValueError(f"{what}: universe [{lo}, {hi}] is empty or not finite (need lo < hi)")
    return lo, hi


class SisoMamdani:
    """SISO Mamdani system (min implication, max aggregation).

    Parameters
    ----------
    input_sets, output_sets:
        Membership functions (or :func:`make_set` specs), in the units of the
        input / output variable.
    rules:
        ``(input_set_name, output_set_name)`` pairs.
    input_range, output_range:
        Universes ``[lo, hi]``; the input is clipped to its universe and the
        output sets are cut to theirs.
    defuzz:
        ``"centroid"`` (exact centre of area) or ``"height"``.

    Raises ValueError on an unknown set in a rule, an empty universe,
    unordered breakpoints, an output set with no area in its universe, or an
    input value at which no rule fires.
    """

    def __init__(self, input_sets: Any, output_sets: Any, rules: Sequence[Sequence[str]],
                 input_range: Sequence[float], output_range: Sequence[float],
                 defuzz: str = "centroid") -> None:
        self.input_sets = _as_sets(input_sets, "input sets")
        self.output_sets = _as_sets(output_sets, "output sets")
        self.input_range = _as_range(input_range, "input_range")
        self.output_range = _as_range(output_range, "output_range")
        if defuzz not in DEFUZZ_METHODS:
            raise ValueError(f"defuzz {defuzz!r} is not one of {DEFUZZ_METHODS}")
        self.defuzz = defuzz
        ins = {s.name: s for s in self.input_sets}
        outs = {s.name: s for s in self.output_sets}
        self.rules = []
        for r in rules:
            if isinstance(r, (str, bytes)) or len(r) != 2:
                raise ValueError(f"rule {r!r}: expected [input_set, output_set]")
            i, o = r
            if i not in ins:
                raise ValueError(f"rule {list(r)}: unknown input set {i!r} (have {sorted(ins)})")
            if o not in outs:
                raise ValueError(f"rule {list(r)}: unknown output set {o!r} (have {sorted(outs)})")
            self.rules.append((i, o))
        if not self.rules:
            raise ValueError("no rules given")
        lo, hi = self.output_range
        # Output sets that appear in rules, sorted by position.
        used = sorted({o for _, o in self.rules}, key=lambda n: (outs[n].a, outs[n].d))
        self._out_names = used
        self._polys = []
        for n in used:
            poly = outs[n].polygon(lo, hi)
            if integrate(poly)[0] <= 0.0:
                raise ValueError(f"output set {n!r} has no area inside the output universe "
                                 f"[{lo:g}, {hi:g}]")
            self._polys.append(poly)
        # For each used output set, the membership methods of its rules' inputs.
        self._firing = [tuple(ins[i].mu for i, o in self.rules if o == n) for n in used]
        self._peaks = tuple(outs[n].peak(lo, hi) for n in used) if defuzz == "height" else None
        self._fast = self._prepare_fast([outs[n] for n in used])
        self._check_coverage()

    # -- construction helpers --
    def _prepare_fast(self, sets: list[MembershipFunction]):
        lo, hi = self.output_range
        traps = [s.trapezoid_in(lo, hi) for s in sets]
        if any(t is None for t in traps):
            return None
        overlaps = []
        for k in range(len(traps) - 1):
            a0, b0, c0, d0 = traps[k]
            a1, b1, c1, d1 = traps[k + 1]
            if k + 2 < len(traps) and traps[k + 2][0] < d0:
                return None  # non-neighbours overlap
            if a1 >= d0:
                continue
            if a1 < c0 or d0 > b1:
                return None  # overlap reaches a plateau
            sr, sf = b1 - a1, d0 - c0
            ystar = (d0 - a1) / (sr + sf)
            xstar = a1 + ystar * sr
            overlaps.append((k, a1, sr, sf, d0, ystar, xstar))
        single = tuple((a, b - a, d - c, d) for a, b, c, d in traps)
        return single, tuple(overlaps)

    def _check_coverage(self) -> None:
        lo, hi = self.input_range
        inner = {lo, hi}
        for s in self.input_sets:
            inner.update(p for p in (s.a, s.b, s.c, s.d) if lo < p < hi)
        pts = sorted(inner)
        probe = pts + [0.5 * (u + v) for u, v in zip(pts, pts[1:])]
        for x in probe:
            if max(max((m(x) for m in f), default=0.0) for f in self._firing) <= 0.0:
                raise ValueError(f"no rule fires for input {x:g} (input universe "
                                 f"[{lo:g}, {hi:g}]): the rules' input sets must cover it")

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> "SisoMamdani":
        """Build from a YAML-like mapping::

            {"input_range": [-15, 15], "output_range": [-1000, 1000],
             "defuzz": "centroid",            # optional
             "input_sets": [{"name": "NS", "shape": "down_linear", "points": [-15, 0]}, ...],
             "output_sets": [...],
             "rules": [["NS", "NS"], ["Z", "Z"], ["PS", "PS"]]}   # optional: paper's
        """
        known = {"input_range", "output_range", "defuzz", "input_sets", "output_sets", "rules"}
        unknown = set(cfg) - known
        if unknown:
            raise ValueError(f"fuzzy system config: unknown keys {sorted(unknown)}")
        for k in ("input_range", "output_range", "input_sets", "output_sets"):
            if k not in cfg:
                raise ValueError(f"fuzzy system config: missing '{k}'")
        return cls(cfg["input_sets"], cfg["output_sets"], cfg.get("rules", PAPER_RULES),
                   cfg["input_range"], cfg["output_range"], cfg.get("defuzz", "centroid"))

    # -- evaluation --
    def strengths(self, x: float) -> list[float]:
        """Clipping level of each used output set (sorted by position) at ``x``."""
        lo, hi = self.input_range
        x = lo if x < lo else hi if x > hi else x
        return [max(m(x) for m in f) for f in self._firing]

    def __call__(self, x: float) -> float:
        """Crisp output (output unit) for the crisp input ``x`` (input unit)."""
        if not math.isfinite(x):
            raise ValueError(f"fuzzy input must be finite, got {x!r}")
        lo, hi = self.input_range
        x = lo if x < lo else hi if x > hi else x
        alphas = [f[0](x) if len(f) == 1 else max(m(x) for m in f) for f in self._firing]
        if self._peaks is not None:
            num = den = 0.0
            for a, p in zip(alphas, self._peaks):
                num += a * p
                den += a
            return num / den
        fast = self._fast
        if fast is None:
            return self.centroid_general(alphas)
        area = moment = 0.0
        for h, (a, rise, fall, d) in zip(alphas, fast[0]):
            if h > 0.0:
                a2 = a + h * rise
                d2 = d - h * fall
                area += h * (0.5 * (a2 - a) + (d2 - a2) + 0.5 * (d - d2))
                moment += h * ((a2 - a) * (a + 2.0 * a2) / 6.0 + 0.5 * (d2 * d2 - a2 * a2)
                               + (d - d2) * (2.0 * d2 + d) / 6.0)
        for k, a, sr, sf, d, ystar, xstar in fast[1]:
            h = alphas[k] if alphas[k] < alphas[k + 1] else alphas[k + 1]
            if h > 0.0:
                if h >= ystar:
                    ar = 0.5 * (d - a) * ystar
                    area -= ar
                    moment -= ar * (a + xstar + d) / 3.0
                else:
                    ar, mo = _clipped_trap(a, sr, sf, d, h)
                    area -= ar
                    moment -= mo
        return moment / area

    evaluate = __call__

    def height_rules(self) -> list[tuple[MembershipFunction, float]]:
        """(input set, output peak) of each rule, in output-set order, for a
        height-defuzzified system with one rule per output set: the output is
        sum(mu_i(x) peak_i) / sum(mu_i(x)) of the clipped input."""
        if self._peaks is None:
            raise ValueError("height_rules: the system defuzzifies by centroid, not height")
        ins = {s.name: s for s in self.input_sets}
        by_output = dict((o, i) for i, o in self.rules)
        if len(by_output) != len(self.rules):
            raise ValueError("height_rules: more than one rule per output set")
        return [(ins[by_output[name]], peak) for name, peak in zip(self._out_names, self._peaks)]

    def aggregated_polygon(self, alphas: Sequence[float]) -> Vertices:
        """Exact vertices of the aggregated (clipped, max-combined) output set."""
        return envelope([clip_polygon(p, h) for p, h in zip(self._polys, alphas)])

    def centroid_general(self, alphas: Sequence[float]) -> float:
        """Centroid by the general envelope sweep (slow path / test oracle)."""
        area, moment = integrate(self.aggregated_polygon(alphas))
        if area <= 0.0:
            raise ValueError("no rule fires: the aggregated output set is empty")
        return moment / area

    @property
    def uses_closed_form(self) -> bool:
        """True if centroids use the closed-form neighbour-overlap path."""
        return self._fast is not None


def benchmark(system: SisoMamdani, number: int = 20000) -> float:
    """Mean time [s] of one evaluation of ``system``."""
    lo, hi = system.input_range
    xs = [lo + (hi - lo) * ((i * 0.6180339887) % 1.0) for i in range(97)]
    it = iter(xs * (number // len(xs) + 1))
    return timeit.timeit(lambda: system(next(it)), number=number) / number
