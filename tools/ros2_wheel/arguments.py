"""Argument types of ``ros2``'s verbs (imported without rclpy).

Each type is a callable with ``allowed``, the words of what it takes:
argparse calls it on the text given and, for anything else, prints its
one-line error naming the argument, the value and ``allowed`` (``ros2 topic
pub: error: argument -r/--rate: invalid value: '0' (a number in [0.001,
1e+06] Hz)``) and exits with status 2, before any node is made.
docs/arguments.md is generated from them (tools/argument_table.py). The
suite's tools have the same kind of types in fuzzy_hover_control.mission.
arguments; this package stays importable without the suite.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from typing import Callable, Optional, Sequence

__all__ = ["ArgType", "int_in", "number_in", "text", "ros_name", "interface_type", "package",
           "yaml_text", "parameter_value",
           "readable_file", "without_value"]


class ArgType:
    """An argparse type: ``convert(text)`` gives the value or raises ValueError."""

    def __init__(self, allowed: str, convert: Callable[[str], object]) -> None:
        self.allowed = allowed
        self._convert = convert
        self.__name__ = allowed   # argparse names a type by it in some messages
        self.edges: tuple = ()   # the values at and just past its bounds (for tests)

    def __call__(self, value: str):
        try:
            return self._convert(value)
        except (ValueError, OverflowError):
            raise argparse.ArgumentTypeError(f"invalid value: {value!r} ({self.allowed})") from None

    def __repr__(self) -> str:
        return f"ArgType({self.allowed!r})"


def int_in(low: int, high: Optional[int] = None) -> ArgType:
    """An integer in [low, high] (no upper bound if ``high`` is None)."""
    allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"

    def convert(value: str) -> int:
        number = int(value)
        if number < low or (high is not None and number > high):
            raise ValueError
        return number
    kind = ArgType(allowed, convert)
    kind.edges = (low - 1, low, low + 1) + ((high - 1, high, high + 1) if high is not None else ())
    return kind


def number_in(low: float, high: float, *, low_open: bool = False, unit: str = "") -> ArgType:
    """A finite number in [low, high], or (low, high] with ``low_open``."""
    allowed = (f"a number in {'(' if low_open else '['}{low:g}, {high:g}]"
               + (f" {unit}" if unit else ""))

    def convert(value: str) -> float:
        number = float(value)
        if not math.isfinite(number) or number > high or number < low or (low_open and number == low):
            raise ValueError
        return number
    kind = ArgType(allowed, convert)
    kind.edges = (low, high, low - 1e-9 * max(1.0, abs(low)), high * (1 + 1e-9) + 1e-12)
    return kind


def text(allowed: str, pattern: Optional[str] = None) -> ArgType:
    """Any non-empty text without NUL (matching ``pattern`` in full, if given)."""
    def convert(value: str) -> str:
        if not value or "\0" in value or (pattern is not None and not re.fullmatch(pattern, value)):
            raise ValueError
        return value
    return ArgType(allowed, convert)


_TOKEN = r"[A-Za-z_][A-Za-z0-9_]*"


def ros_name(what: str) -> ArgType:
    """A ROS topic, service or node name: words of letters, digits and _ (not
    starting with a digit) joined by /, optionally absolute (rcl's rules
    without the ``~`` and ``{}`` substitutions)."""
    return text(f"a ROS {what} name: words of letters, digits and _ (not starting with a digit) "
                "joined by /",
                rf"/?{_TOKEN}(?:/{_TOKEN})*")


#: An interface type: ``pkg/msg/Name`` (also ``srv``, ``action``) or ``pkg/Name``.
interface_type = text("an interface type, e.g. std_msgs/msg/String",
                      r"[A-Za-z_][A-Za-z0-9_]*/(?:(?:msg|srv|action)/)?[A-Za-z_][A-Za-z0-9_]*")
package = text("a package name: lower-case letters, digits and _, starting with a letter",
               r"[a-z][a-z0-9_]*")
yaml_text = text("YAML text, e.g. 'data: 1'")
parameter_value = ArgType("a parameter value in YAML, e.g. 1.5, true, [1, 2] or text", str)


def _readable(value: str) -> str:
    if not value or "\0" in value:
        raise ValueError
    try:
        with open(value, "rb"):   # proves it a readable file (also for root)
            pass
    except (OSError, ValueError):
        raise ValueError from None
    if not os.path.isfile(value):
        raise ValueError
    return value


readable_file = ArgType("a readable file", _readable)


def without_value(actions: Sequence[argparse.Action], args: argparse.Namespace) -> Optional[str]:
    """The option argparse left without its one value: ``--opt=--`` gives ``[]`` and
    never calls the type (Python's argparse drops a ``--`` value)."""
    for action in actions:
        if action.option_strings and action.nargs is None and getattr(args, action.dest, None) == []:
            return f"argument {'/'.join(action.option_strings)}: expected one value, got '--'"
    return None
