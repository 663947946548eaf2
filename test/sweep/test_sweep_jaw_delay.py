"""gripper.jaw_delay is what the controller is told of the jaws: the state filter lets a released
bar go that much later. Jaws faster than told must cost precision at most, never the bar."""

from __future__ import annotations

from pathlib import Path

import pytest

from regrasp_bringup.result_producers import GROUPS
from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_bringup.sweep.workers import run_model
from regrasp_common.config import load_config, with_overrides
from regrasp_common.sections.realism import SWITCHES

CONFIG = Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml"
# the one-at-a-time campaign's camera row: every imperfection but the camera's off, so the jaws are
# ideal while the controller is told their 16 ms
IDEAL_JAWS = {f"realism.{k}": False for k in SWITCHES if k not in GROUPS["camera"]}


@pytest.mark.parametrize("controller", ["regrasp", "open_loop"])
def test_jaws_faster_than_told_never_drop_the_bar(controller):
    cfg = with_overrides(load_config(CONFIG), IDEAL_JAWS)
    assert cfg.gripper.jaw_delay > 0.0
    draws = draw_runs(
        cfg,
        9,
        12,
        parse_mismatch("mass=0.3,mu=0.2,nu=0.2"),
        cfg.plant.camera_noise,
        cfg.camera.rate,
        cfg.camera.latency,
    )
    # draw 8: a short re-toss released 3 cm below the bar's end; with the filter holding the bar
    # for the told delay and nothing more, it left the jaws at their end (both controllers)
    r = run_model(cfg, draws[8], controller)
    assert not r.dropped, r.reason
