"""The state filter's validation gate must not lose a bar in flight (once a strict xfail).

Found by the rate_accuracy campaign (issue #26): draw 240 of config/manipulator_h_real.yaml's
campaign (seed 12, before the parts' tolerances: realism.tolerances off here), at the real-time
rate of 200 Hz, on the 1-D plant. The rise stalls at the arm's speed limit and the bar is
released; in flight the filter predicts it rising (about +0.7 m/s) while the camera sees it fall.
The gate counted each period's offer of the same refused frame as a refusal (three offers of one
60 Hz frame at 200 Hz), then took the track with only its position's variance inflated: the
velocity stayed wrong, the apex was never seen, no catch came, and the bar left the open jaws at
its end. BarStateFilter.update now counts a frame once and lets the velocity go too when the
refused frames ran away from the prediction (test_control_estimator.py has both in small).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides
from regrasp_common.variants import PRESETS

CONFIG = Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml"
RATE_HZ = 200.0
DRAW = 240


def _draw_240(cfg):
    draws = draw_runs(
        cfg,
        DRAW + 1,
        12,
        parse_mismatch("mass=0.3,mu=0.2,nu=0.2"),
        cfg.plant.camera_noise,
        cfg.camera.rate,
        cfg.camera.latency,
    )
    return draws[DRAW]


def _cfg(rate_hz: float):
    # the plant as the campaign found it, before the parts' tolerances (realism.tolerances): with
    # them this draw's arm answers otherwise and the flight does not reach the gate's case
    return with_overrides(
        load_config(CONFIG),
        {
            "loop.control_rate": rate_hz,
            "sim.control_period": 1.0 / rate_hz,
            "realism.tolerances": False,
        },
    )


def test_a_bar_released_at_the_arms_speed_limit_is_caught_at_200_hz():
    cfg = _cfg(RATE_HZ)
    r = run_model(cfg, _draw_240(cfg), "regrasp")
    assert not r.dropped, r.reason


def test_the_same_draw_without_the_gate_is_caught():
    # what made the loss above the gate's and nothing else's
    cfg = _cfg(RATE_HZ)
    no_gate = dataclasses.replace(PRESETS["regrasp"], reject_outliers=False)
    r = run_model(cfg, _draw_240(cfg), no_gate)
    assert not r.dropped and r.success, r.reason
