"""Messages to YAML and YAML to messages, from the classes' own introspection.

A generated message class lists its fields (``get_fields_and_field_types()``)
and their ``rosidl_parser.definition`` types (``SLOT_TYPES``), in order; that
is all these functions read. No DDS, no rclpy.

The YAML layout is the one ``ros2 topic echo`` prints: block style, fields in
declaration order, byte values as characters, ``--no-arr`` replacing arrays
and sequences by a description such as ``'<array type: double[36]>'``.
"""

from __future__ import annotations

import array
from functools import partial
from typing import Any, Callable, Optional

import numpy
import yaml
from rosidl_parser.definition import (AbstractGenericString, AbstractNestedType,
                                      AbstractWString, Array, BasicType,
                                      BoundedSequence, NamedType, NamespacedType,
                                      UnboundedSequence)

from ros2_wheel.typenames import message_class_of

_FLOATS = {"float", "double", "long double"}
_INT_BITS = {"int8": 8, "uint8": 8, "int16": 16, "uint16": 16, "int32": 32, "uint32": 32,
             "int64": 64, "uint64": 64, "char": 8, "wchar": 16}
_Dumper: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_NO_WRAP = 2**31 - 1  # libyaml's emitter takes a C int


class FieldError(ValueError):
    """A YAML value that does not fit the message; the text names the field."""


def fields(msg_or_class: Any) -> list[tuple[str, Any]]:
    """(name, rosidl type) of each field, in declaration order."""
    return list(zip(msg_or_class.get_fields_and_field_types(), msg_or_class.SLOT_TYPES))


def is_message(value: Any) -> bool:
    return hasattr(value, "get_fields_and_field_types") and hasattr(value, "SLOT_TYPES")


def type_label(t: Any) -> str:
    """A field's element type as the abbreviations name it (``double``, ``string``...)."""
    if isinstance(t, BasicType):
        return str(t.typename)
    if isinstance(t, AbstractWString):
        return "wstring"
    if isinstance(t, AbstractGenericString):
        return "string"
    if isinstance(t, NamespacedType):
        return "/".join(t.namespaced_name())
    if isinstance(t, NamedType):
        return str(t.name)
    return "unknown"


def _abbreviation(value: Any, t: Any) -> str:
    label = type_label(t.value_type)
    if isinstance(t, Array):
        return f"<array type: {label}[{t.size}]>"
    if isinstance(t, BoundedSequence):
        return f"<sequence type: {label}[{t.maximum_size}], length: {len(value)}>"
    if isinstance(t, UnboundedSequence):
        return f"<sequence type: {label}, length: {len(value)}>"
    return "unknown"


def to_plain(value: Any, t: Any = None, *, truncate_length: Optional[int] = None,
             no_arr: bool = False, no_str: bool = False) -> Any:
    """A message (or field value) as dicts, lists, numbers and strings."""
    opts: dict[str, Any] = {"truncate_length": truncate_length, "no_arr": no_arr, "no_str": no_str}
    if is_message(value):
        return {name: to_plain(getattr(value, name), ft, **opts) for name, ft in fields(value)}
    if isinstance(value, (bytes, str)):
        return _text(value, truncate_length, no_str)
    if isinstance(value, (list, tuple, array.array, numpy.ndarray)):
        if no_arr and isinstance(t, AbstractNestedType):
            return _abbreviation(value, t)
        if isinstance(value, (numpy.ndarray, array.array)):  # numbers only: no recursion
            items = value[:truncate_length].tolist()
        else:
            items = [to_plain(v, **opts) for v in value[:truncate_length]]
        if truncate_length is not None and len(value) > truncate_length:
            items.append("...")
        return items
    if isinstance(value, numpy.generic):
        return value.item()
    return value


def _text(value: bytes | str, truncate_length: Optional[int], no_str: bool) -> str:
    """Bytes as characters; strings hidden (``--no-str``) or cut after ``truncate_length``."""
    if isinstance(value, bytes):
        text = "".join(chr(c) for c in value[:truncate_length])
    elif no_str:
        return f"<string length: <{len(value)}>>"
    else:
        text = value[:truncate_length]
    return text + "..." if truncate_length is not None and len(value) > truncate_length else text


def message_to_yaml(msg: Any, *, truncate_length: Optional[int] = None,
                    no_arr: bool = False, no_str: bool = False, flow_style: bool = False) -> str:
    """``msg`` (or a field of it) as ``ros2 topic echo`` prints it, without the ``---``."""
    plain = to_plain(msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str)
    if not flow_style and isinstance(plain, dict):
        try:
            return "".join(line + "\n" for line in _block_mapping(plain, 0))
        except _NotSimple:
            pass
    return dump_yaml(plain, flow_style=flow_style)


# --- A fast block-style writer for messages (echo at 500 Hz): PyYAML's layout
# (sequences in a mapping not indented, floats as PyYAML writes them), with
# each distinct string quoted by PyYAML itself once. Anything it does not know
# (a multi-line string) goes to PyYAML whole.

class _NotSimple(Exception):
    pass


_STRINGS: dict[str, str] = {}


def _scalar(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _float_text(value)
    if isinstance(value, str):
        return _string_text(value)
    raise _NotSimple(value)


def _float_text(value: float) -> str:
    """A float as PyYAML writes it: .nan, .inf, and 1.0e-05 rather than 1e-05."""
    if value != value:
        return ".nan"
    if value in (float("inf"), float("-inf")):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value).lower()
    return text.replace("e", ".0e", 1) if "." not in text and "e" in text else text


def _string_text(value: str) -> str:
    """A string as PyYAML writes it in a mapping (plain or quoted), asked once."""
    quoted = _STRINGS.get(value)
    if quoted is None:
        quoted = dump_yaml({"k": value})[3:-1]
        if "\n" in quoted:
            raise _NotSimple(value)
        if len(_STRINGS) < 4096:
            _STRINGS[value] = quoted
    return quoted


def _block_mapping(data: dict, indent: int) -> list[str]:
    pad = " " * indent
    lines = []
    for key, value in data.items():
        head = f"{pad}{_scalar(key)}:"
        if isinstance(value, dict) and value:
            lines.append(head)
            lines += _block_mapping(value, indent + 2)
        elif isinstance(value, list) and value:
            lines.append(head)
            lines += _block_sequence(value, indent)
        else:
            lines.append(f"{head} {_empty_or_scalar(value)}")
    return lines


def _block_sequence(items: list, indent: int) -> list[str]:
    pad = " " * indent
    lines = []
    for item in items:
        if isinstance(item, dict) and item:
            inner = _block_mapping(item, indent + 2)
        elif isinstance(item, list) and item:
            inner = _block_sequence(item, indent + 2)
        else:
            lines.append(f"{pad}- {_empty_or_scalar(item)}")
            continue
        lines.append(f"{pad}- {inner[0][indent + 2:]}")
        lines += inner[1:]
    return lines


def _empty_or_scalar(value: Any) -> str:
    if isinstance(value, dict):
        return "{}"
    if isinstance(value, list):
        return "[]"
    return _scalar(value)


class _FlowListsDumper(_Dumper):
    """``--flow-style``: sequences inline, mappings still one field a line."""


def _mapping_in_block(dumper: Any, data: dict) -> Any:
    items = [(dumper.represent_data(k), dumper.represent_data(v)) for k, v in data.items()]
    return yaml.MappingNode("tag:yaml.org,2002:map", items)


_FlowListsDumper.add_representer(dict, _mapping_in_block)


def dump_yaml(plain: Any, *, flow_style: bool = False, sort_keys: bool = False,
              width: int = _NO_WRAP) -> str:
    """Block-style YAML (libyaml's emitter when PyYAML has it: the same text, faster)."""
    dumper = _FlowListsDumper if flow_style else _Dumper
    return yaml.dump(plain, Dumper=dumper, allow_unicode=True, width=width,
                     default_flow_style=flow_style, sort_keys=sort_keys)


def parse_yaml_values(text: str) -> dict[str, Any]:
    """The YAML argument of ``pub``/``call``; ``yaml.YAMLError`` when it does not parse."""
    values = yaml.safe_load(text)
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise FieldError("The passed value needs to be a dictionary in YAML format")
    return values


def yaml_error_text(exc: Exception) -> str:
    """A YAML error as the last lines of the real command line's traceback show it."""
    return f"{type(exc).__module__}.{type(exc).__name__}: {exc}"


TimeSetter = Callable[[Any], None]


def set_fields(msg: Any, values: dict[str, Any], *, expand_auto: bool = False,
               path: str = "") -> list[TimeSetter]:
    """Fill ``msg`` from ``values`` (a dict from YAML), in place.

    Raises :class:`FieldError` naming the field for an unknown name or a value
    of the wrong kind; ``msg`` may then be partly filled, so build a fresh one.
    With ``expand_auto``, a ``Header`` given as ``auto`` or a ``Time`` given as
    ``now`` is stamped on every publish: the returned setters do that.
    """
    setters: list[TimeSetter] = []
    if not isinstance(values, dict):
        raise FieldError(f"{path or type(msg).__name__}: expected a mapping of fields, got {values!r}")
    types = dict(fields(msg))
    for name, value in values.items():
        where = f"{path}.{name}" if path else str(name)
        if name not in types:
            raise FieldError(f"'{type(msg).__name__}' object has no attribute '{name}'")
        t = types[name]
        if expand_auto and isinstance(t, NamespacedType):
            full = "/".join(t.namespaced_name())
            if full == "std_msgs/msg/Header" and value == "auto":
                setters.append(partial(setattr, getattr(msg, name), "stamp"))
                continue
            if full == "builtin_interfaces/msg/Time" and value == "now":
                setters.append(partial(setattr, msg, name))
                continue
        converted, more = _convert(value, t, where, expand_auto)
        setters += more
        try:
            setattr(msg, name, converted)
        except (AssertionError, TypeError, ValueError) as exc:
            raise FieldError(f"field '{where}': {exc}") from None
    return setters


def _convert(value: Any, t: Any, where: str, expand_auto: bool) -> tuple[Any, list[TimeSetter]]:
    if isinstance(t, NamespacedType):
        sub = message_class_of(t)()
        return sub, set_fields(sub, value, expand_auto=expand_auto, path=where)
    if isinstance(t, AbstractNestedType):
        return _convert_sequence(value, t, where, expand_auto)
    if isinstance(t, BasicType):
        return _basic(value, t.typename, where), []
    if isinstance(t, AbstractGenericString):
        if isinstance(value, (dict, list)):
            raise FieldError(f"field '{where}': expected text, got {value!r}")
        text = str(value)
        limit = getattr(t, "maximum_size", None)
        if isinstance(limit, int) and len(text) > limit:
            raise FieldError(f"field '{where}': at most {limit} characters, got {len(text)}")
        return text, []
    return value, []


def _convert_sequence(value: Any, t: Any, where: str,
                      expand_auto: bool) -> tuple[list[Any], list[TimeSetter]]:
    if isinstance(value, (str, bytes)) and isinstance(t.value_type, BasicType) \
            and t.value_type.typename in ("octet", "uint8"):
        value = list(value.encode() if isinstance(value, str) else value)
    if not isinstance(value, list):
        raise FieldError(f"field '{where}': expected a list, got {value!r}")
    if isinstance(t, Array) and len(value) != t.size:
        raise FieldError(f"field '{where}': expected {t.size} values, got {len(value)}")
    if isinstance(t, BoundedSequence) and len(value) > t.maximum_size:
        raise FieldError(f"field '{where}': at most {t.maximum_size} values, got {len(value)}")
    setters: list[TimeSetter] = []
    items = []
    for i, item in enumerate(value):
        converted, more = _convert(item, t.value_type, f"{where}[{i}]", expand_auto)
        items.append(converted)
        setters += more
    return items, setters


def _basic(value: Any, typename: str, where: str) -> Any:
    if typename == "boolean":
        if not isinstance(value, bool):
            raise FieldError(f"field '{where}': expected true or false, got {value!r}")
        return value
    if typename == "octet":
        return _octet(value, where)
    if typename in _FLOATS:
        return _float(value, where)
    if typename in _INT_BITS:
        return _int(value, typename, where)
    return value


def _octet(value: Any, where: str) -> bytes:
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 255:
        return bytes([value])
    if isinstance(value, (str, bytes)) and len(value) == 1:
        return value.encode("latin-1") if isinstance(value, str) else value
    raise FieldError(f"field '{where}': expected a byte (0..255 or one character), got {value!r}")


def _float(value: Any, where: str) -> float:
    if isinstance(value, str):  # YAML 1.1 reads 1e-3 as text
        try:
            return float(value)
        except ValueError:
            raise FieldError(f"field '{where}': expected a number, got {value!r}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FieldError(f"field '{where}': expected a number, got {value!r}")
    return float(value)


def _int(value: Any, typename: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise FieldError(f"field '{where}': expected an integer, got {value!r}")
    bits = _INT_BITS[typename]
    unsigned = typename.startswith("u") or typename == "char"
    low, high = (0, 2**bits - 1) if unsigned else (-(2**(bits - 1)), 2**(bits - 1) - 1)
    if not low <= value <= high:
        raise FieldError(f"field '{where}': {value} is outside the {typename} range [{low}, {high}]")
    return value
