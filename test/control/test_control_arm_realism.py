"""The controller against a late, inexact arm (told nominal limits only): the arm observer's fit
(core/arm_observer.py), refitted at each toss, the release that waits for the arm to brake, the
impulse that lasts until the arm moves, the top-end catch and the goal clamp that learns."""

import dataclasses
import math
import types
from pathlib import Path

import numpy as np
import pytest
from regrasp_testing.measurements import meas, place_in

from regrasp_bringup.model_runner import run_regrasp
from regrasp_common.arm_profiles import ArmResponse, profile
from regrasp_common.config import load_config
from regrasp_common.variants import PRESETS, replace_options
from regrasp_control.core.arm_observer import ArmObserver
from regrasp_control.core.flight_phases import Flight
from regrasp_control.core.hold_phase import MAX_CLAMP_CORRECTION, learn_clamp
from regrasp_control.core.phases import Run
from regrasp_control.core.state_machine import (
    ControllerParams,
    Phase,
    RegraspController,
)

REAL = load_config(Path(__file__).resolve().parents[2] / "config" / "manipulator_h_real.yaml")
ARM_ONLY = dataclasses.replace(REAL, realism=REAL.realism.only("arm"))
P_REAL = ControllerParams.from_config(REAL)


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
    # (and nothing told of the arm: gripper.arm_delay's nominal brake alone saves this toss)
    naive = replace_options(PRESETS["regrasp"], predict_arm=False, release_on_braking=False)
    untold = dataclasses.replace(
        ARM_ONLY, gripper=dataclasses.replace(ARM_ONLY.gripper, arm_delay=0.0)
    )
    r = run_regrasp(untold, 0.04, 0.113, controller=naive, seed=0, record=False)
    assert not r.success and abs(r.error) > 0.005  # well outside the 2 mm tolerance
    # the paper's algorithm, sign of (9) fixed, has the same fate
    p = run_regrasp(untold, 0.04, 0.113, controller="paper_fixed", seed=0, record=False)
    assert not p.success


def test_a_bar_sliding_towards_its_top_end_in_flight_is_caught_before_it_leaves():
    """catch_at_top_end: in flight, a bar sliding down in the open jaws (a release the arm ran
    on from, a toss that did not rise) is caught once the stop at the nominal friction, twice,
    and one camera frame more of fall would take it past the top end's margin."""
    for top_end in (True, False):
        c = RegraspController(P_REAL, replace_options(PRESETS["regrasp"], catch_at_top_end=top_end))
        c.start(0.2)
        c.step(meas(0.0, y=0.03))  # the toss starts
        run = c._run
        run.flight.t_release = 0.0  # released: in flight, the catch not armed (the bar never rose)
        place_in(c, 0.0, Phase.FREE_FLIGHT)
        m = meas(0.1, y=0.012, y_dot=-0.3)
        caught = Flight.catch_check(c, run, m)
        if top_end:
            assert caught is not None and c.phase == Phase.CATCH
            assert "top end" in c.transitions[-1].reason
            assert caught.normal_force >= P_REAL.catch_force
        else:
            assert caught is None  # it slides on, and out of the jaws
    # far from the end the same fall is left to the apex rule
    c = RegraspController(P_REAL, "regrasp")
    c.start(0.2)
    c.step(meas(0.0, y=0.2))
    c._run.flight.t_release = 0.0
    place_in(c, 0.0, Phase.FREE_FLIGHT)
    assert Flight.catch_check(c, c._run, meas(0.1, y=0.15, y_dot=-0.3)) is None


def _toss_on_a_late_arm(options, t_goal=0.005, duration=0.3):
    """The controller and the Manipulator-H arm (8 ms command cycle, 16 ms delay, 15 ms lag),
    the bar held at rest in the jaws. The arm runs before the goal comes, so its command samples
    (every 8 ms from t = 0) miss the 1 ms impulse that starts at t_goal."""
    c = RegraspController(P_REAL, options)
    arm = ArmResponse(profile("manipulator_h"))
    dt = P_REAL.control_period
    v = v_max = 0.0
    for k in range(int(round(duration / dt))):
        t = k * dt
        if k == int(round(t_goal / dt)):
            c.start(0.2)
        cmd = c.step(meas(t, y=0.05, v_w=v))
        v += arm.step(t, cmd.accel, v, dt) * dt
        v_max = max(v_max, v)
    return c, v_max


def test_the_impulse_lasts_until_a_late_arm_moves():
    c, v = _toss_on_a_late_arm(PRESETS["regrasp"])
    pumped = [tr for tr in c.transitions if tr.target == Phase.ENERGY_PUMPING]
    assert pumped and "the gripper rises at" in pumped[0].reason
    # held for the arm's command cycle and delay, not the 1 ms of energy.impulse_duration
    assert pumped[0].t - c.transitions[0].t > 0.01
    assert v > 1.0  # the toss went on (released, caught) at the arm's speeds
    # as printed, the impulse lasts 1 ms: the arm never sees it, and (14) keeps y_w_dot at 0
    late = replace_options(PRESETS["regrasp"], impulse_until_moving=False)
    c, v = _toss_on_a_late_arm(late)
    assert c.phase == Phase.ENERGY_PUMPING and v == 0.0


def test_a_re_toss_begun_while_the_catchs_motion_dies_out_waits_for_the_impulses_answer():
    """The catch's motion may still carry the gripper up at a few mm/s when the re-toss begins
    (a slow arm): that is not the arm answering the impulse. Taking it for one ended the impulse
    after 1 ms, the energy pumping saw the rise 'stall' before the arm answered, and released the
    bar with no energy (a simulator draw fell 0.18 m and ended 225 mm below its goal)."""
    c = RegraspController(P_REAL, "regrasp")
    c.start(0.2)
    dt, t = P_REAL.control_period, 0.0
    drift = 0.006  # m/s, above IMPULSE_ANSWER_SHARE of the impulse's ideal answer (5 mm/s)
    while t < 0.02:
        c.step(meas(t, v_w=drift))
        t += dt
    assert c.phase == Phase.IMPULSE
    c.step(meas(t, v_w=drift + 0.01))  # the arm answers
    assert c.phase == Phase.ENERGY_PUMPING


def test_an_arm_that_does_not_move_under_the_impulse_aborts_into_the_hold():
    c = RegraspController(P_REAL, "regrasp")
    c.start(0.2)
    dt = P_REAL.control_period
    t = 0.0
    while c.phase not in (Phase.ABORT, Phase.DONE) and t <= P_REAL.max_toss_time + 0.1:
        cmd = c.step(meas(t, v_w=0.0))
        t += dt
    assert c.phase == Phase.ABORT and "did not rise under the impulse" in c.outcome.reason
    assert cmd.normal_force >= P_REAL.mass * 9.81 / P_REAL.mu


def test_each_toss_fits_the_arm_again():
    """A regrasp that begins with a slide (downward goal) has no fit of the arm: the re-toss after
    a clamp that passed the goal starts one, so the brake acts on the predicted speed."""
    c = RegraspController(P_REAL, "regrasp")
    c.start(0.1)
    c.step(meas(0.0, y=0.3))
    assert c.phase == Phase.SLIDE and not c._run.arm.fitting
    t, dt = 0.0, P_REAL.control_period
    while c.phase != Phase.IMPULSE and t < 1.0:
        t += dt
        c.step(meas(t, y=0.09))  # the bar already 10 mm below the goal: clamp, then re-toss
    assert c.phase == Phase.IMPULSE and "re-toss" in c.transitions[-1].reason
    assert c._run.arm.fitting


def test_the_goal_clamp_learns_where_it_leaves_the_bar():
    ctl = types.SimpleNamespace(
        options=PRESETS["regrasp"], p=types.SimpleNamespace(goal_tolerance=0.002)
    )
    run = Run(y_goal=0.1, offset=0.07, t_start=0.0)
    learn_clamp(ctl, run, 0.003)  # held 3 mm short: the next clamp aims 3 mm further down
    assert run.slide.clamp_correction == pytest.approx(0.003)
    learn_clamp(ctl, run, -0.001)  # then 1 mm past it
    assert run.slide.clamp_correction == pytest.approx(0.002)
    learn_clamp(ctl, run, 0.005)  # bounded to MAX_CLAMP_CORRECTION goal tolerances
    assert run.slide.clamp_correction == pytest.approx(MAX_CLAMP_CORRECTION * 0.002)
    before = run.slide.clamp_correction
    learn_clamp(ctl, run, 0.05)  # a far miss is no clamp's bias
    learn_clamp(ctl, run, math.nan)
    assert run.slide.clamp_correction == before
    off = types.SimpleNamespace(options=PRESETS["paper_fixed"], p=ctl.p)
    run = Run(y_goal=0.1, offset=0.07, t_start=0.0)
    learn_clamp(off, run, 0.003)
    assert run.slide.clamp_correction == 0.0


def test_the_brake_settles_no_faster_than_the_arm_answers():
    """gripper.arm_delay, the arm's nominal answer, holds until a toss fits the arm's own delay: a
    downward regrasp has no toss to fit on, and a brake faster than the arm limit-cycles."""
    p = dataclasses.replace(P_REAL, arm_delay=0.035)
    c = RegraspController(p, PRESETS["regrasp"])
    c.start(0.05)
    c.step(meas(0.0, y=0.2))
    assert c.arm_delay == 0.035
    assert c.brake_accel(0.35) == pytest.approx(-0.35 / 0.035)  # not 0.35 / 5 ms, clipped at 30
    run = c._run
    run.arm.delay_steps, run.arm.fitted = 20, True  # a toss's fit: 20 ms
    assert c.arm_delay == pytest.approx(0.02)
    told_nothing = RegraspController(dataclasses.replace(P_REAL, arm_delay=0.0), PRESETS["regrasp"])
    told_nothing.start(0.05)
    told_nothing.step(meas(0.0, y=0.2))
    assert told_nothing.brake_accel(0.35) == pytest.approx(-p.brake_accel)  # 0.35 / 5 ms > 30


@pytest.mark.parametrize("y0, yd", [(0.05, 0.2), (0.1, 0.25), (0.03, 0.12)])
def test_jaws_that_open_late_are_told_before_the_brake_acts(y0, yd):
    """gripper.jaw_delay ahead of the brake (by the fitted arm delay): the open command goes out
    about when the gripper's speed peaks, not a jaw delay after it (the jaws then held the bar on
    into the brake: 30 m/s^2 for 16 ms, about 0.5 m/s of a 1.5-2 m/s toss)."""
    cfg = dataclasses.replace(
        REAL,
        realism=REAL.realism.only("arm", "jaw_quantization", "jaw_friction", "jaw_lag", "jaw_bus"),
    )
    r = run_regrasp(cfg, y0, yd, controller="regrasp", seed=0, record=True)
    assert r.success, r.reason
    t, phase = np.array(r.t), np.array(r.phase)
    f_n, v = np.array(r.f_n), np.array(r.y_w_dot)
    flight = int(np.nonzero(phase == int(Phase.RELEASE_BRAKE))[0][0])
    opened = flight + int(np.nonzero(f_n[flight:] <= 1.01 * cfg.clqr.f_min / cfg.friction.nu)[0][0])
    peak = int(np.argmax(v[: flight + 200]))
    assert t[opened] <= t[peak] + 0.25 * cfg.gripper.jaw_delay


def test_the_acceleration_ahead_is_a_command_already_sent_within_the_arms_delay():
    obs = ArmObserver(0.001)
    obs.reset(0.0)
    for k in range(40):
        obs.command(float(k))  # command k sent k periods after the start
    obs.delay_steps, obs.gain = 10, 0.9
    assert obs.accel_ahead(-30.0, 0.0) == pytest.approx(obs.accel_now(-30.0))
    assert obs.accel_ahead(-30.0, 0.004) == pytest.approx(0.9 * 34.0)  # sent 6 periods ago
    assert obs.accel_ahead(-30.0, 0.02) == pytest.approx(0.9 * -30.0)  # beyond the delay: now's
