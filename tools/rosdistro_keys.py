"""Write tools/rosdistro_keys.txt: the rosdep keys and the ROS 2 Jazzy packages that rosdistro has.

    python tools/rosdistro_keys.py ROSDISTRO_CLONE > tools/rosdistro_keys.txt

ROSDISTRO_CLONE is a git clone of github.com/ros/rosdistro (nothing is fetched: this tool reads
the clone's HEAD with git). The list holds every key of rosdep/base.yaml and rosdep/python.yaml
that resolves on Ubuntu 24.04 noble, Jazzy's platform (a rule for `ubuntu`, for `noble` or `*`,
that is not null: rosdep resolves a key only where it has a rule), then every package released
in jazzy/distribution.yaml, one a line: `KEY<TAB>SOURCE`. test/colcon/test_colcon_rosdep.py
checks every dependency of the package.xml files against it. Regenerate it from a newer clone to
take in keys added since.
"""

from __future__ import annotations

import subprocess
import sys

import yaml

ROSDEP_FILES = ("rosdep/base.yaml", "rosdep/python.yaml")
DISTRIBUTION = "jazzy/distribution.yaml"
UBUNTU = "noble"
INSTALLERS = {"apt", "pip", "source", "packages"}


def resolves(rule, codename: str = UBUNTU) -> bool:
    """Whether a rosdep rule for one OS (a list of packages, an installer's mapping, or a mapping
    by release codename with `*` for the others) gives packages on `codename`."""
    if rule is None:
        return False
    if isinstance(rule, list):
        return True
    if isinstance(rule, dict):
        if INSTALLERS & set(rule):
            return True
        if codename in rule:
            return resolves(rule[codename], codename)
        if "*" in rule:
            return resolves(rule["*"], codename)
    return False


def _show(clone: str, path: str) -> str:
    return subprocess.run(
        ["git", "-C", clone, "show", f"HEAD:{path}"], check=True, capture_output=True, text=True
    ).stdout


def main() -> int:
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    clone = sys.argv[1]
    head = subprocess.run(
        ["git", "-C", clone, "log", "-1", "--format=%H %cs"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    rows: list[tuple[str, str]] = []
    for path in ROSDEP_FILES:
        rules = yaml.safe_load(_show(clone, path))
        rows += sorted((k, path) for k, v in rules.items() if resolves((v or {}).get("ubuntu")))
    dist = yaml.safe_load(_show(clone, DISTRIBUTION))
    released = set()
    for name, repo in dist["repositories"].items():
        release = repo.get("release")
        if release and release.get("version"):
            released |= set(release.get("packages", [name]))
    rows += sorted((p, DISTRIBUTION) for p in released)
    print(f"# rosdistro keys: github.com/ros/rosdistro at commit {head[0]} ({head[1]}).")
    print("# Written by `python tools/rosdistro_keys.py ROSDISTRO_CLONE`: the keys of")
    print("# rosdep/base.yaml and rosdep/python.yaml that resolve on ubuntu noble, and the")
    print("# packages released in jazzy/distribution.yaml. Do not edit by hand: regenerate it.")
    for key, src in rows:
        print(f"{key}\t{src}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
