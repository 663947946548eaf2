"""The tracker's marker calibration (regrasp_sim.calibration) and the value the file carries."""

from __future__ import annotations

import dataclasses
import math
import os

import pytest

from regrasp_common.config import load_config
from regrasp_sim import calibration
from regrasp_sim.scene import bar_tilt, world_of

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "manipulator_h_real.yaml")


@pytest.fixture(scope="module")
def cfg():
    return load_config(CONFIG, sections=calibration.SECTIONS)


def test_the_files_gap_bias_is_what_a_new_calibration_finds(cfg):
    # three grasps of the eight the file's value came from, and two it did not see
    cal = calibration.marker_gap_bias(cfg, seeds=(1, 4, 8, 11, 12))
    spread = cfg.tracker.gap_bias_std * cal.metres_per_px / cal.baseline  # the prior's, as a share
    assert 0.002 < cal.mean < 0.005  # about a third of a percent outward (perspective.py)
    assert cal.mean == pytest.approx(cfg.tracker.gap_bias, abs=spread)
    assert cal.std_px <= cfg.tracker.gap_bias_std


def test_the_sweep_fits_the_grasps_tilt(cfg):
    # the calibration's own fit, with no prior on the bias, finds the tilt the grasp drew
    a, share = calibration.sweep_fit(cfg, 7)
    tilt = bar_tilt(world_of(cfg.realism, 7), 7)  # what the scene of sim.seed 7 turns the bar by
    assert abs(math.degrees(tilt)) > 1.0
    assert abs(math.degrees(-math.asin(a) - tilt)) < 0.2
    assert share > 0.0


def test_the_calibration_refuses_a_plain_scale_file(cfg):
    plain = dataclasses.replace(cfg, tracker=dataclasses.replace(cfg.tracker, perspective=False))
    with pytest.raises(ValueError, match="perspective"):
        calibration.marker_gap_bias(plain)


def test_the_command_refuses_a_missing_file_with_exit_2(capsys, tmp_path):
    assert calibration.main(["--config", str(tmp_path / "missing.yaml")]) == 2
    assert "missing.yaml" in capsys.readouterr().err
