"""Normal force -> jaw efforts (pad forces, N) and actuator torques, and hold on silence
(ROS-free)."""

from __future__ import annotations

import math

import pytest

from regrasp_control.gripper import ForceHold, JawDrive


def test_each_jaw_presses_half_of_fN_through_the_lever_arm():
    drive = JawDrive(lever_arm=0.05, torque_limit=2.0)
    out = drive.torques_for(9.0)
    # 9 N total: 4.5 N per jaw (the jaw joint's effort) at 5 cm is 0.225 N m on each actuator.
    assert out.forces == pytest.approx((4.5, 4.5))
    assert out.torques == pytest.approx((0.225, 0.225))
    assert out.applied_force == pytest.approx(9.0)
    assert not out.saturated
    assert drive.force_limit == pytest.approx(40.0)  # 2 N m at 5 cm
    assert drive.max_normal_force == pytest.approx(80.0)


@pytest.mark.parametrize("lever", [0.02, 0.05, 0.1])
def test_the_jaw_efforts_are_half_of_fN_whatever_the_lever_arm(lever):
    # The command topic's unit (issue #29): pad forces in N, f_N / 2 each, never torques; only the
    # torques depend on the lever arm.
    out = JawDrive(lever_arm=lever, torque_limit=8.4).torques_for(12.0)
    assert out.forces == pytest.approx((6.0, 6.0))
    assert out.torques == pytest.approx((6.0 * lever, 6.0 * lever))


def test_clamps_to_the_actuator_and_says_so():
    drive = JawDrive(lever_arm=0.05, torque_limit=2.0)
    out = drive.torques_for(100.0)
    assert out.saturated
    assert out.forces == pytest.approx((40.0, 40.0))  # the torque limit as a pad force
    assert out.torques == pytest.approx((2.0, 2.0))
    assert out.applied_force == pytest.approx(80.0)
    assert out.commanded_force == 100.0
    assert drive.torques_for(80.0).saturated is False


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "3", None, True])
def test_bad_forces_are_refused_naming_the_value(bad):
    drive = JawDrive(lever_arm=0.05, torque_limit=2.0)
    with pytest.raises(ValueError, match="normal force"):
        drive.torques_for(bad)


def test_bad_geometry_is_refused():
    with pytest.raises(ValueError, match="lever_arm"):
        JawDrive(lever_arm=0.0, torque_limit=1.0)
    with pytest.raises(ValueError, match="torque_limit"):
        JawDrive(lever_arm=0.05, torque_limit=math.nan)


def test_hold_on_silence_keeps_the_last_clamping_force():
    hold = ForceHold(JawDrive(0.05, 2.0), timeout=0.1)
    assert hold.held(0.0) is None and not hold.silent(100.0)  # nothing to hold before any command
    hold.command(20.0, now=1.0)
    assert not hold.silent(1.05) and hold.held(1.05) is None
    held = hold.held(1.2)
    assert held is not None and held.applied_force == pytest.approx(20.0)
    # Long silence: still holding the same force, never zero.
    assert hold.held(1000.0).torques == held.torques
    # A rejected command changes nothing.
    with pytest.raises(ValueError):
        hold.command(math.nan, now=1000.0)
    assert hold.held(1000.1).applied_force == pytest.approx(20.0)
    # Letting go is explicit.
    hold.command(0.0, now=1001.0)
    assert hold.held(1002.0).torques == (0.0, 0.0)
    assert hold.held(1002.0).forces == (0.0, 0.0)
