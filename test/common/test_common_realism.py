"""Arm profiles and the part models of regrasp_common (ROS-free): each imperfection does what it
says, and is off when its switch is off."""

from __future__ import annotations

import math
import os
import random

import pytest

from regrasp_common.arm_profiles import PROFILES, ArmProfile, ArmResponse, profile
from regrasp_common.config import ConfigError, load_config, with_overrides
from regrasp_common.imperfections import (
    BarSurface,
    CameraFrames,
    CameraSpec,
    JawResponse,
    JawSpec,
    camera_spec,
    draw_world,
    jaw_spec,
)
from regrasp_common.sections.realism import SWITCHES, Realism

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CFG = os.path.join(CONFIG_DIR, "manipulator_h_real.yaml")


def _run_arm(arm: ArmResponse, a_cmd, t_end: float, dt: float = 0.001):
    t, v, out = 0.0, 0.0, []
    while t < t_end - 1e-12:
        a = arm.step(t, a_cmd(t), v, dt)
        v += a * dt
        out.append((t, a, v))
        t += dt
    return out


def test_profiles_named_and_checked():
    assert {"ideal", "franka", "manipulator_h"} <= set(PROFILES)
    f = profile("franka")
    assert (f.max_accel, f.max_jerk, f.max_speed, f.command_rate) == (13.0, 6500.0, 1.7, 1000.0)
    assert profile("ideal").ideal and not f.ideal
    with pytest.raises(ValueError, match="'kuka'"):
        profile("kuka")
    with pytest.raises(ValueError, match="delay"):
        ArmProfile(name="bad", description="", delay=-1.0)


def test_ideal_arm_realises_the_command_at_once():
    arm = ArmResponse(profile("ideal"), extra_accel_limit=150.0)
    assert arm.step(0.0, 12.5, 0.0, 0.001) == 12.5
    assert arm.step(0.001, 500.0, 0.0, 0.001) == 150.0


def test_delay_lag_and_gain():
    p = ArmProfile(name="t", description="", delay=0.01, lag=0.02)
    arm = ArmResponse(p, gain=0.9)
    out = _run_arm(arm, lambda t: 10.0, 0.2)
    a = {round(t, 3): a for t, a, _ in out}
    assert a[0.009] == 0.0 and a[0.011] > 0.0  # nothing before the delay
    # first-order lag: 63 % of the scaled command one time constant after the delay
    assert a[0.03] == pytest.approx(9.0 * (1.0 - math.exp(-1.0)), rel=0.05)
    assert a[0.199] == pytest.approx(9.0, rel=0.01)  # the gain error stays


def test_limits_of_speed_acceleration_and_jerk():
    f = profile("franka")
    arm = ArmResponse(f)
    out = _run_arm(arm, lambda t: 100.0, 0.5)
    accels = [a for _, a, _ in out]
    assert max(accels) <= f.max_accel + 1e-9
    jerks = [abs(b - a) / 0.001 for a, b in zip(accels[:-1], accels[1:], strict=True)]
    assert max(jerks) <= 1.1 * f.max_jerk  # (the last step into the speed cap: whole steps)
    assert sorted(jerks)[-3] <= f.max_jerk + 1e-6
    assert max(v for *_, v in out) <= f.max_speed + 1e-9
    assert out[-1][2] == pytest.approx(f.max_speed)


def test_command_rate_holds_the_command():
    p = ArmProfile(name="t", description="", command_rate=125.0)
    arm = ArmResponse(p)
    out = _run_arm(arm, lambda t: t * 1000.0, 0.02)  # a ramp, sampled every 8 ms
    a = [round(x, 6) for _, x, _ in out]
    assert a[0:8] == [0.0] * 8 and a[8:16] == [8.0] * 8


def test_camera_latency_rate_and_order():
    cam = CameraFrames(CameraSpec(rate=60.0, latency=0.03), random.Random(0))
    got = []
    for k in range(1000):
        t = k * 0.001
        cam.observe(t, t)  # y = t: the measured y tells when the frame was taken
        got += [(t, s, y) for s, y in cam.delivered(t)]
    assert len(got) == pytest.approx(60 * 0.97, abs=2)
    for t, stamp, y in got:
        assert t - stamp == pytest.approx(0.03, abs=1.01e-3)
        assert y == pytest.approx(stamp, abs=1.01e-3)
    stamps = [s for _, s, _ in got]
    assert stamps == sorted(stamps)


def test_camera_blur_drops_false_detections_and_tracker_time():
    spec = CameraSpec(
        rate=100.0,
        exposure=0.008,
        drop_rate=0.2,
        false_rate=0.1,
        false_spread=0.05,
        tracker_time=0.004,
        jitter=0.003,
    )
    cam = CameraFrames(spec, random.Random(1))
    got = []
    for k in range(20000):
        t = k * 0.001
        cam.observe(t, t)
        got += [(t, s, y) for s, y in cam.delivered(t)]
    n_taken = 20000 // 10
    assert cam.dropped == pytest.approx(0.2 * n_taken, rel=0.15)
    assert cam.false == pytest.approx(0.1 * n_taken, rel=0.2)
    errors = [y - s for _, s, y in got]
    # blur: y is the mean over the exposure, half an exposure after the stamp
    good = sorted(e for e in errors if abs(e - 0.004) < 1e-3)
    assert len(good) > 0.8 * len(got)
    assert max(abs(e - 0.004) for e in errors) > 0.01  # some false detections came through
    delays = [t - s for t, s, _ in got]
    assert min(delays) >= 0.008 + 0.002 - 1e-9  # exposure, then at least half the tracker time
    deliveries = [t for t, _, _ in got]
    assert deliveries == sorted(deliveries)


def test_jaws_quantize_and_lag_and_bus():
    spec = JawSpec(force_step=0.108, lag=0.003, bus_rate=250.0, bus_latency=0.004)
    jaws = JawResponse(spec, f0=0.0)
    out = [jaws.step(k * 0.001, 1.0, 0.001) for k in range(100)]
    assert out[3] == 0.0  # the write is on the bus
    assert out[-1] == pytest.approx(2 * round(0.5 / 0.108) * 0.108, rel=1e-6)  # steps per jaw
    assert out[6] < out[-1]  # the lag


def test_jaw_friction_hysteresis_and_deadband():
    jaws = JawResponse(JawSpec(deadband=0.1, hysteresis=0.05), f0=2.0)
    up = jaws.step(0.0, 2.0, 0.001)
    assert up == pytest.approx(2.0)
    # a command 0.08 N lower (0.04 per jaw) stays inside the play: the force does not follow
    assert jaws.step(0.001, 1.92, 0.001) == pytest.approx(2.0)
    assert jaws.step(0.002, 1.0, 0.001) == pytest.approx(1.1)  # follows, one play behind
    assert jaws.step(0.003, 0.15, 0.001) == 0.0  # below the deadband per jaw


def test_bar_surface():
    s = BarSurface(variation=0.1, wavelength=0.08, phase=0.0, tilt=math.radians(3.0))
    assert s.friction_factor(0.02) == pytest.approx(1.1)
    assert s.friction_factor(0.06) == pytest.approx(0.9)
    assert s.axis_cos == pytest.approx(math.cos(math.radians(3.0)))
    assert BarSurface().friction_factor(0.1) == 1.0


def test_the_real_file_turns_everything_on_and_each_switch_alone():
    cfg = load_config(CFG)
    r = cfg.realism
    assert set(r.enabled()) == set(SWITCHES)
    assert r.arm_profile == "manipulator_h"
    assert cfg.bar.length == 0.35 and cfg.bar.mass == 0.058
    assert (cfg.friction.nu, cfg.friction.mu) == (0.39, 0.404)
    assert cfg.camera.rate == 60.0 and cfg.camera.latency == 0.03
    one = r.only("jaw_bus")
    assert one.enabled() == ("jaw_bus",)
    assert jaw_spec(one).bus_rate == 250.0 and jaw_spec(one).force_step == 0.0
    cam = camera_spec(r.only(), 60.0, 0.03, 0.0005)
    assert (cam.latency, cam.noise, cam.exposure) == (0.0, 0.0, 0.0)
    with pytest.raises(ConfigError, match="'camera'"):
        r.only("camera")


def test_world_draws_are_independent_of_other_switches():
    r = load_config(CFG).realism
    a = draw_world(r.only("bar_tilt"), random.Random("x"))
    b = draw_world(r, random.Random("x"))
    assert a.tilt_deg == b.tilt_deg and 0.0 <= a.tilt_deg <= r.bar_tilt_max
    assert a.arm_gain == 1.0 and b.arm_gain != 1.0
    assert abs(b.arm_gain - 1.0) <= profile("manipulator_h").gain_error


def test_config_refuses_a_controller_faster_than_the_arm():
    cfg = load_config(CFG)
    with pytest.raises(ConfigError, match="gripper.max_accel"):
        with_overrides(cfg, {"gripper.max_accel": 100.0})
    with pytest.raises(ConfigError, match="realism.arm_profile"):
        with_overrides(cfg, {"realism.arm_profile": "kuka"})
    assert Realism().enabled() == ("camera_latency", "camera_noise")
