"""Each package.xml lists exactly what its code imports, as rosdep keys.

`rosdep install --from-paths src --ignore-src -y` installs what package.xml
names, so a missing key is a node that fails on a stock install and an extra
one is an apt package installed for nothing. The imports are found by reading
the sources (an AST scan, so moved or new modules are seen), mapped to rosdep
keys, and compared with the dependency tags:

* the package's own modules -> ``exec_depend`` (or ``depend``);
* imports only its tests make -> ``test_depend``;
* ``setup.py`` -> ``buildtool_depend``.
"""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src"
PYTHON_PACKAGES = ("quad_sim", "fuzzy_hover_control")
WORKSPACE_PACKAGES = ("quad_sim", "fuzzy_hover_control", "hover_msgs")

# Python modules that are not ROS packages -> their rosdep key (rosdistro's python.yaml).
MODULE_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "pytest": "python3-pytest",
    "hypothesis": "python3-hypothesis",
    "setuptools": "python3-setuptools",
}
# Modules with no apt package behind a rosdep key: allowed only in tests, or imported
# lazily (inside a function) by code that says in one line how to get them.
NO_ROSDEP_KEY = {
    "mcap": "pip install mcap mcap-ros2-support (recording)",
    "mcap_ros2": "pip install mcap mcap-ros2-support (recording)",
    "foxglove": "pip install foxglove-sdk (the live view, hover_view)",
    "skfuzzy": "pip: scikit-fuzzy, a test-only reference implementation",
    "control": "pip: control (python-control), a test-only reference",
    "dask": "pip install dask distributed (hover_tune --workers > 1 or --scheduler)",
    "distributed": "pip install dask distributed (hover_tune --workers > 1 or --scheduler)",
    "psutil": "pip: psutil, a dependency of distributed (the Dask tests look at its processes)",
}
# ROS packages the code imports: their module name is their rosdep key.
# tf2_msgs is one too: on the wheel set-up the workspace builds it from vendor/ (outside
# src/, so `rosdep install --from-paths src --ignore-src` installs the install's own).
ROS_MODULES = ("rclpy", "std_msgs", "std_srvs", "geometry_msgs", "nav_msgs", "sensor_msgs", "rosgraph_msgs",
               "builtin_interfaces", "rcl_interfaces", "ament_index_python", "tf2_msgs", "visualization_msgs",
               *WORKSPACE_PACKAGES)


def imports_of(paths: list[Path]) -> dict[str, list[str]]:
    """Top-level module -> 'file:line (lazy)' of each absolute import in ``paths``."""
    found: dict[str, list[str]] = {}
    for path in paths:
        tree = ast.parse(path.read_text(), filename=str(path))
        lazy_lines = {n.lineno for f in ast.walk(tree)
                      if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                      for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            where = f"{path.relative_to(ROOT)}:{node.lineno}"
            if node.lineno in lazy_lines:
                where += " (lazy)"
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "__future__":
                    found.setdefault(top, []).append(where)
    return found


def rosdep_key(module: str) -> str:
    if module in ROS_MODULES:
        return module
    if module in MODULE_KEYS:
        return MODULE_KEYS[module]
    raise KeyError(module)


def declared(package: str) -> dict[str, set[str]]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    tags = {}
    for tag in ("depend", "exec_depend", "test_depend", "buildtool_depend", "build_depend"):
        tags[tag] = {e.text.strip() for e in root.findall(tag) if e.text}
    return tags


def _sources(package: str) -> tuple[list[Path], list[Path], list[Path]]:
    base = SRC / package
    runtime = sorted((base / package).rglob("*.py"))
    tests = sorted((base / "test").rglob("*.py"))
    return runtime, tests, [base / "setup.py"]


def _keys(found: dict[str, list[str]], package: str) -> set[str]:
    unknown = sorted(m for m in found if m != package and m not in NO_ROSDEP_KEY
                     and m not in ROS_MODULES and m not in MODULE_KEYS)
    assert not unknown, (f"{package}: imports with no rosdep key known to this test: "
                         f"{ {m: found[m] for m in unknown} }; add them to MODULE_KEYS, ROS_MODULES "
                         "or NO_ROSDEP_KEY")
    return {rosdep_key(m) for m in found if m != package and m not in NO_ROSDEP_KEY}


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_exec_depend_is_what_the_code_imports(package):
    runtime, _, _ = _sources(package)
    want = _keys(imports_of(runtime), package)
    tags = declared(package)
    have = tags["exec_depend"] | tags["depend"]
    assert sorted(want - have) == [], f"{package}/package.xml misses exec_depend of these imports"
    assert sorted(have - want) == [], f"{package}/package.xml lists exec_depend its code never imports"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_test_depend_is_what_only_the_tests_import(package):
    runtime, tests, _ = _sources(package)
    runtime_keys = _keys(imports_of(runtime), package)
    want = _keys(imports_of(tests), package) - runtime_keys
    have = declared(package)["test_depend"]
    assert sorted(want - have) == [], f"{package}/package.xml misses test_depend of its tests' imports"
    assert sorted(have - want) == [], f"{package}/package.xml lists test_depend no test imports"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_buildtool_depend_is_what_setup_py_imports(package):
    _, _, setup = _sources(package)
    want = _keys(imports_of(setup), package)
    assert declared(package)["buildtool_depend"] == want


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_modules_without_an_apt_package_are_imported_lazily(package):
    """`import mcap` at module level would stop every node where apt cannot install it."""
    runtime, _, _ = _sources(package)
    found = imports_of(runtime)
    eager = {m: [w for w in found[m] if not w.endswith("(lazy)")] for m in NO_ROSDEP_KEY if m in found}
    assert {m: w for m, w in eager.items() if w} == {}


def test_interface_package_depends_on_the_packages_its_fields_use():
    fields = set()
    for path in sorted((SRC / "hover_msgs").glob("*/*.*")):
        if path.suffix not in (".msg", ".srv", ".action"):
            continue
        for raw in path.read_text().splitlines():
            words = raw.split("#", 1)[0].split()
            if not words or words[0] == "---":
                continue
            type_name = words[0].split("[", 1)[0]
            if "/" in type_name:
                fields.add(type_name.split("/", 1)[0])
            elif type_name == "Header":
                fields.add("std_msgs")
    tags = declared("hover_msgs")
    assert fields - {"hover_msgs"} == tags["depend"], "hover_msgs/package.xml <depend> vs fields"
    assert tags["buildtool_depend"] == {"ament_cmake", "rosidl_default_generators"}
    assert tags["exec_depend"] == {"rosidl_default_runtime"}


def test_the_scan_sees_lazy_and_eager_imports(tmp_path, monkeypatch):
    """The scanner itself: a module-level import, one inside a function, stdlib skipped."""
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    src = tmp_path / "m.py"
    src.write_text("import os\nimport numpy as np\nfrom yaml import safe_load\n"
                   "def f():\n    from mcap.writer import Writer\n    return Writer\n")
    found = imports_of([src])
    assert found == {"numpy": ["m.py:2"], "yaml": ["m.py:3"], "mcap": ["m.py:5 (lazy)"]}
    assert {rosdep_key("numpy"), rosdep_key("yaml"), rosdep_key("rclpy")} == {
        "python3-numpy", "python3-yaml", "rclpy"}
    with pytest.raises(KeyError):
        rosdep_key("mcap")
