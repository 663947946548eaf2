"""The bar's relative state (y, y_dot) from the camera's y samples and the controller's own inputs.

A camera at 200 Hz with 0.5 mm of noise gives a backward-difference y_dot with ~0.25 m/s of noise,
50 times the Karnopp band epsilon: neither the catch (apex: y_dot <= epsilon) nor the cLQR (its
k2 y_dot term alone is ~2 N of noise, more than the bar's weight) can use it. The controller knows
what it commands, though, so a Kalman filter on the joint's model
    y'' = u + b,    u = f(f_N, y_dot)/m - (g + a)      (the relative joint, docs/control.md)
with the friction f of eq. (7) for the commanded f_N and gripper acceleration a, and a bias b for
what the nominal model gets wrong (the bar's true mass, mu, nu), gives y and y_dot at the control
rate, predicted over the camera's latency to the present. While the jaws hold the bar, u = 0
exactly (it sticks), so at the release the filter knows y to a fraction of the noise and y_dot = 0.

Only camera samples with a newer stamp update the filter; the inputs of every control period since
the last fused sample are kept, so a sample that arrives late (latency) is fused at its own stamp
and the state re-predicted to the present.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Iterator

# Variance left on a state the controller knows exactly (y_dot = 0 and b = 0 while the jaws hold the
# bar).
_PINNED_VARIANCE = 1e-12
# Events of an input (set_input): the bar held at rest from then on / the model error is zero then.
AT_REST = 2
NO_BIAS = 1
# The validation gate (reject_outliers): a sample further than this many sigma of the innovation
# from the prediction is refused, at most MAX_REJECTIONS in a row.
OUTLIER_GATE = 10.0
MAX_REJECTIONS = 2


def _pinned(P: list[list[float]]) -> list[list[float]]:
    """P with y_dot and b known exactly (uncorrelated with y)."""
    return [[P[0][0], 0.0, 0.0], [0.0, _PINNED_VARIANCE, 0.0], [0.0, 0.0, _PINNED_VARIANCE]]


class BarStateFilter:
    """Kalman filter on (y, y_dot, b) with the piecewise-constant model acceleration u as input.

    meas_noise: standard deviation of the camera's y, m.  accel_noise: white acceleration noise
    density for the unmodelled motion, m/s^2/sqrt(Hz).  bias_noise: random walk of the bias b,
    m/s^3/sqrt(Hz) (how fast the model error may change, e.g. between sliding and sticking).
    """

    def __init__(
        self,
        meas_noise: float,
        accel_noise: float,
        bias_noise: float,
        gate: float = 0.0,
        max_rejections: int = MAX_REJECTIONS,
    ):
        if not (math.isfinite(gate) and gate >= 0.0):
            raise ValueError(f"gate = {gate!r} must be a finite number >= 0 (0: no gate)")
        for name, v in (
            ("meas_noise", meas_noise),
            ("accel_noise", accel_noise),
            ("bias_noise", bias_noise),
        ):
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} = {v!r} must be a finite number > 0")
        self.r = meas_noise**2
        self.qa = accel_noise**2
        self.qb = bias_noise**2
        self.x = [0.0, 0.0, 0.0]
        self.P = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        self.t = -math.inf  # time of x (the last fused sample's stamp)
        # (from t, u, event): u piecewise constant; the event (AT_REST, NO_BIAS or 0) acts at t
        self.inputs: deque[tuple[float, float, int]] = deque()
        self.started = False
        # the validation gate: a sample further than gate * sqrt(S) from the prediction is refused,
        # at most max_rejections in a row (then the track has moved: it is taken, y let go)
        self.gate = float(gate)
        self.max_rejections = int(max_rejections)
        self.rejections = 0
        self.rejected = 0  # samples refused since the start
        self._misses: list[float] = []  # the innovations of the samples refused in a row
        self._refused_t = -math.inf  # the stamp of the last sample refused

    def start(
        self,
        t: float,
        y: float,
        y_dot: float = 0.0,
        y_sigma: float | None = None,
        y_dot_sigma: float = 1e-3,
        bias_sigma: float = 1.0,
    ) -> None:
        """(Re)start at time t from a known state (the bar held in the jaws: y_dot = 0)."""
        ys = math.sqrt(self.r) if y_sigma is None else y_sigma
        self.x = [float(y), float(y_dot), 0.0]
        self.P = [[ys**2, 0.0, 0.0], [0.0, y_dot_sigma**2, 0.0], [0.0, 0.0, bias_sigma**2]]
        self.t = float(t)
        self.inputs.clear()
        self.inputs.append((float(t), 0.0, 0))
        self.started = True
        self.rejections = 0
        self._misses = []
        self._refused_t = -math.inf

    def set_input(self, t: float, u: float, event: int = 0) -> None:
        """The model acceleration of the joint from time t on (until the next call).

        event AT_REST: the jaws hold the bar from t on (y_dot = 0 and b = 0, known exactly);
        NO_BIAS: the model says the bar sticks at t (y'' = 0, no model error). An event acts when
        the filter passes time t, so a decision taken now is not applied to the older state of a
        late sample.
        """
        if not self.started:
            return
        if self.inputs and t <= self.inputs[-1][0]:
            self.inputs[-1] = (self.inputs[-1][0], float(u), event)
        else:
            self.inputs.append((float(t), float(u), event))
        # only what follows the last fused sample is needed (an older sample is refused)
        while len(self.inputs) > 1 and self.inputs[1][0] <= self.t:
            self.inputs.popleft()

    def _inflate(self, i: int, sigma: float) -> None:
        """State i's variance raised to at least sigma^2, uncorrelated with the others."""
        P = self.P
        P[i][i] = max(P[i][i], sigma * sigma)
        for k in range(3):
            if k != i:
                P[i][k] = P[k][i] = 0.0

    def inflate_position(self, sigma: float) -> None:
        """Let the next samples decide y (after a catch or a brake whose stop the model only
        bounds)."""
        self._inflate(0, sigma)

    def inflate_velocity(self, sigma: float) -> None:
        """Let the next samples decide y_dot too (a release whose moment the model only bounds)."""
        self._inflate(1, sigma)

    def revise_input(self, t: float, u: float) -> bool:
        """Replace u of the newest input if it starts at t and carries no event: the caller has
        since measured what really acted over it (the arm's acceleration from its encoders)."""
        if self.inputs and self.inputs[-1][0] == t and self.inputs[-1][2] == 0:
            self.inputs[-1] = (t, float(u), 0)
            return True
        return False

    def _segments(self, t0: float, t1: float) -> Iterator[tuple[float, float, int]]:
        """(duration, u) pieces of the input between t0 and t1."""
        ins = self.inputs
        if ins and t0 < ins[0][0]:  # before the first input: nothing recorded, u = 0
            yield min(ins[0][0], t1) - t0, 0.0, 0
        for k, (ts, u, event) in enumerate(ins):
            te = ins[k + 1][0] if k + 1 < len(ins) else math.inf
            a, b = max(ts, t0), min(te, t1)
            if b > a:
                yield b - a, u, (event if ts >= t0 else 0)

    def _propagate(self, t0: float, t1: float) -> None:
        """Advance x and P from t0 to t1 (plain floats: this runs every control period)."""
        x0, x1, x2 = self.x
        P = self.P
        qa, qb = self.qa, self.qb
        for h, u, event in self._segments(t0, t1):
            if event:
                x2 = 0.0
                if event == AT_REST:
                    x1 = 0.0
                    P = _pinned(P)
            hh = 0.5 * h * h
            x0 += x1 * h + hh * (u + x2)
            x1 += (u + x2) * h
            # P <- F P F^T + Q with F = [[1, h, h^2/2], [0, 1, h], [0, 0, 1]]
            F = ((1.0, h, hh), (0.0, 1.0, h), (0.0, 0.0, 1.0))
            FP = [[sum(F[i][k] * P[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            P = [[sum(FP[i][k] * F[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
            P[0][0] += qa * h**3 / 3.0
            P[0][1] += qa * hh
            P[1][0] += qa * hh
            P[1][1] += qa * h
            P[2][2] += qb * h
        self.x = [x0, x1, x2]
        self.P = P

    def update(self, stamp: float, y: float) -> bool:
        """Fuse a camera sample taken at `stamp`; False (ignored) when it is not newer than the
        last, or the gate refuses it (a false detection: more than gate sigma off the
        prediction, and not yet max_rejections + 1 such samples in a row)."""
        if not self.started or not (stamp > self.t and math.isfinite(y)):
            return False
        if stamp <= self._refused_t:
            return False  # refused already (offered again each period until the next frame)
        x, P = self.x, self.P
        self._propagate(self.t, stamp)
        if self.gate > 0.0:
            innovation = y - self.x[0]
            if innovation**2 > self.gate**2 * (self.P[0][0] + self.r):
                if self.rejections < self.max_rejections:
                    # a false detection (or a glint): the state stays as it was
                    self.x, self.P = x, P
                    self.rejections += 1
                    self.rejected += 1
                    self._misses.append(innovation)
                    self._refused_t = stamp
                    return False
                # the same story max_rejections + 1 times in a row: the bar is there
                self.inflate_position(abs(innovation))
                if self._drifting(innovation):
                    # and the prediction ran away from it: its velocity is wrong too (an input
                    # that did not act, the model's rise of a bar that fell), by about what an
                    # acceleration error acting over the refused span would give
                    self.inflate_velocity(2.0 * abs(innovation) / (stamp - self.t))
            self.rejections = 0
            self._misses = []
        return self._fuse(stamp, y)

    def _drifting(self, innovation: float) -> bool:
        """The refused samples and this one missed the prediction on one side, each by more than
        the one before: a track that moves away from the model, not a jump of the detection."""
        misses = [*self._misses, innovation]
        same_side = all(m > 0.0 for m in misses) or all(m < 0.0 for m in misses)
        growing = all(abs(b) > abs(a) for a, b in itertools.pairwise(misses))
        return len(misses) >= 2 and same_side and growing

    def _fuse(self, stamp: float, y: float) -> bool:
        """The Kalman update with a sample at `stamp` (x and P already predicted to it)."""
        P = self.P
        s = P[0][0] + self.r
        k = [P[i][0] / s for i in range(3)]
        innovation = y - self.x[0]
        self.x = [self.x[i] + k[i] * innovation for i in range(3)]
        row = list(P[0])
        P = [[P[i][j] - k[i] * row[j] for j in range(3)] for i in range(3)]
        self.P = [[0.5 * (P[i][j] + P[j][i]) for j in range(3)] for i in range(3)]
        self.t = float(stamp)
        return True

    def estimate(self, t: float) -> tuple[float, float]:
        """(y, y_dot) predicted to time t (at or after the last sample) with the recorded inputs."""
        if not self.started:
            return math.nan, math.nan
        y, v, b = self.x
        for h, u, event in self._segments(self.t, max(t, self.t)):
            if event:
                b = 0.0
                if event == AT_REST:
                    v = 0.0
            y += v * h + 0.5 * h * h * (u + b)
            v += (u + b) * h
        return y, v

    @property
    def bias(self) -> float:
        return float(self.x[2])

    @property
    def y_sigma(self) -> float:
        return math.sqrt(max(self.P[0][0], 0.0))


__all__ = ["BarStateFilter", "AT_REST", "NO_BIAS", "OUTLIER_GATE", "MAX_REJECTIONS"]
