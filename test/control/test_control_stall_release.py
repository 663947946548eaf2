"""The toss releases when the arm cannot speed the gripper up any more (its joint limits bind near
the end of its reach) with E already close to E'_d, instead of riding the arm to the end of it."""

import dataclasses
import os

import pytest

from regrasp_common.config import load_config
from regrasp_control.core import tossing
from regrasp_control.core.state_machine import (
    ControllerParams,
    Measurement,
    Phase,
    RegraspController,
)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CFG = load_config(os.path.join(REPO, "config", "sim_paper.yaml"))
P = ControllerParams.from_config(CFG)
DT = P.control_period
# One toss only (recovery.max_tosses = 1): a stall far off E'_d has no re-toss to go on with.
P1 = dataclasses.replace(P, max_tosses=1)


def pump_with_a_limited_arm(
    variant: str, v_cap_fraction: float, steps: int = 3000, sag: float = 1e-4, params=P1
):
    """The arm follows the commanded acceleration, but its speed saturates at a fraction of the
    release velocity and then sags by `sag` per period (the arm at its limits)."""
    c = RegraspController(params, variant)
    c.start(0.2)
    v, y_w, t = 0.0, 0.0, 0.0
    cmd = c.step(Measurement(t, y_w, v, 0.05, 0.0, t))  # the impulse (18)
    v_cap, capped = None, False
    for _ in range(steps):
        if c.phase != Phase.ENERGY_PUMPING and c.phase != Phase.IMPULSE:
            return c
        if v_cap is None:
            m, e_goal = P.mass, c._run.toss.law.goal_energy
            v_release = (2.0 * (e_goal - c._run.toss.law.start_energy) / m) ** 0.5
            v_cap = v_cap_fraction * v_release
        capped = capped or v + cmd.accel * DT >= v_cap
        v = v - sag if capped else v + cmd.accel * DT
        y_w += v * DT
        t += DT
        cmd = c.step(Measurement(t, y_w, v, 0.05, 0.0, t))
    return c


def test_regrasp_releases_when_the_rise_stalls_within_the_band():
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.995)  # 1 % energy short of E'_d
    assert c.phase == Phase.RELEASE_BRAKE, c.phase
    assert "stalled" in c.reason


def test_a_stall_far_from_the_goal_energy_aborts_into_a_hold():
    """19 % short of E'_d: the arm cannot give the toss its energy. Releasing would drop the bar far
    below the goal; riding on would take the arm to the end of its reach: abort and hold."""
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.9)  # 19 % short: outside the band
    assert c.phase == Phase.ABORT, c.phase
    assert "cannot give the toss its energy" in c.reason
    cmd = c.safe_hold_command()
    assert cmd.normal_force >= P.hold_safety_factor * P.mass * 9.81 / P.mu - 1e-9


def test_with_tosses_left_a_stall_far_off_cuts_the_toss_short_and_plans_below_that_speed():
    """recovery.max_tosses > 1: the stalled toss is released (cut short), and the arm's speed at
    the stall caps the next tosses' plan."""
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.9, params=P)
    assert c.phase == Phase.RELEASE_BRAKE, (c.phase, c.reason)
    assert "cut short" in c.reason and "re-toss" in c.reason
    assert c.tosses[0]["cut_short"]
    cap = c._run.recovery.speed_cap
    assert 0.0 < cap < float("inf")
    assert tossing.toss_limits(c, c._run).max_speed == cap


@pytest.mark.parametrize("fraction, phase", [(0.995, Phase.RELEASE_BRAKE), (0.9, Phase.ABORT)])
def test_a_flat_rise_is_a_stall_too(fraction, phase):
    """An arm at its velocity limit holds the speed flat instead of letting it sag."""
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=fraction, sag=0.0)
    assert c.phase == phase, (c.phase, c.reason)


def test_the_paper_variant_keeps_pumping_as_written():
    c = pump_with_a_limited_arm("paper", v_cap_fraction=0.995)
    assert c.phase in (Phase.ENERGY_PUMPING, Phase.ABORT), c.phase


def test_tracking_lost_with_the_bar_in_flight_clamps_with_the_catch_force():
    """A fault that ends the toss mid-flight: the bar may slide fast, so the safe hold clamps at
    least as hard as the catch, not only with the static holding force."""
    c = pump_with_a_limited_arm("regrasp", v_cap_fraction=0.995)
    assert c.phase == Phase.RELEASE_BRAKE
    t0 = c.shell.last_t
    t = t0
    while t < t0 + 2 * P.tracking_timeout:
        t += DT
        cmd = c.step(Measurement(t, 0.5, 0.0, 0.06, 0.5, t0))  # the camera's last frame is from t0
    assert c.phase == Phase.ABORT and "stale" in c.reason
    assert cmd.normal_force >= P.catch_force
    # A fault with the bar clamped (not in flight) keeps the holding force.
    c2 = RegraspController(P, "regrasp")
    c2.start(0.12)
    c2.step(Measurement(0.0, 0.5, 0.0, 0.3, 0.0, 0.0))
    cmd2 = c2.step(Measurement(2 * P.tracking_timeout, 0.5, 0.0, 0.3, 0.0, 0.0))
    assert c2.phase == Phase.ABORT
    assert cmd2.normal_force < P.catch_force


def test_a_dip_of_late_commands_is_no_stall_a_lasting_one_is():
    """On the wall clock the drives hold the last setpoint through a period the loop missed: the
    rise dips for a period or two and goes on. The arm at its limit stays below its peak."""
    from regrasp_control.core.energy import STALL_DROP_TIME, STALL_SPEED_DROP, RiseMonitor

    dt = 0.005  # 200 Hz, real time's rate
    assert STALL_DROP_TIME > 2 * dt
    late = RiseMonitor()
    dip = 0.3 - 2 * STALL_SPEED_DROP
    speeds = [0.1, 0.2, 0.3, dip, dip, 0.4, 0.5]
    assert not any(late.update(dt * k, v) for k, v in enumerate(speeds))
    limit = RiseMonitor()
    sag = [0.1, 0.2, 0.3, 0.29, 0.28, 0.27, 0.26, 0.25]
    flagged = [limit.update(dt * k, v) for k, v in enumerate(sag)]
    first = flagged.index(True)
    assert not any(flagged[:first]) and all(flagged[first:]) and limit.dropped
    # below the peak from t = 3 dt: flagged once STALL_DROP_TIME has passed
    assert dt * first - 3 * dt >= STALL_DROP_TIME > dt * (first - 1) - 3 * dt
