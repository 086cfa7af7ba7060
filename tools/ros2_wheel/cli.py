"""The ``ros2`` entry point: parse the verb, run it, turn errors into exit statuses.

Exit statuses follow the real command line: 0 on success, 1 with a message on
stderr for bad input (unknown topic, type, node, package; YAML that does not
parse or fit) or a service that does not answer, 2 for a command line argparse
rejects or an unsupported verb. Ctrl-C ends any verb at once with status 130
(128 + SIGINT, what a shell reports for a command Ctrl-C ended; the real
command line returns 2).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from typing import Optional

from ros2_wheel import arguments

GROUPS = {
    "interface": "Show information about ROS interfaces",
    "node": "Various node related sub-commands",
    "param": "Various param related sub-commands",
    "pkg": "Various package related sub-commands",
    "run": "Run a package specific executable",
    "service": "Various service related sub-commands",
    "topic": "Various topic related sub-commands",
}
MODULES = {"interface": "interface", "node": "nodes", "param": "param", "pkg": "pkg",
           "service": "service", "topic": "topic"}
# Verbs of the full command line that this one leaves to a stock install.
NOT_HERE = ("action", "bag", "component", "daemon", "doctor", "launch", "lifecycle",
            "multicast", "security", "wtf", "control", "extension_points", "extensions")


def _verbs_of(group: str) -> dict[str, str]:
    """The verbs of a group and their one-line help, without importing rclpy."""
    from ros2_wheel import verbs
    return verbs.VERBS[group]


def build_parser(group: Optional[str]) -> argparse.ArgumentParser:
    """The top-level parser; only ``group``'s module is imported (``run`` stays light)."""
    parser = argparse.ArgumentParser(
        prog="ros2", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="ros2 is an extensible command-line tool for ROS 2.\n\n"
                    "This one is the workspace's own (tools/ros2_wheel), for ROS 2 from the "
                    "PyPI wheels;\nlaunch, bag, action and the other verbs come with a stock "
                    "ROS 2 Jazzy install.",
        epilog="  Call `ros2 <command> -h` for more detailed usage.")
    parser.add_argument("--use-python-default-buffering", action="store_true",
                        help="Do not force line buffering in stdout")
    sub = parser.add_subparsers(title="Commands", dest="group", metavar="")
    for name, text in GROUPS.items():
        if name == "run":
            p = sub.add_parser("run", help=text, description=text)
            if group == "run":
                from ros2_wheel import pkg
                pkg.add_run_arguments(p)
            continue
        p = sub.add_parser(name, help=text, description=text,
                           formatter_class=argparse.RawDescriptionHelpFormatter,
                           epilog=f"  Call `ros2 {name} <command> -h` for more detailed usage.")
        verbs = p.add_subparsers(title="Commands", dest="verb", metavar="")
        if name == group:
            module = importlib.import_module(f"ros2_wheel.{MODULES[name]}")
            module.add_arguments(verbs)
            # listed by name, as the real command line lists its verb extensions
            verbs._choices_actions.sort(key=lambda action: action.dest)
        else:
            for verb, verb_help in _verbs_of(name).items():
                verbs.add_parser(verb, help=verb_help)
        p.set_defaults(group_parser=p)
    return parser


def not_here(verb: str) -> str:
    return (f"ros2: '{verb}' is not a verb of this workspace's ros2 (tools/ros2_wheel, for ROS 2 "
            f"from the PyPI wheels), which has: {', '.join(sorted(GROUPS))}.\n"
            f"The full command line ({', '.join(NOT_HERE[:7])}, ...) comes with a stock "
            "ROS 2 Jazzy install (source /opt/ros/jazzy/setup.bash).")


def _all_actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """The actions of a parser and of every parser under it."""
    out = []
    for action in parser._actions:
        out.append(action)
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += _all_actions(sub)
    return out


EXIT_INTERRUPTED = 128 + int(signal.SIGINT)


def main(argv: Optional[list[str]] = None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED


def _main(argv: Optional[list[str]]) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    first = next((a for a in argv if not a.startswith("-")), None)
    if first is not None and first not in GROUPS:
        print(not_here(first), file=sys.stderr)
        return 2
    parser = build_parser(first)
    args = parser.parse_args(argv)
    missing = arguments.without_value(_all_actions(parser), args)
    if missing is not None:
        parser.error(missing)
    for _, broken in getattr(args, "rules", ()):   # values that make no sense together
        problem = broken(args)
        if problem is not None:
            args.verb_parser.error(problem)
    if not args.use_python_default_buffering:
        sys.stdout.reconfigure(line_buffering=True)  # type: ignore[union-attr]
    if args.group is None:
        parser.print_help()
        return 0
    run = getattr(args, "run", None)
    if run is None:
        args.group_parser.print_help()
        return 0
    from ros2_wheel.errors import CommandError
    try:
        return int(run(args))
    except CommandError as exc:
        print(exc, file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 0
