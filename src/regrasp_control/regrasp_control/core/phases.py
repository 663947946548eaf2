"""The phases of the regrasp (Section 4.3), one small controller each.

Every phase is a PhaseController: given the run's memory and the measurement of this period, it
returns the Command and, when its exit condition holds, hands over to the next phase through the
combined controller (`ctl.enter`), which runs the next phase's handler in the same period. The
combined controller (state_machine.RegraspController) owns time, transitions, faults and the safe
hold; the phases own only their own law and exit rule:

    IMPULSE         the impulse delta (18) for energy.impulse_duration (or the open-loop toss)
    ENERGY_PUMPING  the energy law (14) until E reaches E'_d (or the rise stalls near it): release
    RELEASE_BRAKE   jaws open to f_min, the arm brakes to rest            (flight, until the apex)
    FREE_FLIGHT     the arm at rest, the bar rises and turns              (flight, until the apex)
    CATCH           clamp at the apex (y_dot <= epsilon) for catch.clamp_duration
    SLIDE           the clipped LQR (28) slides the bar down onto y_d
    HOLD            a firm static hold for supervision.hold_time, then DONE
"""

from __future__ import annotations

import abc
import dataclasses
import math
import statistics
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from regrasp_common.variants import ControllerOptions
from regrasp_control.core import clqr as clqr_mod
from regrasp_control.core.arm_observer import ArmObserver
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.energy import (
    STALL_ACCEL,
    EnergyToss,
    RiseMonitor,
    impulse,
    impulse_velocity,
)
from regrasp_control.core.estimator import BarStateFilter
from regrasp_control.core.friction import G, friction_force, net_tangential_force
from regrasp_control.core.messages import GRIPPER_REST_SPEED, Command, Measurement, Phase
from regrasp_control.core.online_estimation import (
    UNKNOWN,
    Estimate,
    SlideEstimator,
    SlipOnsetEstimator,
)
from regrasp_control.core.toss_plan import TossEfficiency, TossRecord

if TYPE_CHECKING:  # fast_phases imports this module
    from regrasp_control.core.fast_phases import FastRun

# Floating-point slack on phase durations that are whole control periods.
TIME_SLACK = 1e-9
# The slide's integral action runs while the (filtered) bar is slower than this downward: stuck or
# creeping above the goal, not sliding on its own (the filter's y_dot is good to a few cm/s), m/s.
INTEGRAL_SPEED = 0.05
# With the integral action the settle rule holds a bar at rest only within this fraction of the goal
# tolerance (further up the integral keeps lowering f until it slides on).
SETTLE_ACCEPT_FRACTION = 0.5
# Goal clamp with latency_margin: clamp early by this share of |y_dot| times the newest sample's
# age.
CLAMP_LATENCY_SHARE = 0.5
# impulse_until_moving: the impulse ends once the gripper rises at this share of the speed it gives
# an ideal arm (an ideal arm's answer after energy.impulse_duration, whatever its gain error).
IMPULSE_ANSWER_SHARE = 0.5
# learn_clamp: the correction stays within this many supervision.goal_tolerance either way.
MAX_CLAMP_CORRECTION = 3.0
# resume_slide: after the hold, a bar more than this share of the goal tolerance above the goal
# slides on, at most MAX_RESUMES times.
RESUME_FRACTION = 0.25
MAX_RESUMES = 6
# measured_hold: the hold judges where the clamp left the bar on the median of this many camera
# samples exposed at least HOLD_SETTLE after the clamp (the jaws' bus latency and lag, the stop):
# the filter's y over the camera's blind window is the slide model's guess.
HOLD_SAMPLES = 5
HOLD_SETTLE = 0.02
# separating_brake: after the release the gripper decelerates at least this fast (twice g, within
# gripper.brake_accel) until its predicted speed is within SEPARATION_BAND of rest.
SEPARATION_DECEL = 2.0 * G
SEPARATION_BAND = 0.05
# stepped_approach: a resumed slide is a free-fall pulse of the open jaws (f_min / nu) whose length
# T = t0 + sqrt(2 d / a) covers the measured distance d to y_d; t0 (the jaws' opening delay less
# their closing one, start 0: the first pulse falls short) is learned from each pulse's fall.
# A pulse aims this many supervision.goal_tolerance above y_d: its fall varies by about as much
# (the jaws' bus and lag on both edges, the hold's measured start), and short is finished by the
# next pulse while past is final (0.25: 84.5 % within 1 mm on 1000 draws, 0.4 with the slide's aim
# below: 90.4 %; 0.3 and 0.5 did worse on 300).
PULSE_MIN_FALL = 2e-4
PULSE_AIM_ABOVE = 0.4
# ... and the goal clamp of the cLQR slide comes early by |y_dot| times the camera sample's age, at
# most this many supervision.goal_tolerance (as MAX_CLAMP_CORRECTION bounds the learned aim),
STEPPED_AIM_ABOVE = 3.0
# ... and aims this many tolerances above y_d: the clamp's stop scatters by about a millimetre
# (late jaws, the filter's y), and a stop short is the pulses' to finish (0.5, 1, 1.5, 2: 1 best).
SLIDE_AIM_ABOVE = 1.0
# gripper.jaw_delay's release: jaws faster than the controller is told let the bar go before the
# state filter does. The end rules allow for what the bar would have gained (Run.release_dv) over
# the time since the release, until a frame exposed this many camera periods after the delay is in.
# With 0, one draw of 100 with ideal jaws (told 16 ms) left the jaws before the filter, inflated at
# the delay, had caught up.
FRAMES_TO_TELL = 1.0


def accept_tolerance(p: ControllerParams, options: ControllerOptions) -> float:
    """How far from y_d the slide's end accepts a bar at rest (the settle rule's band): with the
    integral action a bar at rest above the goal is still on its way, so only well inside the
    tolerance (the filter's y is good to a few tenths of a mm)."""
    return p.goal_tolerance * (SETTLE_ACCEPT_FRACTION if options.slide_integral else 1.0)


@dataclass
class Run:
    """What one regrasp remembers between steps."""

    y_goal: float
    offset: float
    t_start: float
    y_start: float = math.nan
    y_catch: float = math.nan
    toss: EnergyToss | None = None
    open_loop_time: float = 0.0
    t_release: float = math.nan
    catch_armed: bool = False
    rest_since: float = math.nan
    clqr: clqr_mod.ClippedLqr | None = None
    filter: BarStateFilter | None = None
    integral: float = 0.0  # of y - y_d over the slide's rest periods, m s
    rest_y: float = math.nan  # filtered y when the bar was last seen moving (settle rule)
    clamped_at_rest: bool = False  # the filter has pinned the bar at rest under a clamp
    rise: RiseMonitor = field(default_factory=RiseMonitor)  # stall watch of the energy pumping
    last_accel: float = 0.0  # the law's (14) last command, m/s^2
    # recovery (core/toss_plan.py): the catch points still to toss to (the last one is y'_d), the
    # tosses so far, the learned toss efficiency
    y_final_catch: float = math.nan
    plan: list[float] = field(default_factory=list)
    tosses: list[TossRecord] = field(default_factory=list)
    efficiency: TossEfficiency = field(default_factory=TossEfficiency)
    t_toss: float = math.nan  # start of the current toss
    toss_target: float = math.nan  # its catch point
    speed_cap: float = math.inf  # the gripper speed at which a toss was seen to stall, m/s
    refusal: str = ""  # why the last re-toss plan was refused
    toss_aim: float = math.nan  # the catch point its energy goal was computed for
    # online estimates (core/online_estimation.py)
    slide_est: SlideEstimator | None = None
    slip_est: SlipOnsetEstimator | None = None
    slid: bool = False  # the bar was seen sliding in this slide
    rest_ref: float = math.nan  # y at the start of the slide (slip onset watch)
    rest_stamp: float = math.nan  # last sample stamp at which the bar was still at rest
    last_sample: float = -math.inf  # stamp of the last camera sample fed to the estimators
    first_slide_estimate: Estimate = UNKNOWN  # nu/m when the first sliding segment ended
    fast: FastRun | None = None  # controller.mode fast
    # a late, inexact arm (predict_arm, release_on_braking, resume_slide)
    arm: ArmObserver | None = None  # the arm's fitted delay and gain
    separated: bool = True  # the jaws have opened after the release
    v_raw: float = math.nan  # measured gripper speed of the last period (m.gripper_velocity is
    # the predicted one with predict_arm)
    a_raw: float = 0.0  # measured gripper acceleration over the last period
    t_separated: float = math.nan  # when the state filter first had the bar released
    # the relative speed the bar gains over gripper.jaw_delay if the jaws open at once (m/s)
    release_dv: float = 0.0
    release_open: bool = False  # the filter was told the jaws are open by now
    resumes: int = 0  # slides resumed after a hold short of the goal
    # learn_clamp: how far below y_d the goal clamp aims, m (negative: above), from where the
    # earlier clamps of this regrasp left the bar
    clamp_correction: float = 0.0
    # the camera's last valid sample as it came (stamp, y): what measured_hold judges on
    sample: tuple[float, float] = (-math.inf, math.nan)
    hold_entry: float = math.nan  # when the current hold's clamp was commanded
    hold_samples: list[float] = field(default_factory=list)  # y of its samples after the clamp
    hold_last: float = -math.inf  # stamp of the last of them
    # stepped_approach: the current pulse (its start, length, and the measured y it fell from) and
    # the learned t0 of the pulses
    pulse_start: float = math.nan
    pulse_length: float = math.nan
    pulse_from: float = math.nan
    pulse_t0: float = 0.0
    pulse_fits: int = 0  # the pulses t0 is the mean of
    stepping: bool = False  # this slide resumes from a hold short of the goal
    pulse_pending: bool = False  # a pulse ended in a clamp whose hold has not measured it yet
    hold_after_pulse: bool = False  # the current hold follows a pulse

    def energy_toss(self) -> EnergyToss:
        if self.toss is None:
            raise RuntimeError("no toss was planned for this regrasp")
        return self.toss

    def release_slack(self, t: float, newest_stamp: float, jaw_delay: float, frame: float) -> float:
        """How long the bar may have moved ahead of the state filter, s: since the release, while
        no camera frame exposed after gripper.jaw_delay has come in."""
        if jaw_delay <= 0.0 or math.isnan(self.t_separated):
            return 0.0
        if newest_stamp >= self.t_separated + jaw_delay + FRAMES_TO_TELL * frame:
            return 0.0  # frames since the jaws opened: the filter (inflated then) has been told
        return max(t - self.t_separated, 0.0)

    def lqr(self) -> clqr_mod.ClippedLqr:
        if self.clqr is None:
            raise RuntimeError("no cLQR was set up for this regrasp")
        return self.clqr


class Switcher(Protocol):
    """What a phase may ask of the combined controller (state_machine.RegraspController)."""

    p: ControllerParams
    options: ControllerOptions

    @property
    def phase(self) -> Phase: ...

    def time_in_phase(self, m: Measurement) -> float: ...

    def enter(self, m: Measurement, target: Phase, reason: str) -> Command:
        """Switch to `target` and let its controller command this period."""
        ...

    def go(self, t: float, target: Phase, reason: str) -> None: ...

    def finish(self, t: float, target: Phase, reason: str) -> None: ...

    def abort_now(self, m: Measurement, reason: str) -> Command: ...

    def command(
        self,
        m: Measurement | None,
        accel: float,
        normal_force: float,
        friction_force: float,
        *,
        clipped: bool = False,
        energy: float | None = None,
        reason: str = "",
    ) -> Command: ...

    def held_command(self, a: float, m: Measurement, run: Run) -> Command: ...

    def safe_hold_command(
        self, m: Measurement | None = None, reason: str = "", floor: float = 0.0
    ) -> Command: ...

    def hold_force(self, accel: float, floor: float = 0.0) -> float: ...

    def brake_accel(self, v_w: float) -> float: ...

    def clamp_stop_distance(self, y_dot: float) -> float: ...

    def tosses_left(self, run: Run) -> int: ...

    def retoss(self, run: Run, m: Measurement, why: str) -> Command | None:
        """Toss again from where the bar is (recovery), or None when no toss is left or can."""
        ...

    def after_catch(self, run: Run, m: Measurement) -> Command | None:
        """At the end of the catch clamp: the next toss, a re-toss, an abort, or None (slide)."""
        ...

    def nu_m_trusted(self) -> float | None: ...


class PhaseController(abc.ABC):
    """One phase: the command of this period, and the hand-over when the phase's exit rule holds."""

    phase: Phase

    @abc.abstractmethod
    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        """The command for measurement m (after ctl.enter, the next phase's)."""


class Impulse(PhaseController):
    """The impulse delta of eq. (18) for energy.impulse_duration; the open-loop toss instead
    accelerates at controller.open_loop_accel until its release velocity."""

    phase = Phase.IMPULSE

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        elapsed = ctl.time_in_phase(m)
        if ctl.options.open_loop_toss:
            left = run.open_loop_time - elapsed
            if left <= TIME_SLACK:
                return ctl.enter(m, Phase.RELEASE_BRAKE, "open-loop toss time elapsed: release")
            # the last period gets the fraction of the acceleration that ends the toss on time
            frac = min(1.0, left / p.control_period)
            return ctl.held_command(p.open_loop_accel * frac, m, run)
        if elapsed >= p.impulse_duration - TIME_SLACK:
            if not ctl.options.impulse_until_moving:
                return ctl.enter(m, Phase.ENERGY_PUMPING, f"impulse of {p.impulse_duration} s done")
            v_kick = IMPULSE_ANSWER_SHARE * impulse_velocity(p.delta, p.impulse_duration)
            if m.gripper_velocity >= v_kick:
                return ctl.enter(
                    m,
                    Phase.ENERGY_PUMPING,
                    f"impulse done after {elapsed:.3f} s: the gripper rises at "
                    f"{m.gripper_velocity:.4f} m/s",
                )
            if m.t - run.t_toss > p.max_toss_time:
                return ctl.abort_now(
                    m,
                    f"the gripper did not rise under the impulse in energy.max_duration "
                    f"{p.max_toss_time} s (y_w_dot = {m.gripper_velocity:.4f} m/s)",
                )
            # the arm has not answered yet (a command cycle or delay longer than the impulse)
            return ctl.held_command(impulse(p.delta), m, run)
        return ctl.held_command(run.energy_toss().accel(elapsed, m.gripper_velocity), m, run)


class EnergyPumping(PhaseController):
    """The energy law (14) until E reaches E'_d: release. A rise that stalls within
    energy.stall_band of E'_d releases too; one that stalls further off, or a toss past
    energy.max_duration, aborts (the arm cannot give the toss its energy)."""

    phase = Phase.ENERGY_PUMPING

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p, toss, v = ctl.p, run.energy_toss(), m.gripper_velocity
        if toss.reached(v):
            return ctl.enter(
                m,
                Phase.RELEASE_BRAKE,
                f"E reached E'_d within {p.release_tolerance:g} of the gap "
                f"at y_w_dot = {v:.4f} m/s: release",
            )
        # the stall watch reads the measured speed: the predicted one (predict_arm) dips when a
        # command leaves the arm's fitted delay before its lag has let it act in full
        v_rise = run.v_raw if run.arm is not None and math.isfinite(run.v_raw) else v
        if ctl.options.release_on_stall and run.rise.update(m.t, v_rise):
            gap = toss.gap_fraction(v)
            if gap <= p.stall_band:
                # Near E'_d (14) asks for ever less: a flat or falling rise there is the asymptote
                # or the arm at its limits; the bar has all but `gap` of the energy, and lambda
                # takes it.
                return ctl.enter(
                    m,
                    Phase.RELEASE_BRAKE,
                    f"the gripper's rise stalled at y_w_dot = "
                    f"{v:.4f} m/s (peak {run.rise.peak_velocity:.4f}) "
                    f"with E {gap:.2%} short of E'_d, within energy.stall_band: release",
                )
            if run.rise.dropped or run.last_accel > STALL_ACCEL:
                if ctl.options.retoss and ctl.tosses_left(run) >= 1 and gap < 1.0:
                    # cut short: release what the arm gave; the catch lands short and the
                    # next toss, planned at the efficiency learned from this one, goes on
                    run.tosses[-1].cut_short = f"rise stalled with E {gap:.1%} short of E'_d"
                    # the arm's speed there is its limit now: the next tosses plan below it
                    run.speed_cap = min(run.speed_cap, max(run.rise.peak_velocity, 0.0))
                    return ctl.enter(
                        m,
                        Phase.RELEASE_BRAKE,
                        f"toss cut short: the gripper's rise stalled at y_w_dot = "
                        f"{v:.4f} m/s with E {gap:.1%} short of E'_d "
                        f"(joint limits or reach?): release, re-toss from the catch",
                    )
                return ctl.abort_now(
                    m,
                    f"the arm cannot give the toss its energy: the gripper's rise "
                    f"stalled at y_w_dot = {v:.4f} m/s with E "
                    f"{gap:.1%} short of E'_d (joint limits or reach?)",
                )
        if m.t - run.t_toss > p.max_toss_time:
            return ctl.abort_now(
                m,
                f"energy pumping did not reach E'_d in energy.max_duration {p.max_toss_time} s",
            )
        a = toss.accel(math.inf, v)
        run.last_accel = a
        return ctl.held_command(a, m, run)


class Flight(PhaseController):
    """The bar in flight: the jaws open to f_min / nu, the arm brakes to rest (RELEASE_BRAKE, then
    FREE_FLIGHT once at rest), until the catch rule (the apex) holds."""

    def __init__(self, phase: Phase):
        self.phase = phase

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        if math.isnan(run.t_release):
            run.t_release = m.t
            if run.tosses:
                run.tosses[-1].t_release = m.t
            run.separated = not ctl.options.release_on_braking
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
        if not run.separated:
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
                run.separated = True
            else:
                held = max(run.a_raw, run.last_accel, 0.0)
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
        new_sample = m.object_valid and m.object_stamp > run.t_release
        reason = ""
        rec = run.tosses[-1] if run.tosses else None
        if new_sample and rec is not None and not m.y <= rec.y_apex:
            rec.y_apex = m.y
        if new_sample:
            reason = Flight.apex_reason(ctl, run, m) or Flight.bar_end_reason(ctl, run, m)
        if not reason and m.t - run.t_release > p.max_flight_time:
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
            run.catch_armed = True
        if not run.catch_armed:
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
        ahead += max(run.release_dv, 0.0) * slack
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
            down += max(-run.release_dv, 0.0) * slack
            if m.y - down <= p.end_margin:
                return f"bar near its top end in the jaws (y = {m.y:.4f} m): catch now"
        return ""


class Catch(PhaseController):
    """The clamp of the catch: catch.normal_force (at least the no-slip force) for
    catch.clamp_duration while the arm brakes, then the slide."""

    phase = Phase.CATCH

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        run.stepping = False  # the slide after a catch is the cLQR's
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


class Slide(PhaseController):
    """The clipped LQR (28) slides the bar onto y_d (with the project's integral action, latency
    prediction and goal clamp where the variant has them), until the settle rule holds it."""

    phase = Phase.SLIDE

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p, opts = ctl.p, ctl.options
        if opts.stepped_approach and run.stepping:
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
                run.integral += (y - run.y_goal) * p.control_period
            f = max(f - p.integral_gain * run.integral, p.f_min)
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
            run.clqr = dataclasses.replace(lqr, nu=nu_eff, mu=max(nu_eff, p.mu * nu_eff / p.nu))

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
        aim = run.y_goal - run.clamp_correction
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
        fall = pulse_fall(p)
        entry = m.t - ctl.time_in_phase(m)
        if entry != run.pulse_start:
            run.pulse_start, run.pulse_from = entry, m.y
            # aimed PULSE_AIM_ABOVE goal tolerances above y_d: a pulse that falls long by the
            # jaws' bus cycle is still on the goal, one that falls short is followed by another
            d = max(m.y - run.y_goal - PULSE_AIM_ABOVE * p.goal_tolerance, 0.0)
            run.pulse_length = max(run.pulse_t0, 0.0) + math.sqrt(2.0 * d / fall)
        if ctl.time_in_phase(m) >= run.pulse_length - TIME_SLACK:
            run.pulse_pending = True
            return ctl.enter(
                m,
                Phase.HOLD,
                f"pulse of {run.pulse_length * 1e3:.1f} ms from "
                f"{(run.pulse_from - run.y_goal) * 1e3:+.2f} mm: clamp, firm static hold",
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
        at_rest = not math.isnan(run.rest_since)
        if at_rest and abs(error) <= p.hold_tolerance and abs(m.y_dot) <= p.rest_speed:
            return ctl.enter(
                m,
                Phase.HOLD,
                f"in the band at y = {m.y:.4f} m, error {error * 1e3:+.2f} mm <= "
                f"supervision.hold_tolerance: firm static hold",
            )
        if at_rest and m.t - run.rest_since >= p.settle_time - TIME_SLACK:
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
        """Since when the bar is at rest (run.rest_since; nan: moving). With the filter: its y
        has not drifted more than rest_speed * settle_time since then (its instantaneous y_dot is
        too noisy for a threshold near epsilon); without: |y_dot| <= rest_speed."""
        p = ctl.p
        if run.filter is not None:
            if math.isnan(run.rest_since) or abs(m.y - run.rest_y) > p.rest_speed * p.settle_time:
                run.rest_since, run.rest_y = m.t, m.y
        elif abs(m.y_dot) <= p.rest_speed:
            if math.isnan(run.rest_since):
                run.rest_since = m.t
        else:
            run.rest_since = math.nan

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


class Hold(PhaseController):
    """The firm static hold: the safe hold's clamp (with the catch's clamp where the variant has the
    goal clamp) for supervision.hold_time, then DONE; a bar that moves off the goal aborts.

    With measured_hold the hold judges on the camera's samples exposed after the clamp (their
    median, once HOLD_SAMPLES are in) instead of the filter's prediction, and restarts the filter
    there before the slide resumes or the bar is tossed again."""

    phase = Phase.HOLD

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        measured = ctl.options.measured_hold
        after_pulse = False
        if measured:
            y_held = self.measured_y(ctl, run, m)
            if y_held is None:  # not seen at rest under the clamp yet: hold on
                return ctl.safe_hold_command(m, floor=self._floor(ctl))
            if run.filter is not None:
                run.filter.start(run.hold_last, y_held, 0.0)
            m = dataclasses.replace(m, y=y_held, y_dot=0.0)
            after_pulse = run.hold_after_pulse  # the error is the pulse's, not a clamp's bias
            if run.pulse_pending:
                learn_pulse(ctl, run, run.pulse_from - y_held)
        error = m.y - run.y_goal
        # stopped short above the goal is not a fault when the slide may resume from there
        short = ctl.options.resume_slide and run.resumes < MAX_RESUMES and error > 0.0
        if abs(error) > p.goal_tolerance and not short:
            return self.moved(ctl, run, m, error, after_pulse)
        if ctl.time_in_phase(m) >= p.hold_time - TIME_SLACK:
            return self.held(ctl, run, m, error, after_pulse)
        return ctl.safe_hold_command(m, floor=self._floor(ctl))

    @staticmethod
    def moved(ctl: Switcher, run: Run, m: Measurement, error: float, after_pulse: bool) -> Command:
        """The bar moved off the goal during the hold: below it a re-toss (learning the clamp's
        bias unless a pulse put it there), else the safe hold."""
        if error < 0.0:
            if not after_pulse:
                learn_clamp(ctl, run, error)
            redo = ctl.retoss(
                run, m, f"bar moved during the hold to y = {m.y:.4f} m, below the goal"
            )
            if redo is not None:
                return redo
        return ctl.abort_now(
            m, f"bar moved during the hold to y = {m.y:.4f} m (error {error * 1e3:+.2f} mm)"
        )

    @staticmethod
    def held(ctl: Switcher, run: Run, m: Measurement, error: float, after_pulse: bool) -> Command:
        """supervision.hold_time held: short above the goal the slide resumes (resume_slide),
        beyond the goal tolerance the safe hold, else DONE."""
        p = ctl.p
        measured = ctl.options.measured_hold
        if (
            ctl.options.resume_slide
            and error > RESUME_FRACTION * p.goal_tolerance
            and run.resumes < MAX_RESUMES
            and (run.clamped_at_rest or measured)
        ):
            # stopped short of the goal (an early clamp): the slide goes on from here
            if not after_pulse:
                learn_clamp(ctl, run, error)
            run.resumes += 1
            run.stepping = True
            run.rest_since = math.nan
            run.integral = 0.0
            return ctl.enter(m, Phase.SLIDE, f"held {error * 1e3:+.2f} mm above the goal: slide on")
        if abs(error) > p.goal_tolerance:  # short above it, and the slide cannot go on
            return ctl.abort_now(
                m,
                f"held at y = {m.y:.4f} m, {error * 1e3:+.2f} mm off the goal, beyond "
                f"supervision.goal_tolerance (slides resumed: {run.resumes})",
            )
        ctl.finish(m.t, Phase.DONE, f"regrasp done at y = {m.y:.4f} m, error {error * 1e3:+.2f} mm")
        return ctl.safe_hold_command(m)

    @staticmethod
    def _floor(ctl: Switcher) -> float:
        # the clamp of the catch: stops a bar still sliding within a fraction of a millimetre
        return ctl.p.catch_force if ctl.options.goal_clamp else 0.0

    @staticmethod
    def measured_y(ctl: Switcher, run: Run, m: Measurement) -> float | None:
        """The median y of the camera samples exposed HOLD_SETTLE or more after this hold's
        clamp, once HOLD_SAMPLES are in (one false detection among them is outvoted); None
        before."""
        entry = m.t - ctl.time_in_phase(m)
        if entry != run.hold_entry:  # a new hold
            run.hold_entry, run.hold_samples, run.hold_last = entry, [], -math.inf
            run.hold_after_pulse = run.pulse_pending
        stamp, y = run.sample
        if stamp >= entry + HOLD_SETTLE and stamp > run.hold_last and math.isfinite(y):
            run.hold_samples.append(y)
            run.hold_last = stamp
        if len(run.hold_samples) < HOLD_SAMPLES:
            return None
        return statistics.median(run.hold_samples)


def pulse_fall(p: ControllerParams) -> float:
    """The nominal fall of the bar in the open jaws of a pulse (f_N = f_min / nu), m/s^2."""
    return G - p.f_min / p.mass


def learn_pulse(ctl: Switcher, run: Run, fell: float) -> None:
    """stepped_approach: the pulse of length T let the bar fall `fell` (measured at rest before
    and after): t0 = T - sqrt(2 fell / a) for the next pulse; a pulse too short to move the bar
    says t0 >= T."""
    T = run.pulse_length
    fall = pulse_fall(ctl.p)
    if fell > PULSE_MIN_FALL:  # t0 the mean of the pulses' (jaw hysteresis, friction ripple)
        run.pulse_fits += 1
        run.pulse_t0 += (T - math.sqrt(2.0 * fell / fall) - run.pulse_t0) / run.pulse_fits
    else:
        run.pulse_t0 = max(run.pulse_t0, T)
    run.pulse_pending = False  # learned once per pulse


def learn_clamp(ctl: Switcher, run: Run, error: float) -> None:
    """learn_clamp: a clamp left the bar `error` off y_d (held short: > 0; passed it: < 0); the
    next goal clamp of this regrasp aims that much further on (within MAX_CLAMP_CORRECTION
    goal tolerances), as the stop's bias (jaw lag, deadband, a friction error) repeats."""
    bound = MAX_CLAMP_CORRECTION * ctl.p.goal_tolerance
    if not ctl.options.learn_clamp or not abs(error) <= bound:
        return  # a far miss is no clamp's bias (an early stop in a fast slide, a lost catch)
    run.clamp_correction = max(-bound, min(bound, run.clamp_correction + error))


def phase_controllers() -> dict[Phase, PhaseController]:
    """The active phases and their controllers (IDLE, DONE and ABORT are the safe hold)."""
    handlers: list[PhaseController] = [
        Impulse(),
        EnergyPumping(),
        Flight(Phase.RELEASE_BRAKE),
        Flight(Phase.FREE_FLIGHT),
        Catch(),
        Slide(),
        Hold(),
    ]
    return {h.phase: h for h in handlers}


__all__ = [
    "Run",
    "Switcher",
    "PhaseController",
    "Impulse",
    "EnergyPumping",
    "Flight",
    "Catch",
    "Slide",
    "Hold",
    "phase_controllers",
    "accept_tolerance",
    "pulse_fall",
    "GRIPPER_REST_SPEED",
]
