"""Parameter specifications: one definition of every parameter's default, unit,
range and meaning, shared by the ROS-free cores and the ROS parameter layer.

A parameter dataclass declares each field with :func:`param`; its
``__post_init__`` calls :func:`validate`. The ROS layer
(``quad_sim.ros.params``) turns the same metadata into
``ParameterDescriptor`` ranges, so a range is written once.

Example::

    @dataclasses.dataclass(frozen=True)
    class Foo:
        mass_kg: float = param(4.0, unit="kg", doc="vehicle mass", low=0.01)

        def __post_init__(self):
            validate(self)
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from typing import Any, Mapping, Optional, Sequence, Type, TypeVar

T = TypeVar("T")

_META_KEY = "spec"


@dataclasses.dataclass(frozen=True)
class ParamMeta:
    """What a parameter means and which values it may take."""

    unit: str  # SI unit, "" for dimensionless, "-" for non-physical
    doc: str
    low: Optional[float] = None  # inclusive lower bound (exclusive with low_open)
    high: Optional[float] = None  # inclusive upper bound
    choices: Optional[Sequence[Any]] = None  # allowed values (strings, ...)
    low_open: bool = False  # the lower bound itself is refused: (low, high]

    def below(self, value: float) -> bool:
        """True if ``value`` is under the lower bound (or on it, when it is open)."""
        if self.low is None:
            return False
        return value <= self.low if self.low_open else value < self.low

    def range_text(self, default: Any = None) -> str:
        """The allowed values in words; ``default`` tells booleans and strings apart."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if isinstance(default, bool):
            return "true or false"
        if isinstance(default, str):
            return "any text"
        unit = f" {self.unit}" if self.unit not in ("", "-") else ""
        if isinstance(default, tuple) and self.low is None and self.high is None:
            return "finite numbers" + (f" in{unit}" if unit else "")
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "+inf" if self.high is None else f"{self.high:g}"
        text = ("(" if self.low_open else "[") + f"{lo}, {hi}]" + unit
        return f"each in {text}" if isinstance(default, tuple) else text


def param(default: Any, *, unit: str, doc: str, low: Optional[float] = None,
          high: Optional[float] = None, choices: Optional[Sequence[Any]] = None,
          low_open: bool = False) -> Any:
    """A dataclass field carrying its unit, documentation and allowed range
    (``low_open``: ``low`` itself is not allowed)."""
    meta = ParamMeta(unit=unit, doc=doc, low=low, high=high, choices=choices, low_open=low_open)
    if isinstance(default, (list, tuple)):
        value = tuple(default)
        return dataclasses.field(default_factory=lambda: value, metadata={_META_KEY: meta})
    return dataclasses.field(default=default, metadata={_META_KEY: meta})


def meta_of(field: dataclasses.Field) -> Optional[ParamMeta]:
    return field.metadata.get(_META_KEY)


def specs(cls_or_obj: Any) -> dict[str, tuple[dataclasses.Field, ParamMeta]]:
    """Name -> (field, metadata) for every field declared with :func:`param`."""
    out = {}
    for f in dataclasses.fields(cls_or_obj):
        m = meta_of(f)
        if m is not None:
            out[f.name] = (f, m)
    return out


def default_of(field: dataclasses.Field) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    return field.default_factory()  # type: ignore[operator]  # MISSING when no default


def check_value(name: str, value: Any, meta: ParamMeta, default: Any) -> None:
    """Raise ValueError naming ``name`` if ``value`` is of the wrong kind or range."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"parameter '{name}': expected true/false, got {value!r}")
        return
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f"parameter '{name}': expected a string, got {value!r}")
    elif isinstance(default, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"parameter '{name}': expected a number [{meta.unit}], got {value!r}")
        if isinstance(default, int) and not isinstance(default, bool) and not isinstance(value, int):
            raise ValueError(f"parameter '{name}': expected an integer, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"parameter '{name}': must be finite, got {value!r}")
        if meta.below(value) or (meta.high is not None and value > meta.high):
            raise ValueError(f"parameter '{name}' = {value!r} is outside its range {meta.range_text()}")
    elif isinstance(default, tuple):
        _check_list(name, value, meta)
    if meta.choices is not None and value not in meta.choices:
        raise ValueError(f"parameter '{name}' = {value!r} is not {meta.range_text()}")


def _check_list(name: str, value: Any, meta: ParamMeta) -> None:
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
        raise ValueError(f"parameter '{name}': expected a list, got {value!r}")
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"parameter '{name}'[{i}]: expected a finite number, got {v!r}")
        if meta.below(v) or (meta.high is not None and v > meta.high):
            raise ValueError(
                f"parameter '{name}'[{i}] = {v!r} is outside its range {meta.range_text()}")


def validate(obj: Any) -> None:
    """Check every :func:`param` field of a dataclass instance against its range."""
    for name, (f, m) in specs(obj).items():
        check_value(name, getattr(obj, name), m, default_of(f))


class _Unset:
    """The type of :data:`UNSET` (one instance; a copy or a pickle is the same one)."""

    def __repr__(self) -> str:
        return "[] (no value to rcl)"

    def __reduce__(self) -> str:
        return "UNSET"


#: A parameter given without a value: rcl reads an empty list (``x: []``) in a
#: params file as PARAMETER_NOT_SET, not as an empty array, and the suite's
#: params reader (quad_sim.params_yaml) reads it alike. :func:`resolve_unset`
#: says what a parameter then gets.
UNSET = _Unset()


def resolve_unset(name: str, value: Any, default: Any) -> Any:
    """``value``, or for :data:`UNSET` the parameter's default if that is the
    empty list (``[]`` then means what it says: the breakpoints' default).
    A parameter whose default is anything else refuses it with ValueError
    naming it: an empty list cannot stand for its value to rcl."""
    if value is not UNSET:
        return value
    if isinstance(default, tuple) and not default:
        return default
    what = "its list of values" if isinstance(default, tuple) else "a value"
    raise ValueError(f"parameter '{name}': [] is no value to rcl (an empty list in a params "
                     f"file reads as unset); give {what}, or leave '{name}' out for its "
                     f"default {list(default) if isinstance(default, tuple) else default!r}")


def from_mapping(cls: Type[T], values: Mapping[str, Any], *, strict: bool = True) -> T:
    """Build ``cls`` from a mapping such as a YAML section.

    Unknown keys raise ValueError (with the closest known name) when ``strict``,
    and are ignored otherwise. Values are range-checked by the class itself;
    :data:`UNSET` (a params file's ``[]``) is resolved by :func:`resolve_unset`.
    """
    known = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]  # a dataclass
    unknown = [k for k in values if k not in known]
    if unknown and strict:
        raise ValueError(unknown_name_message(unknown[0], known))
    declared = specs(cls)
    kwargs = {}
    for k, v in values.items():
        if k not in known:
            continue
        if k in declared:
            v = resolve_unset(k, v, default_of(declared[k][0]))
        kwargs[k] = tuple(v) if isinstance(v, list) else v
    return cls(**kwargs)


def unknown_name_message(name: str, known: Sequence[str] | set[str]) -> str:
    close = difflib.get_close_matches(name, sorted(known), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown parameter '{name}'{hint}"


# ------------------------------------------------------------------ node parameters
#: Parameters every ROS node accepts that no spec declares (rclpy's own).
NODE_ALWAYS_KNOWN = frozenset({"use_sim_time", "start_type_description_service"})


def py_value(value: Any) -> Any:
    """A parameter value as the specs hold it: sequences (YAML lists, ROS arrays) as tuples."""
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        return tuple(value)
    return value


def with_prefix(message: str, prefix: str) -> str:
    """``message`` of a spec class with the parameter named as the node names it."""
    if prefix and "parameter '" in message:
        return message.replace("parameter '", "parameter '" + prefix, 1)
    return message


@dataclasses.dataclass(frozen=True)
class NodeSpec:
    """The parameters of one node: its groups (name -> (spec class, prefix);
    parameter names are ``prefix + field``), the fields that cannot change
    after start-up, and the spec classes whose names it accepts without
    declaring them (the vehicle section that a params file gives every node).

    The ROS layer declares the node's parameters from it
    (``quad_sim.ros.params``), and :meth:`build` validates a set of values
    without ROS, with the same messages (the headless path and the tests).
    """

    name: str
    groups: Mapping[str, tuple[type, str]]
    read_only: tuple[str, ...] = ()
    accepts: tuple[type, ...] = ()

    def names(self) -> dict[str, tuple[str, str]]:
        """Parameter name -> (group, field) of every declared parameter."""
        return {prefix + f: (group, f) for group, (cls, prefix) in self.groups.items()
                for f in specs(cls)}

    def known(self) -> set[str]:
        return (set(self.names()) | set(NODE_ALWAYS_KNOWN)
                | {f for cls in self.accepts for f in specs(cls)})

    def build_group(self, group: str, values: Mapping[str, Any]) -> Any:
        """The group's instance from ``values`` (parameter name -> value; a
        missing name takes its default, :data:`UNSET` as :func:`resolve_unset`
        says). ValueError names the parameter."""
        cls, prefix = self.groups[group]
        kwargs = {}
        try:
            for field_name, (f, _) in specs(cls).items():
                name = prefix + field_name
                kwargs[field_name] = (py_value(resolve_unset(field_name, values[name], default_of(f)))
                                      if name in values else default_of(f))
            return cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise ValueError(with_prefix(str(exc), prefix)) from None

    def check_names(self, names: Sequence[str] | set[str]) -> None:
        """ValueError for the first name the node does not know (with the closest one)."""
        known = self.known()
        for name in names:
            if name in known or name.startswith("qos_overrides."):
                continue
            raise ValueError(unknown_name_message(name, known) + f" for node '{self.name}'")

    def build(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Every group's instance from ``values``, checked as the node checks
        its parameters at start-up: each group's values, then the names."""
        out = {group: self.build_group(group, values) for group in self.groups}
        self.check_names(list(values))
        return out
