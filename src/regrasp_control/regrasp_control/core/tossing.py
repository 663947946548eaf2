"""The tosses of a regrasp: the plan from where the bar is (core/toss_plan.py), each toss's start
(its aim, its energy goal and the law's gain), and what follows a catch or a rest below the goal:
the next toss of the plan, a re-toss, or the end.

The functions take the combined controller (`ctl`, phases.Switcher plus what a toss needs of it)
and the run; they start a toss by entering IMPULSE (core/transitions.py).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Protocol

from regrasp_common.variants import ControllerOptions
from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.energy import (
    EnergyToss,
    RiseMonitor,
    compensated_goal_energy,
    energy,
    goal_energy,
    release_velocity,
)
from regrasp_control.core.messages import Command, Measurement, Phase
from regrasp_control.core.phases import Run, accept_tolerance
from regrasp_control.core.toss_plan import (
    TossLimits,
    TossPlan,
    TossRecord,
    below_reach,
    plan_tosses,
    planned_rise,
)


class TossRules(Protocol):
    """What counting the tosses needs of the combined controller: its model and its variant."""

    @property
    def p(self) -> ControllerParams: ...

    @property
    def options(self) -> ControllerOptions: ...


class Tosser(TossRules, Protocol):
    """What the tosses need of the combined controller."""

    def enter(self, m: Measurement, target: Phase, reason: str) -> Command: ...

    def abort_now(self, m: Measurement, reason: str) -> Command: ...

    def nu_m_trusted(self) -> float | None: ...


def max_tosses(ctl: TossRules) -> int:
    """The tosses of a regrasp: recovery.max_tosses, one for a variant that does not re-toss."""
    return ctl.p.max_tosses if ctl.options.retoss else 1


def tosses_left(ctl: TossRules, run: Run) -> int:
    """The tosses this regrasp may still make."""
    return max_tosses(ctl) - len(run.recovery.tosses)


def toss_allowance(ctl: TossRules) -> str:
    """The tosses this controller may make, as its failure messages name them."""
    if not ctl.options.retoss:
        return "one toss: this variant does not toss again"
    return f"recovery.max_tosses {ctl.p.max_tosses}"


def flight_friction(ctl: Tosser) -> float:
    """The friction on the bar in flight, N (f_min through the nu/m estimate when trusted)."""
    p = ctl.p
    est = ctl.nu_m_trusted()
    return p.f_min if est is None else p.f_min * est / (p.nu / p.mass)


def toss_limits(ctl: Tosser, run: Run | None) -> TossLimits:
    """What one toss can do: the arm's speed (and the cap a cut-short toss found), its brake."""
    p = ctl.p
    return TossLimits(
        mass=p.mass,
        f_min=flight_friction(ctl),
        brake_accel=p.brake_accel,
        max_speed=min(p.max_speed, run.recovery.speed_cap if run else math.inf),
        speed_margin=p.speed_margin,
    )


def plan(ctl: Tosser, run: Run, y: float) -> TossPlan:
    """The tosses from y to the final catch point y'_d, within the tosses left."""
    if not ctl.options.retoss:  # the paper: one toss, whatever the arm can do
        return plan_tosses(
            y,
            run.recovery.y_final_catch,
            dataclasses.replace(toss_limits(ctl, run), max_speed=math.inf),
            1,
        )
    left = tosses_left(ctl, run)
    return plan_tosses(
        y, run.recovery.y_final_catch, toss_limits(ctl, run), left, run.recovery.efficiency.value
    )


def first_toss(ctl: Tosser, run: Run, m: Measurement) -> Command:
    """The regrasp's plan from the start, and its first toss (or the abort that names why no plan
    reaches the goal)."""
    first = plan(ctl, run, m.y)
    if first.refused:
        return ctl.abort_now(m, f"goal y_d = {run.y_goal:.4f} m cannot be reached: {first.reason}")
    run.recovery.plan = list(first.catches)
    return start_toss(ctl, run, m, "" if first.tosses == 1 else f"plan: {first.reason}; ")


def retoss(ctl: Tosser, run: Run, m: Measurement, why: str) -> Command | None:
    """Toss again from where the bar is, if tosses are left and a plan exists; None if not."""
    if not ctl.options.retoss or tosses_left(ctl, run) < 1:
        return None
    if run.fast is not None:
        return None  # the fast mode has no re-toss (yet): its cLQR approach only lowers
    again = plan(ctl, run, m.y)
    if again.refused or not again.catches:
        run.recovery.refusal = again.reason
        return None
    run.recovery.plan = list(again.catches)
    return start_toss(ctl, run, m, f"{why}: re-toss; ")


def _aim(ctl: Tosser, run: Run, y: float, target: float) -> float:
    """Where the toss's energy aims from y for a catch at `target` (the toss's learned loss
    allowed for), kept below the bar's end margin."""
    p = ctl.p
    eff = run.recovery.efficiency
    aim = y + planned_rise(y, target, eff.value, eff.loss)
    top = p.length - p.end_margin
    if eff.loss > 0.0:
        # the cap is on where the toss is expected to be caught, not on the energy's aim
        return min(aim, y + (top - y + eff.loss) / eff.value)
    return min(aim, top)


def _reset_for_toss(run: Run, m: Measurement) -> None:
    """The run's memory of the last toss and slide, cleared for a new toss from m."""
    run.toss.t_start = m.t
    run.toss.v_start = m.gripper_velocity if math.isfinite(m.gripper_velocity) else 0.0
    run.slide.rest_since, run.slide.rest_y, run.slide.integral = math.nan, math.nan, 0.0
    run.estimates.slid, run.estimates.rest_ref, run.estimates.rest_stamp = False, math.nan, math.nan
    run.flight.t_release = math.nan
    run.flight.catch_armed = False
    run.toss.rise = RiseMonitor()
    run.toss.last_accel = 0.0
    if run.arm is not None:
        # each toss fits the arm again: a regrasp that began with a slide (or a toss cut
        # short) has no fit yet, and an unfitted delay lets the brake limit-cycle
        run.arm.reset(m.gripper_velocity)
        run.v_raw = m.gripper_velocity


def _energy_toss(ctl: Tosser, y: float, aim: float, f_min: float) -> EnergyToss:
    """The law (14) of a toss from y aimed at `aim`: its goal energy (compensated for the flight's
    friction and the brake where the variant does it) and its gain."""
    p = ctl.p
    if ctl.options.compensate_toss_loss or ctl.options.open_loop_toss:
        e_goal = compensated_goal_energy(p.mass, y, aim, f_min, p.brake_accel)
    else:
        e_goal = goal_energy(p.mass, aim, 0.0)
    gamma = p.gamma
    gap0 = e_goal - energy(p.mass, y, 0.0)
    if ctl.options.scale_energy_gain and gap0 > 0.0:
        # (14) grows y_w_dot at the rate Gamma (E'_d - E): for a small gap that takes seconds
        gamma = max(gamma, p.min_pump_rate / gap0)
    return EnergyToss(
        mass=p.mass,
        y_start=y,
        goal_energy=e_goal,
        delta=p.delta,
        gamma=gamma,
        impulse_duration=p.impulse_duration,
        release_tolerance=p.release_tolerance,
    )


def start_toss(ctl: Tosser, run: Run, m: Measurement, why: str) -> Command:
    """Start the next toss of run.recovery.plan from y = m.y (the bar held at rest in the jaws)."""
    p = ctl.p
    target = run.recovery.plan[0]
    aim = _aim(ctl, run, m.y, target)
    run.toss.target, run.toss.aim = target, aim
    _reset_for_toss(run, m)
    f_min = flight_friction(ctl)
    run.toss.law = _energy_toss(ctl, m.y, aim, f_min)
    run.recovery.tosses.append(
        TossRecord(
            index=len(run.recovery.tosses) + 1, t_start=m.t, y_start=m.y, y_target=target, aim=aim
        )
    )
    count = f"toss {len(run.recovery.tosses)} of at most {max_tosses(ctl)}: "
    if ctl.options.open_loop_toss:
        v = release_velocity(m.y, aim, p.mass, f_min, p.brake_accel)
        run.toss.open_loop_time = v / p.open_loop_accel
        return ctl.enter(
            m,
            Phase.IMPULSE,
            f"{why}{count}open-loop toss: {p.open_loop_accel} m/s^2 for "
            f"{run.toss.open_loop_time:.4f} s to release at {v:.4f} m/s",
        )
    aimed = f" (aimed at {aim:.4f} m)" if abs(aim - target) > 1e-6 else ""
    return ctl.enter(
        m,
        Phase.IMPULSE,
        f"{why}{count}toss from y_o = {m.y:.4f} m to y'_d = {target:.4f} m{aimed}, "
        f"E'_d = {run.toss.law.goal_energy:.5f} J",
    )


def after_catch(ctl: Tosser, run: Run, m: Measurement) -> Command | None:
    """At the end of the catch clamp: record the toss, then the next toss, a re-toss, or None
    (go on to the slide)."""
    rec = run.recovery.tosses[-1] if run.recovery.tosses else None
    if rec is not None and math.isnan(rec.y_caught):
        rec.y_caught = m.y
        if not rec.cut_short:  # a cut toss tells the arm's limit (speed_cap), not the bar
            run.recovery.efficiency.update(rec.aim - rec.y_start, m.y - rec.y_start)
    if run.recovery.plan:
        run.recovery.plan.pop(0)
    tol = accept_tolerance(ctl.p, ctl.options)
    if not below_reach(m.y, run.y_goal, tol):
        # within the slide's reach (it only lowers y): the rest of the plan is not needed
        run.recovery.plan.clear()
        return None
    if run.recovery.plan:  # a toss of a multi-toss plan: on to the next, planned again from here
        why = f"caught at y = {m.y:.4f} m on the way to {run.recovery.y_final_catch:.4f} m"
    else:
        why = (
            f"caught at y = {m.y:.4f} m, {(run.y_goal - m.y) * 1e3:.1f} mm below the goal "
            f"y_d = {run.y_goal:.4f} m: the slide cannot raise the bar"
        )
    redo = retoss(ctl, run, m, why)
    if redo is not None:
        return redo
    left = tosses_left(ctl, run)
    return ctl.abort_now(
        m,
        f"{why}, and no toss is left ({toss_allowance(ctl)})"
        if left < 1 or not run.recovery.refusal
        else f"{why}; no re-toss can reach it: {run.recovery.refusal}",
    )
