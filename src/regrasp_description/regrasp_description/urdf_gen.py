"""The URDFs of the arms with the two-jaw gripper, expanded from the xacro files of urdf/.

ROS-free (xacro from PyPI). One source: the xacro macros of urdf/ (`gripper.xacro`: the gripper,
its camera and its ros2_control block; `planar3.xacro`, `iiwa.xacro`: the arms;
`<arm>_gripper.urdf.xacro`: each robot). The simulator and pinocchio load `urdf/<arm>_gripper.urdf`,
those files expanded with the meshes by relative path (`python -m regrasp_description.urdf_gen`
writes them; a test checks that xacro expands to them); /robot_description is the same expansion
with the camera's frames and meshes by package:// URI (`robot_description`). The iiwa's meshes
are this package's `meshes/iiwa/` (from pybullet_data's kuka_iiwa, with its licence).

Frames (REP 103, z up). The gripper's frame `gripper_contact` is the midpoint between the jaw pads:
its x axis is the approach direction (horizontal at the start pose), its y axis the closing axis of
the jaws, its z axis up; the bar is held along z. The jaws are prismatic joints `jaw_left_joint`
(pad at +y) and `jaw_right_joint` (pad at -y); positive position closes, 0 is fully open.
Each pad's front face (towards +x, where the eye-in-hand camera looks from) is the pure green jaw
contact marker, centred on the contact height, so the green blob's centroid is the contact point.
"""

from __future__ import annotations

import dataclasses
import math
import xml.dom.minidom
from dataclasses import dataclass
from pathlib import Path

URDF_DIR = Path(__file__).resolve().parent / "urdf"
MESH_DIR = Path(__file__).resolve().parent / "meshes"
# The simulator's files lie in urdf/ beside meshes/: meshes by a path relative to them.
SIM_MESH_URI = "../meshes/"
MESH_PACKAGE_URI = "package://regrasp_description/meshes/"

TIP_FRAME = "gripper_contact"
WRIST_LINK = "gripper_palm"
JAW_JOINTS = ("jaw_left_joint", "jaw_right_joint")
JAW_LINKS = ("jaw_left", "jaw_right")
PLANAR3_JOINTS = ("shoulder_joint", "elbow_joint", "wrist_pitch_joint")
IIWA_JOINTS = tuple(f"lbr_iiwa_joint_{i}" for i in range(1, 8))
IIWA_FLANGE_LINK = "lbr_iiwa_link_7"


@dataclass(frozen=True)
class JawGeometry:
    """The gripper's geometry, metres. Pads are boxes; their inner faces are the contact faces."""

    wrist_to_contact: float = (
        0.15  # from the wrist (flange) along the approach axis to the contact point
    )
    open_half_width: float = 0.03  # pad inner face to the centre when a jaw is at 0 (fully open)
    pad_depth: float = 0.03  # along the approach axis x
    pad_thickness: float = 0.012  # along the closing axis y
    pad_height: float = 0.03  # along the bar (z)
    jaw_mass: float = 0.05  # kg, pad and finger
    jaw_force_limit: float = 500.0  # N, URDF effort limit of the prismatic jaw joint
    jaw_velocity_limit: float = 1.0  # m/s

    def check(self) -> None:
        for name, v in vars(self).items():
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"JawGeometry.{name} = {v!r} must be a positive finite number")
        if self.pad_depth / 2 >= self.wrist_to_contact:
            raise ValueError(
                f"JawGeometry.pad_depth = {self.pad_depth} m does not fit in "
                f"wrist_to_contact = {self.wrist_to_contact} m"
            )


DEFAULT_JAW = JawGeometry()

CAMERA_LINK = "camera_link"
CAMERA_OPTICAL_FRAME = "camera_optical_frame"


def camera_distance(bar_length: float, bar_radius: float, fov_deg: float, margin: float) -> float:
    """How far the eye-in-hand camera is from the contact point (m) so that its vertical view
    frames the whole bar for every y in [0, L] (it reaches L above and below the jaws) plus
    `margin` x L."""
    half_view = bar_length * (1.0 + margin) + bar_radius
    return half_view / math.tan(math.radians(fov_deg) / 2.0)


def _check_distance(distance: float) -> float:
    if not (math.isfinite(distance) and distance > 0.0):
        raise ValueError(f"camera distance {distance!r} m must be positive")
    return distance


def xacro_file(arm: str, urdf_dir: Path = URDF_DIR) -> Path:
    """The top-level xacro file of `arm` with the gripper (in `urdf_dir`: this package's urdf/,
    or an install space's share/regrasp_description/urdf/)."""
    if arm not in ("planar3", "iiwa"):
        raise ValueError(f"unknown arm {arm!r}: expected one of planar3, iiwa")
    return Path(urdf_dir) / f"{arm}_gripper.urdf.xacro"


def xacro_args(
    jaw: JawGeometry = DEFAULT_JAW,
    mesh_uri: str = SIM_MESH_URI,
    camera_distance: float | None = None,
) -> dict[str, str]:
    """The xacro arguments (name -> text) for a gripper geometry, mesh location and camera."""
    jaw.check()
    args = {f.name: repr(float(getattr(jaw, f.name))) for f in dataclasses.fields(jaw)}
    args["mesh_uri"] = mesh_uri
    if camera_distance is not None:
        args["camera_distance"] = repr(float(_check_distance(camera_distance)))
    return args


def expand(path: Path, args: dict[str, str] | None = None) -> str:
    """`xacro PATH name:=value ...` as text, without xacro's banner (it names the input path)."""
    import xacro

    doc = xacro.process_file(str(path), mappings=dict(args or {}))
    for node in list(doc.childNodes):
        if node.nodeType == xml.dom.minidom.Node.COMMENT_NODE:
            doc.removeChild(node)
    return doc.toprettyxml(indent="  ")


def build_urdf(
    arm: str,
    jaw: JawGeometry = DEFAULT_JAW,
    mesh_uri: str = SIM_MESH_URI,
    urdf_dir: Path = URDF_DIR,
) -> str:
    """The URDF of `arm` with the gripper, as the simulator and pinocchio load it (no camera
    frames): `urdf/<arm>_gripper.urdf.xacro` expanded. Meshes relative to urdf/ by default."""
    path = xacro_file(arm, urdf_dir)
    body = expand(path, xacro_args(jaw, mesh_uri))
    head = f"<!-- Generated from {path.name} by regrasp_description.urdf_gen; do not edit. -->\n"
    first, rest = body.split("\n", 1)
    return f"{first}\n{head}{rest}"


def planar3_urdf(jaw: JawGeometry = DEFAULT_JAW) -> str:
    return build_urdf("planar3", jaw)


def iiwa_urdf(jaw: JawGeometry = DEFAULT_JAW, mesh_uri: str = SIM_MESH_URI) -> str:
    return build_urdf("iiwa", jaw, mesh_uri)


def robot_description(
    arm: str, camera_distance: float, jaw: JawGeometry = DEFAULT_JAW, urdf_dir: Path = URDF_DIR
) -> str:
    """The robot model as ROS tools see it (/robot_description): the xacro file of `arm`
    expanded with the camera's frames at `camera_distance` and meshes by package:// URI
    (share/regrasp_description/meshes/)."""
    args = xacro_args(jaw, MESH_PACKAGE_URI, camera_distance)
    return expand(xacro_file(arm, urdf_dir), args)


def write_committed() -> list[Path]:
    """Write urdf/<arm>_gripper.urdf for each arm (the simulator's files)."""
    out = []
    for arm in ("planar3", "iiwa"):
        path = URDF_DIR / f"{arm}_gripper.urdf"
        path.write_text(build_urdf(arm))
        out.append(path)
    return out


if __name__ == "__main__":
    for p in write_committed():
        print(p)
