"""The supervisor's silence watchdog, ROS-free: how long the arm controller's gripper states have
been silent, judged once a control period on the node's clock (sim time in simulation).

On time: nothing to do. Late (more than ON_TIME_PERIODS periods, up to the timeout): repeat the last
normal force, so the jaws' command stream (and with it a lockstep simulator's clock) does not stop.
Dead (past the timeout): abort the regrasp and clamp; the reason is reported once per silence.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

# A gripper state at most this many control periods old counts as on time (in lockstep the newest
# is one period old when the next period's clock arrives); older: repeat the last force command.
ON_TIME_PERIODS = 2.5


class Silence(enum.Enum):
    NEVER_HEARD = "never heard"
    ON_TIME = "on time"
    LATE = "late"
    DEAD = "dead"


@dataclass(frozen=True)
class Verdict:
    silence: Silence
    silent_s: float  # time since the newest gripper state's stamp, s
    reason: str = ""  # why the arm controller is taken as dead (DEAD only)
    report: bool = False  # the first DEAD verdict of this silence: say it


class SilenceWatchdog:
    """Call `heard(stamp)` for every gripper state, `check(now)` once a control period."""

    def __init__(
        self, control_period: float, timeout: float, on_time_periods: float = ON_TIME_PERIODS
    ) -> None:
        if not (control_period > 0.0 and timeout > 0.0):
            raise ValueError(
                f"control period {control_period!r} s and timeout {timeout!r} s must be > 0"
            )
        self.control_period = control_period
        self.timeout = timeout
        self.on_time = on_time_periods * control_period
        self.last_heard = -math.inf
        self._reported = False

    def heard(self, stamp: float) -> None:
        """A gripper state stamped `stamp` (its measurement time, not its arrival)."""
        self.last_heard = stamp

    def check(self, now: float) -> Verdict:
        if self.last_heard == -math.inf:
            return Verdict(Silence.NEVER_HEARD, math.inf)
        silent = now - self.last_heard
        if silent < self.on_time:
            self._reported = False
            return Verdict(Silence.ON_TIME, silent)
        if silent <= self.timeout:
            return Verdict(Silence.LATE, silent)
        reason = (
            f"no gripper state for {silent:.3f} s > gripper_state_timeout "
            f"{self.timeout} s: arm controller dead?"
        )
        report = not self._reported
        self._reported = True
        return Verdict(Silence.DEAD, silent, reason, report)


__all__ = ["ON_TIME_PERIODS", "Silence", "SilenceWatchdog", "Verdict"]
