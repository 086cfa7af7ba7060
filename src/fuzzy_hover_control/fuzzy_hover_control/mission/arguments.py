"""Argument types and rules of the suite's command-line tools.

``hover_bringup``, ``hover_tune``, ``hover_results`` and ``hover_record``
build their parsers from these. Each type is a callable with ``allowed``,
the words of what it takes: argparse calls it on the text given and, for
anything else, prints its one-line error naming the argument, the value and
``allowed`` (``hover_tune: error: argument --draws: invalid value: '0' (an
integer >= 1)``) and exits with status 2. A :class:`Together` rule refuses
values that make no sense together the same way, after parsing. The types
only look: nothing is created, and nothing is opened for writing, so a
refused command line has changed nothing. docs/arguments.md is generated
from the parsers' types and rules (tools/argument_table.py).

Standard library only; in ``mission`` rather than ``cli`` because
``hover_record``'s parser (mission.recorder) uses it and nothing imports the
command-line layer.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, NoReturn, Optional, Sequence

__all__ = ["Parser", "ArgType", "Refused", "Together", "int_in", "number_in", "text", "readable_file",
           "writable_dir", "writable_file", "or_default", "ros_namespace", "check_together", "given",
           "without_value"]


class Parser(argparse.ArgumentParser):
    """argparse's parser whose refusal is one line, ``prog: error: message``, exit
    status 2, without the usage block before it (``--help`` shows the usage): every
    bad start of the suite's tools is one line."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


class Refused(ValueError):
    """A value a type refuses, with the reason said after ``allowed``."""


class ArgType:
    """An argparse type: ``convert(text)`` gives the value or raises ValueError
    (the reason of a :class:`Refused` or an OSError is said after ``allowed``)."""

    def __init__(self, allowed: str, convert: Callable[[str], object]) -> None:
        self.allowed = allowed
        self._convert = convert
        self.__name__ = allowed   # argparse names a type by it in some messages
        self.edges: tuple = ()   # the values at and just past its bounds (for tests)

    def __call__(self, text: str):
        try:
            return self._convert(text)
        except (ValueError, OverflowError, OSError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) else str(exc)
            why = f": {reason}" if isinstance(exc, (Refused, OSError)) and reason else ""
            raise argparse.ArgumentTypeError(
                f"invalid value: {text!r} ({self.allowed}{why})") from None

    def __repr__(self) -> str:
        return f"ArgType({self.allowed!r})"


def int_in(low: int, high: Optional[int] = None) -> ArgType:
    """An integer in [low, high] (no upper bound if ``high`` is None)."""
    allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"

    def convert(text: str) -> int:
        value = int(text)
        if value < low or (high is not None and value > high):
            raise ValueError
        return value
    kind = ArgType(allowed, convert)
    kind.edges = (low - 1, low, low + 1) + ((high - 1, high, high + 1) if high is not None else ())
    return kind


def number_in(low: float, high: float, *, low_open: bool = False, unit: str = "") -> ArgType:
    """A finite number in [low, high], or (low, high] with ``low_open``; NaN and
    infinities are refused."""
    allowed = (f"a number in {'(' if low_open else '['}{low:g}, {high:g}]"
               + (f" {unit}" if unit else ""))

    def convert(text: str) -> float:
        value = float(text)
        if not math.isfinite(value) or value > high or value < low or (low_open and value == low):
            raise ValueError
        return value
    kind = ArgType(allowed, convert)
    kind.edges = (low, high, low - 1e-9 * max(1.0, abs(low)), high * (1 + 1e-9) + 1e-12)
    return kind


def text(allowed: str, pattern: Optional[str] = None) -> ArgType:
    """Any non-empty printable text (matching ``pattern`` in full, if given): a control
    character would split or garble the one-line messages that quote it."""
    def convert(value: str) -> str:
        if not value.isprintable() or not value or (pattern is not None
                                                    and not re.fullmatch(pattern, value)):
            raise ValueError
        return value
    return ArgType(allowed, convert)


def _path(value: str) -> Path:
    if not value or not value.isprintable():
        raise ValueError
    return Path(value)


def _readable(value: str) -> Path:
    path = _path(value)
    if not path.exists():
        raise Refused("no such file")
    if not path.is_file():
        raise Refused("not a file")
    with open(path, "rb"):   # proves it readable (also for root, whom os.access lets through)
        pass
    return path


def _nearest_existing(path: Path) -> Path:
    """The path itself or its nearest ancestor that exists."""
    for candidate in (path, *path.absolute().parents):
        if candidate.exists():
            return candidate
    return Path("/")


def _can_write_in(folder: Path) -> None:
    existing = _nearest_existing(folder)
    if not existing.is_dir():
        raise Refused(f"{existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise Refused(f"{existing} is not writable")


def _writable_dir(value: str) -> Path:
    path = _path(value)
    _can_write_in(path)
    return path


def _writable_file(value: str) -> Path:
    path = _path(value)
    if path.is_dir():
        raise Refused("it is a folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise Refused("not writable")
    _can_write_in(path.parent)
    return path


readable_file = ArgType("a readable file", _readable)
writable_dir = ArgType("a folder that is writable or can be made", _writable_dir)
writable_file = ArgType("a file to write, in a folder that is writable or can be made",
                        _writable_file)


def or_default(kind: ArgType, default: str) -> ArgType:
    """``kind``, or '' for ``default`` (an optional value such as ``--record [MCAP]``,
    whose const argparse passes through the type too)."""
    return ArgType(f"{kind.allowed}; none: {default}", lambda v: "" if v == "" else kind(v))

_TOKEN = r"[A-Za-z_][A-Za-z0-9_]*"


def _namespace(value: str) -> str:
    """'' (none) or a relative ROS namespace; a leading '/' is dropped."""
    bare = value[1:] if value.startswith("/") else value
    if bare and (len(bare) > 200 or not re.fullmatch(rf"{_TOKEN}(/{_TOKEN})*", bare)):
        raise ValueError
    return bare


ros_namespace = ArgType("a ROS namespace: words of letters, digits and _ (not starting with a "
                        "digit) joined by /, at most 200 characters; empty for none", _namespace)


def given(argv: Sequence[str], option: str) -> bool:
    """Whether ``option`` is on the command line (``--opt V`` or ``--opt=V``)."""
    return any(a == option or a.startswith(option + "=") for a in argv)


@dataclass(frozen=True)
class Together:
    """A rule over several arguments: ``text`` for docs/arguments.md, and
    ``broken(args, argv)``, the error line when the command line breaks it."""

    text: str
    broken: Callable[[argparse.Namespace, Sequence[str]], Optional[str]]


def without_value(actions: Sequence[argparse.Action], args: argparse.Namespace) -> Optional[str]:
    """The option argparse left without its one value: ``--opt=--`` gives ``[]`` and
    never calls the type (Python's argparse drops a ``--`` value)."""
    for action in actions:
        if action.option_strings and action.nargs is None:
            value = getattr(args, action.dest, None)
            values = (value or []) if isinstance(action, argparse._AppendAction) else [value]
            if any(v == [] for v in values):
                return f"argument {'/'.join(action.option_strings)}: expected one value, got '--'"
    return None


def check_together(ap: argparse.ArgumentParser, args: argparse.Namespace,
                   argv: Sequence[str], rules: Sequence[Together]) -> None:
    """``ap.error`` (one line, exit status 2) for an option left without its value,
    then for the first rule broken."""
    missing = without_value(ap._actions, args)
    if missing is not None:
        ap.error(missing)
    for rule in rules:
        problem = rule.broken(args, argv)
        if problem is not None:
            ap.error(problem)
