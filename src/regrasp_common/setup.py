"""colcon/ament_python build of regrasp_common.

In this repository's venv the root pyproject.toml installs it. Its executables are those of
regrasp_bringup.executables (a test checks that they agree), installed into lib/<package>.
"""

from setuptools import find_packages, setup

package_name = "regrasp_common"


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["fastdds_profile.xml", "fastdds_profile_loopback.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    license="Apache-2.0",
)
