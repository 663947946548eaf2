"""The fast mode's catch at the bar's bottom end: on an arm that answers late, a toss that rises too
far is caught while it can still be stopped, not at the end margin (where an open-loop toss on the
Manipulator-H-like arm profile left the jaws)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides
from regrasp_control.core.fast_plan import stop_distance

CONFIG = Path(__file__).resolve().parents[2] / "config" / "sim_paper.yaml"
LATE_ARM = {
    "controller.mode": "fast",
    "realism.arm": True,
    "realism.arm_profile": "manipulator_h",
    "gripper.max_accel": 30.0,
    "gripper.brake_accel": 30.0,
    "gripper.arm_delay": 0.035,
}


def test_stop_distance_over_stages():
    assert stop_distance(2.0, [(math.inf, 4.0)]) == pytest.approx(0.5)
    # 0.1 s coasting at 2 m/s, then 4 m/s^2
    assert stop_distance(2.0, [(0.1, 0.0), (math.inf, 4.0)]) == pytest.approx(0.2 + 0.5)
    # accelerating for 0.1 s (to 3 m/s), then braking
    assert stop_distance(2.0, [(0.1, -10.0), (math.inf, 9.0)]) == pytest.approx(0.25 + 0.5)
    # stops inside the first stage
    assert stop_distance(1.0, [(1.0, 10.0), (math.inf, 1.0)]) == pytest.approx(0.05)
    assert stop_distance(1.0, [(math.inf, 0.0)]) == math.inf
    assert stop_distance(0.0, [(0.1, -1.0), (math.inf, 1.0)]) == pytest.approx(0.005 + 0.005)


@pytest.mark.parametrize("index", [7, 55])
def test_an_open_loop_fast_toss_on_a_late_arm_is_caught_before_the_bars_end(index):
    # Draws 7 and 55 of `regrasp sweep --config config/sim_paper.yaml --seed 1 --n 200` with the
    # campaign's camera (0.5 mm, 200 Hz, 10 ms) and this arm: the open loop's toss rose past the
    # goal and the end-margin catch came too late to stop it (22.7 and 25.4 mm past the end).
    cfg = with_overrides(load_config(CONFIG), LATE_ARM)
    draws = draw_runs(cfg, 200, 1, parse_mismatch("mass=0.3,mu=0.2,nu=0.2"), 0.0005, 200.0, 0.01)
    r = run_model(cfg, draws[index], "open_loop", velocity_window=3)
    assert not r.dropped, r.reason
