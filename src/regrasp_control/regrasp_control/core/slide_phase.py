"""SLIDE (Section 4.3): the clipped LQR (28) slides the bar down onto y_d, with the goal clamp, the
integral action and the pulses of the stepped approach where the variant has them."""

from __future__ import annotations

import dataclasses
import math

from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.friction import G, friction_force, net_tangential_force
from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.phases import (
    TIME_SLACK,
    PhaseController,
    Run,
    Switcher,
    accept_tolerance,
)

# The slide's integral action runs while the (filtered) bar is slower than this downward: stuck or
# creeping above the goal, not sliding on its own (the filter's y_dot is good to a few cm/s), m/s.
INTEGRAL_SPEED = 0.05
# Goal clamp with latency_margin: clamp early by this share of |y_dot| times the newest sample's
# age.
CLAMP_LATENCY_SHARE = 0.5
# stepped_approach: a resumed slide is a free-fall pulse of the open jaws (f_min / nu) whose length
# T = t0 + sqrt(2 d / a) covers the measured distance d to y_d; t0 (the jaws' opening delay less
# their closing one, start 0: the first pulse falls short) is learned from each pulse's fall.
# A pulse aims this many supervision.goal_tolerance above y_d: its fall varies by about as much
# (the jaws' bus and lag on both edges, the hold's measured start), and a pulse short of the goal
# is finished by the next one while one past it is final.
PULSE_AIM_ABOVE = 0.4
# Once t0 is learned a pulse's fall still scatters by about a third of its length (the bus cycle
# on both edges of a pulse of a few tens of ms): a pulse from further up aims this share of the
# distance beyond PULSE_AIM_ABOVE higher, and one from close by at most halfway (else a bar
# resumed just above the aim gets a pulse planned to fall nothing).
PULSE_SCATTER = 0.25
# ... and the goal clamp of the cLQR slide comes early by |y_dot| times the camera sample's age, at
# most this many supervision.goal_tolerance (as MAX_CLAMP_CORRECTION bounds the learned aim),
STEPPED_AIM_ABOVE = 3.0
# ... and aims this many tolerances above y_d: the clamp's stop scatters by about a millimetre
# (late jaws, the filter's y), and a stop short is the pulses' to finish.
SLIDE_AIM_ABOVE = 1.0


class Slide(PhaseController):
    """The clipped LQR (28) slides the bar onto y_d (with the project's integral action, latency
    prediction and goal clamp where the variant has them), until the settle rule holds it."""

    phase = Phase.SLIDE

    def on_enter(self, ctl: Switcher, run: Run, m: Measurement) -> None:
        """stepped_approach, resuming from a hold short above y_d: the pulse's length from where
        the hold measured the bar (PULSE_AIM_ABOVE goal tolerances above y_d: a pulse that falls
        long by the jaws' bus cycle is still on the goal, one that falls short is followed by
        another)."""
        p = ctl.p
        if not (ctl.options.stepped_approach and run.slide.stepping):
            return
        pulse = run.pulse
        d = pulse_plan(m.y - run.y_goal, PULSE_AIM_ABOVE * p.goal_tolerance, pulse.fits)
        pulse.start, pulse.from_y = m.t, m.y
        pulse.length = max(pulse.t0, 0.0) + math.sqrt(2.0 * d / pulse_fall(p))

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p, opts = ctl.p, ctl.options
        if opts.stepped_approach and run.slide.stepping:
            return self.pulse(ctl, run, m)
        lo = min(p.end_margin, 0.5 * run.y_goal)
        hi = p.length - min(p.end_margin, 0.5 * (p.length - run.y_goal))
        if not lo <= m.y <= hi:
            return ctl.abort_now(
                m, f"bar about to leave the jaws: y = {m.y:.4f} m outside [{lo:.4f}, {hi:.4f}] m"
            )
        self.adopt_estimate(ctl, run)
        y, y_dot = m.y, m.y_dot
        if opts.predict_latency and run.filter is None:  # the filter predicts to m.t itself
            y += y_dot * max(0.0, m.t - m.object_stamp)
        margin = self.latency_margin(ctl, m, y_dot)
        if opts.goal_clamp and y - ctl.clamp_stop_distance(y_dot) - margin <= self.clamp_aim(
            ctl, run, m, y_dot
        ):
            # The semi-active joint cannot lift the bar back: clamp before it passes below y_d
            # (the cLQR's rest point is off y_d by (g/k1) dm under a mass error).
            return ctl.enter(
                m,
                Phase.HOLD,
                f"about to pass the goal at y = {y:.4f} m, y_dot = {y_dot:.4f} m/s: "
                f"clamp, firm static hold",
            )
        f, clipped = run.lqr().force(y, y_dot)
        if opts.slide_integral and p.integral_gain > 0.0 and not clipped:
            # Stuck above the goal (the rest offset of a heavier-gripping / lighter bar): the
            # integral of the error lowers f until the bar slides on; frozen while it slides.
            if y_dot >= -INTEGRAL_SPEED and y > run.y_goal:
                run.slide.integral += (y - run.y_goal) * p.control_period
            f = max(f - p.integral_gain * run.slide.integral, p.f_min)
        if opts.slide_up_is_noise and y_dot > p.epsilon:
            y_dot = 0.0
        f_n = run.lqr().normal_force(f, y_dot)
        a = ctl.brake_accel(m.gripper_velocity)
        if opts.terminal_hold:
            done = self.settle_check(ctl, run, m)
            if done:
                return done
        return ctl.command(m, a, f_n, f, clipped=clipped)

    @staticmethod
    def adopt_estimate(ctl: Switcher, run: Run) -> None:
        """The slide's friction model from the nu/m estimate once it is trusted: f_N = f / (nu/m
        m_nominal) gives the acceleration the cLQR asks for whatever the true mass (its rest
        point is y_d again)."""
        p = ctl.p
        nu_m = ctl.nu_m_trusted()
        lqr = run.lqr()
        if nu_m is not None and abs(lqr.nu - nu_m * p.mass) > 1e-12:
            nu_eff = nu_m * p.mass
            run.slide.clqr = dataclasses.replace(
                lqr, nu=nu_eff, mu=max(nu_eff, p.mu * nu_eff / p.nu)
            )

    @staticmethod
    def latency_margin(ctl: Switcher, m: Measurement, y_dot: float) -> float:
        """latency_margin: the goal clamp comes early by a share of |y_dot| times the newest
        sample's age (what the prediction over it may be off), m."""
        if not ctl.options.latency_margin:
            return 0.0
        return CLAMP_LATENCY_SHARE * max(-y_dot, 0.0) * max(m.t - m.object_stamp, 0.0)

    @staticmethod
    def clamp_aim(ctl: Switcher, run: Run, m: Measurement, y_dot: float) -> float:
        """Where the goal clamp aims the bar's stop: y_d less the learned correction, plus, with
        the pulses that finish from above, the prediction's possible error and an aim above, m."""
        p, opts = ctl.p, ctl.options
        aim = run.y_goal - run.slide.clamp_correction
        if opts.stepped_approach:
            # short above y_d the pulses finish, past it only a re-toss can: the clamp comes early
            # by what the prediction over the sample's age may be off, within a bound
            age = max(m.t - m.object_stamp, 0.0)
            aim += min(STEPPED_AIM_ABOVE * p.goal_tolerance, max(-y_dot, 0.0) * age)
            if run.fast is None:  # the fast mode's one final approach has no pulses after it
                aim += SLIDE_AIM_ABOVE * p.goal_tolerance
        return aim

    @staticmethod
    def pulse(ctl: Switcher, run: Run, m: Measurement) -> Command:
        """stepped_approach: from rest short above y_d (the hold measured it there), the jaws
        open for T = t0 + sqrt(2 d / a) (a: the nominal fall in open jaws), then clamp (HOLD):
        no model of the sliding friction or of the camera's blind window decides where it stops."""
        p = ctl.p
        f_n = p.f_min / p.nu
        if ctl.time_in_phase(m) >= run.pulse.length - TIME_SLACK:
            run.pulse.pending = True
            return ctl.enter(
                m,
                Phase.HOLD,
                f"pulse of {run.pulse.length * 1e3:.1f} ms from "
                f"{(run.pulse.from_y - run.y_goal) * 1e3:+.2f} mm: clamp, firm static hold",
            )
        a = ctl.brake_accel(m.gripper_velocity)
        f = friction_force(f_n, m.y_dot, net_tangential_force(p.mass, a), p.mu, p.nu, p.epsilon)
        return ctl.command(m, a, f_n, f)

    @staticmethod
    def settle_check(ctl: Switcher, run: Run, m: Measurement) -> Command | None:
        """At rest in the band (supervision.hold_tolerance), or at rest for settle_time near the
        goal: hold. At rest below the goal, or no settling within slide_timeout: abort."""
        p = ctl.p
        Slide.track_rest(ctl, run, m)
        error = m.y - run.y_goal
        at_rest = not math.isnan(run.slide.rest_since)
        if at_rest and abs(error) <= p.hold_tolerance and abs(m.y_dot) <= p.rest_speed:
            return ctl.enter(
                m,
                Phase.HOLD,
                f"in the band at y = {m.y:.4f} m, error {error * 1e3:+.2f} mm <= "
                f"supervision.hold_tolerance: firm static hold",
            )
        if at_rest and m.t - run.slide.rest_since >= p.settle_time - TIME_SLACK:
            settled = Slide.settled(ctl, run, m, error)
            if settled is not None:
                return settled
        if ctl.time_in_phase(m) > p.slide_timeout:
            return ctl.abort_now(
                m,
                f"slide did not settle within supervision.slide_timeout "
                f"{p.slide_timeout} s (y = {m.y:.4f} m)",
            )
        return None

    @staticmethod
    def track_rest(ctl: Switcher, run: Run, m: Measurement) -> None:
        """Since when the bar is at rest (run.slide.rest_since; nan: moving). With the filter: its y
        has not drifted more than rest_speed * settle_time since then (its instantaneous y_dot is
        too noisy for a threshold near epsilon); without: |y_dot| <= rest_speed."""
        p = ctl.p
        if run.filter is not None:
            if (
                math.isnan(run.slide.rest_since)
                or abs(m.y - run.slide.rest_y) > p.rest_speed * p.settle_time
            ):
                run.slide.rest_since, run.slide.rest_y = m.t, m.y
        elif abs(m.y_dot) <= p.rest_speed:
            if math.isnan(run.slide.rest_since):
                run.slide.rest_since = m.t
        else:
            run.slide.rest_since = math.nan

    @staticmethod
    def settled(ctl: Switcher, run: Run, m: Measurement, error: float) -> Command | None:
        """At rest for supervision.settle_time: hold near the goal; below it re-toss or abort
        (the semi-active joint cannot lift the bar back); above it, None (the slide goes on)."""
        if abs(error) <= accept_tolerance(ctl.p, ctl.options):
            return ctl.enter(
                m,
                Phase.HOLD,
                f"at rest for {ctl.p.settle_time} s at y = {m.y:.4f} m, error "
                f"{error * 1e3:+.2f} mm: firm static hold",
            )
        if error >= 0.0:
            return None
        redo = ctl.retoss(
            run,
            m,
            f"came to rest below the goal at y = {m.y:.4f} m (error {error * 1e3:+.2f} mm)",
        )
        if redo is not None:
            return redo
        return ctl.abort_now(
            m,
            f"came to rest below the goal at y = {m.y:.4f} m (error "
            f"{error * 1e3:+.2f} mm): the slide cannot raise the bar",
        )


def pulse_plan(above: float, aim: float, fits: int) -> float:
    """The fall a pulse plans from `above` the goal, m: down to `aim` above it (after the first
    pulse, PULSE_SCATTER of the distance beyond the aim higher), at most half the way."""
    if fits > 0:
        aim += PULSE_SCATTER * max(above - aim, 0.0)
    return max(above - min(aim, 0.5 * above), 0.0)


def pulse_fall(p: ControllerParams) -> float:
    """The nominal fall of the bar in the open jaws of a pulse (f_N = f_min / nu), m/s^2."""
    return G - p.f_min / p.mass
