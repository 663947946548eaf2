"""Online estimates of what friction and mass do to the bar: nu/m from the slide, mu/m at slip
onset.

The paper calls the mass unknown, yet f_d = m g and every normal force need it. What the joint's
motion depends on is two ratios only:
    sliding (|y_dot| > epsilon):   y'' = (nu/m) f_N sgn(-y_dot) - (g + a)
    sticking:                      the jaws hold the bar while (mu/m) f_N >= |g + a|
so those are what is estimated, from what the controller knows: its own commands (f_N and the
gripper's acceleration a, held over each control period) and the camera's y samples at their stamps.

nu/m (`SlideEstimator`): over a segment of the slide in which the bar slides down (the caller says
when, from its state filter), y(t) = c0 + c1 tau + theta F2(tau) - A2(tau), tau = t - t0, with F2
the double integral of f_N and A2 that of g + a since t0: linear in (c0, c1, theta), so each
segment is a least-squares fit with its covariance (the residual variance, never below the camera
noise the controller assumes); segments combine by inverse variance. The result: theta = nu/m with
sigma.

mu/m (`SlipOnsetEstimator`): at rest in the slide's static branch the jaws' force is lowered
until the bar breaks away; the last f_N the bar stuck under and the smallest f_N before it was
seen moving bracket mu/m = (g + a) / f_N. The estimate is the bracket's middle, sigma its half
width.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import cast

from regrasp_control.core.friction import G

# Fewest samples in a segment for a fit (3 unknowns; a few more to have a residual).
MIN_SEGMENT_SAMPLES = 6
# Input history kept for samples that arrive late (s).
HISTORY_S = 1.0
# A slip onset brackets mu/m only if the force changed by less than this factor meanwhile (a force
# that stepped from the clamp down to f_min tells nothing of where the bar broke away).
ONSET_SPREAD = 1.3
# The bar counts as held by a force only after it stayed at rest under it this long (s).
MIN_STUCK_S = 0.02
# mu/m is reported once its bracket's half width is within this fraction of its middle.
MAX_BRACKET = 0.25


@dataclass(frozen=True)
class Estimate:
    value: float  # nan when nothing was estimated
    sigma: float  # standard deviation (inf when nothing was estimated)
    samples: int = 0  # camera samples (nu/m) or onsets (mu/m) it rests on

    @property
    def known(self) -> bool:
        return math.isfinite(self.value) and math.isfinite(self.sigma)

    def relative_sigma(self) -> float:
        return self.sigma / abs(self.value) if self.known and self.value != 0.0 else math.inf


UNKNOWN = Estimate(math.nan, math.inf, 0)


class _InputIntegrals:
    """f_N and g + a as piecewise-constant inputs, with their first and second integrals."""

    def __init__(self) -> None:
        # knots: (t, f_n, acc, F1, F2, A1, A2) with the integrals at t and the inputs from t on
        self.knots: deque[tuple[float, float, float, float, float, float, float]] = deque()
        self.t0 = math.nan

    def start(self, t0: float) -> None:
        self.knots.clear()
        self.t0 = t0

    def set_input(self, t: float, f_n: float, accel: float) -> None:
        acc = G + accel
        if not self.knots:
            self.knots.append((t, f_n, acc, 0.0, 0.0, 0.0, 0.0))
            return
        if t <= self.knots[-1][0]:
            k = self.knots[-1]
            self.knots[-1] = (k[0], f_n, acc, k[3], k[4], k[5], k[6])
            return
        F1, F2, A1, A2 = self._at(self.knots[-1], t)
        self.knots.append((t, f_n, acc, F1, F2, A1, A2))
        while len(self.knots) > 2 and self.knots[1][0] < t - HISTORY_S:
            self.knots.popleft()

    @staticmethod
    def _at(
        k: tuple[float, float, float, float, float, float, float], t: float
    ) -> tuple[float, float, float, float]:
        tk, f, acc, F1, F2, A1, A2 = k
        h = t - tk
        return (
            F1 + f * h,
            F2 + F1 * h + 0.5 * f * h * h,
            A1 + acc * h,
            A2 + A1 * h + 0.5 * acc * h * h,
        )

    def integrals(self, t: float) -> tuple[float, float, float, float] | None:
        """(F1, F2, A1, A2) at t (t within the recorded inputs), or None."""
        if not self.knots or t < self.knots[0][0]:
            return None
        for kn in reversed(self.knots):  # the samples asked for are recent: search from the end
            if kn[0] <= t:
                return self._at(kn, t)
        return None

    def inputs(self, t0: float, t1: float) -> list[tuple[float, float, float]]:
        """(f_n, g + a, since when) of every input that acted within [t0, t1]."""
        out: list[tuple[float, float, float]] = []
        te = math.inf
        for k in reversed(self.knots):
            if te > t0 and k[0] <= t1:
                out.append((k[1], k[2], k[0]))
            if k[0] <= t0:
                break
            te = k[0]
        return out


def _solve3(
    A: list[list[float]], b: list[float]
) -> tuple[list[float], list[list[float]]] | tuple[None, None]:
    """x of A x = b for a symmetric 3x3 A, and A^-1 (None when singular)."""
    (a, b_, c), (_, e, f), (_, _, i) = A
    co00 = e * i - f * f
    co01 = -(b_ * i - c * f)
    co02 = b_ * f - c * e
    det = a * co00 + b_ * co01 + c * co02
    scale = abs(a * e * i) + 1e-300
    if not math.isfinite(det) or abs(det) <= 1e-14 * scale:
        return None, None
    co11 = a * i - c * c
    co12 = -(a * f - b_ * c)
    co22 = a * e - b_ * b_
    inv = [
        [co00 / det, co01 / det, co02 / det],
        [co01 / det, co11 / det, co12 / det],
        [co02 / det, co12 / det, co22 / det],
    ]
    x = [sum(inv[r][k] * b[k] for k in range(3)) for r in range(3)]
    return x, inv


class SlideEstimator:
    """nu/m from the bar's motion in the slide's sliding segments (least squares per segment)."""

    def __init__(self, meas_noise: float, prior: float):
        if not (math.isfinite(meas_noise) and meas_noise > 0.0):
            raise ValueError(f"meas_noise = {meas_noise!r} must be > 0")
        if not (math.isfinite(prior) and prior > 0.0):
            raise ValueError(f"prior nu/m = {prior!r} must be > 0")
        self.r = meas_noise**2
        self.prior = prior
        self.inputs = _InputIntegrals()
        self._open = False
        self._t_open = math.nan
        self._t_close = math.inf
        self._last_stamp = -math.inf
        self._reset_sums()
        self.segments: list[Estimate] = []

    def _reset_sums(self) -> None:
        self._A = [[0.0] * 3 for _ in range(3)]
        self._b = [0.0, 0.0, 0.0]
        self._zz = 0.0
        self._n = 0

    # -- inputs ------------------------------------------------------------------------------------
    def set_input(self, t: float, f_n: float, accel: float) -> None:
        """The commanded normal force and gripper acceleration from t on (every control period)."""
        self.inputs.set_input(t, f_n, accel)

    def open_segment(self, t: float) -> None:
        """The bar slides down from about t on (samples stamped at or after t belong to it)."""
        if self._open:
            return
        self._open = True
        self._t_open = t
        self._t_close = math.inf
        self._reset_sums()

    def close_segment(self, t: float) -> None:
        """The bar stopped sliding (or the slide ended) at t: samples after t are not used."""
        if not self._open:
            return
        self._t_close = t
        self._finish()

    @property
    def segment_open(self) -> bool:
        return self._open

    def add_sample(self, stamp: float, y: float) -> None:
        """A camera sample of y taken at `stamp` (each stamp once; older ones are ignored)."""
        if not (math.isfinite(stamp) and math.isfinite(y)) or stamp <= self._last_stamp:
            return
        self._last_stamp = stamp
        if not self._open or stamp < self._t_open or stamp > self._t_close:
            return
        base = self.inputs.integrals(self._t_open)
        now = self.inputs.integrals(stamp)
        if base is None or now is None:
            return
        tau = stamp - self._t_open
        F1b, F2b, A1b, A2b = base
        F1, F2, A1, A2 = now
        # integrals since t_open: F2(tau) = F2 - F2b - F1b tau (the same for A)
        f2 = F2 - F2b - F1b * tau
        a2 = A2 - A2b - A1b * tau
        phi = (1.0, tau, f2)
        z = y + a2
        A, b = self._A, self._b
        for i in range(3):
            b[i] += phi[i] * z
            for j in range(3):
                A[i][j] += phi[i] * phi[j]
        self._zz += z * z
        self._n += 1

    def _fit(self) -> Estimate | None:
        if self._n < MIN_SEGMENT_SAMPLES:
            return None
        x, inv = _solve3(self._A, self._b)
        if x is None:
            return None
        # residual sum of squares: z'z - 2 x'b + x'A x
        Ax = [sum(self._A[i][k] * x[k] for k in range(3)) for i in range(3)]
        rss = (
            self._zz
            - 2.0 * sum(x[i] * self._b[i] for i in range(3))
            + sum(x[i] * Ax[i] for i in range(3))
        )
        var = max(rss / max(self._n - 3, 1), self.r)
        cov = var * cast("list[list[float]]", inv)[2][2]  # _solve3: x and inv are None together
        if not (cov > 0.0 and math.isfinite(x[2]) and x[2] > 0.0):
            return None
        return Estimate(x[2], math.sqrt(cov), self._n)

    def _finish(self) -> None:
        est = self._fit()
        if est is not None:
            self.segments.append(est)
        self._open = False
        self._reset_sums()

    # -- the estimate ------------------------------------------------------------------------------
    def estimate(self) -> Estimate:
        """nu/m from the closed segments and the open one (inverse-variance weighted)."""
        parts = list(self.segments)
        if self._open:
            cur = self._fit()
            if cur is not None:
                parts.append(cur)
        if not parts:
            return UNKNOWN
        w = [1.0 / (e.sigma * e.sigma) for e in parts]
        value = sum(wi * e.value for wi, e in zip(w, parts, strict=True)) / sum(w)
        return Estimate(value, math.sqrt(1.0 / sum(w)), sum(e.samples for e in parts))


class SlipOnsetEstimator:
    """mu/m bracketed by the last f_N the bar stuck under and the smallest one before it slipped."""

    def __init__(self) -> None:
        self.inputs = _InputIntegrals()
        self.lower = 0.0  # mu/m >= this (it stuck)
        self.upper = math.inf  # mu/m < this (it slipped)
        self.onsets = 0

    def set_input(self, t: float, f_n: float, accel: float) -> None:
        self.inputs.set_input(t, f_n, accel)

    def stuck(self, t0: float, t1: float) -> None:
        """The bar was seen at rest from t0 to t1 under the inputs then. An input counts only if
        it had acted for MIN_STUCK_S by t1: a bar that slips under it would have moved by then."""
        for f_n, acc, since in self.inputs.inputs(t0, t1):
            if f_n > 0.0 and acc > 0.0 and since <= t1 - MIN_STUCK_S:
                self.lower = max(self.lower, acc / f_n)

    def slipped(self, t0: float, t1: float) -> None:
        """The bar was at rest at t0 and seen sliding at t1: it broke away in between."""
        ratios = [
            acc / f_n for f_n, acc, _ in self.inputs.inputs(t0, t1) if f_n > 0.0 and acc > 0.0
        ]
        if ratios and max(ratios) <= ONSET_SPREAD * min(ratios):  # else: a step, no bracket
            self.upper = min(self.upper, max(ratios))
            self.onsets += 1

    def estimate(self) -> Estimate:
        """The bracket's middle, once both ends are known and it is within MAX_BRACKET of it."""
        if self.onsets == 0 or not math.isfinite(self.upper) or not self.lower > 0.0:
            return UNKNOWN
        lo = min(self.lower, self.upper)
        mid, half = 0.5 * (lo + self.upper), 0.5 * (self.upper - lo)
        return Estimate(mid, half, self.onsets) if half <= MAX_BRACKET * mid else UNKNOWN


__all__ = ["Estimate", "UNKNOWN", "SlideEstimator", "SlipOnsetEstimator"]
