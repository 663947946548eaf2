"""y along a bar tilted towards or away from the camera: the pinhole model (ROS-free).

The affine relation of estimation.py (pixels proportional to metres along the bar) holds for a bar
in a plane parallel to the image. A round bar between flat pads can turn in the pads' plane, which
for the eye-in-hand camera is towards or away from it; then the nearer end looks larger, and the
affine y is off by about y (L - y) sin(tilt) / d (d the contact point's depth: 1.7 mm for 3 deg at
the Manipulator-H file's y = 0.11 m, L = 0.35 m, d = 0.84 m).

With the camera's intrinsics (CameraInfo K) and the contact point's depth d along the optical axis
(the eye-in-hand mount: the robot description), the bar's tilt is what the image leaves unknown.
In normalised image coordinates (x - cx) / fx, (y - cy) / fy, with m the contact point's image,
a point s metres along the bar from the contact (towards the top end) lies on the image line
through m at the signed distance

    r(s) = s w / (d + s a_z)                       (a_z: the bar axis's depth component)

where w is the length of the axis's image-plane part as seen from m,
w = -a_z (e.m) + sqrt(1 - a_z^2 (1 + |m|^2) + a_z^2 (e.m)^2), e the line's unit direction. So

    s(r) = r d / (w - r a_z).

The two end markers, a known baseline B apart, give a_z (s_top - s_bottom = B); near y = L / 2 the
two ends' magnifications balance and a_z is poorly conditioned (the weight says how well each
frame tells it). The tilt is the bar's, steady in the hand, so the tracker fits it over frames;
y then follows from each end with that tilt.

The end markers' centroids also sit off their centres, outward, by about a third of a percent of
their distance from the contact's image (the bar's body hides the inner side of each end sphere
from the camera's slanted view): the ends' gap reads long by b, which one frame alone takes for a
tilt whose sign flips where the contact passes mid-bar (about 1 deg and 1 mm of y for 3/4 of a
pixel), and the ends give y as if seen from nearer. `fit_tilt` finds a_z and b together from many
frames (frames near mid-bar, which tell nothing of a_z, tell b); y then takes the contact's depth
at which the gap is B, d B / (B + b).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Tilts beyond this (sin of the angle, about 30 deg) are no bar in the jaws: a misread.
MAX_TILT = 0.5
NEWTON_STEPS = 8
NEWTON_TOLERANCE = 1e-10


@dataclass(frozen=True)
class PinholeView:
    """The camera's intrinsics in pixels and the contact point's depth in metres."""

    fx: float
    fy: float
    cx: float
    cy: float
    contact_depth: float

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "contact_depth"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} = {v!r} must be finite and > 0")
        for name in ("cx", "cy"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} = {getattr(self, name)!r} must be finite")

    @classmethod
    def from_k(cls, k, contact_depth: float) -> PinholeView:
        """From a CameraInfo K (row-major 3x3)."""
        k = [float(v) for v in k]
        if len(k) != 9:
            raise ValueError(f"K must have 9 values, got {len(k)}")
        return cls(fx=k[0], fy=k[4], cx=k[2], cy=k[5], contact_depth=contact_depth)

    def normalised(self, px) -> np.ndarray:
        return np.array([(px[0] - self.cx) / self.fx, (px[1] - self.cy) / self.fy])


@dataclass(frozen=True)
class BarLine:
    """The bar's image line in normalised coordinates: the contact point's image m, the unit
    direction e towards the top end, and the markers' signed distances from m along it."""

    m: np.ndarray
    e: np.ndarray

    @classmethod
    def through(cls, view: PinholeView, jaw_px, towards_top_px) -> BarLine:
        m = view.normalised(jaw_px)
        d = view.normalised(towards_top_px) - m
        n = float(np.hypot(d[0], d[1]))
        if not n > 0.0:
            raise ValueError("the bar's image line has no direction")
        return cls(m=m, e=d / n)

    def distance(self, view: PinholeView, px) -> float:
        return float((view.normalised(px) - self.m) @ self.e)

    def image_width(self, a_z: float) -> float:
        """w: the image-plane part of the unit axis, seen from m."""
        em = float(self.e @ self.m)
        root = 1.0 - a_z * a_z * (1.0 + float(self.m @ self.m)) + a_z * a_z * em * em
        return -a_z * em + math.sqrt(max(root, 0.0))

    def along_bar(self, r: float, a_z: float, depth: float) -> float:
        """s(r): metres along the bar from the contact of the point at distance r on the line."""
        return r * depth / (self.image_width(a_z) - r * a_z)


def solve_tilt(
    line: BarLine, r_top: float, r_bottom: float, baseline: float, depth: float, a0: float = 0.0
) -> tuple[float, float]:
    """a_z with s(r_top) - s(r_bottom) = baseline, and its weight (the squared slope of that
    difference in a_z: how well this frame tells the tilt). (nan, 0) when no tilt fits."""

    def gap(a: float) -> float:
        return line.along_bar(r_top, a, depth) - line.along_bar(r_bottom, a, depth) - baseline

    a, h = float(a0), 1e-6
    slope = math.nan
    for _ in range(NEWTON_STEPS):
        g = gap(a)
        slope = (gap(a + h) - gap(a - h)) / (2.0 * h)
        if not (math.isfinite(g) and math.isfinite(slope)) or slope == 0.0:
            return math.nan, 0.0
        step = g / slope
        a -= step
        if abs(a) > MAX_TILT:
            return math.nan, 0.0
        if abs(step) < NEWTON_TOLERANCE:
            break
    if abs(gap(a)) > 1e-6 * baseline:
        return math.nan, 0.0
    return a, slope * slope


# fit_tilt: Gauss-Newton steps from the previous fit (the frames change by one at a time).
FIT_STEPS = 3


def frame_gaps(frames: np.ndarray, a: float, baseline: float, depth: float) -> np.ndarray:
    """s(r_top) - s(r_bottom) - baseline of each frame at tilt a; frames: rows (m_x, m_y, e_x,
    e_y, r_top, r_bottom), each a BarLine and its ends' distances."""
    m, e, r_top, r_bottom = frames[:, 0:2], frames[:, 2:4], frames[:, 4], frames[:, 5]
    em = np.einsum("ij,ij->i", e, m)
    root = 1.0 - a * a * (1.0 + np.einsum("ij,ij->i", m, m)) + a * a * em * em
    w = -a * em + np.sqrt(np.maximum(root, 0.0))
    return r_top * depth / (w - r_top * a) - r_bottom * depth / (w - r_bottom * a) - baseline


def fit_tilt(
    frames: np.ndarray,
    baseline: float,
    depth: float,
    p_tilt: float,
    p_bias: float,
    start: tuple[float, float] | None = None,
    b_prior: float = 0.0,
) -> tuple[float, float]:
    """(a_z, b): the tilt and the ends' common gap bias (m along the bar) that minimise

        sum_i (gap_i(a_z) - b)^2 + p_tilt a_z^2 + p_bias (b - b_prior)^2

    over the frames (rows as in frame_gaps; p_tilt, p_bias: the priors' weights in frames' worth
    of squared gap error; b_prior: a calibrated bias), by Gauss-Newton from `start` (None: an
    upright bar and b_prior)."""
    a, b = start if start is not None else (0.0, b_prior)
    h = 1e-6
    n = float(len(frames))
    for _ in range(FIT_STEPS):
        r = frame_gaps(frames, a, baseline, depth) - b
        g = (
            frame_gaps(frames, a + h, baseline, depth) - frame_gaps(frames, a - h, baseline, depth)
        ) / (2.0 * h)
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(g))):
            return math.nan, math.nan
        # normal equations of the step (da, db): Jacobian rows (g_i, -1)
        s_aa, s_ab, s_bb = float(g @ g) + p_tilt, -float(g.sum()), n + p_bias
        t_a = -(float(g @ r) + p_tilt * a)
        t_b = -(-float(r.sum()) + p_bias * (b - b_prior))
        det = s_aa * s_bb - s_ab * s_ab
        if not det > 0.0:
            return math.nan, math.nan
        a += (t_a * s_bb - s_ab * t_b) / det
        b += (s_aa * t_b - s_ab * t_a) / det
        if abs(a) > MAX_TILT:
            return math.nan, math.nan
    return a, b


__all__ = ["BarLine", "MAX_TILT", "PinholeView", "fit_tilt", "frame_gaps", "solve_tilt"]
