"""Hold on silence: a gripper that stops hearing commands keeps clamping; it never lets go by
silence.

The command topic carries no promise of the next message (forward_command_controller's users' oldest
complaint). ForceHold remembers the last accepted command; once no command has come for `timeout`
it reports that it is holding, and the driver keeps sending the same clamping forces. Only a new
valid command changes the force, including a command of 0 N: letting go is always an explicit act.
With a `safe_force` (the catch force or more), the hold on silence clamps with at least that force:
the commander may have died while it asked for little (f_min with the bar in flight, a low force
mid-slide), and the last force alone would let the bar fall out. A last command of 0 N (the jaws
were opened on purpose) stays 0 N. Times are seconds on whatever clock the caller uses (sim time in
simulation).
"""

from __future__ import annotations

import math

from regrasp_control.gripper.torque import JawDrive, JawTorques


class ForceHold:
    def __init__(self, drive: JawDrive, timeout: float, safe_force: float = 0.0):
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ValueError(f"silence timeout must be > 0 s, got {timeout!r}")
        if not (math.isfinite(safe_force) and safe_force >= 0.0):
            raise ValueError(f"safe force must be a finite force >= 0 N, got {safe_force!r}")
        self.drive = drive
        self.timeout = float(timeout)
        self.safe_force = float(safe_force)
        self._safe: JawTorques | None = None
        self.last: JawTorques | None = None
        self._last_time: float | None = None

    def command(self, normal_force: float, now: float) -> JawTorques:
        """A new command: accepted (and remembered) or ValueError, which leaves the hold as it
        was."""
        out = self.drive.torques_for(normal_force)
        self.last = out
        self._last_time = float(now)
        self._safe = None
        if out.applied_force > 0.0 and out.commanded_force < self.safe_force:
            self._safe = self.drive.torques_for(self.safe_force)
        return out

    def silent(self, now: float) -> bool:
        """True once a command was accepted and none came for longer than the timeout."""
        return self._last_time is not None and (now - self._last_time) > self.timeout

    def held(self, now: float) -> JawTorques | None:
        """The jaw forces and torques to keep sending while silent (the last accepted ones, raised
        to the safe force unless they were an explicit 0 N), else None."""
        if not self.silent(now):
            return None
        return self._safe if self._safe is not None else self.last
