"""``ros2 interface``: show (the installed definition, nested types expanded), list."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ros2_wheel.errors import CommandError
from ros2_wheel.typenames import UnknownType, definition_file, interfaces
from ros2_wheel.verbs import VERBS as ALL_VERBS

VERBS = ALL_VERBS["interface"]
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
_FIELD = re.compile(r"^\s*([A-Za-z][\w/]*)(\[[^\]]*\])?(<=\d+)?\s+([A-Za-z]\w*)(\s|$)")


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help=VERBS["show"], description=VERBS["show"])
    p.add_argument("type", help="Show an interface definition (e.g. 'example_interfaces/msg/String')")
    p.add_argument("--all-comments", action="store_true",
                   help="Show all comments, including for nested interface definitions")
    p.add_argument("--no-comments", action="store_true", help="Show no comments or whitespace")
    p.set_defaults(run=run_show)
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.add_argument("-m", "--only-msgs", action="store_true", help="Print out only the messages")
    p.add_argument("-s", "--only-srvs", action="store_true", help="Print out only the services")
    p.add_argument("-a", "--only-actions", action="store_true", help="Print out only the actions")
    p.set_defaults(run=run_list)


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

