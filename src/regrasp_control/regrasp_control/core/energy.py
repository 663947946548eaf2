"""The energy controller of the toss: eqs. (10)-(18), and the toss-loss compensation.

While the jaws hold the bar, the energy of the bar relative to the jaws is E(y_o, y_w_dot) (eq.
(11)): kinetic energy from the gripper's velocity, potential energy from the grasp y_o. The law (14)
drives it to the goal energy E'_d = E(y_d + lambda, 0); at E'_d the bar is released and rises,
relative to a gripper at rest, to y'_d = y_d + lambda.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from regrasp_control.core.friction import G


def energy(mass: float, height: float, velocity: float) -> float:
    """E(h, h_dot) = 1/2 m h_dot^2 + m g h: eq. (10)."""
    return 0.5 * mass * velocity * velocity + mass * G * height


def goal_height(y_goal: float, offset: float) -> float:
    """The intermediate goal y'_d = y_d + lambda: the catch point, below the goal on the bar."""
    return y_goal + offset


def goal_energy(mass: float, y_goal: float, offset: float) -> float:
    """E'_d = E(y'_d, 0) = m g (y_d + lambda)."""
    return energy(mass, goal_height(y_goal, offset), 0.0)


def needs_toss(y_start: float, y_goal: float) -> bool:
    """The toss is needed only when the goal has more potential energy than the start (Section
    4)."""
    return y_goal > y_start


def impulse(delta: float) -> float:
    """a(0) = delta: eq. (18); it must exceed g to start the motion."""
    return delta


def impulse_velocity(delta: float, duration: float) -> float:
    """The gripper speed the impulse (18) gives an ideal arm: delta x its duration, m/s."""
    return delta * duration


def energy_law(gamma: float, e: float, e_goal: float, gripper_velocity: float) -> float:
    """a = -Gamma (E - E_d) y_w_dot: eq. (14)."""
    return -gamma * (e - e_goal) * gripper_velocity


def energy_rate(mass: float, gripper_velocity: float, accel: float) -> float:
    """dE/dt = m y_w_dot a: eq. (13)."""
    return mass * gripper_velocity * accel


def release_velocity(
    y_start: float, y_catch: float, mass: float, f_min: float = 0.0, brake_accel: float = math.inf
) -> float:
    """Gripper speed at release that makes the bar rise relative to the jaws from y_start to
    y_catch.

    With f_min = 0 and an instant stop (brake_accel = inf) this is the paper's sqrt(2 g (y'_d -
    y_o)). After release the bar decelerates at g + f_min/m (friction f_min against its upward
    relative motion) while the gripper, braking at b, travels v^2 / (2 b) further up, so the
    relative rise is v^2 (1/(2 (g + f_min/m)) - 1/(2 b)). This needs b > g + f_min / m.
    """
    rise = y_catch - y_start
    if rise <= 0.0:
        return 0.0
    decel = G + f_min / mass
    if not brake_accel > decel:
        raise ValueError(
            f"braking at {brake_accel} m/s^2 is not faster than the "
            f"bar's deceleration {decel:.3f} m/s^2:"
            " the gripper would catch up with the bar"
        )
    per_v2 = 0.5 / decel - (0.5 / brake_accel if math.isfinite(brake_accel) else 0.0)
    return math.sqrt(rise / per_v2)


def compensated_goal_energy(
    mass: float, y_start: float, y_catch: float, f_min: float, brake_accel: float
) -> float:
    """E'_d raised by the toss losses the paper does not model (f_min in flight, gripper travel
    while braking)."""
    v = release_velocity(y_start, y_catch, mass, f_min, brake_accel)
    return energy(mass, y_start, v)


# The rise has stalled when the gripper's upward speed stayed this much below its peak (m/s: more
# than the tracking jitter of a velocity-driven arm, far less than any braking) for STALL_DROP_TIME
# and at least two control periods, or has not grown by STALL_SPEED_DROP for STALL_TIME. A dip of
# a period or two is a command that came late (on the wall clock the drives hold the last setpoint
# through a period the loop missed: two of them at 200 Hz are 10 ms), not the arm's limit.
STALL_SPEED_DROP = 1e-3
STALL_DROPS = 2
STALL_DROP_TIME = 0.012  # s
STALL_TIME = 0.05  # s
# A flat rise far from E'_d is the arm's limit only if the law (14) asked for speed: more than
# twice STALL_SPEED_DROP within STALL_TIME.
STALL_ACCEL = 2.0 * STALL_SPEED_DROP / STALL_TIME  # m/s^2


@dataclass
class RiseMonitor:
    """Watches the gripper's rise in the energy pumping for a stall (an arm at its limits)."""

    peak_velocity: float = 0.0  # fastest upward speed so far, m/s
    rise_velocity: float = 0.0  # speed when the rise last grew by STALL_SPEED_DROP, m/s
    rise_time: float = -math.inf  # and when, s
    drops: int = 0  # updates in a row that saw the speed below the peak
    drop_time: float = math.inf  # when the first of them came, s
    dropped: bool = False  # STALL_DROPS of them, over STALL_DROP_TIME

    def update(self, t: float, gripper_velocity: float) -> bool:
        """Feed one control period; True when the rise has stalled (dropped, or flat)."""
        v = gripper_velocity
        if v > self.rise_velocity + STALL_SPEED_DROP or self.rise_time == -math.inf:
            self.rise_velocity, self.rise_time = v, t
        self.peak_velocity = max(self.peak_velocity, v)
        if 0.0 < v < self.peak_velocity - STALL_SPEED_DROP:
            self.drops += 1
            self.drop_time = min(self.drop_time, t)
        else:
            self.drops, self.drop_time = 0, math.inf
        self.dropped = self.drops >= STALL_DROPS and t - self.drop_time >= STALL_DROP_TIME
        return self.dropped or t - self.rise_time > STALL_TIME


@dataclass(frozen=True)
class EnergyToss:
    """The toss of Section 4.1 for one regrasp: goal energy, impulse, law and the release rule."""

    mass: float
    y_start: float
    goal_energy: float
    delta: float
    gamma: float
    impulse_duration: float
    release_tolerance: float  # fraction of the initial gap E'_d - E_o

    @property
    def start_energy(self) -> float:
        return energy(self.mass, self.y_start, 0.0)

    def held_energy(self, gripper_velocity: float) -> float:
        """E(y_o, y_w_dot) of eq. (11): the bar held at y_o, moving with the gripper."""
        return energy(self.mass, self.y_start, gripper_velocity)

    def accel(self, t_since_start: float, gripper_velocity: float) -> float:
        """The impulse (18) for impulse_duration, then the law (14)."""
        if t_since_start < self.impulse_duration:
            return impulse(self.delta)
        return energy_law(
            self.gamma, self.held_energy(gripper_velocity), self.goal_energy, gripper_velocity
        )

    def reached(self, gripper_velocity: float) -> bool:
        """E has come within release_tolerance (relative) of E'_d, moving up."""
        return (
            gripper_velocity > 0.0 and self.gap_fraction(gripper_velocity) <= self.release_tolerance
        )

    def gap_fraction(self, gripper_velocity: float) -> float:
        """(E'_d - E) / (E'_d - E_o): 1 at the start, 0 at the goal energy."""
        gap0 = self.goal_energy - self.start_energy
        return (self.goal_energy - self.held_energy(gripper_velocity)) / gap0 if gap0 > 0.0 else 0.0
