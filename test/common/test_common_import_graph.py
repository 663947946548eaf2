"""No import circle anywhere under src/: the imports are read with ast (nothing is imported).

Every `import` and `from ... import` counts, at module level or inside a function (a circle through
a function-level import is still a circle: it only fails later). An edge goes to the module named
(or to the module `from a import b` names when a.b is a module of ours), and to the packages above
it whose __init__ runs first, except the importer's own packages (already being imported).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from regrasp_bringup.results_code import SRC_DIR, project_modules
from regrasp_bringup.results_code import imported_modules as imported_names

SRC = Path(__file__).resolve().parents[2] / "src"


def imports_of(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The modules of ours that importing `name` imports: results_code's reading of its imports,
    each with the packages above it, less the importer's own packages."""
    own = {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 2)}
    found: set[str] = set()
    for target in imported_names(name, path):
        parts = target.split(".")
        for i in range(1, len(parts) + 1):
            mod = ".".join(parts[:i])
            if mod in modules and mod not in own:
                found.add(mod)
    return found


def import_graph(src: Path = SRC) -> dict[str, set[str]]:
    modules = project_modules(src.parent)
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle as [a, b, ..., a], or None (iterative depth-first search)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in sorted(graph):
        if state.get(root):
            continue
        path = [root]
        stack = [iter(sorted(graph[root]))]
        state[root] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
                continue
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph.get(nxt, ()))))
    return None


def test_the_walker_sees_the_packages_and_their_imports():
    graph = import_graph()
    assert "regrasp_common.config" in graph and "regrasp_control.core.state_machine" in graph
    assert "regrasp_common.errors" in graph["regrasp_common.config"]
    assert "regrasp_common.spec" in graph["regrasp_common.sections.control"]


@pytest.mark.parametrize(
    "files, circle",
    [
        ({"a.py": "import pk.b\n", "b.py": "from pk import a\n"}, True),
        ({"a.py": "def f():\n    from . import b\n", "b.py": "from .a import f\n"}, True),
        ({"a.py": "import pk.b\n", "b.py": "import os\n"}, False),
    ],
)
def test_a_circle_is_found_also_through_a_function_level_import(tmp_path, files, circle):
    pkg = tmp_path / SRC_DIR / "dist" / "pk"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    for name, text in files.items():
        (pkg / name).write_text(text)
    cycle = find_cycle(import_graph(tmp_path / SRC_DIR))
    assert (cycle is not None) == circle, cycle


def test_no_import_circle_under_src():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle or [])


def test_the_leaf_modules_import_nothing_of_ours_but_each_other():
    graph = import_graph()
    assert graph["regrasp_common.errors"] == set()
    assert graph["regrasp_common.spec"] <= {"regrasp_common.errors"}
