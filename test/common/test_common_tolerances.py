"""A controller told the wrong numbers (#30): the plants draw the arm's delay, lag and
acceleration limit and the jaws' delay and torque constant around the nominal figures
(realism.tolerances), and a sweep draws the camera's latency and rate around camera.latency and
camera.rate; the controller is told the nominal ones."""

import dataclasses
import os
import random

import pytest

from regrasp_bringup.sweep.draws import draw_runs, parse_mismatch
from regrasp_common.arm_profiles import profile
from regrasp_common.config import ConfigError, load_config
from regrasp_common.imperfections import (
    TOLERANCE_FIELDS,
    JawResponse,
    JawSpec,
    arm_profile_of,
    draw_world,
    jaw_spec,
)

REAL = os.path.join(os.path.dirname(__file__), "..", "..", "config", "manipulator_h_real.yaml")
CFG = load_config(REAL)


def _worlds(realism, n=200):
    return [draw_world(realism, random.Random(f"world-{s}")) for s in range(n)]


def test_tolerances_draw_within_their_fractions_and_leave_the_other_draws_as_they_were():
    r = CFG.realism
    assert r.tolerances
    on, off = _worlds(r), _worlds(dataclasses.replace(r, tolerances=False))
    for a, b in zip(on, off, strict=True):
        assert (a.arm_gain, a.tilt_deg, a.friction_phase) == (
            b.arm_gain,
            b.tilt_deg,
            b.friction_phase,
        )
        assert all(getattr(b, f) == 1.0 for f in TOLERANCE_FIELDS)
    for f in TOLERANCE_FIELDS:
        tol = getattr(r, f"{f}_tolerance")
        values = [getattr(w, f) for w in on]
        assert all(1.0 - tol <= v <= 1.0 + tol for v in values), f
        assert max(values) - min(values) > tol  # drawn, not fixed


def test_a_parts_tolerances_act_only_where_the_part_is_real():
    r = dataclasses.replace(CFG.realism.only("tolerances"), tolerances=True)
    assert all(getattr(w, f) == 1.0 for w in _worlds(r, 20) for f in TOLERANCE_FIELDS)
    arm_only = dataclasses.replace(r, arm=True)
    w = _worlds(arm_only, 20)
    assert any(x.arm_delay != 1.0 for x in w) and all(x.jaw_torque == 1.0 for x in w)


def test_the_arm_and_the_jaws_take_the_runs_factors():
    r = CFG.realism
    w = next(x for x in _worlds(r) if x.arm_delay > 1.1 and x.jaw_torque < 0.95)
    nominal = profile(r.arm_profile)
    p = arm_profile_of(r, w)
    assert p.delay == pytest.approx(nominal.delay * w.arm_delay)
    assert p.lag == pytest.approx(nominal.lag * w.arm_lag)
    spec = jaw_spec(r, w)
    assert spec.lag == pytest.approx(r.jaw_lag_time * w.jaw_delay)
    assert spec.bus_latency == pytest.approx(r.jaw_bus_latency * w.jaw_delay)
    assert spec.force_gain == w.jaw_torque and not spec.ideal


def test_a_weaker_torque_constant_realises_less_force():
    jaws = JawResponse(JawSpec(force_gain=0.9))
    for k in range(100):
        f = jaws.step(k * 1e-3, 4.0, 1e-3)
    assert f == pytest.approx(3.6)
    assert JawSpec(force_gain=1.0).ideal and not JawSpec(force_gain=0.9).ideal


def test_a_sweep_draws_the_cameras_latency_and_rate_around_what_the_controller_is_told():
    told = parse_mismatch("mass=0.3,mu=0.2,nu=0.2,latency=0.33,camera_rate=0.02")
    bar_only = parse_mismatch("mass=0.3,mu=0.2,nu=0.2")
    a = draw_runs(CFG, 100, 12, told, 0.0005, CFG.camera.rate, CFG.camera.latency)
    b = draw_runs(CFG, 100, 12, bar_only, 0.0005, CFG.camera.rate, CFG.camera.latency)
    for x, y in zip(a, b, strict=True):  # the bar's draws are the same with or without
        assert (x.y0, x.y_goal, x.mass, x.mu, x.nu, x.seed) == (
            y.y0,
            y.y_goal,
            y.mass,
            y.mu,
            y.nu,
            y.seed,
        )
        assert (y.latency, y.camera_rate) == (CFG.camera.latency, CFG.camera.rate)
        assert abs(x.latency / CFG.camera.latency - 1.0) <= 0.33
        assert abs(x.camera_rate / CFG.camera.rate - 1.0) <= 0.02
    assert len({x.latency for x in a}) == 100
    with pytest.raises(ConfigError, match="latency=1.5"):
        parse_mismatch("latency=1.5")
