"""Arm kinematics and the vertical-acceleration law, on small URDFs of our own (ROS-free)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from regrasp_testing.urdfs import (
    PLANAR_JOINTS,
    PLANAR_START,
    SERIAL7_JOINTS,
    SERIAL7_START,
    planar3_fk,
    planar3_urdf,
    serial7_urdf,
)

from regrasp_control.arm import ArmKinematics, JointLimits, TaskGains, VerticalAccelerationLaw
from regrasp_control.arm.velocity_law import damped_pseudo_inverse, scale_into

DT = 0.001


def planar():
    return ArmKinematics(planar3_urdf(), PLANAR_JOINTS)


def serial7():
    return ArmKinematics(serial7_urdf(), SERIAL7_JOINTS)


def law_for(kin, v_max=10.0, a_max=1e4, **gains):
    limits = JointLimits(np.full(kin.n, v_max), np.full(kin.n, a_max))
    return VerticalAccelerationLaw(kin, limits, TaskGains(**gains))


def test_fk_matches_the_analytic_planar_arm():
    kin = planar()
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(-2.0, 2.0, 3)
        st = kin.state(q)
        x, z, phi = planar3_fk(q)
        assert st.position[0] == pytest.approx(x, abs=1e-9)
        assert st.height == pytest.approx(z, abs=1e-9)
        assert st.position[1] == pytest.approx(0.0, abs=1e-12)
        assert math.remainder(st.pitch - phi, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_vertical_velocity_is_the_derivative_of_height():
    kin = serial7()
    q = np.array(SERIAL7_START)
    dq = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.7])
    h = 1e-6
    numeric = (kin.state(q + h * dq).height - kin.state(q - h * dq).height) / (2 * h)
    assert kin.state(q, dq).vertical_velocity == pytest.approx(numeric, rel=1e-6)


def test_jaw_joints_are_locked_and_unknown_joints_refused():
    kin = planar()
    assert kin.joint_names == PLANAR_JOINTS and kin.n == 3
    np.testing.assert_allclose(kin.velocity_limits, 3.0)
    with pytest.raises(ValueError, match="not in the URDF"):
        ArmKinematics(planar3_urdf(), ("joint_1", "elbow"))
    with pytest.raises(ValueError, match="frame 'tool0'"):
        ArmKinematics(planar3_urdf(), PLANAR_JOINTS, frame="tool0")
    with pytest.raises(ValueError, match="expected 3 values"):
        kin.state([0.0, 0.0])


def integrate(kin, law, q, accel_profile):
    """Open loop: the arm does exactly the commanded joint velocity each period."""
    heights, xs, ys, pitches, rots, cmds = [], [], [], [], [], []
    for a in accel_profile:
        cmd = law.step(q, a, DT)
        q = q + cmd.joint_velocity * DT
        st = kin.state(q)
        heights.append(st.height)
        xs.append(st.position[0])
        ys.append(st.position[1])
        pitches.append(st.pitch)
        rots.append(st.rotation)
        cmds.append(cmd)
    return q, np.array(heights), np.array(xs), np.array(ys), np.array(pitches), rots, cmds


@pytest.mark.parametrize("arm", ["planar3", "serial7"])
def test_commanded_acceleration_is_the_gripper_acceleration(arm):
    kin = planar() if arm == "planar3" else serial7()
    q0 = np.array(PLANAR_START if arm == "planar3" else SERIAL7_START)
    law = law_for(kin)
    start = law.activate(q0)
    # Up at 8 m/s^2, down at -8, then a sine: a toss-like profile, 0.3 s in all.
    t = np.arange(300) * DT
    profile = np.where(t < 0.1, 8.0, np.where(t < 0.2, -8.0, 5.0 * np.sin(2 * np.pi * 10 * t)))
    q, z, x, y, pitch, rots, cmds = integrate(kin, law, q0, profile)
    # Height of a double integrator driven by the profile (v_k = v_{k-1} + a_k dt; z_k = z_{k-1} +
    # v_k dt).
    v_ref = np.cumsum(profile) * DT
    z_ref = start.height + np.cumsum(v_ref) * DT
    assert np.max(np.abs(z - z_ref)) < 2e-4, "height must follow the double integral of a"
    accel = np.diff(z, 2) / DT**2
    inner = slice(5, None)
    assert np.sqrt(np.mean((accel[inner] - profile[2:][inner]) ** 2)) < 0.5
    assert abs(z[-1] - start.height) > 0.01  # it really moved
    assert np.max(np.abs(x - start.position[0])) < 1e-3
    assert np.max(np.abs(y - start.position[1])) < 1e-3
    assert np.max(np.abs(pitch - start.pitch)) < 2e-3
    assert not any(c.limited for c in cmds)


def test_redundant_arm_stays_near_its_reference_pose():
    kin = serial7()
    q0 = np.array(SERIAL7_START)
    law = law_for(kin, nullspace=5.0)
    law.activate(q0)
    q = q0 + np.array([0.2, 0.0, -0.2, 0.0, 0.2, 0.0, -0.2])  # a disturbance, mostly self-motion
    z_disturbed = kin.state(q).height
    for _ in range(2000):
        cmd = law.step(q, 0.0, DT)
        q = q + cmd.joint_velocity * DT
    without = law_for(kin, nullspace=0.0)
    without.activate(q0)
    q2 = q0 + np.array([0.2, 0.0, -0.2, 0.0, 0.2, 0.0, -0.2])
    for _ in range(2000):
        q2 = q2 + without.step(q2, 0.0, DT).joint_velocity * DT
    assert np.linalg.norm(q - q0) < 0.5 * np.linalg.norm(q2 - q0)
    st, ref = kin.state(q), kin.state(q0)
    # Place and orientation come back to the reference; the height is velocity-driven (a = 0:
    # stays).
    assert np.linalg.norm(st.position[:2] - ref.position[:2]) < 1e-3
    assert np.linalg.norm(st.rotation - ref.rotation) < 2e-3
    assert st.height == pytest.approx(z_disturbed, abs=1e-3)


def test_limits_bind_keep_direction_and_report():
    kin = planar()
    q0 = np.array(PLANAR_START)
    v_max, a_max = 1.0, 50.0
    law = law_for(kin, v_max=v_max, a_max=a_max)
    law.activate(q0)
    q = q0
    prev = np.zeros(3)
    flags_v, flags_a = [], []
    for _ in range(200):
        cmd = law.step(q, 100.0, DT)  # far more than the arm can give
        dq = cmd.joint_velocity
        assert np.all(np.abs(dq) <= v_max + 1e-12)
        assert np.all(np.abs(dq - prev) <= a_max * DT + 1e-12)
        flags_v.append(cmd.velocity_limited)
        flags_a.append(cmd.acceleration_limited)
        prev = dq
        q = q + dq * DT
    assert flags_a[0] and any(flags_v)
    # Anti-windup: the integrated wish is what the arm did, not 100 m/s^2 * 0.2 s = 20 m/s.
    assert law.desired_vertical_velocity < 2.0
    assert law.desired_vertical_velocity == pytest.approx(
        kin.state(q, prev).vertical_velocity, rel=0.05
    )


def test_scale_into_keeps_direction():
    v = np.array([3.0, -1.0, 0.5])
    out, hit = scale_into(v, np.array([1.0, 1.0, 1.0]))
    assert hit and np.max(np.abs(out)) == pytest.approx(1.0)
    assert np.allclose(np.cross(out, v), 0.0)
    same, hit = scale_into(v * 0.1, np.ones(3))
    assert not hit and np.allclose(same, v * 0.1)


def test_damped_pseudo_inverse_is_exact_away_from_singularity():
    J = np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.3], [0.0, 0.0, 0.0]])
    P = damped_pseudo_inverse(J, 0.05, 0.05)
    np.testing.assert_allclose(J @ P @ J, J, atol=1e-12)
    singular = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-9]])
    assert np.all(np.isfinite(damped_pseudo_inverse(singular, 0.05, 0.05)))
    assert np.max(np.abs(damped_pseudo_inverse(singular, 0.05, 0.05))) < 100.0


def test_stop_decelerates_then_holds_height():
    kin = planar()
    q0 = np.array(PLANAR_START)
    law = law_for(kin)
    law.stop_deceleration = 5.0
    law.activate(q0)
    q = q0
    for _ in range(100):  # reach 1 m/s up
        q = q + law.step(q, 10.0, DT).joint_velocity * DT
    assert law.desired_vertical_velocity == pytest.approx(1.0, rel=1e-6)
    vz = []
    for _ in range(400):  # 0.4 s of silence: 0.2 s to stop, then hold
        cmd = law.stop_step(q, DT)
        q = q + cmd.joint_velocity * DT
        vz.append(kin.state(q, cmd.joint_velocity).vertical_velocity)
    assert law.holding and law.desired_vertical_velocity == 0.0
    decel = -np.diff(vz[:150]) / DT
    assert np.max(decel) < 5.0 + 0.5
    hold = kin.state(q).height
    for _ in range(200):
        q = q + law.stop_step(q, DT).joint_velocity * DT
    assert abs(kin.state(q).height - hold) < 1e-4
    assert np.max(np.abs(law.stop_step(q, DT).joint_velocity)) < 1e-2


def test_bad_inputs_are_refused():
    kin = planar()
    with pytest.raises(ValueError, match="max_velocity"):
        JointLimits(np.array([1.0, 0.0, 1.0]), np.ones(3))
    with pytest.raises(ValueError, match="3 values"):
        VerticalAccelerationLaw(kin, JointLimits(np.ones(2), np.ones(2)))
    law = law_for(kin)
    with pytest.raises(RuntimeError):
        law.step(PLANAR_START, 0.0, DT)
    law.activate(PLANAR_START)
    with pytest.raises(ValueError, match="finite"):
        law.step(PLANAR_START, float("nan"), DT)


# The iiwa's URDF is built on pybullet_data's (marker sim: no pybullet for Python 3.12 here).
@pytest.mark.parametrize("arm", ["planar3", pytest.param("iiwa", marks=pytest.mark.sim)])
def test_the_project_urdfs_follow_a_toss_profile(arm):
    from regrasp_description import ARM_JOINTS, START_POSE, urdf_path

    kin = ArmKinematics.from_file(urdf_path(arm), ARM_JOINTS[arm])
    limits = JointLimits(kin.velocity_limits, np.full(kin.n, 400.0))
    law = VerticalAccelerationLaw(kin, limits)
    q0 = np.array(START_POSE[arm])
    start = law.activate(q0)
    profile = np.r_[np.full(150, 10.0), np.full(150, -10.0)]  # 1.5 m/s peak, 22.5 cm up
    q, z, x, y, pitch, rots, cmds = integrate(kin, law, q0, profile)
    z_ref = start.height + np.cumsum(np.cumsum(profile) * DT) * DT
    assert np.max(np.abs(z - z_ref)) < 1e-3
    assert z[-1] - start.height > 0.2
    assert (
        np.max(np.abs(x - start.position[0])) < 1e-3
        and np.max(np.abs(y - start.position[1])) < 1e-3
    )
    assert np.max(np.abs(pitch - start.pitch)) < 2e-3
    assert max(np.linalg.norm(R - start.rotation) for R in rots) < 5e-3
