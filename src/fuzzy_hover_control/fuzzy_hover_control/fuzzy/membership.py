"""Piecewise-linear membership functions defined by breakpoints.

Every set is stored as a trapezoid ``(a, b, c, d)``: membership rises from 0
at ``a`` to 1 at ``b``, stays 1 up to ``c`` and falls to 0 at ``d``. The
shoulders use infinite corners: ``DownLinear(a, b)`` is ``(-inf, -inf, a, b)``
and ``UpLinear(a, b)`` is ``(a, b, +inf, +inf)``; a ``Triangle(a, b, c)`` is
``(a, b, b, c)``. Breakpoints are in the unit of the set's variable (m, m/s,
rad/s, ...). Vertical edges (``a == b`` or ``c == d``) are allowed; at the
jump point itself the membership is 1.

``mu(x)`` is the fast scalar evaluation used in the control loop;
``polygon(lo, hi)`` gives the exact piecewise-linear graph over a universe
for analytic centroids; ``peak(lo, hi)`` is the centre of the plateau inside
the universe (the apex for a triangle) used by the height defuzzifier.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

__all__ = ["MembershipFunction", "DownLinear", "Triangle", "UpLinear", "Trapezoid",
           "make_set", "SHAPES"]

_INF = math.inf


class MembershipFunction:
    """A trapezoidal membership function ``(a, b, c, d)`` (see the module doc)."""

    __slots__ = ("name", "a", "b", "c", "d", "_inv_rise", "_inv_fall")
    shape = "trapezoid"

    def __init__(self, name: str, a: float, b: float, c: float, d: float) -> None:
        self.name = str(name)
        self.a, self.b, self.c, self.d = float(a), float(b), float(c), float(d)
        if not (self.a <= self.b <= self.c <= self.d):
            raise ValueError(f"fuzzy set '{self.name}' ({self.shape}): breakpoints must be "
                             f"ordered, got {self.points}")
        if not self.a < self.d:
            raise ValueError(f"fuzzy set '{self.name}' ({self.shape}): support is empty "
                             f"(first and last breakpoint equal), got {self.points}")
        rise = self.b - self.a
        fall = self.d - self.c
        self._inv_rise = 1.0 / rise if 0.0 < rise < _INF else 0.0
        self._inv_fall = 1.0 / fall if 0.0 < fall < _INF else 0.0

    @property
    def points(self) -> tuple[float, ...]:
        """The breakpoints as given to the constructor (variable's unit)."""
        return (self.a, self.b, self.c, self.d)

    @property
    def rise_slope(self) -> float:
        """1 / (b - a): the membership's slope on the rising edge (0 if vertical or absent)."""
        return self._inv_rise

    @property
    def fall_slope(self) -> float:
        """1 / (d - c): the membership's slope on the falling edge, as a positive number."""
        return self._inv_fall

    def mu(self, x: float) -> float:
        """Membership degree in [0, 1] of the scalar ``x``."""
        if x < self.a or x > self.d:
            return 0.0
        if x < self.b:
            return (x - self.a) * self._inv_rise
        if x <= self.c:
            return 1.0
        return (self.d - x) * self._inv_fall

    __call__ = mu

    def polygon(self, lo: float, hi: float) -> list[tuple[float, float]]:
        """Vertices ``(x, mu)`` of the graph over ``[lo, hi]``, sorted by x.

        Starts at ``lo`` and ends at ``hi``; a vertical edge appears as two
        vertices with the same x. Linear interpolation between consecutive
        vertices reproduces :meth:`mu` exactly (except on the jump itself).
        """
        if not lo < hi:
            raise ValueError(f"universe [{lo}, {hi}] is empty")
        out = [(lo, self.mu(lo))]
        for x, y in ((self.a, 0.0), (self.b, 1.0), (self.c, 1.0), (self.d, 0.0)):
            if lo < x < hi and (x, y) != out[-1]:
                out.append((x, y))
        out.append((hi, self.mu(hi)))
        return out

    def peak(self, lo: float = -_INF, hi: float = _INF) -> float:
        """Centre of the plateau (mu = 1) intersected with ``[lo, hi]``.

        The apex of a triangle; for a shoulder, the middle of the part of its
        plateau inside the universe (``DownLinear(-S, 0)`` over ``[-S, S]``
        peaks at ``-S``). Raises ValueError if the plateau lies outside.
        """
        left, right = max(self.b, lo), min(self.c, hi)
        if left > right or not (math.isfinite(left) and math.isfinite(right)):
            raise ValueError(f"fuzzy set '{self.name}': plateau [{self.b}, {self.c}] does not "
                             f"meet the universe [{lo}, {hi}]")
        return 0.5 * (left + right)

    def trapezoid_in(self, lo: float, hi: float):
        """``(a, b, c, d)`` with shoulders cut to the universe, if the set is an
        ordinary trapezoid inside ``[lo, hi]`` (membership 0 or a full plateau
        at each end); None otherwise."""
        a, b, c, d = self.a, self.b, self.c, self.d
        if a == -_INF:
            if c < lo:
                return None
            a = b = lo
        if d == _INF:
            if b > hi:
                return None
            c = d = hi
        if a < lo or d > hi:
            return None
        return (a, b, c, d)

    def __repr__(self) -> str:
        pts = ", ".join(f"{p:g}" for p in self.points)
        return f"{type(self).__name__}({self.name!r}, {pts})"


class Trapezoid(MembershipFunction):
    """0 below ``a``, rising to 1 at ``b``, 1 up to ``c``, falling to 0 at ``d``."""

    __slots__ = ()
    shape = "trapezoid"

    def __init__(self, name: str, a: float, b: float, c: float, d: float) -> None:
        _check_finite(name, self.shape, (a, b, c, d))
        super().__init__(name, a, b, c, d)


class Triangle(MembershipFunction):
    """0 below ``a``, rising to 1 at the apex ``b``, falling to 0 at ``c``."""

    __slots__ = ()
    shape = "triangle"

    def __init__(self, name: str, a: float, b: float, c: float) -> None:
        _check_finite(name, self.shape, (a, b, c))
        super().__init__(name, a, b, b, c)

    @property
    def points(self) -> tuple[float, ...]:
        return (self.a, self.b, self.d)


class DownLinear(MembershipFunction):
    """1 below ``a``, falling linearly to 0 at ``b`` (a left shoulder)."""

    __slots__ = ()
    shape = "down_linear"

    def __init__(self, name: str, a: float, b: float) -> None:
        _check_finite(name, self.shape, (a, b))
        if not a < b:
            raise ValueError(f"fuzzy set '{name}' (down_linear): breakpoints must be strictly "
                             f"increasing, got {(a, b)}")
        super().__init__(name, -_INF, -_INF, a, b)

    @property
    def points(self) -> tuple[float, ...]:
        return (self.c, self.d)


class UpLinear(MembershipFunction):
    """0 below ``a``, rising linearly to 1 at ``b`` and staying 1 (right shoulder)."""

    __slots__ = ()
    shape = "up_linear"

    def __init__(self, name: str, a: float, b: float) -> None:
        _check_finite(name, self.shape, (a, b))
        if not a < b:
            raise ValueError(f"fuzzy set '{name}' (up_linear): breakpoints must be strictly "
                             f"increasing, got {(a, b)}")
        super().__init__(name, a, b, _INF, _INF)

    @property
    def points(self) -> tuple[float, ...]:
        return (self.a, self.b)


SHAPES = {"down_linear": (DownLinear, 2), "triangle": (Triangle, 3),
          "up_linear": (UpLinear, 2), "trapezoid": (Trapezoid, 4)}


def _check_finite(name: str, shape: str, points: Sequence[Any]) -> list[float]:
    out = []
    for p in points:
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not math.isfinite(p):
            raise ValueError(f"fuzzy set '{name}' ({shape}): breakpoints must be finite numbers, "
                             f"got {list(points)!r}")
        out.append(float(p))
    return out


def make_set(spec: Mapping[str, Any]) -> MembershipFunction:
    """Build a set from a YAML-like mapping.

    Example: ``{"name": "NS", "shape": "down_linear", "points": [-15, 0]}``.
    ``shape`` is one of ``down_linear`` (2 points), ``triangle`` (3),
    ``up_linear`` (2), ``trapezoid`` (4). Raises ValueError naming the set.
    """
    if not isinstance(spec, Mapping):
        raise ValueError(f"fuzzy set spec must be a mapping, got {spec!r}")
    unknown = set(spec) - {"name", "shape", "points"}
    name = spec.get("name")
    if not isinstance(name, str) or not name:
        raise ValueError(f"fuzzy set spec {dict(spec)!r}: 'name' must be a non-empty string")
    if unknown:
        raise ValueError(f"fuzzy set '{name}': unknown keys {sorted(unknown)}")
    shape = spec.get("shape")
    if shape not in SHAPES:
        raise ValueError(f"fuzzy set '{name}': shape {shape!r} is not one of {sorted(SHAPES)}")
    cls, n = SHAPES[shape]
    points = spec.get("points")
    if isinstance(points, (str, bytes)) or not isinstance(points, Sequence) or len(points) != n:
        raise ValueError(f"fuzzy set '{name}' ({shape}): expected {n} breakpoints, "
                         f"got {points!r}")
    return cls(name, *_check_finite(name, shape, points))
