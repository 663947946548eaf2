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
