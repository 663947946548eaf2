"""The end of the slide on realistic parts: the hold judges on camera samples taken after its clamp
(measured_hold), and a slide resumed from a hold short of the goal is a timed free-fall pulse whose
timing is learned pulse by pulse (stepped_approach)."""

import math
import types
from pathlib import Path

import pytest

from regrasp_common.config import load_config
from regrasp_common.variants import PRESETS, replace_options
from regrasp_control.core.friction import G
from regrasp_control.core.phases import HOLD_SAMPLES, HOLD_SETTLE, Hold, Run, learn_pulse
from regrasp_control.core.state_machine import (
    ControllerParams,
    Measurement,
    Phase,
    RegraspController,
)

REAL = load_config(Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml")
P = ControllerParams.from_config(REAL)
GOAL = 0.1
RATE, LATENCY = 60.0, 0.03


def _camera(t, y):
    """The newest frame a 60 Hz camera 30 ms late has delivered at t: (stamp, y)."""
    stamp = math.floor((t - LATENCY) * RATE) / RATE
    return Measurement(
        t=t,
        gripper_height=0.0,
        gripper_velocity=0.0,
        y=y,
        y_dot=0.0,
        object_stamp=stamp,
        object_valid=True,
    )


def _held(options, y_filter):
    """A controller just clamped in HOLD at t = 0.1 s, its filter sure the bar is at y_filter."""
    c = RegraspController(P, options)
    c.start(GOAL)
    c.step(_camera(0.05, 0.3))  # a goal below the bar: the slide, no toss
    assert c.phase == Phase.SLIDE
    c.go(0.1, Phase.HOLD, "clamped (test)")
    c._run.filter.start(0.1, y_filter, 0.0, y_sigma=1e-4)  # the slide model's confident guess
    return c


def _run_hold(c, y_true, t_end=0.4):
    t = 0.1
    while t < t_end and c.phase == Phase.HOLD:
        c.step(_camera(t, y_true))
        t += P.control_period
    return c


def test_the_hold_judges_on_samples_after_its_clamp_not_on_the_filters_guess():
    """The filter guessed the bar 10 mm past the goal over the camera's blind window; the camera
    sees it 0.3 mm above. The measured hold ends the regrasp there; the hold on the filter's
    guess calls the bar gone below the goal and tosses again."""
    y_true = GOAL + 3e-4
    c = _run_hold(_held(PRESETS["regrasp"], GOAL - 0.01), y_true)
    assert c.phase == Phase.DONE, c.reason
    assert "error +0.30 mm" in c.reason
    done = c.transitions[-1].t
    # it waited for HOLD_SAMPLES frames exposed HOLD_SETTLE after the clamp to arrive
    first = math.ceil((0.1 + HOLD_SETTLE) * RATE) / RATE
    assert done >= first + (HOLD_SAMPLES - 1) / RATE + LATENCY - 1e-9
    guess = _run_hold(
        _held(replace_options(PRESETS["regrasp"], measured_hold=False), GOAL - 0.01), y_true
    )
    assert guess.phase != Phase.DONE
    assert "moved during the hold" in guess.transitions[-1].reason


def test_one_false_detection_in_the_hold_is_outvoted():
    c = _held(PRESETS["regrasp"], GOAL + 3e-4)
    run = c._run
    entry = 0.1
    ys = [GOAL + 3e-4, GOAL - 0.015, GOAL + 2e-4]  # the middle one a false detection
    y = None
    for k, yk in enumerate(ys):
        run.sample = (entry + HOLD_SETTLE + k / RATE, yk)
        y = Hold.measured_y(c, run, _camera(entry + 0.05 + k / RATE, yk))
        assert (y is None) == (k < HOLD_SAMPLES - 1)
    assert y == pytest.approx(GOAL + 2e-4)


def _stepping(y_above):
    """A controller resuming its slide from rest, y_above the goal (the hold measured it)."""
    c = RegraspController(P, PRESETS["regrasp"])
    c.start(GOAL)
    c.step(_camera(0.05, 0.3))
    run = c._run
    run.stepping = True
    run.filter.start(0.09, GOAL + y_above, 0.0)  # as the hold leaves it
    c.go(0.1, Phase.SLIDE, "held short (test)")
    return c, run


def test_a_resumed_slide_is_a_free_fall_pulse_timed_from_the_distance():
    d = 0.004
    c, run = _stepping(d)
    fall = G - P.nu / P.mass * P.f_min / P.nu
    T = math.sqrt(2.0 * d / fall)  # t0 = 0 before any pulse: the first one falls short
    t, opened = 0.1, []
    while c.phase == Phase.SLIDE and t < 0.3:
        cmd = c.step(_camera(t, GOAL + d))
        if c.phase == Phase.SLIDE:
            opened.append(cmd.normal_force)
        t += P.control_period
    assert c.phase == Phase.HOLD and "pulse of" in c.transitions[-1].reason
    assert run.pulse_length == pytest.approx(T)
    assert len(opened) == pytest.approx(T / P.control_period, abs=1.5)
    assert max(opened) == pytest.approx(P.f_min / P.nu)  # the jaws open, nothing of the cLQR
    assert run.pulse_pending
    # without stepped_approach the resumed slide is the cLQR's (and its goal clamp's)
    off = RegraspController(P, replace_options(PRESETS["regrasp"], stepped_approach=False))
    off.start(GOAL)
    off.step(_camera(0.05, 0.3))
    off._run.stepping = True
    off._run.filter.start(0.09, GOAL + d, 0.0)
    off.go(0.1, Phase.SLIDE, "held short (test)")
    cmd = off.step(_camera(0.1, GOAL + d))
    assert off.phase != Phase.SLIDE or cmd.normal_force != pytest.approx(P.f_min / P.nu)


def test_the_pulse_timing_is_learned_from_each_fall():
    p = types.SimpleNamespace(nu=P.nu, mass=P.mass, f_min=P.f_min)
    ctl = types.SimpleNamespace(p=p)
    fall = G - P.f_min / P.mass
    run = Run(y_goal=GOAL, offset=0.0, t_start=0.0)
    run.pulse_length, run.pulse_pending = 0.03, True
    learn_pulse(ctl, run, 0.002)  # fell 2 mm in 30 ms: the jaws took t0 to let go
    t0 = 0.03 - math.sqrt(2.0 * 0.002 / fall)
    assert run.pulse_t0 == pytest.approx(t0) and t0 > 0.0 and not run.pulse_pending
    run.pulse_length = 0.02
    learn_pulse(ctl, run, 0.003)  # a second fall: t0 is the mean of the two
    assert run.pulse_t0 == pytest.approx(0.5 * (t0 + 0.02 - math.sqrt(2.0 * 0.003 / fall)))
    run.pulse_length = 0.05
    learn_pulse(ctl, run, 0.0)  # no fall at all: the jaws never let go within T
    assert run.pulse_t0 == pytest.approx(0.05)
