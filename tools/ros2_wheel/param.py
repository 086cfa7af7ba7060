"""``ros2 param``: list, get, set, describe, dump, load, through the node's parameter services."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import yaml

from rcl_interfaces.msg import Parameter, ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.node import Node
from rclpy.parameter import (get_parameter_value, parameter_dict_from_yaml_file,
                             parameter_value_to_python)

from ros2_wheel.convert import dump_yaml
from ros2_wheel.graph import (AS_ROS2CLI, CommandError, absolute, call_service, command_node,
                              find_node)
from ros2_wheel.verbs import VERBS as ALL_VERBS
from ros2_wheel import arguments

VERBS = ALL_VERBS["param"]
SERVICE_WAIT_S = 5.0
NODE_WAIT_S = 5.0

_LABELS = {
    ParameterType.PARAMETER_BOOL: ("Boolean value is:", "bool_value"),
    ParameterType.PARAMETER_INTEGER: ("Integer value is:", "integer_value"),
    ParameterType.PARAMETER_DOUBLE: ("Double value is:", "double_value"),
    ParameterType.PARAMETER_STRING: ("String value is:", "string_value"),
    ParameterType.PARAMETER_BYTE_ARRAY: ("Byte values are:", "byte_array_value"),
    ParameterType.PARAMETER_BOOL_ARRAY: ("Boolean values are:", "bool_array_value"),
    ParameterType.PARAMETER_INTEGER_ARRAY: ("Integer values are:", "integer_array_value"),
    ParameterType.PARAMETER_DOUBLE_ARRAY: ("Double values are:", "double_array_value"),
    ParameterType.PARAMETER_STRING_ARRAY: ("String values are:", "string_array_value"),
}


#: A parameter name (or prefix): words joined by . or /, e.g. mass_kg, gains.kp
PARAMETER = arguments.text("a parameter name, e.g. mass_kg or gains.kp",
                           r"[A-Za-z_][A-Za-z0-9_]*(?:[./][A-Za-z_][A-Za-z0-9_]*)*")


def _node_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("node_name", type=arguments.ros_name("node"), help="Name of the ROS node")
    p.add_argument("--include-hidden-nodes", action="store_true",
                   help="Consider hidden nodes as well")
    p.add_argument("--timeout", metavar="N", type=arguments.int_in(1, 3600), default=1,
                   help="Wait for N seconds until node becomes available (default 1 sec)")


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    _node_arguments(p)
    p.add_argument("--param-prefixes", nargs="+", default=[], type=PARAMETER,
                   help="Only list parameters with the provided prefixes")
    p.set_defaults(run=run_list)

    p = sub.add_parser("get", help=VERBS["get"], description=VERBS["get"])
    _node_arguments(p)
    p.add_argument("parameter_name", type=PARAMETER, help="Name of the parameter")
    p.add_argument("--hide-type", action="store_true",
                   help="Hide the type information")
    p.set_defaults(run=run_get)

    p = sub.add_parser("set", help=VERBS["set"], description=VERBS["set"])
    _node_arguments(p)
    p.add_argument("parameter_name", type=PARAMETER, help="Name of the parameter")
    p.add_argument("value", type=arguments.parameter_value, help="Value of the parameter")
    p.set_defaults(run=run_set)

    p = sub.add_parser("describe", help=VERBS["describe"], description=VERBS["describe"])
    _node_arguments(p)
    p.add_argument("parameter_names", nargs="+", type=PARAMETER, help="Names of the parameters")
    p.set_defaults(run=run_describe)

    p = sub.add_parser("dump", help=VERBS["dump"], description=VERBS["dump"])
    _node_arguments(p)
    p.set_defaults(run=run_dump)

    p = sub.add_parser("load", help=VERBS["load"], description=VERBS["load"])
    _node_arguments(p)
    # read when loading, so a missing file is ros2cli's `cannot load FILE: ...` (exit 1)
    p.add_argument("parameter_file", type=arguments.text("a parameter file (read when loading)"),
                   help="Parameter file")
    p.add_argument("--no-use-wildcard", action="store_true",
                   help="Do not load parameters in the '/**' namespace into the node")
    p.set_defaults(run=run_load)


def _call(node: Node, srv_type: Any, service: str, request: Any) -> Any:
    client = node.create_client(srv_type, service)
    if not client.wait_for_service(timeout_sec=SERVICE_WAIT_S):
        raise CommandError(f"Wait for service timed out waiting for parameter services "
                           f"for node {service.rpartition('/')[0]}")
    future = call_service(node, client, request, resend=True)
    if future.result() is None:
        raise CommandError(f"Exception while calling service of node "
                           f"'{service.rpartition('/')[0]}': {future.exception()}")
    return future.result()


def _target(node: Node, args: argparse.Namespace) -> str:
    full = absolute(args.node_name)
    # No daemon knows the graph already: give discovery its few seconds (as ROS 2's
    # command line, graph.AS_ROS2CLI: --timeout alone).
    wait_s = float(args.timeout) if AS_ROS2CLI else max(float(args.timeout), NODE_WAIT_S)
    if not find_node(node, full, wait_s):
        raise CommandError("Node not found")
    return full


def list_names(node: Node, full: str, prefixes: list[str]) -> list[str]:
    request = ListParameters.Request(prefixes=prefixes)
    return sorted(_call(node, ListParameters, f"{full}/list_parameters", request).result.names)


def get_values(node: Node, full: str, names: list[str]) -> list[Any]:
    response = _call(node, GetParameters, f"{full}/get_parameters", GetParameters.Request(names=names))
    return list(response.values)


def run_list(args: argparse.Namespace) -> int:
    with command_node("param_list") as node:
        full = _target(node, args)
        for name in list_names(node, full, args.param_prefixes):
            print(f"  {name}")
    return 0


def run_get(args: argparse.Namespace) -> int:
    with command_node("param_get") as node:
        full = _target(node, args)
        values = get_values(node, full, [args.parameter_name])
    if not values or values[0].type == ParameterType.PARAMETER_NOT_SET:
        raise CommandError("Parameter not set")
    label, attr = _LABELS[values[0].type]
    value = getattr(values[0], attr)
    if hasattr(value, "tolist"):
        value = value.tolist()
    print(value if args.hide_type else f"{label} {value}")
    return 0


def run_set(args: argparse.Namespace) -> int:
    """A refusal is printed on stderr with the node's reason; the exit status is
    0 either way, as with the real command line."""
    with command_node("param_set") as node:
        full = _target(node, args)
        parameter = Parameter(name=args.parameter_name, value=get_parameter_value(args.value))
        response = _call(node, SetParameters, f"{full}/set_parameters",
                         SetParameters.Request(parameters=[parameter]))
    result = response.results[0]
    if result.successful:
        print("Set parameter successful" + (f": {result.reason}" if result.reason else ""))
    else:
        print("Setting parameter failed" + (f": {result.reason}" if result.reason else ""),
              file=sys.stderr)
    return 0


_TYPE_NAMES = {
    ParameterType.PARAMETER_BOOL: "boolean", ParameterType.PARAMETER_INTEGER: "integer",
    ParameterType.PARAMETER_DOUBLE: "double", ParameterType.PARAMETER_STRING: "string",
    ParameterType.PARAMETER_BYTE_ARRAY: "byte array",
    ParameterType.PARAMETER_BOOL_ARRAY: "boolean array",
    ParameterType.PARAMETER_INTEGER_ARRAY: "integer array",
    ParameterType.PARAMETER_DOUBLE_ARRAY: "double array",
    ParameterType.PARAMETER_STRING_ARRAY: "string array",
    ParameterType.PARAMETER_NOT_SET: "not set",
}


def describe_text(descriptor: Any) -> str:
    """The lines of one ParameterDescriptor, as the real command line prints them."""
    lines = [f"Parameter name: {descriptor.name}", f"  Type: {_TYPE_NAMES[descriptor.type]}"]
    if descriptor.description:
        lines.append(f"  Description: {descriptor.description}")
    lines.append("  Constraints:")
    if descriptor.read_only:
        lines.append("    Read only: true")
    ranges = list(descriptor.floating_point_range) + list(descriptor.integer_range)
    if ranges:
        lines += [f"    Min value: {ranges[0].from_value}", f"    Max value: {ranges[0].to_value}"]
        if ranges[0].step:
            lines.append(f"    Step: {ranges[0].step}")
    if descriptor.additional_constraints:
        lines.append(f"    Additional constraints: {descriptor.additional_constraints}")
    return "\n".join(lines)


def run_describe(args: argparse.Namespace) -> int:
    """A name the node has not declared prints nothing (the node answers no
    descriptor at all then), status 0, as with the real command line."""
    with command_node("param_describe") as node:
        full = _target(node, args)
        response = _call(node, DescribeParameters, f"{full}/describe_parameters",
                         DescribeParameters.Request(names=args.parameter_names))
    for descriptor in response.descriptors:
        print(describe_text(descriptor))
    return 0


def run_load(args: argparse.Namespace) -> int:
    """Every parameter of the file set on the node one by one; a line each, a
    refusal on stderr with the node's reason; status 0 either way. The file is
    read as the real command line reads it (rclpy's parameter_dict_from_yaml_file):
    every section of it, whichever node it names, and ``/**`` unless
    --no-use-wildcard, so give it a file of the node's own parameters."""
    try:
        parameters = list(parameter_dict_from_yaml_file(args.parameter_file,
                                                        not args.no_use_wildcard).values())
    except (OSError, RuntimeError, TypeError, AttributeError, ValueError, yaml.YAMLError) as exc:
        raise CommandError(f"cannot load {args.parameter_file}: {exc}") from None
    with command_node("param_load") as node:
        full = _target(node, args)
        response = _call(node, SetParameters, f"{full}/set_parameters",
                         SetParameters.Request(parameters=parameters))
    for parameter, result in zip(parameters, response.results):
        reason = f": {result.reason}" if result.reason else ""
        if result.successful:
            print(f"Set parameter {parameter.name} successful{reason}")
        else:
            print(f"Set parameter {parameter.name} failed{reason}", file=sys.stderr)
    return 0


def nest(flat: dict[str, Any]) -> dict[str, Any]:
    """``{'a.b': 1}`` -> ``{'a': {'b': 1}}`` (the layout of a params file)."""
    tree: dict[str, Any] = {}
    for name, value in flat.items():
        *parents, leaf = name.split(".")
        branch = tree
        for part in parents:
            branch = branch.setdefault(part, {})
        branch[leaf] = value
    return tree


def run_dump(args: argparse.Namespace) -> int:
    with command_node("param_dump") as node:
        full = _target(node, args)
        names = list_names(node, full, [])
        values = get_values(node, full, names)
    flat = {n: parameter_value_to_python(v) for n, v in zip(names, values)}
    flat = {n: (v.tolist() if hasattr(v, "tolist") else v) for n, v in flat.items()}
    print(dump_yaml({full: {"ros__parameters": nest(flat)}}, sort_keys=True, width=80))
    return 0
