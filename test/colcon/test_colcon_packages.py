"""Each ROS package under src/ is complete for a colcon workspace: package.xml names every
package its code imports (function-level imports too), setup.py installs every executable of the
one table (regrasp_bringup.executables) and its data files. No ROS is started."""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from regrasp_testing.rosdep import PIP_ONLY, ROSDEP

from regrasp_bringup.executables import EXECUTABLES

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "src"
PYTHON_PACKAGES = sorted(
    p.parent.name for p in SRC.glob("*/setup.py") if (p.parent / "package.xml").is_file()
)


def imports_of(package: str) -> set[str]:
    mods: set[str] = set()
    for f in (SRC / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                mods |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return {m for m in mods if m not in sys.stdlib_module_names and m != package}


def depends_of(package: str) -> set[str]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    tags = ("depend", "exec_depend", "build_export_depend")
    return {el.text.strip() for t in tags for el in root.iter(t) if el.text}


def setup_call(package: str) -> ast.Call:
    tree = ast.parse((SRC / package / "setup.py").read_text())
    calls = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Call) and getattr(n.func, "id", None) == "setup"
    ]
    assert len(calls) == 1, f"{package}/setup.py: one setup() call expected"
    return calls[0]


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_names_every_import(package):
    """Each import has its rosdep key (or, a ROS package, its name) in package.xml; the modules
    that no rosdistro key installs (PIP_ONLY) are on README's pip line instead."""
    wanted = {ROSDEP.get(m, m) for m in imports_of(package) if m not in PIP_ONLY}
    missing = wanted - depends_of(package)
    assert not missing, f"{package}/package.xml lacks exec_depend on {sorted(missing)}"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_setup_py_installs_the_executables_of_the_table(package):
    kw = {k.arg: k.value for k in setup_call(package).keywords}
    scripts: list[str] = []
    if "entry_points" in kw:
        scripts = ast.literal_eval(kw["entry_points"]).get("console_scripts", [])
    got = {s.split("=")[0].strip(): s.split("=")[1].strip() for s in scripts}
    assert got == EXECUTABLES.get(package, {}), f"{package}/setup.py console_scripts"


def test_every_table_executable_is_also_a_console_script_of_the_venv():
    import tomllib

    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    targets = set(scripts.values())
    for package, exes in EXECUTABLES.items():
        for exe, target in exes.items():
            assert target in targets, f"{package} {exe} ({target}) is not in pyproject scripts"


def test_build_dir_is_ignored_by_colcon_and_vendor_too():
    assert (REPO / "vendor" / "COLCON_IGNORE").is_file()
    assert "COLCON_IGNORE" in (REPO / "Makefile").read_text()


def test_pyproject_declares_every_third_party_import():
    """`pip install .` pulls what the code imports: each distribution is a dependency, other than
    ROS packages (in the ament index: the two ros-jazzy metapackages bring them, `make setup`
    builds regrasp_interfaces and tf2_msgs) and this project."""
    import importlib.metadata
    import re
    import tomllib

    from ament_index_python.packages import get_packages_with_prefixes

    ros_packages = set(get_packages_with_prefixes())

    deps = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["dependencies"]
    declared = {re.split(r"[\[<>=; ]", d, maxsplit=1)[0].lower().replace("_", "-") for d in deps}
    dists = importlib.metadata.packages_distributions()
    missing = {}
    for package in PYTHON_PACKAGES:
        for mod in imports_of(package):
            if mod in ros_packages:
                continue
            for dist in dists.get(mod, []):
                name = dist.lower().replace("_", "-")
                if name != "regrasp" and name not in declared:
                    missing[mod] = name
    assert not missing, f"imported but not in pyproject.toml's dependencies: {missing}"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_every_folder_of_python_modules_is_a_regular_package(package):
    """setup.py's find_packages() installs only folders with an __init__.py: a namespace folder
    works in the editable venv and is missing from a colcon install space (as
    regrasp_perception was). `make colcon-check` proves the install; this is its fast half."""
    root = SRC / package / package
    missing = sorted(
        str(d.relative_to(SRC))
        for d in [root, *(p.parent for p in root.rglob("*.py"))]
        if not (d / "__init__.py").is_file()
    )
    assert not missing, f"no __init__.py in {sorted(set(missing))}"


def test_packaging_takes_apt_jazzys_python_and_the_simulator_is_an_extra_there():
    """Python 3.12 (Ubuntu 24.04's, apt Jazzy's) is allowed; pybullet, which has no 3.12 wheel,
    is a plain dependency on 3.11 only and the extra `sim` everywhere."""
    import tomllib

    from packaging.requirements import Requirement
    from packaging.specifiers import SpecifierSet

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    allowed = SpecifierSet(project["requires-python"])
    assert "3.11" in allowed and "3.12" in allowed, project["requires-python"]
    deps = [Requirement(d) for d in project["dependencies"]]

    def required_on(version: str) -> set[str]:
        env = {"python_version": version, "python_full_version": version + ".0"}
        return {d.name for d in deps if d.marker is None or d.marker.evaluate(env)}

    assert "pybullet" in required_on("3.11")
    assert "pybullet" not in required_on("3.12")
    assert {"pin", "rosbags", "numpy"} <= required_on("3.12")
    extras = {Requirement(d).name for d in project["optional-dependencies"]["sim"]}
    assert "pybullet" in extras
