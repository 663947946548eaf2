"""What the arm will do with the commands already sent: a delay-and-gain fit and a predictor.

A real arm realises a commanded acceleration late (command cycle, bus, drives: tens of ms on a
Manipulator-H-like arm) and not exactly (a gain error). The controller is not told either; it sees
its own commands and the gripper's measured velocity (encoders) every control period. While the
gripper accelerates (impulse and energy pumping) this module fits

    v_meas(t) ~= k * V_cmd(t - tau),      V_cmd(t) = sum of the commands sent before t times dt

over a grid of delays tau (whole control periods up to `max_delay`), k by least squares for each,
and keeps the best pair. Then

- `accel_now(t)`  = k * a_cmd(t - tau): the acceleration that acts on the gripper now,
- `velocity_ahead(v_meas)` = v_meas + k * (commands of the last tau): the speed the gripper will
  have once what was sent has acted (a Smith predictor: the energy law, the release and the brake
  act on it, so a late arm neither overshoots the toss energy nor limit-cycles when braking).

With an ideal arm the fit gives tau = 0 and k = 1, and both are the plain measured values.
"""

from __future__ import annotations

import math
from collections import deque

# Least commanded speed change before a fit is trusted (m/s): below it, tau = 0 and k = 1.
MIN_EXCITATION = 0.05
GAIN_RANGE = (0.5, 2.0)


class ArmObserver:
    def __init__(self, period: float, max_delay: float = 0.08):
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f"control period = {period!r} s must be > 0")
        if not (math.isfinite(max_delay) and max_delay >= 0.0):
            raise ValueError(f"max_delay = {max_delay!r} s must be >= 0")
        self.period = period
        self.n = int(round(max_delay / period))
        self.fitting = False
        self._clear(0.0)

    def _clear(self, v0: float) -> None:
        self.fitted = False  # a fit has been accepted this run
        self.delay_steps = 0
        self.gain = 1.0
        self._cmds: deque[float] = deque(maxlen=self.n + 2)  # newest last
        self._V: deque[float] = deque(maxlen=self.n + 2)  # V_cmd before each command, newest last
        self._V_now = 0.0  # sum of all commands so far * period
        self._v0 = v0
        self._sxy = [0.0] * (self.n + 1)
        self._sxx = [0.0] * (self.n + 1)
        self._syy = 0.0

    @property
    def delay(self) -> float:
        return self.delay_steps * self.period

    def reset(self, v_meas: float = 0.0) -> None:
        """Start a fit (the gripper at rest, about to be accelerated)."""
        self._clear(v_meas)
        self.fitting = True

    def observe(self, v_meas: float) -> None:
        """The gripper's measured velocity at the start of this period (before `command`)."""
        if not self.fitting:
            return
        y = v_meas - self._v0
        Vs = list(self._V) + [self._V_now]  # V_cmd at the start of the last periods, newest last
        self._syy += y * y
        for d in range(self.n + 1):
            x = Vs[-1 - d] if d < len(Vs) else 0.0
            self._sxy[d] += x * y
            self._sxx[d] += x * x
        self._refit()

    def _refit(self) -> None:
        if self._V_now == 0.0 or abs(self._V_now) < MIN_EXCITATION:
            return
        best = None
        for d in range(self.n + 1):
            if self._sxx[d] <= 0.0:
                continue
            k = self._sxy[d] / self._sxx[d]
            if not GAIN_RANGE[0] <= k <= GAIN_RANGE[1]:
                continue
            res = self._syy - k * self._sxy[d]
            if best is None or res < best[0] - 1e-15:
                best = (res, d, k)
        if best is not None:
            _, self.delay_steps, self.gain = best
            self.fitted = True

    def command(self, a: float) -> None:
        """The acceleration commanded this period."""
        self._V.append(self._V_now)
        self._cmds.append(a)
        self._V_now += a * self.period

    def stop_fit(self) -> None:
        self.fitting = False

    def accel_now(self, a_cmd: float) -> float:
        """The acceleration that acts over this period, if `a_cmd` is what is sent now."""
        return self.accel_ahead(a_cmd, 0.0)

    def accel_ahead(self, a_cmd: float, lead: float) -> float:
        """The acceleration that will act `lead` s from now, if `a_cmd` is what is sent now (and
        after): one of the commands already sent while the arm's delay is longer than the lead."""
        d = self.delay_steps - int(round(lead / self.period))
        if d <= 0:
            return self.gain * a_cmd
        cmds = self._cmds
        return self.gain * (cmds[-d] if d <= len(cmds) else 0.0)

    def velocity_ahead(self, v_meas: float) -> float:
        """The gripper's speed once the commands already sent (the last `delay`) have acted."""
        d = self.delay_steps
        if d == 0:
            return v_meas
        cmds = list(self._cmds)[-d:]
        return v_meas + self.gain * self.period * sum(cmds)


__all__ = ["ArmObserver"]
