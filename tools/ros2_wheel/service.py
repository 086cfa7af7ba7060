"""``ros2 service``: list, type, call."""

from __future__ import annotations

import argparse
import time
from typing import Any

import yaml
from rclpy.node import Node

from ros2_wheel import convert
from ros2_wheel.graph import CommandError, add_spin_time, call_service, command_node, discover
from ros2_wheel.typenames import UnknownType, service_class
from ros2_wheel.verbs import VERBS as ALL_VERBS
from ros2_wheel import arguments

VERBS = ALL_VERBS["service"]
SERVICE_WAIT_S = 5.0


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.add_argument("-t", "--show-types", action="store_true",
                   help="Additionally show the service type")
    p.add_argument("-c", "--count-services", action="store_true",
                   help="Only display the number of services discovered")
    p.add_argument("--include-hidden-services", action="store_true",
                   help="Consider hidden services as well")
    add_spin_time(p)
    p.set_defaults(run=run_list)

    p = sub.add_parser("type", help=VERBS["type"], description=VERBS["type"])
    p.add_argument("service_name", type=arguments.ros_name("service"),
                   help="Name of the ROS service to get type (e.g. '/add_two_ints')")
    add_spin_time(p)
    p.set_defaults(run=run_type)

    p = sub.add_parser("call", help=VERBS["call"], description=VERBS["call"])
    p.add_argument("service_name", type=arguments.ros_name("service"),
                   help="Name of the ROS service to call to (e.g. '/add_two_ints')")
    p.add_argument("service_type", type=arguments.interface_type,
                   help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    p.add_argument("values", nargs="?", default="{}", type=arguments.yaml_text,
                   help="Values to fill the service request with in YAML format "
                        "(e.g. '{a: 1, b: 2}'), otherwise the service request will be "
                        "published with default values")
    p.add_argument("-r", "--rate", metavar="N", type=arguments.number_in(0.001, 1e6, unit="Hz"),
                   help="Repeat the call at a specific rate in Hz")
    p.set_defaults(run=run_call)


def _services(node: Node, include_hidden: bool = True) -> dict[str, list[str]]:
    found = {}
    for name, types in node.get_service_names_and_types():
        hidden = any(part.startswith("_") for part in name.split("/"))
        if include_hidden or not hidden:
            found[name] = list(types)
    return found


def run_list(args: argparse.Namespace) -> int:
    with command_node("service_list") as node:
        discover(node, args.spin_time)
        services = _services(node, args.include_hidden_services)
    if args.count_services:
        print(len(services))
        return 0
    for name in sorted(services):
        print(f"{name} [{', '.join(services[name])}]" if args.show_types else name)
    return 0


def run_type(args: argparse.Namespace) -> int:
    from ros2_wheel.graph import wait_for
    with command_node("service_type") as node:
        wait_for(lambda: args.service_name in _services(node), SERVICE_WAIT_S)
        types = _services(node).get(args.service_name)
    if types is None:
        return 1
    for t in types:
        print(t)
    return 0


def build_request(srv_type: Any, text: str) -> Any:
    """The request filled from the YAML ``text``; CommandError naming what is wrong."""
    try:
        values = convert.parse_yaml_values(text)
    except yaml.YAMLError as exc:
        raise CommandError(convert.yaml_error_text(exc)) from None
    except convert.FieldError as exc:
        raise CommandError(str(exc)) from None
    request = srv_type.Request()
    try:
        convert.set_fields(request, values)
    except convert.FieldError as exc:
        raise CommandError(f"Failed to populate field: {exc}") from None
    return request


def run_call(args: argparse.Namespace) -> int:
    try:
        srv_type = service_class(args.service_type)
    except UnknownType:
        raise CommandError("The passed service type is invalid") from None
    request = build_request(srv_type, args.values)
    with command_node("service_call") as node:
        client = node.create_client(srv_type, args.service_name)
        if not client.service_is_ready():
            print("waiting for service to become available...")
            while not client.wait_for_service(timeout_sec=1.0):
                pass
        while True:
            print(f"requester: making request: {request!r}\n")
            started = time.monotonic()
            # Sent once: a service may do its work twice if asked twice.
            future = call_service(node, client, request, resend=False)
            if future.result() is None:
                raise CommandError(f"Exception while calling service: {future.exception()!r}")
            print(f"response:\n{future.result()!r}\n")
            if args.rate is None:
                return 0
            time.sleep(max(0.0, started + 1.0 / args.rate - time.monotonic()))
