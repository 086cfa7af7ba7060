"""The vectorised twin of the height-defuzzified Mamdani engine (numpy).

:class:`BatchHeightMamdani` evaluates N systems of one shape at once, each
at its own input, from their public description
(:meth:`.mamdani.SisoMamdani.height_rules`); equal to calling each system.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from fuzzy_hover_control.fuzzy.mamdani import SisoMamdani

__all__ = ["BatchHeightMamdani", "BatchHeightPair"]


def _mu(x, a, b, c, d, inv_rise, inv_fall):
    """Vectorised ``MembershipFunction.mu`` (breakpoints may be +-inf)."""
    with np.errstate(invalid="ignore"):
        return np.where((x < a) | (x > d), 0.0,
                        np.where(x < b, (x - a) * inv_rise,
                                 np.where(x <= c, 1.0, (d - x) * inv_fall)))


def _mu_finite(x, a, b, c, d, inv_rise, inv_fall):
    """:func:`_mu` where no branch can compute inf * 0 (see :func:`_finite_shoulders`).

    Outside the support the edge that faces x is negative (x < a: (x - a) / (b - a);
    x > d: (d - x) / (d - c)) or, for a vertical edge, -0.0, so ``maximum(0, edge)``
    is the 0 of the scalar ``mu`` with three numpy calls fewer. The value is the
    scalar's; only a zero may come out as -0.0, which the sums of m and m * peak,
    started from +0.0, cannot tell from +0.0."""
    return np.maximum(0.0, np.where(x < b, (x - a) * inv_rise,
                                    np.where(x <= c, 1.0, (d - x) * inv_fall)))


def _finite_shoulders(lo, hi, a, b, c, d):
    """The breakpoints with a shoulder's infinite ends made finite, and whether
    that leaves no inf in any branch of :func:`_mu`; the inputs are clipped to
    [lo, hi] (rows of a, b, c, d broadcast against lo and hi).

    A left shoulder (a = b = -inf) gets a = lo - 1 and a right one (c = d =
    +inf) d = hi + 1: every clipped input (and NaN) compares the same, the
    branches they feed ((x - a) * 0, (d - x) * 0) are never selected, and they
    no longer compute inf * 0, so no floating-point state needs changing per call."""
    a = np.where(np.isneginf(a) & np.isneginf(b), np.broadcast_to(lo - 1.0, a.shape), a)
    d = np.where(np.isposinf(c) & np.isposinf(d), np.broadcast_to(hi + 1.0, d.shape), d)
    finite = bool(np.all(np.isfinite(a)) and np.all(np.isfinite(d))
                  and np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)))
    return a, d, finite


class BatchHeightMamdani:
    """N height-defuzzified :class:`.mamdani.SisoMamdani` of one shape (the same
    number of rules) evaluated at once, one input each: ``part(x)`` with x (N,)."""

    def __init__(self, systems: Sequence[SisoMamdani]) -> None:
        cols = []
        for sm in systems:
            if sm.defuzz != "height":
                raise NotImplementedError("the batch implements height defuzzification only")
            try:
                rules = sm.height_rules()
            except ValueError as exc:
                raise NotImplementedError(f"the batch needs one rule per output set ({exc})") from None
            row = [sm.input_range[0], sm.input_range[1]]
            for s, peak in rules:
                row += [s.a, s.b, s.c, s.d, s.rise_slope, s.fall_slope, peak]
            cols.append(row)
        arr = np.array(cols, dtype=float).T           # (2 + 7 k, N)
        self.lo, self.hi = arr[0], arr[1]
        k = (arr.shape[0] - 2) // 7
        self.n_sets = k
        # All k sets at once: each breakpoint and slope as one (k, N) array, and
        # (peak, 1) as (2, k, N), so that one product gives m * peak and m.
        per = arr[2:].reshape(k, 7, -1).transpose(1, 0, 2)
        self._a, self._b, self._c, self._d, self._ir, self._if = (
            np.ascontiguousarray(v) for v in per[:6])
        self._peak_one = np.stack([per[6], np.ones_like(per[6])])

    def __call__(self, x):
        x = np.where(x < self.lo, self.lo, np.where(x > self.hi, self.hi, x))
        # Every set's membership in one call; then num = sum of m * peak and
        # den = sum of m, added set after set starting from 0.0 (both sums in
        # one array: row 0 num, row 1 den).
        m = _mu(x, self._a, self._b, self._c, self._d, self._ir, self._if)
        mp = m * self._peak_one
        acc = 0.0 + mp[:, 0]
        for j in range(1, mp.shape[1]):
            acc = acc + mp[:, j]
        return acc[0] / acc[1]


class BatchHeightPair:
    """Two :class:`BatchHeightMamdani` of N systems each (the P and the D part
    of N controllers) evaluated in one pass, each at its own inputs:
    ``pair(x1, x2)`` is ``(first(x1), second(x2))`` to the bit for inputs of
    shape (n,) (every element sees the same operations; half the numpy calls
    of two calls)."""

    def __init__(self, first: BatchHeightMamdani, second: BatchHeightMamdani, n: int) -> None:
        """``n``: the number of inputs of each part per call (parts of one
        system serve n inputs, as their own call broadcasts them)."""
        parts = (first, second)
        wide = lambda a: np.array(np.broadcast_to(a, a.shape[:-1] + (n,)))  # noqa: E731
        self.lo = np.concatenate([wide(first.lo), wide(second.lo)])
        self.hi = np.concatenate([wide(first.hi), wide(second.hi)])
        # Rows (k1 + k2, N): set j of each part with one, j = 0, 1, ...; the
        # sums add row group j at step j (both parts: a (2, 2, N) slice).
        order = [(p, j) for j in range(max(first.n_sets, second.n_sets))
                 for p in (0, 1) if j < parts[p].n_sets]
        self._part_of_row = np.array([p for p, _ in order])
        rows = lambda name: np.stack([wide(getattr(parts[p], name)[j]) for p, j in order])  # noqa: E731
        self._a, self._b, self._c, self._d, self._ir, self._if = (
            rows(name) for name in ("_a", "_b", "_c", "_d", "_ir", "_if"))
        self._peak_one = np.stack([np.stack([wide(parts[p]._peak_one[i][j]) for p, j in order])
                                   for i in (0, 1)])
        # Inputs are clipped to [lo, hi]: shoulders' infinite ends made finite (no
        # errstate per call), and the clip by maximum/minimum (equal to the bit to
        # the comparisons when no bound is zero: no -0.0 / +0.0 choice).
        lo_r, hi_r = self.lo.reshape(2, -1)[self._part_of_row], self.hi.reshape(2, -1)[self._part_of_row]
        self._a, self._d, self._finite = _finite_shoulders(lo_r, hi_r, self._a, self._b,
                                                           self._c, self._d)
        self._clip_minmax = bool(np.all(self.lo != 0.0) and np.all(self.hi != 0.0))
        self._steps: list[tuple[int, int]] = []      # (first row, part; -1: both parts)
        r = 0
        while r < len(order):
            both = r + 1 < len(order) and order[r + 1][1] == order[r][1]
            self._steps.append((r, -1 if both else order[r][0]))
            r += 2 if both else 1

    def __call__(self, x1, x2):
        x = np.concatenate([x1, x2])
        if self._clip_minmax:
            np.minimum(np.maximum(x, self.lo, out=x), self.hi, out=x)
        else:
            x = np.where(x < self.lo, self.lo, np.where(x > self.hi, self.hi, x))
        xr = x.reshape(2, -1)[self._part_of_row]
        m = (_mu_finite if self._finite else _mu)(xr, self._a, self._b, self._c, self._d,
                                                  self._ir, self._if)
        mp = m * self._peak_one                      # (2, k1 + k2, N): m * peak and m
        acc = 0.0 + mp[:, 0:2]                       # (2, 2, N): (num, den) x (first, second)
        for r, p in self._steps[1:]:
            if p < 0:
                acc = acc + mp[:, r:r + 2]
            else:
                acc[:, p] = acc[:, p] + mp[:, r]
        y = acc[0] / acc[1]
        return y[0], y[1]
