"""``ros2 pkg`` (list, executables, prefix) and ``ros2 run``, from the ament index."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ros2_wheel.errors import CommandError
from ros2_wheel.typenames import packages
from ros2_wheel.verbs import VERBS as ALL_VERBS
from ros2_wheel import arguments

VERBS = ALL_VERBS["pkg"]


def add_arguments(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("list", help=VERBS["list"], description=VERBS["list"])
    p.set_defaults(run=run_list)
    p = sub.add_parser("executables", help=VERBS["executables"], description=VERBS["executables"])
    p.add_argument("package_name", nargs="?", type=arguments.package, help="The package name")
    p.add_argument("--full-path", action="store_true", help="Show the full path of each executable")
    p.set_defaults(run=run_executables)
    p = sub.add_parser("prefix", help=VERBS["prefix"], description=VERBS["prefix"])
    p.add_argument("package_name", type=arguments.package, help="The package name")
    p.add_argument("--share", action="store_true",
                   help="Show share directory for the package")
    p.set_defaults(run=run_prefix)


def executables(pkg: str, prefix: Path) -> list[Path]:
    """The executable files in ``<prefix>/lib/<pkg>/`` (not in subfolders), sorted."""
    folder = prefix / "lib" / pkg
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.iterdir()
                  if p.is_file() and os.access(p, os.X_OK) and not p.name.startswith("."))


def run_list(args: argparse.Namespace) -> int:
    for name in sorted(packages()):
        print(name)
    return 0


def run_executables(args: argparse.Namespace) -> int:
    found = packages()
    if args.package_name is not None:
        if args.package_name not in found:
            raise CommandError("Package not found")
        found = {args.package_name: found[args.package_name]}
    for pkg in sorted(found):
        for exe in executables(pkg, found[pkg]):
            print(exe if args.full_path else f"{pkg} {exe.name}")
    return 0


def run_prefix(args: argparse.Namespace) -> int:
    prefix = packages().get(args.package_name)
    if prefix is None:
        raise CommandError("Package not found")
    print(prefix / "share" / args.package_name if args.share else prefix)
    return 0


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--prefix", type=arguments.text("a command, e.g. 'gdb -ex run --args'"),
                   help="Prefix command, which should go before the executable. "
                                    "Command must be wrapped in quotes if it contains spaces "
                                    "(e.g. --prefix 'gdb -ex run --args').")
    p.add_argument("package_name", type=arguments.package, help="Name of the ROS package")
    p.add_argument("executable_name",
                   type=arguments.text("an executable's name, e.g. sim_node", r"[^/\s]+"),
                   help="Name of the executable")
    p.add_argument("argv", nargs=argparse.REMAINDER,
                   help="Pass arbitrary arguments to the executable")
    p.set_defaults(run=run_run)


def run_run(args: argparse.Namespace) -> int:
    """Replace this process with the executable (its exit status is then ours)."""
    import shlex
    prefix = packages().get(args.package_name)
    if prefix is None:
        raise CommandError(f"Package '{args.package_name}' not found")
    matches = [p for p in executables(args.package_name, prefix) if p.name == args.executable_name]
    if not matches:
        raise CommandError("No executable found")
    cmd = [str(matches[0]), *args.argv]
    if args.prefix:
        cmd = shlex.split(args.prefix) + cmd
    os.execvp(cmd[0], cmd)
    return 0  # not reached

