"""The toss's phases (Section 4.3): IMPULSE, the impulse delta (18) for energy.impulse_duration
(or the open-loop toss), and ENERGY_PUMPING, the energy law (14) until E reaches E'_d (or the rise
stalls near it), then the release."""

from __future__ import annotations

import math

from regrasp_control.core.energy import (
    STALL_ACCEL,
    impulse,
    impulse_velocity,
)
from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.phases import (
    TIME_SLACK,
    PhaseController,
    Run,
    Switcher,
)

# impulse_until_moving: the impulse ends once the gripper rises at this share of the speed it gives
# an ideal arm (an ideal arm's answer after energy.impulse_duration, whatever its gain error), more
# than it did when the toss began (a re-toss starts while the catch's motion dies out).
IMPULSE_ANSWER_SHARE = 0.5


class Impulse(PhaseController):
    """The impulse delta of eq. (18) for energy.impulse_duration; the open-loop toss instead
    accelerates at controller.open_loop_accel until its release velocity."""

    phase = Phase.IMPULSE

    def command(self, ctl: Switcher, run: Run, m: Measurement) -> Command:
        p = ctl.p
        elapsed = ctl.time_in_phase(m)
        if ctl.options.open_loop_toss:
            left = run.toss.open_loop_time - elapsed
            if left <= TIME_SLACK:
                return ctl.enter(m, Phase.RELEASE_BRAKE, "open-loop toss time elapsed: release")
            # the last period gets the fraction of the acceleration that ends the toss on time
            frac = min(1.0, left / p.control_period)
            return ctl.held_command(p.open_loop_accel * frac, m, run)
        if elapsed >= p.impulse_duration - TIME_SLACK:
            if not ctl.options.impulse_until_moving:
                return ctl.enter(m, Phase.ENERGY_PUMPING, f"impulse of {p.impulse_duration} s done")
            v_kick = IMPULSE_ANSWER_SHARE * impulse_velocity(p.delta, p.impulse_duration)
            if m.gripper_velocity - max(run.toss.v_start, 0.0) >= v_kick:
                return ctl.enter(
                    m,
                    Phase.ENERGY_PUMPING,
                    f"impulse done after {elapsed:.3f} s: the gripper rises at "
                    f"{m.gripper_velocity:.4f} m/s",
                )
            if m.t - run.toss.t_start > p.max_toss_time:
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
        if ctl.options.release_on_stall and run.toss.rise.update(m.t, v_rise):
            gap = toss.gap_fraction(v)
            if gap <= p.stall_band:
                # Near E'_d (14) asks for ever less: a flat or falling rise there is the asymptote
                # or the arm at its limits; the bar has all but `gap` of the energy, and lambda
                # takes it.
                return ctl.enter(
                    m,
                    Phase.RELEASE_BRAKE,
                    f"the gripper's rise stalled at y_w_dot = "
                    f"{v:.4f} m/s (peak {run.toss.rise.peak_velocity:.4f}) "
                    f"with E {gap:.2%} short of E'_d, within energy.stall_band: release",
                )
            if run.toss.rise.dropped or run.toss.last_accel > STALL_ACCEL:
                if ctl.options.retoss and ctl.tosses_left(run) >= 1 and gap < 1.0:
                    # cut short: release what the arm gave; the catch lands short and the
                    # next toss, planned at the efficiency learned from this one, goes on
                    rec = run.recovery
                    rec.tosses[-1].cut_short = f"rise stalled with E {gap:.1%} short of E'_d"
                    # the arm's speed there is its limit now: the next tosses plan below it
                    rec.speed_cap = min(rec.speed_cap, max(run.toss.rise.peak_velocity, 0.0))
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
        if m.t - run.toss.t_start > p.max_toss_time:
            return ctl.abort_now(
                m,
                f"energy pumping did not reach E'_d in energy.max_duration {p.max_toss_time} s",
            )
        a = toss.accel(math.inf, v)
        run.toss.last_accel = a
        return ctl.held_command(a, m, run)
