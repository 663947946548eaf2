"""Node crashes in the in-process graph: the tracker or the arm controller dies mid-regrasp.

A crash is the node leaving the executor and being destroyed (FaultRig.kill); the next test gets a
fresh one. These run on rclpy's SingleThreadedExecutor: the EventsExecutor of this rclpy keeps
running the callbacks of a node removed from it, which then hit destroyed handles.
Each test checks the issue's safe hold (regrasp_testing.faults.assert_safe_hold).
"""

from __future__ import annotations

import pytest
from regrasp_testing.faults import STALE, assert_safe_hold, last_object_state

from regrasp_common import topics

pytestmark = pytest.mark.ros


# rclpy's EventsExecutor runs callbacks of a removed node (docs/faults.md): crashes on this one.
RIG_EXECUTOR = "single"


@pytest.mark.parametrize("phase", ["free_flight", "slide"])
def test_tracker_dies(fresh, phase):
    """The tracker crashes with the bar in flight (the clamp must catch it) or sliding."""
    rf = fresh.start()
    fresh.spin_to_phase(phase)
    fresh.kill("tracker")
    report = fresh.watch_hold(fresh.result(rf))
    assert_safe_hold(fresh, report, STALE)


def test_stale_object_state(fresh):
    """The tracker stops and the same (ever older) object state keeps coming at the camera rate."""
    from regrasp_interfaces.msg import ObjectState

    pub = fresh.publisher(ObjectState, topics.OBJECT_STATE)
    rf = fresh.start()
    fresh.spin_to_phase("slide")
    fresh.kill("tracker")
    fresh.spin_sim(0.01)  # what the tracker sent before it died is in
    old = last_object_state(fresh)
    while not rf.done():
        pub.publish(old)
        fresh.spin_sim(0.005)
    report = fresh.watch_hold(fresh.result(rf))

    assert_safe_hold(fresh, report, STALE)


def test_arm_controller_dies_while_pumping(fresh):
    """The arm controller crashes with the arm at speed; the sim's lockstep drops it, sim time runs
    on, and the supervisor's watchdog (on sim time) aborts and keeps the jaws clamped."""
    rf = fresh.start()
    fresh.spin_to_phase("energy_pumping")
    fresh.spin_sim(0.1)
    fresh.kill("arm_motion")
    report = fresh.watch_hold(fresh.result(rf))
    assert_safe_hold(fresh, report, r"no gripper state for .* > gripper_state_timeout")
