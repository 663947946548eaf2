"""Small URDFs of our own for the arm tests: a planar 3-DOF arm in the x-z plane and a 7R chain,
each with a palm frame `gripper_contact` and two prismatic jaws (which the arm model must lock)."""

from __future__ import annotations

PLANAR_BASE_HEIGHT = 0.3
PLANAR_LINKS = (0.4, 0.35, 0.1)  # shoulder-elbow, elbow-wrist, wrist-contact
PLANAR_JOINTS = ("joint_1", "joint_2", "joint_3")
SERIAL7_JOINTS = tuple(f"a{i}" for i in range(1, 8))
JAW_JOINTS = ("jaw_left_joint", "jaw_right_joint")


def _link(name: str) -> str:
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 0"/><mass value="1.0"/>'
        f'<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
    )


def _jaws(parent: str) -> str:
    out = []
    for name, side in zip(JAW_JOINTS, (1, -1), strict=True):
        link = name.replace("_joint", "")
        out.append(_link(link))
        out.append(
            f'<joint name="{name}" type="prismatic"><parent link="{parent}"/><child link="{link}"/>'
            f'<origin xyz="0 {0.03 * side} 0"/><axis xyz="0 {-side} 0"/>'
            f'<limit lower="0" upper="0.03" effort="50" velocity="0.5"/></joint>'
        )
    return "".join(out)


def planar3_urdf(velocity_limit: float = 3.0) -> str:
    h = PLANAR_BASE_HEIGHT
    l1, l2, l3 = PLANAR_LINKS
    parts = [
        '<robot name="planar3">',
        _link("world"),
        _link("base_link"),
        '<joint name="base" type="fixed"><parent link="world"/><child link="base_link"/></joint>',
    ]
    chain = [
        ("base_link", "link_1", PLANAR_JOINTS[0], f"0 0 {h}"),
        ("link_1", "link_2", PLANAR_JOINTS[1], f"{l1} 0 0"),
        ("link_2", "link_3", PLANAR_JOINTS[2], f"{l2} 0 0"),
    ]
    for parent, child, joint, xyz in chain:
        parts.append(_link(child))
        parts.append(
            f'<joint name="{joint}" type="revolute"><parent link="{parent}"/><child '
            f'link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="0 1 0"/>'
            f'<limit lower="-3.1" upper="3.1" effort="100" velocity="{velocity_limit}"/></joint>'
        )
    parts.append(_link("palm"))
    parts.append(
        '<joint name="palm_joint" type="fixed"><parent link="link_3"/><child link="palm"/>'
        f'<origin xyz="{l3} 0 0"/></joint>'
    )
    parts.append(_jaws("palm"))
    parts.append(
        '<link name="gripper_contact"/><joint name="contact_joint" '
        'type="fixed"><parent link="palm"/>'
        '<child link="gripper_contact"/><origin xyz="0 0 0"/></joint>'
    )
    parts.append("</robot>")
    return "".join(parts)


def planar3_fk(q) -> tuple[float, float, float]:
    """Analytic x, z and pitch of the contact frame (rotation about y turns x toward -z)."""
    import math

    x, z, phi = 0.0, PLANAR_BASE_HEIGHT, 0.0
    for qi, li in zip(q, PLANAR_LINKS, strict=True):
        phi += qi
        x += li * math.cos(phi)
        z -= li * math.sin(phi)
    return x, z, phi


def serial7_urdf(velocity_limit: float = 2.0) -> str:
    axes = ("0 0 1", "0 1 0", "0 0 1", "0 1 0", "0 0 1", "0 1 0", "0 0 1")
    offsets = ("0 0 0.34", "0 0 0", "0 0 0.4", "0 0 0", "0 0 0.4", "0 0 0", "0 0 0.126")
    parts = ['<robot name="serial7">', _link("world")]
    parent = "world"
    for i, (joint, axis, xyz) in enumerate(zip(SERIAL7_JOINTS, axes, offsets, strict=True)):
        child = f"l{i + 1}"
        parts.append(_link(child))
        parts.append(
            f'<joint name="{joint}" type="revolute"><parent link="{parent}"/><child '
            f'link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
            f'<limit lower="-2.9" upper="2.9" effort="100" velocity="{velocity_limit}"/></joint>'
        )
        parent = child
    parts.append(_link("palm"))
    parts.append(
        f'<joint name="palm_joint" type="fixed"><parent link="{parent}"/><child link="palm"/>'
        '<origin xyz="0 0 0.1"/></joint>'
    )
    parts.append(_jaws("palm"))
    parts.append(
        '<link name="gripper_contact"/><joint name="contact_joint" '
        'type="fixed"><parent link="palm"/>'
        '<child link="gripper_contact"/><origin xyz="0 0 0.05"/></joint>'
    )
    parts.append("</robot>")
    return "".join(parts)


PLANAR_START = (-0.6, 1.4, 0.77)  # elbow up, contact in front of the shoulder
SERIAL7_START = (0.0, 0.7, 0.0, -1.3, 0.0, 0.8, 0.0)
