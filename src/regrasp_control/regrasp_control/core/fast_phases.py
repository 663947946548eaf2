"""The fast mode's phase handlers (`controller.mode: fast`): core/fast_plan.py's laws as steps.

They run inside RegraspController (state_machine.py) in its phases, so the supervisor, its status
and the reports need nothing new:
  IMPULSE        the clamped push at +A to the release speed (then -A, still clamped, until the arm
                 is decelerating: jaws opened earlier would let the bar slide down)
  RELEASE_BRAKE  jaws open, the gripper at -A: the bar rises relative to the jaws
  FREE_FLIGHT    the guidance: the gripper follows the deceleration that stops the bar at y_c
  CATCH          the clamp at the predicted apex, the gripper braked to rest
  SLIDE, HOLD    core/fast_slide.py: the fast slide and its confirmed hold
The run's memory, its shared commands and the interfaces it needs: core/fast_run.py.
The open_loop variant in fast mode runs the same toss laws on what the nominal model predicts
(fast_plan.NominalToss: its own commands through the nominal arm lag), never on a measurement, and
the same catch (on the filtered state) and slide: the comparison for the energy feedback's worth.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

from regrasp_common.arm_profiles import ArmProfile
from regrasp_control.core.fast_plan import (
    FastSettings,
    NominalToss,
    TossPlan,
    catch_offset,
    flight_friction_accel,
    plan_toss,
    stop_distance,
)
from regrasp_control.core.fast_run import (
    ControllerLike,
    FastRun,
    Handler,
    RunLike,
    brake,
    brake_decel_low,
    clamped,
    confirmed,
    friction_decel_low,
    open_jaws,
    settled_frames,
    stop_point,
    toss_view,
)
from regrasp_control.core.fast_slide import hold, slide, start_slide
from regrasp_control.core.friction import G
from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.time_limit import TimeLimit

if TYPE_CHECKING:
    pass

# The push is released early by this fraction of A times the arm's lag (the arm goes on a little).
# The bar counts as released (jaws may open) once the arm decelerates at least this much below -g.
RELEASE_DECEL_MARGIN = 0.5  # m/s^2


# ---- toss ----------------------------------------------------------------------------------------
def begin(ctl: ControllerLike, run: RunLike, m: Measurement, limit: TimeLimit) -> Command:
    """Plan the fast regrasp from the first object state; toss or slide."""

    s = cast(FastSettings, ctl.fast_settings)  # set in fast mode, the only one that runs these
    p = ctl.p
    phi = flight_friction_accel(s.flight_force, p.mass, p.nu)
    run.fast = FastRun(settings=s, y_goal=run.y_goal, limit=limit, phi=phi)
    fr = run.fast
    fr.limits = ArmProfile(
        name="nominal",
        description="the arm's nominal limits (gripper.max_jerk, max_speed; fast.accel_limit)",
        max_speed=s.speed_cap,
        max_accel=s.accel_limit,
        max_jerk=s.jerk_limit,
    )
    fr.prev_t, fr.prev_v = m.t, m.gripper_velocity
    if run.y_goal <= m.y:
        return start_slide(ctl, run, m, "fast: downward goal, fast controlled slide")
    latency = max(0.0, m.t - m.object_stamp)
    hi = p.length - max(p.end_margin, 0.5 * (p.length - run.y_goal))
    offset = s.min_offset
    for _ in range(3):  # lambda depends on the flight time, which depends on lambda
        y_catch = min(run.y_goal + offset, hi)
        plan = plan_toss(s, m.y, y_catch, phi)
        spread = catch_offset(
            s, plan, phi, p.object_state_noise, p.object_period, latency, p.control_period
        )
        offset = spread.offset
    y_catch = max(min(run.y_goal + offset, hi), run.y_goal)
    fr.toss = plan_toss(s, m.y, y_catch, phi)
    fr.spread = spread
    if ctl.options.open_loop_toss:
        fr.nominal = NominalToss(
            s, phi, p.control_period, y=m.y, gripper_velocity=m.gripper_velocity
        )
    run.y_catch = y_catch
    fr.stage, fr.t_stage = "push", m.t
    ctl.go(
        m.t,
        Phase.IMPULSE,
        f"fast toss from y_o = {m.y:.4f} m to y_c = {y_catch:.4f} m (lambda = "
        f"{offset * 1e3:.2f} mm from a spread of {spread.sigma * 1e3:.2f} mm): push at "
        f"{s.accel_limit:g} m/s^2 to {fr.toss.release_speed:.3f} m/s; time limit "
        f"{limit.seconds:.4f} s",
    )
    return push(ctl, run, m)


def push(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    plan = cast(TossPlan, fr.toss)  # set by begin
    view, accel = toss_view(run, m)
    # on the measured speed; the arm goes on for about its lag after the command, and while the
    # command ramps down at the jerk limit (+ one period at -A, still clamped, before the jaws open)
    a_up = max(accel, 0.0)
    lead = a_up * s.arm_lag + 0.5 * a_up * s.ramp_time(a_up)
    done = view.gripper_velocity + lead >= plan.release_speed + A * ctl.p.control_period
    if done and not fr.released_cmd:
        fr.released_cmd = True
        fr.t_stage = m.t
    if fr.released_cmd:
        # decelerating, still clamped: open once the arm really decelerates
        if accel < -G - RELEASE_DECEL_MARGIN:
            veto = ctl.flight_vetoed()  # the bus-health gate (RegraspController.set_flight_veto)
            if veto:
                ctl.finish(m.t, Phase.ABORT, veto)
                return ctl.safe_hold_command(m)
            ctl.go(
                m.t,
                Phase.RELEASE_BRAKE,
                f"fast: release at y_w_dot = {m.gripper_velocity:.4f} m/s (plan "
                f"{plan.release_speed:.4f}), jaws open, gripper at -{A:g} m/s^2",
            )
            fr.t_stage = m.t
            return rise(ctl, run, m)
        if m.t - fr.t_stage > 10.0 * s.arm_lag + 20.0 * ctl.p.control_period + s.ramp_time(2 * A):
            ctl.finish(m.t, Phase.ABORT, "fast: the arm does not decelerate after the push")
            return ctl.safe_hold_command(m)
        return clamped(ctl, run, m, -A)
    if m.t - run.t_start > ctl.p.max_toss_time:
        ctl.finish(m.t, Phase.ABORT, "fast: the push did not reach the release speed in time")
        return ctl.safe_hold_command(m)
    return clamped(ctl, run, m, A)


def rise(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    plan = cast(TossPlan, fr.toss)  # set by begin
    view, _ = toss_view(run, m)
    # the bar's state after the arm's lag and half the command's ramp to the guidance (it goes on
    # rising at plan.accel meanwhile)
    lead = s.arm_lag + 0.5 * s.ramp_time(A + plan.decel - G - fr.phi)
    y = view.y + view.y_dot * lead + 0.5 * plan.accel * lead * lead
    y_dot = view.y_dot + plan.accel * lead
    switch = stop_point(y, y_dot, plan.decel) >= run.y_catch
    caught = _catch_check(ctl, run, m)
    if caught is not None:
        return caught
    if switch:
        ctl.go(
            m.t,
            Phase.FREE_FLIGHT,
            f"fast: guidance to y_c = {run.y_catch:.4f} m from y = {m.y:.4f} m, "
            f"y_dot = {m.y_dot:.3f} m/s",
        )
        fr.t_stage = m.t
        return guide(ctl, run, m)
    return open_jaws(ctl, run, m, -A)


def guide(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    fr, s = cast(FastRun, run.fast), cast(FastRun, run.fast).settings
    A = s.accel_limit
    caught = _catch_check(ctl, run, m)
    if caught is not None:
        return caught
    view, _ = toss_view(run, m)
    gap = max(run.y_catch - view.y, 1e-4)
    d = max(view.y_dot, 0.0) ** 2 / (2.0 * gap)
    # relative deceleration d = g + phi + a (the bar rises in open jaws): a = d - g - phi
    a = max(-A, min(A, d - G - fr.phi))
    return open_jaws(ctl, run, m, a)


def _catch_check(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command | None:

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    lead = s.jaw_delay + p.control_period
    reason = ""
    if m.y_dot > p.catch_arm_velocity:
        fr.armed = True  # right at the release y_dot is still ~0: no apex before the bar rose
    # the relative deceleration now: g + phi + the arm's measured acceleration
    decel = G + fr.phi + fr.accel_meas
    if fr.armed and m.y_dot - max(decel, 0.0) * lead <= p.epsilon:
        if ctl.phase == Phase.FREE_FLIGHT or m.y_dot <= p.epsilon:
            reason = f"fast: predicted apex (y_dot = {m.y_dot:.4f} m/s, {lead * 1e3:.1f} ms ahead)"
    # the last moment to stop a rising bar before its end: the jaws clamp after their delay, the
    # arm turns to +A after its own; friction at its lower bound
    v, end = max(m.y_dot, 0.0), p.length - p.end_margin
    grip = friction_decel_low(ctl, fr) + G  # the clamp on a rising bar: nu f_N / m + g
    ahead = stop_distance(
        v,
        [
            (lead, G + fr.phi + fr.accel_meas),
            (max(s.arm_lag + 0.5 * s.ramp_time(s.accel_limit) - lead, 0.0), grip + fr.accel_meas),
            (math.inf, grip + s.accel_limit),
        ],
    )
    if not reason and not fr.armed and m.y_dot < -p.catch_arm_velocity:
        # it never rose: the arm did not give the rise (far weaker or slower than nominal), and
        # open jaws would let it slide out at the top
        reason = f"fast: the bar falls in the open jaws (y_dot = {m.y_dot:.3f} m/s): catch now"
    if not reason and m.y + ahead >= end:
        reason = f"fast: bar near its bottom end in the jaws (y = {m.y:.4f} m): catch now"
    if not reason and m.t - run.t_start > p.max_toss_time:
        reason = "fast: no apex in energy.max_duration: catch now"
    if not reason:
        return None
    ctl.go(m.t, Phase.CATCH, f"{reason} at y = {m.y:.4f} m: clamp")
    fr.t_stage = fr.t_clamp = m.t
    fr.clamp_speed = abs(m.y_dot)
    fr.notes.append(f"catch at y = {m.y:.5f}, y_dot = {m.y_dot:.4f}")
    return catch(ctl, run, m)


def catch(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    a = brake(ctl, m.gripper_velocity)
    # held only as long as stopping the bar needs (the gripper's own brake goes on in the slide)
    stop = fr.clamp_speed / max(brake_decel_low(ctl, fr, abs(a)), 1e-6)
    held = m.t - fr.t_stage >= s.jaw_delay + stop + p.control_period - 1e-9
    bounds = (-p.goal_tolerance, p.goal_tolerance)  # start_slide decides below the goal or not
    if (
        held
        and abs(m.y_dot) <= p.epsilon
        and confirmed(run, m.y - run.y_goal, bounds, settled_frames(run))
    ):
        return start_slide(ctl, run, m, f"fast: caught, at rest at y = {m.y:.4f} m")
    return clamped(ctl, run, m, a, at_least=s.brake_force)


def _open_loop_step(handler: Handler) -> Handler:
    """A toss handler that then moves the open-loop toss's nominal model by this period's
    command (the jaws open from the release on)."""

    def step(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
        cmd = handler(ctl, run, m)
        nominal = cast(FastRun, run.fast).nominal
        if nominal is not None and ctl.phase.name in ("IMPULSE", "RELEASE_BRAKE", "FREE_FLIGHT"):
            nominal.step(cmd.accel, jaws_open=ctl.phase.name != "IMPULSE")
        return cmd

    step.__doc__ = handler.__doc__
    return step


HANDLERS: dict[Phase, Handler] = {
    Phase.IMPULSE: _open_loop_step(push),
    Phase.RELEASE_BRAKE: _open_loop_step(rise),
    Phase.FREE_FLIGHT: _open_loop_step(guide),
    Phase.CATCH: catch,
    Phase.SLIDE: slide,
    Phase.HOLD: hold,
}

__all__ = ["HANDLERS", "begin"]
