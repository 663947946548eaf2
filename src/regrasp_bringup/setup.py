"""colcon/ament_python build of regrasp_bringup.

In this repository's venv the root pyproject.toml installs it. Its executables are those of
regrasp_bringup.executables (a test checks that they agree), installed into lib/<package>.
"""

import glob
import os

from setuptools import find_packages, setup

package_name = "regrasp_bringup"


def _repo_files(pattern):
    """Files of the repository around the package (config/, the Foxglove layout), relative to the
    package as colcon wants them, when it is built from a clone of the whole repository."""
    here = os.path.dirname(os.path.abspath(__file__))
    found = glob.glob(os.path.join(here, "..", "..", pattern))
    return sorted(os.path.relpath(f, here) for f in found)


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", _repo_files("config/*.yaml")),
        ("share/" + package_name + "/config/ros", _repo_files("config/ros/*.yaml")),
        ("share/" + package_name + "/config/foxglove", _repo_files("config/foxglove/*.json")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder_node = regrasp_bringup.recorder_node:main",
        ]
    },
)
