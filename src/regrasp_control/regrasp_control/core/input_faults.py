"""The inputs a control step refuses, ROS-free: one place for the state machine and the supervisor.

A gripper state (the control step's time and the gripper's height and velocity) is a fault when a
number is not finite or its time went backwards. An object state marked valid is a fault when a
number is not finite, when it is stamped before the one it follows, or when it is stamped after the
time it is judged against: the gripper state it is paired with (the state machine: at most
PAIRING_SLACK_S, float rounding) or the receiving node's clock (the supervisor, as it arrives: at
most CLOCK_SKEW_S, a camera's clock set a little ahead; more and the tracker's clock is wrong).
"""

from __future__ import annotations

import math

# An object state paired with a gripper state is never newer than it by more than float rounding.
PAIRING_SLACK_S = 1e-6
# An object state may arrive stamped this far ahead of the receiving node's clock (s).
CLOCK_SKEW_S = 0.01
FUTURE = "object state from the future"


def gripper_input_fault(t: float, height: float, velocity: float, last_t: float) -> str:
    """Why this gripper state is refused (empty when it is not)."""
    if not (math.isfinite(t) and math.isfinite(height) and math.isfinite(velocity)):
        return f"non-finite gripper input: t={t!r}, height={height!r}, velocity={velocity!r}"
    if t < last_t:
        return f"time went backwards: t = {t} s after {last_t} s"
    return ""


def object_input_fault(
    valid: bool,
    y: float,
    y_dot: float,
    stamp: float,
    last_stamp: float,
    now: float = math.inf,
    slack: float = PAIRING_SLACK_S,
    now_is: str = "the gripper state's time",
) -> str:
    """Why this object state is refused (empty when it is not; an invalid one is never refused:
    it says the tracker lost the bar). `now` is what the stamp may not pass by more than `slack`;
    `now_is` names it in the reason."""
    if not valid:
        return ""
    if not (math.isfinite(y) and math.isfinite(y_dot) and math.isfinite(stamp)):
        return f"non-finite object state marked valid: y={y!r}, y_dot={y_dot!r}, stamp={stamp!r}"
    if stamp < last_stamp:
        return f"object state out of order: stamp {stamp:.6f} s after {last_stamp:.6f} s"
    if stamp > now + slack:
        return f"{FUTURE}: stamp {stamp:.6f} s is {stamp - now:.6f} s ahead of {now_is}"
    return ""
