"""What the controller sees at one step (core.messages.Measurement), for the control tests."""

from __future__ import annotations

from regrasp_control.core.messages import Measurement


def meas(t, y=0.05, y_dot=0.0, stamp=None, valid=True, v_w=0.0) -> Measurement:
    """The gripper at height 0 moving at v_w; the camera's (y, y_dot) from an image stamped
    `stamp` (default t)."""
    return Measurement(
        t=t,
        gripper_height=0.0,
        gripper_velocity=v_w,
        y=y,
        y_dot=y_dot,
        object_stamp=t if stamp is None else stamp,
        object_valid=valid,
    )


def place_in(controller, t: float, phase, reason: str = "placed (test)", entry=None) -> None:
    """Put a RegraspController in `phase` from time t on, as a test's starting point, without a
    transition: the state machine's own transitions must be in its table (core/transitions.py),
    a test's set-up need not be. `entry`: the measurement of that period, for the phase's own
    set-up (its on_enter, as ctl.enter runs it)."""
    controller._phase = phase
    controller._phase_since = t
    controller._reason = reason
    if entry is not None:
        controller.phases[phase].on_enter(controller, controller._run, entry)
