"""The simulated arm's drives follow the arm profile as the 1-D plant's gripper does
(regrasp_sim.arm_drive): the same delay, gain and lag, the limits on the gripper's vertical
motion, and the commanded velocity reached in the end."""

from __future__ import annotations

import dataclasses
import random

import numpy as np
import pytest

from regrasp_common.arm_profiles import INF, ArmResponse, profile
from regrasp_sim.arm_drive import ArmDrive

DT = 0.001
H = profile("manipulator_h")


def _run(drive, commands, jz):
    out = []
    for k, v in enumerate(commands):
        out.append(drive.step(k * DT, v, jz, DT).copy())
    return np.array(out)


def test_an_ideal_profile_realises_the_command_exactly():
    rng = random.Random(3)
    cmds = [np.array([rng.uniform(-1, 1), rng.uniform(-1, 1)]) for _ in range(200)]
    v = _run(ArmDrive(profile("ideal"), 2), cmds, np.array([0.4, 0.6]))
    np.testing.assert_allclose(v, np.array(cmds), atol=1e-12)


def test_one_joint_without_limits_is_the_1d_gripper_plus_its_ramp():
    """J_z = [1], delay and lag only, the commands at every step: the drive's velocity is the
    integral of ArmResponse's accelerations for the same commanded accelerations."""
    p = dataclasses.replace(
        H, max_speed=INF, max_accel=INF, max_jerk=INF, command_rate=INF, gain_error=0.0
    )
    rng = random.Random(5)
    accels = [rng.uniform(-30, 30) for _ in range(300)]
    cmds = np.cumsum(np.array(accels) * DT)[:, None]
    v = _run(ArmDrive(p, 1, gain=1.07), list(cmds), np.array([1.0]))[:, 0]
    ref = ArmResponse(p, gain=1.07)
    v_ref = np.cumsum([ref.step(k * DT, a, 0.0, DT) for k, a in enumerate(accels)]) * DT
    np.testing.assert_allclose(v, v_ref, atol=1e-9)


def test_the_arm_answers_late_and_ends_at_the_commanded_velocity_times_its_gain():
    cmd = [np.array([0.5, -0.2, 0.1])] * 400  # a step of the velocity command
    jz = np.array([0.3, 0.2, 0.1])
    v = _run(ArmDrive(dataclasses.replace(H, max_jerk=INF), 3, gain=0.92), cmd, jz)
    assert np.all(v[int(H.delay / DT) - 1] == 0.0)  # nothing before the transport delay
    np.testing.assert_allclose(v[-1], 0.92 * cmd[0], rtol=1e-3)


def test_the_vertical_motion_keeps_the_profiles_jerk_acceleration_and_speed_limits():
    jz = np.array([0.7, 0.5, 0.15])
    # a toss-sized velocity ramp, steep enough to hit each limit
    cmds = [np.array([1.0, 1.0, 0.2]) * min(k * DT * 80.0, 4.0) for k in range(600)]
    drive = ArmDrive(H, 3, gain=1.1)
    az, vz = [], []
    for k, c in enumerate(cmds):
        v = drive.step(k * DT, c, jz, DT)
        az.append(float(jz @ drive.accel))
        vz.append(float(jz @ v))
    az, vz = np.array(az), np.array(vz)
    assert np.max(np.abs(az)) <= H.max_accel + 1e-9
    assert np.max(np.abs(np.diff(az))) <= H.max_jerk * DT + 1e-9
    assert np.max(np.abs(vz)) <= H.max_speed + 1e-9
    assert np.max(np.abs(az)) > 0.9 * H.max_accel  # the limits were reached, not avoided


def test_bad_shapes_and_steps_are_refused():
    d = ArmDrive(H, 2)
    with pytest.raises(ValueError, match="shape"):
        d.step(0.0, [0.0, 0.0, 0.0], [1.0, 0.0], DT)
    with pytest.raises(ValueError, match="dt"):
        d.step(0.0, [0.0, 0.0], [1.0, 0.0], 0.0)
    with pytest.raises(ValueError, match="at least one joint"):
        ArmDrive(H, 0)
