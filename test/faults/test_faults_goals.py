"""Goals the bar cannot reach: refused at once with the reason, the bar held and the arm still.

A graph of its own (events executor): after aborted regrasps and resets the arm does not come to
rest (see docs/faults.md, known issues), so these run on a graph that saw no fault.
"""

from __future__ import annotations

import math

import pytest
from regrasp_testing.faults import HELD_FOR_S, FaultRig, assert_safe_hold

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def fresh():
    r = FaultRig()
    try:
        yield r
    finally:
        r.s.close()


def settle_after_reset(rig):
    rig.s.reset(0.05)
    rig.spin_sim(0.02)


@pytest.mark.parametrize("y_goal", [-0.01, 0.41, math.nan, math.inf])
def test_goal_outside_the_bar_fails_at_once(fresh, y_goal):
    settle_after_reset(fresh)
    t0 = fresh.sim_time()
    rf = fresh.s.send_goal(y_goal)
    result = fresh.result(rf)
    assert not result.success and "outside the bar" in result.reason
    assert fresh.sim_time() - t0 < 0.05  # at once, not after a toss
    fresh.spin_sim(0.2)
    gt = fresh.s.ground_truth
    assert gt.in_jaws and abs(gt.gripper_velocity) <= 0.01
    assert fresh.s.status.normal_force_cmd >= fresh.holding_force


@pytest.mark.parametrize("y_goal", [0.4, 0.0])
def test_goal_at_an_end_of_the_bar(fresh, y_goal):
    """The jaws cannot hold the bar by its very end: refused at once with the reason, bar held."""
    settle_after_reset(fresh)
    rf = fresh.s.send_goal(y_goal)
    result = fresh.result(rf)
    fresh.spin_sim(HELD_FOR_S)
    assert not result.success and "end_margin" in result.reason
    gt = fresh.s.ground_truth
    assert gt.in_jaws and abs(gt.gripper_velocity) <= 0.01
    assert fresh.s.status.normal_force_cmd >= fresh.holding_force


def test_a_toss_the_arm_cannot_give_aborts_into_a_hold():
    """A goal the arm cannot toss the bar to: with its joints limited to 2 rad/s the gripper cannot
    reach the release speed. The supervisor sees the rise stall far from E'_d, cuts the toss short
    (instead of riding the arm to the end of its reach), and plans the re-toss below the speed the
    arm stalled at: more tosses than recovery.max_tosses allows, so it fails the goal with that
    reason and holds the bar."""

    rig = FaultRig(overrides={"arm_motion": {"max_joint_velocity": 2.0}})
    try:
        rig.s.reset(0.05)
        rig.spin_sim(0.02)
        result = rig.result(rig.s.send_goal(0.2))
        report = rig.watch_hold(result)
        assert_safe_hold(
            rig, report, r"cannot give the toss its energy|no re-toss can reach|no toss is left"
        )
    finally:
        rig.s.close()
