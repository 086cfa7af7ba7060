"""Generated params and scenario files: refused in one line naming the parameter, or run as written.

Hypothesis writes params files with one change to ``config/hover.yaml`` (a
wrong type, an unknown name, a value out of range, malformed YAML, or a valid
value) for each of the three nodes and each kind (a case per pair, hypothesis
drawing the parameter), and scenario files with one bad field.
The bringup's check and the node itself must agree: a refusal is one line
naming the parameter (the same line from both), exit status 2, no traceback;
an accepted value, which is never the default nor hover.yaml's own (a node
that ignored the file would not have it), is the value the node then runs
with. Examples are derandomized, so CI sees the same files every run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python

from fuzzy_hover_control.cli.bringup import main as bringup_main
from fuzzy_hover_control.mission.registry import NODES
from fuzzy_hover_control.mission.start_checks import BadStart, check_node_parameters
from quad_sim import spec

pytestmark = pytest.mark.dds

CONFIG = Path(__file__).resolve().parents[1] / "config"
HOVER = yaml.safe_load((CONFIG / "hover.yaml").read_text())
KINDS = ("wrong type", "unknown name", "out of range", "malformed", "valid")


def _meta(node: str, name: str) -> tuple[Any, Any]:
    group, field = NODES[node].names()[name]
    cls, _ = NODES[node].groups[group]
    f, meta = spec.specs(cls)[field]
    return spec.default_of(f), meta


def _section(node: str, name: str) -> str:
    """Where hover.yaml holds the parameter: the vehicle section or the node's."""
    return "/**" if name in HOVER["/**"]["ros__parameters"] else f"/**/{node}"


def _set(tree: dict, section: str, name: str, value: Any) -> None:
    params = tree.setdefault(section, {}).setdefault("ros__parameters", {})
    *groups, leaf = name.split(".")
    for g in groups:
        params = params.setdefault(g, {})
    params[leaf] = value


def _hover_value(node: str, name: str) -> Any:
    """The value hover.yaml gives the parameter, or None where it gives none (the spec's default)."""
    value: Any = HOVER.get(_section(node, name), {}).get("ros__parameters", {})
    for part in name.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


#: A few parameters are valid off their default only with others changed too: a PD
#: gain needs preset 'custom' and both gains > 0; a feed-forward needs its group's observer.
COMPANIONS = {"pd.kp_rad_s_per_m": {"pd.preset": "custom", "pd.kd_rad_per_m": 60.0},
              "pd.kd_rad_per_m": {"pd.preset": "custom", "pd.kp_rad_s_per_m": 50.0}}
NEEDS_OBSERVER = ("disturbance_feedforward", "authority_scheduling")


def _companion(name: str) -> dict[str, Any]:
    """The other changes a valid value of ``name`` needs, by their full names."""
    group, _, leaf = name.rpartition(".")
    if leaf in NEEDS_OBSERVER:
        return {f"{group}.observer_bandwidth_rad_s": 10.0}
    return COMPANIONS.get(name, {})


def _other_valid(node: str, name: str) -> Any:
    """A value in range that neither the spec's default nor hover.yaml gives: a node that
    ignored the params file could not report it. Floats move by 5 % (0 to 0.5), little
    enough to keep the vehicle hovering within its rotor limits."""
    default, meta = _meta(node, name)
    written = _hover_value(node, name)
    base = default if written is None else written
    if meta.choices:
        return next(c for c in meta.choices if c not in (base, default))
    if isinstance(default, bool):
        return not base
    if isinstance(default, tuple):
        if not default:  # fuzzy breakpoints: three inside the universe, the [] default spans it
            universe = _meta(node, name.replace("_points_", "_range_"))[0]
            return [-universe / 2, 0.0, universe / 2]
        value = [float(v) for v in base]
        value[0] = value[0] * 0.75 if value[0] else 0.5
        return value
    if isinstance(default, int):
        return base + 1 if meta.high is None or base + 1 <= meta.high else base - 1
    value = float(f"{base * 1.05:.6g}") if base else 0.5
    return value if meta.high is None or value <= meta.high else float(f"{base * 0.95:.6g}")


def _changed(node: str, name: str, value: Any) -> bool:
    """True if ``value`` is neither hover.yaml's value nor the spec's default."""
    def norm(v: Any) -> Any:
        return tuple(v) if isinstance(v, (list, tuple)) else v
    return norm(value) not in (norm(_hover_value(node, name)), norm(_meta(node, name)[0]))


def _names(node: str, kind: str) -> list[str]:
    """The parameters a change of ``kind`` can be made to: "out of range" needs a bound or choices."""
    names = sorted(n for n in NODES[node].names() if n != "use_sim_time")
    if kind != "out of range":
        return names
    out = []
    for name in names:
        default, meta = _meta(node, name)
        bounded = isinstance(default, (int, float)) and not isinstance(default, bool) \
            and (meta.low is not None or meta.high is not None)
        if bounded or meta.choices:
            out.append(name)
    return out


@st.composite
def params_change(draw, node: str, kind: str) -> tuple[str, Any]:
    """(parameter name, value) of one change of ``kind`` to hover.yaml for ``node``."""
    name = draw(st.sampled_from(_names(node, kind)))
    default, meta = _meta(node, name)
    if kind == "wrong type":
        value = draw(st.sampled_from([[1, 2], {"a": 1}])) if isinstance(default, str) else \
            draw(st.sampled_from(["fast", [1.0, "x"]]))
    elif kind == "out of range":
        if meta.choices:
            value = "no_such_choice"
        else:
            value = float(meta.high) * 2 + 1 if meta.high is not None else float(meta.low) * 2 - 1
    elif kind == "unknown name":
        name, value = name + "_typo", default
    else:
        value = _other_valid(node, name)
    return name, value


def _write(tmp: Path, node: str, kind: str, name: str, value: Any) -> Path:
    tree = yaml.safe_load((CONFIG / "hover.yaml").read_text())
    section = _section(node, name.removesuffix("_typo"))
    if kind == "unknown name":
        section = f"/**/{node}"
    _set(tree, section, name, value)
    if kind == "valid":
        for other, other_value in _companion(name).items():
            _set(tree, _section(node, other), other, other_value)
    text = yaml.safe_dump(tree, sort_keys=False)
    if kind == "malformed":
        text += f"/**/{node}:\n  ros__parameters: {{rate_hz: [1, 2\n"
    path = tmp / "params.yaml"
    path.write_text(text)
    return path


def _get(ros, node: str, name: str) -> Any:
    client = ros.node.create_client(GetParameters, f"/{node}/get_parameters")
    try:
        ros.spin_until(client.service_is_ready, 20.0, f"{node}'s parameter service")
        fut = client.call_async(GetParameters.Request(names=[name]))
        ros.spin_until(fut.done, 10.0, "the get_parameters reply")
        return parameter_value_to_python(fut.result().values[0])
    finally:
        ros.node.destroy_client(client)


#: Every (node, kind) pair is a case of its own; hypothesis draws the parameter within it.
PAIRS = [(node, kind) for node in sorted(NODES) for kind in KINDS]
EXAMPLES_PER_PAIR = 2


# No shrinking: each example starts a node (seconds); a failing one is reported as drawn.
@pytest.mark.parametrize("node,kind", PAIRS)
@settings(max_examples=EXAMPLES_PER_PAIR, deadline=None, derandomize=True,
          phases=(Phase.explicit, Phase.reuse, Phase.generate),
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_generated_params_are_refused_alike_or_run_as_written(ros, tmp_path_factory, node, kind, data):
    name, value = data.draw(params_change(node, kind), label="change")
    tmp = tmp_path_factory.mktemp("params")
    path = _write(tmp, node, kind, name, value)
    try:
        check_node_parameters(path, [])
        refused = None
    except BadStart as exc:
        refused = str(exc)
    proc = ros.start(node, params_file=path)
    if refused is None:  # accepted by the check: the node runs with exactly the value written
        assert kind == "valid", f"{kind} {name}={value!r} accepted by the bringup's check"
        assert _changed(node, name, value), f"{name}={value!r} is what the node has anyway"
        got = _get(ros, node, name)   # answered once the node is built, its parameters checked
        assert proc.alive(), proc.output()[-2000:]
        want = list(value) if isinstance(value, (list, tuple)) else value
        assert (list(got) if isinstance(got, (list, tuple)) else got) == want, f"{name}: wrote {want!r}"
        proc.stop()
        return
    assert kind != "valid", refused
    status = proc.wait(20.0)
    text = proc.output()
    assert "\n" not in refused and "Traceback" not in text
    assert status == 2, text[-2000:]
    (line,) = [ln for ln in text.splitlines() if ln.strip()]
    # The same words; a vehicle parameter (every node's) is named by the node the check read first.
    prefix = "configuration error: "
    assert line.startswith(f"[{node}] {prefix}")
    assert line.split(prefix, 1)[1] == refused.split(prefix, 1)[1]
    assert (str(path) if kind == "malformed" else name) in line


@pytest.mark.parametrize("node", sorted(NODES))
def test_every_parameter_has_a_valid_value_off_its_default(node, tmp_path):
    """The "valid" kind can reach any parameter: for each, a value in range that is neither
    the default nor hover.yaml's, and that the bringup's check accepts (the DDS test above
    then asks the node for it)."""
    for name in _names(node, "valid"):
        value = _other_valid(node, name)
        assert _changed(node, name, value), name
        check_node_parameters(_write(tmp_path, node, "valid", name, value), [])


def test_out_of_range_has_a_parameter_to_change_for_each_node():
    """No (node, kind) pair is left with nothing to draw from."""
    assert all(_names(node, kind) for node, kind in PAIRS)


SCENARIO = {"description": "generated", "duration_s": 2.0, "initial_position_m": [-1.0, 0.0, 0.0],
            "setpoint_m": 1.0, "gust": {"start_s": 1.0, "duration_s": 0.5, "speed_m_s": 3.0,
                                        "shape": "constant"}}
SCENARIO_BAD = [("duration_s", "long"), ("duration_s", -1.0), ("setpoint_m", 1e9),
                ("initial_position_m", [0.0, 0.0]), ("initial_position_m", "here"),
                ("gust.speed_m_s", 500.0), ("gust.shape", "square"), ("gust.start_s", None),
                ("gust", [1, 2]), ("setpont_m", 1.0), ("gust.sped_m_s", 1.0)]


@settings(max_examples=25, deadline=None, derandomize=True)
@given(bad=st.sampled_from(SCENARIO_BAD), malformed=st.booleans())
def test_generated_scenarios_are_refused_in_one_line_naming_the_field(tmp_path_factory, bad, malformed):
    import contextlib
    import io

    name, value = bad
    mission = yaml.safe_load(yaml.safe_dump(SCENARIO))
    *outer, leaf = name.split(".")
    (mission[outer[0]] if outer else mission)[leaf] = value
    text = yaml.safe_dump({"mission": mission}, sort_keys=False)
    if malformed:
        text = text.replace("setpoint_m:", "setpoint_m: [", 1)
    tmp = tmp_path_factory.mktemp("scenario")
    path = tmp / "generated.yaml"
    path.write_text(text)
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        status = bringup_main(["--headless", "--scenario", str(path), "--out", str(tmp / "o")])
    assert status == 2, out.getvalue() + err.getvalue()
    assert out.getvalue() == ""
    (line,) = err.getvalue().strip().splitlines()
    assert line.startswith("[hover_bringup] error: ") and "Traceback" not in line
    if not malformed:
        assert leaf in line, line
    assert not (tmp / "o").exists() or not any((tmp / "o").iterdir())  # nothing flown
