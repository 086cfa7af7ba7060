"""ROS parameters declared from the cores' parameter specs.

Every parameter dataclass of a core (fields made with
:func:`quad_sim.spec.param`) becomes a set of ROS parameters with a
descriptor that carries its description, unit and range, so
``ros2 param describe`` shows what the code checks. Values arriving from a
params file or ``ros2 param set`` are checked by the dataclass itself, so the
same rule applies everywhere and a refused value changes nothing.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import Any, Callable, Optional

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange,
                                ParameterDescriptor, SetParametersResult)
from rclpy.node import Node
from rclpy.parameter import Parameter

from quad_sim import spec


class ConfigError(Exception):
    """A configuration problem found at start-up: the node exits with it."""


def _descriptor(name: str, meta: spec.ParamMeta, default: Any, read_only: bool) -> ParameterDescriptor:
    unit = f" [{meta.unit}]" if meta.unit not in ("", "-") else ""
    d = ParameterDescriptor(name=name, description=f"{meta.doc}{unit}; range {meta.range_text(default)}",
                            read_only=read_only, dynamic_typing=True)
    if (isinstance(default, float) and meta.low is not None and meta.high is not None
            and not meta.low_open):   # a ROS range is closed; an open one is checked by the spec
        d.floating_point_range = [FloatingPointRange(from_value=float(meta.low),
                                                     to_value=float(meta.high), step=0.0)]
    elif (isinstance(default, int) and not isinstance(default, bool)
          and meta.low is not None and meta.high is not None):
        d.integer_range = [IntegerRange(from_value=int(meta.low), to_value=int(meta.high), step=0)]
    if meta.choices is not None:
        d.additional_constraints = "one of: " + ", ".join(str(c) for c in meta.choices)
    return d


def _ros_value(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


class SpecParameters:
    """Declares one or more parameter dataclasses on a node and keeps them valid.

    Args:
        node: the node.
        node_spec: its groups, read-only fields and accepted names
            (:class:`quad_sim.spec.NodeSpec`, which also validates a params
            file without ROS, with the same messages).
        on_change: called with the name of a group and its new validated
            instance after a runtime change was accepted.

    Start-up problems (wrong type, out of range, a name no group declares)
    raise :class:`ConfigError` naming the parameter.
    """

    def __init__(self, node: Node, node_spec: spec.NodeSpec, *,
                 on_change: Optional[Callable[[str, Any], None]] = None) -> None:
        self._node = node
        self._spec = node_spec
        self._on_change = on_change
        self._read_only = set(node_spec.read_only)
        self.values: dict[str, Any] = {}
        self._names = node_spec.names()  # ros name -> (group, field)
        # The params files' values, checked first by the spec itself: the same
        # check and the same message as without ROS (NodeSpec.build, used by
        # the headless runs), before rclpy checks the descriptors' ranges.
        # rcl sets a parameter given as [] without a value (NOT_SET): the spec
        # says what it gets (spec.resolve_unset), and it is declared with that.
        overrides = getattr(node, "_parameter_overrides", {}) or {}
        unset = {name for name, p in overrides.items() if p.type_ == Parameter.Type.NOT_SET}
        try:
            node_spec.build({name: spec.UNSET if name in unset else p.value
                             for name, p in overrides.items()})
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        for group, (cls, prefix) in node_spec.groups.items():
            for field_name, (f, meta) in spec.specs(cls).items():
                ros_name = prefix + field_name
                default = spec.default_of(f)
                try:
                    node.declare_parameter(ros_name, _ros_value(default),
                                           _descriptor(ros_name, meta, default,
                                                       field_name in self._read_only),
                                           ignore_override=ros_name in unset)
                except Exception as exc:  # rclpy raises several types here
                    raise ConfigError(f"parameter '{ros_name}': {exc}") from None
            self.values[group] = self._build(group)
        node.add_on_set_parameters_callback(self._on_set)

    def _build(self, group: str, overrides: Optional[dict[str, Any]] = None) -> Any:
        _, prefix = self._spec.groups[group]
        values = {name: self._node.get_parameter(name).value
                  for name, (g, _) in self._names.items() if g == group}
        values.update(overrides or {})
        try:
            return self._spec.build_group(group, values)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        touched: dict[str, dict[str, Any]] = {}
        for p in params:
            if p.name not in self._names:
                continue
            group, field_name = self._names[p.name]
            if field_name in self._read_only:
                return SetParametersResult(successful=False,
                                           reason=f"parameter '{p.name}' is read-only after start-up")
            touched.setdefault(group, {})[p.name] = spec.py_value(p.value)
        candidates = {}
        for group, overrides in touched.items():
            try:
                candidates[group] = self._build(group, overrides)
            except ConfigError as exc:
                self._node.get_logger().warning(f"refused parameter change: {exc}")
                return SetParametersResult(successful=False, reason=str(exc))
        for group, value in candidates.items():
            self.values[group] = value
            self._node.get_logger().info(f"parameters changed: {', '.join(sorted(touched[group]))}")
            if self._on_change is not None:
                self._on_change(group, value)
        return SetParametersResult(successful=True)


def fields_of(instance: Any) -> dict[str, Any]:
    return {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance)}


def exit_on_config_error(node_name: str, exc: Exception) -> None:
    """Print the one line that names the problem and leave with status 2."""
    print(f"[{node_name}] configuration error: {exc}", file=sys.stderr, flush=True)
