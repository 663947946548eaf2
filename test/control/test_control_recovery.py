"""Recovery on the 1-D plant: a toss that falls short is tossed again from where the bar is, a
rise beyond the arm's speed limit is split into several tosses, what no sequence reaches is
refused with the reason, and the nu/m estimate of the slide is reported against the truth."""

import os

import pytest

from regrasp_bringup.model_runner import run_regrasp
from regrasp_common.config import load_config, with_overrides

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CFG = load_config(os.path.join(CONFIG_DIR, "sim_paper.yaml"))
# A Franka-like arm as the controller knows it: 13 m/s^2 both ways, 1.7 m/s (the plant's arm is
# limited to 13 m/s^2 by gripper.max_accel; the plan keeps the speed below 0.9 x 1.7).
FRANKA = with_overrides(
    CFG,
    {
        "gripper.max_accel": 13.0,
        "gripper.brake_accel": 13.0,
        "gripper.max_speed": 1.7,
        "controller.open_loop_accel": 12.0,
        "energy.offset": 0.01,
    },
)


def test_a_toss_that_falls_short_is_tossed_again_and_ends_on_the_goal():
    r = run_regrasp(CFG, plant_overrides={"toss_scale": 0.7}, record=False)
    assert r.success and abs(r.error) <= 0.002, r.reason
    assert len(r.tosses) == 2
    first, second = r.tosses
    assert first["y_caught"] < CFG.task.yd  # the first catch: below the goal
    assert second["y_start"] == pytest.approx(first["y_caught"], abs=1e-3)
    assert second["y_caught"] >= CFG.task.yd
    assert "re-toss" in " ".join(t["reason"] for t in r.transitions)
    assert not r.dropped


def test_with_one_toss_allowed_the_short_catch_ends_in_a_hold_with_the_reason():
    cfg = with_overrides(CFG, {"recovery.max_tosses": 1})
    r = run_regrasp(cfg, plant_overrides={"toss_scale": 0.7}, record=False)
    assert not r.success and not r.dropped and r.at_rest
    assert "no toss is left" in r.reason and "below the goal" in r.reason


def test_a_toss_that_goes_long_is_caught_before_the_bar_end_and_slides_down():
    r = run_regrasp(CFG, 0.05, 0.3, plant_overrides={"toss_scale": 1.3}, record=False)
    assert r.success, r.reason
    assert len(r.tosses) == 1 and not r.dropped


def test_a_goal_beyond_one_toss_of_a_franka_like_arm_takes_two():
    r = run_regrasp(FRANKA, 0.05, 0.07, record=False)
    assert r.success and abs(r.error) <= 0.002, r.reason
    assert len(r.tosses) == 2
    assert r.max_gripper_speed <= 1.7
    assert "2 tosses" in r.transitions[0]["reason"]


def test_what_no_sequence_of_tosses_reaches_is_refused_naming_why():
    r = run_regrasp(FRANKA, 0.05, 0.2, record=False)
    assert not r.success and r.outcome_phase == "ABORT" and not r.dropped
    assert "cannot be reached" in r.reason and "recovery.max_tosses" in r.reason
    assert r.tosses == []


def test_the_paper_variant_tosses_once():
    r = run_regrasp(CFG, controller="paper", plant_overrides={"toss_scale": 0.7}, record=False)
    assert len(r.tosses) == 1 and not r.success


def test_nu_over_m_is_estimated_in_the_slide_and_judged_against_the_truth():
    mass, nu = 0.156 * 1.25, 0.8 * 0.85
    r = run_regrasp(CFG, plant_overrides={"mass": mass, "nu": nu, "mu": 0.85}, record=False)
    est = r.estimate["nu_over_m_first_slide"]
    assert est["truth"] == pytest.approx(nu / mass)
    assert est["nominal"] == pytest.approx(0.8 / 0.156)
    assert abs(est["relative_error"]) < 0.02  # nominal is 36 % off
    assert r.success, r.reason


def test_a_variant_that_tosses_once_names_its_own_limit_not_recovery_max_tosses():
    # paper_fixed gets one toss whatever recovery.max_tosses says (4 in this file's config)
    assert CFG.recovery.max_tosses > 1
    r = run_regrasp(
        CFG, controller="paper_fixed", plant_overrides={"toss_scale": 0.7}, record=False
    )
    assert not r.success and not r.dropped
    assert "no toss is left (one toss: this variant does not toss again)" in r.reason, r.reason
    assert "recovery.max_tosses" not in r.reason
