"""The supervisor's pairing of its two input streams: each gripper state (one per control period)
with the newest object state (the camera's, at its own rate) stamped no later than it.

ROS messages in, core Measurements out; no node. The camera and the arm are separate streams, so
on a wall clock an image can arrive before the gripper state of an earlier period: a few are kept.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import replace

from regrasp_common.stamps import stamp_seconds
from regrasp_control.core import Measurement
from regrasp_control.core.input_faults import CLOCK_SKEW_S, PAIRING_SLACK_S, object_input_fault
from regrasp_control.core.messages import blind_measurement
from regrasp_interfaces.msg import GripperState, ObjectState

# Object states kept for the pairing (a few periods' worth is plenty; older ones are stale anyway).
OBJECT_HISTORY = 16


def object_state_fault(
    msg: ObjectState, previous: ObjectState | None, now: float = math.inf
) -> str:
    """Why this object state is a fault on its own as it arrives (empty when it is not): the
    state machine's check (core/input_faults.py) against the one it follows and the node's clock
    `now` (s)."""
    t = stamp_seconds(msg.header.stamp)
    return object_input_fault(
        msg.valid,
        msg.y,
        msg.y_dot,
        t,
        stamp_seconds(previous.header.stamp) if previous is not None else -math.inf,
        now=now if now > 0.0 else math.inf,
        slack=CLOCK_SKEW_S,
        now_is="the clock: the tracker's (camera's) clock is wrong",
    )


class ObjectStates:
    """The object states kept, and which gripper states are a control step."""

    def __init__(self) -> None:
        self.newest: ObjectState | None = None
        self._kept: deque[ObjectState] = deque(maxlen=OBJECT_HISTORY)
        self._used_stamp = -math.inf  # the object state the last step used
        self._last_step_stamp = -math.inf  # the gripper state of the last step

    def keep(self, msg: ObjectState, faulty: bool) -> None:
        """Keep it as it came. A faulty one (out of order, non-finite) replaces the history: the
        next step takes it as it is, and the state machine aborts on it."""
        if faulty:
            self._kept.clear()
        self.newest = msg
        self._kept.append(msg)

    def for_time(self, t: float) -> ObjectState | None:
        """The newest object state stamped at or before the gripper state's time `t`; the newest
        one when every kept one is newer (the step then judges it)."""
        for o in reversed(self._kept):
            if stamp_seconds(o.header.stamp) <= t + PAIRING_SLACK_S:
                return o
        return self.newest

    def measurement(self, msg: GripperState, now: float) -> Measurement:
        """The gripper state with its object state; `now`: the node's clock, for the age."""
        t = stamp_seconds(msg.header.stamp)
        age = now - t
        # an invalid one (the arm controller not ready, its reason given) carries no gripper state
        h, v = (msg.height, msg.velocity) if msg.valid else (math.nan, math.nan)
        o = self.for_time(t)
        if o is None:
            return replace(blind_measurement(t, h, v), age=age)
        return Measurement(
            t=t,
            gripper_height=h,
            gripper_velocity=v,
            y=o.y,
            y_dot=o.y_dot,
            object_stamp=stamp_seconds(o.header.stamp),
            object_valid=o.valid,
            age=age,
        )

    def late(self, m: Measurement) -> bool:
        """Older than every kept image, or than the last step: a late gripper state (the loop is
        broken, e.g. the arm controller died with it in flight), not a step."""
        return m.t < self._last_step_stamp or (
            m.object_valid
            and (m.object_stamp > m.t + PAIRING_SLACK_S or m.object_stamp < self._used_stamp)
        )

    def stepped(self, m: Measurement) -> None:
        """`m` is this period's step."""
        self._last_step_stamp = m.t
        if m.object_valid:
            self._used_stamp = max(self._used_stamp, m.object_stamp)
