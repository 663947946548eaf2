"""A known failure (strict xfail): the state filter's validation gate can lose a bar in flight.

Found by the rate_accuracy campaign (issue #26): draw 240 of config/manipulator_h_real.yaml's
campaign (seed 12, before the parts' tolerances: realism.tolerances off here), at the real-time
rate of 200 Hz, on the 1-D plant. The rise stalls at the
arm's speed limit and the bar is released; in flight the filter predicts it on rising (about
+0.7 m/s) while the camera sees it fall, refuses two samples in a row at the gate, and then takes
the third with only its position's variance inflated: the velocity stays wrong, the apex is
never seen, no catch comes, and the bar leaves the open jaws at its end. With the gate off
(reject_outliers False) the same draw succeeds, and at 1 kHz it succeeds with the gate on. The
fix belongs in regrasp_control.core.estimator.BarStateFilter.update (a track taken after
rejections has an unknown velocity too); it changes the campaigns, so it comes with their rerun.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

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


@pytest.mark.xfail(
    strict=True,
    reason="the validation gate keeps a wrong velocity after it takes a moved track: the bar "
    "is lost in flight (module doc)",
)
def test_a_bar_released_at_the_arms_speed_limit_is_caught_at_200_hz():
    cfg = _cfg(RATE_HZ)
    r = run_model(cfg, _draw_240(cfg), "regrasp")
    assert not r.dropped, r.reason


def test_the_same_draw_without_the_gate_is_caught():
    # what makes the xfail above the gate's and nothing else's
    cfg = _cfg(RATE_HZ)
    no_gate = dataclasses.replace(PRESETS["regrasp"], reject_outliers=False)
    r = run_model(cfg, _draw_240(cfg), no_gate)
    assert not r.dropped and r.success, r.reason
