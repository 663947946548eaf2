"""The fast mode's final approach must end: settled above the goal after it (its goal clamp aims
on the latency and jaw delay the controller is told, and came early), the approach goes on, at
most fast_slide.MAX_FAST_APPROACHES times more, and the regrasp then ends in DONE or in the safe
hold with the stop named. Draw 0 of config/manipulator_h_real.yaml's campaign at seed 3 (mass,
mu and nu drawn, fast mode) held clamped 5.6 mm above the goal until the plant's time ran out."""

from __future__ import annotations

from pathlib import Path

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides
from regrasp_control.core.fast_slide import MAX_FAST_APPROACHES

CONFIG = Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml"


def test_a_fast_final_approach_that_stops_above_the_goal_goes_on_and_ends():
    cfg = with_overrides(load_config(CONFIG), {"controller.mode": "fast"})
    draw = draw_runs(
        cfg,
        1,
        3,
        parse_mismatch("mass=0.3,mu=0.2,nu=0.2"),
        cfg.plant.camera_noise,
        cfg.camera.rate,
        cfg.camera.latency,
    )[0]
    r = run_model(cfg, draw, "regrasp")
    assert not r.dropped, r.reason
    assert r.outcome_phase in ("DONE", "ABORT"), (r.outcome_phase, r.reason)
    if r.outcome_phase == "ABORT":
        assert f"after {MAX_FAST_APPROACHES + 1} final approaches" in r.reason, r.reason
