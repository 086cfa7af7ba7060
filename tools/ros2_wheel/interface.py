"""``ros2 interface``: show (the installed definition, nested types expanded), list,
packages, package, proto (a message's default values as YAML, to edit for ``topic pub``)."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ros2_wheel.errors import CommandError
from ros2_wheel.typenames import UnknownType, definition_file, interfaces, split_type
from ros2_wheel.verbs import VERBS as ALL_VERBS
from ros2_wheel import arguments

VERBS = ALL_VERBS["interface"]
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
_FIELD = re.compile(r"^\s*([A-Za-z][\w/]*)(\[[^\]]*\])?(<=\d+)?\s+([A-Za-z]\w*)(\s|$)")


#: show/proto's type: any name, which the verb checks with the real one's words
TYPE_NAME = arguments.text("an interface type, e.g. std_msgs/msg/String")


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help=VERBS["show"], description=VERBS["show"])
    p.add_argument("type", type=TYPE_NAME,
                   help="Show an interface definition (e.g. 'example_interfaces/msg/String')")
    p.add_argument("--all-comments", action="store_true",
                   help="Show all comments, including for nested interface definitions")
    p.add_argument("--no-comments", action="store_true", help="Show no comments or whitespace")
    p.set_defaults(run=run_show)
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.add_argument("-m", "--only-msgs", action="store_true", help="Print out only the messages")
    p.add_argument("-s", "--only-srvs", action="store_true", help="Print out only the services")
    p.add_argument("-a", "--only-actions", action="store_true", help="Print out only the actions")
    p.set_defaults(run=run_list)
    p = sub.add_parser("packages", help=VERBS["packages"], description=VERBS["packages"])
    _kind_filters(p, "Only list packages that generate ")
    p.set_defaults(run=run_packages)
    p = sub.add_parser("package", help=VERBS["package"], description=VERBS["package"])
    _kind_filters(p, "Print out only the ", " types")
    p.add_argument("package_name", type=arguments.package,
                   help="Name of the ROS package (e.g. 'example_interfaces')")
    p.set_defaults(run=run_package)
    p = sub.add_parser("proto", help=VERBS["proto"], description=VERBS["proto"])
    p.add_argument("type", type=TYPE_NAME,
                   help="Show an interface definition (e.g. 'example_interfaces/msg/String')")
    p.add_argument("--no-quotes", action="store_true", help="if true output has no outer quotes.")
    p.set_defaults(run=run_proto)


_KINDS = (("msg", "-m", "--only-msgs", "messages"), ("srv", "-s", "--only-srvs", "services"),
          ("action", "-a", "--only-actions", "actions"))


def _kind_filters(p: argparse.ArgumentParser, before: str, after: str = "") -> None:
    for _, short, long, words in _KINDS:
        p.add_argument(short, long, action="store_true", help=f"{before}{words}{after}")


def _chosen_kinds(args: argparse.Namespace) -> list[str]:
    return [kind for kind, _, long, _ in _KINDS
            if getattr(args, long[2:].replace("-", "_"))] or [k for k, *_ in _KINDS]


def nested_type(line: str, pkg: str) -> str | None:
    """The ``pkg/msg/Name`` a definition line's field refers to, None for builtins."""
    code = line.split("#", 1)[0]
    match = _FIELD.match(code)
    if match is None or "=" in code:
        return None
    base = match.group(1)
    if base in PRIMITIVES or base.startswith("string") or base.startswith("wstring"):
        return None
    if base == "Header":
        return "std_msgs/msg/Header"
    if "/" in base:
        owner, name = base.split("/", 1)
        return f"{owner}/msg/{name.split('/')[-1]}"
    return f"{pkg}/msg/{base}"


def render(path: Path, pkg: str, depth: int, comments: bool, all_comments: bool) -> list[str]:
    """The lines of a definition file; each nested type's definition follows its
    field, indented one tab more, without its comments and blank lines."""
    out = []
    for raw in path.read_text().splitlines():
        line = raw.rstrip()
        code = line.split("#", 1)[0].rstrip()
        if not comments:
            if not code:
                continue
            line = code
        if depth > 0 and not all_comments:
            if not code:
                continue
            line = code
        out.append("\t" * depth + line)
        nested = nested_type(code, pkg)
        if nested is not None:
            try:
                sub = definition_file(nested)
            except UnknownType:
                continue
            out += render(sub, nested.split("/")[0], depth + 1, comments, all_comments)
    return out


def run_show(args: argparse.Namespace) -> int:
    name = args.type
    if len(name.split("/")) != 3:
        raise CommandError(f"Invalid name '{name}'. Expected three parts separated by '/'")
    try:
        path = definition_file(name)
    except UnknownType as exc:
        raise CommandError(str(exc)) from None
    lines = render(path, name.split("/")[0], 0, not args.no_comments, args.all_comments)
    print("\n".join(lines))
    return 0


def run_list(args: argparse.Namespace) -> int:
    wanted = {"msg": "Messages", "srv": "Services", "action": "Actions"}
    chosen = [k for k, flag in (("msg", args.only_msgs), ("srv", args.only_srvs),
                                ("action", args.only_actions)) if flag] or list(wanted)
    found = interfaces()
    for kind in chosen:
        names = sorted(f"{pkg}/{n}" for pkg, items in found.items() for n in items
                       if n.startswith(kind + "/"))
        print(f"{wanted[kind]}:")
        for n in names:
            print(f"    {n}")
    return 0



def run_packages(args: argparse.Namespace) -> int:
    kinds = _chosen_kinds(args)
    for pkg, names in sorted(interfaces().items()):
        if any(n.split("/")[0] in kinds for n in names):
            print(pkg)
    return 0


def run_package(args: argparse.Namespace) -> int:
    found = interfaces(args.package_name)
    if args.package_name not in found:
        raise CommandError(f"Could not find the resource '{args.package_name}' of type "
                           "'rosidl_interfaces'")
    kinds = _chosen_kinds(args)
    for name in found[args.package_name]:
        if name.split("/")[0] in kinds:
            print(f"{args.package_name}/{name}")
    return 0


def run_proto(args: argparse.Namespace) -> int:
    """A message's, a service request's (or an action goal's) default values as YAML."""
    import importlib

    from ros2_wheel.convert import message_to_yaml

    try:
        pkg, kind, base = split_type(args.type, "msg")
        cls = getattr(importlib.import_module(f"{pkg}.{kind}"), base)
    except (ValueError, ImportError, AttributeError):
        raise CommandError(f"The interface '{args.type}' is invalid") from None
    instance = (cls.Goal() if hasattr(cls, "Goal") else cls.Request() if hasattr(cls, "Request")
                else cls())
    text = message_to_yaml(instance)
    print(text if args.no_quotes else f'"{text}"')
    return 0
