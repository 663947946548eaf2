"""The fast mode's slide and hold (`controller.mode: fast`, core/fast_phases.py for the toss):
SLIDE, the jaws open and the gripper at +A then -A, the friction brake at the end, the cLQR (28)
for the final approach when the fast stop stays above the goal; HOLD, clamped, the gripper brought
to rest, the result confirmed for fast.hold_time."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

from regrasp_control.core.fast_plan import (
    SlidePlan,
    brake_distance,
    plan_slide,
)
from regrasp_control.core.fast_run import (
    HOLD_SETTLE_LAGS,
    ControllerLike,
    FastRun,
    RunLike,
    accept_bound,
    brake,
    brake_decel_low,
    clamped,
    confirmed,
    fast_command,
    open_jaws,
    settled_frames,
    shape_accel,
)
from regrasp_control.core.friction import G
from regrasp_control.core.messages import GRIPPER_REST_SPEED, Command, Measurement, Phase

if TYPE_CHECKING:
    pass

# The push is released early by this fraction of A times the arm's lag (the arm goes on a little).
# The bar counts as released (jaws may open) once the arm decelerates at least this much below -g.
RELEASE_DECEL_MARGIN = 0.5  # m/s^2


# A fast stop still above the goal by more than the accept bound slides again, fast, up to this many
# slides in all; then the cLQR (28) makes the final approach.
MAX_FAST_SLIDES = 3
# The cLQR final approach's goal clamp aims on the latency and jaw delay the controller is told:
# told wrong, it stops early, millimetres above the goal; the approach goes on from there this
# many times more, then the regrasp ends held, the reason naming the stop.
MAX_FAST_APPROACHES = 3


# The fast stop aims this far above y_d (the brake's spread is all above its aim), m.
STOP_AIM = 1e-4


def start_slide(ctl: ControllerLike, run: RunLike, m: Measurement, why: str) -> Command:

    fr = cast(FastRun, run.fast)
    error = m.y - run.y_goal
    tol = accept_bound(ctl, run)
    if -ctl.p.goal_tolerance <= error <= tol:
        ctl.go(m.t, Phase.HOLD, f"{why}; error {error * 1e3:+.2f} mm: firm hold")
        fr.t_stage = m.t
        return hold(ctl, run, m)
    if error < 0.0:
        ctl.finish(
            m.t,
            Phase.ABORT,
            f"{why}: below the goal by {-error * 1e3:.2f} mm, the slide cannot raise the bar",
        )
        return ctl.safe_hold_command(m)
    p = ctl.p
    fr.slide = plan_slide(fr.settings, error, p.nu * fr.settings.brake_force / p.mass)
    fr.slides += 1
    fr.stage, fr.t_stage = "slide_push", m.t
    ctl.go(
        m.t,
        Phase.SLIDE,
        f"{why}; fast slide of {error * 1e3:.2f} mm: jaws open, gripper to "
        f"{fr.slide.push_speed:.3f} m/s, brake at the friction limit",
    )
    return slide(ctl, run, m)


def slide(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:
    """Jaws open: push at +A, then decelerate the relative motion with the arm (-A: its
    deceleration is measured, the friction's is not) down to fast.brake_speed, then the friction
    brake, asked for when the bar's stop at the brake's lower bound reaches the goal."""

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    if fr.approach:
        return ctl.phases[Phase.SLIDE].command(ctl, run, m)
    A, dt = s.accel_limit, p.control_period
    v = max(-m.y_dot, 0.0)  # the bar's speed down the jaws
    remaining = m.y - (run.y_goal + STOP_AIM)
    lead = s.jaw_delay
    # the hold keeps the arm still until the bar stops; a lagging arm goes on as it is for a while
    decel = brake_decel_low(ctl, fr, max(fr.accel_meas, 0.0) if s.arm_lag > 0.0 else 0.0)
    vb = s.brake_speed
    if remaining <= brake_distance(m.y_dot, decel, lead) + v * dt:
        ctl.go(
            m.t,
            Phase.HOLD,
            f"fast: brake at the friction limit at y = {m.y:.4f} m, y_dot = {m.y_dot:.3f} m/s",
        )
        fr.t_stage = fr.t_clamp = m.t
        fr.clamp_speed = v
        return hold(ctl, run, m)
    if m.t - fr.t_stage > p.slide_timeout:
        ctl.finish(m.t, Phase.ABORT, "fast: the slide did not reach the goal in time")
        return ctl.safe_hold_command(m)
    if fr.stage == "slide_push" and _push_done(ctl, fr, m, remaining, decel):
        fr.stage = "slide_back"
    if fr.stage == "slide_push":
        a = A
    elif v > vb:
        a = -A
        # late (the switch is a period at several m/s): the jaws add what the arm cannot, by the
        # nominal friction, re-asked every period from the measured state
        room = remaining - brake_distance(-vb, decel, lead) - vb * dt - v * dt
        extra = (v * v - vb * vb) / (2.0 * room) - (A - G + fr.phi) if room > 0.0 else 0.0
        if extra > 0.0:
            a = shape_accel(ctl, run, m, a)
            f = p.mass * extra
            f_n = s.flight_force + f / p.nu
            return fast_command(ctl, run, m, a, f_n, p.nu * f_n)
    else:
        # at the brake speed: hold the bar's speed down the jaws at fast.brake_speed until the
        # brake (a stalled bar would stop above the goal); y'' = phi - g - a for a sliding bar
        k = 1.0 / max(s.arm_lag, 2.0 * dt)
        a = max(-A, min(A, fr.phi - G + k * (vb - v)))
    return open_jaws(ctl, run, m, a)


def _push_done(
    ctl: ControllerLike, fr: FastRun, m: Measurement, remaining: float, decel: float
) -> bool:
    """The push at +A ends: the room left after the arm's lag and half the ramp to -A is what
    decelerating to fast.brake_speed needs, or the gripper is as fast as the plan or the arm."""
    s, dt = fr.settings, ctl.p.control_period
    A, vb, v = s.accel_limit, s.brake_speed, max(-m.y_dot, 0.0)
    # the state after the arm's lag and half the ramp to -A, still pushing: relative
    # acceleration -(A + g - phi)
    L = s.arm_lag + 0.5 * s.ramp_time(2.0 * A)
    acc = A + G - fr.phi
    v_l = v + acc * L
    rem_l = remaining - v * L - 0.5 * acc * L * L
    back_decel = A - G + fr.phi
    # switch a period early rather than late (a period at this speed is millimetres)
    need = (v_l * v_l - vb * vb) / (2.0 * back_decel) + v_l * dt + 0.5 * acc * dt * dt
    at_brake = brake_distance(-vb, decel, s.jaw_delay) + vb * dt
    fast_enough = m.gripper_velocity >= min(cast(SlidePlan, fr.slide).push_speed, s.velocity_limit)
    return rem_l - at_brake <= need or fast_enough


def hold(ctl: ControllerLike, run: RunLike, m: Measurement) -> Command:

    fr, s, p = cast(FastRun, run.fast), cast(FastRun, run.fast).settings, ctl.p
    stop = s.jaw_delay + fr.clamp_speed / max(brake_decel_low(ctl, fr, 0.0), 1e-6)
    # the arm keeps still while the jaws stop the bar (its braking would ease their deceleration)
    a = 0.0 if m.t - fr.t_clamp < stop else brake(ctl, m.gripper_velocity, HOLD_SETTLE_LAGS)
    error = m.y - run.y_goal
    if fr.hold_since != ctl.phase_since:
        fr.hold_since, fr.samples_at_hold = ctl.phase_since, fr.samples
    # below the goal, done, or (after a fast stop) the final approach
    bounds = (-p.goal_tolerance, p.goal_tolerance)
    if fr.approach:
        frames = fr.samples - fr.samples_at_hold
    else:
        frames = settled_frames(run)
    settled = (
        ctl.phase_since <= m.t - s.hold_time + 1e-9
        and abs(m.gripper_velocity) <= GRIPPER_REST_SPEED
        and abs(ctl.last_accel) <= s.jerk_limit * p.control_period  # the arm may stop at once
        and confirmed(run, error, bounds, frames)
    )
    if settled:
        if error < -p.goal_tolerance:
            ctl.finish(
                m.t,
                Phase.ABORT,
                f"fast: stopped below the goal at y = {m.y:.4f} m (error {error * 1e3:+.2f} mm)",
            )
            return ctl.safe_hold_command(m)
        if error > accept_bound(ctl, run) and not fr.approach and fr.slides < MAX_FAST_SLIDES:
            # the fast slide's own stop spread goes with its brake speed: a short one lands
            return start_slide(ctl, run, m, f"fast: stopped {error * 1e3:.2f} mm above the goal")
        if error > accept_bound(ctl, run) and not fr.approach:
            fr.approach = True
            return _final_approach(
                ctl,
                run,
                m,
                f"fast: stopped {error * 1e3:.2f} mm above the goal: cLQR final approach",
            )
        if abs(error) <= p.goal_tolerance:
            ctl.finish(
                m.t, Phase.DONE, f"regrasp done at y = {m.y:.4f} m, error {error * 1e3:+.2f} mm"
            )
            return ctl.safe_hold_command(m)
        if fr.approach and error > p.goal_tolerance:
            return _approach_again(ctl, run, m, error)
    return clamped(ctl, run, m, a, at_least=s.brake_force)


def _approach_again(ctl: ControllerLike, run: RunLike, m: Measurement, error: float) -> Command:
    """Settled above the goal after the final approach (its clamp came early): the approach goes
    on from here, MAX_FAST_APPROACHES times, then the regrasp ends in the safe hold, named."""
    fr = cast(FastRun, run.fast)
    if fr.approaches >= MAX_FAST_APPROACHES:
        ctl.finish(
            m.t,
            Phase.ABORT,
            f"fast: held at y = {m.y:.4f} m, {error * 1e3:+.2f} mm off the goal after "
            f"{fr.approaches + 1} final approaches, beyond supervision.goal_tolerance",
        )
        return ctl.safe_hold_command(m)
    fr.approaches += 1
    run.slide.stepping = False  # the cLQR's approach, as after a catch
    run.slide.rest_since, run.slide.integral = math.nan, 0.0
    return _final_approach(
        ctl,
        run,
        m,
        f"fast: held {error * 1e3:+.2f} mm above the goal after the final approach: it goes on",
    )


def _final_approach(ctl: ControllerLike, run: RunLike, m: Measurement, reason: str) -> Command:
    """The cLQR final approach from a fast hold: SLIDE from now, its first command this period."""
    ctl.go(m.t, Phase.SLIDE, reason)
    cast(FastRun, run.fast).t_stage = m.t
    return ctl.phases[Phase.SLIDE].command(ctl, run, m)


__all__ = ["MAX_FAST_APPROACHES", "MAX_FAST_SLIDES", "hold", "slide", "start_slide"]
