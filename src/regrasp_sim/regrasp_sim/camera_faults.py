"""Camera faults of `--inject` (regrasp_common.inject) as the simulator's camera applies them.

frame_drop=P: each frame is lost with probability P (from its own seeded stream: a run repeats).
frame_freeze=PHASE: from the first time the supervisor reports PHASE, for FRAME_FREEZE_S, the
camera repeats the last frame it took (fresh stamps, old picture: a stuck driver). The controller
is never told; the tracker sees what a robot's camera would give it.
"""

from __future__ import annotations

import math
import random

import numpy as np

from regrasp_common.imperfections import CameraSpec, tracker_done
from regrasp_common.inject import FRAME_FREEZE_S, SimInjection
from regrasp_sim.scene import (
    BOTTOM_MARKER_RGB,
    CONTACT_MARKER_RGB,
    TOP_MARKER_RGB,
    CameraFrame,
)


class CameraFaults:
    def __init__(self, injection: SimInjection, seed: int = 0):
        self.drop = float(injection.frame_drop)
        self.freeze_phase = injection.frame_freeze
        self._seed = seed
        self.restart()
        self.last = None  # the last frame taken
        self.dropped = 0
        self.repeated = 0

    def restart(self) -> None:
        """At a reset: the drops' stream from its start, so that a run's faults do not depend on
        the frames exposed before it (in lockstep, a number the wall clock sets)."""
        self._rng = random.Random(f"frame-drop-{self._seed}")
        # sim time the freeze started (nan: not yet; a frame_freeze acts once per regrasp)
        self.freeze_from = math.nan

    @property
    def active(self) -> bool:
        return self.drop > 0.0 or bool(self.freeze_phase)

    def on_phase(self, phase_name: str, t: float) -> None:
        """The supervisor's phase at time t: the freeze starts the first time it is PHASE."""
        if self.freeze_phase and math.isnan(self.freeze_from) and phase_name == self.freeze_phase:
            self.freeze_from = t

    def frozen(self, t: float) -> bool:
        return not math.isnan(self.freeze_from) and t < self.freeze_from + FRAME_FREEZE_S - 1e-9

    def frame(self, t: float, take):
        """The frame of the camera tick at time t: `take()` renders a fresh one; None: lost."""
        if self.drop > 0.0 and self._rng.random() < self.drop:
            self.dropped += 1
            return None
        if self.frozen(t) and self.last is not None:
            self.repeated += 1
            return self.last
        self.last = take()
        return self.last


class CameraImperfections:
    """The simulated camera's own imperfections that act on whole frames, from its CameraSpec
    under the `realism` switches (regrasp_common.imperfections.camera_spec): frames lost with its
    drop_rate and a half-normal extra latency of its jitter per frame (frames still reach the
    tracker in order), and false detections: with its false_rate a frame shows a reflection, a disc
    of one marker's colour and size on the bar's image line up to false_spread from that marker,
    which the tracker cannot tell from the marker. With `tracker_time` (a lockstep simulation,
    where the tracker's own time is free: the simulator waits for it) each frame also waits for the
    tracker as on the 1-D plant: 0.5-1.5 of its tracker_time, behind the frame before it. Their
    own seeded streams, so a run repeats. Latency and pixel noise are the camera section's (the
    sim node applies their switches), blur the scene's (it renders half an exposure late)."""

    def __init__(self, spec: CameraSpec, seed: int = 0, tracker_time: bool = False):
        self.drop_rate = spec.drop_rate
        self.jitter = spec.jitter
        self.false_rate = spec.false_rate
        self.false_spread = spec.false_spread
        self.tracker_time = spec.tracker_time if tracker_time else 0.0
        self._seed = seed
        self.restart()
        self.dropped = 0
        self.false_detections = 0

    def restart(self) -> None:
        """At a reset: every stream from its start (as CameraFaults.restart)."""
        seed = self._seed
        self._rng = random.Random(f"camera-{seed}")
        self._false_rng = random.Random(f"camera-false-{seed}")
        self._tracker_rng = random.Random(f"camera-tracker-{seed}")
        self._busy_until = -math.inf  # the tracker is busy with the frame before until then

    @property
    def active(self) -> bool:
        return (
            self.drop_rate > 0.0
            or self.jitter > 0.0
            or self.false_rate > 0.0
            or self.tracker_time > 0.0
        )

    def tracked(self, ready: float) -> float:
        """When the tracker is done with a frame that reaches it at `ready` (no tracker_time:
        then)."""
        if self.tracker_time <= 0.0:
            return ready
        self._busy_until = tracker_done(
            ready, self._busy_until, self.tracker_time, self._tracker_rng
        )
        return self._busy_until

    def lost(self) -> bool:
        if self.drop_rate > 0.0 and self._rng.random() < self.drop_rate:
            self.dropped += 1
            return True
        return False

    def extra_latency(self) -> float:
        return abs(self._rng.gauss(0.0, self.jitter)) if self.jitter > 0.0 else 0.0

    def falsified(self, frame: CameraFrame, bar_length: float, bar_radius: float) -> CameraFrame:
        """The frame, or with its false_rate a copy showing a reflection of one marker."""
        if not (self.false_rate > 0.0 and self._false_rng.random() < self.false_rate):
            return frame
        which = self._false_rng.randrange(3)
        offset = self._false_rng.uniform(-self.false_spread, self.false_spread)
        mk = frame.markers
        axis = np.asarray(mk.top, float) - np.asarray(mk.bottom, float)
        span = float(np.hypot(*axis))  # px from the bottom end to the top end
        if not span > 0.0:
            return frame
        scale = span / bar_length  # px per metre along the bar
        place = (mk.top, mk.bottom, mk.contact)[which]
        colour = (TOP_MARKER_RGB, BOTTOM_MARKER_RGB, CONTACT_MARKER_RGB)[which]
        centre = np.asarray(place, float) + offset * scale * axis / span
        self.false_detections += 1
        image = paint_disc(frame.image.copy(), centre, bar_radius * scale, colour)
        return CameraFrame(image, frame.stamp, frame.markers, frame.y)


def paint_disc(image: np.ndarray, centre, radius: float, rgb) -> np.ndarray:
    """Pixels whose centres lie within `radius` of `centre` (x, y) set to `rgb`, in place."""
    h, w = image.shape[:2]
    r = max(float(radius), 0.5)
    x0, x1 = max(int(math.floor(centre[0] - r)), 0), min(int(math.ceil(centre[0] + r)) + 1, w)
    y0, y1 = max(int(math.floor(centre[1] - r)), 0), min(int(math.ceil(centre[1] + r)) + 1, h)
    if x0 >= x1 or y0 >= y1:
        return image
    ys, xs = np.mgrid[y0:y1, x0:x1]
    inside = (xs - centre[0]) ** 2 + (ys - centre[1]) ** 2 <= r * r
    image[y0:y1, x0:x1][inside] = rgb
    return image


__all__ = ["CameraFaults", "CameraImperfections", "paint_disc"]
