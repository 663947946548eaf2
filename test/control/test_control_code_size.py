"""The control package stays readable (issue #27): no file under src/regrasp_control/ over 400
lines, no function over 60, no class over 300. A newcomer reads one phase, one layer or one node's
plumbing at a time; a grown one is split by what it is, not raised here."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "regrasp_control"
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
MAX_CLASS_LINES = 300


def _sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def oversized(path: Path) -> list[str]:
    """What in `path` is over the limits, each named with its length."""
    text = path.read_text()
    out = []
    lines = text.count("\n")
    if lines > MAX_FILE_LINES:
        out.append(f"{path.name}: {lines} lines > {MAX_FILE_LINES}")
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            kind, limit = (
                ("class", MAX_CLASS_LINES)
                if isinstance(node, ast.ClassDef)
                else ("def", MAX_FUNCTION_LINES)
            )
            if length > limit:
                out.append(f"{path.name}: {kind} {node.name} {length} lines > {limit}")
    return out


def test_the_package_has_sources():
    assert len(_sources()) > 20  # the path is right: the limits below judge real files


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_file_function_or_class_over_the_limits(path):
    assert oversized(path) == []


def test_the_check_sees_an_oversized_function_and_class(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES + 1))
    f = tmp_path / "big.py"
    f.write_text(f"def long():\n{body}\n")
    assert oversized(f) == [f"big.py: def long {MAX_FUNCTION_LINES + 2} lines > 60"]
    methods = "\n".join(f"    def m{i}(self):\n        return {i}\n" for i in range(140))
    f.write_text(f"class Big:\n{methods}")
    found = oversized(f)
    assert any(s.startswith("big.py: class Big") for s in found)
    assert any(s.startswith("big.py: ") and "lines > 400" in s for s in found)
