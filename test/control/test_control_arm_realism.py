"""The controller against a late, inexact arm (told nominal limits only): the arm observer's fit
(core/arm_observer.py), and the release that waits for the arm to brake."""

import dataclasses
from pathlib import Path

import pytest

from regrasp_common.arm_profiles import ArmResponse, profile
from regrasp_common.config import load_config
from regrasp_common.variants import PRESETS, replace_options
from regrasp_control.core.arm_observer import ArmObserver
from regrasp_control.core.runner import run_regrasp

REAL = load_config(Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml")
ARM_ONLY = dataclasses.replace(REAL, realism=REAL.realism.only("arm"))


def _drive(arm, obs, n=300, dt=0.001):
    v = 0.0
    for k in range(n):
        t = k * dt
        obs.observe(v)
        a_cmd = 5.0 if t < 0.1 else (10.0 if t < 0.2 else -5.0)  # steps, below the speed limit
        obs.command(a_cmd)
        v += arm.step(t, a_cmd, v, dt) * dt
    return v


@pytest.mark.parametrize("gain", [0.9, 1.0, 1.1])
def test_observer_fits_the_delay_and_gain_of_a_late_arm(gain):
    p = profile("manipulator_h")
    obs = ArmObserver(0.001)
    obs.reset(0.0)
    _drive(ArmResponse(p, gain=gain), obs)
    # delay (16 ms) + lag (15 ms) + half a command cycle (4 ms), as one pure delay and a gain
    assert 0.015 <= obs.delay <= 0.045
    assert obs.gain == pytest.approx(gain, rel=0.15)


def test_observer_of_an_ideal_arm_is_the_identity():
    obs = ArmObserver(0.001)
    obs.reset(0.0)
    _drive(ArmResponse(profile("ideal"), extra_accel_limit=150.0), obs)
    assert obs.delay == 0.0 and obs.gain == pytest.approx(1.0, abs=1e-9)
    assert obs.velocity_ahead(1.25) == 1.25
    assert obs.accel_now(3.0) == pytest.approx(3.0)


def test_release_waits_for_the_arm_to_brake():
    regrasp = run_regrasp(ARM_ONLY, 0.04, 0.113, controller="regrasp", seed=0, record=False)
    assert regrasp.success and abs(regrasp.error) < 0.001, regrasp.reason
    # without the predictor and the braking release the late arm goes on accelerating with the
    # jaws open: the bar slides down in them and the toss falls far short
    naive = replace_options(PRESETS["regrasp"], predict_arm=False, release_on_braking=False)
    r = run_regrasp(ARM_ONLY, 0.04, 0.113, controller=naive, seed=0, record=False)
    assert not r.success and abs(r.error) > 0.01
    # the paper's algorithm, sign of (9) fixed, has the same fate
    p = run_regrasp(ARM_ONLY, 0.04, 0.113, controller="paper_fixed", seed=0, record=False)
    assert not p.success


def test_a_bar_sliding_out_at_its_top_end_is_caught_not_dropped():
    """A draw of the realistic campaign (grasped 28 mm from the bar's top end, the goal 0.27 m
    down the bar) whose toss goes wrong: the bar slides down in the open jaws after the release.
    With catch_at_top_end the jaws clamp before it leaves them (the run then ends in the safe
    hold, the bar held); without it the bar drops."""
    from regrasp_bringup.sweep.draws import Mismatch, draw_runs
    from regrasp_bringup.sweep.workers import run_model

    draw = draw_runs(REAL, 24, 12, Mismatch(mass=0.3, mu=0.2, nu=0.2), 0.0005, 60.0, 0.03)[10]
    assert draw.y0 < 0.03 and draw.y_goal > 0.25

    caught = run_model(REAL, draw, PRESETS["regrasp"])
    assert not caught.dropped, caught.reason
    assert caught.reason.startswith("caught at y = "), caught.reason  # the safe hold after it
    naive = run_model(REAL, draw, replace_options(PRESETS["regrasp"], catch_at_top_end=False))
    assert naive.dropped, naive.reason
