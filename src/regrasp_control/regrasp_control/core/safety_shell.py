"""The safety shell around the phases, once: what the control step refuses, what it remembers of
the loop for the safe hold, and the safe hold's commands.

- Inputs (core/input_faults.py): a refused gripper or object state ends the regrasp in ABORT. The
  shell keeps the newest step time and object stamps the checks compare against, and the newest
  valid stamp the staleness limit (supervision.tracking_timeout) is measured from.
- The loop: the measurements' age on arrival (peak-held, forgotten slowly: how late the loop runs)
  and the accelerations sent (the arm may still be realising them).
- The safe hold (IDLE, DONE, ABORT, a fault): the arm brakes to rest, settled no faster than the
  arm and the loop answer; the jaws clamp with the static no-slip force times the safety factor,
  at least the no-slip force of every acceleration sent within the loop's round trip (on a late
  loop the arm may still realise the toss while the jaws already get the hold's force), and at
  least the catch's clamp after a fault with the bar in flight.
"""

from __future__ import annotations

import collections
import math

from regrasp_control.core.controller_params import ControllerParams
from regrasp_control.core.friction import G, clamp_force
from regrasp_control.core.input_faults import gripper_input_fault, object_input_fault
from regrasp_control.core.messages import Measurement

# Braking settles the gripper's speed with this time constant, in control periods, once below the
# braking limit. A dead-beat brake (one period) is at the edge of stability as soon as the arm
# answers one period late (it does: command -> joint drive -> encoder), and its limit cycle shakes
# the bar loose in the jaws; five periods are stable for up to two periods of delay.
BRAKE_SETTLE_PERIODS = 5.0
# On a late loop (a host that cannot keep up) the brake sees the gripper's speed late and its
# command acts late: a = -v(t - tau) / settle is stable only for settle > 2 tau / pi. The loop's
# delay tau is taken as twice the measurements' age on arrival (in and out), held at its peak and
# forgotten at LOOP_AGE_FORGET s per s; the brake settles no faster than BRAKE_DELAY_FACTOR x age.
# Without it a hold with 0.1 s of delay limit-cycles at the braking limit and shakes the bar out.
BRAKE_DELAY_FACTOR = 4.0
LOOP_AGE_FORGET = 0.2
MAX_LOOP_AGE = 0.5  # s: an older stamp is a clock jump, not a delay to brake for
# The terminal hold's clamp covers every acceleration commanded within the loop's round trip (the
# arm may still be realising it while the jaws already get the hold's force), kept this long, s.
ACCEL_MEMORY_S = 1.0


class SafetyShell:
    """The shell's memory of one regrasp's loop, and the safe hold's forces and brake."""

    def __init__(self, p: ControllerParams):
        self.p = p
        self.reset()

    def reset(self) -> None:
        self.last_t = -math.inf  # the newest step's time, s
        self.last_stamp = -math.inf  # the newest object stamp taken, s
        self.last_valid_stamp = -math.inf  # the newest stamp of a valid, finite object state, s
        # Least clamp of the safe hold: raised to the catch force when a fault ends a toss with the
        # bar in flight (it may be sliding fast: the harder clamp stops it within a few cm).
        self.hold_floor = 0.0
        self.loop_age = 0.0  # peak-held age of the measurements on arrival, s
        self.accels: collections.deque[tuple[float, float]] = collections.deque()  # (t, a sent)

    # ---- the loop ------------------------------------------------------------------------------
    def arrived(self, m: Measurement) -> None:
        """A measurement came, `m.age` old on arrival."""
        if math.isfinite(m.age):
            forget = LOOP_AGE_FORGET * self.p.control_period
            self.loop_age = max(min(m.age, MAX_LOOP_AGE), self.loop_age - forget, 0.0)

    def sent(self, t: float, accel: float) -> None:
        """The acceleration commanded at t."""
        if math.isfinite(t) and math.isfinite(accel):
            self.accels.append((t, accel))
            while self.accels and self.accels[0][0] < t - ACCEL_MEMORY_S:
                self.accels.popleft()

    @property
    def last_accel(self) -> float:
        """The acceleration sent in the last period, m/s^2 (0 before the first)."""
        return self.accels[-1][1] if self.accels else 0.0

    # ---- the inputs ----------------------------------------------------------------------------
    def input_fault(self, m: Measurement) -> str:
        """Why this measurement is refused (core/input_faults.py), empty when it is not."""
        return gripper_input_fault(
            m.t, m.gripper_height, m.gripper_velocity, self.last_t
        ) or object_input_fault(
            m.object_valid, m.y, m.y_dot, m.object_stamp, self.last_stamp, now=m.t
        )

    def taken(self, m: Measurement, fault: str) -> None:
        """The step's time and, unless refused, its object stamps, as the next checks' bounds."""
        if math.isfinite(m.t):
            self.last_t = max(self.last_t, m.t)
        if m.object_valid and math.isfinite(m.object_stamp) and not fault:
            self.last_stamp = max(self.last_stamp, m.object_stamp)
            if math.isfinite(m.y) and math.isfinite(m.y_dot):
                self.last_valid_stamp = max(self.last_valid_stamp, m.object_stamp)

    def stale_for(self, t: float) -> float:
        """How long no valid object state has come, s (measured from the newest valid stamp)."""
        return t - self.last_valid_stamp

    # ---- the safe hold -------------------------------------------------------------------------
    def brake_accel(self, v_w: float, arm_delay: float) -> float:
        """Deceleration to rest within the braking limit, then a first-order settle to zero
        speed, no faster than the loop's age and the arm's delay allow."""
        p = self.p
        settle = max(BRAKE_SETTLE_PERIODS * p.control_period, BRAKE_DELAY_FACTOR * self.loop_age)
        settle = max(settle, arm_delay)  # a late arm: settle no faster than it answers
        return -math.copysign(min(p.brake_accel, abs(v_w) / settle), v_w)

    def round_trip(self, arm_delay: float) -> float:
        """How long a command sent now may still be acting, s: the loop's delay both ways, the
        arm's delay, the brake's settle periods."""
        return 2.0 * self.loop_age + arm_delay + BRAKE_SETTLE_PERIODS * self.p.control_period

    def terminal_floor(self, now: float, arm_delay: float) -> float:
        """The least clamp of the terminal hold at `now`: the no-slip force (safety-factored) of
        the worst acceleration sent within the loop's round trip, N."""
        since = now - self.round_trip(arm_delay)
        recent = (a for t, a in self.accels if t >= since)
        worst = max(recent, key=lambda a: abs(a + G), default=0.0)
        p = self.p
        return clamp_force(p.mass, worst, p.mu, max(p.hold_safety_factor, 1.0))

    def safe_hold(self, v_w: float, arm_delay: float, floor: float) -> tuple[float, float, float]:
        """(a, f_N, f) of the safe hold: the arm brakes to rest, the jaws clamp with the
        safety-factored holding force, never below the static one, the shell's floor or
        `floor`."""
        a = self.brake_accel(v_w, arm_delay)
        p, safety = self.p, max(self.p.hold_safety_factor, 1.0)
        f_static = clamp_force(p.mass, 0.0, p.mu, safety)
        f_n = clamp_force(
            p.mass,
            a,
            p.mu,
            safety,
            floor=max(f_static, self.hold_floor, floor),
            ceiling=p.max_normal_force,
        )
        return a, f_n, p.mass * (G + a)
