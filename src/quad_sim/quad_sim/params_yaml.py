"""Params files read as rcl reads them, ROS-free: the one reading of a
``--params-file`` shared by the nodes' check before rcl starts
(``quad_sim.ros.runner``) and the suite's params reader
(``fuzzy_hover_control.mission.params_file``), so both name a bad file in
the same one line, and both read every value as the node will get it.
"""

from __future__ import annotations

import math
import re
import sys
from decimal import Decimal
from fractions import Fraction
from typing import IO, Any, Mapping, Optional, Union

import yaml

from quad_sim.spec import UNSET


def yaml_error_text(path: Any, exc: Exception) -> str:
    """One line for a params or scenario file that is not valid YAML (a PyYAML
    error's problem and position), or that rcl refuses (:class:`RclRefuses`),
    the same wherever the file is read."""
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    what = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if isinstance(exc, RclRefuses):
        return f"params file {path}: {what}{where}"
    return f"params file {path} is not valid YAML: {what}{where}"


# ------------------------------------------------------------------ scalars
# rcl's parser (rcl_yaml_param_parser, get_value) types a scalar itself, not by
# YAML 1.1 as PyYAML does: a quoted scalar or one tagged !!str is a string; any
# other is a bool if it is one of these words, else an integer if strtoll(.., 0)
# takes all of it without overflow, else a double if strtod takes all of it
# without overflow or underflow (or it is one of YAML's .inf/.nan words), else a
# string. Each rule below was seen on the wheels (test_params_yaml.py asks
# rcl itself); where PyYAML differs: 1_000, 12:30, 0b101 and 2001-12-14 are
# strings; y, n, Y and N are bools; ~ and null are strings; inf, NaN, 0x1p3 and
# 08 are doubles; 2**63 and beyond are doubles; 1e400 and 1e-310 are strings.
_TRUE = frozenset("Y y yes Yes YES true True TRUE on On ON".split())
_FALSE = frozenset("N n no No NO false False FALSE off Off OFF".split())
_YAML_INF_NAN = {**{f"{sign}.{word}": float(f"{sign or '+'}inf") for sign in ("", "+", "-")
                    for word in ("inf", "Inf", "INF")},
                 ".nan": math.nan, ".NaN": math.nan, ".NAN": math.nan}
_C_SPACE = " \t\n\v\f\r"  # what strtoll and strtod skip first (isspace)
_INT = re.compile(r"([-+]?)(?:0[xX]([0-9a-fA-F]+)|(0[0-7]*)|([1-9][0-9]*))")  # strtoll, base 0
_DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_HEX_FLOAT = re.compile(r"[-+]?0[xX]([0-9a-fA-F]*)(?:\.([0-9a-fA-F]*))?(?:[pP]([-+]?[0-9]+))?")
_INF_NAN = re.compile(r"[-+]?(?:inf(?:inity)?|nan(?:\([0-9A-Za-z_]*\))?)",
                      re.IGNORECASE | re.ASCII)  # ASCII: the C locale's letters, not U+0131
_INT64_MIN, _INT64_MAX = -2 ** 63, 2 ** 63 - 1
_INT64_DIGITS = {16: 16, 8: 22, 10: 19}  # more significant digits than these: beyond int64


def _int64(sign: str, digits: str, base: int) -> Optional[int]:
    """strtoll's value of the digits, None on overflow (never calling int() on
    thousands of digits, which Python refuses for base 10)."""
    digits = digits.lstrip("0") or "0"
    if len(digits) > _INT64_DIGITS[base]:
        return None
    value = int(digits, base)
    value = -value if sign == "-" else value
    return value if _INT64_MIN <= value <= _INT64_MAX else None


def rcl_scalar(text: str) -> Union[bool, int, float, str]:
    """The value rcl's params parser reads from the plain (unquoted, untagged)
    scalar ``text``: bool, int (int64), float or, failing those, ``text``."""
    if text in _TRUE or text in _FALSE:
        return text in _TRUE
    body = text.lstrip(_C_SPACE)
    m = _INT.fullmatch(body)
    if m is not None:
        sign, hex_digits, octal_digits, decimal_digits = m.groups()
        value = (_int64(sign, hex_digits, 16) if hex_digits is not None else
                 _int64(sign, octal_digits, 8) if octal_digits is not None else
                 _int64(sign, decimal_digits, 10))
        if value is not None:
            return value
    if text in _YAML_INF_NAN:
        return _YAML_INF_NAN[text]
    value_f = _strtod(body)
    return text if value_f is None else value_f


def _strtod(body: str) -> Optional[float]:
    """strtod's double for the whole of ``body``; None where it stops short of
    the end or sets ERANGE (overflow, or a result below the smallest normal
    double that is not exact)."""
    if _INF_NAN.fullmatch(body):
        return float(body.split("(")[0])
    h = None
    if _DECIMAL.fullmatch(body):
        value = float(body)
        if value == 0.0 and re.split("[eE]", body)[0].strip("+-.0"):
            return None  # underflow to zero
    else:
        h = _HEX_FLOAT.fullmatch(body)
        if h is None or not (h.group(1) or h.group(2)):
            return None
        try:
            value = float.fromhex(body)
        except OverflowError:
            return None
        if value == 0.0 and ((h.group(1) or "") + (h.group(2) or "")).strip("0"):
            return None  # underflow to zero
    if math.isinf(value):
        return None  # overflow
    if 0.0 < abs(value) < sys.float_info.min and not _exact(body, h, value):
        return None  # an inexact subnormal: underflow
    return value


def _exact(body: str, hex_match: Optional[re.Match], value: float) -> bool:
    """True if the double ``value`` is exactly the number written (a subnormal's
    test; its exponent is bounded, so the exact values stay small)."""
    if hex_match is None:
        return Decimal(body) == Decimal(value)  # exact comparison, no digit limit
    whole, frac, exp = hex_match.group(1) or "", hex_match.group(2) or "", hex_match.group(3)
    written = Fraction(int(whole + frac or "0", 16)) * Fraction(2) ** (int(exp or 0) - 4 * len(frac))
    return Fraction(value) == written


# ------------------------------------------------------------------ loading
_STR = "tag:yaml.org,2002:str"
_PLAIN = "tag:quad_sim,params:plain"  # a scalar rcl types itself (rcl_scalar)


class RclRefuses(yaml.YAMLError):
    """YAML that rcl's parser refuses though PyYAML reads it (an alias)."""

    def __init__(self, problem: str, mark) -> None:
        super().__init__(problem)
        self.problem, self.problem_mark = problem, mark


class _ParamsLoader(yaml.SafeLoader):
    """PyYAML's safe loader with rcl's scalars (:func:`rcl_scalar`): a quoted
    or ``!!str`` scalar is a string, any other is typed as rcl types it (an
    explicit tag but ``!!str`` changes nothing, as in rcl); an empty one is
    None (rcl: "No value"), tagged or not; a map's keys are names, never
    typed, and ``<<`` is one of them (rcl merges nothing); an alias
    (``*name``) is refused, as rcl refuses it; an empty list (``[]``) is
    :data:`quad_sim.spec.UNSET`, as rcl sets such a parameter without a
    value (PARAMETER_NOT_SET), not to an empty array."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise RclRefuses(f"an alias (*{event.anchor}), which rcl's parser refuses",
                             event.start_mark)
        return super().compose_node(parent, index)

    def compose_scalar_node(self, anchor):
        event = self.get_event()
        quoted = event.style in ("'", '"')
        tag = _STR if quoted or (event.tag == _STR and event.value != "") else _PLAIN
        node = yaml.ScalarNode(tag, event.value, event.start_mark, event.end_mark, style=event.style)
        if anchor is not None:
            self.anchors[anchor] = node
        return node

    def construct_mapping(self, node, deep=False):
        for key, _ in node.value:
            if isinstance(key, yaml.ScalarNode) and key.tag == _PLAIN:
                key.tag = _STR   # a parameter named on or y is named so
        return super().construct_mapping(node, deep)


def _sequence(loader: _ParamsLoader, node: yaml.SequenceNode) -> Any:
    return loader.construct_sequence(node, deep=True) if node.value else UNSET


_ParamsLoader.add_constructor("tag:yaml.org,2002:seq", _sequence)
_ParamsLoader.add_constructor(
    _PLAIN, lambda loader, node: rcl_scalar(node.value) if node.value != "" else None)


def load_params_yaml(text: Union[str, IO[str]]) -> Any:
    """A params file's YAML, every scalar read as rcl reads it
    (:func:`rcl_scalar`: ``1e-7`` is a float and ``1_000`` a string, as the
    node gets them, where YAML 1.1 says the opposite)."""
    return yaml.load(text, Loader=_ParamsLoader)   # a SafeLoader: plain data only


class _ParamsDumper(yaml.SafeDumper):
    """Quotes a string rcl would read as something else (``y``, ``08``, ``inf``);
    writes :data:`~quad_sim.spec.UNSET` as ``[]``, never as an alias."""

    def ignore_aliases(self, data: Any) -> bool:
        return data is UNSET or super().ignore_aliases(data)


_ParamsDumper.add_representer(str, lambda dumper, s: dumper.represent_scalar(
    _STR, s, style="'" if s == "" or not isinstance(rcl_scalar(s), str) else None))


def _no_null(dumper, value) -> Any:
    raise ValueError("a parameter with no value (None): rcl reads no null")


_ParamsDumper.add_representer(type(None), _no_null)
_ParamsDumper.add_representer(type(UNSET), lambda dumper, value: dumper.represent_sequence(
    "tag:yaml.org,2002:seq", [], flow_style=True))


def dump_params_yaml(data: Any) -> str:
    """YAML text that rcl, and :func:`load_params_yaml`, read back as ``data``."""
    return yaml.dump(data, Dumper=_ParamsDumper, sort_keys=False)


#: The key under which a node section of a params file holds its parameters.
PARAMS_KEY = "ros__parameters"
#: The ROS type of a list item as rcl's params parser tells them apart.
_ROS_ITEM_TYPES = ((bool, "booleans"), (int, "integers"), (float, "floats"), (str, "strings"))


def _item_type(item: Any) -> str:
    for cls, kind in _ROS_ITEM_TYPES:   # bool before int: a YAML true is both in Python
        if isinstance(item, cls):
            return kind
    return "lists" if isinstance(item, list) or item is UNSET else type(item).__name__


def flatten_params(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A ``ros__parameters`` map with its nested maps as dotted names
    (``fuzzy_pd: {defuzz: height}`` is ``fuzzy_pd.defuzz``), in file order."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, dict):
            out.update(flatten_params(value, f"{prefix}{key}."))
        else:
            out[prefix + str(key)] = value
    return out


def _value_problem(path: Any, section: str, params: Mapping[str, Any]) -> Optional[str]:
    """The first value of ``params`` that rcl's parser refuses, as one line (an
    empty one, or a list whose items are not scalars of one type); None if
    there is none."""
    for name, value in flatten_params(params).items():
        where = f"params file {path}: parameter '{name}' (section '{section}')"
        if value is None or (isinstance(value, list) and None in value):
            return (f"{where} has {'no value' if value is None else 'an empty item'} "
                    "(rcl reads an empty value as an error; a string that is empty is '')")
        if not isinstance(value, list):
            continue
        kinds = list(dict.fromkeys(_item_type(v) for v in value))
        if "lists" in kinds:
            return (f"{where} is a list of lists ({value!r}): a ROS list parameter holds scalars")
        if len(kinds) > 1:
            hint = ("; write every number with a decimal point (1.0, not 1)"
                    if set(kinds) == {"integers", "floats"} else "")
            return (f"{where} mixes {' and '.join(kinds)} in one list ({value!r}): a ROS list "
                    f"parameter holds items of one type{hint}")
    return None


def params_sections(path: Any, data: Any) -> dict[str, dict]:
    """The node sections of a params file (its loaded YAML) as rcl reads them:
    section name -> its ``ros__parameters`` map, nested namespace keys joined
    by '/' (``/**: {sim_node: {ros__parameters: ...}}`` is ``/**/sim_node``).

    ValueError, one line naming the file and the section or the parameter,
    for what rcl's parser refuses before any node code runs, where rcl would
    print two lines of its own that name neither: a file that is not a map
    of sections, a section that is not a map, a value outside
    ``ros__parameters`` or a key beside it, ``ros__parameters`` that is not
    a map, a parameter or list item with no value, and a list whose items
    are not scalars of one type (rcl reads
    ``[1, 1, 1, 0.9]``, integers and floats, as an error). The nodes check
    their files with it before rcl does, and the suite's params reader reads
    through it, so both say the same line."""
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"params file {path}: expected a map of node sections, "
                         f"got {type(data).__name__} {data!r:.40}")
    out: dict[str, dict] = {}
    todo = [(str(k), v) for k, v in data.items()]
    while todo:
        section, body = todo.pop(0)
        if not isinstance(body, dict):
            raise ValueError(f"params file {path}: section '{section}' has no '{PARAMS_KEY}' map "
                             f"(got {body!r:.40})")
        if PARAMS_KEY in body:
            beside = [str(k) for k in body if k != PARAMS_KEY]
            if beside:
                raise ValueError(f"params file {path}: section '{section}' has '{beside[0]}' "
                                 f"beside '{PARAMS_KEY}'")
            params = body[PARAMS_KEY]
            if not isinstance(params, dict):
                raise ValueError(f"params file {path}: section '{section}': '{PARAMS_KEY}' is not "
                                 f"a map of parameters (got {params!r:.40})")
            problem = _value_problem(path, section, params)
            if problem is not None:
                raise ValueError(problem)
            out[section] = params
            continue
        for key, value in body.items():
            if not isinstance(value, dict):
                raise ValueError(f"params file {path}: section '{section}': '{key}' is outside "
                                 f"'{PARAMS_KEY}' (parameters go under '{section}: {PARAMS_KEY}:')")
            todo.append((f"{section}/{key}", value))
    return out
