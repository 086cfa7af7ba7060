"""The vectorised twin of the height-defuzzified Mamdani engine (numpy).

:class:`BatchHeightMamdani` evaluates N systems of one shape at once, each
at its own input, from their public description
(:meth:`.mamdani.SisoMamdani.height_rules`); equal to calling each system.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from fuzzy_hover_control.fuzzy.mamdani import SisoMamdani

__all__ = ["BatchHeightMamdani"]


def _mu(x, a, b, c, d, inv_rise, inv_fall):
    """Vectorised ``MembershipFunction.mu`` (breakpoints may be +-inf)."""
    with np.errstate(invalid="ignore"):
        return np.where((x < a) | (x > d), 0.0,
                        np.where(x < b, (x - a) * inv_rise,
                                 np.where(x <= c, 1.0, (d - x) * inv_fall)))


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
        self.sets = [arr[2 + 7 * j: 9 + 7 * j] for j in range((arr.shape[0] - 2) // 7)]

    def __call__(self, x):
        x = np.where(x < self.lo, self.lo, np.where(x > self.hi, self.hi, x))
        num = 0.0
        den = 0.0
        for a, b, c, d, ir, if_, peak in self.sets:
            m = _mu(x, a, b, c, d, ir, if_)
            num = num + m * peak
            den = den + m
        return num / den
