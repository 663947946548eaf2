"""Fast mode (controller.mode: fast) on the 1-D plant: the plan, lambda, and whole regrasps."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from regrasp_bringup.model_runner import SensorModel, run_regrasp
from regrasp_common.config import ConfigError, load_config, with_overrides
from regrasp_common.variants import PRESETS, replace_options
from regrasp_control.core.controller_params import ControllerParams, fast_settings
from regrasp_control.core.fast_plan import catch_offset, flight_friction_accel, plan_toss
from regrasp_control.core.friction import G
from regrasp_control.core.state_machine import RegraspController

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "config" / "sim_paper.yaml"
EXP = ROOT / "config" / "manipulator_h.yaml"


def fast_cfg(path=SIM, **extra):
    return with_overrides(load_config(path), {"controller.mode": "fast", **extra})


def test_toss_plan_brings_bar_and_gripper_to_rest_together():
    """Integrate the nominal profile: the bar rises relative to the jaws by y_c - y_o and the
    gripper is at rest exactly when the bar's relative speed is zero."""
    cfg = fast_cfg()
    s = fast_settings(cfg)
    phi = flight_friction_accel(s.flight_force, cfg.bar.mass, cfg.friction.nu)
    plan = plan_toss(s, 0.05, 0.21, phi)
    A = s.accel_limit
    # push: clamped at +A to u; rise: gripper -A, bar at -g - phi; brake: gripper a2 - g - phi
    v_w = A * plan.t_push
    assert v_w == pytest.approx(plan.release_speed)
    v_w -= A * plan.t_rise
    ydot = (A - G - phi) * plan.t_rise
    rise1 = 0.5 * (A - G - phi) * plan.t_rise**2
    a_brake = plan.decel - G - phi
    v_w += a_brake * plan.t_brake
    ydot_end = ydot - plan.decel * plan.t_brake
    rise2 = ydot * plan.t_brake - 0.5 * plan.decel * plan.t_brake**2
    assert ydot_end == pytest.approx(0.0, abs=1e-9)
    assert v_w == pytest.approx(0.0, abs=1e-9)
    assert rise1 + rise2 == pytest.approx(0.16)
    # the plan at the full authority is the time limit's profile (guidance margin 1 -> T*)
    lim = ControllerParams.from_config(cfg).time_limit(0.05, 0.21)
    assert plan.duration > lim.seconds
    assert plan.duration < lim.seconds / s.guidance_margin


def test_lambda_follows_the_predicted_spread():
    cfg = fast_cfg()
    s = fast_settings(cfg)
    phi = flight_friction_accel(s.flight_force, cfg.bar.mass, cfg.friction.nu)
    plan = plan_toss(s, 0.05, 0.2, phi)

    def lam(noise=0.0005, latency=0.0, settings=s):
        return catch_offset(settings, plan, phi, noise, 0.005, latency, 0.001).offset

    base = lam()
    assert base >= s.min_offset
    assert lam(noise=0.002) > base  # a noisier camera: a wider spread
    assert lam(latency=0.03) > base  # a later camera
    wider = type(s)(**{**s.__dict__, "mass_uncertainty": 0.6})
    assert lam(settings=wider) > base  # looser mass bounds
    exact = type(s)(**{**s.__dict__, "mass_uncertainty": 0.0, "friction_uncertainty": 0.0})
    assert lam(noise=1e-6, settings=exact) == pytest.approx(s.min_offset)


@pytest.mark.parametrize(
    "path, y0, yd",
    [(SIM, 0.05, 0.2), (SIM, 0.3, 0.12), (EXP, 0.09, 0.11), (SIM, 0.02, 0.36)],
    ids=["paper", "down", "experiment", "near-end"],
)
def test_fast_regrasp_on_the_model_plant(path, y0, yd):
    r = run_regrasp(fast_cfg(path), y0, yd, record=False, duration=2.0)
    assert r.success, r.reason
    assert abs(r.error) <= 0.002 and not r.dropped and r.at_rest
    s = r.summary()
    assert s["time_limit_s"] > 0.0
    # the ideal plant: well inside the factor 3 of the time limit
    assert s["time_ratio"] == pytest.approx(r.regrasp_time / r.time_limit)
    assert 1.0 < s["time_ratio"] <= 2.5, s["time_ratio"]


def test_paper_mode_is_the_default_and_keeps_its_timing():
    r = run_regrasp(load_config(SIM), record=False, duration=4.0)
    assert r.success
    assert r.summary()["time_ratio"] > 10.0  # the paper's phases: an order of magnitude slower


@pytest.mark.parametrize("gain", [0.9, 1.1])
def test_feedback_corrects_the_arm_gain_open_loop_does_not(gain):
    """The arm realises gain * a: the fast toss releases on the measured speed and guides on the
    filtered state, so it still lands; the same plan on the nominal times falls short with a weak
    arm (caught below the goal: the semi-active joint cannot raise it) and lands long, then slides
    back, with a strong one."""
    cfg = fast_cfg()
    sensor = SensorModel(rate=200.0, latency=0.01, noise=0.0005, window=3)
    fb = run_regrasp(
        cfg, 0.05, 0.2, plant_overrides={"accel_gain": gain}, sensor=sensor, record=False
    )
    assert fb.success and abs(fb.error) <= 0.002, fb.reason
    ol = run_regrasp(
        cfg,
        0.05,
        0.2,
        controller="open_loop",
        plant_overrides={"accel_gain": gain},
        sensor=sensor,
        record=False,
    )
    assert not ol.dropped
    if gain < 1.0:
        assert not ol.success, "open loop should fall short with a weak arm"
        assert "below the goal" in ol.reason, ol.reason


@pytest.mark.parametrize("mass, nu", [(1.3, 0.8), (0.7, 1.2), (1.3, 1.2), (0.7, 0.8)])
def test_fast_slide_never_stops_below_the_goal_at_the_mismatch_corners(mass, nu):
    cfg = fast_cfg()
    r = run_regrasp(
        cfg,
        0.3,
        0.12,
        plant_overrides={"mass": 0.156 * mass, "nu": 0.8 * nu, "mu": 0.85 * max(nu, 1.0)},
        sensor=SensorModel(rate=200.0, latency=0.01, noise=0.0005, window=3),
        record=False,
    )
    assert r.success and abs(r.error) <= 0.002, r.reason


def test_fast_mode_refuses_the_paper_variant_and_bad_modes():
    with pytest.raises(ConfigError, match="controller.mode"):
        with_overrides(load_config(SIM), {"controller.mode": "quick"})
    with pytest.raises(ConfigError, match="fast runs the regrasp or open_loop"):
        with_overrides(load_config(SIM), {"controller.mode": "fast", "controller.variant": "paper"})
    params = ControllerParams.from_config(fast_cfg())
    with pytest.raises(ValueError, match="fast runs the regrasp or open_loop"):
        RegraspController(params, "paper")

    unfiltered = replace_options(PRESETS["regrasp"], filter_state=False)
    with pytest.raises(ValueError, match="needs the state filter"):
        RegraspController(params, unfiltered)
    with pytest.raises(ConfigError, match="fast.accel_limit"):
        fast_cfg(**{"fast.accel_limit": 500.0})


def test_time_limit_uses_the_fast_accel_limit():
    p = ControllerParams.from_config(fast_cfg(**{"fast.accel_limit": 50.0}))
    lim = p.time_limit(0.05, 0.2)
    assert lim.accel_limit == 50.0
    assert lim.seconds == pytest.approx(math.sqrt(4 * 0.15 * (50 + G) / (50 * (50 - G))))


def test_a_clamped_bar_is_watched_until_its_estimate_is_clear_of_the_bounds():
    """fast_phases.confirmed: after settle_frames, the result waits while y's estimate lies within
    confirm_sigmas standard deviations of a bound that decides it, and decides at once when it is
    clear of every bound, or after max_settle_frames whatever the estimate."""
    import dataclasses
    from types import SimpleNamespace

    from regrasp_control.core.fast_run import confirmed

    s = dataclasses.replace(
        fast_settings(fast_cfg()), settle_frames=2, confirm_sigmas=2.0, max_settle_frames=20
    )
    run = SimpleNamespace(fast=SimpleNamespace(settings=s), filter=SimpleNamespace(y_sigma=2e-4))
    bounds = (-0.002, 0.001)  # below the goal / the final approach
    assert not confirmed(run, 0.0, bounds, frames=1)  # fewer than settle_frames
    assert confirmed(run, 0.0, bounds, frames=2)  # 1 mm from both bounds, sigma 0.2 mm
    assert not confirmed(run, 0.0007, bounds, frames=2)  # 0.3 mm from the approach's bound
    assert not confirmed(run, -0.0018, bounds, frames=5)  # 0.2 mm above "below the goal"
    assert confirmed(run, -0.0018, bounds, frames=20)  # watched long enough: decide anyway
    run.filter.y_sigma = 5e-5  # more frames, a sharper estimate: now clear
    assert confirmed(run, 0.0007, bounds, frames=3)
    off = dataclasses.replace(s, confirm_sigmas=0.0)  # the rule off: settle_frames alone
    run.fast.settings = off
    assert confirmed(run, 0.0007, bounds, frames=2)


def test_the_fast_mode_leads_by_the_arms_nominal_delay_unless_told_its_own():
    # One fact: the arm's nominal delay (gripper.arm_delay) is what the fast mode's switches lead
    # by; fast.arm_lag only overrides it. Told nothing, a fast toss on a late arm released late.
    late = fast_cfg(**{"gripper.arm_delay": 0.035})
    assert fast_settings(late).arm_lag == pytest.approx(0.035)
    own = fast_cfg(**{"gripper.arm_delay": 0.035, "fast.arm_lag": 0.005})
    assert fast_settings(own).arm_lag == pytest.approx(0.005)
    assert fast_settings(fast_cfg()).arm_lag == 0.0  # the paper's arm answers at once


def test_the_open_loop_tosss_nominal_model_is_the_nominal_plant():
    """NominalToss (the open-loop toss's prediction from its own commands) against the 1-D plant
    driven through the fast_lab arm at its nominal gain, command for command: push clamped at +A,
    release, rise at -A, the guidance's deceleration. It must agree, or the open-loop baseline
    would miss its own catch point with a perfect arm."""
    from regrasp_bringup.model_runner import plant_params
    from regrasp_common.arm_profiles import ArmResponse, profile
    from regrasp_control.core.fast_plan import NominalToss
    from regrasp_sim.hybrid_plant import HybridPlant

    cfg = fast_cfg(**{"fast.arm_lag": profile("fast_lab").lag})
    s = fast_settings(cfg)
    p = ControllerParams.from_config(cfg)
    phi = flight_friction_accel(s.flight_force, p.mass, p.nu)
    arm = ArmResponse(profile("fast_lab"), gain=1.0, extra_accel_limit=s.accel_limit)
    plant = HybridPlant(plant_params(cfg), y0=0.05)
    model = NominalToss(s, phi, p.control_period, y=0.05)
    dt, n_sub = p.control_period, 10
    A = s.accel_limit
    schedule = [(A, False)] * 9 + [(-A, False)] * 6 + [(-A, True)] * 30 + [(60.0, True)] * 25
    worst = 0.0
    for k, (a_cmd, jaws_open) in enumerate(schedule):
        f_n = s.flight_force if jaws_open else p.max_normal_force
        a = arm.step(k * dt, a_cmd, plant.s.v_w, dt)
        for _ in range(n_sub):
            plant.step(a, f_n, dt / n_sub)
        model.step(a_cmd, jaws_open)
        assert model.accel == pytest.approx(a, abs=1e-9)
        assert model.gripper_velocity == pytest.approx(plant.s.v_w, abs=1e-9)
        assert model.y_dot == pytest.approx(plant.s.y_dot, abs=1e-4), k  # the plant's Karnopp band
        worst = max(worst, abs(model.y - plant.s.y))
    assert plant.s.y - 0.05 > 0.05  # the bar rose in the jaws ...
    assert worst < 5e-6  # ... and the model followed it within micrometres


@pytest.mark.parametrize("y0, yd", [(0.05, 0.2), (0.1, 0.3), (0.15, 0.18)])
def test_the_open_loop_toss_lands_on_its_catch_point_with_the_nominal_arm(y0, yd):
    """With the arm as nominal (fast_lab at gain 1: the 5 ms lag the controller is told) the
    open-loop toss hits y_c as the feedback does: the baseline has no bias of its own that would
    pass for a larger lambda (the timed phases it ran before, rounded up to whole periods,
    overshot)."""
    import dataclasses
    import re

    import regrasp_bringup.model_runner as runner

    cfg = fast_cfg(
        **{
            "realism.arm": True,
            "realism.arm_profile": "fast_lab",
            "gripper.max_accel": 100.0,
            "fast.arm_lag": 0.005,
        }
    )
    draw = runner.draw_world

    def nominal_world(realism, rng):
        return dataclasses.replace(draw(realism, rng), arm_gain=1.0)

    runner.draw_world = nominal_world
    try:
        r = run_regrasp(cfg, y0, yd, controller="open_loop", sensor=SensorModel(rate=1000.0))
    finally:
        runner.draw_world = draw
    assert r.world.arm_gain == 1.0
    reasons = " ".join(t["reason"] for t in r.transitions)
    y_c = float(re.search(r"y_c = ([\d.]+) m \(lambda", reasons).group(1))
    y_caught = float(re.search(r"at y = ([\d.]+) m: clamp", reasons).group(1))
    assert abs(y_caught - y_c) <= 1e-3, reasons
    assert r.success and abs(r.error) <= 0.002, r.reason


@pytest.mark.parametrize("y0, yd", [(0.05, 0.2), (0.3, 0.12)], ids=["toss", "down"])
def test_the_fast_commands_keep_to_the_arms_nominal_jerk_and_speed(y0, yd):
    """gripper.max_jerk and max_speed (an arm refuses or faults on more): every commanded
    acceleration of the fast regrasp ramps at most J per second from the last, and the gripper's
    speed stays within the limit (the ideal arm here realises each command as it is)."""
    J, V = 5000.0, 2.5
    cfg = fast_cfg(**{"gripper.max_jerk": J, "gripper.max_speed": V})
    r = run_regrasp(
        cfg, y0, yd, sensor=SensorModel(rate=200.0, latency=0.01, noise=0.0005, window=3)
    )
    assert r.success and abs(r.error) <= 0.002, r.reason
    dt = ControllerParams.from_config(cfg).control_period
    steps = [
        abs(r.a[i + 1] - r.a[i]) / dt for i in range(len(r.t) - 1) if r.t[i + 1] <= r.regrasp_time
    ]
    # the speed cut after the jerk ramp, in whole periods, may overstep J by a few per cent
    assert max(steps) <= 1.05 * J, max(steps)
    speed = max(abs(v) for t, v in zip(r.t, r.y_w_dot, strict=True) if t <= r.regrasp_time)
    assert speed <= V + 1e-6, speed


def test_a_toss_that_does_not_rise_is_caught_not_let_slide_out_of_the_jaws():
    """An arm far weaker than nominal (gain 0.09: it cannot decelerate the jaws faster than g) and
    the open-loop toss, which does not see it: the released bar slides down in the open jaws. It
    is caught as soon as it falls, not left to slide out at the top."""
    r = run_regrasp(
        fast_cfg(),
        0.05,
        0.2,
        controller="open_loop",
        plant_overrides={"accel_gain": 0.09},
        sensor=SensorModel(rate=200.0, latency=0.01, noise=0.0005, window=3),
        record=False,
    )
    assert not r.dropped, r.reason
    assert not r.success and "below the goal" in r.reason, r.reason


def test_the_fast_settings_name_a_missing_section():
    cfg = fast_cfg()
    for section in ("gripper", "clqr"):
        bare = dataclasses.replace(cfg, **{section: None})
        with pytest.raises(ValueError, match=f"config section '{section}'"):
            fast_settings(bare)
