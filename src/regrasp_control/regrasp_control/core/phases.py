"""What the regrasp's phases (Section 4.3) share: the run's memory (`Run`), what a phase may ask of
the combined controller (`Switcher`) and the interface every phase implements (`PhaseController`).

A phase's controller, given the run's memory and the measurement of this period, returns the
Command and, when its exit condition holds, hands over to the next phase through the combined
controller (`ctl.enter`, by the transition table of core/transitions.py). The combined controller
(state_machine.RegraspController) owns time, transitions, faults and the safe hold; the phases own
only their own law and exit rule, one module each:

    IMPULSE, ENERGY_PUMPING   core/toss_phases.py    the impulse (18), the energy law (14)
    RELEASE_BRAKE, FREE_FLIGHT, CATCH
                              core/flight_phases.py  the jaws open, the arm brakes; the apex catch
    SLIDE                     core/slide_phase.py    the clipped LQR (28) onto y_d
    HOLD                      core/hold_phase.py     the firm static hold, then DONE
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from regrasp_common.variants import ControllerOptions
from regrasp_control.core import clqr as clqr_mod
from regrasp_control.core.arm_observer import ArmObserver
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.energy import (
    EnergyToss,
    RiseMonitor,
)
from regrasp_control.core.estimator import OUTLIER_GATE, BarStateFilter
from regrasp_control.core.messages import GRIPPER_REST_SPEED, Command, Measurement, Phase
from regrasp_control.core.online_estimation import (
    UNKNOWN,
    Estimate,
    SlideEstimator,
    SlipOnsetEstimator,
)
from regrasp_control.core.toss_plan import TossEfficiency, TossRecord

if TYPE_CHECKING:
    from regrasp_control.core.fast_run import FastRun

# Floating-point slack on phase durations that are whole control periods.
TIME_SLACK = 1e-9
# With the integral action the settle rule holds a bar at rest only within this fraction of the goal
# tolerance (further up the integral keeps lowering f until it slides on).
SETTLE_ACCEPT_FRACTION = 0.5
# gripper.jaw_delay's release: jaws faster than the controller is told let the bar go before the
# state filter does. The end rules allow for what the bar would have gained (Run.release_dv) over
# the time since the release, until a frame exposed this many camera periods after the delay is in
# (without it a bar let go early can leave the jaws before the filter has caught up).
FRAMES_TO_TELL = 1.0


def accept_tolerance(p: ControllerParams, options: ControllerOptions) -> float:
    """How far from y_d the slide's end accepts a bar at rest (the settle rule's band): with the
    integral action a bar at rest above the goal is still on its way, so only well inside the
    tolerance (the filter's y is good to a few tenths of a mm)."""
    return p.goal_tolerance * (SETTLE_ACCEPT_FRACTION if options.slide_integral else 1.0)


@dataclass(slots=True)
class TossState:
    """The toss under way (core/tossing.py starts one, core/toss_phases.py runs it)."""

    law: EnergyToss | None = None  # its energy goal and law (14)
    open_loop_time: float = 0.0  # the open-loop variant's push, s
    rise: RiseMonitor = field(default_factory=RiseMonitor)  # stall watch of the energy pumping
    last_accel: float = 0.0  # the law's (14) last command, m/s^2
    t_start: float = math.nan
    v_start: float = 0.0  # the gripper's speed when it began (the catch's motion dying out), m/s
    target: float = math.nan  # its catch point
    aim: float = math.nan  # the catch point its energy goal was computed for


@dataclass(slots=True)
class Recovery:
    """The tosses of this regrasp and what they taught (core/toss_plan.py): the catch points still
    to toss to (the last one is y'_d), the tosses so far, the learned toss efficiency."""

    y_final_catch: float = math.nan
    plan: list[float] = field(default_factory=list)
    tosses: list[TossRecord] = field(default_factory=list)
    efficiency: TossEfficiency = field(default_factory=TossEfficiency)
    speed_cap: float = math.inf  # the gripper speed at which a toss was seen to stall, m/s
    refusal: str = ""  # why the last re-toss plan was refused


@dataclass(slots=True)
class FlightState:
    """The release and the flight (core/flight_phases.py)."""

    t_release: float = math.nan
    catch_armed: bool = False
    separated: bool = True  # the jaws have opened after the release
    t_separated: float = math.nan  # when the state filter first had the bar released
    # the relative speed the bar gains over gripper.jaw_delay if the jaws open at once (m/s)
    release_dv: float = 0.0
    release_open: bool = False  # the filter was told the jaws are open by now


@dataclass(slots=True)
class SlideState:
    """The slide onto y_d (core/slide_phase.py) and its resumes after a hold short of it."""

    clqr: clqr_mod.ClippedLqr | None = None
    integral: float = 0.0  # of y - y_d over the slide's rest periods, m s
    rest_since: float = math.nan
    rest_y: float = math.nan  # filtered y when the bar was last seen moving (settle rule)
    clamped_at_rest: bool = False  # the filter has pinned the bar at rest under a clamp
    resumes: int = 0  # slides resumed after a hold short of the goal
    # learn_clamp: how far below y_d the goal clamp aims, m (negative: above), from where the
    # earlier clamps of this regrasp left the bar
    clamp_correction: float = 0.0
    stepping: bool = False  # this slide resumes from a hold short of the goal (pulses)


@dataclass(slots=True)
class PulseState:
    """stepped_approach: the current pulse (its start, length, and the measured y it fell from)
    and the learned t0 of the pulses."""

    start: float = math.nan
    length: float = math.nan
    from_y: float = math.nan
    t0: float = 0.0
    fits: int = 0  # the pulses t0 is the mean of
    pending: bool = False  # a pulse ended in a clamp whose hold has not measured it yet


@dataclass(slots=True)
class HoldState:
    """The hold's measurement of where the clamp left the bar (core/hold_phase.py)."""

    entry: float = math.nan  # when the current hold's clamp was commanded
    samples: list[float] = field(default_factory=list)  # y of its samples after the clamp
    last: float = -math.inf  # stamp of the last of them
    after_pulse: bool = False  # the current hold follows a pulse


@dataclass(slots=True)
class EstimatorState:
    """The online nu/m and mu/m estimates and their inputs (core/estimator_inputs.py)."""

    slide: SlideEstimator | None = None
    slip: SlipOnsetEstimator | None = None
    slid: bool = False  # the bar was seen sliding in this slide
    rest_ref: float = math.nan  # y at the start of the slide (slip onset watch)
    rest_stamp: float = math.nan  # last sample stamp at which the bar was still at rest
    last_sample: float = -math.inf  # stamp of the last camera sample fed to the estimators
    first_slide: Estimate = UNKNOWN  # nu/m when the first sliding segment ended


@dataclass(slots=True)
class Run:
    """What one regrasp remembers between steps: its goal and start, the state filter, and one
    record per phase (or concern) that the phase's module owns."""

    y_goal: float
    offset: float
    t_start: float
    y_start: float = math.nan
    y_catch: float = math.nan
    filter: BarStateFilter | None = None
    toss: TossState = field(default_factory=TossState)
    recovery: Recovery = field(default_factory=Recovery)
    flight: FlightState = field(default_factory=FlightState)
    slide: SlideState = field(default_factory=SlideState)
    pulse: PulseState = field(default_factory=PulseState)
    hold: HoldState = field(default_factory=HoldState)
    estimates: EstimatorState = field(default_factory=EstimatorState)
    fast: FastRun | None = None  # controller.mode fast
    # a late, inexact arm (predict_arm, release_on_braking, resume_slide)
    arm: ArmObserver | None = None  # the arm's fitted delay and gain
    v_raw: float = math.nan  # measured gripper speed of the last period (m.gripper_velocity is
    # the predicted one with predict_arm)
    a_raw: float = 0.0  # measured gripper acceleration over the last period
    # the camera's last valid sample as it came (stamp, y): what measured_hold judges on
    sample: tuple[float, float] = (-math.inf, math.nan)

    def energy_toss(self) -> EnergyToss:
        if self.toss.law is None:
            raise RuntimeError("no toss was planned for this regrasp")
        return self.toss.law

    def release_slack(self, t: float, newest_stamp: float, jaw_delay: float, frame: float) -> float:
        """How long the bar may have moved ahead of the state filter, s: since the release, while
        no camera frame exposed after gripper.jaw_delay has come in."""
        t_separated = self.flight.t_separated
        if jaw_delay <= 0.0 or math.isnan(t_separated):
            return 0.0
        if newest_stamp >= t_separated + jaw_delay + FRAMES_TO_TELL * frame:
            return 0.0  # frames since the jaws opened: the filter (inflated then) has been told
        return max(t - t_separated, 0.0)

    def lqr(self) -> clqr_mod.ClippedLqr:
        if self.slide.clqr is None:
            raise RuntimeError("no cLQR was set up for this regrasp")
        return self.slide.clqr


def start_run(
    p: ControllerParams,
    options: ControllerOptions,
    gains: tuple[float, float],
    m: Measurement,
    y_goal: float,
    offset: float,
    arm: bool,
) -> Run:
    """A regrasp's memory at its start from m: its estimators, the arm observer (predict_arm;
    `arm` False: the fast mode, which measures the arm itself), the state filter with the bar at
    rest in the jaws (filter_state), the cLQR of the goal, and the catch point y'_d = y_d + lambda
    kept inside the bar (near its end the offset shrinks)."""
    run = Run(y_goal=y_goal, offset=offset, t_start=m.t, y_start=m.y)
    run.recovery.efficiency.affine = options.learn_toss_loss
    run.estimates.slide = SlideEstimator(p.object_state_noise, p.nu / p.mass)
    run.estimates.slip = SlipOnsetEstimator()
    if options.predict_arm and arm:
        run.arm = ArmObserver(p.control_period)
        run.arm.reset(m.gripper_velocity)
        run.v_raw = m.gripper_velocity
    if options.filter_state:
        run.filter = filt = BarStateFilter(
            p.object_state_noise,
            p.filter_accel_noise,
            p.filter_bias_noise,
            gate=OUTLIER_GATE if options.reject_outliers else 0.0,
        )
        filt.start(m.object_stamp, m.y, 0.0)
        filt.set_input(m.t, 0.0)
    run.slide.clqr = clqr_mod.ClippedLqr(
        mass=p.mass,
        k1=gains[0],
        k2=gains[1],
        y_goal=y_goal,
        f_min=p.f_min,
        mu=p.mu,
        nu=p.nu,
        epsilon=p.epsilon,
        max_normal_force=p.max_normal_force,
    )
    run.y_catch = min(y_goal + offset, p.length - max(p.end_margin, 0.5 * (p.length - y_goal)))
    run.y_catch = max(run.y_catch, y_goal)
    run.recovery.y_final_catch = run.y_catch
    return run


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

    def on_enter(self, ctl: Switcher, run: Run, m: Measurement) -> None:
        """What the phase sets up as ctl.enter switches to it, before its first command (m: the
        measurement of that period). Nothing by default."""
        return None

    @abc.abstractmethod
    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        """The command for measurement m (after ctl.enter, the next phase's)."""


__all__ = [
    "Run",
    "Switcher",
    "PhaseController",
    "accept_tolerance",
    "start_run",
    "TIME_SLACK",
    "GRIPPER_REST_SPEED",
]
