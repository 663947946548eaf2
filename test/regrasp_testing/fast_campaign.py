"""Draws of the fast mode's 1-D campaign (`regrasp sweep --config config/sim_paper.yaml --seed 1`
with model_fast's mismatch and camera: 0.5 mm noise, 200 Hz, 10 ms latency) for the tests that
replay one of them, and the Manipulator-H-like arm that answers late."""

from __future__ import annotations

from pathlib import Path

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides

CONFIG = Path(__file__).resolve().parents[2] / "config" / "sim_paper.yaml"
FAST = {"controller.mode": "fast"}
# The Manipulator-H-like profile (16 ms delay, 15 ms lag, 30 m/s^2; its jerk and speed limits act
# in the arm), the controller told its nominal acceleration and delay (docs/hardware_models.md).
LATE_ARM = {
    **FAST,
    "realism.arm": True,
    "realism.arm_profile": "manipulator_h",
    "gripper.max_accel": 30.0,
    "gripper.brake_accel": 30.0,
    "gripper.arm_delay": 0.035,
}


def run_campaign_draw(overrides: dict, index: int, controller: str = "regrasp"):
    """Draw `index` of the campaign under the config's `overrides`, run on the 1-D plant (the
    runner's RunResult)."""
    cfg = with_overrides(load_config(CONFIG), overrides)
    mismatch = parse_mismatch("mass=0.3,mu=0.2,nu=0.2")
    draw = draw_runs(cfg, index + 1, 1, mismatch, 0.0005, 200.0, 0.01)[index]
    return run_model(cfg, draw, controller, velocity_window=3)
