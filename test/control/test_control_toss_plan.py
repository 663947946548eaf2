"""Toss plans (core/toss_plan.py): the rise one toss gives within the arm's speed limit, the split
into several tosses, the refusal naming why, and the efficiency learned from a toss."""

import math

import pytest

from regrasp_control.core.energy import release_velocity
from regrasp_control.core.friction import G
from regrasp_control.core.toss_plan import (
    MAX_EFFICIENCY,
    TossEfficiency,
    TossLimits,
    below_reach,
    plan_tosses,
    planned_rise,
    toss_rise,
)

M, F_MIN = 0.156, 0.115
FRANKA = TossLimits(mass=M, f_min=F_MIN, brake_accel=13.0, max_speed=1.7, speed_margin=0.9)


@pytest.mark.parametrize("brake", [13.0, 100.0, math.inf])
def test_toss_rise_is_the_inverse_of_the_release_velocity(brake):
    v = release_velocity(0.05, 0.3, M, F_MIN, brake)
    assert toss_rise(v, M, F_MIN, brake) == pytest.approx(0.25, rel=1e-12)


def test_a_franka_like_arm_rises_about_21_mm_per_toss():
    # v^2 (1/(2 (g + f_min/m)) - 1/(2 b)) at 0.9 x 1.7 m/s, b = 13 m/s^2
    expected = (0.9 * 1.7) ** 2 * (0.5 / (G + F_MIN / M) - 0.5 / 13.0)
    assert FRANKA.max_rise == pytest.approx(expected)
    assert 0.018 < FRANKA.max_rise < 0.024


def test_one_toss_without_a_speed_limit():
    plan = plan_tosses(0.05, 0.3, TossLimits(M, F_MIN, 100.0), max_tosses=4)
    assert plan.catches == (0.3,) and not plan.refused


def test_a_long_rise_is_split_into_equal_tosses_within_the_limit():
    plan = plan_tosses(0.05, 0.10, FRANKA, max_tosses=5)
    assert plan.tosses == 3 and not plan.refused
    assert plan.catches[-1] == pytest.approx(0.10)
    steps = [b - a for a, b in zip((0.05,) + plan.catches[:-1], plan.catches, strict=True)]
    assert all(s == pytest.approx(0.05 / 3) for s in steps)
    assert max(steps) <= FRANKA.max_rise
    assert "3 tosses" in plan.reason


def test_what_no_sequence_reaches_is_refused_with_the_reason():
    plan = plan_tosses(0.05, 0.30, FRANKA, max_tosses=4)
    assert plan.refused and not plan.catches
    assert "needs 12 tosses" in plan.reason and "recovery.max_tosses" in plan.reason
    assert "gripper.max_speed 1.7" in plan.reason


def test_braking_slower_than_the_bar_refuses_every_toss():
    plan = plan_tosses(0.05, 0.1, TossLimits(M, F_MIN, brake_accel=9.0), max_tosses=10)
    assert plan.refused and "brake_accel" in plan.reason


def test_a_low_efficiency_needs_more_tosses_and_a_higher_aim():
    full = plan_tosses(0.05, 0.09, FRANKA, max_tosses=10)
    weak = plan_tosses(0.05, 0.09, FRANKA, max_tosses=10, efficiency=0.5)
    assert weak.tosses > full.tosses
    assert planned_rise(0.1, 0.2, 0.5) == pytest.approx(0.2)


def test_efficiency_is_the_geometric_mean_of_achieved_over_planned():
    e = TossEfficiency()
    assert e.update(0.2, 0.1) == pytest.approx(0.5)
    assert e.update(0.1, 0.2) == pytest.approx(1.0)  # 0.5 and 2.0 cancel
    assert e.update(0.1, 10.0) <= MAX_EFFICIENCY  # a wild catch is bounded
    assert e.update(0.0, 0.1) == e.value  # nothing planned: nothing learned


def test_an_affine_efficiency_learns_the_loss_every_toss_pays():
    """A late arm loses about the same 40 mm of every toss: from a long toss and a short one the
    line achieved = e * planned - loss is found, and the next short toss is planned for it; the
    ratio alone would aim it far short."""
    e = TossEfficiency(affine=True)
    e.update(0.125, 0.95 * 0.125 - 0.04)
    assert e.loss == 0.0  # one toss: a ratio
    e.update(0.05, 0.95 * 0.05 - 0.04)
    assert e.value == pytest.approx(0.95) and e.loss == pytest.approx(0.04)
    rise = planned_rise(0.30, 0.33, e.value, e.loss)
    assert 0.95 * rise - 0.04 == pytest.approx(0.03)
    ratio = TossEfficiency()
    ratio.update(0.125, 0.95 * 0.125 - 0.04)
    ratio.update(0.05, 0.95 * 0.05 - 0.04)
    short = planned_rise(0.30, 0.33, ratio.value)
    assert 0.95 * short - 0.04 < 0.027  # the ratio's toss falls short by a tenth or more


def test_an_affine_efficiency_falls_back_to_the_ratio_when_the_line_says_nothing():
    alike = TossEfficiency(affine=True)
    alike.update(0.1, 0.06)
    alike.update(0.102, 0.05)  # planned rises too alike to tell a loss from a ratio
    assert alike.loss == 0.0
    gain = TossEfficiency(affine=True)
    gain.update(0.1, 0.1)
    gain.update(0.05, 0.06)  # a line with a negative loss: no loss, the ratio
    assert gain.loss == 0.0 and gain.value == pytest.approx(math.sqrt(1.0 * 1.2))


def test_below_reach_is_below_the_goal_by_more_than_the_tolerance():
    assert below_reach(0.197, 0.2, 0.002) and not below_reach(0.199, 0.2, 0.002)
    assert not below_reach(0.3, 0.2, 0.002)
