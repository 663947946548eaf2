"""colcon/ament_python build of regrasp_description.

In this repository's venv the root pyproject.toml installs it. Its executables are those of
regrasp_bringup.executables (a test checks that they agree), installed into lib/<package>.
"""

import glob
import os

from setuptools import find_packages, setup

package_name = "regrasp_description"


def _files(folder: str) -> list[str]:
    """The files of regrasp_description/<folder> (relative to this file, as colcon wants)."""
    return sorted(p for p in glob.glob(f"{package_name}/{folder}/*") if os.path.isfile(p))


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    # the xacro files, the URDFs expanded from them and the meshes: in the module (the simulator
    # and pinocchio find them beside it) and in share/ (package:// URIs, xacro for ROS tools)
    package_data={package_name: ["urdf/*.urdf", "urdf/*.xacro", "meshes/iiwa/*", "config/*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/urdf", _files("urdf")),
        ("share/" + package_name + "/meshes/iiwa", _files("meshes/iiwa")),
        ("share/" + package_name + "/config", _files("config")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "robot_state_node = regrasp_description.robot_state_node:main",
        ]
    },
)
