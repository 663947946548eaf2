"""Bad inputs in the in-process graph: each one, injected at a phase where it matters, ends in a
safe hold.

One graph (events executor) serves the whole module (node crashes: test_faults_crash.py): every test
resets the bar, starts the paper's regrasp (y0 0.05 m -> y_d 0.2 m), breaks something, and
`assert_safe_hold` checks the issue's list: the Regrasp result fails naming the fault, the
supervisor's status is abort, every normal force command after the abort is at least the holding
force, the arm stopped, and ground truth has the bar in the jaws for 0.5 s of sim time after the
abort.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from regrasp_testing.faults import (
    HELD_FOR_S,
    STALE,
    Y_GOAL,
    assert_safe_hold,
    inject_object_state,
    last_object_state,
    stamp_s,
)

from regrasp_common import topics

pytestmark = pytest.mark.ros


def test_markers_hidden_in_flight(fresh, monkeypatch):
    """The camera sees no markers (black frames, stamps as usual) from the release on."""
    sim = fresh.node("sim")
    real = sim._publish_image

    def black(stamp, image):
        real(stamp, np.zeros_like(image))

    rf = fresh.start()
    fresh.spin_to_phase("release_brake")
    monkeypatch.setattr(sim, "_publish_image", black)
    report = fresh.watch_hold(fresh.result(rf))
    # The tracker did keep publishing: it said the markers are gone, it did not go silent.
    last = last_object_state(fresh)
    assert (
        last is not None and not last.valid and stamp_s(last.header.stamp) >= report.t_abort - 0.02
    )
    assert_safe_hold(fresh, report, STALE)


def test_object_state_out_of_order(fresh):
    def older(last):
        msg = type(last)(header=last.header, y=last.y, y_dot=last.y_dot, valid=True, reason="")
        t = stamp_s(last.header.stamp) - 0.02
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t - int(t)) * 1e9))
        return msg

    report = inject_object_state(fresh, older, "slide")
    assert_safe_hold(fresh, report, r"object state out of order")


@pytest.mark.parametrize("field", ["y", "y_dot"])
def test_object_state_not_finite_in_flight(fresh, field):
    def nan(last):
        msg = type(last)(header=last.header, y=last.y, y_dot=last.y_dot, valid=True, reason="")
        setattr(msg, field, math.nan)
        return msg

    report = inject_object_state(fresh, nan, "free_flight")
    assert_safe_hold(fresh, report, r"non-finite object state marked valid")


def test_gripper_state_not_finite_while_pumping(fresh):
    """A NaN gripper velocity with the arm at speed: the abort must also brake the arm to rest."""
    from regrasp_interfaces.msg import GripperState

    pub = fresh.publisher(GripperState, topics.GRIPPER_STATE)
    rf = fresh.start()
    fresh.spin_to_phase("energy_pumping")
    fresh.spin_sim(0.35)
    assert abs(fresh.s.ground_truth.gripper_velocity) > 0.5  # the arm is moving fast
    msg = GripperState(valid=True, height=fresh.s.ground_truth.gripper_height, velocity=math.nan)
    msg.header.stamp = fresh.s.ground_truth.header.stamp
    pub.publish(msg)
    report = fresh.watch_hold(fresh.result(rf))

    assert_safe_hold(fresh, report, r"non-finite gripper input")


def test_normal_force_command_not_finite(fresh):
    """NaN force commands in the slide: the gripper driver refuses each and keeps clamping."""
    from regrasp_interfaces.msg import NormalForceCommand

    pub = fresh.publisher(NormalForceCommand, topics.NORMAL_FORCE_CMD)
    rf = fresh.start()
    fresh.spin_to_phase("catch")
    t0 = fresh.sim_time()
    n_before = len(fresh.driver)
    while fresh.sim_time() < t0 + 0.1:
        pub.publish(NormalForceCommand(normal_force=math.nan))
        fresh.spin_sim(0.002)
    during = [s.value for s in fresh.driver[n_before:]]
    result = fresh.result(rf)
    fresh.spin_sim(HELD_FOR_S)

    refused = [st for st in during if math.isnan(st.commanded_force)]
    assert refused, "the driver never saw the NaN commands"
    for st in during:
        assert all(math.isfinite(t) for t in st.jaw_torque) and math.isfinite(st.applied_force)
    # During the catch the supervisor asks for catch.normal_force; the refusals kept the last good
    # one.
    assert min(st.applied_force for st in refused) >= fresh.holding_force
    gt = fresh.s.ground_truth
    assert gt.in_jaws and all(s.value.in_jaws for s in fresh.truth)
    # The supervisor's own commands were fine: the regrasp may still succeed, and then on target.
    if result.success:
        assert abs(gt.y - Y_GOAL) <= 0.005
