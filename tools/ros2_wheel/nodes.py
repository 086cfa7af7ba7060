"""``ros2 node``: list, info."""

from __future__ import annotations

import argparse
from typing import Callable


from ros2_wheel.graph import (CommandError, add_spin_time, command_node, discover, find_node,
                              node_full_names, split_node_name)
from ros2_wheel.verbs import VERBS as ALL_VERBS
from ros2_wheel import arguments

VERBS = ALL_VERBS["node"]
NODE_WAIT_S = 5.0


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.add_argument("-a", "--all", action="store_true", help="Display all nodes even hidden ones")
    p.add_argument("-c", "--count-nodes", action="store_true",
                   help="Only display the number of nodes discovered")
    add_spin_time(p)
    p.set_defaults(run=run_list)

    p = sub.add_parser("info", help=VERBS["info"], description=VERBS["info"])
    p.add_argument("node_name", type=arguments.ros_name("node"), help="Node name to request information")
    p.add_argument("--include-hidden", action="store_true",
                   help="Display hidden topics, services, and actions as well")
    add_spin_time(p)
    p.set_defaults(run=run_info)


def run_list(args: argparse.Namespace) -> int:
    with command_node("node_list") as node:
        discover(node, args.spin_time)
        names = node_full_names(node, include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
    elif names:
        print(*names, sep="\n")
    return 0


def _hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/"))


def _section(title: str, query: Callable[[str, str], list], name: str, ns: str,
             include_hidden: bool) -> None:
    print(f"  {title}:")
    lines = [f"    {topic}: {', '.join(types)}" for topic, types in sorted(query(name, ns))
             if include_hidden or not _hidden(topic)]
    print(*lines, sep="\n")


def run_info(args: argparse.Namespace) -> int:
    with command_node("node_info") as node:
        if not find_node(node, args.node_name, NODE_WAIT_S) or not args.node_name.startswith("/"):
            raise CommandError(f"Unable to find node '{args.node_name}'")
        discover(node, args.spin_time)
        name, ns = split_node_name(args.node_name)
        print(args.node_name)
        _section("Subscribers", node.get_subscriber_names_and_types_by_node, name, ns,
                 args.include_hidden)
        _section("Publishers", node.get_publisher_names_and_types_by_node, name, ns,
                 args.include_hidden)
        _section("Service Servers", node.get_service_names_and_types_by_node, name, ns,
                 args.include_hidden)
        _section("Service Clients", node.get_client_names_and_types_by_node, name, ns,
                 args.include_hidden)
        print("  Action Servers:\n")
        print("  Action Clients:\n")
    return 0


