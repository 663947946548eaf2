"""The URDFs: readable by pinocchio and PyBullet, start pose as documented, 0.8 m of vertical
reach."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from regrasp_description import (
    ARM_JOINTS,
    ARMS,
    JAW_JOINTS,
    START_CONTACT,
    START_POSE,
    TIP_FRAME,
    VERTICAL_TRAVEL,
    JawGeometry,
    urdf_path,
)
from regrasp_description.urdf_gen import build_urdf

GRIPPER_SPEED = 3.0  # m/s the gripper must reach along the vertical path


def _model(arm):
    return pin.buildModelFromUrdf(str(urdf_path(arm)))


def _q(model, arm, arm_q):
    q = pin.neutral(model)
    for name, v in zip(ARM_JOINTS[arm], arm_q, strict=True):
        q[model.joints[model.getJointId(name)].idx_q] = v
    return q


def _ik(model, data, fid, target, q, idx):
    for _ in range(200):
        pin.framesForwardKinematics(model, data, q)
        err = pin.log6(data.oMf[fid].actInv(target)).vector
        if np.linalg.norm(err) < 1e-10:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)[:, idx]
        q[idx] += J.T @ np.linalg.solve(J @ J.T + 1e-9 * np.eye(6), err)
    return q, np.linalg.norm(err)


@pytest.mark.parametrize("arm", ARMS)
def test_the_simulators_urdf_is_the_committed_xacro_expansion(arm):
    assert urdf_path(arm).read_text() == build_urdf(arm)


@pytest.mark.parametrize("arm", ARMS)
def test_model_names(arm):
    model = _model(arm)
    names = list(model.names)[1:]
    assert names == list(ARM_JOINTS[arm]) + list(JAW_JOINTS)
    assert model.existFrame(TIP_FRAME)
    for j in JAW_JOINTS:
        assert "JointModelP" in model.joints[model.getJointId(j)].shortname()  # prismatic


@pytest.mark.parametrize("arm", ARMS)
def test_start_pose_and_vertical_travel(arm):
    model = _model(arm)
    data = model.createData()
    fid = model.getFrameId(TIP_FRAME)
    q = _q(model, arm, START_POSE[arm])
    pin.framesForwardKinematics(model, data, q)
    start = data.oMf[fid]
    np.testing.assert_allclose(start.translation, START_CONTACT[arm], atol=1e-5)
    np.testing.assert_allclose(start.rotation, np.eye(3), atol=1e-5)
    idx = [model.joints[model.getJointId(n)].idx_q for n in ARM_JOINTS[arm]]
    vmax = model.velocityLimit[idx]
    for dz in np.linspace(0.0, VERTICAL_TRAVEL, 17):
        target = pin.SE3(np.eye(3), np.array(START_CONTACT[arm]) + [0.0, 0.0, dz])
        q, err = _ik(model, data, fid, target, q, idx)
        assert err < 1e-8, f"{arm}: no IK solution {dz:.2f} m above the start"
        assert np.all(q[idx] <= model.upperPositionLimit[idx])
        assert np.all(q[idx] >= model.lowerPositionLimit[idx])
        # Joint speeds for 3 m/s straight up at constant pitch stay inside the URDF limits.
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:, idx]
        qd = np.linalg.pinv(J) @ np.array([0, 0, GRIPPER_SPEED, 0, 0, 0])
        assert np.all(np.abs(qd) < vmax), f"{arm} at +{dz:.2f} m needs {qd} rad/s"


@pytest.mark.parametrize("arm", ARMS)
def test_pybullet_loads(arm):
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(urdf_path(arm)), useFixedBase=True, physicsClientId=cid)
        names = [
            p.getJointInfo(body, i, physicsClientId=cid)[1].decode()
            for i in range(p.getNumJoints(body, physicsClientId=cid))
        ]
        for n in ARM_JOINTS[arm] + JAW_JOINTS:
            assert n in names
    finally:
        p.disconnect(cid)


def test_custom_jaw_geometry_is_generated_and_bad_one_refused():
    jaw = JawGeometry(open_half_width=0.04)
    path = urdf_path("planar3", jaw)
    model = pin.buildModelFromUrdf(str(path))
    jid = model.getJointId("jaw_left_joint")
    assert model.upperPositionLimit[model.joints[jid].idx_q] == pytest.approx(0.04)
    with pytest.raises(ValueError, match="pad_depth"):
        urdf_path("planar3", JawGeometry(pad_depth=-1.0))
    with pytest.raises(ValueError, match="unknown arm"):
        urdf_path("ur5")
