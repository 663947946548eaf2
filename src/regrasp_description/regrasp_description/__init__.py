"""URDF models of the arms with the gripper, for the simulator and the arm controller (ROS-free).

    from regrasp_description import urdf_path, ARM_JOINTS, JAW_JOINTS, START_POSE, TIP_FRAME
    model = pinocchio.buildModelFromUrdf(str(urdf_path("planar3")))

Arms: "planar3" (3-DOF shoulder/elbow/wrist-pitch arm in the world x-z plane, the paper's
Section 5) and "iiwa" (the KUKA LBR iiwa 7R of pybullet_data on a 0.6 m pedestal, Section 6.1),
each from the xacro macros of urdf/ (urdf_gen), its URDF committed beside them. Both end
in the same two-jaw gripper; its frame `gripper_contact` (TIP_FRAME) is the midpoint between the
pads, x the approach axis, y the jaws' closing axis, z up at the start pose. At START_POSE the
gripper's contact point is at START_CONTACT[arm] (world frame) with the identity orientation, and
from there the gripper can travel VERTICAL_TRAVEL metres straight up at constant x and pitch within
the joint limits.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from regrasp_common.sections.sim import ARMS
from regrasp_description.urdf_gen import (
    DEFAULT_JAW,
    IIWA_JOINTS,
    JAW_JOINTS,
    JAW_LINKS,
    MESH_DIR,
    PLANAR3_JOINTS,
    TIP_FRAME,
    URDF_DIR,
    WRIST_LINK,
    JawGeometry,
    build_urdf,
)

# The arms' names are the config's (sim.arm's choices); each has its joints here.
ARM_JOINTS: dict[str, tuple[str, ...]] = {"planar3": PLANAR3_JOINTS, "iiwa": IIWA_JOINTS}
if set(ARM_JOINTS) != set(ARMS):
    raise ImportError(f"regrasp_description models the arms {sorted(ARM_JOINTS)}, not {ARMS}")
# Joint angles (rad, ARM_JOINTS order) with the contact point at START_CONTACT and the gripper
# level.
START_POSE: dict[str, tuple[float, ...]] = {
    "planar3": (-1.533080, 1.808568, -0.275488),
    "iiwa": (0.0, 1.549067, 0.0, -1.197050, 0.0, -1.175316, 0.0),
}
START_CONTACT: dict[str, tuple[float, float, float]] = {
    "planar3": (0.70, 0.0, 0.60),
    "iiwa": (0.85, 0.0, 0.60),
}
VERTICAL_TRAVEL = 0.8  # m above START_CONTACT reachable at constant x and pitch

_PACKAGE_DIR = Path(__file__).resolve().parent
# The xacro files expanded with the default gripper (python -m regrasp_description.urdf_gen).
_COMMITTED = {arm: URDF_DIR / f"{arm}_gripper.urdf" for arm in ARM_JOINTS}

__all__ = [
    "ARMS",
    "ARM_JOINTS",
    "JAW_JOINTS",
    "JAW_LINKS",
    "START_POSE",
    "START_CONTACT",
    "TIP_FRAME",
    "WRIST_LINK",
    "VERTICAL_TRAVEL",
    "JawGeometry",
    "DEFAULT_JAW",
    "build_urdf",
    "urdf_path",
    "check_arm",
]


def check_arm(arm: str) -> str:
    if arm not in ARMS:
        raise ValueError(f"unknown arm {arm!r}: expected one of {', '.join(ARMS)}")
    return arm


def _generated_dir() -> Path:
    """Where generated URDFs go: $REGRASP_URDF_DIR, else the repository's build/, else a user
    cache."""
    env = os.environ.get("REGRASP_URDF_DIR")
    if env:
        return Path(env)
    repo = _PACKAGE_DIR.parents[2]
    if (repo / "pyproject.toml").is_file() and os.access(repo, os.W_OK):
        return repo / "build" / "regrasp_description"
    return (
        Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "regrasp" / "description"
    )


def _write_if_changed(path: Path, text: str) -> Path:
    if path.is_file() and path.read_text() == text:
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    # Atomic replace: several processes may ask for the file at once.
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path


def urdf_path(arm: str, jaw: JawGeometry = DEFAULT_JAW) -> Path:
    """The URDF file of `arm` with the gripper: the committed one for the default gripper, else
    the xacro files expanded for `jaw` at first use (meshes by absolute path: the file lies
    elsewhere)."""
    check_arm(arm)
    if jaw == DEFAULT_JAW:
        return _COMMITTED[arm]
    suffix = f"_{abs(hash(jaw)) & 0xFFFFFFFF:08x}"
    text = build_urdf(arm, jaw, mesh_uri=f"{MESH_DIR}/")
    return _write_if_changed(_generated_dir() / f"{arm}_gripper{suffix}.urdf", text)
