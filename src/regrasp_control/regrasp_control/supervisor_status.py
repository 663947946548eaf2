"""The supervisor's /regrasp/status message (SupervisorStatus): what the state machine decided in a
control step, with the measurement it decided on, the toss under way and the online estimates."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from std_msgs.msg import Header

from regrasp_control.core import Command, Measurement, RegraspController
from regrasp_interfaces.msg import SupervisorStatus


def status_message(
    controller: RegraspController,
    cmd: Command,
    header: Header,
    m: Measurement,
    step_time: Time,
    stale_age: float,
) -> SupervisorStatus:
    """The status of the step that sent `cmd` on `m`; `stale_age`: the object state's age (s)
    past which it counts as stale (late, or a frame lost)."""
    phase = controller.phase
    age = m.t - m.object_stamp
    return SupervisorStatus(
        header=header,
        phase=int(phase),
        phase_name=phase.name.lower(),
        energy=float(cmd.energy),
        goal_energy=float(cmd.goal_energy),
        y=float(m.y),
        y_dot=float(m.y_dot),
        y_goal=float(controller.y_goal),
        gripper_height=float(m.gripper_height),
        gripper_velocity=float(m.gripper_velocity),
        accel_cmd=float(cmd.accel),
        friction_force_cmd=float(cmd.friction_force),
        normal_force_cmd=float(cmd.normal_force),
        clipped=bool(cmd.clipped),
        reason=cmd.reason,
        **recovery_fields(controller),
        step_time=step_time,
        object_age=float(age) if math.isfinite(age) else math.nan,
        object_stale=bool(math.isfinite(age) and age > stale_age),
    )


def recovery_fields(controller: RegraspController) -> dict[str, int | float]:
    """The toss under way and the online nu/m, mu/m estimates (NaN while unknown)."""
    nu, mu = controller.nu_over_m, controller.mu_over_m
    return {
        "toss": min(len(controller.tosses), 255),
        "nu_over_m": float(nu.value) if nu.known else math.nan,
        "nu_over_m_sigma": float(nu.sigma) if nu.known else math.nan,
        "mu_over_m": float(mu.value) if mu.known else math.nan,
        "mu_over_m_sigma": float(mu.sigma) if mu.known else math.nan,
    }
