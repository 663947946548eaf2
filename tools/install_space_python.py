"""Run Python from a colcon install space alone: `make colcon-check`'s isolated interpreter.

    python -I -S install_space_python.py INSTALL VENV SOURCES run EXE [ARGS...]
    python -I -S install_space_python.py INSTALL VENV SOURCES import SRC_DIR

Paths are compared as given, links not followed (the venv may lie inside the repository: its
entries are reached through the links). `-I` drops PYTHONPATH, the user site and the script's
folder, `-S` the site-packages of the interpreter (and with them the venv's `.pth` files). This
script then puts on sys.path, in order: the install space's site-packages (what `source
install/setup.bash` gives), and a copy of the venv's site-packages made of links to every entry
but the editable install of this repository (`__editable__*` and the `regrasp` dist-info), whose
`.pth` files it processes as site would (rclpy's wheels, pinocchio's cmeel prefix). So a module
of src/ that colcon did not install cannot be imported from the source tree; a path inside one
of SOURCES (folders, `:`-separated: the repository, the workspace's src/) on sys.path, or a
regrasp module imported from outside INSTALL, is an error.

`run` executes an installed executable (lib/<package>/<executable>) as its `__main__`. `import`
imports every module of the install space's regrasp_* packages, and compares them with the
modules of SRC_DIR/*/<package>/ (the ROS packages of the source tree): each module of the source
tree must be installed. Exit 0 when all is well, 1 with the list of what is not.
"""

from __future__ import annotations

import importlib
import os
import runpy
import site
import sys
import tempfile
from pathlib import Path

HIDDEN_PREFIXES = ("__editable__", "regrasp-")  # the venv's editable install of this repository


def _filtered_site(venv_site: Path, where: Path) -> Path:
    """A folder (in `where`) of links to venv_site's entries, less the editable install."""
    farm = Path(tempfile.mkdtemp(prefix="regrasp_site_", dir=where))
    for entry in sorted(venv_site.iterdir()):
        if entry.name.startswith(HIDDEN_PREFIXES) or entry.name == "__pycache__":
            continue
        (farm / entry.name).symlink_to(entry)
    return farm


def _setup_path(install: Path, venv: Path, sources: list[Path]) -> Path:
    sites = sorted(install.glob("lib/python3*/site-packages"))
    if len(sites) != 1:
        sys.exit(f"install-space python: no single lib/python3*/site-packages in {install}")
    venv_sites = sorted(venv.glob("lib/python3*/site-packages"))
    if len(venv_sites) != 1:
        sys.exit(f"install-space python: no single lib/python3*/site-packages in {venv}")
    sys.path.insert(0, str(sites[0]))
    # What site.venv() would set (it is skipped with -S): rclpy's wheels find their libraries
    # from sys.prefix, re-executing the interpreter once with LD_LIBRARY_PATH set.
    sys.prefix = sys.exec_prefix = os.path.abspath(venv)
    site.addsitedir(str(_filtered_site(venv_sites[0], install.parent)))
    for p in sys.path:
        for src in sources:
            if p and Path(os.path.abspath(p)).is_relative_to(os.path.abspath(src)):
                sys.exit(f"install-space python: sys.path holds {p}, inside the source tree {src}")
    return sites[0]


def _check_origin(install: Path) -> list[str]:
    """Loaded regrasp_* modules (but the msg package, built into the venv) not from INSTALL."""
    bad = []
    inst = os.path.abspath(install)
    for name, mod in sorted(sys.modules.items()):
        top = name.split(".")[0]
        if not top.startswith("regrasp_") or top == "regrasp_interfaces":
            continue
        f = getattr(mod, "__file__", None)
        if f is None or not Path(os.path.abspath(f)).is_relative_to(inst):
            bad.append(f"{name} from {f}")
    return bad


def _modules(root: Path) -> set[str]:
    """Dotted names of the modules of the packages (folders) under root."""
    out = set()
    for f in root.rglob("*.py"):
        rel = f.relative_to(root).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        out.add(".".join(parts))
    return out


def import_all(install: Path, site_dir: Path, src: Path) -> int:
    installed: set[str] = set()
    for pkg in sorted(site_dir.glob("regrasp_*")):
        if pkg.is_dir() and pkg.name.isidentifier() and pkg.name != "regrasp_interfaces":
            installed |= {f"{pkg.name}.{m}" if m else pkg.name for m in _modules(pkg)}
            installed.add(pkg.name)
    wanted: set[str] = set()
    for xml in sorted(src.glob("*/package.xml")):
        pkg_dir = xml.parent / xml.parent.name
        if (xml.parent / "setup.py").is_file() and pkg_dir.is_dir():
            wanted |= {f"{pkg_dir.name}.{m}" if m else pkg_dir.name for m in _modules(pkg_dir)}
            wanted.add(pkg_dir.name)
    problems = [f"not installed: {m}" for m in sorted(wanted - installed)]
    for name in sorted(installed):
        try:
            importlib.import_module(name)
        except Exception as exc:  # every failure is reported, then the check fails
            problems.append(f"import {name}: {type(exc).__name__}: {exc}")
    problems += [f"imported from outside the install space: {b}" for b in _check_origin(install)]
    for p in problems:
        print(f"colcon-check: FAIL {p}", file=sys.stderr)
    print(f"colcon-check: {len(installed)} installed modules imported, {len(wanted)} in src/")
    return 1 if problems else 0


def run(install: Path, exe: Path, args: list[str]) -> None:
    sys.argv = [str(exe), *args]
    try:
        runpy.run_path(str(exe), run_name="__main__")
    finally:
        bad = _check_origin(install)
        if bad:
            print(f"colcon-check: imported from outside the install space: {bad}", file=sys.stderr)
            os._exit(1)


def main() -> int:
    if sys.flags.isolated == 0 or sys.flags.no_site == 0:
        sys.exit("install-space python: run with python -I -S")
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    install, venv = Path(sys.argv[1]), Path(sys.argv[2])
    sources = [Path(s) for s in sys.argv[3].split(":") if s]
    site_dir = _setup_path(install, venv, sources)
    if sys.argv[4] == "import" and len(sys.argv) == 6:
        return import_all(install, site_dir, Path(sys.argv[5]))
    if sys.argv[4] == "run" and len(sys.argv) >= 6:
        run(install, Path(sys.argv[5]), sys.argv[6:])
        return 0
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main())
