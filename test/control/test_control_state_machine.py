"""The regrasp state machine as pure logic: phases, reasons, skip rule, faults ending in a safe
hold."""

import math
import os

import pytest
from regrasp_testing.measurements import meas

from regrasp_common.config import load_config
from regrasp_control.core.friction import G
from regrasp_control.core.state_machine import (
    ControllerParams,
    Phase,
    RegraspController,
    controller_options,
)

CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

CFG = load_config(os.path.join(CONFIG_DIR, "sim_paper.yaml"))
P = ControllerParams.from_config(CFG)
DT = P.control_period


def started(goal=0.2, y=0.05):
    c = RegraspController(P, "regrasp")
    c.start(goal)
    cmd = c.step(meas(0.0, y=y))
    return c, cmd


def assert_safe_hold(c, cmd):
    assert c.phase == Phase.ABORT and c.outcome is not None and not c.outcome.success
    assert cmd.normal_force >= P.hold_safety_factor * P.mass * G / P.mu - 1e-9
    assert cmd.normal_force <= P.max_normal_force


def test_upward_goal_starts_the_toss_with_a_reason():
    c, cmd = started()
    assert c.phase == Phase.IMPULSE and cmd.accel == pytest.approx(P.delta)
    assert "toss" in c.transitions[-1].reason
    # eq. (9) with the sign fixed and the safety factor holds the bar during the impulse
    assert P.mu * cmd.normal_force >= P.mass * (G + cmd.accel)


def test_downward_goal_skips_the_toss():
    c, cmd = started(goal=0.1, y=0.3)
    assert c.phase == Phase.SLIDE
    assert "toss skipped" in c.transitions[-1].reason
    assert cmd.clipped and cmd.normal_force >= 0.0


def test_idle_holds_the_bar():
    c = RegraspController(P, "regrasp")
    cmd = c.step(meas(0.0))
    assert c.phase == Phase.IDLE and P.mu * cmd.normal_force >= P.mass * G


@pytest.mark.parametrize("goal", [-0.01, 0.41, math.nan])
def test_bad_goal_refused_naming_the_value(goal):
    c = RegraspController(P, "regrasp")
    with pytest.raises(ValueError, match="outside the bar"):
        c.start(goal)


def test_stale_object_state_aborts_into_safe_hold():
    c, _ = started()
    t = 0.0
    cmd = None
    while c.phase != Phase.ABORT and t < 1.0:
        t += DT
        # The arm follows the toss (its speed rises), so the only fault is the camera's silence.
        cmd = c.step(meas(t, stamp=0.0, valid=False, v_w=0.5 + 5.0 * t))
    assert t == pytest.approx(P.tracking_timeout, abs=2 * DT)
    assert "stale" in c.outcome.reason
    assert_safe_hold(c, cmd)
    assert cmd.accel < 0.0  # the arm brakes to rest


def test_non_finite_input_aborts():
    c, _ = started()
    cmd = c.step(meas(DT, y=math.nan))
    assert_safe_hold(c, cmd)
    assert "non-finite" in c.outcome.reason


def test_out_of_order_stamp_aborts():
    c, _ = started()
    c.step(meas(0.010, stamp=0.010))
    cmd = c.step(meas(0.011, stamp=0.005))
    assert_safe_hold(c, cmd)
    assert "out of order" in c.outcome.reason


def test_cancel_ends_in_a_hold_and_stays_there():
    c, _ = started()
    c.cancel()
    cmd = c.step(meas(DT, v_w=0.01))
    assert_safe_hold(c, cmd)
    assert c.outcome.reason == "cancelled"
    cmd = c.step(meas(2 * DT))
    assert c.phase == Phase.ABORT and cmd.normal_force > 0.0


def test_abort_with_reason():
    c, _ = started()
    c.abort("operator stop")
    c.step(meas(DT))
    assert c.outcome.phase == Phase.ABORT and c.outcome.reason == "operator stop"


def test_variants_differ_as_documented():
    paper = controller_options("paper")
    ours = controller_options("regrasp")
    assert paper.hold_force_as_printed and not ours.hold_force_as_printed
    assert not paper.one_sided_catch and ours.one_sided_catch
    assert not paper.discrete_lqr and ours.discrete_lqr
    assert controller_options("open_loop").open_loop_toss
    with pytest.raises(ValueError, match="variant"):
        controller_options("bogus")
    # continuous gains are the paper's, discrete ones are for the 200 Hz object-state period
    assert RegraspController(P, paper).gains == pytest.approx((70.71, 11.05), abs=0.01)
    assert RegraspController(P, ours).gains[0] < 70.0


def test_core_imports_no_rclpy():
    import subprocess
    import sys

    code = (
        "import sys, regrasp_control.core, regrasp_bringup.model_runner; "
        "sys.exit(1 if 'rclpy' in sys.modules else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0


def test_entering_a_phase_runs_its_set_up_once_before_its_first_command():
    """ctl.enter: the target's on_enter, then its command, both on the same measurement; a phase's
    own state is set up there, not detected later from timestamps."""
    from regrasp_control.core.phases import PhaseController

    calls = []

    class Spy(PhaseController):
        phase = Phase.SLIDE

        def on_enter(self, ctl, run, m):
            calls.append(("enter", m.t, ctl.phase))

        def command(self, ctl, run, m):
            calls.append(("command", m.t, ctl.phase))
            return ctl.safe_hold_command(m)

    c = RegraspController(P)
    c.phases[Phase.SLIDE] = Spy()
    c.start(0.04)  # below the start: the slide at once, no toss
    c.step(meas(0.0, y=0.05))
    c.step(meas(0.001, y=0.05))
    assert calls == [
        ("enter", 0.0, Phase.SLIDE),
        ("command", 0.0, Phase.SLIDE),
        ("command", 0.001, Phase.SLIDE),
    ]
