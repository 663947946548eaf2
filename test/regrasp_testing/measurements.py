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
