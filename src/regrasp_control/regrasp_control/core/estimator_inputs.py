"""What the controller tells its estimators each period.

The state filter (core/estimator.py) is told the joint's model acceleration u = (f + f_t)/m under
this period's command, with the jaws' release: told to open, the jaws hold the bar for
gripper.jaw_delay, and what it would have gained were they faster is kept for the end rules. The
online nu/m and mu/m estimators (core/online_estimation.py) get the camera's samples and the
commands, in the slide's sliding segments and at its slip onset.
"""

from __future__ import annotations

import math

from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.estimator import AT_REST, NO_BIAS, BarStateFilter
from regrasp_control.core.friction import friction_force, net_tangential_force
from regrasp_control.core.messages import CLAMPED, IN_FLIGHT, TOSSING, Command, Measurement, Phase
from regrasp_control.core.phases import Run


def filter_input(
    p: ControllerParams,
    filt: BarStateFilter,
    run: Run,
    m: Measurement,
    cmd: Command,
    y_dot: float,
    phase: Phase,
) -> None:
    """Tell the state filter the joint's model acceleration u = (f + f_t)/m under this command,
    in `phase` (where the step left the controller), the jaws' release by gripper.jaw_delay."""
    if phase in TOSSING or not run.flight.separated:
        # held with the no-slip force (9) since the start: it sticks
        run.flight.t_separated = math.nan
        filt.set_input(m.t, 0.0, AT_REST)
        return
    if math.isnan(run.flight.t_separated):
        run.flight.t_separated, run.flight.release_dv, run.flight.release_open = m.t, 0.0, False
    a = cmd.accel if run.arm is None else run.arm.accel_now(cmd.accel)
    f_t = net_tangential_force(p.mass, a)
    if phase in IN_FLIGHT and m.t - run.flight.t_separated < p.jaw_delay:
        # told to open, the jaws still hold it: the bar goes gripper.jaw_delay later (a filter
        # that let it go at once ran ahead of it, 13 mm in 50 ms, and caught tosses early).
        # What it would have gained were the jaws faster is kept for the end rules.
        f = friction_force(p.f_min / p.nu, 1.0 if f_t > 0.0 else -1.0, f_t, p.mu, p.nu, 0.0)
        run.flight.release_dv += (f + f_t) / p.mass * p.control_period
        filt.set_input(m.t, 0.0, AT_REST)
        return
    if phase in IN_FLIGHT and not run.flight.release_open and p.jaw_delay > 0.0:
        # the jaws are open by now, by the nominal delay; when they really let go the model
        # only bounds: the next frames decide y and y_dot
        run.flight.release_open = True
        dv = abs(run.flight.release_dv)
        filt.inflate_position(max(0.5 * dv * p.jaw_delay, math.sqrt(filt.r)))
        filt.inflate_velocity(dv)
    if phase not in CLAMPED:
        run.slide.clamped_at_rest = False
    elif run.slide.clamped_at_rest and abs(f_t) <= p.mu * cmd.normal_force:
        # stopped under a clamp that holds it: it stays (camera noise must not set it moving)
        filt.set_input(m.t, 0.0, AT_REST)
        return
    event = 0
    if abs(y_dot) <= p.epsilon and abs(f_t) <= p.mu * cmd.normal_force:
        if phase in CLAMPED:
            run.slide.clamped_at_rest = True  # clamped with a force that holds it: at rest, exactly
        event = NO_BIAS  # the model says it sticks: y'' = 0, no model error
    f = friction_force(cmd.normal_force, y_dot, f_t, p.mu, p.nu, p.epsilon)
    filt.set_input(m.t, (f + f_t) / p.mass, event)


def online_estimates(
    p: ControllerParams,
    run: Run,
    m: Measurement,
    y_dot: float,
    phase: Phase,
    now: Phase,
    cmd: Command,
) -> None:
    """Feed this step's camera sample and command to the nu/m and mu/m estimators.

    nu/m: the sliding segments of the slide (the state filter's y_dot below
    -recovery.min_slide_speed); mu/m: the slip onset at the start of each slide (the bar at
    rest after the catch clamp until a camera sample shows it below where it was). `phase`: the
    phase that commanded this period, `now`: the phase it left the controller in."""
    se, so = run.estimates.slide, run.estimates.slip
    if se is None or so is None:
        return
    new = m.object_valid and math.isfinite(m.y) and m.object_stamp > run.estimates.last_sample
    sliding_now = now == Phase.SLIDE and phase == Phase.SLIDE
    if se.segment_open and (not sliding_now or y_dot > -0.5 * p.min_slide_speed):
        se.close_segment(m.t)
        if not run.estimates.first_slide.known:
            run.estimates.first_slide = se.estimate()
    if new:
        se.add_sample(m.object_stamp, m.y)
        if sliding_now and not run.estimates.slid:
            if math.isnan(run.estimates.rest_ref):
                run.estimates.rest_ref, run.estimates.rest_stamp = m.y, m.object_stamp
            elif m.y < run.estimates.rest_ref - max(3.0 * p.object_state_noise, 2e-4):
                so.slipped(run.estimates.rest_stamp, m.object_stamp)
                run.estimates.slid = True
            else:
                so.stuck(run.estimates.rest_stamp, m.object_stamp)
                run.estimates.rest_stamp = m.object_stamp
        run.estimates.last_sample = m.object_stamp
    if sliding_now and not se.segment_open and y_dot < -p.min_slide_speed:
        se.open_segment(m.t)
    se.set_input(m.t, cmd.normal_force, cmd.accel)
    so.set_input(m.t, cmd.normal_force, cmd.accel)
