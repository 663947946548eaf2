"""At most N events per second (ROS-free): the Regrasp action's feedback, repeated reports.

    fb = Throttle(50.0)
    if fb.ready(now, force=phase_changed): publish(...)

`now` is any monotonic clock in seconds (the caller's steady clock: a rate limit is about how much
goes over the wire per second of wall time, whatever sim time does). `force` lets an event that
matters (a new phase) through at once; it still counts as the last one sent.
"""

from __future__ import annotations

import math


class Throttle:
    def __init__(self, max_rate_hz: float):
        if not (math.isfinite(max_rate_hz) and max_rate_hz > 0.0):
            raise ValueError(f"max_rate_hz = {max_rate_hz!r} must be a positive number")
        self.min_interval = 1.0 / max_rate_hz
        self._last = -math.inf

    def ready(self, now: float, force: bool = False) -> bool:
        """True (and counted as sent) when `now` is at least 1/max_rate after the last one sent."""
        if force or now - self._last >= self.min_interval:
            self._last = now
            return True
        return False


class Repeats:
    """Counts an event that can repeat every control period and reports it at most once per
    `period_s` of the caller's monotonic clock, with how many came since the last report.

        skips = Repeats(1.0)
        if skips.count(time.monotonic()):
            log.warning(f"... ({skips.since_report} since the last report)")

    The logger is called only when `count` says so: rclpy's logger looks up its caller before it
    applies its own throttle (about a millisecond of CPU here), so a throttled log call on a
    per-period path costs the loop its deadlines (docs/real_time.md)."""

    def __init__(self, period_s: float = 1.0):
        self._throttle = Throttle(1.0 / period_s)
        self.total = 0
        self.since_report = 0
        self._pending = 0

    def count(self, now: float) -> bool:
        """Count one event; True when it is time to report (then `since_report` says how many
        this report covers)."""
        self.total += 1
        self._pending += 1
        if self._throttle.ready(now):
            self.since_report, self._pending = self._pending, 0
            return True
        return False
