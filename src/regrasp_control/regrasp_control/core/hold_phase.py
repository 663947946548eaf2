"""HOLD (Section 4.3): the firm static hold for supervision.hold_time, then DONE; what the hold
measures teaches the goal clamp and the pulses (learn_clamp, learn_pulse)."""

from __future__ import annotations

import dataclasses
import math
import statistics

from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.phases import (
    TIME_SLACK,
    HoldState,
    PhaseController,
    Run,
    Switcher,
)
from regrasp_control.core.slide_phase import pulse_fall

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
PULSE_MIN_FALL = 2e-4


class Hold(PhaseController):
    """The firm static hold: the safe hold's clamp (with the catch's clamp where the variant has the
    goal clamp) for supervision.hold_time, then DONE; a bar that moves off the goal aborts.

    With measured_hold the hold judges on the camera's samples exposed after the clamp (their
    median, once HOLD_SAMPLES are in) instead of the filter's prediction, and restarts the filter
    there before the slide resumes or the bar is tossed again."""

    phase = Phase.HOLD

    def on_enter(self, ctl: Switcher, run: Run, m: Measurement) -> None:
        """A new hold: its measurement starts from the clamp commanded now."""
        run.hold = HoldState(entry=m.t, after_pulse=run.pulse.pending)

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        measured = ctl.options.measured_hold
        after_pulse = False
        if measured:
            y_held = self.measured_y(ctl, run, m)
            if y_held is None:  # not seen at rest under the clamp yet: hold on
                return ctl.safe_hold_command(m, floor=self._floor(ctl))
            if run.filter is not None:
                run.filter.start(run.hold.last, y_held, 0.0)
            m = dataclasses.replace(m, y=y_held, y_dot=0.0)
            after_pulse = run.hold.after_pulse  # the error is the pulse's, not a clamp's bias
            if run.pulse.pending:
                learn_pulse(ctl, run, run.pulse.from_y - y_held)
        error = m.y - run.y_goal
        # stopped short above the goal is not a fault when the slide may resume from there
        short = ctl.options.resume_slide and run.slide.resumes < MAX_RESUMES and error > 0.0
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
            and run.slide.resumes < MAX_RESUMES
            and (run.slide.clamped_at_rest or measured)
        ):
            # stopped short of the goal (an early clamp): the slide goes on from here
            if not after_pulse:
                learn_clamp(ctl, run, error)
            run.slide.resumes += 1
            run.slide.stepping = True
            run.slide.rest_since = math.nan
            run.slide.integral = 0.0
            return ctl.enter(m, Phase.SLIDE, f"held {error * 1e3:+.2f} mm above the goal: slide on")
        if abs(error) > p.goal_tolerance:  # short above it, and the slide cannot go on
            return ctl.abort_now(
                m,
                f"held at y = {m.y:.4f} m, {error * 1e3:+.2f} mm off the goal, beyond "
                f"supervision.goal_tolerance (slides resumed: {run.slide.resumes})",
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
        stamp, y = run.sample
        if stamp >= run.hold.entry + HOLD_SETTLE and stamp > run.hold.last and math.isfinite(y):
            run.hold.samples.append(y)
            run.hold.last = stamp
        if len(run.hold.samples) < HOLD_SAMPLES:
            return None
        return statistics.median(run.hold.samples)


def learn_pulse(ctl: Switcher, run: Run, fell: float) -> None:
    """stepped_approach: the pulse of length T let the bar fall `fell` (measured at rest before
    and after): t0 = T - sqrt(2 fell / a) for the next pulse; a pulse that fell less than
    PULSE_MIN_FALL (within the holds' noise) says only that t0 >= T - sqrt(2 PULSE_MIN_FALL / a)."""
    T = run.pulse.length
    fall = pulse_fall(ctl.p)
    if fell > PULSE_MIN_FALL:  # t0 the mean of the pulses' (jaw hysteresis, friction ripple)
        run.pulse.fits += 1
        run.pulse.t0 += (T - math.sqrt(2.0 * fell / fall) - run.pulse.t0) / run.pulse.fits
    else:
        run.pulse.t0 = max(run.pulse.t0, T - math.sqrt(2.0 * PULSE_MIN_FALL / fall))
    run.pulse.pending = False  # learned once per pulse


def learn_clamp(ctl: Switcher, run: Run, error: float) -> None:
    """learn_clamp: a clamp left the bar `error` off y_d (held short: > 0; passed it: < 0); the
    next goal clamp of this regrasp aims that much further on (within MAX_CLAMP_CORRECTION
    goal tolerances), as the stop's bias (jaw lag, deadband, a friction error) repeats."""
    bound = MAX_CLAMP_CORRECTION * ctl.p.goal_tolerance
    if not ctl.options.learn_clamp or not abs(error) <= bound:
        return  # a far miss is no clamp's bias (an early stop in a fast slide, a lost catch)
    run.slide.clamp_correction = max(-bound, min(bound, run.slide.clamp_correction + error))
