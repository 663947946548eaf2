"""Camera faults of `--inject` (regrasp_common.inject) as the simulator's camera applies them.

frame_drop=P: each frame is lost with probability P (from its own seeded stream: a run repeats).
frame_freeze=PHASE: from the first time the supervisor reports PHASE, for FRAME_FREEZE_S, the
camera repeats the last frame it took (fresh stamps, old picture: a stuck driver). The controller
is never told; the tracker sees what a robot's camera would give it.
"""

from __future__ import annotations

import math
import random

from regrasp_common.imperfections import CameraSpec
from regrasp_common.inject import FRAME_FREEZE_S, SimInjection


class CameraFaults:
    def __init__(self, injection: SimInjection, seed: int = 0):
        self.drop = float(injection.frame_drop)
        self.freeze_phase = injection.frame_freeze
        self._rng = random.Random(f"frame-drop-{seed}")
        self.freeze_from = math.nan  # sim time the freeze started (nan: not yet)
        self.last = None  # the last frame taken
        self.dropped = 0
        self.repeated = 0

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
    tracker in order). Their own seeded stream, so a run repeats. Latency and pixel noise are the
    camera section's (the sim node applies their switches), blur the scene's (it renders half an
    exposure late); false detections act on the 1-D plant only (docs/hardware_models.md)."""

    def __init__(self, spec: CameraSpec, seed: int = 0):
        self.drop_rate = spec.drop_rate
        self.jitter = spec.jitter
        self._rng = random.Random(f"camera-{seed}")
        self.dropped = 0

    @property
    def active(self) -> bool:
        return self.drop_rate > 0.0 or self.jitter > 0.0

    def lost(self) -> bool:
        if self.drop_rate > 0.0 and self._rng.random() < self.drop_rate:
            self.dropped += 1
            return True
        return False

    def extra_latency(self) -> float:
        return abs(self._rng.gauss(0.0, self.jitter)) if self.jitter > 0.0 else 0.0


__all__ = ["CameraFaults", "CameraImperfections"]
