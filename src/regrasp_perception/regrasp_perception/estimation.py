"""The grasp position y from the three markers, with the bar length as the scale (ROS-free).

Geometry (image plane, pixels). u is the unit vector of the bar axis from the bottom marker to
the top marker; every point is reduced to its coordinate s along u. With k the scale in pixels
per metre along the bar, i the marker inset (bar end to marker centre) and L the bar length:

    s_top_centre - s_bottom_centre = (L - 2 i) k          (the scale, no extrinsic calibration)
    y = i + (s_top_centre - s_jaw) / k                      (the paper's y: top end above the jaws)

The jaws pass in front of the end markers when y is near 0 or L. A marker whose visible span
along u is shorter than its known length m is partly hidden: its centroid would be biased, so
its centre is taken from its intact edge instead (the edge away from the jaws and inside the
search region), s_centre = s_edge -/+ (m/2) k, and k and y are solved with that relation.
When one end marker is fully hidden, y comes from the other one and the pixel scale and axis of
a recent frame where both were seen (the camera is on the hand, so the scale changes slowly);
this is flagged in the measurement, and without a recent scale the measurement is invalid.

With the camera's intrinsics and the contact point's depth (a PinholeView), y is solved in the
pinhole model instead, where a bar tilted towards the camera looks larger at its nearer end
(perspective.py); the frame's own tilt is reported, for the tracker to average.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from regrasp_perception.markers import Blob, MarkerObservation
from regrasp_perception.perspective import BarLine, PinholeView, fit_tilt, solve_tilt
from regrasp_perception.velocity import VelocityEstimate

# A marker whose visible span is shorter than its known length by more than this many pixels
# (or this fraction of the length, whichever is larger) is treated as partly hidden.
PARTIAL_TOLERANCE_PX = 1.5
PARTIAL_TOLERANCE_FRACTION = 0.2
# Pixel centres within this distance (px, along u) of a blob's extreme form its edge slice.
EDGE_SLICE_PX = 1.0
# A measured scale this far from the smoothed one means the view changed (not quantisation).
SCALE_CHANGE_FRACTION = 0.05
# A frame adds to the tilt's average only once the top marker has moved this far (px) from where
# the last sample saw it: a bar at rest gives the same pixels, and so the same quantisation error,
# frame after frame, which would otherwise outweigh every place the bar passed through.
TILT_SAMPLE_SPACING_PX = 1.0
# How far a marker centre is off in pixels (binary masks: about a fifth of a pixel to half a pixel),
# for what one frame's tilt is worth against the tilt's prior.
CENTRE_NOISE_PX = 0.3
# The prior of the end markers' common gap bias (perspective.py) of an uncalibrated tracker, px.
GAP_BIAS_STD_PX = 1.0
# y may leave [0, L] by this fraction of L (the jaw marker's width, rounding) before it is refused.
Y_MARGIN_FRACTION = 0.05

FULL = "full"
PARTIAL = "partial"
HIDDEN = "hidden"


@dataclass(frozen=True)
class BarMarkerGeometry:
    """Where the markers are on the bar, metres along its axis."""

    bar_length: float  # L
    marker_inset: float  # from a bar end to the centre of its marker (0: centred on the end)
    marker_length: float  # extent of an end marker along the bar
    jaw_marker_offset: float = 0.0  # added to y: the jaw marker's constant offset from the contact
    jaw_occlusion_length: float = 0.0  # extent along the bar that the jaws hide around the contact

    def __post_init__(self) -> None:
        L, i, m = self.bar_length, self.marker_inset, self.marker_length
        if not (math.isfinite(L) and L > 0.0):
            raise ValueError(f"bar_length must be > 0 m, got {L!r}")
        if not (m > 0.0 and 0.0 <= i < L / 2.0):
            # inset 0 with a marker sticking out of the end (the simulator's end spheres) is fine.
            raise ValueError(
                f"marker_inset = {i!r} m and marker_length = {m!r} m must satisfy "
                f"m > 0 and 0 <= inset < L/2 = {L / 2.0} m"
            )
        if not (0.0 <= self.jaw_occlusion_length < L):
            raise ValueError(
                f"jaw_occlusion_length must be in [0, L = {L}) m, got {self.jaw_occlusion_length!r}"
            )
        if not math.isfinite(self.jaw_marker_offset):
            raise ValueError(f"jaw_marker_offset must be finite, got {self.jaw_marker_offset!r}")

    @property
    def marker_baseline(self) -> float:
        """Distance between the two end markers' centres, metres."""
        return self.bar_length - 2.0 * self.marker_inset


@dataclass(frozen=True)
class ScaleReference:
    """Pixel scale (px/m along the bar) and axis of a frame where both end markers were seen."""

    t: float
    scale: float
    axis: tuple[float, float]


@dataclass(frozen=True)
class GraspMeasurement:
    """y of one image; y is NaN when not valid, reason says why."""

    valid: bool
    y: float
    reason: str = ""
    scale: float = math.nan  # px per metre along the bar
    axis: tuple[float, float] | None = None  # unit, image coordinates, bottom -> top
    top: str = HIDDEN  # FULL, PARTIAL or HIDDEN
    bottom: str = HIDDEN
    scale_from_memory: bool = False
    # Pixel points for annotation: marker centres used (x, y), None where not used.
    top_centre: tuple[float, float] | None = None
    bottom_centre: tuple[float, float] | None = None
    jaw_centre: tuple[float, float] | None = None
    # The pinhole model's tilt of this frame (the axis's depth component; nan: not solved) and
    # how well the frame tells it (0: not at all).
    tilt: float = math.nan
    tilt_weight: float = 0.0
    # what the tracker's tilt fit keeps of the frame: its BarLine (m, e) and the ends' distances
    tilt_frame: tuple[float, float, float, float, float, float] | None = None


def invalid(reason: str, **kw) -> GraspMeasurement:
    return GraspMeasurement(valid=False, y=math.nan, reason=reason, **kw)


@dataclass(frozen=True)
class _EndMarker:
    """One end marker reduced to the axis: its centre is a + b k (k the scale)."""

    a: float
    b: float
    state: str


def _edges(blob: Blob, u: np.ndarray) -> tuple[float, float, bool, bool]:
    """Subpixel low and high edges of a blob along u, and whether each lies on the ROI border.

    The edge is the mean of the pixel centres in the outermost 1 px slice, moved out by half a
    pixel: exact for an edge along the pixel grid, and close to the edge for a tilted one,
    where the slice's centres spread evenly over the last pixel.
    """
    s = blob.along(np.zeros(2), u)
    hi_sel = s > s.max() - EDGE_SLICE_PX
    lo_sel = s < s.min() + EDGE_SLICE_PX
    e_hi = float(s[hi_sel].mean()) + 0.5 * EDGE_SLICE_PX
    e_lo = float(s[lo_sel].mean()) - 0.5 * EDGE_SLICE_PX
    return e_lo, e_hi, bool(blob.on_border[hi_sel].any()), bool(blob.on_border[lo_sel].any())


def _reduce(
    blob: Blob | None, u: np.ndarray, s_jaw: float, k_guess: float, geom: BarMarkerGeometry
) -> _EndMarker | None:
    """One end marker's centre as a + b k, or None if no intact edge of it is left."""
    if blob is None:
        return None
    c = float(blob.centroid @ u)
    e_lo, e_hi, hi_border, lo_border = _edges(blob, u)
    span = e_hi - e_lo
    expected = geom.marker_length * k_guess
    short = span < expected - max(PARTIAL_TOLERANCE_PX, PARTIAL_TOLERANCE_FRACTION * expected)
    # An edge is a real marker edge unless the search region or the jaws may have cut it.
    band = 0.5 * geom.jaw_occlusion_length * k_guess + EDGE_SLICE_PX
    hi_ok = not hi_border and abs(e_hi - s_jaw) > band
    lo_ok = not lo_border and abs(e_lo - s_jaw) > band
    half = geom.marker_length / 2.0
    if hi_ok and lo_ok and not short:
        if e_lo < s_jaw < e_hi:
            # The jaws cross the middle of the marker: the centroid of what is left is biased,
            # the two outer edges are not.
            return _EndMarker(a=0.5 * (e_lo + e_hi), b=0.0, state=FULL)
        return _EndMarker(a=c, b=0.0, state=FULL)
    if hi_ok and lo_ok:
        # Short, yet neither edge is at the jaws or the border: something else hides a part.
        # Trust the edge away from the jaws.
        use_hi = abs(e_hi - s_jaw) >= abs(e_lo - s_jaw)
    elif hi_ok or lo_ok:
        use_hi = hi_ok
    else:
        return None
    if use_hi:
        return _EndMarker(a=e_hi, b=-half, state=PARTIAL)
    return _EndMarker(a=e_lo, b=+half, state=PARTIAL)


def _point_on_axis(blob: Blob, u: np.ndarray, s: float) -> tuple[float, float]:
    """The image point at axis coordinate s on the line through the blob's centroid along u."""
    c = blob.centroid
    p = c + (s - float(c @ u)) * u
    return float(p[0]), float(p[1])


def measure_grasp(
    obs: MarkerObservation,
    geom: BarMarkerGeometry,
    reference: ScaleReference | None = None,
    scale_prior: float | None = None,
    view: PinholeView | None = None,
    tilt_prior: float | None = None,
    gap_bias: float = 0.0,
) -> GraspMeasurement:
    """y from the markers of one image.

    reference supplies scale and axis if one end marker is hidden. scale_prior, a smoothed
    scale of recent frames, replaces this frame's scale in y when both end markers are seen
    (the measured scale is still reported, to feed the smoothing): the scale's pixel
    quantisation then no longer enters y, and y is the mean of what the two ends give.
    view: y in the pinhole model (perspective.py) with tilt_prior, the tracker's averaged tilt
    (None: this frame's own), in place of the scale. gap_bias: the fitted outward bias of the
    whole end markers' gap (m along the bar, perspective.fit_tilt); an end whose centre is a
    centroid gives y at the depth d B / (B + gap_bias), one whose centre comes from its edge
    (PARTIAL: the edge is where the marker ends, no slanted view moves it) at d.
    """
    jaw = obs.jaw
    if jaw is None:
        return invalid("jaw marker lost")
    if jaw.on_border.any():
        return invalid("jaw marker at the image border")
    if obs.top is None and obs.bottom is None:
        return invalid("both end markers lost")
    if obs.top is not None and obs.bottom is not None:
        d = obs.top.centroid - obs.bottom.centroid
        n = float(np.hypot(d[0], d[1]))
        if n < 1.0:
            return invalid(f"end markers {n:.2f} px apart: cannot form the bar axis")
        u = d / n
        k_guess = float(d @ u) / geom.marker_baseline
    elif reference is not None:
        u = np.asarray(reference.axis, dtype=float)
        k_guess = reference.scale
    else:
        lost = "top" if obs.top is None else "bottom"
        return invalid(f"{lost} end marker lost and no recent scale to measure from the other")
    s_jaw = float(jaw.centroid @ u)
    top = _reduce(obs.top, u, s_jaw, k_guess, geom)
    bottom = _reduce(obs.bottom, u, s_jaw, k_guess, geom)
    if top is not None and bottom is not None:
        denom = geom.marker_baseline - top.b + bottom.b
        k_measured = (top.a - bottom.a) / denom
        # The prior only smooths quantisation; a frame far from it shows a new view.
        use_prior = (
            scale_prior is not None and abs(k_measured / scale_prior - 1.0) <= SCALE_CHANGE_FRACTION
        )
        k = scale_prior if use_prior else k_measured
        from_memory = False
    elif reference is not None and (top is not None or bottom is not None):
        k = reference.scale
        from_memory = True
    else:
        return invalid("an end marker is hidden and no recent scale to measure from the other")
    if not (math.isfinite(k) and k > 0.0):
        return invalid(f"pixel scale {k!r} px/m is not positive: markers out of order")
    top_px = _point_on_axis(obs.top, u, top.a + top.b * k) if top else None
    bottom_px = _point_on_axis(obs.bottom, u, bottom.a + bottom.b * k) if bottom else None
    tilt, tilt_weight = math.nan, 0.0
    tilt_frame = None
    ys = []
    if view is not None:
        depth = view.contact_depth
        line = BarLine.through(view, jaw.centroid, jaw.centroid + 100.0 * u)
        r_top = line.distance(view, top_px) if top else math.nan
        r_bottom = line.distance(view, bottom_px) if bottom else math.nan
        if top is not None and bottom is not None:
            a0 = tilt_prior if tilt_prior is not None else 0.0
            tilt, tilt_weight = solve_tilt(line, r_top, r_bottom, geom.marker_baseline, depth, a0)
            tilt_frame = (*map(float, line.m), *map(float, line.e), r_top, r_bottom)
        a = tilt_prior if tilt_prior is not None else (tilt if math.isfinite(tilt) else 0.0)
        B = geom.marker_baseline
        centroid_depth = depth * B / (B + gap_bias)
        if top is not None:
            d_top = depth if top.state == PARTIAL else centroid_depth
            ys.append(geom.marker_inset + line.along_bar(r_top, a, d_top))
        if bottom is not None:
            d_bottom = depth if bottom.state == PARTIAL else centroid_depth
            ys.append(geom.bar_length - geom.marker_inset + line.along_bar(r_bottom, a, d_bottom))
    else:
        if top is not None:
            ys.append(geom.marker_inset + (top.a + top.b * k - s_jaw) / k)
        if bottom is not None:
            ys.append(geom.bar_length - geom.marker_inset - (s_jaw - bottom.a - bottom.b * k) / k)
    # With the scale from this frame both ends give the same y; with a prior, their mean.
    y = sum(ys) / len(ys) + geom.jaw_marker_offset
    if top is not None and bottom is not None:
        k_report = k_measured
    else:
        k_report = k
    axis = (float(u[0]), float(u[1]))
    kw = dict(
        scale=k_report,
        axis=axis,
        top=top.state if top else HIDDEN,
        bottom=bottom.state if bottom else HIDDEN,
        scale_from_memory=from_memory,
        jaw_centre=tuple(float(v) for v in jaw.centroid),
        top_centre=top_px,
        bottom_centre=bottom_px,
        tilt=tilt,
        tilt_weight=tilt_weight,
        tilt_frame=tilt_frame,
    )
    margin = Y_MARGIN_FRACTION * geom.bar_length
    if not (-margin <= y <= geom.bar_length + margin):
        return invalid(
            f"y = {y:.4f} m is off the bar [0, {geom.bar_length}] m: markers misread", **kw
        )
    return GraspMeasurement(valid=True, y=float(y), **kw)


@dataclass(frozen=True)
class TrackerOutput:
    """What one image gives: the state (y, y_dot, valid, reason) and the measurement behind it."""

    estimate: VelocityEstimate
    measurement: GraspMeasurement


class BarTracker:
    """Images in, the paper's state x = (y, y_dot) out: markers, y, then the velocity estimator.

    Keeps the pixel scale and axis of the latest frame where both end markers were seen, for
    up to scale_memory seconds, so that y survives an end marker fully hidden by the jaws.
    With a `view` (the camera's intrinsics and the contact's depth) y comes from the pinhole
    model, with the tilt fitted over the last tilt_window frames that show both ends, together
    with the ends' common gap bias (perspective.fit_tilt).
    """

    def __init__(
        self,
        detector,
        geometry: BarMarkerGeometry,
        velocity,
        scale_memory: float = 0.5,
        scale_window: int = 1,
        tilt_window: int = 600,
        tilt_std: float = 0.035,
        gap_bias: float = 0.0,
        gap_bias_std: float = GAP_BIAS_STD_PX,
    ) -> None:
        if not (scale_memory >= 0.0):
            raise ValueError(f"scale_memory must be >= 0 s, got {scale_memory!r}")
        if not isinstance(scale_window, int) or scale_window < 1:
            raise ValueError(f"scale_window must be an integer >= 1, got {scale_window!r}")
        if not isinstance(tilt_window, int) or tilt_window < 1:
            raise ValueError(f"tilt_window must be an integer >= 1, got {tilt_window!r}")
        if not (0.0 < tilt_std < math.pi / 2):
            raise ValueError(f"tilt_std must be in (0, pi/2) rad, got {tilt_std!r}")
        if not math.isfinite(gap_bias):
            raise ValueError(f"gap_bias must be finite, got {gap_bias!r}")
        if not (gap_bias_std > 0.0 and math.isfinite(gap_bias_std)):
            raise ValueError(f"gap_bias_std must be finite and > 0 px, got {gap_bias_std!r}")
        self.tilt_std = float(tilt_std)
        self.gap_bias_prior = float(gap_bias)  # a share of the end markers' gap
        self.gap_bias_std = float(gap_bias_std)
        self.detector = detector
        self.geometry = geometry
        self.velocity = velocity
        self.scale_memory = float(scale_memory)
        self.scale_window = scale_window
        self._reference: ScaleReference | None = None
        self._scales: deque[float] = deque(maxlen=scale_window)
        self.view: PinholeView | None = None
        self._tilts: deque[tuple[float, ...]] = deque(maxlen=tilt_window)  # tilt_frame rows
        self._fit: tuple[float, float] | None = None  # (a_z, gap bias) of the frames so far
        self._fit_stale = False
        self._tilt_sampled_at: tuple[float, float] | None = None  # top centre of the last sample

    def reset(self) -> None:
        self._reference = None
        self._scales.clear()
        self._tilts.clear()
        self._fit, self._fit_stale = None, False
        self._tilt_sampled_at = None
        self.velocity.reset()

    def tilt_prior(self) -> float | None:
        """The tilt of recent frames, fitted with the end markers' common gap bias
        (perspective.fit_tilt), drawn towards an upright bar (tilt_std) and the calibrated bias
        (gap_bias, within gap_bias_std) as far as the frames tell little (None: no frame yet).

        A frame's gap is off by about sqrt(2) CENTRE_NOISE_PX, in metres at the contact's depth,
        so a prior of standard deviation sigma weighs as much as 2 (noise / sigma)^2 frames."""
        view = self.view
        if view is None or not self._tilts:
            return None
        if self._fit_stale:
            px = view.contact_depth / view.fx  # metres at the contact per pixel
            noise = CENTRE_NOISE_PX * px
            priors = (
                2.0 * (noise / self.tilt_std) ** 2,
                2.0 * (noise / (self.gap_bias_std * px)) ** 2,
            )
            frames = np.array(self._tilts)
            B, d = self.geometry.marker_baseline, view.contact_depth
            b0 = self.gap_bias_prior * B
            a, b = fit_tilt(frames, B, d, *priors, start=self._fit, b_prior=b0)
            if not math.isfinite(a) and self._fit is not None:  # lost from the last fit
                a, b = fit_tilt(frames, B, d, *priors, b_prior=b0)
            self._fit = (a, b) if math.isfinite(a) else None
            self._fit_stale = False
        return None if self._fit is None else self._fit[0]

    def _scale_prior(self) -> float | None:
        if self.scale_window == 1 or not self._scales:
            return None
        return sum(self._scales) / len(self._scales)

    def gap_bias(self) -> float:
        """The end markers' centroids' common outward bias of their gap fitted with the tilt (m
        along the bar; the calibrated one before a fit): they sit outward by about their slant,
        as if the bar were nearer (perspective.py)."""
        if self.tilt_prior() is None or self._fit is None:
            return self.gap_bias_prior * self.geometry.marker_baseline
        return self._fit[1]

    def _tilt_for_y(self) -> float | None:
        """The tilt y is solved with: the average, or before any frame has told it the prior's
        upright bar (a first frame near mid-bar could say anything)."""
        if self.view is None:
            return None
        tilt = self.tilt_prior()
        return 0.0 if tilt is None else tilt

    def _moved_since_tilt_sample(self, top_centre) -> bool:
        last = self._tilt_sampled_at
        if last is None or top_centre is None:
            return True
        dx, dy = top_centre[0] - last[0], top_centre[1] - last[1]
        return math.hypot(dx, dy) >= TILT_SAMPLE_SPACING_PX

    def _recent_reference(self, t: float) -> ScaleReference | None:
        ref = self._reference
        if ref is None or not (0.0 <= t - ref.t <= self.scale_memory):
            return None
        return ref

    def process(self, t: float, rgb: np.ndarray) -> TrackerOutput:
        """Measure one RGB image stamped t (seconds)."""
        m = measure_grasp(
            self.detector.detect(rgb),
            self.geometry,
            self._recent_reference(t),
            self._scale_prior(),
            self.view,
            self._tilt_for_y(),
            self.gap_bias(),
        )
        return self._step(t, m)

    def lost(self, t: float, reason: str) -> TrackerOutput:
        """A frame that could not be measured at all (e.g. a malformed image)."""
        return self._step(t, invalid(reason))

    def _step(self, t: float, m: GraspMeasurement) -> TrackerOutput:
        if not m.valid:
            return TrackerOutput(self.velocity.mark_lost(t, m.reason), m)
        if m.top == FULL and m.bottom == FULL:
            prior = self._scale_prior()
            if prior is not None and abs(m.scale / prior - 1.0) > SCALE_CHANGE_FRACTION:
                self._scales.clear()  # the view changed: start the smoothing afresh
            self._scales.append(m.scale)
            if m.tilt_frame is not None and self._moved_since_tilt_sample(m.top_centre):
                self._tilts.append(m.tilt_frame)
                self._fit_stale = True
                self._tilt_sampled_at = m.top_centre
        if not m.scale_from_memory and m.top != HIDDEN and m.bottom != HIDDEN:
            self._reference = ScaleReference(t=t, scale=self._scale_prior() or m.scale, axis=m.axis)
        return TrackerOutput(self.velocity.update(t, m.y), m)
