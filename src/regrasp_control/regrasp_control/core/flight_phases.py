"""The bar in flight and its catch (Section 4.3): RELEASE_BRAKE (the jaws open to f_min, the arm
brakes to rest), FREE_FLIGHT (the arm at rest, the bar rises and turns), until the catch rule
holds; CATCH, the clamp at the apex for catch.clamp_duration, then the slide."""

from __future__ import annotations

import math

from regrasp_control.core.friction import G, friction_force, net_tangential_force
from regrasp_control.core.messages import GRIPPER_REST_SPEED, Command, Measurement, Phase
from regrasp_control.core.phases import (
    TIME_SLACK,
    PhaseController,
    Run,
    Switcher,
)

# separating_brake: after the release the gripper decelerates at least this fast (twice g, within
# gripper.brake_accel) until its predicted speed is within SEPARATION_BAND of rest.
SEPARATION_DECEL = 2.0 * G
SEPARATION_BAND = 0.05


class Flight(PhaseController):
    """The bar in flight: the jaws open to f_min / nu, the arm brakes to rest (RELEASE_BRAKE, then
    FREE_FLIGHT once at rest), until the catch rule (the apex) holds."""

    def __init__(self, phase: Phase):
        self.phase = phase

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        if math.isnan(run.flight.t_release):
            run.flight.t_release = m.t
            if run.recovery.tosses:
                run.recovery.tosses[-1].t_release = m.t
            run.flight.separated = not ctl.options.release_on_braking
        caught = self.catch_check(ctl, run, m)
        if caught:
            return caught
        if ctl.phase == Phase.RELEASE_BRAKE and abs(m.gripper_velocity) <= GRIPPER_REST_SPEED:
            ctl.go(m.t, Phase.FREE_FLIGHT, "gripper at rest after braking")
        p = ctl.p
        a = ctl.brake_accel(m.gripper_velocity)
        if (
            ctl.options.separating_brake
            and ctl.phase == Phase.RELEASE_BRAKE
            and m.gripper_velocity > SEPARATION_BAND
        ):
            # the bar leaves the jaws only where the gripper falls behind it: a brake settled over
            # a late arm's delay decelerates slower than g for most of the stop
            a = min(a, -min(p.brake_accel, SEPARATION_DECEL))
        if not run.flight.separated:
            # the jaws hold the bar until the arm really brakes. Jaws that open late
            # (gripper.jaw_delay) are told that long before the brake acts (by the fitted delay),
            # so that they let go as it does: held on into the brake (30 m/s^2 for 16 ms) they
            # took about 0.5 m/s of a 1.5-2 m/s toss. Jaws told to be instant wait for the
            # measured acceleration to turn negative too.
            lead = p.jaw_delay
            acting = run.arm.accel_ahead(a, lead) if run.arm is not None else a
            if acting <= 0.0 and (
                run.arm is None or run.arm.delay == 0.0 or lead > 0.0 or run.a_raw <= 0.0
            ):
                run.flight.separated = True
            else:
                held = max(run.a_raw, run.toss.last_accel, 0.0)
                return ctl.command(m, a, ctl.hold_force(held), p.mass * (G + max(run.a_raw, 0.0)))
        f_n = p.f_min / p.nu
        f = friction_force(f_n, m.y_dot, net_tangential_force(p.mass, a), p.mu, p.nu, p.epsilon)
        return ctl.command(m, a, f_n, f)

    @staticmethod
    def catch_check(ctl: Switcher, run: Run, m: Measurement) -> Command | None:
        """Catch at the apex: the first new sample with y_dot <= epsilon once the bar rose faster
        than catch.arm_velocity (|y_dot| <= epsilon for the paper as printed); at once near the
        bar's bottom end or after catch.max_flight_time."""
        p = ctl.p
        new_sample = m.object_valid and m.object_stamp > run.flight.t_release
        reason = ""
        rec = run.recovery.tosses[-1] if run.recovery.tosses else None
        if new_sample and rec is not None and not m.y <= rec.y_apex:
            rec.y_apex = m.y
        if new_sample:
            reason = Flight.apex_reason(ctl, run, m) or Flight.bar_end_reason(ctl, run, m)
        if not reason and m.t - run.flight.t_release > p.max_flight_time:
            reason = f"no apex within catch.max_flight_time {p.max_flight_time} s: catch now"
        if not reason:
            return None
        if rec is not None:
            rec.t_catch, rec.y_catch = m.t, m.y
        return ctl.enter(m, Phase.CATCH, reason)

    @staticmethod
    def apex_reason(ctl: Switcher, run: Run, m: Measurement) -> str:
        """A new sample at the apex, once the catch is armed (the bar rose faster than
        catch.arm_velocity): why to catch, or ''."""
        p = ctl.p
        if m.y_dot > p.catch_arm_velocity:
            run.flight.catch_armed = True
        if not run.flight.catch_armed:
            return ""
        if ctl.options.one_sided_catch:
            if m.y_dot <= p.epsilon:
                return f"apex: y_dot = {m.y_dot:.4f} m/s <= epsilon at y = {m.y:.4f} m"
            return ""
        if abs(m.y_dot) <= p.epsilon:
            return f"|y_dot| = {abs(m.y_dot):.4f} m/s <= epsilon at y = {m.y:.4f} m"
        return ""

    @staticmethod
    def bar_end_reason(ctl: Switcher, run: Run, m: Measurement) -> str:
        """A bar about to reach an end of the jaws' grip before the clamp could stop it (checked
        once a camera frame: one frame period of motion more): why to catch now, or ''."""
        p = ctl.p
        ahead = (
            ctl.clamp_stop_distance(-m.y_dot) + max(m.y_dot, 0.0) * p.object_period
            if ctl.options.retoss
            else 0.0
        )
        # jaws faster than gripper.jaw_delay would have let the bar go earlier than the filter
        # has it: the end rules allow for it until a frame exposed after the delay is in
        slack = run.release_slack(m.t, m.object_stamp, p.jaw_delay, p.object_period)
        ahead += max(run.flight.release_dv, 0.0) * slack
        if m.y + ahead >= p.length - p.end_margin:
            # the clamp stops a rising bar within clamp_stop_distance: catch it before its end
            return f"bar near its bottom end in the jaws (y = {m.y:.4f} m): catch now"
        if ctl.options.catch_at_top_end:
            # a bar sliding down in the open jaws (a release the arm ran on from, a toss that
            # did not rise) leaves them at its top end: clamp before it does
            # (the stop at the nominal friction, twice: the jaws close late and the bar may be
            # lighter on friction than the file says; one camera frame more of fall)
            v = max(-m.y_dot, 0.0)
            down = 2.0 * ctl.clamp_stop_distance(m.y_dot) + v * p.object_period
            down += max(-run.flight.release_dv, 0.0) * slack
            if m.y - down <= p.end_margin:
                return f"bar near its top end in the jaws (y = {m.y:.4f} m): catch now"
        return ""


class Catch(PhaseController):
    """The clamp of the catch: catch.normal_force (at least the no-slip force) for
    catch.clamp_duration while the arm brakes, then the slide."""

    phase = Phase.CATCH

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        run.slide.stepping = False  # the slide after a catch is the cLQR's
        if ctl.time_in_phase(m) >= p.clamp_duration - TIME_SLACK:
            nxt = ctl.after_catch(run, m)
            if nxt is not None:
                return nxt
            return ctl.enter(
                m,
                Phase.SLIDE,
                f"catch clamp held {p.clamp_duration} s at y = {m.y:.4f} m: cLQR slide",
            )
        a = ctl.brake_accel(m.gripper_velocity)
        return ctl.command(m, a, ctl.hold_force(a, floor=p.catch_force), p.mass * (G + a))
