"""The robot model ROS tools see: /robot_description's URDF and the /tf tree built from it."""

from __future__ import annotations

import numpy as np
import pytest

from regrasp_description import ARM_JOINTS, JAW_JOINTS, START_CONTACT, START_POSE, TIP_FRAME
from regrasp_description.kinematic_tree import KinematicTree, quat_mul, rotate
from regrasp_description.urdf_gen import CAMERA_OPTICAL_FRAME, robot_description


def _world_pose(tree: KinematicTree, positions: dict, frame: str):
    """Chain the tree's transforms from `frame` up to the root."""
    edges = {
        c: (p, xyz, q) for p, c, xyz, q in tree.static_transforms() + tree.transforms(positions)
    }
    xyz, q = np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
    while frame in edges:
        parent, t, r = edges[frame]
        xyz = t + rotate(r, xyz)
        q = quat_mul(r, q)
        frame = parent
    return frame, xyz, q


# Both models come from this package's xacro files and meshes (no pybullet needed).
@pytest.mark.parametrize("arm", ["planar3", "iiwa"])
def test_the_tf_tree_puts_the_contact_point_where_the_arm_model_does(arm):
    tree = KinematicTree.from_urdf(robot_description(arm, camera_distance=0.9))
    pos = dict(zip(ARM_JOINTS[arm], START_POSE[arm], strict=True))
    pos.update({j: 0.01 for j in JAW_JOINTS})
    root, xyz, q = _world_pose(tree, pos, TIP_FRAME)
    assert root == "world"
    assert xyz == pytest.approx(START_CONTACT[arm], abs=1e-4)
    # at the start pose the gripper is level: its z axis is the world's
    assert rotate(q, np.array([0.0, 0.0, 1.0])) == pytest.approx([0, 0, 1], abs=1e-4)
    # a movable joint moves it (the test can fail)
    pos[ARM_JOINTS[arm][1]] += 0.1
    assert np.linalg.norm(_world_pose(tree, pos, TIP_FRAME)[1] - xyz) > 0.01


def test_the_camera_optical_frame_looks_at_the_contact_point_z_forward():
    tree = KinematicTree.from_urdf(robot_description("planar3", camera_distance=0.9))
    pos = dict(zip(ARM_JOINTS["planar3"], START_POSE["planar3"], strict=True))
    _, contact, qc = _world_pose(tree, pos, TIP_FRAME)
    _, cam, q = _world_pose(tree, pos, CAMERA_OPTICAL_FRAME)
    assert np.linalg.norm(cam - contact) == pytest.approx(0.9)
    z = rotate(q, np.array([0.0, 0.0, 1.0]))  # optical z: forward
    assert z == pytest.approx((contact - cam) / 0.9, abs=1e-5)
    # image x (u) is the gripper's +y (the tracker's pixel convention), image y (v) is down
    assert rotate(q, np.array([1.0, 0, 0])) == pytest.approx(
        rotate(qc, np.array([0, 1.0, 0])), abs=1e-5
    )
    assert rotate(q, np.array([0, 1.0, 0])) == pytest.approx([0, 0, -1], abs=1e-5)


def test_iiwa_meshes_are_package_uris_of_files_the_package_has():
    import re

    from regrasp_description.urdf_gen import MESH_DIR

    text = robot_description("iiwa", camera_distance=0.9)
    uris = re.findall(r'filename="([^"]+)"', text)
    assert len(uris) == 16 and 'filename="/' not in text  # a visual and a collision per link
    prefix = "package://regrasp_description/meshes/"
    assert all(u.startswith(prefix) for u in uris), uris
    for u in uris:
        assert (MESH_DIR / u[len(prefix) :]).is_file(), u
