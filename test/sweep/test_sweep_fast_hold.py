"""The fast mode's hold: on an arm that answers late its brake brings the gripper to rest rather
than limit-cycling against the arm's lag (the regrasp then never ended); a stop outside the accept
bound slides again, fast, instead of the slow cLQR approach."""

from __future__ import annotations

from pathlib import Path

import pytest

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides

CONFIG = Path(__file__).resolve().parents[2] / "config" / "sim_paper.yaml"
# The Manipulator-H-like profile (16 ms delay, 15 ms lag, 30 m/s^2; its jerk and speed limits act in
# the arm), the controller told its nominal acceleration and delay.
LATE_ARM = {
    "controller.mode": "fast",
    "realism.arm": True,
    "realism.arm_profile": "manipulator_h",
    "gripper.max_accel": 30.0,
    "gripper.brake_accel": 30.0,
    "gripper.arm_delay": 0.031,
}


@pytest.mark.parametrize("index", [2, 11])
def test_the_fast_hold_brings_a_late_arm_to_rest(index):
    # Draws 2 and 11 of `regrasp sweep --config config/sim_paper.yaml --seed 1 --n 200` with the
    # campaign's camera (0.5 mm, 200 Hz, 10 ms) and this arm: the hold's two-period brake swung
    # the gripper between about +-0.8 m/s, so the hold never saw it at rest.
    cfg = with_overrides(load_config(CONFIG), LATE_ARM)
    draws = draw_runs(cfg, 200, 1, parse_mismatch("mass=0.3,mu=0.2,nu=0.2"), 0.0005, 200.0, 0.01)
    r = run_model(cfg, draws[index], "regrasp", velocity_window=3)
    assert r.outcome_phase == "DONE", r.reason
    assert r.success and abs(r.error) <= 0.002 and not r.dropped, r.reason


@pytest.mark.parametrize("index", [3, 90])
def test_a_fast_stop_above_the_goal_slides_again_fast(index):
    # Draws 3 and 90 of the campaign's 1-D draws (ideal arm): the first fast slide stopped 2.8
    # and 4.5 mm above the goal, outside the accept bound. A second fast slide lands within the
    # tolerance in about a time limit; the cLQR final approach took several.
    cfg = with_overrides(load_config(CONFIG), {"controller.mode": "fast"})
    draws = draw_runs(cfg, 100, 1, parse_mismatch("mass=0.3,mu=0.2,nu=0.2"), 0.0005, 200.0, 0.01)
    r = run_model(cfg, draws[index], "regrasp", velocity_window=3)
    assert r.success and abs(r.error) <= 0.002, r.reason
    reasons = [t["reason"] for t in r.transitions]
    assert any("above the goal; fast slide" in x for x in reasons), reasons
    assert r.regrasp_time / r.time_limit <= 2.0, r.regrasp_time / r.time_limit
