"""Every module of the three packages imports under ``python -OO`` (no docstrings,
no asserts), and the tools' parsers build there: nothing needs ``__doc__`` to
import or to parse (the code below checks without assert, which -OO strips)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros  # the nodes' modules import rclpy and the interfaces

ROOT = Path(__file__).resolve().parents[1]


def _modules() -> list[str]:
    out = []
    for pkg in ("quad_sim", "fuzzy_hover_control"):
        base = ROOT / "src" / pkg
        for path in sorted((base / pkg).rglob("*.py")):
            rel = path.relative_to(base).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out.append(".".join(parts))
    return out + ["hover_msgs.msg", "hover_msgs.srv"]


def test_the_module_list_is_the_packages():
    mods = _modules()
    assert "quad_sim.nodes.sim_node" in mods and "fuzzy_hover_control.cli.bringup" in mods
    assert len(mods) > 60


def test_every_module_imports_under_python_OO_and_the_parsers_build():
    code = "\n".join([
        "import importlib",
        f"for name in {_modules()!r}:",
        "    importlib.import_module(name)",
        "from fuzzy_hover_control.cli import bringup, tune, results",
        "for parse in (bringup.parse_args, tune.parse_args):",
        "    try:",
        "        parse(['--help'])",
        "    except SystemExit as exc:",
        "        if exc.code != 0:",
        "            raise RuntimeError(f'{parse.__module__} --help: exit {exc.code}')",
        "try:",
        "    results.main(['--help'])",
        "except SystemExit as exc:",
        "    if exc.code != 0:",
        "        raise RuntimeError(f'hover_results --help: exit {exc.code}')",
        "print('imported')",
    ])
    res = subprocess.run([sys.executable, "-OO", "-c", code], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.rstrip().endswith("imported")
