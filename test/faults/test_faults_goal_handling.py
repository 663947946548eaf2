"""The Regrasp action's goal handling on a running regrasp: a second goal is refused and the first
goes on; a cancel in flight or in the slide ends in the safe hold. And an object state from the
future (a camera with a wrong clock), which test_faults_graph's graph has no room left for.

A graph of its own (events executor): one graph that has run more than about six regrasps in a row
fails the next ones, and a graph that refused goals after resets does not bring the arm to rest
(docs/faults.md, known issues), so these run on a graph of their own.
"""

from __future__ import annotations

import pytest
from regrasp_testing.faults import assert_safe_hold, inject_object_state, stamp_s

pytestmark = pytest.mark.ros


def test_a_second_goal_while_one_runs_is_refused_and_the_first_goes_on(fresh):
    from regrasp_interfaces.action import Regrasp

    rf = fresh.start()
    fresh.spin_to_phase("energy_pumping")
    gf = fresh.s.action.send_goal_async(Regrasp.Goal(y_goal=0.25, offset=-1.0))
    assert fresh.s.spin_until(gf.done, 30)
    second = gf.result().get_result_async()
    assert fresh.s.spin_until(second.done, 30)
    res = second.result().result
    assert not res.success and "another regrasp goal is running" in res.reason
    first = fresh.result(rf)
    assert first.success, first.reason
    assert fresh.s.ground_truth.in_jaws


@pytest.mark.parametrize("phase", ["free_flight", "slide"])
def test_a_cancel_in_flight_or_in_the_slide_ends_in_a_hold(fresh, phase):
    rf = fresh.start()
    fresh.spin_to_phase(phase)
    fresh.s.goal_handle.cancel_goal_async()
    report = fresh.watch_hold(fresh.result(rf))
    assert_safe_hold(fresh, report, r"cancel")


def test_object_state_from_the_future_blames_the_tracker(fresh):
    """An object state stamped 1 s ahead of the clock (a camera with a wrong clock): the abort
    names it, not the arm controller (every gripper state would look late next to it)."""

    def future(last):
        msg = type(last)(header=last.header, y=last.y, y_dot=last.y_dot, valid=True, reason="")
        t = stamp_s(last.header.stamp) + 1.0
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t - int(t)) * 1e9))
        return msg

    report = inject_object_state(fresh, future, "slide")
    assert "gripper state" not in report.reason and "arm controller" not in report.reason
    assert_safe_hold(fresh, report, r"object state from the future: .*tracker")
