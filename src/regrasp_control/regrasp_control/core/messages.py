"""What goes into and out of the state machine, one control period at a time: the phases, the
Measurement in, the Command out, the Transition and the Outcome it records. Plain frozen types, no
behaviour (a leaf module).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Phase(enum.IntEnum):
    """Numbered as regrasp_interfaces/SupervisorStatus.PHASE_*."""

    IDLE = 0
    IMPULSE = 1
    ENERGY_PUMPING = 2
    RELEASE_BRAKE = 3
    FREE_FLIGHT = 4
    CATCH = 5
    SLIDE = 6
    HOLD = 7
    DONE = 8
    ABORT = 9


TERMINAL = (Phase.DONE, Phase.ABORT)
# Phases in which the toss has the bar in flight (the jaws only give f_min).
IN_FLIGHT = (Phase.RELEASE_BRAKE, Phase.FREE_FLIGHT)
# Phases in which the toss holds the bar with the no-slip force (9) from the start: it sticks.
TOSSING = (Phase.IMPULSE, Phase.ENERGY_PUMPING)
# Phases in which the jaws clamp the bar with at least the no-slip force: once in the band it
# sticks.
CLAMPED = (Phase.CATCH, Phase.HOLD, Phase.DONE, Phase.ABORT)


# Gripper speed below which the arm counts as at rest after braking, m/s.
GRIPPER_REST_SPEED = 1e-3


@dataclass(frozen=True)
class Measurement:
    """What the controller sees at time t (seconds, the caller's clock: sim time in the graph)."""

    t: float
    gripper_height: float  # y_w, m (joint encoders, fresh)
    gripper_velocity: float  # y_w_dot, m/s
    y: float  # the paper's y, m (camera; may be old or invalid)
    y_dot: float  # m/s
    object_stamp: float  # stamp of the image (y, y_dot) come from, s
    object_valid: bool = True
    age: float = 0.0  # how old the gripper state was when it reached the controller, s


def blind_measurement(t: float, gripper_height: float, gripper_velocity: float) -> Measurement:
    """A measurement with no object state (none arrived, or the arm is silent)."""
    return Measurement(
        t=t,
        gripper_height=gripper_height,
        gripper_velocity=gripper_velocity,
        y=float("nan"),
        y_dot=float("nan"),
        object_stamp=float("-inf"),
        object_valid=False,
    )


@dataclass(frozen=True)
class Command:
    accel: float  # gripper vertical acceleration a, m/s^2, world z up
    normal_force: float  # f_N, N (>= 0)
    friction_force: float  # the friction force f the controller expects or asks for, N, up positive
    phase: Phase
    clipped: bool  # the cLQR (28) gave f_min this step
    energy: float  # E (10), J
    goal_energy: float  # E'_d (toss) or E_d = m g y_d (slide), J
    reason: str  # reason of the last transition


@dataclass(frozen=True)
class Transition:
    t: float
    source: Phase
    target: Phase
    reason: str


@dataclass(frozen=True)
class Outcome:
    success: bool
    phase: Phase  # DONE or ABORT
    reason: str
    t: float
    y: float  # last measured y


__all__ = [
    "Phase",
    "TERMINAL",
    "IN_FLIGHT",
    "TOSSING",
    "CLAMPED",
    "Measurement",
    "blind_measurement",
    "Command",
    "Transition",
    "Outcome",
]
