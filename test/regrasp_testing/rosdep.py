"""Which rosdep key package.xml names for each third-party module the code imports, and which
modules have none (pip installs them: README's pip line). One table for the package tests
(test/colcon/test_colcon_packages.py, test/colcon/test_colcon_rosdep.py).

Every key here is in tools/rosdistro_keys.txt (rosdistro's keys, written from a clone of it);
`*-pip` keys are rosdistro's own keys whose rule is a pip install."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KEYS_FILE = REPO / "tools" / "rosdistro_keys.txt"

# Python module -> rosdep key (ROS packages: their own name, not listed here).
ROSDEP = {
    "numpy": "python3-numpy",
    "cv2": "python3-opencv",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "scipy": "python3-scipy",
    "tqdm": "python3-tqdm",
    "control": "python-control-pip",
    "pybullet": "python3-pybullet-pip",
    "pybullet_data": "python3-pybullet-pip",
    "rosbags": "python3-rosbags-pip",
}

# Python module -> the PyPI distribution that provides it, for modules no rosdistro key installs.
PIP_ONLY = {
    "apsw": "apsw",
    "dask": "dask",
    "distributed": "distributed",
    "mcap": "mcap",
}


def rosdistro_keys() -> dict[str, str]:
    """Key -> where rosdistro has it (rosdep/*.yaml or jazzy/distribution.yaml)."""
    out = {}
    for line in KEYS_FILE.read_text().splitlines():
        if line and not line.startswith("#"):
            key, src = line.split("\t")
            out[key] = src
    return out
