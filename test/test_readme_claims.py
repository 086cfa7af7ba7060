"""Every test the README and docs cite exists, where they say it is.

A README row or a docs sentence that names a test (``test_foo``, a module
``test/test_bar.py`` or ``path/test_bar.py::test_baz``, and ``::test_qux``
after it for another test of the same file) is a claim that this test checks
what the row says. A renamed or deleted test would leave the claim pointing at
nothing; this test fails on such a citation. ROS-free: it reads text only.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TEST_DIRS = [ROOT / "test", *sorted((ROOT / "src").glob("*/test"))]

_DEF = re.compile(r"^\s*(?:async\s+)?def\s+(test_\w+)\s*\(", re.MULTILINE)
# A path to a test module (optionally with ::name), a bare ::name, or a bare name.
_CITATION = re.compile(r"(?P<path>[\w./-]*test_\w+\.py)(?:::(?P<qual>test_\w+))?"
                       r"|::(?P<more>test_\w+)"
                       r"|(?<![\w/.:])(?P<name>test_\w+)")


def _test_files() -> list[Path]:
    return sorted(p for d in TEST_DIRS for p in d.rglob("test_*.py"))


def _defined() -> tuple[dict[Path, set[str]], set[str]]:
    """Test functions per module, and every test name (functions and modules)."""
    per_file = {p: set(_DEF.findall(p.read_text())) for p in _test_files()}
    names = {n for found in per_file.values() for n in found} | {p.stem for p in per_file}
    return per_file, names


def citations(text: str) -> list[tuple[int, str | None, str]]:
    """(line number, module path or None, test name) of each citation in ``text``.

    A bare ``::name`` belongs to the last module path cited before it on the line.
    """
    out: list[tuple[int, str | None, str]] = []
    for number, line in enumerate(text.splitlines(), 1):
        module: str | None = None
        for m in _CITATION.finditer(line):
            if m["path"]:
                module = m["path"]
                out.append((number, module, Path(module).stem))
                if m["qual"]:
                    out.append((number, module, m["qual"]))
            elif m["more"]:
                out.append((number, module, m["more"]))
            else:
                out.append((number, None, m["name"]))
    return out


def _problem(module: str | None, name: str, per_file: dict[Path, set[str]],
             names: set[str]) -> str | None:
    if module is None:
        return None if name in names else f"{name} is defined nowhere under test/ or src/*/test"
    # A bare file name (test_batch.py) is the one module of that name.
    matches = [p for p in per_file if p == ROOT / module or ("/" not in module and p.name == module)]
    if len(matches) != 1:
        return f"{module} is not one test module of the workspace ({len(matches)} found)"
    (path,) = matches
    if name != path.stem and name not in per_file[path]:
        return f"{module} defines no {name}"
    return None


def test_citations_are_found_in_the_documents():
    """The scan sees the citations it is meant to check (a regex that matched nothing would pass)."""
    text = "`test/test_bringup.py::test_a`, `::test_b`; `test_c` and src/x/test/test_d.py"
    assert citations(text) == [(1, "test/test_bringup.py", "test_bringup"),
                               (1, "test/test_bringup.py", "test_a"),
                               (1, "test/test_bringup.py", "test_b"),
                               (1, None, "test_c"),
                               (1, "src/x/test/test_d.py", "test_d")]
    found = [c for doc in DOCUMENTS for c in citations(doc.read_text())]
    assert len(found) >= 50, found
    per_file, names = _defined()
    assert _problem(None, "test_no_such_test_anywhere", per_file, names)
    assert _problem("test/test_bringup.py", "test_no_such_test_anywhere", per_file, names)
    assert _problem("test/test_no_such_module.py", "test_no_such_module", per_file, names)
    assert _problem("test_batch.py", "test_batch", per_file, names) is None


def test_every_cited_test_exists_where_it_is_cited():
    per_file, names = _defined()
    stale = [f"{doc.relative_to(ROOT)}:{number}: {problem}"
             for doc in DOCUMENTS
             for number, module, name in citations(doc.read_text())
             if (problem := _problem(module, name, per_file, names))]
    assert not stale, "\n".join(stale)
