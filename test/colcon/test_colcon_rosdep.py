"""Every dependency the package.xml files name is a key rosdep can resolve on Jazzy's Ubuntu (a
rosdistro key, tools/rosdistro_keys.txt, written from a clone of ros/rosdistro) or a package of
this workspace; what no key installs is on README's pip line, and that line names the PyPI
distributions this repository's venv installs (requirements.lock). No network, no ROS."""

from __future__ import annotations

import importlib.metadata
import re
import xml.etree.ElementTree as ET

import pytest
from regrasp_testing.rosdep import KEYS_FILE, PIP_ONLY, REPO, ROSDEP, rosdistro_keys

SRC = REPO / "src"
WORKSPACE = {ET.parse(p).getroot().findtext("name") for p in SRC.glob("*/package.xml")}
DEP_TAGS = (
    "depend",
    "build_depend",
    "buildtool_depend",
    "build_export_depend",
    "exec_depend",
    "test_depend",
)


def dependencies():
    for xml in sorted(SRC.glob("*/package.xml")):
        root = ET.parse(xml).getroot()
        for tag in DEP_TAGS:
            for el in root.iter(tag):
                yield xml.parent.name, tag, (el.text or "").strip()


def readme_pip_line() -> list[str]:
    """The names on the README's `pip install` line of the ROS user's set-up."""
    lines = [
        ln for ln in (REPO / "README.md").read_text().splitlines() if ln.startswith("pip install ")
    ]
    assert len(lines) == 1, f"README.md: one 'pip install' line expected, found {lines}"
    return lines[0].split("#")[0].split()[2:]


def test_the_key_list_names_its_source_and_holds_rosdistro_keys():
    head = KEYS_FILE.read_text().splitlines()[0]
    assert re.search(r"ros/rosdistro at commit [0-9a-f]{40}", head), head
    keys = rosdistro_keys()
    # a few keys of each source, as a check that the file was read whole
    assert keys["python3-numpy"] == "rosdep/python.yaml"
    assert keys["cmake"] == "rosdep/base.yaml"
    assert keys["rclpy"] == "jazzy/distribution.yaml"
    assert len(keys) > 3000


@pytest.mark.parametrize("package,tag,key", list(dependencies()))
def test_every_dependency_is_a_rosdistro_key_or_a_workspace_package(package, tag, key):
    assert key in rosdistro_keys() or key in WORKSPACE, (
        f"{package}/package.xml <{tag}>{key}</{tag}>: no such rosdistro key (rosdep cannot "
        f"resolve it on Ubuntu noble); see {KEYS_FILE.relative_to(REPO)}, or put the module in "
        "test/regrasp_testing/rosdep.py's PIP_ONLY and README's pip line"
    )


def test_the_module_table_names_only_rosdistro_keys():
    keys = rosdistro_keys()
    assert not {k for k in ROSDEP.values() if k not in keys}
    assert not set(PIP_ONLY) & set(ROSDEP)


def test_readme_pip_line_is_what_no_key_installs_as_the_venv_has_it():
    names = readme_pip_line()
    assert sorted(names) == sorted(set(PIP_ONLY.values())), (
        f"README's pip line {names}: the distributions of the modules without a rosdistro key "
        f"are {sorted(set(PIP_ONLY.values()))}"
    )
    lock = {
        re.split(r"[=<>\[; ]", ln, maxsplit=1)[0].lower()
        for ln in (REPO / "requirements.lock").read_text().splitlines()
        if ln and not ln.startswith("#")
    }
    for name in names:
        assert name.lower() in lock, f"README's pip line names {name}, not in requirements.lock"
        importlib.metadata.version(name)  # installed in the venv under this name
