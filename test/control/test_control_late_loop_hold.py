"""The hold on a late loop (a host that cannot keep up): the brake of IDLE, DONE and ABORT stays
stable when the gripper's speed arrives late and its commands act late, and the abort's clamp covers
the accelerations the arm may still be realising."""

from __future__ import annotations

import collections
import dataclasses
import os

import pytest
from regrasp_testing.measurements import meas

from regrasp_common.config import load_config
from regrasp_control.core.friction import G
from regrasp_control.core.state_machine import (
    ControllerParams,
    Phase,
    RegraspController,
)

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")
P = ControllerParams.from_config(load_config(os.path.join(CONFIG_DIR, "sim_paper.yaml")))
DT = P.control_period


def _late_idle_loop(delay_in: float, delay_out: float, tell_age: bool, seconds: float = 1.0):
    """The IDLE hold against a gripper whose speed reaches the controller delay_in late and whose
    acceleration acts delay_out after it was commanded; the gripper starts drifting at 1 cm/s.
    Returns the speeds (m/s) and the accelerations commanded (m/s^2)."""
    c = RegraspController(P, "regrasp")
    n_in, n_out = round(delay_in / DT), round(delay_out / DT)
    speeds = collections.deque([0.01] * (n_in + 1), maxlen=n_in + 1)
    sent = collections.deque([0.0] * (n_out + 1), maxlen=n_out + 1)
    v, vs, accels = 0.01, [], []
    for k in range(round(seconds / DT)):
        m = meas(k * DT, v_w=speeds[0])
        if tell_age:
            m = dataclasses.replace(m, age=delay_in)
        cmd = c.step(m)
        assert c.phase == Phase.IDLE
        sent.append(cmd.accel)
        v += sent[0] * DT
        speeds.append(v)
        vs.append(v)
        accels.append(cmd.accel)
    return vs, accels


def test_idle_brake_stays_calm_on_a_late_loop():
    # 50 ms each way: the loop of a host that cannot keep up
    vs, accels = _late_idle_loop(0.05, 0.05, tell_age=True)
    assert max(abs(a) for a in accels) < 0.1 * P.brake_accel
    assert abs(vs[-1]) < 0.01  # brought towards rest, not driven away
    assert max(abs(v) for v in vs) <= 0.0101


def test_without_the_age_the_idle_brake_limit_cycles():
    # The same loop with the measurements' age withheld: the brake of five periods oscillates at
    # the braking limit (what shook the bar out of the jaws in a loaded real-time run).
    _, accels = _late_idle_loop(0.05, 0.05, tell_age=False)
    assert max(abs(a) for a in accels[-300:]) == pytest.approx(P.brake_accel)


def test_the_abort_clamp_covers_the_toss_the_arm_may_still_realise():
    c = RegraspController(P, "regrasp")
    c.start(0.2)
    t, cmd = 0.0, None
    for k in range(20):  # the impulse of the toss, on a loop 30 ms late
        t = k * DT
        cmd = c.step(dataclasses.replace(meas(t, v_w=0.0), age=0.03))
    assert c.phase == Phase.IMPULSE and cmd.accel == pytest.approx(P.delta)
    c.abort("gripper state 0.06 s old on arrival")
    hold = c.step(dataclasses.replace(meas(t + DT, v_w=0.0), age=0.03))
    assert c.phase == Phase.ABORT
    # the arm may realise the impulse for another round trip: the clamp holds the bar through it
    assert P.mu * hold.normal_force >= P.mass * (G + P.delta)
    # while a loop that is not late gets the plain hold once the toss is a round trip old
    c2 = RegraspController(P, "regrasp")
    quiet = [c2.step(meas(k * DT)) for k in range(100)][-1]
    assert quiet.normal_force < hold.normal_force
