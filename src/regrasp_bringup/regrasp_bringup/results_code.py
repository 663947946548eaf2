"""Results carry their code: the sources a result producer depends on, and their digest.

A producer's sources are found, not declared: the import closure (every `import` and `from ...
import`, at any depth of a module, relative ones resolved) of the `regrasp` subcommands its
commands run and of the module that defines its `collect`, over the project's packages under
src/. A command that starts nodes (its closure holds the launcher or the graph) also depends on
every node executable (`regrasp_bringup.executables`), whose modules are started by name. Beside
the Python: the data files of every package the closure touches (URDFs, meshes, DDS profiles)
and every shipped configuration under config/ (a producer names some on its command lines; all
of them is the simpler superset).

`regrasp results` writes `code: {digest, files}` into each results/<name>.json (the files'
SHA-256 at the start of the run); `regrasp results --check` names each result whose sources
changed since (`stale_results`), and `--check --strict` fails on one.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
from pathlib import Path

RESULTS_DIR = "results"
SRC_DIR = "src"
CONFIG_DIR = "config"
# In a closure, these mean the command starts nodes by name (regrasp_bringup.executables).
NODE_STARTERS = frozenset({"regrasp_bringup.launcher", "regrasp_bringup.graph"})
_SKIP_PARTS = frozenset({"__pycache__", "test", "tests"})


def project_modules(root: Path) -> dict[str, Path]:
    """Module name -> file of every Python module of the project's packages (src/<pkg>/<pkg>/)."""
    mods: dict[str, Path] = {}
    for pkg_dir in sorted((root / SRC_DIR).glob("*/*/__init__.py")):
        base = pkg_dir.parent.parent
        for f in sorted(pkg_dir.parent.rglob("*.py")):
            rel = f.relative_to(base)
            if _SKIP_PARTS & set(rel.parts):
                continue
            parts = list(rel.with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            mods[".".join(parts)] = f
    return mods


def imported_modules(name: str, path: Path) -> set[str]:
    """The module names a module's source imports (relative imports resolved; a `from a import
    b` gives both a and a.b, b being a module or a name in a)."""
    stat = path.stat()
    return set(_imported(name, str(path), stat.st_mtime_ns, stat.st_size))


@functools.lru_cache(maxsize=4096)
def _imported(name: str, path: str, _mtime_ns: int, _size: int) -> frozenset[str]:
    # cached on the file's state: `--check` walks one closure per producer over the same files
    tree = ast.parse(Path(path).read_text(), filename=path)
    package = name if Path(path).name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return frozenset(out)


def import_closure(seeds: set[str], modules: dict[str, Path]) -> set[str]:
    """Every project module reachable from `seeds` by imports (with their parent packages,
    which Python runs first)."""
    todo, seen = [s for s in seeds if s in modules], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        found = imported_modules(name, modules[name])
        parts = name.split(".")
        found.update(".".join(parts[:i]) for i in range(1, len(parts)))
        todo.extend(m for m in found if m in modules and m not in seen)
    return seen


def _node_modules() -> set[str]:
    from regrasp_bringup.executables import EXECUTABLES

    return {target.partition(":")[0] for table in EXECUTABLES.values() for target in table.values()}


def producer_sources(producer, root: Path) -> list[Path]:
    """The files `producer`'s results depend on, sorted (see the module doc)."""
    from regrasp_bringup.cli import SUBCOMMANDS

    modules = project_modules(root)
    seeds = {"regrasp_bringup.cli", producer.collect.__module__, producer.table.__module__}
    seeds.update(SUBCOMMANDS[argv[0]][0] for argv in producer.commands if argv[0] in SUBCOMMANDS)
    closure = import_closure(seeds, modules)
    if closure & NODE_STARTERS:
        closure = import_closure(closure | _node_modules(), modules)
    files = {modules[m] for m in closure}
    for pkg in {m.partition(".")[0] for m in closure}:
        pkg_dir = modules[pkg].parent
        files.update(
            f
            for f in pkg_dir.rglob("*")
            if f.is_file() and f.suffix not in (".py", ".pyc") and not _SKIP_PARTS & set(f.parts)
        )
    files.update(p for p in (root / CONFIG_DIR).rglob("*") if p.is_file())
    return sorted(files)


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def code_record(producer, root: Path) -> dict:
    """{digest, files: {path relative to the root: sha256}} of the producer's sources."""
    files = {
        p.relative_to(root).as_posix(): file_digest(p) for p in producer_sources(producer, root)
    }
    whole = hashlib.sha256("".join(f"{k} {v}\n" for k, v in files.items()).encode()).hexdigest()
    return {"digest": whole, "files": files}


def changed_sources(recorded: dict, current: dict) -> list[str]:
    """The files that differ between two code records: changed, new ('+') and gone ('-')."""
    old, new = recorded.get("files", {}), current["files"]
    out = [f for f in sorted(old.keys() & new.keys()) if old[f] != new[f]]
    out += [f"+{f}" for f in sorted(new.keys() - old.keys())]
    out += [f"-{f}" for f in sorted(old.keys() - new.keys())]
    return out


def stale_results(root: Path, registry: dict, names=None) -> list[str]:
    """'name: why' for each result whose recorded sources are not today's (or that records
    none, or is missing)."""
    out = []
    for name in names or list(registry):
        path = root / RESULTS_DIR / f"{name}.json"
        if not path.is_file():
            out.append(f"{name}: results/{name}.json is missing")
            continue
        recorded = json.loads(path.read_text()).get("code")
        if not recorded:
            out.append(f"{name}: records no code digest (made before results carried their code)")
            continue
        current = code_record(registry[name], root)
        if current["digest"] == recorded.get("digest"):
            continue
        changed = changed_sources(recorded, current)
        shown = ", ".join(changed[:4]) + (
            f" and {len(changed) - 4} more" if len(changed) > 4 else ""
        )
        out.append(f"{name}: its sources changed since it ran ({shown or 'the digest differs'})")
    return out
