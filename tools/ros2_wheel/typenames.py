"""Interface names (``pkg/msg/Name``) to classes, and their installed definitions.

The classes come from the generated Python modules (``std_msgs.msg.Float64``);
the definitions shown by ``ros2 interface show`` from the ``share/<pkg>/msg``
and ``srv`` files that the ament index points at.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any, Optional

from rosidl_parser.definition import NamespacedType

KINDS = ("msg", "srv", "action")


class UnknownType(LookupError):
    """No such interface type installed."""


def split_type(name: str, default_kind: str) -> tuple[str, str, str]:
    """``pkg/msg/Name`` or ``pkg/Name`` -> (pkg, kind, Name); ValueError if neither."""
    parts = name.split("/")
    if len(parts) == 2 and all(parts):
        return parts[0], default_kind, parts[1]
    if len(parts) == 3 and all(parts) and parts[1] in KINDS:
        return parts[0], parts[1], parts[2]
    raise ValueError(f"'{name}' is not of the form pkg/{default_kind}/Name")


def interface_class(name: str, kind: str) -> Any:
    """The generated class of ``name`` (a ``kind`` of ``msg`` or ``srv``); UnknownType if none."""
    try:
        pkg, got_kind, base = split_type(name, kind)
        if got_kind != kind:
            raise UnknownType(name)
        module = importlib.import_module(f"{pkg}.{kind}")
        cls = getattr(module, base)
    except (ValueError, ImportError, AttributeError):
        raise UnknownType(name) from None
    wanted = ("Request", "Response") if kind == "srv" else ("get_fields_and_field_types",)
    if not all(hasattr(cls, attr) for attr in wanted):
        raise UnknownType(name)
    return cls


def message_class(name: str) -> Any:
    return interface_class(name, "msg")


def service_class(name: str) -> Any:
    return interface_class(name, "srv")


def message_class_of(t: NamespacedType) -> Any:
    """The class of a nested field's type, e.g. ``geometry_msgs/msg/Point``."""
    module = importlib.import_module(".".join(t.namespaces))
    return getattr(module, t.name)


def type_name_of(cls: Any) -> str:
    """``std_msgs/msg/Float64`` for the class ``std_msgs.msg.Float64`` (or its service)."""
    module = cls.__module__.split(".")
    return f"{module[0]}/{module[1]}/{cls.__name__}"


def prefixes() -> list[Path]:
    return [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


def packages() -> dict[str, Path]:
    """Every package in the ament index, with its prefix (the first one wins, like ament)."""
    found: dict[str, Path] = {}
    for prefix in prefixes():
        index = prefix / "share" / "ament_index" / "resource_index" / "packages"
        if index.is_dir():
            for entry in sorted(index.iterdir()):
                found.setdefault(entry.name, prefix)
    return found


def interfaces(pkg: Optional[str] = None) -> dict[str, list[str]]:
    """``{pkg: ['msg/Name', 'srv/Name', ...]}`` from the index's rosidl_interfaces."""
    result: dict[str, list[str]] = {}
    for prefix in prefixes():
        index = prefix / "share" / "ament_index" / "resource_index" / "rosidl_interfaces"
        if not index.is_dir():
            continue
        for entry in sorted(index.iterdir()):
            if entry.name in result or (pkg is not None and entry.name != pkg):
                continue
            names = set()
            for line in entry.read_text().splitlines():
                stem, _, ext = line.strip().rpartition(".")
                if ext in ("idl", "msg", "srv", "action") and "/" in stem:
                    names.add(stem)
            result[entry.name] = sorted(names)
    return result


def definition_file(name: str) -> Path:
    """The installed ``.msg``/``.srv``/``.action`` file of ``name``; UnknownType if none."""
    try:
        pkg, kind, base = split_type(name, "msg")
    except ValueError:
        raise UnknownType(name) from None
    prefix = packages().get(pkg)
    if prefix is None:
        raise UnknownType(f"Unknown package '{pkg}'")
    path = prefix / "share" / pkg / kind / f"{base}.{kind}"
    if not path.is_file():
        raise UnknownType(f"Could not find the interface '{path.with_suffix('.idl')}'")
    return path
