"""Recording without the mcap packages (a stock install after rosdep): one line, nothing started."""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "fuzzy_hover_control"
HINT = "pip install mcap mcap-ros2-support"


def _module_with(text: str):
    """The package's module whose source holds ``text``, wherever the package keeps it."""
    found = [p for p in sorted((PACKAGE / "fuzzy_hover_control").rglob("*.py")) if text in p.read_text()]
    assert len(found) == 1, f"{text!r} in {found}"
    return importlib.import_module(".".join(found[0].relative_to(PACKAGE).with_suffix("").parts))


bringup = _module_with('prog="hover_bringup"')
recorder = _module_with("def mcap_missing(")


@pytest.fixture
def no_mcap(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(recorder.importlib.util, "find_spec",
                        lambda name, *a: None if name in ("mcap", "mcap_ros2") else real(name, *a))


def test_mcap_missing_is_none_where_mcap_is_installed():
    assert recorder.mcap_missing() is None  # make test's .venv has the pins


def test_mcap_missing_names_both_packages_and_the_pip_command(no_mcap):
    line = recorder.mcap_missing()
    assert "\n" not in line and line.endswith(HINT)
    assert "mcap and mcap_ros2 not found" in line


def test_hover_record_refuses_before_it_creates_the_file(no_mcap, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        recorder.main([str(tmp_path / "x.mcap")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("[hover_record] error: recording to MCAP needs") and err.endswith(HINT)
    assert not (tmp_path / "x.mcap").exists()


def test_hover_bringup_record_refuses_before_any_node_starts(no_mcap, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(bringup, "fly_ros", lambda *a, **k: pytest.fail("a node was started"))
    status = bringup.main(["--record", "--scenario", "step_1m", "--out", str(tmp_path / "r")])
    assert status == bringup.EXIT_BAD_START
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and HINT in err[0] and err[0].endswith("(or fly without --record)")
    assert not (tmp_path / "r").exists()
